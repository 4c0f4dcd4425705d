# Reference terminal entry (the study's reference case): a 10-seat-class
# gondola on a simply articulated hanger, 400 kg carrier, 3 m/s line speed,
# entering with a 0.2 rad transverse swing (the design envelope of station
# guidance). Sources and assumptions: docs/model.md, "Parameter sets".
vehicle:
  hanger: articulated
  bodies:
    - length: 3.0                                       # rope axis to hanger joint
      masses:
        - {mass: 150.0, distance: 0.1, inertia: 5.0}     # grip
        - {mass: 100.0, distance: 1.5, inertia: 75.0}    # hanger arm
    - masses:
        - {mass: 400.0, distance: 1.2, inertia: 340.0}   # carrier (cabin)
  joints:
    - {stiffness: 2000.0, damping: 800.0}               # hanger joint rubber damper
  rope_torsion: {stiffness: 0.0, damping: 0.0}
  sheave: {distance: 0.35, radius: 0.0}
trumpet:
  inertia: 300.0
  spring: {stiffness: 20000.0, lever: 4.5}
  damper: {coefficient: 5000.0, lever: 4.5, min: 500.0, max: 80000.0}
  profile:
    shape: polyline
    stations:   [0.0, 1.5, 3.0, 4.5]
    half_width: [0.015, 0.035, 0.07, 0.12]
  rail_length: 1.0
contact: {model: compliant, stiffness: 2.0e6, damping: 2.0e3, restitution: 0.0}
speed: 3.0
approach: 0.5
swing: {amplitude: 0.2, phase: 0.0}
output: {dt: 0.001}
numerics:
  dt: 2.5e-4            # fixed step of the compliant integrator [s]
  rtol: 1.0e-10         # rigid mode: solve_ivp relative tolerance
  atol: 1.0e-12         # rigid mode: solve_ivp absolute tolerance
  plastic_speed: 1.0e-3 # rigid mode: impacts closing slower than this are plastic [m/s]
