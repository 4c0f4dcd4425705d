# PPO on TerminalEntry-v0 started at the best passive damper, for a fine search
# around it (RL Baselines3 Zoo format). Train with
#   terminal-entry train --algo ppo --config configs/ppo_init.yml \
#       --init-action best-passive --reward-baseline best-passive
# --init-action: the policy's mean action starts at the tuned constant
# coefficient (models/baselines/tuned.json); log_std_init -2 explores around it
# by a factor of about 1.4 on the coefficient. --reward-baseline: the reward
# minus the best passive damper's on the same scenario (training/baseline_reward.py),
# which takes the scenario-to-scenario spread out of the advantages. gamma 0.999
# and gae_lambda 1.0: the return the advantages estimate is the episode's
# objective (150-250 steps), not a 20-step GAE horizon leaning on a critic that
# cannot see the carrier mass. Learning rate 1e-4 decaying linearly to 0. The
# run's best validation checkpoint is the one exported to models/ (docs/training.md).
TerminalEntry-v0:
  n_envs: 16
  n_timesteps: !!float 4e5
  policy: 'MlpPolicy'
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
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-2.0)"
