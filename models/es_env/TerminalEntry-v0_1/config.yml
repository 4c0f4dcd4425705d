TerminalEntry-v0:
  distribution: envelope
  generations: 250
  population: 32
  episodes: 40
  sigma: 0.1
  learning_rate: 0.03
  weight_decay: 0.002
  net_arch:
  - 32
  init_action: best-passive
  eval_every: 10
  train_suite: envelope/train
  validation_suite: envelope/validation
