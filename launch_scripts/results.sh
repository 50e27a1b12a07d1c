#!/usr/bin/env bash
# Reproduces docs/results.md: trains on generated houses (and, with the Matterport3D data in
# ../shared/data/mp3d or $SRGNAV_MP3D_DIR, also with 17DRP5sb8fy's own trajectories), then
# runs the evaluation plan. Takes a few minutes after the first build.
set -euo pipefail
cd "$(dirname "$0")/.."
out=runs/results
mp3d=${SRGNAV_MP3D_DIR:-../shared/data/mp3d}
hm3d=${SRGNAV_HM3DSEM_DIR:-../shared/data/hm3dsem}
mkdir -p "$out"
# SRGNAV_BIN: a srgnav already built, so that building while this runs changes nothing
if [ -n "${SRGNAV_BIN:-}" ]; then
  srgnav=$SRGNAV_BIN
else
  cargo build --release --quiet
  srgnav=target/release/srgnav
fi

# training and held-out houses of the home layout; held-out houses of the hub layout, the
# generator of earlier results, to test on houses laid out unlike the training ones
rm -rf "$out/train_houses" "$out/test_houses" "$out/test_hub_houses"
$srgnav generate --seed 1 --count 40 --out-dir "$out/train_houses"
$srgnav generate --seed 100000 --count 10 --out-dir "$out/test_houses"
$srgnav generate --layout hub --seed 100000 --count 10 --out-dir "$out/test_hub_houses"
$srgnav trajectories --scenes "$out/train_houses" -o "$out/train_trajectories.jsonl"
$srgnav srg --scenes "$out/train_houses" --trajectories "$out/train_trajectories.jsonl" -o "$out/srg_generated.json"
$srgnav train --quiet --srg "$out/srg_generated.json" --trajectories "$out/train_trajectories.jsonl" \
  -o "$out/model_generated.json" --loss-csv "$out/loss_generated.csv" --loss-png "$out/loss_generated.png"
# the stop's verification, srgnav's choice and the baselines' parameters: learned on the
# training houses only (launch_scripts/recipes.sh, shared with train_default_model.sh)
. launch_scripts/recipes.sh
tune_all "$out/model_generated.json" "$out/train_houses" | tee "$out/tune_generated.md"
$srgnav train-rcn --quiet --scenes "$out/train_houses" -o "$out/rcn_generated.json"

plan=config/evaluation_generated.yaml
if [ -f "$mp3d/17DRP5sb8fy.house" ] && [ -f "$hm3d/HM3DSem-v0.2-statistics.zip" ]; then
  # HM3DSem's scanned homes (names mapped over the category mapping 17DRP5sb8fy.house lists),
  # split by home, 80% to train and 20% held out (seed 1): test houses holding what the
  # held-out homes' regions hold; training houses holding what the training homes' hold
  import_homes "$hm3d/HM3DSem-v0.2-statistics.zip" "$mp3d/17DRP5sb8fy.house" runs/hm3d/homes.json
  rm -rf "$out/test_real_houses"
  $srgnav generate --seed 100000 --count 10 --contents runs/hm3d/homes.json --contents-part held-out --out-dir "$out/test_real_houses"
  # the model learned from real homes (their counts, and houses of their contents for paths
  # and tuning); then the same with the generated houses added, to see if they help
  learn_from_homes runs/hm3d/homes.json "$out" "$out/model_hm3d.json" | tee "$out/tune_hm3d.md"
  learn_from_homes runs/hm3d/homes.json "$out" "$out/model_hm3d_generated.json" "$out/train_houses" "$out/train_trajectories.jsonl" \
    | tee "$out/tune_hm3d_generated.md"

  mkdir -p "$out/mp3d"
  $srgnav import-mp3d --house "$mp3d/17DRP5sb8fy.house" --connectivity "$mp3d/17DRP5sb8fy_connectivity.json" \
    -o "$out/mp3d/17DRP5sb8fy.json"
  $srgnav trajectories --scenes "$out/mp3d/17DRP5sb8fy.json" --all-starts -o "$out/mp3d_trajectories.jsonl"
  cat "$out/train_trajectories.jsonl" "$out/mp3d_trajectories.jsonl" > "$out/train_mp3d_trajectories.jsonl"
  $srgnav srg --scenes "$out/train_houses" "$out/mp3d/17DRP5sb8fy.json" \
    --trajectories "$out/train_mp3d_trajectories.jsonl" -o "$out/srg_generated_mp3d.json"
  $srgnav train --quiet --srg "$out/srg_generated_mp3d.json" --trajectories "$out/train_mp3d_trajectories.jsonl" \
    -o "$out/model_generated_mp3d.json"
  tune_all "$out/model_generated_mp3d.json" "$out/train_houses" | tee "$out/tune_generated_mp3d.md"
  $srgnav train-rcn --quiet --scenes "$out/train_houses" "$out/mp3d/17DRP5sb8fy.json" -o "$out/rcn_generated_mp3d.json"
  plan=config/evaluation.yaml
else
  echo "no Matterport3D data at $mp3d or no HM3DSem statistics at $hm3d: evaluating on generated houses only"
fi
$srgnav eval --plan "$plan" --report docs/results.md --figures docs/results --work-dir "$out/eval"
