#!/usr/bin/env bash
# Runs every test: the Rust unit and integration tests (release build, shared with the demo and
# the node), including a compile-and-run-once check of the benchmarks.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release --all-targets
cargo test --release --doc
