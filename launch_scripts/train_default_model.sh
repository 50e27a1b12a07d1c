#!/usr/bin/env bash
# Rebuilds models/default_model.json, the model shipped for the node and the demo: trained on
# 40 generated houses (seeds 1-40, the home layout) with the default settings, then tuned on them
# (srgnav tune). Training is seeded, so the same
# build gives the same file.
set -euo pipefail
cd "$(dirname "$0")/.."
work=runs/default_model
mkdir -p "$work" models
cargo build --release --quiet
srgnav=target/release/srgnav
$srgnav generate --seed 1 --count 40 --out-dir "$work/houses"
$srgnav trajectories --scenes "$work/houses" -o "$work/trajectories.jsonl"
$srgnav srg --scenes "$work/houses" --trajectories "$work/trajectories.jsonl" -o "$work/srg.json"
$srgnav train --quiet --srg "$work/srg.json" --trajectories "$work/trajectories.jsonl" -o models/default_model.json
# srgnav's choice, learned on the same training houses
$srgnav tune --model models/default_model.json --scenes "$work/houses"
