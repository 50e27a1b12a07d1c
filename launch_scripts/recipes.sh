# The learning recipes that launch_scripts/results.sh and train_default_model.sh share, so
# that the shipped model is made exactly as the evaluated one. Source it with $srgnav set to
# the srgnav binary; every step prints what it made.

# tune_all MODEL SCENES: on the training SCENES only, under the report's headline detector,
# the stop's verification first (every policy's), then srgnav's choice and the
# semantics-blind baselines' parameters with the same budget.
tune_all() {
  $srgnav tune --model "$1" --scenes "$2" --verification --detector typical
  for policy in srgnav frontier nearest-frontier; do
    $srgnav tune --model "$1" --scenes "$2" --policy "$policy" --detector typical
  done
}

# import_homes STATISTICS_ZIP CATEGORY_MAPPING HOMES: HM3DSem's per-region statistics, names
# mapped onto the model's classes (config/hm3dsem_names.yaml, then the Matterport category
# mapping a .house file lists).
import_homes() {
  mkdir -p "$(dirname "$3")"
  $srgnav import-hm3dsem --statistics "$1" --category-mapping "$2" -o "$3"
}

# learn_from_homes HOMES WORK MODEL [EXTRA_SCENES EXTRA_TRAJECTORIES]: a model learned from the
# training part of the homes' seeded split (seed 1, 20% held out): their includes and
# co-occurrence, and the paths of 40 houses holding what their regions hold (WORK/
# train_real_houses), tuned on those houses. The houses give paths only, as their rooms hold
# the regions the homes' counts already have (a layout class HM3DSem does not label, such as a
# closet, holds an unlabelled region's contents, and is known from paths only). With EXTRA_SCENES and their trajectories, those
# are counted too (the paths of both trained on); tuning stays on the homes' houses.
learn_from_homes() {
  local homes=$1 work=$2 model=$3 extra_scenes=${4:-} extra_trajectories=${5:-}
  local houses=$work/train_real_houses trajectories=$work/train_real_trajectories.jsonl
  rm -rf "$houses"
  $srgnav generate --seed 1 --count 40 --contents "$homes" --contents-part train --out-dir "$houses"
  $srgnav trajectories --scenes "$houses" -o "$trajectories"
  local scenes=() paths=$trajectories srg=${model%.json}_srg.json
  if [ -n "$extra_scenes" ]; then
    scenes=(--scenes "$extra_scenes")
    paths=${model%.json}_trajectories.jsonl
    cat "$trajectories" "$extra_trajectories" > "$paths"
  fi
  $srgnav srg ${scenes[@]+"${scenes[@]}"} --trajectories "$paths" --homes "$homes" --homes-part train -o "$srg"
  $srgnav train --quiet --srg "$srg" --trajectories "$paths" -o "$model"
  tune_all "$model" "$houses"
}
