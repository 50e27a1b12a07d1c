#!/usr/bin/env bash
# Rebuilds models/default_model.json, the model shipped for the node and the demo: model `hm3d`
# of docs/results.md, made by the very commands and paths launch_scripts/results.sh makes it
# with (launch_scripts/recipes.sh, learn_from_homes, into runs/results; do not run the two at
# once), then copied:
# learned from HM3DSem's 145 training homes (their includes and co-occurrence, and the paths of
# 40 houses holding what their regions hold), then tuned on those houses. It needs the HM3DSem
# statistics ($SRGNAV_HM3DSEM_DIR, default ../shared/data/hm3dsem) and a Matterport .house file
# for the category mapping ($SRGNAV_MP3D_DIR, default ../shared/data/mp3d); without them it
# learns from 40 generated houses instead, and says so. Training and tuning are seeded, so the
# same build and data give the same file.
set -euo pipefail
cd "$(dirname "$0")/.."
mp3d=${SRGNAV_MP3D_DIR:-../shared/data/mp3d}
hm3d=${SRGNAV_HM3DSEM_DIR:-../shared/data/hm3dsem}
work=runs/default_model
mkdir -p models
cargo build --release --quiet
srgnav=target/release/srgnav
. launch_scripts/recipes.sh
if [ -f "$mp3d/17DRP5sb8fy.house" ] && [ -f "$hm3d/HM3DSem-v0.2-statistics.zip" ]; then
  # 17DRP5sb8fy.house gives Matterport's category mapping (names) only, none of its contents
  import_homes "$hm3d/HM3DSem-v0.2-statistics.zip" "$mp3d/17DRP5sb8fy.house" runs/hm3d/homes.json
  mkdir -p runs/results
  learn_from_homes runs/hm3d/homes.json runs/results runs/results/model_hm3d.json
  cp runs/results/model_hm3d.json models/default_model.json
else
  echo "no HM3DSem statistics at $hm3d or no .house file at $mp3d: learning from generated houses only" >&2
  mkdir -p "$work"
  rm -rf "$work/houses"
  $srgnav generate --seed 1 --count 40 --out-dir "$work/houses"
  $srgnav trajectories --scenes "$work/houses" -o "$work/trajectories.jsonl"
  $srgnav srg --scenes "$work/houses" --trajectories "$work/trajectories.jsonl" -o "$work/srg.json"
  $srgnav train --quiet --srg "$work/srg.json" --trajectories "$work/trajectories.jsonl" -o models/default_model.json
  tune_all models/default_model.json "$work/houses"
fi
