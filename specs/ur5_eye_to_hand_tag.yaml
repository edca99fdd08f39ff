# The UR5 of specs/ur5_eye_to_hand.yaml with a real camera and a printed marker: a 10 cm ArUco
# marker (4x4_50, id 3) on the flange, its four corners the features (labelled by the detector, so
# the square's symmetry does not matter), watched by the calibrated webcam of
# cameras/webcam_640x480.yaml (plumb_bob distortion) fixed in front of the arm.
name: ur5_eye_to_hand_tag
description: UR5 from its URDF, an ArUco marker on the flange, a calibrated camera fixed in the world (eye-to-hand)
configuration:
  kind: urdf
  file: robots/ur5.urdf
  base: base_link
  tip: tool0
  tool: [{rot_x: 3.141592653589793}]
  limits:
    shoulder_pan_joint: [-1.0, 1.0]
    shoulder_lift_joint: [-1.9, -1.0]
    elbow_joint: [0.9, 2.2]
    wrist_1_joint: [-1.0, 1.0]
    wrist_2_joint: [0.3, 2.8]
camera:
  kind: pinhole
  calibration: cameras/webcam_640x480.yaml
  extrinsics:
    look_at: {eye: [1.3, 0.1, 0.4], target: [0.5, 0.1, 0.4], up: [0.0, 0.0, 1.0]}
features:
  kind: tag
  dictionary: aruco_4x4_50
  id: 3
  size: 0.1
model_space:
  kind: box_torus
  workspace: {delta_min: 0.5, delta_max: 1.2, theta_max: 1.0}
  K: [1.0, 1.0, 1.0, 0.5, 0.5]
  kappa: [0.5]
goal:
  q: [-0.022, -1.5152, 1.5633, -0.0481, 1.5488, 1.5708]
dynamics:
  gravity: [0.0, 0.0, -9.81]
  links: from-urdf
controller:
  Kd: 1.0
  Kp: 10.0
  gravity_compensation: true
