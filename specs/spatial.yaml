# Example 3 of Cowan, Weingarten and Koditschek (Section 4.3): a free rigid body with four
# coplanar feature points on one face, seen by a perspective camera; the inverse camera map
# c^-1 reconstructs the pose and the NF lives on [-1, 1]^5 x S^1.
name: spatial
description: Free body in SE(3), four coplanar points, perspective camera (Section 4.3)
configuration:
  kind: se3                  # q = (T_x, T_y, T_z, phi, psi, theta), H = h1(T) h2(phi, psi, theta) (31)
camera:
  kind: pinhole
  intrinsics: {fx: 800.0, fy: 800.0, cx: 320.0, cy: 240.0, skew: 0.0}
  fov: {y_min: [0.0, 0.0], y_max: [640.0, 480.0]}
features:
  kind: coplanar_points      # on the face z = 0 of the body [m]
  points: [[-0.06, -0.04], [0.06, -0.04], [0.05, 0.05], [-0.05, 0.04]]
model_space:
  kind: box_torus
  workspace: {delta_min: 0.5, delta_max: 1.5, theta_max: 1.0}   # (29), (32)
  K: [1.0, 1.0, 1.0, 0.5, 0.5]
  kappa: [0.5]
goal:
  q: [0.05, -0.03, 1.0, 0.2, -0.1, 0.4]
dynamics:
  # a 0.16 x 0.12 x 0.01 m plate of 0.5 kg, floating free (no gravity); its centre of mass 5 mm
  # behind the feature face, in the frame the points are written in
  body: {mass: 0.5, com: [0.0, 0.0, 0.005], inertia: [6.04e-4, 1.071e-3, 1.667e-3, 0.0, 0.0, 0.0]}
controller:
  Kd: 1.0
