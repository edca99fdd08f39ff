/* requires: */
/* J^T J (6x6) and J^T r (6) of the Jacobian J (m x 6, row-major) and the residual r (m); the 21
   sums of J^T J are local scalars, which the compiler keeps in registers. */
static void nfr_normal_equations(const double *jac, const double *r, int m, double *jtj, double *jtr)
{
    double v0 = 0.0, v1 = 0.0, v2 = 0.0, v3 = 0.0, v4 = 0.0, v5 = 0.0;
    double s00 = 0.0, s01 = 0.0, s02 = 0.0, s03 = 0.0, s04 = 0.0, s05 = 0.0;
    double s11 = 0.0, s12 = 0.0, s13 = 0.0, s14 = 0.0, s15 = 0.0;
    double s22 = 0.0, s23 = 0.0, s24 = 0.0, s25 = 0.0;
    double s33 = 0.0, s34 = 0.0, s35 = 0.0;
    double s44 = 0.0, s45 = 0.0;
    double s55 = 0.0;
    int i;
    for (i = 0; i < m; ++i) {
        const double *q = jac + i * 6, e = r[i];
        const double w0 = q[0], w1 = q[1], w2 = q[2], w3 = q[3], w4 = q[4], w5 = q[5];
        v0 += w0 * e; v1 += w1 * e; v2 += w2 * e; v3 += w3 * e; v4 += w4 * e; v5 += w5 * e;
        s00 += w0 * w0; s01 += w0 * w1; s02 += w0 * w2; s03 += w0 * w3; s04 += w0 * w4; s05 += w0 * w5;
        s11 += w1 * w1; s12 += w1 * w2; s13 += w1 * w3; s14 += w1 * w4; s15 += w1 * w5;
        s22 += w2 * w2; s23 += w2 * w3; s24 += w2 * w4; s25 += w2 * w5;
        s33 += w3 * w3; s34 += w3 * w4; s35 += w3 * w5;
        s44 += w4 * w4; s45 += w4 * w5;
        s55 += w5 * w5;
    }
    jtr[0] = v0; jtr[1] = v1; jtr[2] = v2; jtr[3] = v3; jtr[4] = v4; jtr[5] = v5;
    jtj[0] = s00; jtj[1] = s01; jtj[2] = s02; jtj[3] = s03; jtj[4] = s04; jtj[5] = s05;
    jtj[6] = s01; jtj[7] = s11; jtj[8] = s12; jtj[9] = s13; jtj[10] = s14; jtj[11] = s15;
    jtj[12] = s02; jtj[13] = s12; jtj[14] = s22; jtj[15] = s23; jtj[16] = s24; jtj[17] = s25;
    jtj[18] = s03; jtj[19] = s13; jtj[20] = s23; jtj[21] = s33; jtj[22] = s34; jtj[23] = s35;
    jtj[24] = s04; jtj[25] = s14; jtj[26] = s24; jtj[27] = s34; jtj[28] = s44; jtj[29] = s45;
    jtj[30] = s05; jtj[31] = s15; jtj[32] = s25; jtj[33] = s35; jtj[34] = s45; jtj[35] = s55;
}
