# 10-seat detachable gondola cabin, fully loaded, simply articulated hanger.
# Merged over reference.yaml; lists replace. Sources and assumptions:
# docs/model.md, "Parameter sets". Lowest transverse mode: T1 = 4.17 s.
vehicle:
  hanger: articulated
  bodies:
    - length: 3.0                                         # rope axis to the hanger/cabin joint at the roof
      masses:
        - {mass: 200.0, distance: 0.1, inertia: 8.0}      # detachable grip (150-250 kg)
        - {mass: 120.0, distance: 1.5, inertia: 90.0}     # hanger arm, 3 m tube: m L^2/12
    - masses:
        - {mass: 1550.0, distance: 1.2, inertia: 1200.0}  # cabin ~750 kg empty + 10 x 80 kg; CG 1.2 m below the joint;
                                                          # roll inertia: 2.0 x 2.3 m shell + seated riders
  joints:
    - {stiffness: 12000.0, damping: 10000.0}              # roof joint rubber spring-damper (reference scaled by carrier mass)
  rope_torsion: {stiffness: 0.0, damping: 0.0}
  sheave: {distance: 0.35, radius: 0.0}
speed: 6.0                                                # detachable gondola line speed 5-6 m/s
approach: 0.5
swing: {amplitude: 0.2, phase: 0.0}
