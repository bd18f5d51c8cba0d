/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Wilson-theta integrator: against a second, textbook implementation (dsbmv + dpbtrs), the
 * stationary variance of a single-DOF oscillator under white noise against the analytic value,
 * and continuity across a change of K. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <cblas.h>
#include <errno.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim_load.h"
#include "sim/sim_wilson.h"

#define BAND(ab, kd, i, j) ((ab)[((kd) + (i) - (j)) + (size_t)(j) * ((kd) + 1)])

/* A random symmetric, diagonally dominant (so positive definite) band matrix; with sparse, 60 %
 * of the off-diagonal entries are zero (as in the bridge's M, whose band is 30 % filled). */
static void random_spd_band(struct sim_rng *g, int n, int kd, double diag, int sparse, double *ab)
{
    memset(ab, 0, sizeof(double) * (kd + 1) * n);
    for (int j = 0; j < n; j++)
        for (int i = j - kd < 0 ? 0 : j - kd; i < j; i++)
            BAND(ab, kd, i, j) =
                sparse && sim_rng_uniform(g) < 0.6 ? 0.0 : sim_rng_uniform(g) - 0.5;
    for (int j = 0; j < n; j++)
        BAND(ab, kd, j, j) = diag * (1.0 + sim_rng_uniform(g)) + 2.0 * kd;
}

/* Textbook Wilson-theta (Bathe Table 9.3) with explicit C and LAPACK/BLAS calls. */
struct ref {
    int n, kd;
    double dt, th, b[9];
    double *mb, *cb, *fac, *u, *v, *a, *r0, *rhs, *tmp;
};

static void ref_init(struct ref *R, int n, int kd, double dt, double th, const double *mb,
                     const double *kb, double cm, double ck)
{
    R->n = n;
    R->kd = kd;
    R->dt = dt;
    R->th = th;
    double tau = th * dt;
    double *b = R->b;
    b[0] = 6 / (tau * tau), b[1] = 3 / tau, b[2] = 2 * b[1], b[3] = tau / 2, b[4] = b[0] / th;
    b[5] = -b[2] / th, b[6] = 1 - 3 / th, b[7] = dt / 2, b[8] = dt * dt / 6;
    size_t nb = (size_t)(kd + 1) * n;
    R->mb = malloc(nb * sizeof(double));
    R->cb = malloc(nb * sizeof(double));
    R->fac = malloc(nb * sizeof(double));
    for (size_t i = 0; i < nb; i++) {
        R->mb[i] = mb[i];
        R->cb[i] = cm * mb[i] + ck * kb[i];
        R->fac[i] = kb[i] + b[0] * mb[i] + b[1] * R->cb[i];
    }
    assert_int_equal(LAPACKE_dpbtrf(LAPACK_COL_MAJOR, 'U', n, kd, R->fac, kd + 1), 0);
    R->u = calloc(n, sizeof(double));
    R->v = calloc(n, sizeof(double));
    R->a = calloc(n, sizeof(double));
    R->r0 = calloc(n, sizeof(double));
    R->rhs = calloc(n, sizeof(double));
    R->tmp = calloc(n, sizeof(double));
}

static void ref_step(struct ref *R, const double *r1)
{
    int n = R->n;
    const double *b = R->b;
    for (int i = 0; i < n; i++) {
        R->rhs[i] = R->r0[i] + R->th * (r1[i] - R->r0[i]);
        R->tmp[i] = b[0] * R->u[i] + b[2] * R->v[i] + 2 * R->a[i];
    }
    cblas_dsbmv(CblasColMajor, CblasUpper, n, R->kd, 1.0, R->mb, R->kd + 1, R->tmp, 1, 1.0, R->rhs,
                1);
    for (int i = 0; i < n; i++)
        R->tmp[i] = b[1] * R->u[i] + 2 * R->v[i] + b[3] * R->a[i];
    cblas_dsbmv(CblasColMajor, CblasUpper, n, R->kd, 1.0, R->cb, R->kd + 1, R->tmp, 1, 1.0, R->rhs,
                1);
    LAPACKE_dpbtrs(LAPACK_COL_MAJOR, 'U', n, R->kd, 1, R->fac, R->kd + 1, R->rhs, n);
    for (int i = 0; i < n; i++) {
        double an = b[4] * (R->rhs[i] - R->u[i]) + b[5] * R->v[i] + b[6] * R->a[i];
        double vn = R->v[i] + b[7] * (an + R->a[i]);
        double un = R->u[i] + R->dt * R->v[i] + b[8] * (an + 2 * R->a[i]);
        R->u[i] = un, R->v[i] = vn, R->a[i] = an, R->r0[i] = r1[i];
    }
}

static void ref_free(struct ref *R)
{
    free(R->mb), free(R->cb), free(R->fac), free(R->u), free(R->v), free(R->a);
    free(R->r0), free(R->rhs), free(R->tmp);
}

/* The fast formulation (one mat-vec, fused solves) against the textbook one, several band
 * widths including kd = 0. Tolerance 1e-9 of the largest displacement: the two differ only in
 * the order of floating-point operations over 400 steps of a well-conditioned system. The last
 * case has a sparse band (zeros skipped by the kernel). */
static void test_matches_textbook(void **state)
{
    (void)state;
    const int n = 37;
    for (int c = 0; c < 4; c++) {
        int kd = c < 3 ? 3 * c : 8, sparse = c == 3;
        struct sim_rng g;
        sim_rng_seed(&g, 11, (uint64_t)kd);
        double *mb = malloc(sizeof(double) * (kd + 1) * n);
        double *kb = malloc(sizeof(double) * (kd + 1) * n);
        random_spd_band(&g, n, kd, 2.0, sparse, mb);
        random_spd_band(&g, n, kd, 400.0, sparse, kb);
        struct sim_wilson_params p = {.dt = 0.02, .theta = 1.4};
        struct sim_wilson *w = NULL;
        assert_int_equal(sim_wilson_new(n, kd, &p, &w), 0);
        assert_int_equal(sim_wilson_set_system(w, mb, kb, 0.3, 2e-3), 0);
        struct ref R;
        ref_init(&R, n, kd, p.dt, p.theta, mb, kb, 0.3, 2e-3);
        double r1[37];
        double maxu = 0, maxd = 0, maxda = 0, maxa = 0;
        for (int s = 0; s < 400; s++) {
            for (int i = 0; i < n; i++)
                r1[i] = s < 200 ? sim_rng_normal(&g) : 0.0;
            assert_int_equal(sim_wilson_step(w, r1), 0);
            ref_step(&R, r1);
            const double *u = sim_wilson_u(w), *a = sim_wilson_a(w);
            for (int i = 0; i < n; i++) {
                maxu = fmax(maxu, fabs(R.u[i]));
                maxd = fmax(maxd, fabs(u[i] - R.u[i]));
                maxa = fmax(maxa, fabs(R.a[i]));
                maxda = fmax(maxda, fabs(a[i] - R.a[i]));
            }
        }
        assert_true(maxu > 0);
        assert_true(maxd <= 1e-9 * maxu);
        assert_true(maxda <= 1e-9 * maxa);
        ref_free(&R);
        sim_wilson_free(w);
        free(mb);
        free(kb);
    }
}

/* Stationary variance of m x'' + c x' + k x = F(t), F a zero-mean white sequence of variance
 * sigma^2 per step dt, linearly interpolated (the piecewise-linear load Wilson-theta assumes).
 * That process has two-sided PSD S(omega) = sigma^2 dt / (2 pi) * sinc^4(omega dt / 2), and for
 * a PSD flat near resonance var(x) = pi S0 / (k c) = pi S0 / (2 zeta omega^3 m^2), so
 *     var(x) = sigma^2 dt / (4 zeta omega^3 m^2) * sinc^4(omega dt / 2)
 * (the sinc factor is 0.9993 here). Statistical error of the sample variance over a record T of
 * a narrow-band Gaussian process: std/var = 1/sqrt(zeta omega T) (from var = (2/T) int R^2), here
 * with zeta = 0.05, omega = 2 pi, T = 40000 s: 0.89 %; tolerance 4 sigma = 3.6 %. Wilson-theta's
 * period elongation and algorithmic damping at dt/T = 0.01 (theta = 1.4) move var by under
 * 0.5 % (measured from the amplification matrix, printed below), inside that tolerance. */
static void test_sdof_white_noise_variance(void **state)
{
    (void)state;
    const double m = 2.0, f0 = 1.0, zeta = 0.05, sigma = 100.0 / 3.0, dt = 0.01, T = 40000.0;
    const double om = 2 * M_PI * f0, k = m * om * om, c = 2 * zeta * om * m;
    double mb[1] = {m}, kb[1] = {k};
    struct sim_wilson_params p = {.dt = dt, .theta = 1.4};
    struct sim_wilson *w = NULL;
    assert_int_equal(sim_wilson_new(1, 0, &p, &w), 0);
    assert_int_equal(sim_wilson_set_system(w, mb, kb, c / m, 0.0), 0);
    int dof = 0;
    struct sim_ambient *amb = NULL;
    assert_int_equal(sim_ambient_new(1, &dof, sigma, 2026, &amb), 0);
    const long nsteps = (long)(T / dt), burn = (long)(200.0 / dt);
    double blk[1000];
    double sum = 0, sum2 = 0;
    long cnt = 0;
    for (long s = 0; s < nsteps + burn; s += 1000) {
        sim_ambient_fill(amb, 1000, 1000, blk);
        for (int j = 0; j < 1000; j++) {
            sim_wilson_step(w, &blk[j]);
            if (s + j >= burn) {
                double x = sim_wilson_u(w)[0];
                sum += x, sum2 += x * x, cnt++;
            }
        }
    }
    double mean = sum / cnt, var = sum2 / cnt - mean * mean;
    double hx = om * dt / 2, sinc = sin(hx) / hx;
    double expect = sigma * sigma * dt / (4 * zeta * om * om * om * m * m) * pow(sinc, 4);
    /* Diagnostic: Wilson's own period elongation and damping at this dt from the eigenvalues of
     * the 3x3 amplification matrix (largest-modulus complex pair). */
    double t15[15], A[9], wr[3], wi[3];
    sim_wilson_sdof_map(om, 0.0, &p, t15);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            A[i + 3 * j] = t15[i * 5 + j];
    assert_int_equal(LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'N', 3, A, 3, wr, wi, NULL, 1, NULL, 1),
                     0);
    int ib = fabs(wi[0]) > 0 ? 0 : 1;
    double ang = atan2(fabs(wi[ib]), wr[ib]), rho = hypot(wr[ib], wi[ib]);
    print_message("# Wilson theta 1.4, dt/T = %.3f: period elongation %.4f %%, algorithmic damping "
                  "ratio %.5f\n",
                  dt * f0, 100 * (om * dt / ang - 1), -log(rho) / ang);
    print_message("# var(x) measured %.6e expected %.6e ratio %.4f\n", var, expect, var / expect);
    assert_true(fabs(var / expect - 1.0) < 0.036);
    sim_ambient_free(amb);
    sim_wilson_free(w);
}

/* A change of K (stiffer by 30 %) in the middle of a free vibration: the displacement has no
 * jump (its change over the switching step is no larger than the largest change over one step
 * before the switch, which a reset or re-initialised state would exceed by orders of
 * magnitude), and the vibration continues (amplitude after is of the same order as before). */
static void test_continuity_across_state_change(void **state)
{
    (void)state;
    const int n = 20, kd = 2;
    struct sim_rng g;
    sim_rng_seed(&g, 5, 0);
    double mb[60], kb[60], kb2[60];
    random_spd_band(&g, n, kd, 2.0, 0, mb);
    random_spd_band(&g, n, kd, 400.0, 0, kb);
    for (int i = 0; i < 60; i++)
        kb2[i] = 1.3 * kb[i];
    struct sim_wilson_params p = {.dt = 0.005, .theta = 1.4};
    struct sim_wilson *w = NULL;
    assert_int_equal(sim_wilson_new(n, kd, &p, &w), 0);
    assert_int_equal(sim_wilson_set_system(w, mb, kb, 0.1, 0.0), 0);
    double u0[20], r[20] = {0};
    for (int i = 0; i < n; i++)
        u0[i] = sim_rng_normal(&g);
    assert_int_equal(sim_wilson_set_state(w, u0, NULL, NULL), 0);
    double prev[20], maxstep = 0, amp_before = 0, amp_after = 0;
    for (int s = 0; s < 400; s++) {
        memcpy(prev, sim_wilson_u(w), sizeof(prev));
        if (s == 200)
            assert_int_equal(sim_wilson_set_system(w, mb, kb2, 0.1, 0.0), 0);
        sim_wilson_step(w, r);
        double d = 0;
        for (int i = 0; i < n; i++) {
            d = fmax(d, fabs(sim_wilson_u(w)[i] - prev[i]));
            if (s < 200)
                amp_before = fmax(amp_before, fabs(sim_wilson_u(w)[i]));
            else
                amp_after = fmax(amp_after, fabs(sim_wilson_u(w)[i]));
        }
        if (s < 200)
            maxstep = fmax(maxstep, d);
        else if (s == 200)
            assert_true(d <= maxstep);
    }
    assert_true(amp_after > 0.1 * amp_before && amp_after < 10 * amp_before);
    sim_wilson_free(w);
}

/* Bad parameters are rejected; a non-positive-definite system is -EDOM. */
static void test_bad_input(void **state)
{
    (void)state;
    struct sim_wilson_params p = {.dt = 0.01, .theta = 1.4}, bad = {.dt = -1, .theta = 1.4};
    struct sim_wilson *w = NULL;
    assert_int_equal(sim_wilson_new(0, 0, &p, &w), -EINVAL);
    assert_int_equal(sim_wilson_new(4, 4, &p, &w), -EINVAL);
    assert_int_equal(sim_wilson_new(4, 1, &bad, &w), -EINVAL);
    assert_int_equal(sim_wilson_new(2, 0, &p, &w), 0);
    double r[2] = {0, 0};
    assert_int_equal(sim_wilson_step(w, r), -EINVAL); /* no system yet */
    double mb[2] = {1, 1}, kneg[2] = {-1e9, -1e9};
    assert_int_equal(sim_wilson_set_system(w, mb, kneg, 0, 0), -EDOM);
    sim_wilson_free(w);
    assert_null(sim_wilson_free(NULL));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_matches_textbook),
        cmocka_unit_test(test_sdof_white_noise_variance),
        cmocka_unit_test(test_continuity_across_state_change),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
