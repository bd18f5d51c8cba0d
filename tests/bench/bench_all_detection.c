/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Detection-performance study (issue 8): how early scour is caught and how rarely a false alarm
 * is raised, measured by driving the real code: the simulator (sim_model, sim_dyn with modal
 * superposition, ambient load, sim_noise at an SNR, sim_quantize to the CAN scale), the daemon's
 * analysis (dsp_segment with the parameters scd_pipeline_dsp_params maps from the default
 * config) and the daemon's decision engine (scd_decision with scd_pipeline_decision_params).
 *
 * Method (DESIGN.md "Decision": segments behave as independent, checked here):
 *  1. Segment pools. For every state (pier scour depth, member temperatures) one or more long
 *     ambient records are simulated by libsim's executor (sim_run_exec: each its own seed, 50 s
 *     warm-up = 9 damping time constants of mode 1 discarded, one 100 s segment per chunk).
 *     Every segment is analysed three times, with sensor noise off, at SNR 20 and at SNR 10
 *     (white noise of std RMS_ref / SNR per channel, RMS_ref = clean RMS of the healthy bridge
 *     from the full Wilson-theta model, sim_noise_measure over a 300 s reference record: the
 *     noise is the sensors', it does not change with the bridge), always quantised to 1e-5
 *     m/s^2 per LSB as the CAN nodes do. Stored per segment: f, MSR by SVD, CROSS and CROSSREF.
 *     The pools are built by 2 worker processes (fork; results in shared memory).
 *  2. Runs are assembled from the pools by seeded sampling WITHOUT replacement within a run
 *     (a run never sees a segment twice); across runs segments are reused (printed), which
 *     resamples the empirical segment distribution (a bootstrap), see DETECTION.md.
 *  3. Each window (10 segments; invalid segment estimates left out as the pipeline does) goes
 *     through scd_decision_step; the classes and alert events it returns are counted.
 *
 * Usage: bench_all_detection [--check | --quick | --full] [--jobs N] [--plot FILE]
 *                            [--estimator svd|cross|crossref] [--seed N] [--runs N] [--grid]
 *                            [--modes N] [--pool-cap N] [--progress | --quiet]
 *   (no mode)  --check: the model checks only (reduced modal truncation against the full model,
 *              ~10 s); what `make bench` runs on the bare binary.
 *   --quick    small pools and 100 runs per cell (bench_all_detection.sh, under ~90 s).
 *   --full     the study of DETECTION.md (>= 200 runs per cell, >= 10 000 healthy windows).
 *   --grid     also evaluate the candidate operating points (summary lines).
 *   --estimator  the MSR estimator of the plot's solid curves and of the goal line (default:
 *              the shipped config's); the tables always cover all three.
 *   --modes N  modes kept in the modal superposition (default 8).
 *   --pool-cap N  at most N segments per pool (a quick run of the program itself, for its
 *              tests; the figures then mean nothing).
 *   --progress, --quiet  the long phases (model check, segment pools) keep a progress line on
 *              stderr (sim_progress: percent, simulated seconds, x real time, ETA) when it is a
 *              terminal; --progress shows it on a file too, --quiet never.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <plplot.h>

/* the figure's text placement, shared with scour-analyze's plots (one copy of the font widths) */
#include "daemon/analyze/scour-analyze-layout.c"
#include "daemon/lib/scd_config.h"
#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_pipeline.h"
#include "drivers/drv_proto.h"
#include "drivers/drv_text.h"
#include "dsp/dsp_segment.h"
#include "sim/sim_dyn.h"
#include "sim/sim_load.h"
#include "sim/sim_model.h"
#include "sim/sim_noise.h"
#include "sim/sim_progress.h"
#include "sim/sim_run.h"

#include "tests/bench/detection_pools.c"

/* Detection cell: B healthy windows, then det_windows windows in state `target`. */
struct det_ctx {
    int healthy, target;
    long switch_seg;
};
static int det_state(void *ctx, long seg)
{
    const struct det_ctx *c = ctx;
    return seg < c->switch_seg ? c->healthy : c->target;
}

#define MAXW 8
struct det_res {
    int runs;
    double p_within[MAXW]; /* P(scour verdict in windows 1..k) */
    double p_alert[MAXW];  /* P(scour alert raised by window k) */
    double cls_w2[NCLS];   /* class fractions at scoured window 2 */
    double masking_w2;     /* masking flag at window 2 */
    double p_mask_within2; /* masking flag or scour verdict within 2 */
};

static int run_detection(struct mc *mc, const struct scd_decision_params *p, int target,
                         uint64_t cell, struct det_res *res)
{
    const struct study *s = mc->s;
    memset(res, 0, sizeof(*res));
    int nw = s->det_windows;
    int hit[MAXW] = {0}, al[MAXW] = {0}, mw = 0, mask2 = 0;
    int cls2[NCLS] = {0};
    for (int run = 0; run < s->runs; run++) {
        mc_new_run(mc, cell * 1000003u + (uint64_t)run);
        struct scd_decision *d = NULL;
        if (scd_decision_new(p, &d) < 0)
            return -EINVAL;
        struct det_ctx c = {s->healthy, target, (long)p->baseline_windows * SEG_PER_W};
        struct scd_decision_result r;
        long seg = 0;
        int first = -1, firsta = -1, anymask = 0;
        for (unsigned w = 0; w < p->baseline_windows; w++, seg += SEG_PER_W)
            mc_window(mc, d, det_state, &c, seg, &r);
        /* a baseline window may be invalid (skipped): top up until ready */
        while (!scd_decision_baseline_ready(d)) {
            c.switch_seg += SEG_PER_W;
            mc_window(mc, d, det_state, &c, seg, &r);
            seg += SEG_PER_W;
        }
        for (int w = 0; w < nw; w++, seg += SEG_PER_W) {
            mc_window(mc, d, det_state, &c, seg, &r);
            if (r.cls == SCD_DECISION_SCOUR && first < 0)
                first = w;
            if (scour_raised(&r) && firsta < 0)
                firsta = w;
            if (w < 2 && (r.masking || r.cls == SCD_DECISION_SCOUR))
                anymask = 1;
            if (w == 1) {
                cls2[r.cls]++;
                mw += r.masking;
            }
        }
        for (int k = 0; k < nw; k++) {
            hit[k] += first >= 0 && first <= k;
            al[k] += firsta >= 0 && firsta <= k;
        }
        mask2 += anymask;
        scd_decision_free(d);
    }
    res->runs = s->runs;
    for (int k = 0; k < nw; k++) {
        res->p_within[k] = (double)hit[k] / s->runs;
        res->p_alert[k] = (double)al[k] / s->runs;
    }
    for (int c = 0; c < NCLS; c++)
        res->cls_w2[c] = (double)cls2[c] / s->runs;
    res->masking_w2 = (double)mw / s->runs;
    res->p_mask_within2 = (double)mask2 / s->runs;
    return 0;
}

static long cycle_level(const struct study *s, long seg, double phase);

/* Healthy runs, optionally under the daily temperature cycle. */
struct fa_ctx {
    const struct study *s;
    int cycle;
    double phase; /* rad */
};
static int fa_state(void *ctx, long seg)
{
    const struct fa_ctx *c = ctx;
    const struct study *s = c->s;
    if (!c->cycle)
        return s->healthy;
    return s->temp_idx[cycle_level(s, seg, c->phase)];
}

struct fa_res {
    long windows;       /* monitoring windows with a verdict */
    long scour_windows; /* of which classed scour */
    long scour_alerts;  /* scour alerts raised */
    long runs_with_fa;  /* runs with at least one scour verdict */
    long cls[NCLS];     /* class counts */
    long masking;       /* masking flag */
    long alerts_any;    /* alerts of any class raised */
};

static int run_fa(struct mc *mc, const struct scd_decision_params *p, int cycle, uint64_t cell,
                  struct fa_res *res)
{
    const struct study *s = mc->s;
    memset(res, 0, sizeof(*res));
    for (int run = 0; run < s->fa_runs; run++) {
        mc_new_run(mc, cell * 1000003u + (uint64_t)run);
        struct fa_ctx c = {s, cycle, 2 * M_PI * sim_rng_uniform(&mc->rng)};
        struct scd_decision *d = NULL;
        if (scd_decision_new(p, &d) < 0)
            return -EINVAL;
        struct scd_decision_result r;
        long seg = 0;
        int any = 0;
        while (!scd_decision_baseline_ready(d)) {
            mc_window(mc, d, fa_state, &c, seg, &r);
            seg += SEG_PER_W;
        }
        for (int w = 0; w < s->fa_windows; w++, seg += SEG_PER_W) {
            mc_window(mc, d, fa_state, &c, seg, &r);
            res->cls[r.cls]++;
            if (r.cls == SCD_DECISION_INVALID)
                continue;
            res->windows++;
            res->masking += r.masking;
            if (r.cls == SCD_DECISION_SCOUR)
                res->scour_windows++, any = 1;
            res->scour_alerts += scour_raised(&r);
            for (size_t i = 0; i < r.n_events; i++)
                res->alerts_any += r.events[i].type == SCD_DECISION_EV_RAISED;
        }
        res->runs_with_fa += any;
        scd_decision_free(d);
    }
    return 0;
}

/* ---- reports ------------------------------------------------------------------------------ */

static double per1000(long k, long n)
{
    return n ? 1000.0 * (double)k / (double)n : NAN;
}

struct summary {
    double p2_1m[NLEV];
    double fa_w[NLEV], fa_a[NLEV], tc_w[NLEV], tc_a[NLEV];
};

static int full_report(const struct study *s, const struct scd_decision_params *p, int est,
                       double p2_out[8][NLEV])
{
    struct mc mc;
    if (mc_init(&mc, s) < 0)
        return -ENOMEM;
    mc.est = est;
    printf("\n## estimator %s: detection (%d runs per cell; B %u, P %u, %s %g, min_rel f %g msr "
           "%g, N %u, M %u, min segments %u)\n",
           est_name[est], s->runs, p->baseline_windows, p->pool_windows,
           scd_decision_test_name(p->test), p->test == SCD_DECISION_TEST_TTEST ? p->alpha : p->k,
           p->min_rel_f, p->min_rel_msr, p->raise_windows, p->clear_windows, p->min_valid_segments);
    printf("%-6s %-6s %6s %6s %6s | %6s %6s | %6s %6s %6s %6s %6s %6s %6s | %6s\n", "depth",
           "noise", "P<=1", "P<=2", "P<=3", "A<=2", "A<=3", "normal", "warm", "cool", "refill",
           "indet", "scour", "inval", "mask2");
    for (int di = 0; di < s->ndepth; di++)
        for (int l = 0; l < NLEV; l++) {
            mc.lev = l;
            struct det_res r;
            run_detection(&mc, p, s->depth_idx[di], 10 + (uint64_t)(di * NLEV + l), &r);
            p2_out[di][l] = r.p_within[1];
            printf("%-6.1f %-6s %6.3f %6.3f %6.3f | %6.3f %6.3f | %6.3f %6.3f %6.3f %6.3f %6.3f "
                   "%6.3f %6.3f | %6.3f\n",
                   s->st[s->depth_idx[di]].scour_m, lev_name[l], r.p_within[0], r.p_within[1],
                   r.p_within[2], r.p_alert[1], r.p_alert[2], r.cls_w2[SCD_DECISION_NORMAL],
                   r.cls_w2[SCD_DECISION_WARMING], r.cls_w2[SCD_DECISION_COOLING],
                   r.cls_w2[SCD_DECISION_REFILLING], r.cls_w2[SCD_DECISION_INDETERMINATE],
                   r.cls_w2[SCD_DECISION_SCOUR], r.cls_w2[SCD_DECISION_INVALID], r.masking_w2);
        }
    long reuse_det = mc.reuse;
    printf("## estimator %s: masking case (scour during warming; deck and pier +dT, abutment "
           "columns +5/8 dT; baseline healthy at 10 degC)\n",
           est_name[est]);
    printf("%-6s %-6s %-6s %6s %6s %6s | %6s %6s %6s %6s %6s %6s | %8s\n", "depth", "dT", "noise",
           "P<=1", "P<=2", "P<=3", "normal", "warm", "cool", "refill", "indet", "scour",
           "mask|sc2");
    for (int mi = 0; mi < s->nmask; mi++)
        for (int l = 0; l < NLEV; l++) {
            mc.lev = l;
            struct det_res r;
            run_detection(&mc, p, s->mask_idx[mi], 50 + (uint64_t)(mi * NLEV + l), &r);
            const struct state *st = &s->st[s->mask_idx[mi]];
            printf("%-6.1f %-6.1f %-6s %6.3f %6.3f %6.3f | %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f | "
                   "%8.3f\n",
                   st->scour_m, st->dt_deck, lev_name[l], r.p_within[0], r.p_within[1],
                   r.p_within[2], r.cls_w2[SCD_DECISION_NORMAL], r.cls_w2[SCD_DECISION_WARMING],
                   r.cls_w2[SCD_DECISION_COOLING], r.cls_w2[SCD_DECISION_REFILLING],
                   r.cls_w2[SCD_DECISION_INDETERMINATE], r.cls_w2[SCD_DECISION_SCOUR],
                   r.p_mask_within2);
        }
    long reuse_mask = mc.reuse - reuse_det;
    printf("## estimator %s: healthy bridge (%d runs x %d monitoring windows), scour verdicts and "
           "alerts per 1000 windows\n",
           est_name[est], s->fa_runs, s->fa_windows);
    printf("%-8s %-6s %7s %8s %8s %7s | %6s %6s %6s %6s %6s %6s | %7s %8s\n", "temp", "noise",
           "windows", "scour/k", "alert/k", "runsFA", "normal", "warm", "cool", "refill", "indet",
           "scour", "mask/k", "alerts/k");
    for (int cyc = 0; cyc < 2; cyc++)
        for (int l = 0; l < NLEV; l++) {
            mc.lev = l;
            struct fa_res r;
            run_fa(&mc, p, cyc, 90 + (uint64_t)(cyc * NLEV + l), &r);
            double n = r.windows ? (double)r.windows : 1;
            printf("%-8s %-6s %7ld %8.3f %8.3f %7ld | %6.3f %6.3f %6.3f %6.3f %6.3f %6.4f | "
                   "%7.2f %8.2f\n",
                   cyc ? "cycle" : "const", lev_name[l], r.windows,
                   per1000(r.scour_windows, r.windows), per1000(r.scour_alerts, r.windows),
                   r.runs_with_fa, r.cls[SCD_DECISION_NORMAL] / n, r.cls[SCD_DECISION_WARMING] / n,
                   r.cls[SCD_DECISION_COOLING] / n, r.cls[SCD_DECISION_REFILLING] / n,
                   r.cls[SCD_DECISION_INDETERMINATE] / n, r.cls[SCD_DECISION_SCOUR] / n,
                   per1000(r.masking, r.windows), per1000(r.alerts_any, r.windows));
        }
    printf("segments drawn twice within a run: detection %ld, masking %ld, healthy %ld (0 = no run "
           "saw a segment twice)\n",
           reuse_det, reuse_mask, mc.reuse - reuse_det - reuse_mask);
    mc_fini(&mc);
    return 0;
}

/* Goal figures of one operating point (for the candidate grid). */
static int summarise(const struct study *s, const struct scd_decision_params *p, int est,
                     struct summary *ret)
{
    struct mc mc;
    if (mc_init(&mc, s) < 0)
        return -ENOMEM;
    mc.est = est;
    int d1 = -1;
    for (int i = 0; i < s->ndepth; i++)
        if (fabs(s->st[s->depth_idx[i]].scour_m - 1.0) < 1e-9)
            d1 = s->depth_idx[i];
    for (int l = 0; l < NLEV; l++) {
        mc.lev = l;
        struct det_res r;
        run_detection(&mc, p, d1, 200 + (uint64_t)l, &r);
        ret->p2_1m[l] = r.p_within[1];
        struct fa_res f;
        run_fa(&mc, p, 0, 300 + (uint64_t)l, &f);
        ret->fa_w[l] = per1000(f.scour_windows, f.windows);
        ret->fa_a[l] = per1000(f.scour_alerts, f.windows);
        run_fa(&mc, p, 1, 400 + (uint64_t)l, &f);
        ret->tc_w[l] = per1000(f.scour_windows, f.windows);
        ret->tc_a[l] = per1000(f.scour_alerts, f.windows);
    }
    mc_fini(&mc);
    return 0;
}

static void grid(const struct study *s)
{
    printf("\n## candidate operating points: P(scour verdict <= 2 windows) at 1.0 m; scour "
           "verdicts / alerts per 1000 healthy windows (const | cycle), per noise level\n");
    printf("%-3s %-9s %-5s %-2s %-2s %-5s %-2s | %-32s | %-32s | %-32s\n", "est", "test", "B", "P",
           "N", "mrel", "ok", "off: P2 fa_w fa_a tc_w tc_a", "SNR20", "SNR10");
    struct scd_decision_params base;
    scd_pipeline_decision_defaults(&base);
    static const struct {
        enum scd_decision_test test;
        double th;
        unsigned b, pp, n;
        double mrel;
    } cand[] = {
        {SCD_DECISION_TEST_TTEST, 0.01, 5, 2, 2, 0.015},
        {SCD_DECISION_TEST_TTEST, 0.01, 5, 2, 1, 0.015},
        {SCD_DECISION_TEST_TTEST, 0.001, 5, 2, 2, 0.015},
        {SCD_DECISION_TEST_TTEST, 0.01, 10, 2, 2, 0.015},
        {SCD_DECISION_TEST_TTEST, 0.01, 5, 3, 2, 0.015},
        {SCD_DECISION_TEST_TTEST, 0.01, 10, 3, 2, 0.015},
        {SCD_DECISION_TEST_TTEST, 0.01, 5, 2, 2, 0.02},
        {SCD_DECISION_TEST_KSIGMA, 2.576, 5, 2, 2, 0.015},
        {SCD_DECISION_TEST_KSIGMA, 3.29, 5, 2, 2, 0.015},
        {SCD_DECISION_TEST_KSIGMA, 3.29, 10, 3, 2, 0.015},
    };
    for (int e = 0; e < NEST; e++)
        for (size_t c = 0; c < sizeof(cand) / sizeof(cand[0]); c++) {
            struct scd_decision_params p = base;
            p.test = cand[c].test;
            if (p.test == SCD_DECISION_TEST_TTEST)
                p.alpha = cand[c].th;
            else
                p.k = cand[c].th;
            p.baseline_windows = cand[c].b;
            p.pool_windows = cand[c].pp;
            p.raise_windows = cand[c].n;
            p.min_rel_msr = cand[c].mrel;
            struct summary sm;
            if (summarise(s, &p, e, &sm) < 0)
                return;
            int ok = sm.p2_1m[1] >= 0.95 && sm.fa_a[1] <= 1.0 && sm.tc_w[1] <= 1.0;
            char th[16];
            snprintf(th, sizeof(th), "%s%g", p.test == SCD_DECISION_TEST_TTEST ? "a" : "k",
                     cand[c].th);
            printf("%-3s %-9s %-5u %-2u %-2u %-5g %-2s |", est_abbr[e], th, p.baseline_windows,
                   p.pool_windows, p.raise_windows, p.min_rel_msr, ok ? "Y" : "-");
            for (int l = 0; l < NLEV; l++)
                printf(" %5.3f %6.3f %6.3f %6.3f %6.3f |", sm.p2_1m[l], sm.fa_w[l], sm.fa_a[l],
                       sm.tc_w[l], sm.tc_a[l]);
            printf("\n");
        }
}

/* The figure: P2 against depth, one colour per estimator, one line style and marker per noise
 * level, Wilson 95 % intervals as error bars; texts through sa_text (the layout of
 * scour-analyze, daemon/analyze/scour-analyze-layout.c), so SCOUR_ANALYZE_TEXT_BOXES records
 * their boxes as for scour-analyze's plots. */
static void plot(const struct study *s, double p2[NEST][8][NLEV], int est_main, int est_alt)
{
    static const int est_rgb[NEST][3] = {{200, 30, 30}, {30, 90, 200}, {30, 150, 60}};
    static const int lev_sty[NLEV] = {1, 2, 3}, lev_sym[NLEV] = {17, 4, 7};
    static const char *const lev_text[NLEV] = {"no noise", "SNR 20", "SNR 10"};
    plsdev("pngcairo");
    plsfnam(s->plot);
    plsetopt("geometry", "900x600");
    plscolbg(255, 255, 255);
    plscol0(15, 0, 0, 0); /* axes, labels: black on the white background */
    plscol0(14, 190, 190, 190);
    for (int e = 0; e < NEST; e++)
        plscol0(1 + e, est_rgb[e][0], est_rgb[e][1], est_rgb[e][2]);
    plinit();
    pladv(0);
    sa_layout_begin();
    plcol0(15);
    plvpor(0.11, 0.97, 0.11, 0.89);
    plwind(0.0, 3.2, 0.0, 1.05);
    sa_frame("detection");
    plcol0(14);
    plbox("g", 0, 0, "g", 0, 0);
    plcol0(15);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    char title[160];
    snprintf(title, sizeof(title), "Scour detection within 2 windows (%d runs per point)", s->runs);
    sa_text(0.54, 0.95, 0.5, title, "title");
    sa_text(0.54, 0.035, 0.5, "pier scour depth (m)", "axis");
    sa_text_vert(0.03, 0.5, "P(correct scour verdict within 2 windows)", "axis");
    int ne = est_alt == est_main ? 1 : 2, est[2] = {est_main, est_alt};
    for (int k = 0; k < ne; k++) {
        int e = est[k];
        for (int l = 0; l < NLEV; l++) {
            PLFLT x[8], y[8], lo[8], hi[8];
            double dx = 0.025 * ((double)(k * NLEV + l) - 0.5 * (ne * NLEV - 1)); /* apart */
            for (int d = 0; d < s->ndepth; d++) {
                x[d] = s->st[s->depth_idx[d]].scour_m + dx;
                y[d] = p2[e][d][l];
                wilson(y[d], s->runs, &lo[d], &hi[d]);
            }
            plcol0(1 + e);
            pllsty(lev_sty[l]);
            plwidth(1.5);
            plline(s->ndepth, x, y);
            pllsty(1);
            plwidth(1.0);
            plerry(s->ndepth, x, lo, hi);
            plpoin(s->ndepth, x, y, lev_sym[l]);
        }
    }
    pllsty(3);
    plcol0(15);
    PLFLT gx[2] = {0, 3.2}, gy[2] = {0.95, 0.95};
    plline(2, gx, gy);
    pllsty(1);
    plschr(0, 0.8);
    double px, py;
    sa_world_to_page(3.15, 0.92, &px, &py);
    sa_text(px, py, 1.0, "goal 0.95 (1.0 m, SNR 20)", "goal");
    /* the legend, lower right inside the frame (where the curves are at 1), a line sample with
     * the marker per row, and what the bars are */
    sa_world_to_page(2.0, 0.62, &px, &py);
    double h = 1.3 * sa_text_h();
    for (int k = 0; k < ne; k++)
        for (int l = 0; l < NLEV; l++) {
            double ly = py - h * (double)(k * NLEV + l);
            plvpor(0, 1, 0, 1);
            plwind(0, 1, 0, 1);
            plcol0(1 + est[k]);
            pllsty(lev_sty[l]);
            plwidth(1.5);
            pljoin(px, ly, px + 0.05, ly);
            pllsty(1);
            plwidth(1.0);
            PLFLT mx = px + 0.025, my = ly;
            plpoin(1, &mx, &my, lev_sym[l]);
            char lab[64];
            snprintf(lab, sizeof(lab), "%s, %s", est_name[est[k]], lev_text[l]);
            sa_text(px + 0.06, ly, 0.0, lab, "legend");
        }
    plcol0(15);
    sa_text(px, py - h * (double)(ne * NLEV), 0.0, "bars: Wilson 95 % intervals", "legend");
    plschr(0, 1.0);
    sa_layout_end();
    plend();
}

/* ---- set-up ------------------------------------------------------------------------------- */

/* Temperature level of a segment of a healthy run under the daily cycle (deck and pier
 * 10 + 8 sin(2 pi t / 1 day + phase) degC, abutment columns 5/8 of the swing, piles 10 degC). */
static long cycle_level(const struct study *s, long seg, double phase)
{
    double t = ((double)seg + 0.5) * 100.0;
    double off = 8.0 * sin(2 * M_PI * t / DAY_S + phase);
    long lv = lround(off / s->temp_step) + s->temp_level0;
    return lv < 0 ? 0 : lv >= s->ntemp ? s->ntemp - 1 : lv;
}

/* Segments a healthy cycle run of the longest baseline (B <= 10) can need from each temperature
 * level, maximised over the start phase (1/1440 day grid): pools of that size (+10 %) mean that
 * no run ever draws a segment twice. */
static void cycle_demand(const struct study *s, int *ret_max)
{
    long len = (10L + s->fa_windows) * SEG_PER_W;
    for (int i = 0; i < s->ntemp; i++)
        ret_max[i] = 0;
    for (int k = 0; k < 1440; k++) {
        int cnt[40] = {0};
        double ph = 2 * M_PI * k / 1440.0;
        for (long g = 0; g < len; g++)
            cnt[cycle_level(s, g, ph)]++;
        for (int i = 0; i < s->ntemp; i++)
            if (cnt[i] > ret_max[i])
                ret_max[i] = cnt[i];
    }
}

static void setup_states(struct study *s)
{
    int q = s->quick;
    s->healthy = add_state(s, ST_DEPTH, 0.0, 0.0, q ? 400 : 3000);
    static const double dfull[] = {0.5, 1.0, 1.5, 2.0, 3.0}, dquick[] = {0.5, 1.0, 2.0};
    const double *dd = q ? dquick : dfull;
    int nd = q ? 3 : 5;
    s->ndepth = 0;
    for (int i = 0; i < nd; i++) /* 1.0 m, the goal's depth, gets the larger pool */
        s->depth_idx[s->ndepth++] = add_state(s, ST_DEPTH, dd[i], 0.0,
                                              q                          ? 120
                                              : fabs(dd[i] - 1.0) < 1e-9 ? 2000
                                                                         : 1000);
    /* temperature levels -8 .. +8 degC (deck, pier) in temp_step steps; 0 = the healthy pool */
    s->temp_step = q ? 4.0 : 0.5;
    int nl = (int)lround(8.0 / s->temp_step);
    s->ntemp = 2 * nl + 1;
    s->temp_level0 = nl;
    int demand[40];
    cycle_demand(s, demand);
    for (int i = -nl; i <= nl; i++) {
        if (i == 0) {
            s->temp_idx[nl] = s->healthy;
            continue;
        }
        int n = demand[i + nl] + demand[i + nl] / 10 + 5;
        s->temp_idx[i + nl] = add_state(s, ST_TEMP, 0.0, i * s->temp_step, n);
    }
    if (!s->pool_cap && demand[nl] > s->st[s->healthy].nseg)
        s->st[s->healthy].nseg = demand[nl]; /* never: the healthy pool is larger */
    static const double mfull[][2] = {{1.0, 4.0}, {1.0, 8.0}, {2.0, 8.0}},
                        mquick[][2] = {{1.0, 8.0}};
    int nm = q ? 1 : 3;
    s->nmask = 0;
    for (int i = 0; i < nm; i++) {
        const double *m = q ? mquick[i] : mfull[i];
        s->mask_idx[s->nmask++] = add_state(s, ST_MASK, m[0], m[1], q ? 60 : 400);
    }
}

static int usage(void)
{
    fprintf(stderr, "usage: bench_all_detection [--check|--quick|--full] [--jobs N] [--plot FILE] "
                    "[--estimator svd|cross|crossref] [--seed N] [--runs N] [--grid] [--modes N] "
                    "[--pool-cap N] [--progress|--quiet]\n");
    return 2;
}

struct args {
    int check_only, est_main, progress;
};

/* An integer option in [min, max] (drivers/drv_text.h), or a usage message. */
static int int_arg(const char *opt, const char *a, long long min, long long max, int *ret)
{
    long long v;
    if (drv_text_int(a, min, max, &v) < 0) {
        fprintf(stderr, "bench_all_detection: %s '%s': an integer %lld .. %lld\n", opt, a, min,
                max);
        return -EINVAL;
    }
    *ret = (int)v;
    return 0;
}

static int estimator_arg(const char *n)
{
    for (int e = 0; e < NEST; e++)
        if (!strcmp(n, est_name[e]))
            return e;
    return -1;
}

/* 0, or the exit status of a usage error. */
static int parse_args(int argc, char **argv, struct study *s, struct args *a)
{
    enum {
        A_CHECK = 1,
        A_QUICK,
        A_FULL,
        A_MODES,
        A_EST,
        A_GRID,
        A_JOBS,
        A_PLOT,
        A_SEED,
        A_RUNS,
        A_CAP,
        A_PROGRESS,
        A_QUIET
    };
    static const struct option lo[] = {
        {"check", no_argument, NULL, A_CHECK},         {"quick", no_argument, NULL, A_QUICK},
        {"full", no_argument, NULL, A_FULL},           {"modes", required_argument, NULL, A_MODES},
        {"estimator", required_argument, NULL, A_EST}, {"grid", no_argument, NULL, A_GRID},
        {"jobs", required_argument, NULL, A_JOBS},     {"plot", required_argument, NULL, A_PLOT},
        {"seed", required_argument, NULL, A_SEED},     {"runs", required_argument, NULL, A_RUNS},
        {"pool-cap", required_argument, NULL, A_CAP},  {"progress", no_argument, NULL, A_PROGRESS},
        {"quiet", no_argument, NULL, A_QUIET},         {NULL, 0, NULL, 0},
    };
    *a = (struct args){.check_only = 1, .est_main = -1};
    s->jobs = 2;
    s->seed = 2026;
    optind = 1;
    opterr = 0;
    int c, rc = 0;
    while (rc == 0 && (c = getopt_long(argc, argv, "", lo, NULL)) != -1) {
        switch (c) {
        case A_CHECK:
            a->check_only = 1;
            break;
        case A_QUICK:
        case A_FULL:
            *(c == A_QUICK ? &s->quick : &s->full) = 1;
            a->check_only = 0;
            break;
        case A_MODES:
            rc = int_arg("--modes", optarg, 1, 32, &NMODES);
            break;
        case A_EST:
            a->est_main = estimator_arg(optarg);
            rc = a->est_main < 0 ? -EINVAL : 0;
            break;
        case A_GRID:
            s->grid = 1;
            break;
        case A_JOBS:
            rc = int_arg("--jobs", optarg, 1, 8, &s->jobs);
            break;
        case A_PLOT:
            s->plot = optarg;
            break;
        case A_SEED:
            rc = drv_text_u64(optarg, UINT64_MAX, &s->seed);
            break;
        case A_RUNS:
            rc = int_arg("--runs", optarg, 1, 1000000, &s->runs);
            break;
        case A_CAP:
            rc = int_arg("--pool-cap", optarg, 1, 1000000, &s->pool_cap);
            break;
        case A_PROGRESS:
        case A_QUIET:
            a->progress = c == A_PROGRESS ? 1 : -1;
            break;
        default:
            rc = -EINVAL;
        }
    }
    return rc < 0 || optind < argc ? usage() : 0;
}

/* Segment statistics per state and the independence check. */
static void print_pools(const struct study *s)
{
    /* pool statistics */
    printf("\n## segment statistics per state (valid fraction, f mean and COV, MSR mean and COV "
           "per estimator; change vs healthy)\n");
    printf("%-5s %-6s %-6s %5s %8s %6s %7s | %-23s | %-23s | %-23s\n", "scour", "dT", "noise",
           "valid", "f_hz", "cov%", "df%", "svd: msr cov% dmsr%", "cross", "crossref");
    for (int i = 0; i < s->nstates; i++) {
        if (s->st[i].kind == ST_TEMP && fabs(fmod(s->st[i].dt_deck, 4.0)) > 1e-9)
            continue; /* print every 4 degC */
        for (int l = 0; l < NLEV; l++) {
            struct mstats f = pool_stats(s, i, l, -1), f0 = pool_stats(s, s->healthy, l, -1);
            printf("%-5.1f %-6.1f %-6s %5.3f %8.5f %6.3f %7.3f |", s->st[i].scour_m,
                   s->st[i].dt_deck, lev_name[l], (double)f.n / s->st[i].nseg, f.mean, 100 * f.cov,
                   100 * (f.mean / f0.mean - 1));
            for (int e = 0; e < NEST; e++) {
                struct mstats m = pool_stats(s, i, l, e), m0 = pool_stats(s, s->healthy, l, e);
                printf(" %7.5f %6.3f %7.3f |", m.mean, 100 * m.cov, 100 * (m.mean / m0.mean - 1));
            }
            printf("\n");
        }
    }
    printf("\n## independence: lag-1 correlation of consecutive 100 s segments of one record "
           "(healthy pool; +-%.3f is 2 standard errors)\n",
           2 / sqrt((double)s->st[s->healthy].nseg));
    for (int l = 0; l < NLEV; l++) {
        int pairs = 0;
        double rf = lag1(s, s->healthy, l, -1, &pairs);
        printf("noise %-6s pairs %d: f %+.3f", lev_name[l], pairs, rf);
        for (int e = 0; e < NEST; e++)
            printf("  msr_%s %+.3f", est_name[e], lag1(s, s->healthy, l, e, &pairs));
        printf("\n");
    }
}

/* The shipped operating point per estimator, the plot, the goal line. */
static void report(const struct study *s, int est_main, double t0)
{
    /* the operating point: the shipped defaults (decision + config's estimator) */
    struct scd_config cfg;
    scd_config_defaults(&cfg);
    struct scd_decision_params p;
    scd_pipeline_decision_params(&cfg, &p);
    struct dsp_segment_params dp;
    scd_pipeline_dsp_params(&cfg, &dp);
    int est_def = dp.estimator == DSP_MSR_CROSS ? 1 : dp.estimator == DSP_MSR_CROSSREF ? 2 : 0;
    if (est_main >= 0)
        est_def = est_main; /* --estimator: the plot's solid curves and the goal line */
    static double p2[NEST][8][NLEV];
    double t2 = now_s();
    for (int e = 0; e < NEST; e++)
        full_report(s, &p, e, p2[e]);
    printf("\nestimator of the plot's solid curves and the goal line: %s (%s)\n", est_name[est_def],
           est_main >= 0 ? "--estimator" : "the shipped default");
    if (s->grid)
        grid(s);
    printf("monte carlo: %.1f s\n", now_s() - t2);
    if (s->plot) {
        int alt = est_def == 0 ? 2 : 0;
        plot(s, p2, est_def, alt);
        printf("plot: %s\n", s->plot);
    }
    /* goal figures at SNR 20 for the shipped defaults */
    int d1 = -1;
    for (int i = 0; i < s->ndepth; i++)
        if (fabs(s->st[s->depth_idx[i]].scour_m - 1.0) < 1e-9)
            d1 = i;
    printf("goal (SNR 20, estimator %s): P(scour verdict <= 2 windows, 1.0 m) = %.3f (goal >= "
           "0.95)\n",
           est_name[est_def], d1 >= 0 ? p2[est_def][d1][1] : NAN);
    printf("total: %.1f s\n", now_s() - t0);
}

int main(int argc, char **argv)
{
    static struct study s;
    struct args a;
    int st = parse_args(argc, argv, &s, &a);
    if (st)
        return st;
    int check_only = a.check_only, progress = a.progress;
    show_progress = progress > 0 || (progress == 0 && isatty(STDERR_FILENO));
    double t0 = now_s();
    int ok_trunc = 0;
    if (check_truncation(&ok_trunc) < 0) {
        fprintf(stderr, "bench_all_detection: model check failed\n");
        return 1;
    }
    printf("model check: %.1f s\n", now_s() - t0);
    if (check_only)
        return ok_trunc ? 0 : 1;

    if (!s.runs)
        s.runs = s.quick ? 100 : 200;
    s.fa_runs = s.quick ? 50 : 100;
    s.fa_windows = s.quick ? 25 : 100;
    s.det_windows = 4;
    s.chunk = 50;
    if (rms_reference(s.rms_ref) < 0)
        return 1;
    printf("RMS_ref (healthy, full model, 300 s): S1 %.3e S2 %.3e S3 %.3e m/s^2; noise std at SNR "
           "20: %.3e %.3e %.3e\n",
           s.rms_ref[0], s.rms_ref[1], s.rms_ref[2], s.rms_ref[0] / 20, s.rms_ref[1] / 20,
           s.rms_ref[2] / 20);
    setup_states(&s);
    s.sh = mmap(NULL, sizeof(struct shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1,
                0);
    s.e = mmap(NULL, sizeof(struct est) * NLEV * s.nseg_total, PROT_READ | PROT_WRITE,
               MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (s.sh == MAP_FAILED || s.e == MAP_FAILED)
        return 1;
    double t1 = now_s();
    int nj = build_pools(&s);
    if (nj < 0) {
        fprintf(stderr, "bench_all_detection: pool generation failed\n");
        return 1;
    }
    double cpu = pools_cpu_s(&s);
    printf("pools: %d states, %zu segments (%.0f s of response each analysed at 3 noise levels) "
           "in %d records, %.1f s wall, %.1f s cpu over %d processes\n",
           s.nstates, s.nseg_total, 100.0 * (double)s.nseg_total, nj, now_s() - t1, cpu, s.jobs);

    print_pools(&s);
    report(&s, a.est_main, t0);
    return ok_trunc ? 0 : 1;
}
