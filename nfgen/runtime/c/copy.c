/* requires: */
/* to[0..n) = from[0..n). */
static void nfr_copy(double *to, const double *from, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        to[i] = from[i];
    }
}
