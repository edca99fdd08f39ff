/* requires: finite */
/* The line search of the position command (Section 5.3): the step from q to q_next is halved, at
   most `halvings` times, until predicted(context, q_next) is finite and, unless `recovering`,
   below phi_measured; 1 then, with q_next the step taken.  Else q is held (q_next = q) and 0 is
   returned: no step lands in D lower down, and the next image decides. */
static int nfr_line_search(const double *q, double *q_next, int n, int halvings, double phi_measured, int recovering,
    double (*predicted)(const void *context, const double *q_next), const void *context)
{
    int i, k;
    for (k = 0; k < halvings; ++k) {
        double phi = predicted(context, q_next);
        if (nfr_finite(&phi, 1) && (recovering || phi < phi_measured)) {
            return 1;
        }
        for (i = 0; i < n; ++i) {
            q_next[i] = q[i] + 0.5 * (q_next[i] - q[i]);
        }
    }
    for (i = 0; i < n; ++i) {
        q_next[i] = q[i];
    }
    return 0;
}
