/* requires: */
/* Solves the n x n (n <= 8) symmetric positive definite system m x = b by Cholesky (m, row-major,
   is overwritten by its factor).  0 when a pivot is not above `tolerance` times its diagonal entry
   (tolerance 0: m is not positive definite; larger: m is numerically singular). */
static int nfr_solve_spd(double *m, const double *b, double *x, int n, double tolerance)
{
    int i, j, k;
    for (j = 0; j < n; ++j) {
        double d = m[j * n + j];
        const double scale = d;
        for (k = 0; k < j; ++k) {
            d -= m[j * n + k] * m[j * n + k];
        }
        if (!(d > tolerance * scale) || !(d > 0.0)) {
            return 0;
        }
        m[j * n + j] = sqrt(d);
        for (i = j + 1; i < n; ++i) {
            double e = m[i * n + j];
            for (k = 0; k < j; ++k) {
                e -= m[i * n + k] * m[j * n + k];
            }
            m[i * n + j] = e / m[j * n + j];
        }
    }
    for (i = 0; i < n; ++i) {
        double e = b[i];
        for (k = 0; k < i; ++k) {
            e -= m[i * n + k] * x[k];
        }
        x[i] = e / m[i * n + i];
    }
    for (i = n - 1; i >= 0; --i) {
        double e = x[i];
        for (k = i + 1; k < n; ++k) {
            e -= m[k * n + i] * x[k];
        }
        x[i] = e / m[i * n + i];
    }
    return 1;
}
