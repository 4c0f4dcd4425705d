# probe (not chosen): stage 3's data refitted with the carrier mass as an input (mass_input), one network, no new iteration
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
  ensemble: 1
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
  init_data: runs/plan_values/stage3/dataset.npz
  init_policy: null
  load_inputs: false
  mass_input: true
