/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Element matrices (sim_elem) against closed forms: natural frequencies of a simply supported
 * beam, a cantilever and an axial bar assembled from them, invariance under rotation, the spring
 * element and the Hermitian shape functions. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim_elem.h"

/* Properties of the reference deck (Table 1): EI N m^2, m kg/m, EA N. */
#define EI   1.032e11
#define MASS 22.84e3
#define EA   (35e9 * MASS / 2400.0)
#define LEN  25.0

enum bc { SS, CANTILEVER, AXIAL_FIXED_FREE };

/* Assembles ne frame elements along x (global = local), removes the constrained DOFs of the
 * boundary condition and returns the lowest nret circular frequencies (rad/s), dense dsygv. */
static void beam_freqs(enum bc bc, int ne, int nret, double *omega)
{
    int nd = 3 * (ne + 1);
    double *k = calloc((size_t)nd * nd, sizeof(double));
    double *m = calloc((size_t)nd * nd, sizeof(double));
    int *keep = calloc((size_t)nd, sizeof(int));
    assert_non_null(k);
    assert_non_null(m);
    double h = LEN / ne, ke[36], me[36];
    sim_elem_frame_k_local(EA, EI, h, ke);
    sim_elem_frame_m_local(MASS, h, me);
    for (int e = 0; e < ne; e++)
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < 6; j++) {
                int gi = 3 * e + i, gj = 3 * e + j;
                k[gi * nd + gj] += ke[i * 6 + j];
                m[gi * nd + gj] += me[i * 6 + j];
            }
    for (int i = 0; i < nd; i++)
        keep[i] = 1;
    int last = 3 * ne;
    switch (bc) {
    case SS: /* v = 0 at both ends; u decoupled: fix all u (bending only) */
        for (int i = 0; i <= ne; i++)
            keep[(size_t)3 * i] = 0;
        keep[1] = keep[last + 1] = 0;
        break;
    case CANTILEVER: /* clamped at x = 0; axial fixed everywhere */
        for (int i = 0; i <= ne; i++)
            keep[(size_t)3 * i] = 0;
        keep[1] = keep[2] = 0;
        break;
    case AXIAL_FIXED_FREE: /* axial only: fix all v, theta and u at x = 0 */
        for (int i = 0; i <= ne; i++)
            keep[3 * i + 1] = keep[3 * i + 2] = 0;
        keep[0] = 0;
        break;
    }
    int nf = 0;
    int *map = calloc((size_t)nd, sizeof(int));
    for (int i = 0; i < nd; i++)
        if (keep[i])
            map[nf++] = i;
    double *a = calloc((size_t)nf * nf, sizeof(double));
    double *b = calloc((size_t)nf * nf, sizeof(double));
    double *w = calloc((size_t)nf, sizeof(double));
    for (int i = 0; i < nf; i++)
        for (int j = 0; j < nf; j++) {
            a[i * nf + j] = k[map[i] * nd + map[j]];
            b[i * nf + j] = m[map[i] * nd + map[j]];
        }
    assert_int_equal(LAPACKE_dsygv(LAPACK_ROW_MAJOR, 1, 'N', 'U', nf, a, nf, b, nf, w), 0);
    assert_true(nret <= nf);
    for (int i = 0; i < nret; i++)
        omega[i] = sqrt(w[i]);
    free(k);
    free(m);
    free(keep);
    free(map);
    free(a);
    free(b);
    free(w);
}

/* Simply supported: omega_k = (k pi / L)^2 sqrt(EI / m). Cubic Hermite elements with consistent
 * mass converge as h^4 and from above (Rayleigh-Ritz): with 10 elements the errors of modes 1..3
 * are 6.8e-6, 1.1e-4, 5.3e-4 (measured; (k h)^4 scaling), so 1e-3 is a real check of every
 * matrix term (a wrong coefficient moves them by percent). */
static void test_simply_supported(void **state)
{
    (void)state;
    double w[3];
    beam_freqs(SS, 10, 3, w);
    for (int k = 1; k <= 3; k++) {
        double exact = pow(k * M_PI / LEN, 2) * sqrt(EI / MASS);
        assert_true(w[k - 1] >= exact * (1.0 - 1e-12));
        assert_true(fabs(w[k - 1] / exact - 1.0) < 1e-3);
    }
    /* the first frequency with the paper's 0.5 m mesh (50 elements): 1.25e-8 measured, the
       h^4 extrapolation of the 10-element error (6.8e-6 / 625 = 1.1e-8); bound 5e-8 */
    beam_freqs(SS, 50, 1, w);
    assert_true(fabs(w[0] / (pow(M_PI / LEN, 2) * sqrt(EI / MASS)) - 1.0) < 5e-8);
}

/* Cantilever: omega_1 = 1.8751^2 sqrt(EI / (m L^4)) (beta_1 L = 1.87510407); 1e-4 covers the
 * 5-digit constant (4e-6) and the 10-element error (8.5e-7 measured); modes 2, 3 with beta L =
 * 4.69409, 7.85476 within 5e-4 (measured 3.3e-5, 2.6e-4: h^4 convergence). */
static void test_cantilever(void **state)
{
    (void)state;
    const double bl[3] = {1.8751, 4.69409, 7.85476};
    const double tol[3] = {1e-4, 5e-4, 5e-4};
    double w[3];
    beam_freqs(CANTILEVER, 10, 3, w);
    for (int k = 0; k < 3; k++) {
        double exact = bl[k] * bl[k] * sqrt(EI / (MASS * pow(LEN, 4)));
        assert_true(fabs(w[k] / exact - 1.0) < tol[k]);
    }
}

/* Axial bar fixed-free: omega_k = (2k - 1) pi / (2L) sqrt(EA / m). Linear elements with
 * consistent mass: relative error ~ (omega h / c)^2 / 24 (from above): with 50 elements modes 1..3
 * are off by 4.1e-5, 3.7e-4, 1.03e-3 (measured), so 1.5e-3 detects any wrong axial term (a factor 2
 * in EA moves f by 41 %). */
static void test_axial_bar(void **state)
{
    (void)state;
    double w[3];
    beam_freqs(AXIAL_FIXED_FREE, 50, 3, w);
    for (int k = 1; k <= 3; k++) {
        double exact = (2 * k - 1) * M_PI / (2.0 * LEN) * sqrt(EA / MASS);
        assert_true(w[k - 1] >= exact * (1.0 - 1e-12));
        assert_true(fabs(w[k - 1] / exact - 1.0) < 1.5e-3);
    }
}

/* Symmetric 6 x 6 eigenvalues (ascending). */
static void eig6(const double *a, double *w)
{
    double t[36];
    memcpy(t, a, sizeof(t));
    assert_int_equal(LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'N', 'U', 6, t, 6, w), 0);
}

/* A rotation is an orthogonal similarity: the global matrices have the local eigenvalues
 * (1e-9 relative: round-off), and a vertical member (c = 0, s = -1) carries its axial stiffness
 * EA/L on the global v DOFs and its bending 12EI/L^3 on u. */
static void test_rotation(void **state)
{
    (void)state;
    double kl[36], kg[36], ml[36], mg[36], wl[6], wg[6];
    double h = 0.5, c = cos(0.5236), s = sin(0.5236);
    sim_elem_frame_k_local(EA, EI, h, kl);
    sim_elem_frame_k_global(EA, EI, h, c, s, kg);
    eig6(kl, wl);
    eig6(kg, wg);
    for (int i = 0; i < 6; i++)
        assert_true(fabs(wg[i] - wl[i]) <= 1e-9 * fabs(wl[5]));
    sim_elem_frame_m_local(MASS, h, ml);
    sim_elem_frame_m_global(MASS, h, c, s, mg);
    eig6(ml, wl);
    eig6(mg, wg);
    for (int i = 0; i < 6; i++)
        assert_true(fabs(wg[i] - wl[i]) <= 1e-9 * fabs(wl[5]));
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++)
            assert_true(fabs(kg[i * 6 + j] - kg[j * 6 + i]) <= 1e-9 * wl[5] + 1e-6);
    sim_elem_frame_k_global(EA, EI, h, 0.0, -1.0, kg);
    assert_true(fabs(kg[1 * 6 + 1] / (EA / h) - 1.0) < 1e-12);
    assert_true(fabs(kg[0 * 6 + 0] / (12.0 * EI / (h * h * h)) - 1.0) < 1e-12);
    assert_true(fabs(kg[2 * 6 + 2] / (4.0 * EI / h) - 1.0) < 1e-12);
}

/* The consistent mass integrates to the member mass: the rigid translation r has r' M r = m L
 * (exact: the shape functions are a partition of unity). */
static void test_mass_total(void **state)
{
    (void)state;
    double mg[36];
    double h = 0.5;
    sim_elem_frame_m_global(MASS, h, 0.6, 0.8, mg);
    const double rx[6] = {1, 0, 0, 1, 0, 0}, ry[6] = {0, 1, 0, 0, 1, 0};
    for (int d = 0; d < 2; d++) {
        const double *r = d ? ry : rx;
        double sum = 0.0;
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < 6; j++)
                sum += r[i] * mg[i * 6 + j] * r[j];
        assert_true(fabs(sum / (MASS * h) - 1.0) < 1e-12);
    }
}

/* Spring: [k -k; -k k]. Hermite: reproduces any cubic v(x) exactly from its end values and
 * slopes (v = 1 + 2x - 3x^2 + 0.5x^3 here), to round-off. */
static void test_spring_and_hermite(void **state)
{
    (void)state;
    double ks[4];
    sim_elem_spring_k(3.5e6, ks);
    assert_true(ks[0] == 3.5e6 && ks[3] == 3.5e6 && ks[1] == -3.5e6 && ks[2] == -3.5e6);
    double h = 0.5;
    double v0 = 1.0, t0 = 2.0;
    double v1 = 1 + 2 * h - 3 * h * h + 0.5 * h * h * h, t1 = 2 - 6 * h + 1.5 * h * h;
    for (int i = 0; i <= 10; i++) {
        double x = h * i / 10.0, n[4];
        sim_elem_hermite(h, x, n);
        double v = n[0] * v0 + n[1] * t0 + n[2] * v1 + n[3] * t1;
        assert_true(fabs(v - (1 + 2 * x - 3 * x * x + 0.5 * x * x * x)) < 1e-13);
        assert_true(fabs(n[0] + n[2] - 1.0) < 1e-15);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_simply_supported), cmocka_unit_test(test_cantilever),
        cmocka_unit_test(test_axial_bar),        cmocka_unit_test(test_rotation),
        cmocka_unit_test(test_mass_total),       cmocka_unit_test(test_spring_and_hermite),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
