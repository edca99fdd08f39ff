# The PUMA 560 of specs/puma560_urdf.yaml (read from specs/robots/puma560.urdf) carrying a 10 cm
# ArUco marker (4x4_50, id 5) on its plate instead of eight points, watched by the calibrated
# webcam of cameras/webcam_640x480.yaml (plumb_bob distortion): the generated functions of the
# image take the raw pixels of the marker's four corners as ArucoDetector reports them.
name: puma560_tag
description: PUMA 560 read from a URDF, an ArUco marker on its plate, a calibrated camera with lens distortion (eye-to-hand)
configuration:
  kind: urdf
  file: robots/puma560.urdf
  base: base_link
  tip: plate
  limits: from-urdf
camera:
  kind: pinhole
  calibration: cameras/webcam_640x480.yaml
  extrinsics:
    look_at: {eye: [1.7, -0.12, 0.02], target: [0.0, -0.15, -0.01], up: [0.0, 0.0, 1.0]}
features:
  kind: tag
  dictionary: aruco_4x4_50
  id: 5
  size: 0.1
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
