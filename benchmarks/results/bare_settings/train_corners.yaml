# 80 fresh train-class entries at the envelope's corners (training.es.edge_entries(DEFAULT_DISTRIBUTION_NAME,
# 80, 1.0, seed=20261223)): every one at a corner of speed, carrier and swing; phases on the train class, so
# disjoint from every validation and test draw. terminal-entry evaluate SPEC --suite THIS_FILE
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 5.1384
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 0.0988
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 3.6052
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 2.8164
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 0.276
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 5.7848
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 0.716
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 1.3524
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 0.9444
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 4.4496
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 2.0272
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 3.6988
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 4.408
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 0.0332
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 4.52
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 2.6844
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 4.1776
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 6.0392
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 3.7988
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 3.93
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 2.1008
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 2.1976
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 5.5696
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 4.6648
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 5.9236
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 1.1976
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 4.6812
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 1.1948
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 0.682
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 2.968
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 2.2708
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 2.5488
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 3.5664
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 0.694
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 2.7724
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 4.3872
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 2.9548
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 5.5972
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 2.6148
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 4.6468
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 1.892
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 1.0396
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 1.9988
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 3.5816
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 1.2728
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 0.7856
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 2.4348
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 5.7048
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 3.0452
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 5.4908
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 4.7664
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 1.5584
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 0.7608
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 5.1144
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 2.7556
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 6.2448
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 5.9836
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 2.98
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 0.6396
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 0.7704
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 0.9156
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 4.1784
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 0.4128
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 3.8848
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 3.7628
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 1.9412
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 4.3456
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 3.5768
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 5.482
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 0.1528
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 6.226
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 5.9452
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 4.996
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 5.684
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 3.7532
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 4.5396
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 0.6064
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 5.494
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 5.4452
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 0.3276
