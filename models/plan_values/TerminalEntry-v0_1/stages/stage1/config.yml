# stage 1 as run (written by the run; stopped after iteration 0: its load-input fit scored below the observation alone, stage 2 refits its data without)
TerminalEntry-v0:
  distribution: envelope
  iterations: 3
  episodes: 200
  edge_episodes: 200
  edge_probability: 0.5
  label_every: 4
  lead: 10
  net_arch:
  - 256
  - 256
  activation: relu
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
  init_data: null
  init_policy: models/plan_values/TerminalEntry-v0_0/best
  load_inputs: true
