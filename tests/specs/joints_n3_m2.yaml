# A box-torus spec with n = 3 bounded and m = 2 circular coordinates (Appendix A in general):
# five joints measured directly, three with limits (the box) and two continuous (the torus).
name: joints_n3_m2
configuration:
  kind: joint_space
  coordinates: [a, b, c, phi1, phi2]
  bounds:
    a: [-1.0, 2.0]
    b: [0.0, 1.0]
    c: [-3.0, -1.0]
model_space:
  kind: box_torus
  collars: [0.1, 0.05, 0.2]
  K: [[2.0, 0.3, 0.1], [0.3, 1.0, -0.2], [0.1, -0.2, 1.5]]
  kappa: [0.7, 1.3]
goal:
  q: [0.4, 0.3, -2.2, 2.5, -1.0]
controller:
  Kd: 1.5
  metric: [1.0, 2.0, 1.0, 0.5, 1.0]
