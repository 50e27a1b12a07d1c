#!/usr/bin/env bash
# Runs every test: the Rust unit, integration and doc tests (release build, shared with the demo
# and the node; the benchmarks are compiled and run once each as a check), then the Python tests
# with real rclpy and the upstream ROS 2 clients against the real node. Ends with one summary
# line: "tests: N passed, N failed", after the minutes each stage took.
#
# Every stage shares one cargo target dir: cargo keeps each feature set's artifacts apart in it,
# so the sros2 build and the node's own build recompile only the crates their features change,
# not the whole dependency tree again.
set -uo pipefail
cd "$(dirname "$0")/.."
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
started=$(date +%s)
stages=()
stage() { # name, then the command; its output is logged, its time kept
  local name=$1 t0
  shift
  t0=$(date +%s)
  "$@" 2>&1 | tee -a "$log"
  local rc=${PIPESTATUS[0]}
  stages+=("$(awk -v n="$name" -v s=$(($(date +%s) - t0)) 'BEGIN { printf "%-18s %5.1f min", n, s / 60 }')")
  [ "$rc" = 0 ] || status=1
}

# what the sros2 feature needs (it links OpenSSL; its test makes a keystore with openssl):
# installed when this machine lets us, else said now, not after half an hour
if ! pkg-config --exists openssl 2>/dev/null || ! command -v openssl > /dev/null; then
  echo "== the sros2 checks need libssl-dev, pkg-config and openssl: installing them"
  sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo -n"
  { $sudo apt-get install -y -q libssl-dev pkg-config openssl > /dev/null 2>&1 \
    || { $sudo apt-get update -q > /dev/null 2>&1 && $sudo apt-get install -y -q libssl-dev pkg-config openssl > /dev/null 2>&1; }; } \
    || echo "== could not install them (apt-get install libssl-dev pkg-config openssl): the sros2 checks will fail"
fi

# style and lints first: cheap, and they say what to fix before the long run
stage "cargo fmt" cargo fmt --check || true
grep -q "^Diff in" "$log" && echo "cargo fmt --check: run cargo fmt"
stage "clippy" cargo clippy --release --all-targets --quiet -- -D warnings
stage "rust tests" cargo test --release --all-targets --no-fail-fast
stage "doc tests" cargo test --release --doc
# DDS security (SROS2): the node and its peers built with the sros2 feature
sros2=(--release --no-default-features --features sros2)
stage "sros2 clippy" cargo clippy "${sros2[@]}" --lib --bins --test sros2 --quiet -- -D warnings
stage "sros2 tests" cargo test "${sros2[@]}" --test sros2
# the Python tests run the release binaries and the benchmark harness
stage "release binaries" cargo build --release --quiet --bins --examples
# the node as a robot would build it: no burn, no plotting, no CLI; the Python tests then run
# this very binary (built last: each build above put its own srgnav_node in target/release)
stage "node alone" bash launch_scripts/build_node.sh
if bash launch_scripts/setup_ros_python.sh 2>&1 | tee -a "$log"; then
  python_tests() {
    # shellcheck disable=SC1090
    (set +u; . "$(bash launch_scripts/setup_ros_python.sh --print-env)" && "$SRGNAV_PYTHON" -m pytest sim/tests -q -p no:cacheprovider)
  }
  stage "python tests" python_tests
else
  echo "could not set up rclpy for the Python tests"
  status=1
fi
summary=$(awk '
  /^test result:/ { for (i = 1; i <= NF; i++) { if ($i ~ /^passed;?$/) p += $(i-1); if ($i ~ /^failed;?$/) f += $(i-1) } }
  /^[0-9]+ (passed|failed)/ { for (i = 1; i <= NF; i++) { if ($i ~ /^passed,?$/) p += $(i-1); if ($i ~ /^failed,?$/) f += $(i-1) } }
  END { printf "%d passed, %d failed", p, f }' "$log")
printf '%s\n' "${stages[@]}"
awk -v s=$(($(date +%s) - started)) 'BEGIN { printf "%-18s %5.1f min\n", "all", s / 60 }'
echo "tests: $summary"
exit $status
