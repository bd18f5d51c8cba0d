/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* MSR estimators under sensor noise: bias and scatter of SVD, CROSS and CROSSREF at SNR 20
 * (white noise of RMS 5 % of each channel's clean RMS, sim/bridge-model.md) on a bridge-like
 * synthetic system whose first mode has S1/S2 = 0.1 exactly.
 *
 * System: 3 DOF (S1, S2, S3) built from chosen modes: Phi = [phi1 phi2 phi3] with
 * phi1 = (0.1, 1, -0.1) (sway: small vertical at mid-spans, large horizontal at the pier),
 * phi2 = (1, 0.3, 1), phi3 = (1, -0.2, -1); M = Phi^-T Phi^-1, K = Phi^-T diag(w^2) Phi^-1 so
 * that the undamped eigenproblem returns exactly these shapes at 1.42, 5.6 and 7.7 Hz; Rayleigh
 * 2 % on modes 1 and 2; white forces on all DOFs. Like the bridge, S1 is dominated by the higher
 * modes, so its 5 % noise is large against its mode-1 content. Analysis as the daemon's default:
 * 100 s at 100 Hz, Welch Hann 2048/1024/8192, band 0.8-3 Hz, cross_halfwidth 8 (defaults).
 *
 * Why 400 records: the per-record scatter is about 3.5 %, so the mean of 50 records carries a
 * 0.5 % sampling error, as large as the biases being compared (with 50 records the ordering of
 * |bias| flipped in 2 of 6 seed sets). With 400 the sampling error of the mean is about 0.17 %;
 * over four independent seed sets of 400 the SVD bias was +0.41..+0.68 %, CROSSREF's
 * -0.06..+0.26 % (CROSSREF always about 0.4 % below SVD on the same records).
 * What the measurement shows: 5 % noise adds scatter (about 1.9 % -> 3.5 %) but hardly any bias
 * to any estimator (noise-induced shift within +-0.1 %); the bias is leakage of modes 2 and 3
 * into the S1 component at the peak, which CROSSREF (G13/G23) largely cancels.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/dsp_segment.h"
#include "dsp/dsp_stats.h"
#include "tests/unit/test_dsp_sim.h"

#define NREC 400
#define NS   10000

static void build_system(double *M, double *K, double *C, double *ret_msr)
{
    const double phi[9] = {0.1, 1.0, 1.0, 1.0, 0.3, -0.2, -0.1, 1.0, -1.0}; /* row = DOF */
    const double f[3] = {1.42, 5.6, 7.7};
    double inv[9];
    memcpy(inv, phi, sizeof(inv));
    lapack_int ipiv[3];
    LAPACKE_dgetrf(LAPACK_ROW_MAJOR, 3, 3, inv, 3, ipiv);
    LAPACKE_dgetri(LAPACK_ROW_MAJOR, 3, inv, 3, ipiv);
    for (int i = 0; i < 3; i++) /* M = inv^T inv, K = inv^T diag(w^2) inv */
        for (int j = 0; j < 3; j++) {
            double m = 0, k = 0;
            for (int l = 0; l < 3; l++) {
                double w2 = pow(2 * M_PI * f[l], 2);
                m += inv[l * 3 + i] * inv[l * 3 + j];
                k += inv[l * 3 + i] * w2 * inv[l * 3 + j];
            }
            M[i * 3 + j] = m;
            K[i * 3 + j] = k;
        }
    double fm[3], sh[9];
    assert_int_equal(tsim_modes(3, M, K, fm, sh), 0);
    assert_true(fabs(fm[0] - 1.42) < 1e-9); /* the construction is what it claims */
    *ret_msr = sh[0] / sh[3];
    assert_true(fabs(*ret_msr - 0.1) < 1e-9);
    tsim_rayleigh(3, M, K, 0.02, fm[0], fm[1], C);
}

struct est {
    struct dsp_stats_acc a[3]; /* svd, cross, crossref */
};

static void run(double noise, struct est *ret, struct est *ret_shift, const struct est *clean,
                double *clean_vals)
{
    double M[9], K[9], C[9], msr;
    build_system(M, K, C, &msr);
    struct dsp_segment_params p;
    dsp_segment_params_default(&p); /* 100 Hz, 10000 rows, 2048/1024/8192, 0.8-3 Hz */
    p.efdd = 0;
    struct dsp_segment *s = NULL;
    assert_int_equal(dsp_segment_new(&p, &s), 0);
    double *x = malloc(sizeof(double) * NS * 3);
    for (int e = 0; e < 3; e++) {
        dsp_stats_reset(&ret->a[e]);
        dsp_stats_reset(&ret_shift->a[e]);
    }
    for (int rec = 0; rec < NREC; rec++) {
        tsim_run(3, M, C, K, 100.0, NS, 2000, 1000 + rec, x);
        if (noise > 0)
            tsim_add_noise(x, NS, 3, noise, 7000 + rec);
        struct dsp_segment_result r;
        assert_int_equal(dsp_segment_execute(s, x, NULL, &r), 0);
        assert_true(r.valid);
        /* the peak is mode 1 (per-segment f scatter is about 1 % at 100 s, DESIGN.md) */
        assert_true(fabs(r.f_hz / 1.42 - 1) < 0.05);
        double v[3] = {r.msr_svd, r.msr_cross, r.msr_crossref};
        for (int e = 0; e < 3; e++) {
            dsp_stats_add(&ret->a[e], v[e] / msr - 1.0, 1);
            if (clean)
                dsp_stats_add(&ret_shift->a[e], (v[e] - clean_vals[rec * 3 + e]) / msr, 1);
            else
                clean_vals[rec * 3 + e] = v[e];
        }
    }
    free(x);
    dsp_segment_free(s);
}

static void test_estimators_snr20(void **state)
{
    (void)state;
    static double clean_vals[NREC * 3];
    struct est clean, noisy, d0, shift;
    run(0.0, &clean, &d0, NULL, clean_vals);
    run(0.05, &noisy, &shift, &clean, clean_vals);
    const char *name[3] = {"svd", "cross", "crossref"};
    struct dsp_stats st[3], sc[3], ss[3];
    for (int e = 0; e < 3; e++) {
        dsp_stats_result(&clean.a[e], &sc[e]);
        dsp_stats_result(&noisy.a[e], &st[e]);
        dsp_stats_result(&shift.a[e], &ss[e]);
        print_message("MSR %-8s noise-free: bias %+6.2f %% scatter %5.2f %% | SNR 20: bias "
                      "%+6.2f %% scatter %5.2f %% | noise-induced shift %+6.2f %% (std %.2f %%)"
                      " [%zu records]\n",
                      name[e], 100 * sc[e].mean, 100 * sc[e].std, 100 * st[e].mean, 100 * st[e].std,
                      100 * ss[e].mean, 100 * ss[e].std, st[e].n);
    }
    /* The claims of dsp/README.md: at SNR 20 CROSSREF is the least biased, and CROSS scatters
     * less than SVD (scatter difference 0.5 % against a standard error of about 0.13 %). */
    assert_true(fabs(st[2].mean) < fabs(st[0].mean));
    assert_true(st[1].std < st[0].std);

    /* Heavy noise (RMS 40 % of the clean RMS, SNR 2.5): where noise bias shows. Measured:
     * shift svd +4.0 %, cross +1.6 %, crossref +6.2 % (a noisy denominator G[S2][S3], since S3
     * has little mode-1 content); scatter 24.5 / 20.5 / 48.7 %. Asserted: CROSS scatters less
     * than SVD (difference 4 %, standard error about 1 %). */
    struct est heavy, hshift;
    run(0.40, &heavy, &hshift, &clean, clean_vals);
    struct dsp_stats sh[3], hs[3];
    for (int e = 0; e < 3; e++) {
        dsp_stats_result(&heavy.a[e], &sh[e]);
        dsp_stats_result(&hshift.a[e], &hs[e]);
        print_message("MSR %-8s noise 40 %%: bias %+6.2f %% scatter %5.2f %% | noise-induced shift "
                      "%+6.2f %%\n",
                      name[e], 100 * sh[e].mean, 100 * sh[e].std, 100 * hs[e].mean);
    }
    assert_true(sh[1].std < sh[0].std);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_estimators_snr20),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
