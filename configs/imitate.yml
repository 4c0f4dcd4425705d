# DAgger with the mpc expert (terminal-entry imitate; training/imitate.py),
# keyed by the environment id like the Zoo files. Every key and its default:
# training/imitate.py, DEFAULTS; docs/training.md, "Imitating mpc".
TerminalEntry-v0:
  distribution: envelope        # train on envelope/train, score on envelope/validation (the default's draws since issue 12)
  expert: mpc                   # its carrier range: the distribution's (400 to 1200 kg on envelope)
  iterations: 3                 # 0: the expert's own rollouts; then the policy's, relabelled
  episodes: 25                  # new envelope/train entries per iteration (cycling through the 200)
  beta: 0.0                     # iteration i >= 1: the expert plays a step with probability beta ** i
  passive_weight: 0.25          # loss weight outside the planning window (the command has ~no effect there)
  episode_balance: false        # true: every episode weighs the same (else every window step)
  action: discrete:21           # the policy's head: discrete:K (cross entropy; 21 holds mpc's six levels, both ends and best-passive's 0.908 as 0.900) or continuous (MSE)
  net_arch: [64, 64]
  log_std_init: -2.0            # only for a later RL fine-tuning
  init_action: null             # continuous head only: best-passive starts its mean there
  epochs: 60
  batch_size: 256
  learning_rate: !!float 1e-3
  weight_decay: 0.0
  validation_episodes: 30       # the first 30 of envelope/validation
  block: 4                      # entries per collection batch (the unit of parallel work)
