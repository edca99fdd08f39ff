/* requires: */
/* Writes NaN to all n values: outputs are never left holding a plausible number. */
static void nfr_fill_nan(double *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        x[i] = (double)NAN;
    }
}
