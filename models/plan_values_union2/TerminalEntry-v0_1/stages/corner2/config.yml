# The second corner pool's labels (docs/training.md, "A second corner pool"): roll-in by the union refit on the
# 128 entries of configs/plan_values_corner_pool2.yaml, counterfactual loads as the corner run; its own fit is small
# (the samples are refitted with the others, benchmarks/union_plan_value_data.py then plan_values_refits.py):
#   terminal-entry plan-values --config THIS --seed 1 --workers 2 --out runs/plan_values/corner2
TerminalEntry-v0:
  distribution: envelope
  iterations: 1
  episodes: 128
  edge_episodes: 0
  edge_probability: 0.5
  label_every: 4
  lead: 10
  net_arch: [64]
  activation: relu
  ensemble: 1
  scale: 10.0
  floor: 0.1
  epochs: 5
  batch_size: 512
  learning_rate: 0.001
  weight_decay: 0.0
  min_gain: 0.0
  peak_margin: 0.0
  validation_episodes: 100
  block: 4
  train_suite: configs/plan_values_corner_pool2.yaml
  validation_suite: envelope/validation
  init_data: null
  init_policy: models/plan_values_union/TerminalEntry-v0_1/best
  load_inputs: false
  mass_input: true
  counterfactual_loads: range
