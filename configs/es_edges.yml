# Evolution strategies, second stage (terminal-entry es --config configs/es_edges.yml
# --init-from models/es_env/TerminalEntry-v0_K/model.zip): the first stage's
# policies (configs/es.yml, 250 generations) go on for 100 generations on a train
# pool that adds 200 entries pushed to the envelope's faces (training/es.py,
# edge_entries), where the first stage extrapolated. Every other key as es.yml.
TerminalEntry-v0:
  distribution: envelope
  generations: 100
  population: 32
  episodes: 40
  sigma: 0.1
  learning_rate: 0.03
  weight_decay: 0.002
  net_arch: [32]
  init_action: best-passive     # the reference line of the progress and the status
  eval_every: 10
  edge_episodes: 200
  edge_probability: 0.5
