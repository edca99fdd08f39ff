# A Kalibr camchain with one equidistant (fisheye) camera; nfgen's own numbers.
cam0:
  camera_model: pinhole
  intrinsics: [281.5, 280.9, 321.7, 239.4]
  distortion_model: equidistant
  distortion_coeffs: [-0.0131, 0.0248, -0.0153, 0.0031]
  resolution: [640, 480]
  rostopic: /cam0/image_raw
