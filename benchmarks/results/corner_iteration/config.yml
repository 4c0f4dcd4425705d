# The corner iteration (docs/training.md, "A corner iteration"): the counterfactual stage's settings, init_data that run's data
# (runs/plan_values/mass_cf/dataset.npz, 64 786 samples: its refit is learned, bit for bit), the pool the 128 large-swing
# face entries of configs/plan_values_corner_pool.yaml (benchmarks/corner_pool.py), two more iterations (5, 6) on them:
#   terminal-entry plan-values --config THIS --seed 1 --workers 2 --out runs/plan_values/corner
# (run here as --iterations 6, then --resume runs/plan_values/corner --iterations 7: the same numbers as one run)
TerminalEntry-v0:
  distribution: envelope
  iterations: 7
  episodes: 128
  edge_episodes: 0
  edge_probability: 0.5
  label_every: 4
  lead: 10
  net_arch:
  - 256
  - 256
  activation: relu
  ensemble: 3
  scale: 10.0
  floor: 0.1
  epochs: 150
  batch_size: 512
  learning_rate: 0.001
  weight_decay: 0.0
  min_gain: 0.0
  peak_margin: 0.0
  validation_episodes: 100
  block: 4
  train_suite: configs/plan_values_corner_pool.yaml
  validation_suite: envelope/validation
  init_data: runs/plan_values/mass_cf/dataset.npz
  init_policy: null
  load_inputs: false
  mass_input: true
  counterfactual_loads: range
