# SAC on TerminalEntry-v0 (RL Baselines3 Zoo format). Off-policy: 4 rows, one
# gradient step per transition (gradient_steps -1 with train_freq 1: as many
# gradient steps as transitions collected). The gradient steps dominate the wall
# time on CPU, hence the moderate network.
TerminalEntry-v0:
  n_envs: 4
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 3e-4
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  train_freq: 1
  gradient_steps: -1
  gamma: 0.99
  tau: 0.005
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[128, 128])"
