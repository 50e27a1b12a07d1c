#!/usr/bin/env bash
# srgnav_node through ROS 2 at RATE Hz (default 100) for SECONDS (default 30): 100-object
# detection messages, first the same objects again every message, then every object new
# (moved 50 m each message). Prints each run's latency and CPU, then #14's aims: the new-object
# p99 at most twice the re-seen one's, and CPU at most 20% of one core. Takes about 2 minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
rate=${RATE:-100}
seconds=${SECONDS_PER_RUN:-30}
work=${WORK:-runs/bench_load}
mkdir -p "$work"
cargo build --release --quiet --bin srgnav_node --example peer_bench
target/release/examples/peer_bench decision --model models/default_model.json --frames-out "$work/frames.json" > /dev/null
bash launch_scripts/setup_ros_python.sh > /dev/null
ros_env=$(bash launch_scripts/setup_ros_python.sh --print-env)
ros_python=$(set +u; . "$ros_env"; echo "$SRGNAV_PYTHON")
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-63}

run() { # $1: label, $2...: extra arguments of ros_load.py
  local label=$1
  shift
  target/release/srgnav_node --ros-args --params-file config/srgnav.yaml -p model_path:=models/default_model.json \
    -p publish_every_decision:=true 2> "$work/node.log" &
  local node=$!
  (set +u; . "$ros_env"; "$ros_python" benches/peers/ros_load.py --frames "$work/frames.json" --pid $node \
    --rates "$rate" --seconds "$seconds" "$@") > "$work/$label.json"
  kill -TERM $node
  wait $node || true
}

run reseen
run new --fresh
python3 - "$work" <<'EOF'
import json, sys
work = sys.argv[1]
runs = {label: json.load(open(f"{work}/{label}.json"))[0] for label in ("reseen", "new")}
for label, r in runs.items():
    print(f"{label:>7}: {r['rate']:.0f} Hz (achieved {r['achieved_rate']:.0f}), answered {r['answered']}/{r['sent']}, "
          f"p50 {r['p50_ms']:.2f} ms, p99 {r['p99_ms']:.2f} ms, CPU {100 * r['cpu_share']:.0f}%, RSS {r['rss_kb'] / 1024:.1f} MB")
ratio = runs["new"]["p99_ms"] / runs["reseen"]["p99_ms"]
cpu = 100 * runs["new"]["cpu_share"]
print(f"aim: new-object p99 at most 2x the re-seen one's: {ratio:.2f}x, {'met' if ratio <= 2 else 'not met'}")
print(f"aim: CPU at most 20% with every object new: {cpu:.0f}%, {'met' if cpu <= 20 else 'not met'}")
EOF
