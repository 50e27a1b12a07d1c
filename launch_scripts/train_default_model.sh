#!/usr/bin/env bash
# Rebuilds models/default_model.json, the model shipped for the node and the demo: trained on
# 40 generated houses (seeds 1-40, the home layout) with the default settings, then tuned on them
# (srgnav tune). Training and tuning are seeded, so the same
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
# learned on the same training houses under the typical detector, as launch_scripts/results.sh
# learns them: the stop's verification first (every policy's), then srgnav's choice and the
# semantics-blind baselines' parameters with the same budget
$srgnav tune --model models/default_model.json --scenes "$work/houses" --verification --detector typical
for policy in srgnav frontier nearest-frontier; do
  $srgnav tune --model models/default_model.json --scenes "$work/houses" --policy "$policy" --detector typical
done
