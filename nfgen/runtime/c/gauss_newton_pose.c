/* requires: copy exp_so3 reprojection normal_equations solve_spd */
/* At most NFR_GAUSS_NEWTON trials of a structured quasi-Newton method on the reprojection error
   from (rot, t), whose error is cost: each solves (J^T J + S) step = -J^T r and tries
   (exp([a w]x) rot, t + a dt).  S stands in for the second-order term sum r_i Hess r_i that
   Gauss-Newton drops, by the secant update of Dennis, Gay and Welsch (NL2SOL, 1981) from
   y# = (J_new - J)^T r_new; where the plate's tilt is nearly ambiguous that term is what makes
   the valley of the error flat, and Gauss-Newton alone crawls along it.  S = 0 again when
   J^T J + S is not positive definite.  A trial that does not lower the error quarters a (the same
   direction again); one that does is kept and a returns towards 1.  After a kept step it stops
   once the step left to take is below NFR_CONVERGED (its largest entry: far above rounding, so the
   count does not depend on compiler flags), and gives up (returns -1) once the error is above
   `abandon` (negative: never) or, given the other plane pose's refined (other_rot, other_t), once
   it comes within NFR_SAME of it (the same minimum).  work holds 28 n doubles.  Returns the
   squared reprojection error at the final (rot, t). */
static double nfr_gauss_newton_pose(const double *y, int n, const double (*body)[2], const double *a, double *rot,
                                    double *t, double cost, double abandon, const double *other_rot,
                                    const double *other_t, double *work)
{
    double *jac = work, *r = work + 12 * n, *jac2 = work + 14 * n, *r2 = work + 26 * n;
    double s[36], jtj[36], m[36], jtr[6], minus[6], step[6], w[3], e[9], rot2[9], t2[3], alpha = 1.0;
    int it, i, j, solved = 0, kept = 0;
    for (i = 0; i < 36; ++i) {
        s[i] = 0.0;
    }
    for (i = 0; i < 6; ++i) {
        jtr[i] = 0.0;
        step[i] = 0.0;
    }
    if (!(nfr_reprojection(y, n, body, a, rot, t, jac, r) >= 0.0)) {
        return -1.0;
    }
    for (it = 0; it < NFR_GAUSS_NEWTON && cost > 0.0; ++it) {
        double next;
        if (!solved) {
            double largest = 0.0;
            nfr_normal_equations(jac, r, 2 * n, jtj, jtr);
            for (i = 0; i < 36; ++i) {
                m[i] = jtj[i] + s[i];
            }
            for (i = 0; i < 6; ++i) {
                minus[i] = -jtr[i];
            }
            if (!nfr_solve_spd(m, minus, step, 6, 0.0)) {
                for (i = 0; i < 36; ++i) {
                    s[i] = 0.0;
                }
                nfr_copy(m, jtj, 36);
                if (!nfr_solve_spd(m, minus, step, 6, 0.0)) {
                    break;
                }
            }
            for (i = 0; i < 6; ++i) {
                largest = fabs(step[i]) > largest ? fabs(step[i]) : largest;
            }
            if (kept && largest < NFR_CONVERGED) {
                break;
            }
            solved = 1;
        }
        for (i = 0; i < 3; ++i) {
            w[i] = alpha * step[i];
        }
        nfr_exp_so3(w, e);
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j) {
                rot2[i * 3 + j] = e[i * 3] * rot[j] + e[i * 3 + 1] * rot[3 + j] + e[i * 3 + 2] * rot[6 + j];
            }
            t2[i] = t[i] + alpha * step[3 + i];
        }
        next = nfr_reprojection(y, n, body, a, rot2, t2, jac2, r2);
        if (!(next >= 0.0 && next <= cost)) {
            alpha *= 0.25;
            continue;
        }
        {
            /* the secant update of S along the kept step d = a step */
            double d[6], ysharp[6], yy[6], v[6], yd = 0.0, vd = 0.0;
            int k;
            for (i = 0; i < 6; ++i) {
                d[i] = alpha * step[i];
                ysharp[i] = 0.0;
                yy[i] = -jtr[i];
            }
            for (k = 0; k < 2 * n; ++k) {
                for (i = 0; i < 6; ++i) {
                    ysharp[i] += (jac2[k * 6 + i] - jac[k * 6 + i]) * r2[k];
                    yy[i] += jac2[k * 6 + i] * r2[k];
                }
            }
            for (i = 0; i < 6; ++i) {
                v[i] = ysharp[i];
                for (j = 0; j < 6; ++j) {
                    v[i] -= s[i * 6 + j] * d[j];
                }
                yd += yy[i] * d[i];
            }
            for (i = 0; i < 6; ++i) {
                vd += v[i] * d[i];
            }
            if (yd > 0.0) {
                for (i = 0; i < 6; ++i) {
                    for (j = 0; j < 6; ++j) {
                        s[i * 6 + j] += (v[i] * yy[j] + yy[i] * v[j]) / yd - vd * yy[i] * yy[j] / (yd * yd);
                    }
                }
            }
        }
        nfr_copy(rot, rot2, 9);
        nfr_copy(t, t2, 3);
        nfr_copy(jac, jac2, 12 * n);
        nfr_copy(r, r2, 2 * n);
        cost = next;
        solved = 0;
        kept = 1;
        alpha = alpha < 0.25 ? 4.0 * alpha : 1.0;
        if (abandon >= 0.0 && cost > abandon) {
            return -1.0;
        }
        if (other_rot != NULL) {
            double apart = 0.0, scale = 0.0;
            for (i = 0; i < 9; ++i) {
                apart = fabs(rot[i] - other_rot[i]) > apart ? fabs(rot[i] - other_rot[i]) : apart;
            }
            for (i = 0; i < 3; ++i) {
                scale = fabs(other_t[i]) > scale ? fabs(other_t[i]) : scale;
            }
            for (i = 0; i < 3; ++i) {
                apart = fabs(t[i] - other_t[i]) / scale > apart ? fabs(t[i] - other_t[i]) / scale : apart;
            }
            if (apart < NFR_SAME) {
                return -1.0;
            }
        }
    }
    return cost;
}
