# The evaluation behind docs/results.md (`launch_scripts/results.sh` makes the inputs, then
# runs `srgnav eval --plan config/evaluation.yaml`).
version: 1
episodes_per_scene: 100
seed: 1
# the headline detector, as a robot's errs (config/detector.yaml), and the perfect one beside it
detector: typical
also_under: [exact]
models:
  generated: runs/results/model_generated.json
  generated+17DRP5sb8fy: runs/results/model_generated_mp3d.json
  # learned from HM3DSem's 145 training homes: their includes and co-occurrence, and the paths of
  # 40 houses holding what their regions hold, tuned on those houses (launch_scripts/results.sh)
  hm3d: runs/results/model_hm3d.json
  # the same with the 40 generated houses' counts and paths added
  hm3d+generated: runs/results/model_hm3d_generated.json
rcn:
  generated: runs/results/rcn_generated.json
  generated+17DRP5sb8fy: runs/results/rcn_generated_mp3d.json
splits:
  - name: held-out generated houses
    scenes: [runs/results/test_houses]
    models: [generated]
    aims:  # issue 21's: at least the best semantics-blind policy's SPL + 0.05, paired
      - { versus: nearest-frontier, min_gain: 0.05 }
      - { versus: frontier, min_gain: 0.05 }
      - { versus: paper }
  - name: held-out hub houses (the earlier generator)
    scenes: [runs/results/test_hub_houses]
    models: [generated]
  # generated layouts whose rooms hold what the 36 held-out HM3DSem homes' regions hold
  # (srgnav generate --contents): real in what they hold, unseen by training
  - name: held-out houses with HM3D contents
    scenes: [runs/results/test_real_houses]
    # the model learned from real homes first: the aims and the headroom judge it
    models: [hm3d, hm3d+generated, generated]
    aims:  # issue 22's: at least nearest-frontier's SPL + 0.03, paired
      - { versus: nearest-frontier, min_gain: 0.03 }
  - name: Matterport3D 17DRP5sb8fy
    scenes: [runs/results/mp3d/17DRP5sb8fy.json]
    models: [hm3d, generated, generated+17DRP5sb8fy]
    seen_in_training: [generated+17DRP5sb8fy]
    aims:  # issue 21's: not worse than the best semantics-blind policy; issue 22's: + 0.03
      - { versus: nearest-frontier, not_worse: true }
      - { versus: frontier, not_worse: true }
      - { versus: nearest-frontier, min_gain: 0.03 }
    paper:
      label: "paper, SRG (Matterport3D simulator, not ours)"
      success: 0.864
      spl: 0.609
      soft_spl: 0.622
      dts: 0.52
ablation:
  split: held-out generated houses
  model: generated
  max_distance: [7, 10]
  k: [4, 5, 7]
  estimation_scope: [memory, frame]
estimation_cost:
  model: generated
  train_scenes: [runs/results/train_houses]
  test_scenes: [runs/results/test_houses]
  quality_sets:
    Matterport3D 17DRP5sb8fy: [runs/results/mp3d/17DRP5sb8fy.json]
# estimation on the regions of the 36 HM3DSem homes the seeded split holds out
home_regions:
  homes: runs/hm3d/homes.json
  split_seed: 1
  held_out_share: 0.2
  models: [generated, hm3d, hm3d+generated]
