/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* bench_scd_envcomp: the CPU the temperature compensation adds to a window, against the
 * window's analysis (issue 11: target < 10 %).
 *
 * A window's analysis is segments_per_window dsp_segment_execute calls (default config: 10
 * segments of 10000 x 3 samples, Welch 2048 / 8192, FDD of the 0.8-3 Hz band) plus one
 * scd_decision_step. The compensation adds, per segment, the f2/f3 search of the pipeline (one
 * dsp_segment_decompose over the f2 and f3 bands and two dsp_fdd_peak), and per window the
 * scd_envcomp_execute inside scd_decision_step (filters, node checks, prediction; the fit itself
 * runs once, at the end of training, and is timed apart, as is a refit after a node drops out).
 * The segments are synthetic (three modes at 1.42, 5.60 and 7.70 Hz in white noise): the cost
 * of the analysis does not depend on the data.
 *
 *   make BUILD=build build/bench/bench_scd_envcomp && build/bench/bench_scd_envcomp
 */
#include "daemon/lib/scd_config.h"
#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_envcomp.h"
#include "daemon/lib/scd_pipeline.h"
#include "dsp/dsp_segment.h"
#include "tests/unit/test_scd_decision_rng.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 20;
    if (reps < 1)
        reps = 1;
    struct scd_config cfg;
    scd_config_defaults(&cfg);
    cfg.compensation.mode = SCD_CFG_COMP_COVARIATES;
    struct dsp_segment_params dp;
    scd_pipeline_dsp_params(&cfg, &dp);
    struct dsp_segment *seg;
    if (dsp_segment_new(&dp, &seg) < 0)
        return 1;
    size_t n = dp.n;
    double *x = malloc(n * 3 * sizeof(double));
    struct trng g;
    trng_seed(&g, 1);
    const double fm[3] = {1.4247, 5.6043, 7.6969},
                 sh[3][3] = {{0.09, 1, -0.09}, {1, 0.1, 1}, {1, 0, -1}};
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            double v = 0.3 * trng_normal(&g);
            for (int m = 0; m < 3; m++)
                v += sh[m][c] * sin(2 * M_PI * fm[m] * (double)i / dp.fs + m);
            x[i * 3 + c] = v;
        }
    /* the f2/f3 bands as the pipeline maps them */
    double df = dsp_segment_df(seg);
    size_t lo[2] = {(size_t)floor(cfg.compensation.f2_band_low_hz / df),
                    (size_t)floor(cfg.compensation.f3_band_low_hz / df)};
    size_t hi[2] = {(size_t)ceil(cfg.compensation.f2_band_high_hz / df) + 1,
                    (size_t)ceil(cfg.compensation.f3_band_high_hz / df) + 1};

    struct dsp_segment_result r;
    double t0 = now_s();
    for (int k = 0; k < reps; k++)
        dsp_segment_execute(seg, x, NULL, &r);
    double t_seg = (now_s() - t0) / reps;
    double f2 = NAN, f3 = NAN;
    /* each time after a fresh execute: the execute computes its band's cross-spectra only, the
     * pipeline computes the f2 / f3 lines first (scd_pipeline.c find_f23), then the peaks */
    t0 = now_s();
    for (int k = 0; k < reps; k++) {
        dsp_segment_execute(seg, x, NULL, &r);
        dsp_segment_spectra(seg, lo[0], hi[1]); /* both bands in one run, as find_f23 */
        scd_pipeline_band_peak(seg, lo[0], hi[0], &f2);
        scd_pipeline_band_peak(seg, lo[1], hi[1], &f3);
    }
    double t_f23 = fmax(0.0, (now_s() - t0) / reps - t_seg);

    /* decision steps, off and compensated (trained), 10 segments per window */
    struct scd_decision_params poff, pon;
    struct scd_config coff = cfg;
    coff.compensation.mode = SCD_CFG_COMP_OFF;
    scd_pipeline_decision_params(&coff, &poff);
    scd_pipeline_decision_params(&cfg, &pon);
    struct scd_decision *doff, *don;
    if (scd_decision_new(&poff, &doff) < 0 || scd_decision_new(&pon, &don) < 0)
        return 1;
    const int nwin = 2000, ntrain = (int)pon.comp.train_windows;
    double t_off = 0, t_on = 0, t_fit = 0;
    int timed = 0;
    for (int w = 1; w <= nwin; w++) {
        double fv[10], mv[10], t[3];
        double ph = 2 * M_PI * w / 86.4;
        t[0] = 10 + 6 * sin(ph) + 0.1 * trng_normal(&g);
        t[1] = 10 + 3 * sin(ph - 1.3) + 0.1 * trng_normal(&g);
        t[2] = t[0] + 0.1 * trng_normal(&g);
        for (int i = 0; i < 10; i++) {
            fv[i] = 1.4247 * (1 - 0.00075 * (t[0] - 10) - 0.0014 * (t[1] - 10)) *
                    (1 + 0.0096 * trng_normal(&g));
            mv[i] = 0.0949 * (1 + 0.01 * (t[0] - 10) - 0.0058 * (t[1] - 10)) *
                    (1 + 0.038 * trng_normal(&g));
        }
        struct scd_decision_window win = {
            .seq = (uint64_t)w, .f_hz = fv, .msr = mv, .n_valid = 10, .temp_c = t, .n_temp = 3};
        struct scd_decision_result res;
        double a = now_s();
        scd_decision_step(doff, &win, &res);
        double b = now_s();
        scd_decision_step(don, &win, &res);
        double c = now_s();
        if (w == ntrain)
            t_fit = c - b; /* the step that fits the model */
        if (w > ntrain + 1) {
            t_off += b - a;
            t_on += c - b;
            timed++;
        }
    }
    t_off /= timed;
    t_on /= timed;
    double window = 10 * t_seg + t_off;
    double added = 10 * t_f23 + (t_on - t_off);
    printf("bench_scd_envcomp: default config, %d repetitions (f2 %.4f Hz, f3 %.4f Hz found)\n",
           reps, f2, f3);
    printf("  segment analysis (dsp_segment_execute)      %10.3f ms\n", 1e3 * t_seg);
    printf("  f2/f3 search per segment                    %10.3f ms\n", 1e3 * t_f23);
    printf("  decision step, compensation off             %10.3f us\n", 1e6 * t_off);
    printf("  decision step, compensated                  %10.3f us\n", 1e6 * t_on);
    printf("  the step that fits the model (%d windows)   %10.3f us (once per training)\n", ntrain,
           1e6 * t_fit);
    printf("  window analysis: %.3f ms; added by compensation: %.3f ms\n", 1e3 * window,
           1e3 * added);
    printf("  ratio added / window analysis: %.2f %% (target < 10 %%)\n", 100 * added / window);
    scd_decision_free(doff);
    scd_decision_free(don);
    dsp_segment_free(seg);
    free(x);
    return added / window < 0.10 ? 0 : 2;
}
