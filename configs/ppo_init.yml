# PPO on TerminalEntry-v0, started at the best passive damper (RL Baselines3 Zoo
# format). Train with `terminal-entry train --algo ppo --config configs/ppo_init.yml
# --init-action best-passive`: the policy's mean action starts at the tuned
# constant coefficient (models/baselines/tuned.json) and explores around it
# (log_std_init -2: a factor of about 1.4 on the coefficient), with a smaller
# learning rate than configs/ppo.yml; gamma 0.999, so that the discounted return
# is the episode's objective (150-250 steps): with 0.995 the energy the trumpet
# takes out late in the entry counted 0.3-0.5 of the peak force's penalty
# earlier, and PPO traded one for the other (validation return fell from
# -0.625 at 250 k steps to -0.638 at 600 k). Everything else as configs/ppo.yml.
TerminalEntry-v0:
  n_envs: 16
  n_timesteps: !!float 2e6
  policy: 'MlpPolicy'
  normalize: true
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.95
  learning_rate: !!float 1e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-2.0)"
