/* requires: */
/* The squared reprojection error of the pose (rot, t) against the image y of the n body points
   (x_i, y_i, 0) through the intrinsics a (3x3), and, unless jac is NULL, the residual r (2n: u then
   v of each point) and its Jacobian J (2n x 6, row-major) in (w, dt) for rot <- exp([w]x) rot,
   t <- t + dt.  Returns -1 when a point is not in front of the camera. */
static double nfr_reprojection(const double *y, int n, const double (*body)[2], const double *a, const double *rot,
                               const double *t, double *jac, double *r)
{
    double cost = 0.0;
    int i, c;
    for (i = 0; i < n; ++i) {
        const double b0 = body[i][0], b1 = body[i][1];
        const double rb0 = rot[0] * b0 + rot[1] * b1, rb1 = rot[3] * b0 + rot[4] * b1, rb2 = rot[6] * b0 + rot[7] * b1;
        const double p0 = rb0 + t[0], p1 = rb1 + t[1], p2 = rb2 + t[2];
        double iz;
        if (!(p2 > 0.0)) {
            return -1.0;
        }
        iz = 1.0 / p2;
        for (c = 0; c < 2; ++c) {
            const double image = (a[c * 3] * p0 + a[c * 3 + 1] * p1 + a[c * 3 + 2] * p2) * iz;
            const double e = image - y[2 * i + c];
            cost += e * e;
            if (jac != NULL) {
                /* the row of J: d image / d p times [-[R b]x | I] */
                const double d0 = a[c * 3] * iz, d1 = a[c * 3 + 1] * iz, d2 = (a[c * 3 + 2] - image) * iz;
                double *row = jac + (2 * i + c) * 6;
                row[0] = d2 * rb1 - d1 * rb2;
                row[1] = d0 * rb2 - d2 * rb0;
                row[2] = d1 * rb0 - d0 * rb1;
                row[3] = d0;
                row[4] = d1;
                row[5] = d2;
                r[2 * i + c] = e;
            }
        }
    }
    return cost;
}
