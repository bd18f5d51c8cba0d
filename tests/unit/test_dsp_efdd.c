/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* EFDD damping on the analytic 2-DOF system (test_dsp_sim.h) against the true damping ratio of
 * its Rayleigh damping. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dsp/dsp_efdd.h"
#include "dsp/dsp_segment.h"
#include "tests/unit/test_dsp_sim.h"

static void run_case(double zeta, size_t nperseg, double *ret_zeta, double *ret_f, double *f1)
{
    const double sk = 2.0 * M_PI * 1.0 / ((sqrt(5.0) - 1.0) / 2.0), k = sk * sk;
    double M[4] = {1, 0, 0, 1}, K[4] = {2 * k, -k, -k, k}, C[4], f[2], phi[4];
    assert_int_equal(tsim_modes(2, M, K, f, phi), 0);
    tsim_rayleigh(2, M, K, zeta, f[0], f[1], C);
    const double fs = 20.0;
    size_t n = 800000; /* 40000 s */
    double *x = malloc(sizeof(double) * n * 2);
    tsim_run(2, M, C, K, fs, n, 2000, 31, x);
    struct dsp_segment_params p;
    dsp_segment_params_default(&p);
    p.fs = fs, p.nch = 2, p.n = n, p.ch_s3 = -1;
    p.nperseg = nperseg, p.noverlap = nperseg / 2, p.nfft = 4 * nperseg;
    p.band_lo = 0.5, p.band_hi = 1.6;
    struct dsp_segment *s = NULL;
    assert_int_equal(dsp_segment_new(&p, &s), 0);
    struct dsp_segment_result r;
    assert_int_equal(dsp_segment_execute(s, x, NULL, &r), 0);
    assert_true(r.valid);
    *ret_zeta = r.zeta;
    *ret_f = r.f_efdd_hz;
    *f1 = f[0];
    dsp_segment_free(s);
    free(x);
}

/* 2 % damping, Welch blocks of 4096 samples at 20 Hz (205 s: Hann main lobe ~0.01 Hz against a
 * half-power bandwidth of 0.04 Hz), 40000 s of data (about 390 averages). The random error of
 * the log decrement dominates: over 16 seeds the damping error had mean +0.7 %, std 4 %, worst
 * -8.8 % (with 10000 s the std was 10 %). Tolerance 20 % (about 5 std); frequency 0.5 %. */
static void test_efdd_two_dof(void **state)
{
    (void)state;
    double z, fe, f1;
    run_case(0.02, 4096, &z, &fe, &f1);
    print_message("EFDD: zeta %.5f (true 0.02000, %+.1f %%), f %.4f Hz (true %.4f)\n", z,
                  100 * (z / 0.02 - 1), fe, f1);
    assert_true(fabs(z / 0.02 - 1.0) < 0.20);
    assert_true(fabs(fe / f1 - 1.0) < 0.005);
}

/* A bell with fewer than three usable extrema is reported, not invented. */
static void test_efdd_no_result(void **state)
{
    (void)state;
    struct dsp_efdd_params p = {.nch = 2,
                                .nfft = 64,
                                .fs = 10.0,
                                .mac_threshold = 0.8,
                                .max_halfwidth = 4,
                                .r_hi = 0.9,
                                .r_lo = 0.1};
    struct dsp_efdd *e = NULL;
    assert_int_equal(dsp_efdd_new(&p, &e), 0);
    double sv[33 * 2] = {0};
    double complex u[33 * 2];
    for (int i = 0; i < 33 * 2; i++)
        u[i] = 1.0;
    struct dsp_efdd_result r;
    assert_int_equal(dsp_efdd_execute(e, sv, u, 1, 30, 10, &r), -ENOENT); /* all zero */
    assert_true(isnan(r.zeta));
    assert_int_equal(dsp_efdd_execute(e, sv, u, 1, 40, 10, &r), -EINVAL); /* hi > nf */
    e = dsp_efdd_free(e);
    p.r_lo = 0.95;
    assert_int_equal(dsp_efdd_new(&p, &e), -EINVAL);
    assert_null(e); /* untouched */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_efdd_two_dof),
        cmocka_unit_test(test_efdd_no_result),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
