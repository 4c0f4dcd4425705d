# 80 fresh validation-class entries at the envelope's corners (training.es.edge_entries("envelope", 80, 1.0,
# seed=20261224, split="validation")): every one at a corner of speed, carrier and swing; phases on the validation
# class, so disjoint from every training entry and test draw and from the grid. terminal-entry evaluate SPEC --suite THIS_FILE
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 2.1478
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 0.603
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 5.4406
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 0.5878
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 3.0146
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 6.241
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 2.9194
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 0.1106
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 4.173
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 1.1806
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 0.5898
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 0.7998
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 1.1974
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 1.7206
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 0.9454
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 1.8754
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 3.1626
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 0.8914
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 5.0198
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 4.7618
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 0.1618
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 0.643
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 5.4482
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 4.7286
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 1.9842
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 6.1102
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 3.5018
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 1.5622
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 5.033
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 2.069
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 2.5354
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 5.5706
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 5.045
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 2.7794
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 1.6134
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 2.0526
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 2.5906
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 1.9538
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 5.5938
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 0.1034
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 0.3126
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 4.653
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 4.0534
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 6.133
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 3.9234
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 0.3758
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 5.6198
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 5.6174
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 5.4698
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 2.9938
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 0.6574
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 2.6614
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 4.3294
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 2.6638
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 3.1562
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 2.4718
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 5.103
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 4.6998
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 5.3626
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 3.5686
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 1.3394
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 1.059
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 2.0934
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 5.3506
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 4.0534
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 6.1622
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 0.7138
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 5.825
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 0.2518
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 4.087
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 3.4374
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 0.8014
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.25
  swing.phase: 1.9982
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 5.4942
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 3.8594
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.25
  swing.phase: 4.3622
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.0
  swing.phase: 2.599
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 2.553
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 6.0958
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.0
  swing.phase: 4.0562
