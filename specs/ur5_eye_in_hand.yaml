# Eye-in-hand: the UR5 of specs/robots/ur5.urdf carries the camera on its flange (tool0) and
# servoes it over a 10 cm tag lying on the table, 0.48 m below it at the goal.  The tag's five
# points: its corners and a mark breaking the square's symmetry.  The limits keep one branch of
# the inverse kinematics (shoulder and elbow up, wrist_2 away from 0 and -pi); wrist_3 is free.
name: ur5_eye_in_hand
description: UR5 from its URDF carrying the camera, a tag of five points on the table (eye-in-hand)
configuration:
  kind: urdf
  file: robots/ur5.urdf
  base: base_link
  tip: tool0
  limits:
    shoulder_pan_joint: [-1.0, 1.0]
    shoulder_lift_joint: [-1.9, -1.0]
    elbow_joint: [0.9, 2.2]
    wrist_1_joint: [-2.2, -0.6]
    wrist_2_joint: [-2.8, -0.3]
camera:
  kind: pinhole
  intrinsics: {fx: 800.0, fy: 800.0, cx: 320.0, cy: 240.0, skew: 0.0}
  fov: {y_min: [0.0, 0.0], y_max: [640.0, 480.0]}
  mounted_on: tool0
  pose: {xyz: [0.0, 0.0, 0.02], rpy: [0.0, 0.0, 0.0]}     # ^tool0H_c, as a hand-eye calibration gives it
features:
  kind: coplanar_points
  frame: world
  pose: {xyz: [0.5, 0.1, 0.0], rpy: [3.141592653589793, 0.0, 0.0]}   # the tag on the table, face up
  points: [[0.05, 0.05], [-0.05, 0.05], [-0.05, -0.05], [0.05, -0.05], [0.025, 0.0]]
model_space:
  kind: box_torus
  workspace: {delta_min: 0.3, delta_max: 0.9, theta_max: 1.0}
  K: [1.0, 1.0, 1.0, 2.0, 2.0]   # the tilts weigh more: the close camera makes the translations stiff
  kappa: [0.5]
goal:
  q: [-0.0183, -1.5303, 1.3548, -1.3953, -1.5708, 3.1233]
dynamics:
  gravity: [0.0, 0.0, -9.81]
  links: from-urdf
controller:
  Kd: 1.0
  Kp: 10.0
  gravity_compensation: true
