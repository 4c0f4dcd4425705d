# Learned plan values (terminal-entry plan-values; training/plan_values.py),
# keyed by the environment id like the Zoo files. Every key and its default:
# training/plan_values.py, DEFAULTS; docs/training.md, "Learning mpc's plan values".
TerminalEntry-v0:
  distribution: envelope        # train on envelope/train, select on envelope/validation
  iterations: 5                 # 0: the privileged expert's rollouts; then the policy's, relabelled
  episodes: 200                 # train entries per iteration, cycling through the pool (train suite, then edge entries)
  edge_episodes: 200            # extra train entries (training.es.edge_entries); the pool of 400 cycles: iterations 0, 2, 4 the suite, 1, 3 these
  edge_probability: 0.0         # 0: drawn uniformly from the distribution, phases of the train class (fresh entries)
  label_every: 4                # every 4th control step of the planning window is labelled
  lead: 10                      # the window opens 10 control steps before the mouth (mpc's)
  net_arch: [256, 256]
  activation: relu
  scale: 10.0                   # the targets (gain, peak rise / f_ref) times 10 for the fit
  floor: 0.1                    # gains clipped below at -0.1, rises at +-0.1 rise units (5 kN)
  rise_unit: null               # the force one unit of a rise target is [N]; null: the plant's f_ref, 50 kN
  epochs: 150
  batch_size: 512
  learning_rate: !!float 1e-3   # Adam, cosine-annealed to 0
  weight_decay: 0.0
  min_gain: 0.0                 # acting: a plan must be predicted to gain more than this
  peak_margin: 0.0              # acting: ... and to raise the peak contact force by at most this [N]
  load_inputs: false            # true: the network also reads mpc's online load estimate (agents/plan_values.py)
  mass_input: false             # true: it also reads the carrier mass (trained on the true one, asked under mpc's check loads)
  counterfactual_loads: null    # with mass_input: every labelled state labelled again under these carriers [kg] (range: the load range's ends)
  init_policy: null             # a plans folder that rolls iteration 0 out instead of the privileged expert
  validation_episodes: 100      # all of envelope/validation
  block: 4                      # entries per collection job
