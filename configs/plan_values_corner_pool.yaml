# 128 train-class entries at the envelope's faces with large swings: python benchmarks/corner_pool.py --n 128 --fast 0.5 --slow 0.25 --full 0.4 --empty 0.3 --seed 20261224
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1323
  swing.phase: 2.1476
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 753.5
  vehicle.bodies.1.masses.0.inertia: 640.48
  swing.amplitude: 0.1325
  swing.phase: 3.2048
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 761.7
  vehicle.bodies.1.masses.0.inertia: 647.45
  swing.amplitude: 0.1797
  swing.phase: 1.2524
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2173
  swing.phase: 0.0064
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1401
  swing.phase: 4.0816
- speed: 3.879
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.213
  swing.phase: 5.964
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2328
  swing.phase: 5.9796
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1831
  swing.phase: 5.4144
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1059.3
  vehicle.bodies.1.masses.0.inertia: 900.4
  swing.amplitude: 0.1607
  swing.phase: 0.1104
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1523
  swing.phase: 3.7388
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.167
  swing.phase: 3.1508
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 443.1
  vehicle.bodies.1.masses.0.inertia: 376.63
  swing.amplitude: 0.1769
  swing.phase: 3.4864
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.132
  swing.phase: 0.3724
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 569.4
  vehicle.bodies.1.masses.0.inertia: 483.99
  swing.amplitude: 0.1855
  swing.phase: 5.5816
- speed: 6.56
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1289
  swing.phase: 3.9768
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1592
  swing.phase: 4.8056
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1763
  swing.phase: 0.9452
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2093
  swing.phase: 0.9216
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.148
  swing.phase: 3.2468
- speed: 6.191
  vehicle.bodies.1.masses.0.mass: 780.7
  vehicle.bodies.1.masses.0.inertia: 663.6
  swing.amplitude: 0.2301
  swing.phase: 2.394
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2053
  swing.phase: 2.3064
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1107.0
  vehicle.bodies.1.masses.0.inertia: 940.95
  swing.amplitude: 0.1718
  swing.phase: 1.9352
- speed: 4.681
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1301
  swing.phase: 6.132
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1282
  swing.phase: 6.2656
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2383
  swing.phase: 0.6428
- speed: 6.451
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1985
  swing.phase: 1.0832
- speed: 3.441
  vehicle.bodies.1.masses.0.mass: 670.3
  vehicle.bodies.1.masses.0.inertia: 569.75
  swing.amplitude: 0.1581
  swing.phase: 5.596
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 818.3
  vehicle.bodies.1.masses.0.inertia: 695.55
  swing.amplitude: 0.2298
  swing.phase: 0.0008
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1675
  swing.phase: 2.0992
- speed: 6.835
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1902
  swing.phase: 4.2512
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2304
  swing.phase: 6.0676
- speed: 4.331
  vehicle.bodies.1.masses.0.mass: 656.5
  vehicle.bodies.1.masses.0.inertia: 558.02
  swing.amplitude: 0.1561
  swing.phase: 4.444
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1807
  swing.phase: 5.0328
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2184
  swing.phase: 1.76
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1391
  swing.phase: 3.9724
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.249
  swing.phase: 0.588
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2263
  swing.phase: 1.7936
- speed: 5.818
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1723
  swing.phase: 1.1576
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2341
  swing.phase: 1.3232
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1176.2
  vehicle.bodies.1.masses.0.inertia: 999.77
  swing.amplitude: 0.1571
  swing.phase: 6.224
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2196
  swing.phase: 2.0524
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1764
  swing.phase: 3.6328
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2286
  swing.phase: 5.3432
- speed: 1.841
  vehicle.bodies.1.masses.0.mass: 999.6
  vehicle.bodies.1.masses.0.inertia: 849.66
  swing.amplitude: 0.2168
  swing.phase: 5.7356
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.133
  swing.phase: 1.4516
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 502.7
  vehicle.bodies.1.masses.0.inertia: 427.3
  swing.amplitude: 0.2236
  swing.phase: 1.7752
- speed: 6.979
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1661
  swing.phase: 5.4036
- speed: 5.723
  vehicle.bodies.1.masses.0.mass: 913.6
  vehicle.bodies.1.masses.0.inertia: 776.56
  swing.amplitude: 0.2176
  swing.phase: 6.054
- speed: 2.981
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2288
  swing.phase: 4.0532
- speed: 4.144
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2104
  swing.phase: 1.934
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1757
  swing.phase: 0.4308
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2311
  swing.phase: 1.0936
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1316
  swing.phase: 2.9792
- speed: 6.366
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1626
  swing.phase: 0.7812
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1115.2
  vehicle.bodies.1.masses.0.inertia: 947.92
  swing.amplitude: 0.1916
  swing.phase: 0.6992
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 655.5
  vehicle.bodies.1.masses.0.inertia: 557.17
  swing.amplitude: 0.2338
  swing.phase: 5.6784
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1954
  swing.phase: 2.9936
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.22
  swing.phase: 1.1352
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.174
  swing.phase: 6.0948
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1775
  swing.phase: 1.6544
- speed: 3.052
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1816
  swing.phase: 1.8424
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2483
  swing.phase: 3.46
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2312
  swing.phase: 3.0272
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1742
  swing.phase: 3.6676
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1667
  swing.phase: 5.1028
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2222
  swing.phase: 4.6064
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1050.8
  vehicle.bodies.1.masses.0.inertia: 893.18
  swing.amplitude: 0.2438
  swing.phase: 0.004
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2498
  swing.phase: 5.1228
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1931
  swing.phase: 2.8104
- speed: 2.279
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1539
  swing.phase: 0.1124
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1323
  swing.phase: 4.004
- speed: 3.272
  vehicle.bodies.1.masses.0.mass: 794.3
  vehicle.bodies.1.masses.0.inertia: 675.15
  swing.amplitude: 0.1666
  swing.phase: 5.802
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 502.9
  vehicle.bodies.1.masses.0.inertia: 427.46
  swing.amplitude: 0.2345
  swing.phase: 5.3504
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 702.6
  vehicle.bodies.1.masses.0.inertia: 597.21
  swing.amplitude: 0.1704
  swing.phase: 0.0424
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 557.7
  vehicle.bodies.1.masses.0.inertia: 474.05
  swing.amplitude: 0.1936
  swing.phase: 3.308
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2445
  swing.phase: 2.784
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.201
  swing.phase: 0.3332
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1132.0
  vehicle.bodies.1.masses.0.inertia: 962.2
  swing.amplitude: 0.2151
  swing.phase: 4.492
- speed: 1.557
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1712
  swing.phase: 1.074
- speed: 2.118
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2063
  swing.phase: 2.4076
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 965.1
  vehicle.bodies.1.masses.0.inertia: 820.34
  swing.amplitude: 0.2485
  swing.phase: 3.4372
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1554
  swing.phase: 3.3428
- speed: 1.327
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1785
  swing.phase: 4.2556
- speed: 4.852
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1297
  swing.phase: 2.9156
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1769
  swing.phase: 0.432
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.146
  swing.phase: 0.8652
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 955.4
  vehicle.bodies.1.masses.0.inertia: 812.09
  swing.amplitude: 0.2048
  swing.phase: 0.5092
- speed: 6.036
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1767
  swing.phase: 5.0432
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1522
  swing.phase: 2.5528
- speed: 3.829
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1275
  swing.phase: 2.8772
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1687
  swing.phase: 1.5236
- speed: 5.967
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1982
  swing.phase: 3.1432
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 651.0
  vehicle.bodies.1.masses.0.inertia: 553.35
  swing.amplitude: 0.1717
  swing.phase: 2.7684
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1399
  swing.phase: 0.2448
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2394
  swing.phase: 5.2244
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2204
  swing.phase: 1.8084
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1628
  swing.phase: 2.6124
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 619.5
  vehicle.bodies.1.masses.0.inertia: 526.58
  swing.amplitude: 0.1382
  swing.phase: 0.1928
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 413.0
  vehicle.bodies.1.masses.0.inertia: 351.05
  swing.amplitude: 0.1479
  swing.phase: 5.0576
- speed: 5.03
  vehicle.bodies.1.masses.0.mass: 1093.6
  vehicle.bodies.1.masses.0.inertia: 929.56
  swing.amplitude: 0.1781
  swing.phase: 1.2396
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2214
  swing.phase: 0.108
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 912.1
  vehicle.bodies.1.masses.0.inertia: 775.28
  swing.amplitude: 0.2295
  swing.phase: 3.7464
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1907
  swing.phase: 4.2152
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1967
  swing.phase: 5.498
- speed: 1.16
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1531
  swing.phase: 5.0608
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2006
  swing.phase: 1.4928
- speed: 4.661
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1893
  swing.phase: 5.1348
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1895
  swing.phase: 4.7924
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2416
  swing.phase: 4.2564
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 864.8
  vehicle.bodies.1.masses.0.inertia: 735.08
  swing.amplitude: 0.2153
  swing.phase: 5.8236
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2495
  swing.phase: 4.4824
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 855.5
  vehicle.bodies.1.masses.0.inertia: 727.17
  swing.amplitude: 0.147
  swing.phase: 4.7372
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2052
  swing.phase: 2.866
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2401
  swing.phase: 5.8156
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2252
  swing.phase: 2.2572
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1689
  swing.phase: 2.1228
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 437.1
  vehicle.bodies.1.masses.0.inertia: 371.54
  swing.amplitude: 0.1877
  swing.phase: 0.5352
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 530.6
  vehicle.bodies.1.masses.0.inertia: 451.01
  swing.amplitude: 0.1604
  swing.phase: 2.6664
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2127
  swing.phase: 5.7088
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1023.9
  vehicle.bodies.1.masses.0.inertia: 870.32
  swing.amplitude: 0.1412
  swing.phase: 2.8696
- speed: 4.807
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1861
  swing.phase: 4.5412
- speed: 6.697
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2374
  swing.phase: 5.4628
- speed: 2.151
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2484
  swing.phase: 3.354
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1028.8
  vehicle.bodies.1.masses.0.inertia: 874.48
  swing.amplitude: 0.1344
  swing.phase: 1.2044
- speed: 6.304
  vehicle.bodies.1.masses.0.mass: 746.0
  vehicle.bodies.1.masses.0.inertia: 634.1
  swing.amplitude: 0.1414
  swing.phase: 5.8176
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.239
  swing.phase: 1.58
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1796
  swing.phase: 4.3948
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2008
  swing.phase: 5.272
