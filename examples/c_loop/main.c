/* A closed loop in plain C99: the generated Buehler controller (13) against the generated
 * plant M(q) qddot + C(q, qdot) qdot + g(q) = u (11), integrated by fixed-step RK4 at 1 kHz.
 *
 *   ./c_loop [q1 q2 q3 qdot1 qdot2 qdot3 [seconds]]
 *
 * It refuses to engage outside the safe set E = {eta < Kp} (15), where the guarantee does not
 * hold (exit 3; the default start is one of `nfgen simulate`'s near-edge starts, flung at the
 * edge of D with eta = 0.95 Kp), stops if the controller reports an error (a feature lost: exit 4), and prints
 * the final configuration error and image error.  Everything it calls is generated code
 * (generated/buehler/buehler.c): no allocation, math.h only. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "buehler.h"

#define N BUEHLER_NQ

static const double Q_GOAL[N] = {0.0, -1.0, 0.5};

/* x = A^-1 b for a symmetric positive definite N x N A (row-major), by Cholesky */
static int solve_spd(const double *A, const double *b, double *x) {
    double L[N * N] = {0}, y[N];
    for (int i = 0; i < N; i++) {
        for (int j = 0; j <= i; j++) {
            double s = A[i * N + j];
            for (int k = 0; k < j; k++) s -= L[i * N + k] * L[j * N + k];
            if (i == j) {
                if (!(s > 0.0)) return -1;
                L[i * N + i] = sqrt(s);
            } else {
                L[i * N + j] = s / L[j * N + j];
            }
        }
    }
    for (int i = 0; i < N; i++) {
        double s = b[i];
        for (int k = 0; k < i; k++) s -= L[i * N + k] * y[k];
        y[i] = s / L[i * N + i];
    }
    for (int i = N - 1; i >= 0; i--) {
        double s = y[i];
        for (int k = i + 1; k < N; k++) s -= L[k * N + i] * x[k];
        x[i] = s / L[i * N + i];
    }
    return 0;
}

/* the state's derivative: (qdot, qddot) with qddot = M^-1 (u - C qdot - g) */
static int derivative(const double *x, double *dx) {
    const double *q = x, *qd = x + N;
    double u[N], M[N * N], c[N], g[N], rhs[N];
    int rc = buehler_control(q, qd, u);
    if (rc != BUEHLER_OK) return rc;
    if (buehler_mass_matrix(q, M) || buehler_coriolis(q, qd, c) || buehler_gravity_torque(q, g)) return BUEHLER_ERR_NUMERIC;
    for (int i = 0; i < N; i++) rhs[i] = u[i] - c[i] - g[i];
    for (int i = 0; i < N; i++) dx[i] = qd[i];
    return solve_spd(M, rhs, dx + N) ? BUEHLER_ERR_NUMERIC : BUEHLER_OK;
}

int main(int argc, char **argv) {
    double x[2 * N] = {0.434, -1.162, -1.215, 0.665, -0.248, -2.629}, seconds = 10.0, dt = 1e-3;
    if (argc >= 7)
        for (int i = 0; i < 2 * N; i++) x[i] = strtod(argv[i + 1], NULL);
    if (argc >= 8) seconds = strtod(argv[7], NULL);

    double eta;
    if (buehler_energy(x, x + N, &eta) != BUEHLER_OK) {
        printf("refusing to engage: q is outside D (a feature out of view or inside its collar)\n");
        return 3;
    }
    if (!buehler_in_safe_set(x, x + N)) {
        printf("refusing to engage: (q, qdot) is outside E = {eta < Kp} (eta = %.6g): the guarantee does not hold\n", eta);
        return 3;
    }
    printf("engaged at eta = %.6g\n", eta);
    double phi_max = 0.0;
    long steps = (long)(seconds / dt + 0.5);
    for (long k = 0; k < steps; k++) {
        double k1[2 * N], k2[2 * N], k3[2 * N], k4[2 * N], xs[2 * N];
        int rc = derivative(x, k1);
        for (int i = 0; i < 2 * N && !rc; i++) xs[i] = x[i] + 0.5 * dt * k1[i];
        if (!rc) rc = derivative(xs, k2);
        for (int i = 0; i < 2 * N && !rc; i++) xs[i] = x[i] + 0.5 * dt * k2[i];
        if (!rc) rc = derivative(xs, k3);
        for (int i = 0; i < 2 * N && !rc; i++) xs[i] = x[i] + dt * k3[i];
        if (!rc) rc = derivative(xs, k4);
        if (rc) {
            printf("stopped at t = %.3f s: the controller reports error %d (a feature left D)\n", k * dt, rc);
            return 4;
        }
        for (int i = 0; i < 2 * N; i++) x[i] += dt / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        double phi;
        if (buehler_nf(x, &phi) == BUEHLER_OK && phi > phi_max) phi_max = phi;
    }
    double y[BUEHLER_NY], y_goal[BUEHLER_NY], err = 0.0, pix = 0.0;
    buehler_camera_map(x, y);
    buehler_camera_map(Q_GOAL, y_goal);
    for (int i = 0; i < N; i++) {
        double d = x[i] - Q_GOAL[i];
        if (i == 2) d = atan2(sin(d), cos(d));      /* the wrist is a circle */
        err = fmax(err, fabs(d));
    }
    pix = hypot(y[0] - y_goal[0], y[1] - y_goal[1]);
    printf("after %.3f s: max |q - q*| = %.3e rad, pixel error = %.3e px, |qdot| = %.3e, largest phi = %.4f\n",
           seconds, err, pix, sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5]), phi_max);
    return 0;
}
