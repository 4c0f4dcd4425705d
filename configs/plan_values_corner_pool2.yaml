# 128 train-class entries at the envelope's faces with large swings: python benchmarks/corner_pool.py --n 128 --fast 0.4 --slow 0.2 --full 0.4 --empty 0.4 --seed 20261225
- speed: 6.999
  vehicle.bodies.1.masses.0.mass: 1065.1
  vehicle.bodies.1.masses.0.inertia: 905.33
  swing.amplitude: 0.1998
  swing.phase: 0.6156
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.182
  swing.phase: 0.6952
- speed: 3.051
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.151
  swing.phase: 5.4188
- speed: 3.012
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1312
  swing.phase: 0.8268
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1357
  swing.phase: 4.588
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 810.5
  vehicle.bodies.1.masses.0.inertia: 688.92
  swing.amplitude: 0.1884
  swing.phase: 4.92
- speed: 4.081
  vehicle.bodies.1.masses.0.mass: 997.8
  vehicle.bodies.1.masses.0.inertia: 848.13
  swing.amplitude: 0.2477
  swing.phase: 6.014
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2045
  swing.phase: 4.1248
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1625
  swing.phase: 5.78
- speed: 1.742
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.157
  swing.phase: 3.4264
- speed: 2.317
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1364
  swing.phase: 3.946
- speed: 3.415
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1329
  swing.phase: 1.0768
- speed: 6.875
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1926
  swing.phase: 5.2776
- speed: 3.462
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1775
  swing.phase: 2.0716
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2442
  swing.phase: 4.9668
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2324
  swing.phase: 3.8892
- speed: 4.242
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1527
  swing.phase: 3.0208
- speed: 1.148
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1521
  swing.phase: 4.718
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 433.3
  vehicle.bodies.1.masses.0.inertia: 368.31
  swing.amplitude: 0.1671
  swing.phase: 4.2624
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1895
  swing.phase: 3.6756
- speed: 5.63
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2453
  swing.phase: 3.7604
- speed: 5.874
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.195
  swing.phase: 5.8608
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 823.6
  vehicle.bodies.1.masses.0.inertia: 700.06
  swing.amplitude: 0.2303
  swing.phase: 1.3152
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2188
  swing.phase: 3.638
- speed: 3.676
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2496
  swing.phase: 0.788
- speed: 2.426
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2431
  swing.phase: 1.466
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2185
  swing.phase: 3.5132
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1351
  swing.phase: 5.8728
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1625
  swing.phase: 4.7744
- speed: 6.649
  vehicle.bodies.1.masses.0.mass: 1085.0
  vehicle.bodies.1.masses.0.inertia: 922.25
  swing.amplitude: 0.1697
  swing.phase: 0.2832
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.162
  swing.phase: 1.1448
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.13
  swing.phase: 0.3576
- speed: 2.239
  vehicle.bodies.1.masses.0.mass: 519.4
  vehicle.bodies.1.masses.0.inertia: 441.49
  swing.amplitude: 0.2131
  swing.phase: 5.0092
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1005.2
  vehicle.bodies.1.masses.0.inertia: 854.42
  swing.amplitude: 0.2047
  swing.phase: 4.278
- speed: 3.369
  vehicle.bodies.1.masses.0.mass: 641.6
  vehicle.bodies.1.masses.0.inertia: 545.36
  swing.amplitude: 0.1634
  swing.phase: 3.7092
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1478
  swing.phase: 1.4044
- speed: 6.907
  vehicle.bodies.1.masses.0.mass: 487.4
  vehicle.bodies.1.masses.0.inertia: 414.29
  swing.amplitude: 0.1808
  swing.phase: 1.2992
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1065.7
  vehicle.bodies.1.masses.0.inertia: 905.85
  swing.amplitude: 0.127
  swing.phase: 2.9708
- speed: 1.461
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2003
  swing.phase: 1.428
- speed: 6.244
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.146
  swing.phase: 4.3176
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1288
  swing.phase: 3.3816
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 565.8
  vehicle.bodies.1.masses.0.inertia: 480.93
  swing.amplitude: 0.1932
  swing.phase: 1.1784
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.189
  swing.phase: 2.5304
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2473
  swing.phase: 1.7592
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1991
  swing.phase: 1.1172
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 978.2
  vehicle.bodies.1.masses.0.inertia: 831.47
  swing.amplitude: 0.2189
  swing.phase: 2.4088
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1937
  swing.phase: 3.7068
- speed: 5.77
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1567
  swing.phase: 3.508
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2183
  swing.phase: 1.466
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 747.2
  vehicle.bodies.1.masses.0.inertia: 635.12
  swing.amplitude: 0.1995
  swing.phase: 3.958
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1904
  swing.phase: 0.4228
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 863.4
  vehicle.bodies.1.masses.0.inertia: 733.89
  swing.amplitude: 0.1957
  swing.phase: 0.7956
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2045
  swing.phase: 3.322
- speed: 1.542
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1433
  swing.phase: 3.3392
- speed: 1.691
  vehicle.bodies.1.masses.0.mass: 424.4
  vehicle.bodies.1.masses.0.inertia: 360.74
  swing.amplitude: 0.1821
  swing.phase: 2.3276
- speed: 4.375
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2109
  swing.phase: 4.0136
- speed: 3.435
  vehicle.bodies.1.masses.0.mass: 745.5
  vehicle.bodies.1.masses.0.inertia: 633.67
  swing.amplitude: 0.1887
  swing.phase: 2.1232
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2244
  swing.phase: 2.4172
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2389
  swing.phase: 5.8368
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1184.3
  vehicle.bodies.1.masses.0.inertia: 1006.65
  swing.amplitude: 0.2354
  swing.phase: 1.3276
- speed: 3.734
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2131
  swing.phase: 0.2468
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1964
  swing.phase: 4.3796
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1495
  swing.phase: 3.068
- speed: 3.119
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1849
  swing.phase: 2.9404
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1653
  swing.phase: 6.26
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2371
  swing.phase: 3.2992
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1684
  swing.phase: 1.7644
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2227
  swing.phase: 4.2204
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1712
  swing.phase: 4.4068
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.174
  swing.phase: 4.1992
- speed: 3.787
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2415
  swing.phase: 6.2368
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 457.5
  vehicle.bodies.1.masses.0.inertia: 388.88
  swing.amplitude: 0.1936
  swing.phase: 1.052
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1738
  swing.phase: 0.2284
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2465
  swing.phase: 2.914
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1759
  swing.phase: 3.8032
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 587.3
  vehicle.bodies.1.masses.0.inertia: 499.2
  swing.amplitude: 0.1602
  swing.phase: 4.2456
- speed: 4.766
  vehicle.bodies.1.masses.0.mass: 624.3
  vehicle.bodies.1.masses.0.inertia: 530.65
  swing.amplitude: 0.172
  swing.phase: 5.2388
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1283
  swing.phase: 3.236
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1469
  swing.phase: 4.326
- speed: 3.801
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2096
  swing.phase: 5.5148
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2344
  swing.phase: 5.1396
- speed: 5.544
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1514
  swing.phase: 3.996
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 555.2
  vehicle.bodies.1.masses.0.inertia: 471.92
  swing.amplitude: 0.2303
  swing.phase: 3.888
- speed: 3.494
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1569
  swing.phase: 5.3448
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2238
  swing.phase: 0.7076
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2308
  swing.phase: 3.3012
- speed: 5.708
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1306
  swing.phase: 3.3172
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1735
  swing.phase: 4.7356
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 523.9
  vehicle.bodies.1.masses.0.inertia: 445.31
  swing.amplitude: 0.2306
  swing.phase: 1.8424
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1282
  swing.phase: 2.204
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2492
  swing.phase: 3.24
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.22
  swing.phase: 1.11
- speed: 3.925
  vehicle.bodies.1.masses.0.mass: 1051.1
  vehicle.bodies.1.masses.0.inertia: 893.43
  swing.amplitude: 0.1376
  swing.phase: 6.1192
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1625
  swing.phase: 2.0692
- speed: 5.028
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2291
  swing.phase: 4.9968
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2326
  swing.phase: 3.656
- speed: 4.203
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1414
  swing.phase: 2.7864
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2281
  swing.phase: 0.746
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 644.1
  vehicle.bodies.1.masses.0.inertia: 547.49
  swing.amplitude: 0.2488
  swing.phase: 5.3444
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2083
  swing.phase: 1.6316
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 990.3
  vehicle.bodies.1.masses.0.inertia: 841.75
  swing.amplitude: 0.1658
  swing.phase: 5.1036
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.2398
  swing.phase: 1.5532
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1180.6
  vehicle.bodies.1.masses.0.inertia: 1003.51
  swing.amplitude: 0.2068
  swing.phase: 4.7496
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.186
  swing.phase: 1.4364
- speed: 1.033
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1838
  swing.phase: 4.8764
- speed: 1.186
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1555
  swing.phase: 5.5928
- speed: 1.752
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1926
  swing.phase: 5.2172
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2141
  swing.phase: 3.3468
- speed: 4.424
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1606
  swing.phase: 1.0964
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 448.8
  vehicle.bodies.1.masses.0.inertia: 381.48
  swing.amplitude: 0.2236
  swing.phase: 3.2892
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2382
  swing.phase: 5.9104
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1744
  swing.phase: 3.652
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1481
  swing.phase: 5.7856
- speed: 1.418
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.141
  swing.phase: 1.6856
- speed: 3.077
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1709
  swing.phase: 2.1236
- speed: 6.901
  vehicle.bodies.1.masses.0.mass: 849.3
  vehicle.bodies.1.masses.0.inertia: 721.9
  swing.amplitude: 0.1729
  swing.phase: 1.9172
- speed: 5.391
  vehicle.bodies.1.masses.0.mass: 1147.4
  vehicle.bodies.1.masses.0.inertia: 975.29
  swing.amplitude: 0.1784
  swing.phase: 5.7784
- speed: 6.784
  vehicle.bodies.1.masses.0.mass: 892.9
  vehicle.bodies.1.masses.0.inertia: 758.97
  swing.amplitude: 0.1796
  swing.phase: 3.1272
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 556.4
  vehicle.bodies.1.masses.0.inertia: 472.94
  swing.amplitude: 0.1933
  swing.phase: 3.724
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2352
  swing.phase: 5.3776
- speed: 2.08
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2457
  swing.phase: 0.1972
- speed: 5.265
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.247
  swing.phase: 5.6796
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1544
  swing.phase: 1.8064
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1384
  swing.phase: 3.9392
- speed: 2.146
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1648
  swing.phase: 0.7688
- speed: 6.566
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.1365
  swing.phase: 4.1284
- speed: 7.0
  vehicle.bodies.1.masses.0.mass: 1200.0
  vehicle.bodies.1.masses.0.inertia: 1020.0
  swing.amplitude: 0.1638
  swing.phase: 0.0896
- speed: 1.0
  vehicle.bodies.1.masses.0.mass: 400.0
  vehicle.bodies.1.masses.0.inertia: 340.0
  swing.amplitude: 0.2355
  swing.phase: 2.4788
