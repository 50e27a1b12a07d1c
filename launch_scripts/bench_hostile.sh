#!/usr/bin/env bash
# srgnav_node's normal traffic under hostile traffic (#13 item 2): 100-object frames at 100 Hz
# from benches/peers/ros_load.py (latency of each answer, by stamp), first alone, then beside each
# kind of examples/hostile_traffic.rs on the same detections topic. Prints, per kind, the
# normal traffic's p99, the share of its frames answered and the node's CPU, and the aim: p99 at
# most 2x the p99 alone, and at least 99% answered. SECONDS_PER_RUN (default 20) each.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${SECONDS_PER_RUN:-20}
work=${WORK:-runs/bench_hostile}
mkdir -p "$work"
cargo build --release --quiet --bin srgnav_node --example peer_bench --example hostile_traffic
target/release/examples/peer_bench decision --model models/default_model.json --frames-out "$work/frames.json" > /dev/null
bash launch_scripts/setup_ros_python.sh > /dev/null
ros_env=$(bash launch_scripts/setup_ros_python.sh --print-env)
ros_python=$(set +u; . "$ros_env"; echo "$SRGNAV_PYTHON")
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-65}

node= hostile=
trap 'kill $node $hostile 2> /dev/null || true' EXIT
run() { # $1: kind (or "alone"), $2: its rate
  local kind=$1 rate=$2
  hostile=
  target/release/srgnav_node --ros-args --params-file config/srgnav.yaml -p model_path:=models/default_model.json \
    -p publish_every_decision:=true 2> "$work/node_$kind.log" &
  node=$!
  if [ "$kind" != alone ]; then
    # until stopped, after the measured window; it says what it sent every second
    target/release/examples/hostile_traffic "$kind" 100000 "$rate" > "$work/hostile_$kind.txt" &
    hostile=$!
  fi
  (set +u; . "$ros_env"; "$ros_python" benches/peers/ros_load.py --frames "$work/frames.json" --pid $node \
    --rates 100 --seconds "$seconds") > "$work/$kind.json"
  if [ -n "$hostile" ]; then kill $hostile; wait $hostile 2> /dev/null || true; fi
  kill -TERM $node
  wait $node || echo "$kind: the node exited with status $?"
}

kinds="alone:0 flood:10000 broken:10000 at_limit:100 oversized:2 future:100 past:100"
for entry in $kinds; do
  run "${entry%%:*}" "${entry##*:}"
done
python3 - "$work" $kinds <<'PY'
import json, sys
work, entries = sys.argv[1], [e.split(":") for e in sys.argv[2:]]
runs = {kind: json.load(open(f"{work}/{kind}.json"))[0] for kind, _ in entries}
alone = runs["alone"]["p99_ms"]
sent = {kind: (open(f"{work}/hostile_{kind}.txt").read().strip().splitlines() or ["nothing"])[-1] for kind, _ in entries if kind != "alone"}
print(f"{'hostile traffic':<28} {'normal p99':>10} {'x alone':>8} {'answered':>9} {'node CPU':>9}  aim")
for kind, rate in entries:
    r = runs[kind]
    label = "none (normal traffic alone)" if kind == "alone" else f"{kind} at {rate} Hz"
    share = r["answered"] / max(r["sent"], 1)
    ratio = r["p99_ms"] / alone
    met = "" if kind == "alone" else ("met" if ratio <= 2 and share >= 0.99 else "not met")
    print(f"{label:<28} {r['p99_ms']:>8.2f} ms {ratio:>7.2f}x {share:>8.1%} {100 * r['cpu_share']:>8.0f}%  {met}")
print("aim: beside each, the normal traffic's p99 at most 2x its p99 alone, and at least 99% of its frames answered")
print("the hostile publisher sent: " + "; ".join(sent.values()))
PY
