# SAC on TerminalEntry-v0 started at best-passive (RL Baselines3 Zoo format):
# configs/sac.yml with the entropy coefficient starting at 0.01 instead of 1
# and learning_starts 256 instead of 2000. With --init-action the policy starts
# at the tuned constant, but configs/sac.yml's first updates leave it at once
# (-1.44 on validation at 5 k steps, back to -0.67 at 30 k): with an entropy
# coefficient of 1 against rewards of about 0.01 per step the actor's first
# objective is entropy, whose maximum is the middle of the squashed range (about
# 14 kN s/m). learning_starts 256 alone did not help (-1.45 at 5 k).
# Train with
#   terminal-entry train --algo sac --config configs/sac_init.yml \
#       --init-action best-passive --reward-baseline best-passive
TerminalEntry-v0:
  n_envs: 4
  n_timesteps: !!float 3e4
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 3e-4
  buffer_size: 200000
  batch_size: 256
  learning_starts: 256
  train_freq: 1
  gradient_steps: -1
  gamma: 0.99
  tau: 0.005
  ent_coef: 'auto_0.01'
  policy_kwargs: "dict(net_arch=[128, 128])"
