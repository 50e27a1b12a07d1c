#!/usr/bin/env bash
# Benchmarks srgnav against what users would pick instead, both sides in one run on the same
# inputs, and writes docs/benchmarks.md with its plots (docs/benchmarks/):
#   1. the decision step against numpy, 2. GCN training against PyTorch Geometric,
#   3. srgnav_node against an rclpy node through ROS 2, 4. scaling with memory and trajectories.
# Makes its own venv (.venv-bench: numpy, torch, torch_geometric, matplotlib; about 3 GB, not
# used by the tests or CI) beside the ROS one. Takes about 10 minutes once built.
set -euo pipefail
cd "$(dirname "$0")/.."
work=${WORK:-runs/bench}
bench_venv=${SRGNAV_BENCH_VENV:-.venv-bench}
mkdir -p "$work"
cargo build --release --quiet --bins --example peer_bench
bash launch_scripts/setup_ros_python.sh > /dev/null
ros_env=$(bash launch_scripts/setup_ros_python.sh --print-env)
ros_python=$(set +u; . "$ros_env"; echo "$SRGNAV_PYTHON")
if [ ! -x "$bench_venv/bin/python" ]; then
  echo "making $bench_venv (numpy, torch, torch_geometric, matplotlib)"
  python3.11 -m venv "$bench_venv"
  "$bench_venv/bin/pip" install --quiet --disable-pip-version-check numpy torch torch_geometric matplotlib threadpoolctl
fi
srgnav=target/release/srgnav
if [ ! -f "$work/trajectories_all.jsonl" ]; then
  echo "data: the shipped model's 40 houses, and 170 houses for the scaling runs"
  $srgnav generate --seed 1 --count 170 --out-dir "$work/houses" > /dev/null
  mkdir -p "$work/houses40"
  for i in $(seq -f "%06g" 1 40); do cp "$work/houses/home_$i.json" "$work/houses40/"; done
  $srgnav trajectories --scenes "$work/houses40" -o "$work/trajectories40.jsonl" > /dev/null
  $srgnav srg --scenes "$work/houses40" --trajectories "$work/trajectories40.jsonl" -o "$work/srg40.json" > /dev/null
  $srgnav trajectories --scenes "$work/houses" -o "$work/trajectories_all.jsonl" > /dev/null
  $srgnav srg --scenes "$work/houses" --trajectories "$work/trajectories_all.jsonl" -o "$work/srg_all.json" > /dev/null
fi
# the ROS runs need rclpy and srgnav_msgs: the bench venv's python runs with the ROS venv's paths
(set +u; . "$ros_env"; "$bench_venv/bin/python" benches/peers/report.py "$work" "$ros_python" docs/benchmarks.md)
