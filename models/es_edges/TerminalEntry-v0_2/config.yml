TerminalEntry-v0:
  distribution: envelope
  generations: 100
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
  edge_episodes: 200
  edge_probability: 0.5
  init_from: models/es_env/TerminalEntry-v0_2/model.zip
  validation_suite: envelope/validation
