/* requires: */
/* exp([w]x) (3x3, row-major) by Rodrigues' formula, its series where |w|^2 < NFR_SMALL_ANGLE. */
static void nfr_exp_so3(const double *w, double *e)
{
    const double t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    double a, b;
    if (t2 < NFR_SMALL_ANGLE) {
        a = 1.0 - t2 / 6.0;
        b = 0.5 - t2 / 24.0;
    } else {
        const double t = sqrt(t2);
        a = sin(t) / t;
        b = (1.0 - cos(t)) / t2;
    }
    e[0] = 1.0 - b * (w[1] * w[1] + w[2] * w[2]);
    e[4] = 1.0 - b * (w[0] * w[0] + w[2] * w[2]);
    e[8] = 1.0 - b * (w[0] * w[0] + w[1] * w[1]);
    e[1] = -a * w[2] + b * w[0] * w[1]; e[3] = a * w[2] + b * w[0] * w[1];
    e[2] = a * w[1] + b * w[0] * w[2]; e[6] = -a * w[1] + b * w[0] * w[2];
    e[5] = -a * w[0] + b * w[1] * w[2]; e[7] = a * w[0] + b * w[1] * w[2];
}
