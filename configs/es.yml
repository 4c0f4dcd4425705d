# Evolution strategies on the damper policy (terminal-entry es; training/es.py),
# keyed by the environment id like the Zoo files. Every key and its default:
# training/es.py, DEFAULTS; docs/training.md, "Evolution strategies".
TerminalEntry-v0:
  distribution: envelope        # train on envelope/train, select on envelope/validation
  generations: 250
  population: 32                # antithetic pairs: 64 candidates per generation
  episodes: 40                  # train entries per generation, the same for every candidate
  sigma: 0.1                    # perturbation std of every weight (normalized inputs)
  learning_rate: 0.03           # Adam
  weight_decay: 0.002           # every weight but the head's bias
  net_arch: [32]                # one tanh layer; the head is linear, clipped to [-1, 1]
  init_action: best-passive     # the head starts at the tuned passive coefficient
  eval_every: 10                # generations between validation evaluations (all 100 entries)
