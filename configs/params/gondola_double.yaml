# 10-seat detachable gondola cabin, fully loaded, double articulated hanger
# (grip link, hanger link, cabin). Merged over reference.yaml; lists replace.
# Sources and assumptions: docs/model.md, "Parameter sets". T1 = 4.17 s.
vehicle:
  hanger: double_articulated
  bodies:
    - length: 1.5                                         # rope axis to the upper joint
      masses:
        - {mass: 200.0, distance: 0.1, inertia: 8.0}      # detachable grip (150-250 kg)
        - {mass: 60.0, distance: 0.75, inertia: 11.0}     # upper hanger link, 1.5 m: m L^2/12
    - length: 1.5                                         # upper joint to the roof joint
      masses:
        - {mass: 60.0, distance: 0.75, inertia: 11.0}     # lower hanger link
    - masses:
        - {mass: 1550.0, distance: 1.2, inertia: 1200.0}  # cabin ~750 kg empty + 10 x 80 kg (as gondola.yaml)
  joints:
    - {stiffness: 8000.0, damping: 5000.0}                # upper joint rubber spring-damper (assumed)
    - {stiffness: 12000.0, damping: 10000.0}              # roof joint (as gondola.yaml)
  rope_torsion: {stiffness: 0.0, damping: 0.0}
  sheave: {distance: 0.35, radius: 0.0}
speed: 6.0
approach: 0.5
swing: {amplitude: 0.2, phase: 0.0}
