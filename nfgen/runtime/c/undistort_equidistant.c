/* requires: */
/* The ideal pixel ideal[0..2) of the raw pixel raw[0..2) under the equidistant (fisheye) lens
   model k4 = (k1, k2, k3, k4) of the camera (fx, fy, cx, cy): Newton's method on
   theta (1 + k1 theta^2 + ... + k4 theta^8) = theta_d = |((u - cx) / fx, (v - cy) / fy)| from
   theta = theta_d, at most `newton` steps, stopping once a step is below `step`; the ideal point
   is tan(theta) / theta_d times the distorted one.  Returns 1 when the result's theta_d is within
   `tolerance` px of the raw one and 0 <= theta <= theta_max (where nfgen checked the model
   one-to-one), else 0 (ideal then unset).  ideal may alias raw. */
static int nfr_undistort_equidistant(const double *raw, const double *camera, const double *k4, double theta_max,
                                     int newton, double step, double tolerance, double *ideal)
{
    const double fx = camera[0], fy = camera[1], cx = camera[2], cy = camera[3];
    const double xd = (raw[0] - cx) / fx, yd = (raw[1] - cy) / fy;
    const double theta_d = sqrt(xd * xd + yd * yd);
    const double focal = fabs(fx) > fabs(fy) ? fabs(fx) : fabs(fy);
    double theta = theta_d, t2, f, scale;
    int i;
    for (i = 0; i < newton; ++i) {
        const double t2_ = theta * theta;
        const double f_ = theta * (1.0 + t2_ * (k4[0] + t2_ * (k4[1] + t2_ * (k4[2] + t2_ * k4[3])))) - theta_d;
        const double d = f_ / (1.0 + t2_ * (3.0 * k4[0] + t2_ * (5.0 * k4[1] + t2_ * (7.0 * k4[2] + t2_ * 9.0 * k4[3]))));
        theta -= d;
        if (fabs(d) <= step) {
            break;
        }
    }
    t2 = theta * theta;
    f = theta * (1.0 + t2 * (k4[0] + t2 * (k4[1] + t2 * (k4[2] + t2 * k4[3])))) - theta_d;
    if (!(fabs(f) * focal <= tolerance && theta >= 0.0 && theta <= theta_max)) {
        return 0;
    }
    scale = theta_d > 0.0 ? tan(theta) / theta_d : 1.0;
    ideal[0] = fx * xd * scale + cx;
    ideal[1] = fy * yd * scale + cy;
    return 1;
}
