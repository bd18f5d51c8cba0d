/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_eigen: the three solvers (subspace iteration, banded dsbgvx, dense dsygvd) against each
 * other on the bridge model, the eigen residual and M-orthonormality of the subspace result, and
 * argument checks. dsygvd on the dense matrices is a second, independent implementation
 * (LAPACK's divide and conquer on the full problem) of the banded paths. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim_eigen.h"
#include "sim/sim_model.h"

#define BAND(ab, kd, i, j) ((ab)[((kd) + (i) - (j)) + (size_t)(j) * ((kd) + 1)])
#define NM                 6

/* y = A x, A symmetric in upper band storage (a plain second implementation). */
static void bmul(int n, int kd, const double *ab, const double *x, double *y)
{
    for (int i = 0; i < n; i++) {
        double s = 0.0;
        for (int j = i - kd < 0 ? 0 : i - kd; j <= (i + kd < n ? i + kd : n - 1); j++)
            s += (i <= j ? BAND(ab, kd, i, j) : BAND(ab, kd, j, i)) * x[j];
        y[i] = s;
    }
}

static void solve(const struct sim_model *m, enum sim_eigen_method meth, struct sim_modes *md,
                  double *phi_copy)
{
    struct sim_eigen *e = NULL;
    int n = sim_model_n(m);
    assert_int_equal(sim_eigen_new(n, sim_model_kd(m), NM, meth, &e), 0);
    assert_int_equal(sim_eigen_solve(e, m, md), 0);
    memcpy(phi_copy, md->phi, (size_t)n * NM * sizeof(double));
    md->phi = phi_copy;
    sim_eigen_free(e);
}

/* Unscoured and 3 m scoured at T_k: the three solvers give the same six frequencies and the same
 * MSR and S3/S2, the same sway mode, and mode shapes equal up to the sign fixed by phi(S2) >= 0
 * (MAC > 1 - 1e-9 for the well separated modes 1..3). Tolerances: the direct solvers lose
 * eps * lambda_max / lambda_1 ~ 1e-16 * 1e8 on the lowest eigenvalues (axial EA/h = 7e11 N/m
 * against omega_1^2 m), so they differ from each other by up to 5.6e-9 in f and 5.3e-8 in MSR
 * (measured); bounds 3e-8 and 3e-7. */
static void test_methods_agree(void **state)
{
    (void)state;
    struct sim_model_params p;
    sim_model_params_default(&p);
    struct sim_model *m = NULL;
    assert_int_equal(sim_model_new(&p, &m), 0);
    int n = sim_model_n(m);
    double *ph[3];
    for (int i = 0; i < 3; i++)
        ph[i] = malloc((size_t)n * NM * sizeof(double));
    double *tmp = malloc((size_t)n * sizeof(double));
    for (int c = 0; c < 2; c++) {
        struct sim_state s;
        sim_state_default(&s);
        if (c == 1) {
            s.scour_m = 3.0;
            sim_temps_tk(&s.temp);
        }
        assert_int_equal(sim_model_set_state(m, &s), 0);
        struct sim_modes md[3];
        solve(m, SIM_EIGEN_SUBSPACE, &md[0], ph[0]);
        solve(m, SIM_EIGEN_BANDED, &md[1], ph[1]);
        solve(m, SIM_EIGEN_DENSE, &md[2], ph[2]);
        assert_true(md[0].iterations > 0);
        for (int i = 1; i < 3; i++) {
            for (int k = 0; k < NM; k++)
                assert_true(fabs(md[i].f_hz[k] / md[0].f_hz[k] - 1.0) < 3e-8);
            assert_int_equal(md[i].sway, md[0].sway);
            assert_true(fabs(md[i].msr / md[0].msr - 1.0) < 3e-7);
            assert_true(fabs(md[i].msr_s3 / md[0].msr_s3 - 1.0) < 3e-7);
            for (int k = 0; k < 3; k++) {
                /* MAC with the M inner product: (a' M b)^2 / (a' M a b' M b) */
                const double *a = ph[0] + (size_t)k * n, *b = ph[i] + (size_t)k * n;
                bmul(n, sim_model_kd(m), sim_model_m_band(m), b, tmp);
                double ab = 0.0;
                for (int r = 0; r < n; r++)
                    ab += a[r] * tmp[r];
                assert_true(ab * ab > 1.0 - 1e-9);
                assert_true(ab > 0.0); /* same sign convention */
            }
        }
    }
    for (int i = 0; i < 3; i++)
        free(ph[i]);
    free(tmp);
    sim_model_free(m);
}

/* The subspace result solves the eigenproblem: ||K phi - omega^2 M phi|| / ||K phi|| < 1e-6
 * for every kept mode (the eigenvalue converged to 1e-13, the vector error goes as its square
 * root at worst), and Phi' M Phi = I to 1e-10. */
static void test_residual_orthonormal(void **state)
{
    (void)state;
    struct sim_model_params p;
    sim_model_params_default(&p);
    struct sim_model *m = NULL;
    assert_int_equal(sim_model_new(&p, &m), 0);
    int n = sim_model_n(m), kd = sim_model_kd(m);
    struct sim_eigen *e = NULL;
    struct sim_modes md;
    assert_int_equal(sim_eigen_new(n, kd, NM, SIM_EIGEN_DEFAULT, &e), 0);
    assert_int_equal(sim_eigen_solve(e, m, &md), 0);
    double *kp = malloc((size_t)n * sizeof(double)), *mp = malloc((size_t)n * NM * sizeof(double));
    for (int k = 0; k < NM; k++)
        bmul(n, kd, sim_model_m_band(m), md.phi + (size_t)k * n, mp + (size_t)k * n);
    for (int k = 0; k < NM; k++) {
        const double *ph = md.phi + (size_t)k * n;
        bmul(n, kd, sim_model_k_band(m), ph, kp);
        double lam = md.omega[k] * md.omega[k], rr = 0.0, kk = 0.0;
        for (int i = 0; i < n; i++) {
            double r = kp[i] - lam * mp[(size_t)k * n + i];
            rr += r * r;
            kk += kp[i] * kp[i];
        }
        assert_true(sqrt(rr / kk) < 1e-6);
        for (int l = 0; l < NM; l++) {
            double g = 0.0;
            for (int i = 0; i < n; i++)
                g += ph[i] * mp[(size_t)l * n + i];
            assert_true(fabs(g - (k == l ? 1.0 : 0.0)) < 1e-10);
        }
    }
    /* a repeated solve (warm start) converges in fewer iterations to the same answer */
    struct sim_modes md2;
    int it1 = md.iterations;
    double f1 = md.f_hz[0], msr = md.msr;
    assert_int_equal(sim_eigen_solve(e, m, &md2), 0);
    assert_true(md2.iterations < it1);
    assert_true(fabs(md2.f_hz[0] / f1 - 1.0) < 1e-12 && fabs(md2.msr / msr - 1.0) < 1e-9);
    free(kp);
    free(mp);
    sim_eigen_free(e);
    sim_model_free(m);
}

/* Rayleigh fit: zeta(w) = a0/(2w) + a1 w/2 hits zeta at both frequencies (closed form). */
/* With 32 modes kept (as the modal integrator keeps them) the sway mode must still be the
 * lowest one: sim/bridge-model.md's mode 1 at 1.425 Hz with MSR +0.095, not a local pier mode high
 * up whose pier-top component happens to be larger. Tolerance 0.5 %: the prototype's figures. */
static void test_sway_with_many_modes(void **state)
{
    (void)state;
    struct sim_model_params mp;
    sim_model_params_default(&mp);
    struct sim_model *m = NULL;
    assert_int_equal(sim_model_new(&mp, &m), 0);
    struct sim_eigen *e = NULL;
    assert_int_equal(sim_eigen_new(sim_model_n(m), sim_model_kd(m), 32, SIM_EIGEN_DEFAULT, &e), 0);
    struct sim_modes md;
    assert_int_equal(sim_eigen_solve(e, m, &md), 0);
    assert_int_equal(md.sway, 0);
    assert_true(fabs(md.f_sway_hz / 1.425 - 1) < 5e-3);
    assert_true(fabs(md.msr / 0.095 - 1) < 5e-3);
    sim_eigen_free(e);
    sim_model_free(m);
}

static void test_rayleigh_fit(void **state)
{
    (void)state;
    double a0, a1;
    sim_rayleigh_fit(0.02, 9.0, 35.0, &a0, &a1);
    assert_true(fabs(a0 / 18.0 + a1 * 4.5 - 0.02) < 1e-15);
    assert_true(fabs(a0 / 70.0 + a1 * 17.5 - 0.02) < 1e-15);
}

static void test_bad_args(void **state)
{
    (void)state;
    struct sim_eigen *e = NULL;
    assert_int_equal(sim_eigen_new(0, 0, 1, SIM_EIGEN_DEFAULT, &e), -EINVAL);
    assert_int_equal(sim_eigen_new(10, 10, 1, SIM_EIGEN_DEFAULT, &e), -EINVAL);
    assert_int_equal(sim_eigen_new(100, 8, 0, SIM_EIGEN_DEFAULT, &e), -EINVAL);
    assert_int_equal(sim_eigen_new(100, 8, SIM_EIGEN_MAX_MODES + 1, SIM_EIGEN_DEFAULT, &e),
                     -EINVAL);
    assert_int_equal(sim_eigen_new(100, 8, 6, (enum sim_eigen_method)7, &e), -EINVAL);
    assert_null(e);
    /* a solver of the wrong size */
    struct sim_model_params p;
    sim_model_params_default(&p);
    struct sim_model *m = NULL;
    assert_int_equal(sim_model_new(&p, &m), 0);
    assert_int_equal(sim_eigen_new(sim_model_n(m) - 1, sim_model_kd(m), 6, SIM_EIGEN_DEFAULT, &e),
                     0);
    struct sim_modes md;
    assert_int_equal(sim_eigen_solve(e, m, &md), -EINVAL);
    assert_null(sim_eigen_free(e));
    assert_null(sim_eigen_free(NULL));
    sim_model_free(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_methods_agree),
        cmocka_unit_test(test_residual_orthonormal),
        cmocka_unit_test(test_sway_with_many_modes),
        cmocka_unit_test(test_rayleigh_fit),
        cmocka_unit_test(test_bad_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
