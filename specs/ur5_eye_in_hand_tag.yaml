# Eye-in-hand with a real camera: the UR5 of specs/ur5_eye_in_hand.yaml carries the calibrated
# webcam of cameras/webcam_640x480.yaml (plumb_bob distortion) on its flange and servoes it over a
# 10 cm ArUco marker (4x4_50, id 9) lying on the table, its four corners the features.
name: ur5_eye_in_hand_tag
description: UR5 from its URDF carrying a calibrated camera, an ArUco marker on the table (eye-in-hand)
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
  calibration: cameras/webcam_640x480.yaml
  mounted_on: tool0
  pose: {xyz: [0.0, 0.0, 0.02], rpy: [0.0, 0.0, 0.0]}     # ^tool0H_c, as a hand-eye calibration gives it
features:
  kind: tag
  dictionary: aruco_4x4_50
  id: 9
  size: 0.1
  frame: world
  pose: {xyz: [0.5, 0.1, 0.0], rpy: [3.141592653589793, 0.0, 0.0]}   # the tag on the table, face up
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
