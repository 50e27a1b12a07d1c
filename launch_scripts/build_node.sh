#!/usr/bin/env bash
# Builds srgnav_node alone, the way a robot needs it: `--no-default-features --features ros`,
# so neither burn (training), plotters nor the command-line tool's crates are compiled in.
# Fails if any of them is in the node's dependency tree.
set -euo pipefail
cd "$(dirname "$0")/.."
features=(--no-default-features --features ros)
cargo build --release --quiet "${features[@]}" --bin srgnav_node
for unwanted in burn plotters indicatif; do
  if cargo tree "${features[@]}" -e normal --prefix none 2>/dev/null | grep -q "^$unwanted v"; then
    echo "build_node: srgnav_node depends on $unwanted, which it must not" >&2
    exit 1
  fi
done
echo "build_node: target/release/srgnav_node built without burn, plotters or indicatif"
