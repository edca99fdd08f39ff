/* requires: */
/* The squared reprojection error of the pose (rot, t) against the image y of the n body points
   (x_i, y_i, 0) through the intrinsics a (3x3), and its Gauss-Newton system J^T J (6x6), J^T r in
   (w, dt) for rot <- exp([w]x) rot, t <- t + dt.  Returns -1 when a point is not in front of
   the camera. */
static double nfr_reprojection(const double *y, int n, const double (*body)[2], const double *a, const double *rot,
                               const double *t, double *jtj, double *jtr)
{
    double cost = 0.0;
    int i, j, k, c;
    for (i = 0; i < 36; ++i) {
        jtj[i] = 0.0;
    }
    for (i = 0; i < 6; ++i) {
        jtr[i] = 0.0;
    }
    for (i = 0; i < n; ++i) {
        double rb[3], p[3];
        for (j = 0; j < 3; ++j) {
            rb[j] = rot[j * 3] * body[i][0] + rot[j * 3 + 1] * body[i][1];
            p[j] = rb[j] + t[j];
        }
        if (!(p[2] > 0.0)) {
            return -1.0;
        }
        for (c = 0; c < 2; ++c) {
            const double image = (a[c * 3] * p[0] + a[c * 3 + 1] * p[1] + a[c * 3 + 2] * p[2]) / p[2];
            const double r = image - y[2 * i + c];
            double dp[3], row[6];
            cost += r * r;
            for (j = 0; j < 3; ++j) {
                dp[j] = (a[c * 3 + j] - (j == 2 ? image : 0.0)) / p[2];
            }
            /* d p / d w = -[R b]x, d p / d t = I */
            row[0] = dp[2] * rb[1] - dp[1] * rb[2];
            row[1] = dp[0] * rb[2] - dp[2] * rb[0];
            row[2] = dp[1] * rb[0] - dp[0] * rb[1];
            row[3] = dp[0]; row[4] = dp[1]; row[5] = dp[2];
            for (j = 0; j < 6; ++j) {
                jtr[j] += row[j] * r;
                for (k = 0; k < 6; ++k) {
                    jtj[j * 6 + k] += row[j] * row[k];
                }
            }
        }
    }
    return cost;
}
