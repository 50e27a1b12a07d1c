"""The benchmark's numpy peer (benches/peers/decision_numpy.py) decides as srgnav does: the same
labels and the same ranking on the same frames, so the speed comparison compares like with like."""
import json
import subprocess
import sys

from conftest import MODEL, ROOT

sys.path.insert(0, str(ROOT / "benches" / "peers"))
import decision_numpy  # noqa: E402


def test_the_numpy_peer_gives_srgnavs_labels_and_ranking(tmp_path):
    frames, figures = tmp_path / "frames.json", tmp_path / "srgnav.json"
    out = subprocess.run([str(ROOT / "target" / "release" / "examples" / "peer_bench"), "decision", "--model", str(MODEL),
                          "--frames-out", str(frames), "--sizes", "10,100,300"], check=True, capture_output=True, text=True).stdout
    figures.write_text(out)
    rows = decision_numpy.run(MODEL, frames, json.loads(out))
    assert [r["objects"] for r in rows] == [10, 100, 300]
    for r in rows:
        for variant in ("loop", "vectorised"):
            assert r[f"{variant}_same_labels"] == r["objects"], r
            assert r[f"{variant}_same_ranking"], r
