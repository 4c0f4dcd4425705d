# A2C on TerminalEntry-v0 (RL Baselines3 Zoo format). 16 rows x 16 steps per update.
TerminalEntry-v0:
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: true
  n_steps: 16
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_rms_prop: true
  normalize_advantage: false
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-0.5)"
