# 6-seat detachable chair, fully loaded, rigid hanger (one body).
# Merged over reference.yaml (trumpet, contact, speed, numerics from there);
# lists replace, so the hanger gives all its bodies. Tags as in reference.yaml;
# sources and ranges: docs/model.md, section 6. Lowest transverse mode: T1 = 4.02 s.
vehicle:
  hanger: rigid
  bodies:
    - masses:
        - {mass: 200.0, distance: 0.1, inertia: 8.0}      # [assumed 150-250 kg] detachable grip
        - {mass: 120.0, distance: 1.8, inertia: 130.0}    # [assumed 60-150 kg] hanger tube, rope to seat ~3.6 m; [derived] m L^2/12
        - {mass: 700.0, distance: 3.9, inertia: 750.0}    # chair 220 kg [assumed 250-400 kg with the hanger] + 6 x 80 kg
                                                          # [standard: design mass per person]; seat 3.9 m [assumed 3.5-4.2 m];
                                                          # inertia [derived] a 3.6 m wide seat with 6 riders across it
  joints: []
  rope_torsion: {stiffness: 0.0, damping: 0.0}
  sheave: {distance: 0.35, radius: 0.0}                   # [assumed 0.2-0.5 m]; point contact [study]
speed: 5.0                                                # [assumed] 6-CLD line speed 5-6 m/s
approach: 0.5
swing: {amplitude: 0.2, phase: 0.0}
