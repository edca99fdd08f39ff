%YAML:1.0
---
# A 640 x 480 wide-angle webcam, in the cv::FileStorage format of OpenCV's calibrateCamera
# tools (samples/cpp/calibration.cpp), plumb_bob distortion (k1, k2, p1, p2, k3).  The numbers
# are nfgen's own, chosen typical of such a lens (barrel distortion moving the sensor's corners
# by some 50 px); they are not a calibration of one physical camera.
calibration_time: "2026-12-22 12:00:00"
image_width: 640
image_height: 480
board_width: 9
board_height: 6
square_size: 0.025
flags: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 6.5372e+02, 0., 3.1842e+02, 0., 6.5208e+02, 2.4193e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -4.12e-01, 2.28e-01, 1.2e-03, -6.5e-04, -7.1e-02 ]
avg_reprojection_error: 2.1e-01
