# 10-seat detachable gondola cabin, fully loaded, simply articulated hanger.
# Merged over reference.yaml; lists replace. Tags as in reference.yaml; sources
# and ranges: docs/model.md, section 6. Lowest transverse mode: T1 = 4.17 s.
vehicle:
  hanger: articulated
  bodies:
    - length: 3.0                                         # [assumed 2.5-4 m] rope axis to the hanger/cabin joint at the roof
      masses:
        - {mass: 200.0, distance: 0.1, inertia: 8.0}      # [assumed 150-250 kg] detachable grip
        - {mass: 120.0, distance: 1.5, inertia: 90.0}     # [assumed 60-150 kg] hanger arm, 3 m tube; [derived] m L^2/12
    - masses:
        - {mass: 1550.0, distance: 1.2, inertia: 1200.0}  # cabin 750 kg [assumed 700-900 kg] + 10 x 80 kg [standard: design
                                                          # mass per person]; CG 1.2 m [assumed 1.0-1.5 m]; inertia [derived]
                                                          # a 2.0 x 2.3 m shell + seated riders
  joints:
    - {stiffness: 12000.0, damping: 10000.0}              # [assumed] roof joint: the reference's scaled by carrier mass
  rope_torsion: {stiffness: 0.0, damping: 0.0}
  sheave: {distance: 0.35, radius: 0.0}                   # [assumed 0.2-0.5 m]; point contact [study]
speed: 6.0                                                # [assumed] detachable gondola line speed 5-6 m/s
approach: 0.5
swing: {amplitude: 0.2, phase: 0.0}
