/* requires: finite fill_nan jacobi nearest_rotation refine_pose */
/* c^-1 (Section 4.3.2): the pose H = ^cH_b (4x4, row-major) from the image y of n coplanar body
   points (x_i, y_i, 0), given as body_raw, normalised (centred, mean distance sqrt 2, with a
   third coordinate 1) as body with t_body the 3x3 normalisation, and the intrinsics a and a^-1.
   The normalised DLT homography M between body and image points (least squares for n > 4),
   G = A^-1 M, the sign that puts the body in front of the camera, and the rotation nearest to
   [G_1 G_2 G_1 x G_2] (scaled), refined by Levenberg-Marquardt on the reprojection error (least
   squares in the pixels).  NFR_ERR_DEGENERATE_IMAGE when the image fixes no pose: coincident or
   collinear image points, a pose with a point behind the camera, or a pose whose reprojection
   misses the image by more than NFR_REPROJECTION of its size (the mean distance of the points
   from their centroid). */
static int nfr_pose_from_points(const double *y, int n, const double (*body_raw)[2], const double (*body)[3],
                                const double *t_body, const double *a, const double *a_inv, double *H)
{
    double ata[81], v[81], m[9], g[9], r0[9], rot[9], hn[9], tmp[9], t[3];
    double cu = 0.0, cv = 0.0, dist = 0.0, s, lam, n1, n2, lo2, hi, suu = 0.0, suv = 0.0, svv = 0.0, gap;
    int i, j, k, lowest = 0;
    if (!nfr_finite(y, 2 * n)) {
        nfr_fill_nan(H, 16);
        return NFR_ERR_NONFINITE;
    }
    for (i = 0; i < n; ++i) {
        cu += y[2 * i];
        cv += y[2 * i + 1];
    }
    cu /= (double)n;
    cv /= (double)n;
    for (i = 0; i < n; ++i) {
        dist += sqrt((y[2 * i] - cu) * (y[2 * i] - cu) + (y[2 * i + 1] - cv) * (y[2 * i + 1] - cv));
    }
    dist /= (double)n;
    if (!(dist > NFR_COINCIDENT * (1.0 + fabs(cu) + fabs(cv)))) {
        nfr_fill_nan(H, 16);
        return NFR_ERR_DEGENERATE_IMAGE;
    }
    s = 1.4142135623730951 / dist;
    for (i = 0; i < 81; ++i) {
        ata[i] = 0.0;
    }
    for (i = 0; i < n; ++i) {
        const double u = s * (y[2 * i] - cu), w = s * (y[2 * i + 1] - cv);
        suu += u * u;
        suv += u * w;
        svv += w * w;
    }
    /* the smaller eigenvalue of the image points' scatter against the larger: collinear points */
    gap = sqrt((suu - svv) * (suu - svv) + 4.0 * suv * suv);
    if (!(0.5 * (suu + svv - gap) > NFR_COLLINEAR * 0.5 * (suu + svv + gap))) {
        nfr_fill_nan(H, 16);
        return NFR_ERR_DEGENERATE_IMAGE;
    }
    for (i = 0; i < n; ++i) {
        const double u = s * (y[2 * i] - cu), w = s * (y[2 * i + 1] - cv);
        double a1[9], a2[9];
        for (k = 0; k < 3; ++k) {
            a1[k] = -body[i][k]; a1[3 + k] = 0.0; a1[6 + k] = u * body[i][k];
            a2[k] = 0.0; a2[3 + k] = -body[i][k]; a2[6 + k] = w * body[i][k];
        }
        for (j = 0; j < 9; ++j) {
            for (k = 0; k < 9; ++k) {
                ata[j * 9 + k] += a1[j] * a1[k] + a2[j] * a2[k];
            }
        }
    }
    nfr_jacobi(ata, v, 9);
    hi = ata[0];
    for (i = 1; i < 9; ++i) {
        if (ata[i * 10] < ata[lowest * 10]) {
            lowest = i;
        }
        if (ata[i * 10] > hi) {
            hi = ata[i * 10];
        }
    }
    lo2 = hi;
    for (i = 0; i < 9; ++i) {
        if (i != lowest && ata[i * 10] < lo2) {
            lo2 = ata[i * 10];
        }
    }
    /* a second (near) null vector: the points do not fix a homography (collinear image) */
    if (!(lo2 > NFR_SECOND_NULL * hi)) {
        nfr_fill_nan(H, 16);
        return NFR_ERR_DEGENERATE_IMAGE;
    }
    for (i = 0; i < 9; ++i) {
        hn[i] = v[i * 9 + lowest];
    }
    /* M = T_image^-1 Hn T_body, T_image^-1 = [1/s 0 cu; 0 1/s cv; 0 0 1] */
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            tmp[i * 3 + j] = hn[i * 3] * t_body[j] + hn[i * 3 + 1] * t_body[3 + j] + hn[i * 3 + 2] * t_body[6 + j];
        }
    }
    for (j = 0; j < 3; ++j) {
        m[j] = tmp[j] / s + cu * tmp[6 + j];
        m[3 + j] = tmp[3 + j] / s + cv * tmp[6 + j];
        m[6 + j] = tmp[6 + j];
    }
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            g[i * 3 + j] = a_inv[i * 3] * m[j] + a_inv[i * 3 + 1] * m[3 + j] + a_inv[i * 3 + 2] * m[6 + j];
        }
    }
    n1 = sqrt(g[0] * g[0] + g[3] * g[3] + g[6] * g[6]);
    n2 = sqrt(g[1] * g[1] + g[4] * g[4] + g[7] * g[7]);
    if (!(n1 > 0.0 && n2 > 0.0)) {
        nfr_fill_nan(H, 16);
        return NFR_ERR_DEGENERATE_IMAGE;
    }
    lam = 2.0 / (n1 + n2);
    if (g[8] < 0.0) {
        lam = -lam; /* the body in front of the camera: T_z > 0 */
    }
    for (i = 0; i < 3; ++i) {
        r0[i * 3] = lam * g[i * 3];
        r0[i * 3 + 1] = lam * g[i * 3 + 1];
    }
    r0[2] = r0[3] * r0[7] - r0[6] * r0[4];
    r0[5] = r0[6] * r0[1] - r0[0] * r0[7];
    r0[8] = r0[0] * r0[4] - r0[3] * r0[1];
    nfr_nearest_rotation(r0, rot);
    for (i = 0; i < 3; ++i) {
        t[i] = lam * g[i * 3 + 2];
    }
    nfr_refine_pose(y, n, body_raw, a, rot, t);
    for (i = 0; i < 3; ++i) {
        H[i * 4] = rot[i * 3];
        H[i * 4 + 1] = rot[i * 3 + 1];
        H[i * 4 + 2] = rot[i * 3 + 2];
        H[i * 4 + 3] = t[i];
    }
    H[12] = 0.0; H[13] = 0.0; H[14] = 0.0; H[15] = 1.0;
    for (i = 0; i < n; ++i) {
        double p[3], image[3];
        for (j = 0; j < 3; ++j) {
            p[j] = H[j * 4] * body_raw[i][0] + H[j * 4 + 1] * body_raw[i][1] + H[j * 4 + 3];
        }
        for (j = 0; j < 3; ++j) {
            image[j] = a[j * 3] * p[0] + a[j * 3 + 1] * p[1] + a[j * 3 + 2] * p[2];
        }
        if (!(p[2] > 0.0) || !(fabs(image[0] / image[2] - y[2 * i]) <= NFR_REPROJECTION * dist)
            || !(fabs(image[1] / image[2] - y[2 * i + 1]) <= NFR_REPROJECTION * dist)) {
            nfr_fill_nan(H, 16);
            return NFR_ERR_DEGENERATE_IMAGE;
        }
    }
    if (!nfr_finite(H, 16)) {
        nfr_fill_nan(H, 16);
        return NFR_ERR_NUMERIC;
    }
    return NFR_OK;
}
