# A ROS camera_info file (camera_calibration's format) with the rational model; nfgen's own numbers.
image_width: 752
image_height: 480
camera_name: test_rational
camera_matrix:
  rows: 3
  cols: 3
  data: [462.1, 0.0, 371.5, 0.0, 461.3, 238.2, 0.0, 0.0, 1.0]
distortion_model: rational_polynomial
distortion_coefficients:
  rows: 1
  cols: 8
  data: [1.52, 0.31, 0.0007, -0.0004, 0.008, 1.83, 0.62, 0.041]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [455.0, 0.0, 370.0, 0.0, 0.0, 455.0, 240.0, 0.0, 0.0, 0.0, 1.0, 0.0]
