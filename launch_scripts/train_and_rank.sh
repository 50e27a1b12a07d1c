#!/usr/bin/env bash
# The knowledge core alone, no ROS: from an empty checkout to a model trained on generated houses, then one
# decision ("where is the sink?") on a frame of detections.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${RUNS:-runs/train_and_rank}
mkdir -p "$RUNS"
cargo build --release --quiet
srgnav=target/release/srgnav
$srgnav generate --seed 1 --count 40 --out-dir "$RUNS/houses"
$srgnav trajectories --scenes "$RUNS/houses" -o "$RUNS/trajectories.jsonl"
$srgnav srg --scenes "$RUNS/houses" --trajectories "$RUNS/trajectories.jsonl" -o "$RUNS/srg.json"
$srgnav train --srg "$RUNS/srg.json" --trajectories "$RUNS/trajectories.jsonl" -o "$RUNS/model.json" \
  --loss-csv "$RUNS/loss.csv" --loss-png "$RUNS/loss.png"
cat > "$RUNS/frame.json" <<'JSON'
{"detections": [
  {"label": "bed", "position": [0.0, 0.0, 0.5]},
  {"label": "cushion", "position": [0.6, 0.4, 0.6]},
  {"label": "chest_of_drawers", "position": [1.5, -0.5, 0.5]},
  {"label": "counter", "position": [14.0, 3.0, 0.9]},
  {"label": "appliances", "position": [14.5, 3.5, 0.9]},
  {"label": "cabinet", "position": [15.0, 2.5, 1.0]},
  {"label": "sofa", "position": [-13.0, 4.0, 0.4]},
  {"label": "tv_monitor", "position": [-13.5, 5.0, 0.7]},
  {"label": "cushion", "position": [-12.5, 4.5, 0.6]}
]}
JSON
$srgnav rank --model "$RUNS/model.json" --target sink --detections "$RUNS/frame.json" --summary
echo "loss curve: $RUNS/loss.png"
