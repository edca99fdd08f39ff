/* requires: */
/* The two rotations of a plane that the homography h (body plane, centred, to the normalised
   image; h[8] = 1) allows, by Collins and Bartoli's infinitesimal plane-based pose (IPPE, 2014):
   at the body's centroid, imaged at v = (h_02, h_12), the homography's Jacobian J (2x2) equals
   gamma [I | -v] R_v Rt, where R_v turns the optical axis onto the ray of v and Rt is the top-left
   2x2 block of R_v^T R.  Rt = B^-1 J / gamma with B = [I | -v] R_v (2x2 columns) and gamma the
   largest singular value of B^-1 J; its third row follows up to one sign (the mirror pair r1, r2),
   the third column is the cross product.  0 when J is (numerically) zero. */
static int nfr_ippe(const double *h, double *r1, double *r2)
{
    const double p = h[2], q = h[5];
    const double j00 = h[0] - h[6] * p, j01 = h[1] - h[7] * p, j10 = h[3] - h[6] * q, j11 = h[4] - h[7] * q;
    const double norm = sqrt(p * p + q * q + 1.0);
    const double dx = p / norm, dy = q / norm, dz = 1.0 / norm, k = 1.0 / (1.0 + dz);
    /* R_v = I + [e3 x d]x + [e3 x d]x^2 / (1 + d_z): the rotation taking the optical axis to d */
    const double rv[9] = { 1.0 - k * dx * dx, -k * dx * dy, dx,
                           -k * dx * dy, 1.0 - k * dy * dy, dy,
                           -dx, -dy, dz };
    const double b00 = rv[0] - p * rv[6], b01 = rv[1] - p * rv[7], b10 = rv[3] - q * rv[6], b11 = rv[4] - q * rv[7];
    const double det = b00 * b11 - b01 * b10;
    double a00, a01, a10, a11, s00, s01, s11, gamma, c0, c1, r[9];
    int sign, i, j;
    if (!(fabs(det) > 0.0)) {
        return 0;
    }
    a00 = (b11 * j00 - b01 * j10) / det;
    a01 = (b11 * j01 - b01 * j11) / det;
    a10 = (b00 * j10 - b10 * j00) / det;
    a11 = (b00 * j11 - b10 * j01) / det;
    s00 = a00 * a00 + a10 * a10;
    s01 = a00 * a01 + a10 * a11;
    s11 = a01 * a01 + a11 * a11;
    gamma = sqrt(0.5 * (s00 + s11 + sqrt((s00 - s11) * (s00 - s11) + 4.0 * s01 * s01)));
    if (!(gamma > 0.0)) {
        return 0;
    }
    a00 /= gamma; a01 /= gamma; a10 /= gamma; a11 /= gamma;
    c0 = sqrt(fmax(0.0, 1.0 - a00 * a00 - a10 * a10));
    c1 = sqrt(fmax(0.0, 1.0 - a01 * a01 - a11 * a11));
    if (a00 * a01 + a10 * a11 > 0.0) {
        c1 = -c1; /* the columns of R_v^T R are orthogonal: c0 c1 = -(a00 a01 + a10 a11) */
    }
    for (sign = 0; sign < 2; ++sign) {
        const double z0 = sign ? -c0 : c0, z1 = sign ? -c1 : c1;
        double *out = sign ? r2 : r1;
        r[0] = a00; r[1] = a01; r[2] = a10 * z1 - z0 * a11;
        r[3] = a10; r[4] = a11; r[5] = z0 * a01 - a00 * z1;
        r[6] = z0; r[7] = z1; r[8] = a00 * a11 - a10 * a01;
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j) {
                out[i * 3 + j] = rv[i * 3] * r[j] + rv[i * 3 + 1] * r[3 + j] + rv[i * 3 + 2] * r[6 + j];
            }
        }
    }
    return 1;
}
