/* requires: */
/* Cyclic Jacobi: the n x n symmetric a (row-major) becomes diagonal (its eigenvalues) and the
   columns of v its eigenvectors.  Stops when the off-diagonal mass is below NFR_JACOBI_TOLERANCE
   of the total or after NFR_JACOBI_SWEEPS sweeps.  Fixed work, no allocation, n <= 9. */
static void nfr_jacobi(double *a, double *v, int n)
{
    int i, j, p, r, sweep;
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j) {
            v[i * n + j] = (i == j) ? 1.0 : 0.0;
        }
    }
    for (sweep = 0; sweep < NFR_JACOBI_SWEEPS; ++sweep) {
        double off = 0.0, total = 0.0;
        for (i = 0; i < n; ++i) {
            for (j = 0; j < n; ++j) {
                total += a[i * n + j] * a[i * n + j];
                if (i != j) {
                    off += a[i * n + j] * a[i * n + j];
                }
            }
        }
        if (!(off > NFR_JACOBI_TOLERANCE * total)) {
            return;
        }
        for (p = 0; p < n; ++p) {
            for (r = p + 1; r < n; ++r) {
                const double apr = a[p * n + r];
                double theta, t, c, s;
                int k;
                if (apr == 0.0) {
                    continue;
                }
                theta = (a[r * n + r] - a[p * n + p]) / (2.0 * apr);
                t = (theta >= 0.0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
                if (fabs(theta) > 1e150) {
                    t = 0.5 / theta;
                }
                c = 1.0 / sqrt(t * t + 1.0);
                s = t * c;
                for (k = 0; k < n; ++k) {
                    const double akp = a[k * n + p], akr = a[k * n + r];
                    a[k * n + p] = c * akp - s * akr;
                    a[k * n + r] = s * akp + c * akr;
                }
                for (k = 0; k < n; ++k) {
                    const double apk = a[p * n + k], ark = a[r * n + k];
                    a[p * n + k] = c * apk - s * ark;
                    a[r * n + k] = s * apk + c * ark;
                }
                for (k = 0; k < n; ++k) {
                    const double vkp = v[k * n + p], vkr = v[k * n + r];
                    v[k * n + p] = c * vkp - s * vkr;
                    v[k * n + r] = s * vkp + c * vkr;
                }
            }
        }
    }
}
