# probe (not chosen): the mass_probe settings as an ensemble of three (exact member biases), refitted on a re-run of stages 1 and 2 (runs/plan_values/load1 with --iterations 1, then runs/plan_values/stage2 with --iterations 4: the same configs, not the same numbers, docs/training.md), no new iteration
TerminalEntry-v0:
  distribution: envelope
  iterations: 4
  episodes: 200
  edge_episodes: 200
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
  train_suite: envelope/train
  validation_suite: envelope/validation
  init_data: runs/plan_values/stage2/dataset.npz
  init_policy: null
  load_inputs: false
  mass_input: true
