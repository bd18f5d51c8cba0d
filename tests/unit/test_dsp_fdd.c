/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* FDD on analytic 2- and 3-DOF systems under white noise (exact ZOH discretisation in
 * test_dsp_sim.h), against the undamped eigenproblem as the independent expectation; peak
 * refinement accuracy on a pure tone; both LAPACK solvers agree. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dsp/dsp_fdd.h"
#include "dsp/dsp_segment.h"
#include "dsp/dsp_welch.h"
#include "tests/unit/test_dsp_sim.h"

#define FS 50.0

static size_t g_decim = 1; /* decimation used by analyse() */

/* Analyse a record with dsp_segment over [lo, hi] Hz; returns the result. */
static struct dsp_segment_result analyse(const double *x, size_t n, int nch, double lo, double hi,
                                         int s1, int s2, int s3, const double *ref)
{
    struct dsp_segment_params p;
    dsp_segment_params_default(&p);
    p.fs = FS;
    p.nch = (size_t)nch;
    p.n = n;
    p.nperseg = 2048; /* 41 s blocks: Hann main lobe ~0.05 Hz, modes >= 0.45 Hz apart */
    p.noverlap = 1024;
    p.nfft = 8192;
    p.band_lo = lo;
    p.band_hi = hi;
    p.ch_s1 = s1;
    p.ch_s2 = s2;
    p.ch_s3 = s3;
    p.ref_shape = ref;
    p.efdd = 0;
    p.decim = g_decim;
    if (g_decim > 1)
        p.nperseg = 1024, p.noverlap = 512, p.nfft = 4096; /* same block duration */
    struct dsp_segment *s = NULL;
    assert_int_equal(dsp_segment_new(&p, &s), 0);
    struct dsp_segment_result r;
    assert_int_equal(dsp_segment_execute(s, x, NULL, &r), 0);
    dsp_segment_free(s);
    return r;
}

/* The 2-DOF chain of test_two_dof: n samples [n x 2] at FS (malloc'd), its frequencies f [2]
 * (Hz) and mode shapes phi [2 x 2] row-major (column j: mode j). */
static double *two_dof_record(size_t n, double f[2], double phi[4])
{
    const double sk = 2.0 * M_PI * 1.0 / ((sqrt(5.0) - 1.0) / 2.0), k = sk * sk;
    double M[4] = {1, 0, 0, 1}, K[4] = {2 * k, -k, -k, k}, C[4];
    assert_int_equal(tsim_modes(2, M, K, f, phi), 0);
    tsim_rayleigh(2, M, K, 0.01, f[0], f[1], C);
    double *x = malloc(sizeof(double) * n * 2);
    assert_non_null(x);
    tsim_run(2, M, C, K, FS, n, 5000, 11, x);
    return x;
}

/* 2-DOF chain m1 = m2 = 1 kg, k1 = k2 = k: f = (sqrt(5) -+ 1)/2 * sqrt(k) / 2 pi, chosen as
 * 1.0 and 2.618 Hz; Rayleigh 1 % on both modes. 6000 s at 50 Hz, Welch 2048/1024/8192 (about
 * 290 blocks). Measured over 20 seeds (this test's code with the seed varied): frequency error
 * mean +0.03 %, std 0.065 %, worst 0.20 %; MSR error std 0.054 %, worst 0.11 %. So the 0.5 %
 * (frequency) and 2 % (MSR) tolerances of issue 4 sit at more than 7 standard deviations. */
static void test_two_dof(void **state)
{
    (void)state;
    double f[2], phi[4];
    size_t n = 300000;
    double *x = two_dof_record(n, f, phi);

    double ref1[2] = {phi[0], phi[2]}, ref2[2] = {phi[1], phi[3]};
    struct dsp_segment_result r1 = analyse(x, n, 2, 0.5, 1.6, 0, 1, -1, ref1);
    struct dsp_segment_result r2 = analyse(x, n, 2, 2.0, 3.5, 0, 1, -1, ref2);
    print_message("2-DOF: f %.4f/%.4f Hz (exact %.4f/%.4f), MAC %.5f/%.5f, MSR %.4f (exact "
                  "%.4f)\n",
                  r1.f_hz, r2.f_hz, f[0], f[1], r1.mac, r2.mac, r1.msr, phi[0] / phi[2]);
    assert_true(r1.valid && r2.valid);
    assert_true(fabs(r1.f_hz / f[0] - 1.0) < 0.005); /* 0.5 %: issue 4 */
    assert_true(fabs(r2.f_hz / f[1] - 1.0) < 0.005);
    assert_true(r1.mac >= 0.99 && r2.mac >= 0.99);
    double msr_exact = phi[0] / phi[2];
    assert_true(fabs(r1.msr / msr_exact - 1.0) < 0.02); /* 2 %: issue 4 */
    assert_true(fabs(r1.msr_phase) < 0.05);             /* a real mode: phase near 0 */
    free(x);
}

/* The same 2-DOF record decimated by 2 (50 -> 25 Hz, blocks of the same 41 s): the
 * anti-alias filter must not move the modes (0.5 %) nor the MSR (2 %); both modes lie well
 * inside the passband (2.6 Hz against a 12.5 Hz Nyquist). */
static void test_two_dof_decimated(void **state)
{
    (void)state;
    double f[2], phi[4];
    size_t n = 300000;
    double *x = two_dof_record(n, f, phi);
    g_decim = 2;
    struct dsp_segment_result r1 = analyse(x, n, 2, 0.5, 1.6, 0, 1, -1, NULL);
    struct dsp_segment_result r2 = analyse(x, n, 2, 2.0, 3.5, 0, 1, -1, NULL);
    g_decim = 1;
    print_message("2-DOF decimated x2: f %.4f/%.4f Hz (exact %.4f/%.4f), MSR %.4f (exact %.4f)\n",
                  r1.f_hz, r2.f_hz, f[0], f[1], r1.msr, phi[0] / phi[2]);
    assert_true(r1.valid && r2.valid);
    assert_true(fabs(r1.f_hz / f[0] - 1.0) < 0.005);
    assert_true(fabs(r2.f_hz / f[1] - 1.0) < 0.005);
    assert_true(fabs(r1.msr / (phi[0] / phi[2]) - 1.0) < 0.02);
    free(x);
}

/* 3-DOF chain with unequal masses and springs (modes at 0.686, 1.714 and 2.519 Hz), Rayleigh
 * 1 %; S1 = DOF 0, S2 = DOF 1, S3 = DOF 2. All three modes from dsp_fdd_peaks over 0.3-4 Hz.
 * Measured over 20 seeds: frequency errors std <= 0.07 %, worst 0.16 %; MSR and S3/S2 errors
 * std <= 0.07 %, worst 0.17 %: the tolerances below are far outside the scatter. */
static void test_three_dof(void **state)
{
    (void)state;
    const double m[3] = {1.0, 1.5, 0.8}, kk[3] = {120.0, 90.0, 60.0};
    double M[9] = {0}, K[9] = {0}, C[9], f[3], phi[9];
    for (int i = 0; i < 3; i++)
        M[(size_t)i * 4] = m[i];
    /* fixed base - k0 - m0 - k1 - m1 - k2 - m2 */
    K[0] = kk[0] + kk[1], K[1] = -kk[1];
    K[3] = -kk[1], K[4] = kk[1] + kk[2], K[5] = -kk[2];
    K[7] = -kk[2], K[8] = kk[2];
    assert_int_equal(tsim_modes(3, M, K, f, phi), 0);
    tsim_rayleigh(3, M, K, 0.01, f[0], f[2], C);
    size_t n = 300000;
    double *x = malloc(sizeof(double) * n * 3);
    tsim_run(3, M, C, K, FS, n, 5000, 23, x);

    double ref1[3] = {phi[0], phi[3], phi[6]};
    struct dsp_segment_result r = analyse(x, n, 3, 0.3, 1.2, 0, 1, 2, ref1);
    struct dsp_segment_params p;
    dsp_segment_params_default(&p);
    p.fs = FS, p.n = n, p.nperseg = 2048, p.noverlap = 1024, p.nfft = 8192;
    p.band_lo = 0.3, p.band_hi = 4.0, p.efdd = 0;
    struct dsp_segment *s = NULL;
    assert_int_equal(dsp_segment_new(&p, &s), 0);
    struct dsp_segment_result r0;
    assert_int_equal(dsp_segment_execute(s, x, NULL, &r0), 0);
    size_t nf = dsp_segment_nf(s);
    double df = dsp_segment_df(s);
    int err;
    struct dsp_fdd *fdd = dsp_segment_decompose(s, 1, nf, &err);
    assert_non_null(fdd);
    struct dsp_peak pk[3];
    /* min_sep 20 lines = 0.24 Hz: Welch/Hann side lumps of one mode are not a second mode */
    int np = dsp_fdd_peaks(fdd, (size_t)(0.3 / df), (size_t)(4.0 / df), df, 20, 3, pk);
    assert_int_equal(np, 3);
    for (int j = 0; j < 3; j++) {
        int found = 0;
        for (int i = 0; i < np; i++) {
            if (fabs(pk[i].f_hz / f[j] - 1.0) >= 0.005) /* 0.5 %: issue 4 */
                continue;
            found = 1;
            double ref[3] = {phi[0 * 3 + j], phi[1 * 3 + j], phi[2 * 3 + j]};
            double mac = dsp_mac_real(dsp_fdd_u1(fdd) + pk[i].line * 3, ref, 3);
            print_message("3-DOF mode %d: f %.4f Hz (exact %.4f) MAC %.5f\n", j + 1, pk[i].f_hz,
                          f[j], mac);
            assert_true(mac >= 0.99); /* well separated modes (ratio >= 1.5): issue 4 */
        }
        assert_true(found);
    }
    dsp_segment_free(s);
    double msr_exact = phi[0] / phi[3], s3_exact = phi[6] / phi[3];
    print_message("3-DOF mode 1: MSR %.4f (exact %.4f), S3/S2 %.4f (exact %.4f)\n", r.msr,
                  msr_exact, r.msr_s3, s3_exact);
    assert_true(r.valid);
    assert_true(fabs(r.msr / msr_exact - 1.0) < 0.02);   /* 2 % */
    assert_true(fabs(r.msr_s3 / s3_exact - 1.0) < 0.02); /* 2 % */
    assert_true(r.mac >= 0.99);
    free(x);
}

/* Peak refinement on a pure tone (noise-free, Hann, nfft = 4 nperseg): the parabola on log(s1)
 * lands within 1 % of a line spacing of the true frequency, over tones spread across a line.
 * Without refinement the error would reach 0.5 line, so this test fails if refinement breaks. */
static void test_refinement_accuracy(void **state)
{
    (void)state;
    const size_t n = 4096, nch = 2;
    struct dsp_welch_params wp = {.fs = 100.0,
                                  .nch = nch,
                                  .nperseg = 2048,
                                  .noverlap = 1024,
                                  .nfft = 8192,
                                  .window = DSP_WINDOW_HANN,
                                  .detrend_mean = 1};
    struct dsp_welch *w = NULL;
    assert_int_equal(dsp_welch_new(&wp, &w), 0);
    size_t nf = dsp_welch_nf(w);
    double df = dsp_welch_df(w);
    struct dsp_fdd_params fp = {.nch = nch, .nf = nf, .solver = DSP_FDD_ZHEEVD};
    struct dsp_fdd *fdd = NULL;
    assert_int_equal(dsp_fdd_new(&fp, &fdd), 0);
    double *x = malloc(sizeof(double) * n * nch);
    double complex *G = malloc(sizeof(double complex) * nf * nch * nch);
    double worst = 0.0;
    for (int t = 0; t < 11; t++) {
        double f0 = 1.4 + df * t / 10.0;
        for (size_t i = 0; i < n; i++) {
            x[i * 2] = 0.1 * cos(2 * M_PI * f0 * i / 100.0);
            x[i * 2 + 1] = cos(2 * M_PI * f0 * i / 100.0 + 0.3);
        }
        assert_true(dsp_welch_execute(w, x, n, NULL, G) > 0);
        assert_int_equal(dsp_fdd_execute(fdd, G, 50, 300), 0);
        struct dsp_peak pk;
        assert_int_equal(dsp_fdd_peak(fdd, 50, 300, df, &pk), 0);
        double e = fabs(pk.f_hz - f0) / df;
        if (e > worst)
            worst = e;
    }
    print_message("refinement: worst error %.4f of a line (df %.5f Hz)\n", worst, df);
    assert_true(worst < 0.01);
    free(x);
    free(G);
    dsp_fdd_free(fdd);
    dsp_welch_free(w);
}

/* zheevd and zgesvd must agree on singular values and vectors (a second implementation);
 * relative 1e-9 allows rounding in two different LAPACK algorithms. */
static void test_solvers_agree(void **state)
{
    (void)state;
    const size_t nch = 3, nf = 64;
    double complex *G = malloc(sizeof(double complex) * nf * nch * nch);
    struct tsim_rng rng;
    tsim_seed(&rng, 5);
    for (size_t k = 0; k < nf; k++) {
        double complex a[9];
        for (int i = 0; i < 9; i++)
            a[i] = tsim_gauss(&rng) + I * tsim_gauss(&rng);
        for (size_t i = 0; i < nch; i++) /* G = A A^H */
            for (size_t j = 0; j < nch; j++) {
                double complex s = 0;
                for (size_t l = 0; l < nch; l++)
                    s += a[i * 3 + l] * conj(a[j * 3 + l]);
                G[k * 9 + i * 3 + j] = s;
            }
    }
    struct dsp_fdd_params p1 = {.nch = nch, .nf = nf, .solver = DSP_FDD_ZHEEVD};
    struct dsp_fdd_params p2 = {.nch = nch, .nf = nf, .solver = DSP_FDD_ZGESVD};
    struct dsp_fdd *a = NULL, *b = NULL;
    assert_int_equal(dsp_fdd_new(&p1, &a), 0);
    assert_int_equal(dsp_fdd_new(&p2, &b), 0);
    assert_int_equal(dsp_fdd_execute(a, G, 0, nf), 0);
    assert_int_equal(dsp_fdd_execute(b, G, 0, nf), 0);
    for (size_t k = 0; k < nf; k++) {
        for (size_t i = 0; i < nch; i++) {
            double sa = dsp_fdd_sv(a)[k * nch + i], sb = dsp_fdd_sv(b)[k * nch + i];
            assert_true(fabs(sa - sb) <= 1e-9 * dsp_fdd_sv(a)[k * nch]);
        }
        assert_true(dsp_mac(dsp_fdd_u1(a) + k * nch, dsp_fdd_u1(b) + k * nch, nch) > 1 - 1e-9);
        /* u1 really is the first eigenvector: G u = s1 u */
        const double complex *u = dsp_fdd_u1(a) + k * nch;
        for (size_t i = 0; i < nch; i++) {
            double complex gu = 0;
            for (size_t j = 0; j < nch; j++)
                gu += G[k * 9 + i * 3 + j] * u[j];
            assert_true(cabs(gu - dsp_fdd_sv(a)[k * nch] * u[i]) < 1e-9 * dsp_fdd_sv(a)[k * nch]);
        }
    }
    dsp_fdd_free(a);
    dsp_fdd_free(b);
    free(G);
}

/* MAC and signed ratio against hand values. */
static void test_mac_ratio(void **state)
{
    (void)state;
    double complex a[2] = {1, 2}, b[2] = {2 * I, 4 * I}, c[2] = {2, -1};
    assert_true(fabs(dsp_mac(a, b, 2) - 1.0) < 1e-12); /* same shape, other phase */
    assert_true(fabs(dsp_mac(a, c, 2)) < 1e-12);       /* orthogonal */
    double ref[2] = {1, 1};
    assert_true(fabs(dsp_mac_real(a, ref, 2) - 9.0 / 10.0) < 1e-12); /* 3^2 / (5 * 2) */
    double ph;
    assert_true(fabs(dsp_signed_ratio(-0.1, 1.0, &ph) + 0.1) < 1e-15 && fabs(ph) < 1e-15);
    double r = dsp_signed_ratio(0.1 * cexp(I * 3.0), 1.0, &ph); /* nearly -0.1 */
    assert_true(fabs(r + 0.1) < 1e-12 && fabs(ph - (3.0 - M_PI)) < 1e-12);
    assert_true(isnan(dsp_signed_ratio(1.0, 0.0, &ph)) && isnan(ph));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_two_dof),       cmocka_unit_test(test_two_dof_decimated),
        cmocka_unit_test(test_three_dof),     cmocka_unit_test(test_refinement_accuracy),
        cmocka_unit_test(test_solvers_agree), cmocka_unit_test(test_mac_ratio),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
