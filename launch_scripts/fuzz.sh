#!/usr/bin/env bash
# Runs each fuzz target of tests/fuzz.rs (or those named in TARGETS) for CASES executions
# (default 1,000,000) in release, one target at a time, and prints the executions, the time and the outcome of each. A failure
# prints proptest's minimal failing input; make it a regression test named after what it found
# (the node target keeps one node across executions, so re-run it alone to confirm). Needs bc.
set -uo pipefail
cd "$(dirname "$0")/.."
cases=${CASES:-1000000}
# the fuzz profile: release speed, with overflow checks and debug assertions
cargo test --profile fuzz --test fuzz --no-run --quiet || { echo "fuzz targets do not build"; exit 1; }
status=0
targets=${TARGETS:-fuzz_scene_file fuzz_house_file fuzz_model_file fuzz_trajectories_file fuzz_params_file fuzz_ros_args fuzz_node_messages fuzz_connectivity_file fuzz_episodes_file fuzz_world_requests}
for target in $targets; do
  start=$(date +%s.%N)
  out=$(SRGNAV_FUZZ_CASES=$cases cargo test --profile fuzz --quiet --test fuzz -- --exact "$target" 2>&1)
  code=$?
  if [ $code -eq 0 ] && echo "$out" | grep -q "1 passed"; then
    outcome="no crash"
  elif [ $code -eq 0 ]; then
    outcome="DID NOT RUN (no test named $target)"
    status=1
  else
    outcome="FAILED"
    status=1
    # proptest's minimal input, or whatever an abort left
    echo "$out" | grep -A20 "minimal failing input" | head -30 || true
    echo "$out" | tail -15
  fi
  end=$(date +%s.%N)
  printf '%-24s %9d executions asked  %7.1f s  %s\n' "$target" "$cases" "$(echo "$end - $start" | bc)" "$outcome"
done
exit $status
