#!/usr/bin/env bash
# The soak (#13 item 5): srgnav_node through ROS 2 for SOAK_SECONDS (default 3600) at 100 Hz
# of 100-object detection messages, every object new to the memory (so it stays full and
# forgets), a new episode every minute, sampled every 10 s (RSS, CPU, latency). Writes
# $WORK/soak.json and the plot $WORK/soak.svg, and prints the RSS slope after warm-up and the
# p99 over time. CI runs a 2-minute version (sim/tests/test_soak.py).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${SOAK_SECONDS:-3600}
work=${WORK:-runs/soak}
mkdir -p "$work"
[ -n "${SKIP_BUILD:-}" ] || cargo build --release --quiet --bin srgnav_node --example peer_bench
target/release/examples/peer_bench decision --model models/default_model.json --frames-out "$work/frames.json" > /dev/null
bash launch_scripts/setup_ros_python.sh > /dev/null
ros_env=$(bash launch_scripts/setup_ros_python.sh --print-env)
ros_python=$(set +u; . "$ros_env"; echo "$SRGNAV_PYTHON")
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-64}

target/release/srgnav_node --ros-args --params-file config/srgnav.yaml -p model_path:=models/default_model.json \
  -p publish_every_decision:=true 2> "$work/node.log" &
node=$!
trap 'kill -TERM $node 2>/dev/null || true' EXIT
(set +u; . "$ros_env"; "$ros_python" benches/peers/ros_load.py --frames "$work/frames.json" --pid $node --rates 100 \
  --seconds "$seconds" --fresh --cycle 100 --sample-every 10 --targets sink,bed,toilet,tv_monitor --new-target-every 60) \
  > "$work/load.json"
kill -TERM $node || echo "soak: the node had already stopped" >&2
wait $node  # its exit status: a node that died in the run fails the soak
trap - EXIT
"$ros_python" benches/soak_report.py "$work/load.json" --json "$work/soak.json" --svg "$work/soak.svg"
