# Example 2 of Cowan, Weingarten and Koditschek (Section 4.2, Appendix A): the 3-DOF Buehler arm
# with a pointer on the tip of its paddle, seen by a perspective camera.
#
# The paper's reference for the Buehler kinematics is not public; this models it from Section
# 4.2 and Appendix B: the waist q1 and the shoulder q2 (with a shoulder offset delta) place the
# tip of a paddle of length varrho, so that for delta = 0 the tip moves on a sphere of radius
# varrho; the wrist q3 spins the pointer about the paddle's axis, in the plane tangent to that
# sphere.  The camera looks at the sphere from 3 varrho away, so that every ray of its field of
# view crosses the reachable tip surface once, away from the singularity of the shoulder axis.
name: buehler
description: Buehler arm with a pointer feature, perspective camera (Section 4.2)
parameters:
  varrho: 0.5        # paddle length [m]
  delta: 0.02        # shoulder offset [m]
configuration:
  kind: chain
  joints: [q1, q2, q3]
  transforms:        # ^wH_b(q) = R_z(q1) T_x(delta) R_x(q2) R_z(q3)
    - rot_z: q1
    - trans_x: delta
    - rot_x: q2
    - rot_z: q3
  limits:            # the base joint set R of Section 4.2.2; the wrist q3 is free (a circle)
    q1: [-1.2, 1.2]
    q2: [-2.0, -0.2]
camera:
  kind: pinhole
  intrinsics: {fx: 1400.0, fy: 1400.0, cx: 264.0, cy: 256.0, skew: 0.0}
  fov: {y_min: [0.0, 0.0], y_max: [528.0, 512.0]}   # the paper's 528 x 512 pixel image
  extrinsics:
    look_at: {eye: [0.0, 1.2622064772118446, 0.8104534588022096], target: [0.0, 0.0, 0.0], up: [0.0, 0.0, 1.0]}
features:
  kind: pointer
  position: [0.0, 0.0, 0.5]    # ^b r: the tip of the paddle (0, 0, varrho)
  direction: [0.0, 1.0, 0.0]   # ^b v: along the tool y-axis
  normal: [0.0, 0.0, -1.0]     # ^b n: into the arm, for the facing set (23)
model_space:
  kind: box_torus
  collars: [20.0, 20.0]        # rho_1, rho_2 [pixels]
  K: [[1.0, 0.0], [0.0, 1.0]]
  kappa: [0.5]
goal:
  q: [0.0, -1.0, 0.5]
dynamics:
  # Plausible direct-drive parameters (the paper gives none; no gears, so no reflected motor
  # inertia): a waist hub, the paddle as a 0.5 m tube, the pointer disc at its tip.  Each link's
  # frame is the one right after its joint's rotation: q1's turns with the waist, q2's and q3's
  # have z along the paddle.
  gravity: [0.0, 0.0, -9.81]
  links:
    q1: {mass: 5.0, com: [0.0, 0.0, 0.0], inertia: [0.05, 0.05, 0.08, 0.0, 0.0, 0.0]}
    q2: {mass: 2.0, com: [0.0, 0.0, 0.25], inertia: [0.0417, 0.0417, 0.002, 0.0, 0.0, 0.0]}
    q3: {mass: 0.5, com: [0.0, 0.0, 0.5], inertia: [0.003, 0.001, 0.003, 0.0, 0.0, 0.0]}
controller:
  Kd: critical                 # K_d critically damping the loop linearised at q* (Section 5.2)
  Kp: 2.0                      # [N m]
  gravity_compensation: true   # u = -Kp D_q phi^T - K_d qdot + g(q)
