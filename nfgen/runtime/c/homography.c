/* requires: solve_spd */
/* The homography h (3x3, row-major, h[8] = 1) that takes the centred body points x_i (their
   centroid c removed from body) to the normalised image points m (A^-1 applied): the DLT in
   Hartley's normalisation (both point sets centred and scaled to a mean distance of sqrt 2), with
   h_22 = 1 and the 8 x 8 normal equations (least squares for n > 4, exact for n = 4).  0 when
   they are singular to NFR_SINGULAR (collinear points fix no homography). */
static int nfr_homography(const double *m, int n, const double (*body)[2], const double *c, double *h)
{
    double nrm[64], rhs[8], g[8], cm[2] = { 0.0, 0.0 }, sb = 0.0, sm = 0.0;
    int i, j, k, e;
    for (i = 0; i < n; ++i) {
        cm[0] += m[2 * i];
        cm[1] += m[2 * i + 1];
        sb += sqrt((body[i][0] - c[0]) * (body[i][0] - c[0]) + (body[i][1] - c[1]) * (body[i][1] - c[1]));
    }
    cm[0] /= (double)n;
    cm[1] /= (double)n;
    for (i = 0; i < n; ++i) {
        const double du = m[2 * i] - cm[0], dv = m[2 * i + 1] - cm[1];
        sm += sqrt(du * du + dv * dv);
    }
    if (!(sb > 0.0) || !(sm > 0.0)) {
        return 0;
    }
    sb = 1.4142135623730951 * (double)n / sb;
    sm = 1.4142135623730951 * (double)n / sm;
    for (i = 0; i < 64; ++i) {
        nrm[i] = 0.0;
    }
    for (i = 0; i < 8; ++i) {
        rhs[i] = 0.0;
    }
    for (i = 0; i < n; ++i) {
        const double bx = sb * (body[i][0] - c[0]), by = sb * (body[i][1] - c[1]);
        for (e = 0; e < 2; ++e) {
            /* row e of point i: M_e (h6 X + h7 Y + 1) = h_3e X + h_3e+1 Y + h_3e+2 */
            const double me = sm * (m[2 * i + e] - cm[e]);
            double row[8] = { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
            row[3 * e] = bx;
            row[3 * e + 1] = by;
            row[3 * e + 2] = 1.0;
            row[6] = -me * bx;
            row[7] = -me * by;
            for (j = 0; j < 8; ++j) {
                rhs[j] += row[j] * me;
                for (k = 0; k < 8; ++k) {
                    nrm[j * 8 + k] += row[j] * row[k];
                }
            }
        }
    }
    if (!nfr_solve_spd(nrm, rhs, g, 8, NFR_SINGULAR)) {
        return 0;
    }
    /* h = T_m^-1 Hn diag(sb, sb, 1), T_m^-1 = [1/sm 0 cm_x; 0 1/sm cm_y; 0 0 1] */
    for (j = 0; j < 3; ++j) {
        const double s = j < 2 ? sb : 1.0;
        const double third = (j < 2 ? g[6 + j] : 1.0) * s;
        h[j] = g[j] * s / sm + cm[0] * third;
        h[3 + j] = g[3 + j] * s / sm + cm[1] * third;
        h[6 + j] = third;
    }
    return 1;
}
