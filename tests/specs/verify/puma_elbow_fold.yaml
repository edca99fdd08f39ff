# A crafted spec for `nfgen verify` (tests/test_verify.py): the PUMA 560 of specs/puma560.yaml with
# the shoulder and elbow free to q2 in [-0.2, 2.9], q3 in [-5.2, -2.3] and a deeper, more tilted
# workspace (delta 0.5 .. 1.6 m, theta_max 1.35), so that D holds configurations on both sides of
# the stretched elbow q3 = -4.666 (where a3 and d4 line up with a2): there the map from q to the
# model space folds over (det D(f o h) changes sign), and g o c is no local diffeomorphism.  It
# passes validation (the elbow depends on link lengths, not on one joint's angle); verify must
# fail "g o c a local diffeomorphism on D" and name a configuration with q3 = -4.666.
name: puma_elbow_fold
description: PUMA 560 carrying a plate of eight coplanar points, fixed perspective camera (Sections 4.3, 5.3)
configuration:
  kind: chain
  joints: [q1, q2, q3, q4, q5, q6]
  transforms:
    - dh: {theta: q1, d: 0.0, a: 0.0, alpha: 1.5707963267948966}
    - dh: {theta: q2, d: 0.0, a: 0.4318, alpha: 0.0}
    - dh: {theta: q3, d: 0.15005, a: 0.0203, alpha: -1.5707963267948966}
    - dh: {theta: q4, d: 0.4318, a: 0.0, alpha: 1.5707963267948966}
    - dh: {theta: q5, d: 0.0, a: 0.0, alpha: -1.5707963267948966}
    - dh: {theta: q6, d: 0.0, a: 0.0, alpha: 0.0}
    - trans_z: 0.1                 # the tool: the plate 0.1 m beyond the flange ...
    - rot_x: 3.141592653589793     # ... its feature face looking away from the arm
  limits:     # one branch of the inverse kinematics (elbow up, wrist not flipped); q6 is free
    q1: [-1.0, 1.0]
    q2: [-0.2, 2.9]
    q3: [-5.2, -2.3]
    q4: [-1.5, 1.5]
    q5: [0.2, 1.6]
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
  workspace: {delta_min: 0.5, delta_max: 1.6, theta_max: 1.35}   # (29), (32)
  K: [1.0, 1.0, 1.0, 0.5, 0.5]
  kappa: [0.5]
goal:
  q: [0.0, 0.7853981633974483, -3.141592653589793, 0.0, 0.7853981633974483, 0.0]
dynamics:
  # Armstrong, Khatib and Burdick (1986), as Corke's Robotics Toolbox tabulates them (rtb's
  # models.DH.Puma560): per link, mass [kg], centre of mass in the DH link frame [m], inertia
  # about it [Ixx, Iyy, Izz, Ixy, Iyz, Ixz] [kg m^2]; per motor, rotor inertia Jm [kg m^2], gear
  # ratio G and viscous friction B [N m s/rad], reflected to the joint as G^2 Jm and G^2 B.
  # Two entries differ from the table, where it writes a body no rigid body can be:
  # - link 1: the table gives mass 0 and I = [0, 0.35, 0]; link 1 only turns about its own y axis
  #   (the waist axis) through its centre of mass, so only Iyy enters M, g and C.  Ixx = Izz =
  #   0.175 make the tensor physical without changing any of them.
  # - link 3: the identified moments [0.066, 0.086, 0.0125] break the triangle inequality
  #   (0.066 + 0.0125 < 0.086); they are kept as published, marked `consistent: false`.
  gravity: [0.0, 0.0, -9.81]
  links:
    q1: {mass: 0.0, com: [0.0, 0.0, 0.0], inertia: [0.175, 0.35, 0.175, 0.0, 0.0, 0.0],
         motor_inertia: 200.0e-6, gear_ratio: -62.6111, viscous: 1.48e-3}
    q2: {mass: 17.4, com: [-0.3638, 0.006, 0.2275], inertia: [0.13, 0.524, 0.539, 0.0, 0.0, 0.0],
         motor_inertia: 200.0e-6, gear_ratio: 107.815, viscous: 0.817e-3}
    q3: {mass: 4.8, com: [-0.0203, -0.0141, 0.070], inertia: [0.066, 0.086, 0.0125, 0.0, 0.0, 0.0],
         motor_inertia: 200.0e-6, gear_ratio: -53.7063, viscous: 1.38e-3, consistent: false}
    q4: {mass: 0.82, com: [0.0, 0.019, 0.0], inertia: [1.8e-3, 1.3e-3, 1.8e-3, 0.0, 0.0, 0.0],
         motor_inertia: 33.0e-6, gear_ratio: 76.0364, viscous: 71.2e-6}
    q5: {mass: 0.34, com: [0.0, 0.0, 0.0], inertia: [0.3e-3, 0.4e-3, 0.3e-3, 0.0, 0.0, 0.0],
         motor_inertia: 33.0e-6, gear_ratio: 71.923, viscous: 82.6e-6}
    q6: {mass: 0.09, com: [0.0, 0.0, 0.032], inertia: [0.15e-3, 0.15e-3, 0.04e-3, 0.0, 0.0, 0.0],
         motor_inertia: 33.0e-6, gear_ratio: 76.686, viscous: 36.7e-6}
controller:
  Kd: 1.0
  Kp: 10.0                     # [N m]: eta = Kp phi + 1/2 qdot^T M qdot, E = {eta < Kp} (15)
  gravity_compensation: true   # u = -Kp D_q phi^T - K_d qdot + g(q)
  # no `step`: alpha = 0.5 in the metric M = Hess phi(q*), so near q* every mode of the error
  # halves at each position command (Section 5.3; the manifest records M's eigenvalues)
