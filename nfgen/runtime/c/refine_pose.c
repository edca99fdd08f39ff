/* requires: copy reprojection trial_pose */
/* Levenberg-Marquardt on the reprojection error from the closed-form pose (NFR_ITERATIONS trials,
   damping from NFR_DAMPING; a step is kept only if it lowers the error, and the damping grows
   tenfold when it does not, until it reaches NFR_DAMPING_LIMIT and no step would move the pose):
   the DLT pose projected onto SO(3) is not the least-squares pose, and with pixel noise the
   difference is many times the noise. */
static void nfr_refine_pose(const double *y, int n, const double (*body)[2], const double *a, double *rot, double *t)
{
    double jtj[36], jtr[6], jtj2[36], jtr2[6], rot2[9], t2[3], size;
    double cost = nfr_reprojection(y, n, body, a, rot, t, jtj, jtr), damping = NFR_DAMPING;
    int it;
    for (it = 0; it < NFR_ITERATIONS && cost > 0.0 && damping < NFR_DAMPING_LIMIT; ++it) {
        double next;
        if (!nfr_trial_pose(jtj, jtr, damping, rot, t, rot2, t2, &size)) {
            return;
        }
        next = nfr_reprojection(y, n, body, a, rot2, t2, jtj2, jtr2);
        if (!(next >= 0.0 && next < cost)) {
            damping *= 10.0;
            continue;
        }
        damping *= 0.1;
        nfr_copy(rot, rot2, 9);
        nfr_copy(t, t2, 3);
        nfr_copy(jtj, jtj2, 36);
        nfr_copy(jtr, jtr2, 6);
        cost = next;
    }
    /* Polish: where the error can no longer be seen to fall (its rounding is ~1e-16 of it, so
       ~1e-8 of the pose in the flattest direction), Newton on the normal equations still
       converges; take up to NFR_POLISH undamped steps while their entries are below NFR_POLISH_STEP. */
    for (it = 0; it < NFR_POLISH; ++it) {
        if (!nfr_trial_pose(jtj, jtr, 0.0, rot, t, rot2, t2, &size) || !(size < NFR_POLISH_STEP)) {
            return;
        }
        if (!(nfr_reprojection(y, n, body, a, rot2, t2, jtj, jtr) >= 0.0)) {
            return;
        }
        nfr_copy(rot, rot2, 9);
        nfr_copy(t, t2, 3);
    }
}
