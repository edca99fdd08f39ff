# The PUMA 560 spec with its goal next to the wrist singularity (q5* = 0.05, q5 limited to [0.02, 1.6]):
# the limit q5 > 0.02 cuts the visible set, and Hess phi(q*) is ill-conditioned (lambda_min ~ 4e-4).
name: puma_wrist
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
    q2: [-0.2, 1.8]
    q3: [-4.0, -2.3]
    q4: [-1.5, 1.5]
    q5: [0.02, 1.6]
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
  workspace: {delta_min: 0.6, delta_max: 1.4, theta_max: 1.0}   # (29), (32)
  K: [1.0, 1.0, 1.0, 0.5, 0.5]
  kappa: [0.5]
goal:
  q: [0.0, 0.7853981633974483, -3.141592653589793, 0.0, 0.05, 0.0]
controller:
  Kd: 1.0
  # no `step`: alpha = 1 / lambda_max of the Hessian of phi at q*, half the largest step with
  # which q_{k+1} = q_k + alpha u_k settles there (Section 5.3; the manifest records both)
