"""The soak's short version (#13 item 5), run in CI: launch_scripts/soak.sh for 2 minutes at
100 Hz, every object new, a new episode every minute. The hour's run is in docs/reliability.md.
Two minutes are too short to judge the RSS slope (the report prints it); they do show that the
node keeps answering, stays within its memory aim, and exits cleanly."""
import json
import math
import os
import subprocess

from conftest import ROOT


def test_two_minutes_at_100_hz_nearly_every_frame_answered_and_memory_bounded(domain, tmp_path):
    env = dict(os.environ, SOAK_SECONDS="120", WORK=str(tmp_path), ROS_DOMAIN_ID=str(domain), SKIP_BUILD="1")
    run = subprocess.run(["bash", str(ROOT / "launch_scripts" / "soak.sh")], cwd=ROOT, env=env, capture_output=True, text=True, timeout=400)
    assert run.returncode == 0, run.stderr[-3000:]
    report = json.loads((tmp_path / "soak.json").read_text())
    assert report["seconds"] >= 115 and len(report["samples"]) >= 12, report["seconds"]
    assert report["episodes"] == 2
    aims = {a["aim"]: a for a in report["aims"]}
    for aim in ("RSS at most 30 MB throughout", "at least 99% of frames answered"):
        assert aims[aim]["met"], (aim, aims[aim]["figure"])
    assert (tmp_path / "soak.svg").read_text().count("<polyline") == 2
    assert math.isfinite(report["rss_slope_mb_per_hour"]) and math.isfinite(report["p99_ms"])
