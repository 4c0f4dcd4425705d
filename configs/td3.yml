# TD3 on TerminalEntry-v0 (RL Baselines3 Zoo format). Gaussian exploration noise
# (std 0.1 of the [-1, 1] action, i.e. about a factor 1.3 on the damper coefficient
# through the logarithmic action map).
TerminalEntry-v0:
  n_envs: 4
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 1e-3
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  train_freq: 1
  gradient_steps: -1
  gamma: 0.99
  tau: 0.005
  noise_type: 'normal'
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[128, 128])"
