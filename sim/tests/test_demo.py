"""The README's demo command, end to end: it must keep working on a fresh machine (it once broke
unnoticed when the generator renamed its files). Run here with its own output folder and DDS
domain; the build and the venv are done by then, so it takes seconds."""
import os
import re
import subprocess

from conftest import ROOT


def test_the_demo_runs_its_episodes_over_the_jazzy_stack_and_agrees_with_in_process(domain, tmp_path):
    runs = tmp_path / "demo"
    done = subprocess.run(["bash", str(ROOT / "launch_scripts" / "demo.sh")], cwd=ROOT, capture_output=True, text=True, timeout=900,
                          env=dict(os.environ, RUNS=str(runs), ROS_DOMAIN_ID=str(domain)))
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert "episode 10/10" in done.stderr, done.stderr[-2000:]
    rows = {m.group(1): m.group(2) for m in re.finditer(r"^\| srgnav \| (over_ros|in_process) \| 10 \| (.*)$", done.stdout, re.M)}
    assert set(rows) == {"over_ros", "in_process"} and rows["over_ros"] == rows["in_process"], done.stdout
    assert (runs / "episode.png").stat().st_size > 10_000
