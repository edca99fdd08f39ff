# specs/puma560.yaml with its arm read from a URDF (issue 33): the same chain, limits and link
# inertials, from specs/robots/puma560.urdf; the camera, the plate's points, the model space,
# the goal and the gains are that spec's.  The generated functions agree with puma560's to
# 1e-12 (tests/test_urdf.py).
name: puma560_urdf
description: PUMA 560 read from a URDF, plate of eight coplanar points, fixed camera (Sections 4.3, 5.3)
configuration:
  kind: urdf
  file: robots/puma560.urdf
  base: base_link
  tip: plate
  limits: from-urdf
camera:
  kind: pinhole
  intrinsics: {fx: 1000.0, fy: 1000.0, cx: 320.0, cy: 240.0, skew: 0.0}
  fov: {y_min: [0.0, 0.0], y_max: [640.0, 480.0]}
  extrinsics:
    look_at: {eye: [1.7, -0.12, 0.02], target: [0.0, -0.15, -0.01], up: [0.0, 0.0, 1.0]}
features:
  kind: coplanar_points      # on the face z = 0 of the plate [m]
  points: [[0.06, 0.0], [0.045, 0.04], [0.0, 0.055], [-0.04, 0.035],
           [-0.065, 0.0], [-0.035, -0.045], [0.0, -0.05], [0.04, -0.04]]
model_space:
  kind: box_torus
  workspace: {delta_min: 0.6, delta_max: 1.4, theta_max: 1.0}   # (29), (32)
  K: [1.0, 1.0, 1.0, 0.5, 0.5]
  kappa: [0.5]
goal:
  q: [0.0, 0.7853981633974483, -3.141592653589793, 0.0, 0.7853981633974483, 0.0]
dynamics:
  gravity: [0.0, 0.0, -9.81]
  links: from-urdf            # mass, centre of mass and inertia of each joint's link, from <inertial>
  per_joint:                  # what a URDF does not hold: the drives, and link 3's published tensor
    q1: {motor_inertia: 200.0e-6, gear_ratio: -62.6111, viscous: 1.48e-3}
    q2: {motor_inertia: 200.0e-6, gear_ratio: 107.815, viscous: 0.817e-3}
    q3: {motor_inertia: 200.0e-6, gear_ratio: -53.7063, viscous: 1.38e-3, consistent: false}
    q4: {motor_inertia: 33.0e-6, gear_ratio: 76.0364, viscous: 71.2e-6}
    q5: {motor_inertia: 33.0e-6, gear_ratio: 71.923, viscous: 82.6e-6}
    q6: {motor_inertia: 33.0e-6, gear_ratio: 76.686, viscous: 36.7e-6}
controller:
  Kd: 1.0
  Kp: 10.0                     # [N m]: eta = Kp phi + 1/2 qdot^T M qdot, E = {eta < Kp} (15)
  gravity_compensation: true   # u = -Kp D_q phi^T - K_d qdot + g(q)
  # no `step`: alpha = 0.5 in the metric M = Hess phi(q*), so near q* every mode of the error
  # halves at each position command (Section 5.3; the manifest records M's eigenvalues)
