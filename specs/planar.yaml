# Example 1 of Cowan, Weingarten and Koditschek (Section 4.1): a planar rigid body with three
# collinear features on its edge, seen by a planar pinhole camera of unit focal length.
name: planar
description: Planar body, 1-D camera (Section 4.1)
configuration:
  kind: se2
  coordinates: [T_x, T_y, theta]
camera:
  kind: pinhole_1d
  fov: {alpha_min: -0.6, alpha_max: 0.6}   # radians from the optical axis
features:
  kind: collinear_points
  l: [-0.2, 0.0, 0.25]                      # offsets along the body x-axis
model_space:
  kind: ordered_interval
  collars: [0.05, 0.05, 0.05, 0.05]         # rho_0..rho_3, image units
  k: 5                                       # > (2n+3)/2 = 4.5
goal:
  q: [0.0, 2.0, 0.0]
dynamics:
  # a planar body on an air table (no gravity in the plane): mass [kg], centre of mass in the
  # body frame [m], moment of inertia about it [kg m^2]
  body: {mass: 1.0, com: [0.02, 0.0], inertia: 0.01}
controller:
  Kd: [1.0, 1.0, 1.0]
