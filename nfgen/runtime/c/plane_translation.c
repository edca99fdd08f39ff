/* requires: solve_spd */
/* The translation t that, with the rotation rot, best aligns the centred body points (body - c)
   with the rays of the normalised image points m: least squares in the algebraic error
   [I | -m_i] (rot x_i + t) = 0, a 3 x 3 positive definite system.  0 if it is singular. */
static int nfr_plane_translation(const double *mi, int n, const double (*body)[2], const double *c,
                                 const double *rot, double *t)
{
    double s[9] = { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 }, rhs[3] = { 0.0, 0.0, 0.0 };
    int i;
    for (i = 0; i < n; ++i) {
        const double bx = body[i][0] - c[0], by = body[i][1] - c[1];
        const double px = rot[0] * bx + rot[1] * by, py = rot[3] * bx + rot[4] * by, pz = rot[6] * bx + rot[7] * by;
        const double *m = mi + 2 * i;
        const double mm = m[0] * m[0] + m[1] * m[1];
        s[0] += 1.0; s[2] -= m[0];
        s[4] += 1.0; s[5] -= m[1];
        s[8] += mm;
        /* rhs -= C_i^T C_i (rot x_i), C_i = [I | -m_i] */
        rhs[0] -= px - m[0] * pz;
        rhs[1] -= py - m[1] * pz;
        rhs[2] -= mm * pz - m[0] * px - m[1] * py;
    }
    s[6] = s[2];
    s[7] = s[5];
    return nfr_solve_spd(s, rhs, t, 3, 0.0);
}
