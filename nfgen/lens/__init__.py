"""Lens distortion (issue 34): a real camera's raw pixels are not the pinhole image (8).

`models` holds OpenCV's three models (the distortion map of normalised image points and its
Jacobian), `undistort` inverts one by Newton's method with a stated iteration budget, and
`ideal_box` computes the rectangle of the ideal image whose distorted image lies inside the
physical sensor, so that the model space's "in view" is a statement about the sensor.
The generated code's own undistortion is the runtime routine `undistort` (nfgen/runtime).
"""
