- speed: 2.421
  vehicle.bodies.1.masses.0.mass: 1127.0
  swing.amplitude: 0.1251
  swing.phase: 4.0142
- speed: 2.057
  vehicle.bodies.1.masses.0.mass: 926.1
  swing.amplitude: 0.0585
  swing.phase: 1.5578
- speed: 5.444
  vehicle.bodies.1.masses.0.mass: 838.0
  swing.amplitude: 0.0983
  swing.phase: 4.4934
- speed: 2.781
  vehicle.bodies.1.masses.0.mass: 952.4
  swing.amplitude: 0.1061
  swing.phase: 6.127
- speed: 1.549
  vehicle.bodies.1.masses.0.mass: 855.2
  swing.amplitude: 0.0064
  swing.phase: 1.6874
- speed: 1.468
  vehicle.bodies.1.masses.0.mass: 944.5
  swing.amplitude: 0.2214
  swing.phase: 2.0574
- speed: 2.82
  vehicle.bodies.1.masses.0.mass: 891.4
  swing.amplitude: 0.0096
  swing.phase: 3.2698
- speed: 3.806
  vehicle.bodies.1.masses.0.mass: 1178.9
  swing.amplitude: 0.012
  swing.phase: 2.8162
- speed: 4.375
  vehicle.bodies.1.masses.0.mass: 935.6
  swing.amplitude: 0.0546
  swing.phase: 0.2774
- speed: 3.035
  vehicle.bodies.1.masses.0.mass: 972.0
  swing.amplitude: 0.0974
  swing.phase: 0.217
- speed: 6.374
  vehicle.bodies.1.masses.0.mass: 1087.3
  swing.amplitude: 0.1429
  swing.phase: 3.0082
- speed: 6.9
  vehicle.bodies.1.masses.0.mass: 1186.6
  swing.amplitude: 0.1716
  swing.phase: 4.6186
- speed: 4.293
  vehicle.bodies.1.masses.0.mass: 1003.9
  swing.amplitude: 0.2455
  swing.phase: 2.921
- speed: 4.158
  vehicle.bodies.1.masses.0.mass: 826.8
  swing.amplitude: 0.0494
  swing.phase: 2.699
- speed: 1.839
  vehicle.bodies.1.masses.0.mass: 1089.9
  swing.amplitude: 0.0614
  swing.phase: 0.7834
- speed: 6.73
  vehicle.bodies.1.masses.0.mass: 858.8
  swing.amplitude: 0.0729
  swing.phase: 4.4414
- speed: 5.188
  vehicle.bodies.1.masses.0.mass: 1013.0
  swing.amplitude: 0.2301
  swing.phase: 2.6194
- speed: 3.839
  vehicle.bodies.1.masses.0.mass: 884.7
  swing.amplitude: 0.2014
  swing.phase: 5.4886
- speed: 5.854
  vehicle.bodies.1.masses.0.mass: 1139.3
  swing.amplitude: 0.1507
  swing.phase: 5.6254
- speed: 1.648
  vehicle.bodies.1.masses.0.mass: 1051.9
  swing.amplitude: 0.1691
  swing.phase: 2.8742
- speed: 5.94
  vehicle.bodies.1.masses.0.mass: 537.2
  vehicle.bodies.1.masses.0.inertia: 913.24
  swing.amplitude: 0.2382
  swing.phase: 5.0914
- speed: 6.846
  vehicle.bodies.1.masses.0.mass: 713.0
  vehicle.bodies.1.masses.0.inertia: 1212.1
  swing.amplitude: 0.1396
  swing.phase: 1.187
- speed: 6.317
  vehicle.bodies.1.masses.0.mass: 503.6
  vehicle.bodies.1.masses.0.inertia: 856.12
  swing.amplitude: 0.0665
  swing.phase: 4.2734
- speed: 4.085
  vehicle.bodies.1.masses.0.mass: 683.9
  vehicle.bodies.1.masses.0.inertia: 1162.64
  swing.amplitude: 0.1374
  swing.phase: 5.3194
- speed: 5.586
  vehicle.bodies.1.masses.0.mass: 624.9
  vehicle.bodies.1.masses.0.inertia: 1062.32
  swing.amplitude: 0.0017
  swing.phase: 1.401
- speed: 2.285
  vehicle.bodies.1.masses.0.mass: 763.5
  vehicle.bodies.1.masses.0.inertia: 1297.96
  swing.amplitude: 0.2285
  swing.phase: 2.4838
- speed: 5.395
  vehicle.bodies.1.masses.0.mass: 648.2
  vehicle.bodies.1.masses.0.inertia: 1101.94
  swing.amplitude: 0.0449
  swing.phase: 5.9474
- speed: 1.139
  vehicle.bodies.1.masses.0.mass: 730.8
  vehicle.bodies.1.masses.0.inertia: 1242.36
  swing.amplitude: 0.1034
  swing.phase: 3.2402
- speed: 2.214
  vehicle.bodies.1.masses.0.mass: 697.9
  vehicle.bodies.1.masses.0.inertia: 1186.44
  swing.amplitude: 0.0287
  swing.phase: 5.7482
- speed: 4.497
  vehicle.bodies.1.masses.0.mass: 588.2
  vehicle.bodies.1.masses.0.inertia: 999.94
  swing.amplitude: 0.0364
  swing.phase: 6.0798
- speed: 6.022
  vehicle.bodies.1.masses.0.mass: 430.5
  vehicle.bodies.1.masses.0.inertia: 731.86
  swing.amplitude: 0.1584
  swing.phase: 3.1262
- speed: 1.187
  vehicle.bodies.1.masses.0.mass: 514.7
  vehicle.bodies.1.masses.0.inertia: 875.0
  swing.amplitude: 0.1927
  swing.phase: 4.7598
- speed: 3.565
  vehicle.bodies.1.masses.0.mass: 416.0
  vehicle.bodies.1.masses.0.inertia: 707.2
  swing.amplitude: 0.0166
  swing.phase: 3.4174
- speed: 1.918
  vehicle.bodies.1.masses.0.mass: 751.0
  vehicle.bodies.1.masses.0.inertia: 1276.7
  swing.amplitude: 0.214
  swing.phase: 2.219
- speed: 5.895
  vehicle.bodies.1.masses.0.mass: 637.2
  vehicle.bodies.1.masses.0.inertia: 1083.24
  swing.amplitude: 0.2355
  swing.phase: 3.1566
- speed: 1.248
  vehicle.bodies.1.masses.0.mass: 564.8
  vehicle.bodies.1.masses.0.inertia: 960.16
  swing.amplitude: 0.1562
  swing.phase: 3.685
- speed: 5.122
  vehicle.bodies.1.masses.0.mass: 401.9
  vehicle.bodies.1.masses.0.inertia: 683.24
  swing.amplitude: 0.0636
  swing.phase: 1.4498
- speed: 5.795
  vehicle.bodies.1.masses.0.mass: 709.5
  vehicle.bodies.1.masses.0.inertia: 1206.16
  swing.amplitude: 0.1308
  swing.phase: 4.059
- speed: 6.941
  vehicle.bodies.1.masses.0.mass: 754.0
  vehicle.bodies.1.masses.0.inertia: 1281.8
  swing.amplitude: 0.1212
  swing.phase: 1.8322
- speed: 3.633
  vehicle.bodies.1.masses.0.mass: 777.6
  vehicle.bodies.1.masses.0.inertia: 1321.92
  swing.amplitude: 0.039
  swing.phase: 6.0114
