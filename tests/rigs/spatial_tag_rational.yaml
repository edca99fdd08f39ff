# specs/spatial_tag.yaml seen through a ROS camera_info file with the rational lens model (tests/test_lens.py).
name: spatial_tag_rational
description: Free body in SE(3) carrying an ArUco marker, calibrated webcam with lens distortion
configuration:
  kind: se3
camera:
  kind: pinhole
  calibration: ../cameras/ros_rational.yaml
features:
  kind: tag
  dictionary: aruco_4x4_50
  id: 7
  size: 0.08
model_space:
  kind: box_torus
  workspace: {delta_min: 0.5, delta_max: 1.5, theta_max: 1.0}
  K: [1.0, 1.0, 1.0, 0.5, 0.5]
  kappa: [0.5]
goal:
  q: [0.05, -0.03, 1.0, 0.2, -0.1, 0.4]
dynamics:
  # a 0.1 x 0.1 x 0.01 m plate of 0.3 kg carrying the marker, floating free (no gravity); its
  # centre of mass 5 mm behind the marker's face
  body: {mass: 0.3, com: [0.0, 0.0, 0.005], inertia: [2.525e-4, 2.525e-4, 5.0e-4, 0.0, 0.0, 0.0]}
controller:
  Kd: 1.0
