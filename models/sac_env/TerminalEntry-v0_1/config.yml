TerminalEntry-v0:
  n_envs: 4
  n_timesteps: 30000
  policy: MlpPolicy
  normalize: true
  learning_rate: 0.0003
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  train_freq: 1
  gradient_steps: -1
  gamma: 0.99
  tau: 0.005
  ent_coef: auto
  policy_kwargs: dict(net_arch=[128, 128])
