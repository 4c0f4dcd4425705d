# Reference terminal entry (the study's reference case): a gondola cabin on a
# simply articulated hanger, 400 kg carrier, 3 m/s line speed, entering with a
# 0.2 rad transverse swing (the design envelope of station guidance).
# The default under every scenario (docs/model.md, section 10).
# Each value is tagged with where it comes from (docs/model.md, section 6,
# "Where each value comes from"): [study] the source study, [standard] a
# cableway standard, [derived] a formula from other values, [assumed] an
# industry-typical value (range given), [calibrated] chosen inside its range
# so that the study's findings hold (tests/test_findings.py): a fit, not a source.
# Lowest transverse mode: T1 = 4.11 s. The rope is the study's rigid rod (no
# `rope` key; rope.model: compliant gives the grip its lateral give).
vehicle:
  hanger: articulated                                   # [study] articulated reference
  bodies:
    - length: 3.0                                       # [assumed 2.5-4 m] rope axis to hanger joint
      masses:
        - {mass: 150.0, distance: 0.1, inertia: 5.0}     # [assumed 150-250 kg] detachable grip, CG just below the rope
        - {mass: 100.0, distance: 1.5, inertia: 75.0}    # [assumed 60-150 kg] hanger arm, 3 m tube; inertia [derived] m L^2/12
    - masses:
        - {mass: 400.0, distance: 1.2, inertia: 340.0}   # mass [study] 400 kg; CG [assumed 1.0-1.5 m]; inertia [assumed]:
                                                         # radius of gyration 0.92 m (0.8-1.0 m for a 2 m cabin)
  joints:
    - {stiffness: 3200.0, damping: 3000.0}              # [calibrated] rubber spring-damper (1e3-1e5 N m/rad)
  rope_torsion: {stiffness: 0.0, damping: 0.0}          # [study] rigid rope rod, free twist
  sheave: {distance: 0.35, radius: 0.0}                 # distance [assumed 0.2-0.5 m]; point contact [study]
trumpet:
  inertia: 275.0                                        # [derived] ~80 kg guide [assumed 50-150 kg] of 3.24 m: m L^2/3
  spring: {stiffness: 20250.0, lever: 3.0}              # [calibrated] c x_c^2 = 182 kN m/rad (2e3-4e4 N/m); lever [assumed]
                                                        # 0.24 m inside the mouth of the 3.24 m guide
  damper: {coefficient: 4950.0, lever: 3.0, min: 1125.0, max: 180000.0}  # coefficient [calibrated]; range [assumed]
                                                        # hydraulic dampers 1-180 kN s/m; lever as the spring's
  profile:
    shape: polyline                                     # [study] straight segments
    stations:   [0.0, 1.08, 2.16, 3.24]                 # [assumed] 3.24 m guide (3-6 m)
    half_width: [0.012, 0.03, 0.06, 0.107]              # [calibrated] flare; 12 mm rail clearance [assumed 5-20 mm];
                                                        # mouth > sheave excursion 0.07 m at 0.2 rad [derived]
  rail_length: 1.0                                      # [assumed] the fixed rail a run covers
contact: {model: compliant, stiffness: 6.5e6, damping: 6000.0, restitution: 0.0}  # tyre [assumed 1e6-1e7 N/m,
                                                        # polyurethane]; damping [calibrated]; e = 0 [assumed: plastic]
speed: 3.0                                              # [study]
approach: 0.5                                           # [derived] free swing before the mouth (study convention)
swing: {amplitude: 0.2, phase: 1.8397}   # amplitude [standard] the 20 % (0.20 rad) transverse swing clearances are checked
                                         # against (docs/model.md section 6: the clause read); phase [derived]
                                         # 2 pi/3 at the mouth (training/study.py)
output: {dt: 0.001}
numerics:
  max_step: 1.0e-2      # compliant mode: largest step while the trumpet is untouched [s]
  contact_step: 2.0e-3  # compliant mode: largest step while the sheave touches the trumpet [s]
  event_tol: 1.0e-6     # compliant mode: non-smooth points located to this width [s]
  step_scale: 1.0       # compliant mode: factor on every step the rules allow (< 1: finer)
  rtol: 1.0e-10         # rigid mode: solve_ivp relative tolerance
  atol: 1.0e-12         # rigid mode: solve_ivp absolute tolerance
  plastic_speed: 1.0e-3 # rigid mode: impacts closing slower than this are plastic [m/s]
