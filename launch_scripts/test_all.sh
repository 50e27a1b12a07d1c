#!/usr/bin/env bash
# Runs every test: the Rust unit, integration and doc tests (release build, shared with the demo
# and the node), with the benchmarks compiled and run once each as a check. Ends with one
# summary line: "tests: N passed, N failed".
set -uo pipefail
cd "$(dirname "$0")/.."
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
cargo test --release --all-targets 2>&1 | tee -a "$log" || status=1
cargo test --release --doc 2>&1 | tee -a "$log" || status=1
summary=$(awk '/^test result:/ { for (i = 1; i <= NF; i++) { if ($i ~ /^passed;?$/) p += $(i-1); if ($i ~ /^failed;?$/) f += $(i-1) } }
  END { printf "%d passed, %d failed", p, f }' "$log")
echo "tests: $summary"
exit $status
