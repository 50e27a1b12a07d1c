#!/usr/bin/env bash
# The node's resident memory after a run under traffic: srgnav_node with the shipped model,
# fed 100-object detection messages at 10 Hz for SECONDS (default 60). Prints the figures.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-77}
cargo build --release --quiet --bin srgnav_node --example node_traffic
target/release/srgnav_node --ros-args --params-file config/srgnav.yaml 2>/dev/null &
node=$!
trap 'kill $node 2>/dev/null || true' EXIT
target/release/examples/node_traffic "$seconds" 10
rss=$(awk '/VmRSS/ {print $2}' /proc/$node/status)
hwm=$(awk '/VmHWM/ {print $2}' /proc/$node/status)
cpu=$(awk '{print ($14 + $15) / 100}' /proc/$node/stat)
echo "srgnav_node after ${seconds} s at 10 Hz x 100 objects: resident ${rss} kB (peak ${hwm} kB), CPU ${cpu} s"
kill -TERM $node
wait $node && echo "clean exit on SIGTERM"
