/* requires: copy solve6 exp_so3 */
/* One trial step from (rot, t): solve (J^T J + damping diag(J^T J)) step = -J^T r and move to
   (exp([w]x) rot, t + dt) in (rot2, t2); *size is the largest |step| entry.  0 if not SPD. */
static int nfr_trial_pose(const double *jtj, const double *jtr, double damping, const double *rot,
                          const double *t, double *rot2, double *t2, double *size)
{
    double damped[36], minus[6], step[6], e[9];
    int i, j;
    nfr_copy(damped, jtj, 36);
    for (i = 0; i < 6; ++i) {
        damped[i * 7] *= 1.0 + damping;
        minus[i] = -jtr[i];
    }
    if (!nfr_solve6(damped, minus, step)) {
        return 0;
    }
    *size = 0.0;
    for (i = 0; i < 6; ++i) {
        *size = fabs(step[i]) > *size ? fabs(step[i]) : *size;
    }
    nfr_exp_so3(step, e);
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            rot2[i * 3 + j] = e[i * 3] * rot[j] + e[i * 3 + 1] * rot[3 + j] + e[i * 3 + 2] * rot[6 + j];
        }
        t2[i] = t[i] + step[3 + i];
    }
    return 1;
}
