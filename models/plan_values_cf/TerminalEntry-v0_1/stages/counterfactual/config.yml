# probe (not chosen): the mass-input ensemble of mass_ensemble_rerun, one more iteration on the whole pool (the 200 train entries and the 200 edge entries) rolled in by its refit, every labelled state labelled again under the load range's ends (400 and 1200 kg; counterfactual_loads), init_data the re-run's stage-2 data
TerminalEntry-v0:
  distribution: envelope
  iterations: 5
  episodes: 400
  edge_episodes: 200
  edge_probability: 0.5
  label_every: 4
  lead: 10
  net_arch:
  - 256
  - 256
  activation: relu
  ensemble: 3
  scale: 10.0
  floor: 0.1
  epochs: 150
  batch_size: 512
  learning_rate: 0.001
  weight_decay: 0.0
  min_gain: 0.0
  peak_margin: 0.0
  validation_episodes: 100
  block: 4
  train_suite: envelope/train
  validation_suite: envelope/validation
  init_data: runs/plan_values/stage2/dataset.npz
  init_policy: null
  load_inputs: false
  mass_input: true
  counterfactual_loads: range
