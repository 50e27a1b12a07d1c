#!/usr/bin/env bash
# Train a model on a folder of scene files (generated houses, or Matterport3D scenes from
# `srgnav import-mp3d --scans ...`): trajectories, SRG, the GCN, then srgnav's choice tuned on
# the same scenes. Arguments after the two folders go to `srgnav train`, e.g. `--epochs 50`;
# TUNE_EPISODES (default 20) sets the episodes per scene the tuning runs.
#   bash launch_scripts/train_on_scenes.sh SCENES_DIR OUT_DIR [srgnav train options...]
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 SCENES_DIR OUT_DIR [srgnav train options...]" >&2
  exit 2
fi
scenes=$1
out=$2
shift 2
# Paths are taken as given, relative to where the script is called, so resolve srgnav from the
# checkout instead of changing directory.
root="$(cd "$(dirname "$0")/.." && pwd)"
(cd "$root" && cargo build --release --quiet --bin srgnav)
srgnav="$root/target/release/srgnav"
mkdir -p "$out"
$srgnav trajectories --scenes "$scenes" -o "$out/trajectories.jsonl"
$srgnav srg --scenes "$scenes" --trajectories "$out/trajectories.jsonl" -o "$out/srg.json"
$srgnav train --srg "$out/srg.json" --trajectories "$out/trajectories.jsonl" -o "$out/model.json" \
  --loss-csv "$out/loss.csv" --quiet "$@"
$srgnav tune --model "$out/model.json" --scenes "$scenes" --episodes-per-scene "${TUNE_EPISODES:-20}" > "$out/tune.md"
echo "model: $out/model.json (tuned: $(tail -2 "$out/tune.md" | head -1))"
