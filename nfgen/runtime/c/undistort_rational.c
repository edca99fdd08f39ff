/* requires: */
/* The ideal pixel ideal[0..2) of the raw pixel raw[0..2) under the rational (and plumb_bob)
   lens model k8 = (k1, k2, p1, p2, k3, k4, k5, k6) of the camera (fx, fy, cx, cy): Newton's
   method on distort(x, y) = ((u - cx) / fx, (v - cy) / fy) from that point, at most `newton`
   steps of the 2 x 2 Jacobian, stopping once a step is below `step`.  Returns 1 when the
   distortion of the result lands within `tolerance` px of the raw pixel and x^2 + y^2 <= r2_max
   (the disk where nfgen checked the model one-to-one), else 0 (ideal then unset).  ideal may
   alias raw. */
static int nfr_undistort_rational(const double *raw, const double *camera, const double *k8, double r2_max,
                                  int newton, double step, double tolerance, double *ideal)
{
    const double fx = camera[0], fy = camera[1], cx = camera[2], cy = camera[3];
    const double k1 = k8[0], k2 = k8[1], p1 = k8[2], p2 = k8[3], k3 = k8[4], k4 = k8[5], k5 = k8[6], k6 = k8[7];
    const double xd = (raw[0] - cx) / fx, yd = (raw[1] - cy) / fy;
    double x = xd, y = yd, s, a, ex, ey;
    int i;
    for (i = 0; i < newton; ++i) {
        const double s_ = x * x + y * y;
        const double num = 1.0 + s_ * (k1 + s_ * (k2 + s_ * k3));
        const double den = 1.0 + s_ * (k4 + s_ * (k5 + s_ * k6));
        const double a_ = num / den;
        const double da = ((k1 + s_ * (2.0 * k2 + s_ * 3.0 * k3)) * den - num * (k4 + s_ * (2.0 * k5 + s_ * 3.0 * k6)))
                          / (den * den);
        const double fx_ = x * a_ + 2.0 * p1 * x * y + p2 * (s_ + 2.0 * x * x) - xd;
        const double fy_ = y * a_ + p1 * (s_ + 2.0 * y * y) + 2.0 * p2 * x * y - yd;
        const double j11 = a_ + 2.0 * x * x * da + 2.0 * p1 * y + 6.0 * p2 * x;
        const double j12 = 2.0 * x * y * da + 2.0 * p1 * x + 2.0 * p2 * y;
        const double j22 = a_ + 2.0 * y * y * da + 6.0 * p1 * y + 2.0 * p2 * x;
        const double det = j11 * j22 - j12 * j12;
        const double dx = (j22 * fx_ - j12 * fy_) / det, dy = (j11 * fy_ - j12 * fx_) / det;
        x -= dx;
        y -= dy;
        if (fabs(dx) + fabs(dy) <= step) {
            break;
        }
    }
    s = x * x + y * y;
    a = (1.0 + s * (k1 + s * (k2 + s * k3))) / (1.0 + s * (k4 + s * (k5 + s * k6)));
    ex = fx * (x * a + 2.0 * p1 * x * y + p2 * (s + 2.0 * x * x) - xd);
    ey = fy * (y * a + p1 * (s + 2.0 * y * y) + 2.0 * p2 * x * y - yd);
    if (!(fabs(ex) <= tolerance && fabs(ey) <= tolerance && s <= r2_max)) {
        return 0;
    }
    ideal[0] = fx * x + cx;
    ideal[1] = fy * y + cy;
    return 1;
}
