/* requires: */
/* 1 iff all n values are finite, decided on the bit pattern (an exponent of all ones is NaN or
   infinity): no floating-point flag such as -ffinite-math-only can fold this test away. */
static int nfr_finite(const double *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        union { double d; uint64_t u; } bits;
        bits.d = x[i];
        if ((bits.u & UINT64_C(0x7ff0000000000000)) == UINT64_C(0x7ff0000000000000)) {
            return 0;
        }
    }
    return 1;
}
