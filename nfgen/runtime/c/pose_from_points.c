/* requires: finite fill_nan normalised_image homography ippe plane_translation reprojection gauss_newton_pose */
/* c^-1 (Section 4.3.2): the pose H = ^cH_b (4x4, row-major) from the image y of the n coplanar
   body points (x_i, y_i, 0) through the intrinsics a and a^-1.  The homography between the
   centred body and the normalised image, the two plane poses it allows (IPPE), each refined by a
   bounded Gauss-Newton on the reprojection error (least squares in the pixels), the one with the
   smaller starting error first, and of the two the one whose refined error is smaller: both
   planar ambiguities are weighed, so a noisy, nearly fronto-parallel plate does not settle in its
   mirror pose.  NFR_ERR_DEGENERATE_IMAGE when
   the image fixes no pose: coincident or collinear image points, a pose with a point behind the
   camera, or a pose whose reprojection misses the image by more than NFR_REPROJECTION of its size
   (the mean distance of the points from their centroid).  work holds 30 n doubles: the
   normalised image points (2 n), then Gauss-Newton's. */
static int nfr_pose_from_points(const double *y, int n, const double (*body)[2], const double *a,
                                const double *a_inv, double *work, double *H)
{
    double hom[9], rots[2][9], ts[2][3], cost[2], c[2] = { 0.0, 0.0 };
    double cu = 0.0, cv = 0.0, dist = 0.0, suu = 0.0, suv = 0.0, svv = 0.0, gap;
    int i, j, k, first, best;
    if (!nfr_finite(y, 2 * n)) {
        nfr_fill_nan(H, 16);
        return NFR_ERR_NONFINITE;
    }
    for (i = 0; i < n; ++i) {
        cu += y[2 * i];
        cv += y[2 * i + 1];
        c[0] += body[i][0];
        c[1] += body[i][1];
    }
    cu /= (double)n;
    cv /= (double)n;
    c[0] /= (double)n;
    c[1] /= (double)n;
    for (i = 0; i < n; ++i) {
        const double du = y[2 * i] - cu, dv = y[2 * i + 1] - cv;
        dist += sqrt(du * du + dv * dv);
        suu += du * du;
        suv += du * dv;
        svv += dv * dv;
    }
    dist /= (double)n;
    if (!(dist > NFR_COINCIDENT * (1.0 + fabs(cu) + fabs(cv)))) {
        nfr_fill_nan(H, 16);
        return NFR_ERR_DEGENERATE_IMAGE;
    }
    for (i = 0; i < n; ++i) {
        nfr_normalised_image(y, i, a_inv, work + 2 * i);     /* A^-1 of each point, once */
    }
    /* the smaller eigenvalue of the image points' scatter against the larger: collinear points */
    gap = sqrt((suu - svv) * (suu - svv) + 4.0 * suv * suv);
    if (!(0.5 * (suu + svv - gap) > NFR_COLLINEAR * 0.5 * (suu + svv + gap))
        || !nfr_homography(work, n, body, c, hom) || !nfr_ippe(hom, rots[0], rots[1])) {
        nfr_fill_nan(H, 16);
        return NFR_ERR_DEGENERATE_IMAGE;
    }
    for (k = 0; k < 2; ++k) {
        cost[k] = -1.0;
        if (nfr_plane_translation(work, n, body, c, rots[k], ts[k])) {
            /* from the centred body back to the body's own origin: t <- t - rot c */
            for (i = 0; i < 3; ++i) {
                ts[k][i] -= rots[k][i * 3] * c[0] + rots[k][i * 3 + 1] * c[1];
            }
            cost[k] = nfr_reprojection(y, n, body, a, rots[k], ts[k], NULL, NULL);
        }
    }
    /* the pose with the smaller starting error first; the other is abandoned once a kept step
       leaves its error above NFR_ABANDON times the first's, or brings it within NFR_SAME of the
       first (both plane poses settling in one minimum, as a nearly fronto-parallel plate's do) */
    first = (cost[1] >= 0.0 && !(cost[0] >= 0.0 && cost[0] <= cost[1])) ? 1 : 0;
    if (cost[first] >= 0.0) {
        cost[first] = nfr_gauss_newton_pose(y, n, body, a, rots[first], ts[first], cost[first], -1.0, NULL, NULL,
                                            work + 2 * n);
    }
    if (cost[1 - first] >= 0.0) {
        const int refined = cost[first] >= 0.0;
        cost[1 - first] = nfr_gauss_newton_pose(y, n, body, a, rots[1 - first], ts[1 - first], cost[1 - first],
                                                refined ? NFR_ABANDON * cost[first] : -1.0,
                                                refined ? rots[first] : NULL, refined ? ts[first] : NULL, work + 2 * n);
    }
    best = (cost[1 - first] >= 0.0 && !(cost[first] >= 0.0 && cost[first] <= cost[1 - first])) ? 1 - first : first;
    if (!(cost[best] >= 0.0)) {
        nfr_fill_nan(H, 16);
        return NFR_ERR_DEGENERATE_IMAGE;
    }
    for (i = 0; i < 3; ++i) {
        H[i * 4] = rots[best][i * 3];
        H[i * 4 + 1] = rots[best][i * 3 + 1];
        H[i * 4 + 2] = rots[best][i * 3 + 2];
        H[i * 4 + 3] = ts[best][i];
    }
    H[12] = 0.0; H[13] = 0.0; H[14] = 0.0; H[15] = 1.0;
    for (i = 0; i < n; ++i) {
        double p[3], image[3];
        for (j = 0; j < 3; ++j) {
            p[j] = H[j * 4] * body[i][0] + H[j * 4 + 1] * body[i][1] + H[j * 4 + 3];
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
