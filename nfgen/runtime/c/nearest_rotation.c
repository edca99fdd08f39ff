/* requires: jacobi */
/* The rotation nearest to m (3x3, Frobenius norm), by the largest eigenvector of Horn's 4x4
   matrix: the unit quaternion maximising tr(R^T m). */
static void nfr_nearest_rotation(const double *m, double *rot)
{
    double n4[16], v[16];
    double w, x, y, z;
    int i, best = 0;
    /* S = m^T in Horn's notation */
    const double sxx = m[0], sxy = m[3], sxz = m[6];
    const double syx = m[1], syy = m[4], syz = m[7];
    const double szx = m[2], szy = m[5], szz = m[8];
    n4[0] = sxx + syy + szz; n4[1] = syz - szy; n4[2] = szx - sxz; n4[3] = sxy - syx;
    n4[5] = sxx - syy - szz; n4[6] = sxy + syx; n4[7] = szx + sxz;
    n4[10] = -sxx + syy - szz; n4[11] = syz + szy;
    n4[15] = -sxx - syy + szz;
    n4[4] = n4[1]; n4[8] = n4[2]; n4[12] = n4[3]; n4[9] = n4[6]; n4[13] = n4[7]; n4[14] = n4[11];
    nfr_jacobi(n4, v, 4);
    for (i = 1; i < 4; ++i) {
        if (n4[i * 5] > n4[best * 5]) {
            best = i;
        }
    }
    w = v[best]; x = v[4 + best]; y = v[8 + best]; z = v[12 + best];
    rot[0] = 1.0 - 2.0 * (y * y + z * z); rot[1] = 2.0 * (x * y - w * z); rot[2] = 2.0 * (x * z + w * y);
    rot[3] = 2.0 * (x * y + w * z); rot[4] = 1.0 - 2.0 * (x * x + z * z); rot[5] = 2.0 * (y * z - w * x);
    rot[6] = 2.0 * (x * z - w * y); rot[7] = 2.0 * (y * z + w * x); rot[8] = 1.0 - 2.0 * (x * x + y * y);
}
