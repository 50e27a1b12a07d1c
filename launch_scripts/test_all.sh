#!/usr/bin/env bash
# Runs every test: the Rust unit, integration and doc tests (release build, shared with the demo
# and the node; the benchmarks are compiled and run once each as a check), then the Python tests
# with real rclpy against the real node. Ends with one summary line: "tests: N passed, N failed".
set -uo pipefail
cd "$(dirname "$0")/.."
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
# style and lints first: cheap, and they say what to fix before the long run
cargo fmt --check 2>&1 | tee -a "$log" || { echo "cargo fmt --check: run cargo fmt"; status=1; }
cargo clippy --release --all-targets --quiet -- -D warnings 2>&1 | tee -a "$log" || status=1
cargo test --release --all-targets --no-fail-fast 2>&1 | tee -a "$log" || status=1
cargo test --release --doc 2>&1 | tee -a "$log" || status=1
# DDS security (SROS2): the node and its peers built with the sros2 feature, in a target dir of
# their own, so that the plain node the Python tests run is not replaced
sros2=(--release --no-default-features --features sros2)
CARGO_TARGET_DIR=target/sros2 cargo clippy "${sros2[@]}" --lib --bins --test sros2 --quiet -- -D warnings 2>&1 | tee -a "$log" || status=1
CARGO_TARGET_DIR=target/sros2 cargo test "${sros2[@]}" --test sros2 2>&1 | tee -a "$log" || status=1
# the Python tests run the release binaries and the benchmark harness
cargo build --release --quiet --bins --examples 2>&1 | tee -a "$log" || status=1
# the node as a robot would build it: no burn, no plotting, no CLI; the Python tests then run
# this very binary
bash launch_scripts/build_node.sh 2>&1 | tee -a "$log" || status=1
if bash launch_scripts/setup_ros_python.sh; then
  # shellcheck disable=SC1090
  (set +u; . "$(bash launch_scripts/setup_ros_python.sh --print-env)" && "$SRGNAV_PYTHON" -m pytest sim/tests -q -p no:cacheprovider) 2>&1 | tee -a "$log" || status=1
else
  echo "could not set up rclpy for the Python tests"
  status=1
fi
summary=$(awk '
  /^test result:/ { for (i = 1; i <= NF; i++) { if ($i ~ /^passed;?$/) p += $(i-1); if ($i ~ /^failed;?$/) f += $(i-1) } }
  /^[0-9]+ (passed|failed)/ { for (i = 1; i <= NF; i++) { if ($i ~ /^passed,?$/) p += $(i-1); if ($i ~ /^failed,?$/) f += $(i-1) } }
  END { printf "%d passed, %d failed", p, f }' "$log")
echo "tests: $summary"
exit $status
