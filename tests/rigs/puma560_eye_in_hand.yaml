# Eye-in-hand (issue 33): the PUMA 560 of specs/puma560_urdf.yaml carries the camera on its plate
# and servoes it to a target of eight points fixed in the world.  The mount and the target are
# the fixed camera and the plate of that spec at its goal, rounded to 1e-6: at q* the camera sees
# nearly the image the fixed camera saw.
name: puma560_eye_in_hand
description: PUMA 560 from its URDF carrying the camera, eight coplanar points fixed in the world
configuration:
  kind: urdf
  file: ../../specs/robots/puma560.urdf
  base: base_link
  tip: plate
  limits: from-urdf
camera:
  kind: pinhole
  intrinsics: {fx: 1000.0, fy: 1000.0, cx: 320.0, cy: 240.0, skew: 0.0}
  fov: {y_min: [0.0, 0.0], y_max: [640.0, 480.0]}
  mounted_on: plate           # eye-in-hand: the camera rides on the flange's plate ...
  pose: {xyz: [-0.034354, -0.03005, -1.003697], rpy: [-0.017642, -0.017645, -1.570796]}
features:
  kind: coplanar_points      # ... and looks at eight points on a target fixed in the world [m]
  frame: world
  pose: {xyz: [0.696303, -0.15005, -0.014354], rpy: [-3.141593, 1.570796, 0.0]}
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
