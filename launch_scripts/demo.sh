#!/usr/bin/env bash
# The main job: srgnav_node over ROS 2 with the mock world, as a Jazzy robot stack drives it
# (each episode a FindObject goal, the pose on tf, vision_msgs detections in the camera's frame,
# goals to Nav2's NavigateToPose, which the world serves). Builds everything (the Rust tools,
# the venv with ROS 2 Jazzy rclpy and the interfaces under msg/), takes the shipped default
# model, generates a house that model never saw, starts the node and the mock world, runs 10
# episodes, prints the metrics (over ROS and, for comparison, in process) and draws one episode.
# Stops everything it started. RUNS (default runs/demo) is where its files go.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${RUNS:-runs/demo}
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-42}
mkdir -p "$RUNS"
RUNS=$(cd "$RUNS" && pwd)  # absolute: the mock world runs from sim/
echo "== building (the first build takes about 10 minutes on 2 cores)"
cargo build --release --quiet
bash launch_scripts/setup_ros_python.sh
set +u
# shellcheck disable=SC1090
. "$(bash launch_scripts/setup_ros_python.sh --print-env)"
set -u
srgnav=target/release/srgnav
model=models/default_model.json

echo "== a house and 10 episodes (model: $model)"
rm -rf "$RUNS/houses"
$srgnav generate --seed 900 --count 1 --out-dir "$RUNS/houses"
# the one house generated (the generator names it after its layout and seed)
scene=$(find "$RUNS/houses" -name '*.json' | head -n 1)
$srgnav episodes --scenes "$scene" --model "$model" --count 10 --seed 3 -o "$RUNS/episodes.jsonl"

echo "== srgnav_node and the mock world over ROS 2 (domain $ROS_DOMAIN_ID): FindObject, tf, vision_msgs, NavigateToPose"
# the parameters the world's --stack steps with (srgnav_sim.STACK_PARAMETERS: one list for both)
read -r -a stack_args <<< "$(cd sim && "$SRGNAV_PYTHON" -c 'import srgnav_sim as s; print(s.ros_args(s.STACK_PARAMETERS))')"
target/release/srgnav_node --ros-args --params-file config/srgnav.yaml -p "model_path:=$model" "${stack_args[@]}" 2> "$RUNS/node.log" &
node_pid=$!
trap 'kill "$node_pid" 2>/dev/null; wait "$node_pid" 2>/dev/null || true' EXIT
rm -rf "$RUNS/traces"
# the mock world runs srgnav's simulator (target/release/srgnav sim-serve) and relays it over ROS
(cd sim && "$SRGNAV_PYTHON" -m srgnav_sim --stack --scene "$scene" --episodes "$RUNS/episodes.jsonl" \
  --results "$RUNS/over_ros.jsonl" --trace-dir "$RUNS/traces")

echo "== metrics: over ROS, and the in-process evaluator on the same episodes"
$srgnav run-episodes --model "$model" --scenes "$scene" --episodes "$RUNS/episodes.jsonl" -o "$RUNS/in_process.jsonl" > /dev/null
$srgnav summarize "$RUNS/over_ros.jsonl" "$RUNS/in_process.jsonl"
# the picture: the first episode found after more than one subgoal, else the first (a trace's
# subgoals are [[x, y, z], mode] pairs)
pick=$("$SRGNAV_PYTHON" - "$RUNS/traces" <<'PY'
import json, pathlib, sys
traces = sorted(pathlib.Path(sys.argv[1]).glob("episode_*.json"), key=lambda p: int(p.stem.split("_")[1]))
loaded = [(p, json.loads(p.read_text())) for p in traces]
good = [p for p, t in loaded if t["outcome"]["success"] and len(t["trace"]["subgoals"]) > 1]
print((good or [p for p, _ in loaded])[0])
PY
)
$srgnav plot-episode --scene "$scene" --trace "$pick" -o "$RUNS/episode.png" > /dev/null
echo "one episode drawn: $RUNS/episode.png (the robot's final map, regions, path in blue, subgoals in orange or purple for frontiers, targets in red)"
