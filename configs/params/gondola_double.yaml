# 10-seat detachable gondola cabin, fully loaded, double articulated hanger
# (grip link, hanger link, cabin). Merged over reference.yaml; lists replace.
# Tags as in reference.yaml; sources and ranges: docs/model.md, section 6. T1 = 4.17 s.
vehicle:
  hanger: double_articulated
  bodies:
    - length: 1.5                                         # [assumed] rope axis to the upper joint (arm 3 m split 1.5 + 1.5)
      masses:
        - {mass: 200.0, distance: 0.1, inertia: 8.0}      # [assumed 150-250 kg] detachable grip
        - {mass: 60.0, distance: 0.75, inertia: 11.0}     # [assumed] upper hanger link, 1.5 m; [derived] m L^2/12
    - length: 1.5                                         # [assumed] upper joint to the roof joint
      masses:
        - {mass: 60.0, distance: 0.75, inertia: 11.0}     # [assumed] lower hanger link; [derived] m L^2/12
    - masses:
        - {mass: 1550.0, distance: 1.2, inertia: 1200.0}  # as gondola.yaml
  joints:
    - {stiffness: 8000.0, damping: 5000.0}                # [assumed] upper joint rubber spring-damper
    - {stiffness: 12000.0, damping: 10000.0}              # [assumed] roof joint (as gondola.yaml)
  rope_torsion: {stiffness: 0.0, damping: 0.0}
  sheave: {distance: 0.35, radius: 0.0}
speed: 6.0
approach: 0.5
swing: {amplitude: 0.2, phase: 0.0}
