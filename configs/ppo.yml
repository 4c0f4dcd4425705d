# PPO on TerminalEntry-v0 (RL Baselines3 Zoo format: keyed by the environment id).
# Episodes are 150-250 control steps (10 ms); the return is O(1) and arrives mostly
# during contact, so gamma is 0.995 (a horizon of about one episode) and the
# reward is normalized (VecNormalize). 16 native rows x 256 steps = 4096 per update.
TerminalEntry-v0:
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: true
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-0.5)"
