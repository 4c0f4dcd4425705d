# Learned plan values (terminal-entry plan-values; training/plan_values.py),
# keyed by the environment id like the Zoo files. Every key and its default:
# training/plan_values.py, DEFAULTS; docs/training.md, "Learning mpc's plan values".
TerminalEntry-v0:
  distribution: envelope        # train on envelope/train, select on envelope/validation
  iterations: 4                 # 0: the privileged expert's rollouts; then the policy's, relabelled
  episodes: 200                 # train entries per iteration (all 200 of envelope/train)
  edge_episodes: 0              # extra train entries at the envelope's faces (training.es.edge_entries)
  label_every: 4                # every 4th control step of the planning window is labelled
  lead: 10                      # the window opens 10 control steps before the mouth (mpc's)
  net_arch: [256, 256]
  activation: relu
  scale: 10.0                   # the targets (gain, peak rise / f_ref) times 10 for the fit
  epochs: 150
  batch_size: 512
  learning_rate: !!float 1e-3   # Adam, cosine-annealed to 0
  weight_decay: 0.0
  min_gain: 0.0                 # acting: a plan must be predicted to gain more than this
  peak_margin: 0.0              # acting: ... and to raise the peak contact force by at most this [N]
  validation_episodes: 100      # all of envelope/validation
  block: 4                      # entries per collection job
