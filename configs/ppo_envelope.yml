# PPO on TerminalEntry-v0 over the operating envelope (the default
# distribution since issue 12), started at best-passive like configs/ppo_init.yml
# but exploring wider: on the envelope the best constant itself moves with the
# line speed (scheduled-passive's table: about 50 kN s/m below 3 m/s against
# best-passive's 142 kN s/m), a shift of -0.4 in action units, three of
# ppo_init's exploration widths. log_std_init -1.5 (std 0.22, a factor of
# about 1.8 on the coefficient), learning rate 3e-4 decaying to 0, 800 k steps.
# Train with
#   terminal-entry train --algo ppo --config configs/ppo_envelope.yml \
#       --init-action best-passive --reward-baseline best-passive
TerminalEntry-v0:
  n_envs: 16
  n_timesteps: !!float 8e5
  policy: 'MlpPolicy'
  normalize: true
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 1.0
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.5)"
