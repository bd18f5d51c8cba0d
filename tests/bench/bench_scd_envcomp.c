/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* bench_scd_envcomp: the CPU the temperature compensation adds to a window, against the
 * window's analysis (issue 11: target < 10 %).
 *
 * The figure is measured on the pipeline itself: two scd_pipeline objects made from the default
 * config, one with [compensation] off, one with mode covariates, are fed the same windows (10
 * segments of 10000 x 3 samples, scd_pipeline_samples), alternately, and the thread CPU time of
 * each window is taken: everything the pipeline does per window (alignment, the segments'
 * dsp_segment_execute, with the compensation the f2 / f3 lines in the execute's Welch pass and
 * the two band peaks of every segment, the decision step). The medians over the repetitions
 * are compared: added = on - off (+ what a trained compensated decision step costs beyond the
 * off one: the pipelines' engine is still training, no temperatures arrive), ratio = added /
 * off. Then the parts, per segment: the execute without and with the f2 / f3 lines, the band
 * peaks, and the former path for comparison (a plain execute, then dsp_segment_spectra over
 * the f2 / f3 bands, a second Welch pass); and the decision step off and compensated (trained),
 * and the step that fits the model (once per training).
 * The segments are synthetic (three modes at 1.42, 5.60 and 7.70 Hz in white noise): the cost
 * of the analysis does not depend on the data. Exit status 2 when the ratio is not below 10 %.
 *
 *   make BUILD=build build/bench/bench_scd_envcomp && build/bench/bench_scd_envcomp [reps]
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

/* CPU time of this thread: the machine may be shared, wall time would count the others */
static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof(double), cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct seen {
    unsigned windows;
    double f2, f3;
};

static void on_window(void *ctx, const struct scd_pipeline_window *w)
{
    struct seen *s = ctx;
    s->windows++;
    s->f2 = w->f2_hz_mean;
    s->f3 = w->f3_hz_mean;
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
    size_t lo[2], hi[2];
    if (!scd_pipeline_f23_lines(&cfg, seg, lo, hi))
        return 1;

    /* the pipelines, compensation off and on, the same windows alternately */
    struct scd_config coff = cfg;
    coff.compensation.mode = SCD_CFG_COMP_OFF;
    struct seen soff = {0, NAN, NAN}, son = {0, NAN, NAN};
    struct scd_pipeline *poff_p = NULL, *pon_p = NULL;
    char err[256];
    if (scd_pipeline_new(&coff, on_window, &soff, &poff_p, err, sizeof(err)) < 0 ||
        scd_pipeline_new(&cfg, on_window, &son, &pon_p, err, sizeof(err)) < 0) {
        fprintf(stderr, "bench_scd_envcomp: %s\n", err);
        return 1;
    }
    const unsigned nseg = cfg.analysis.segments_per_window;
    double *tw_off = malloc(sizeof(double) * (size_t)reps),
           *tw_on = malloc(sizeof(double) * (size_t)reps);
    const int warm = 2;
    for (int k = -warm; k < reps; k++) {
        uint64_t base = (uint64_t)(k + warm) * nseg * n;
        double a = now_s();
        for (unsigned i = 0; i < nseg; i++)
            scd_pipeline_samples(poff_p, base + i * n, x, n);
        double b = now_s();
        for (unsigned i = 0; i < nseg; i++)
            scd_pipeline_samples(pon_p, base + i * n, x, n);
        double c = now_s();
        if (k >= 0) {
            tw_off[k] = b - a;
            tw_on[k] = c - b;
        }
    }
    if (soff.windows < (unsigned)reps || son.windows < (unsigned)reps || !isfinite(son.f2) ||
        !isfinite(son.f3) || isfinite(soff.f2)) {
        fprintf(stderr, "bench_scd_envcomp: the pipelines did not analyse every window\n");
        return 1;
    }
    double w_off = median(tw_off, reps), w_on = median(tw_on, reps);

    /* the parts, per segment */
    struct dsp_segment *segl = NULL; /* the pipeline's with the compensation on */
    if (dsp_segment_new(&dp, &segl) < 0 || dsp_segment_set_lines(segl, 2, lo, hi) < 0)
        return 1;
    double *t_ex = malloc(sizeof(double) * (size_t)reps),
           *t_exl = malloc(sizeof(double) * (size_t)reps),
           *t_pk = malloc(sizeof(double) * (size_t)reps),
           *t_old = malloc(sizeof(double) * (size_t)reps);
    struct dsp_segment_result r;
    double f2 = NAN, f3 = NAN;
    for (int k = 0; k < reps; k++) {
        double a = now_s();
        dsp_segment_execute(seg, x, NULL, &r);
        double b = now_s();
        dsp_segment_spectra(seg, lo[0], hi[1]); /* the former path: a second Welch pass */
        scd_pipeline_band_peak(seg, lo[0], hi[0], &f2);
        scd_pipeline_band_peak(seg, lo[1], hi[1], &f3);
        double c = now_s();
        dsp_segment_execute(segl, x, NULL, &r);
        double d = now_s();
        scd_pipeline_band_peak(segl, lo[0], hi[0], &f2);
        scd_pipeline_band_peak(segl, lo[1], hi[1], &f3);
        double e = now_s();
        t_ex[k] = b - a;
        t_old[k] = c - b;
        t_exl[k] = d - c;
        t_pk[k] = e - d;
    }
    double m_ex = median(t_ex, reps), m_exl = median(t_exl, reps), m_pk = median(t_pk, reps),
           m_old = median(t_old, reps);

    /* decision steps, off and compensated (trained), 10 segments per window */
    struct scd_decision_params poff, pon;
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
    double step = t_on > t_off ? t_on - t_off : 0.0;
    double added = w_on - w_off + step;
    double ratio = added / w_off;
    printf("bench_scd_envcomp: default config, %d windows each (f2 %.4f Hz, f3 %.4f Hz found); "
           "thread CPU time, medians\n",
           reps, son.f2, son.f3);
    printf("  window through scd_pipeline, compensation off   %10.3f ms\n", 1e3 * w_off);
    printf("  window through scd_pipeline, compensation on    %10.3f ms\n", 1e3 * w_on);
    printf("  per segment: dsp_segment_execute, band only     %10.3f ms\n", 1e3 * m_ex);
    printf("  per segment: the same with the f2/f3 lines      %10.3f ms (+%.3f ms)\n", 1e3 * m_exl,
           1e3 * (m_exl - m_ex));
    printf("  per segment: the two band peaks after it        %10.3f ms\n", 1e3 * m_pk);
    printf("  per segment: former path, second Welch pass + peaks %6.3f ms\n", 1e3 * m_old);
    printf("  decision step, compensation off                 %10.3f us\n", 1e6 * t_off);
    printf("  decision step, compensated (trained)            %10.3f us\n", 1e6 * t_on);
    printf("  the step that fits the model (%d windows)       %10.3f us (once per training)\n",
           ntrain, 1e6 * t_fit);
    printf("  added by compensation: %.3f ms per window (pipeline on - off %.3f ms, trained step "
           "+%.3f us)\n",
           1e3 * added, 1e3 * (w_on - w_off), 1e6 * step);
    printf("  ratio added / window analysis (off): %.2f %% (target < 10 %%)\n", 100 * ratio);
    scd_pipeline_free(poff_p);
    scd_pipeline_free(pon_p);
    scd_decision_free(doff);
    scd_decision_free(don);
    dsp_segment_free(seg);
    dsp_segment_free(segl);
    free(tw_off);
    free(tw_on);
    free(t_ex);
    free(t_exl);
    free(t_pk);
    free(t_old);
    free(x);
    return ratio < 0.10 ? 0 : 2;
}
