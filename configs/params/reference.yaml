# Reference terminal entry (the study's reference case): a gondola cabin on a
# simply articulated hanger, 400 kg carrier, 3 m/s line speed, entering with a
# 0.2 rad transverse swing (the design envelope of station guidance).
# The default under every scenario (docs/model.md, section 10). Calibrated so that the
# study's findings hold with margin (tests/test_findings.py); sources and
# assumptions of every value: docs/model.md, "Parameter sets".
# Lowest transverse mode: T1 = 4.11 s.
vehicle:
  hanger: articulated
  bodies:
    - length: 3.0                                       # rope axis to hanger joint (hanger arm length; study geometry)
      masses:
        - {mass: 150.0, distance: 0.1, inertia: 5.0}     # detachable grip, ~150-250 kg, CG just below the rope
        - {mass: 100.0, distance: 1.5, inertia: 75.0}    # hanger arm: tube ~3 m, m L^2/12 = 75 kg m^2
    - masses:
        - {mass: 400.0, distance: 1.2, inertia: 340.0}   # carrier (the study's 400 kg); radius of gyration 0.92 m
  joints:
    - {stiffness: 3200.0, damping: 3000.0}              # hanger/cabin joint rubber spring-damper (assumed; calibrated)
  rope_torsion: {stiffness: 0.0, damping: 0.0}          # rigid rope rod, free twist (study)
  sheave: {distance: 0.35, radius: 0.0}                 # guide sheave 0.35 m below the rope axis; point contact (study)
trumpet:
  inertia: 275.0                                        # hinged guide of ~3.2 m, ~80 kg steel: m L^2/3 = 275 kg m^2
  spring: {stiffness: 9000.0, lever: 4.5}               # restoring moment c x_c^2 = 182 kN m/rad
  damper: {coefficient: 2200.0, lever: 4.5, min: 500.0, max: 80000.0}   # hydraulic damper; range as the example of docs/model.md, section 10
  profile:
    shape: polyline                                     # straight segments, as in the study
    stations:   [0.0, 1.08, 2.16, 3.24]                 # 3.24 m guide (typical 3-6 m)
    half_width: [0.012, 0.03, 0.06, 0.107]              # flared; 12 mm rail clearance; mouth 0.107 m > sheave excursion 0.07 m at 0.2 rad
  rail_length: 1.0
contact: {model: compliant, stiffness: 6.5e6, damping: 6000.0, restitution: 0.0}  # polyurethane-tyred guide roller
speed: 3.0
approach: 0.5
swing: {amplitude: 0.2, phase: 1.8397}   # the study convention: phase 2 pi/3 at the mouth (training/study.py)
output: {dt: 0.001}
numerics:
  max_step: 1.0e-2      # compliant mode: largest step while the trumpet is untouched [s]
  contact_step: 2.0e-3  # compliant mode: largest step while the sheave touches the trumpet [s]
  event_tol: 1.0e-6     # compliant mode: non-smooth points located to this width [s]
  step_scale: 1.0       # compliant mode: factor on every step the rules allow (< 1: finer)
  rtol: 1.0e-10         # rigid mode: solve_ivp relative tolerance
  atol: 1.0e-12         # rigid mode: solve_ivp absolute tolerance
  plastic_speed: 1.0e-3 # rigid mode: impacts closing slower than this are plastic [m/s]
