/* requires: */
/* The normalised image point m = pi(A^-1 (u, v, 1)) of pixel i of y, through the inverse
   intrinsics a_inv (3x3, row-major). */
static void nfr_normalised_image(const double *y, int i, const double *a_inv, double *m)
{
    const double u = y[2 * i], v = y[2 * i + 1];
    const double w = a_inv[6] * u + a_inv[7] * v + a_inv[8];
    m[0] = (a_inv[0] * u + a_inv[1] * v + a_inv[2]) / w;
    m[1] = (a_inv[3] * u + a_inv[4] * v + a_inv[5]) / w;
}
