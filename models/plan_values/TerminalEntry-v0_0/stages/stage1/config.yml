# stage 1 as run (written by the run; floor added to say what the code did then)
TerminalEntry-v0:
  distribution: envelope
  iterations: 4
  episodes: 200
  edge_episodes: 0
  label_every: 4
  lead: 10
  net_arch:
  - 256
  - 256
  activation: relu
  scale: 10.0
  floor: 1.0e+9                 # added here: stage 1 ran before floor existed (no clipping)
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
