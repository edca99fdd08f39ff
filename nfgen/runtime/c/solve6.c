/* requires: */
/* Solves the 6 x 6 symmetric positive definite system m x = b by Cholesky (m is overwritten by
   its factor); 0 if m is not positive definite. */
static int nfr_solve6(double *m, const double *b, double *x)
{
    int i, j, k;
    for (j = 0; j < 6; ++j) {
        double d = m[j * 6 + j];
        for (k = 0; k < j; ++k) {
            d -= m[j * 6 + k] * m[j * 6 + k];
        }
        if (!(d > 0.0)) {
            return 0;
        }
        m[j * 6 + j] = sqrt(d);
        for (i = j + 1; i < 6; ++i) {
            double e = m[i * 6 + j];
            for (k = 0; k < j; ++k) {
                e -= m[i * 6 + k] * m[j * 6 + k];
            }
            m[i * 6 + j] = e / m[j * 6 + j];
        }
    }
    for (i = 0; i < 6; ++i) {
        double e = b[i];
        for (k = 0; k < i; ++k) {
            e -= m[i * 6 + k] * x[k];
        }
        x[i] = e / m[i * 6 + i];
    }
    for (i = 5; i >= 0; --i) {
        double e = x[i];
        for (k = i + 1; k < 6; ++k) {
            e -= m[k * 6 + i] * x[k];
        }
        x[i] = e / m[i * 6 + i];
    }
    return 1;
}
