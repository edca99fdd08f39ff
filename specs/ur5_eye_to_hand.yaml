# A UR5 from its URDF (specs/robots/ur5.urdf, ur_description's) carrying a 10 cm tag on its flange,
# watched by a fixed camera 0.8 m in front of it (eye-to-hand).  The tag's five points: its
# corners and one mark that breaks the square's symmetry (a square's image is the same after a
# quarter turn, so its camera map would not be one-to-one).  The limits keep one branch of the
# inverse kinematics (shoulder and elbow up, the wrist away from wrist_2 = 0, pi); wrist_3 turns
# freely.  Goal: the tag 0.5 m in front of the base, facing the camera.
name: ur5_eye_to_hand
description: UR5 from its URDF, a tag of five points on the flange, fixed camera (eye-to-hand)
configuration:
  kind: urdf
  file: robots/ur5.urdf
  base: base_link
  tip: tool0
  tool: [{rot_x: 3.141592653589793}]     # the tag's face looks out of the flange, at the camera
  limits:
    shoulder_pan_joint: [-1.0, 1.0]
    shoulder_lift_joint: [-1.9, -1.0]
    elbow_joint: [0.9, 2.2]
    wrist_1_joint: [-1.0, 1.0]
    wrist_2_joint: [0.3, 2.8]
camera:
  kind: pinhole
  intrinsics: {fx: 800.0, fy: 800.0, cx: 320.0, cy: 240.0, skew: 0.0}
  fov: {y_min: [0.0, 0.0], y_max: [640.0, 480.0]}
  extrinsics:
    look_at: {eye: [1.3, 0.1, 0.4], target: [0.5, 0.1, 0.4], up: [0.0, 0.0, 1.0]}
features:
  kind: coplanar_points
  points: [[0.05, 0.05], [-0.05, 0.05], [-0.05, -0.05], [0.05, -0.05], [0.025, 0.0]]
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
