# D1 of `terminal-entry design` (design)
vehicle:
  hanger: articulated
  bodies:
  - length: 3.0
    masses:
    - mass: 150.0
      distance: 0.1
      inertia: 5.0
    - mass: 100.0
      distance: 1.5
      inertia: 75.0
  - masses:
    - mass: 400.0
      distance: 1.2
      inertia: 340.0
  joints:
  - stiffness: 3200.0
    damping: 10000.0
  rope_torsion:
    stiffness: 0.0
    damping: 0.0
  sheave:
    distance: 0.35
    radius: 0.0
trumpet:
  inertia: 275.0
  spring:
    stiffness: 8979.828741387493
    lever: 3.0
  damper:
    coefficient: 144037.497326252
    lever: 3.0
    min: 1125.0
    max: 180000.0
  profile:
    shape: polyline
    stations:
    - 0.0
    - 1.08
    - 2.16
    - 3.24
    half_width:
    - 0.012
    - 0.03
    - 0.06
    - 0.107
  rail_length: 1.0
contact:
  model: compliant
  stiffness: 6500000.0
  damping: 6000.0
  restitution: 0.0
speed: 3.0
approach: 0.5
swing:
  amplitude: 0.2
  phase: 1.8397
output:
  dt: 0.001
numerics:
  max_step: 0.01
  contact_step: 0.002
  event_tol: 1.0e-06
  step_scale: 1.0
  rtol: 1.0e-10
  atol: 1.0e-12
  plastic_speed: 0.001
