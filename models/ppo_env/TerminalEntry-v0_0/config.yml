TerminalEntry-v0:
  n_envs: 16
  n_timesteps: 400000
  policy: MlpPolicy
  normalize: true
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 1.0
  learning_rate: lin_1e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-2.0)
