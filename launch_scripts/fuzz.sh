#!/usr/bin/env bash
# Runs each fuzz target of tests/fuzz.rs (or those named in TARGETS) for CASES executions
# (default 1,000,000) in release, one target at a time, and prints the executions, the time and the outcome of each. A failure
# prints proptest's minimal failing input; make it a regression test named after what it found.
set -uo pipefail
cd "$(dirname "$0")/.."
cases=${CASES:-1000000}
cargo test --release --test fuzz --no-run --quiet 2>/dev/null || { echo "fuzz targets do not build"; exit 1; }
status=0
targets=${TARGETS:-fuzz_scene_file fuzz_house_file fuzz_model_file fuzz_trajectories_file fuzz_params_file fuzz_ros_args fuzz_node_messages}
for target in $targets; do
  start=$(date +%s.%N)
  if out=$(SRGNAV_FUZZ_CASES=$cases cargo test --release --quiet --test fuzz -- --exact "$target" 2>&1); then
    outcome="no crash"
  else
    outcome="FAILED"
    status=1
    echo "$out" | grep -A20 "minimal failing input" | head -30
  fi
  end=$(date +%s.%N)
  printf '%-24s %9d executions  %7.1f s  %s\n' "$target" "$cases" "$(echo "$end - $start" | bc)" "$outcome"
done
exit $status
