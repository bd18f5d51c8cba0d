/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* bench_all_fit: the model-updating study of issue 16 ("your bridge, not the paper's").
 *
 * For each case (seeded): a synthetic "real" bridge, 22 m spans, its soil stiffness (soil_k)
 * and deck stiffness (deck EI) drawn uniformly within +-30 % of the paper's. Commissioning is
 * simulated as `bridge-sim run` does it (sim_run_exec, modal superposition with the equivalent
 * modal load, SNR 20 sensor noise calibrated on a clean reference record of the same bridge,
 * the CAN quantiser) and analysed by the daemon's pipeline (scd_pipeline_samples with the
 * default configuration, baseline_windows = every window of the commissioning period): the
 * baseline windows give f1 and MSR with their standard errors (mean of window means, sd /
 * sqrt(windows)), as `bridge-sim fit --history` reads them. The FDD's estimator bias against
 * the eigen values (f and MSR of a finite record, spectral leakage and noise) is removed by
 * the same pipeline run on the nominal file's model ("simulate your nominal bridge first"):
 * ratios measured / eigen, their sampling error added to the standard errors.
 * The nominal 22 m file declares soil_k and deck_ei in [fit] with bounds 0.5x .. 2x; sim_fit
 * fits them. Figures:
 *   - parameter recovery: |ln(fitted / true)| <= 1.96 reported sd (a 95 % interval), per
 *     parameter and both at once, and at 1 sd;
 *   - depth: for scour 1, 2, 3 m on the truth bridge, the measured relative MSR change is the
 *     truth's eigen change plus the measurement error of a pooled current window against the
 *     baseline (sd = window scatter * sqrt(1/P + 1/B), P = pool_windows), and the depth
 *     interval is where the fitted curve (sim_calib) lies within 1.96 sqrt(sd_model^2 +
 *     sd_meas^2) of it: coverage of the true depth, half-width at 2 m;
 *   - the comparison row: the same measurement on the unfitted paper curve (25 m, the paper's
 *     parameters) with the measurement interval only (that curve claims no model error).
 *
 * Usage: bench_all_fit [--cases N] [--hours H] [--seed S] [--quiet]
 * Defaults: 6 cases of 6 h (25 s here); the size (893 s here; figures in sim/README.md) is
 * --cases 50 --hours 24.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "daemon/lib/scd_config.h"
#include "daemon/lib/scd_depth.h"
#include "daemon/lib/scd_pipeline.h"
#include "drivers/drv_proto.h"
#include "drivers/drv_text.h"
#include "sim/sim_bridge.h"
#include "sim/sim_calib.h"
#include "sim/sim_dyn.h"
#include "sim/sim_fit.h"
#include "sim/sim_model.h"
#include "sim/sim_noise.h"
#include "sim/sim_run.h"

#define SPAN_M        22.0
#define WARMUP_S      100.0
#define REF_S         300.0
#define NMODES        8
#define Z95           1.959963984540054
#define NDEPTH        11 /* curve 0 .. 5 m */
#define SCOUR_WINDOWS 3  /* windows simulated per scour depth (2 pooled: the last two pure) */
#define MAXWIN        2000

static const double test_depths[3] = {1.0, 2.0, 3.0};

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* splitmix64: the case's random numbers */
static uint64_t sm_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static double sm_uniform(uint64_t *s)
{
    return (sm_next(s) >> 11) * 0x1.0p-53;
}

static double sm_normal(uint64_t *s)
{
    double u1 = sm_uniform(s), u2 = sm_uniform(s);
    if (u1 < 1e-300)
        u1 = 1e-300;
    return sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
}

/* ---- commissioning: simulate, add noise, quantise, the daemon's pipeline ------------------ */

/* What the pipeline reported: the baseline windows' means (commissioning), and the latest
 * complete window's decision (the scour phase). */
struct windows {
    size_t n;
    double f[MAXWIN], msr[MAXWIN];
    int have_last;
    struct scd_decision_result last;
};

static void on_window(void *ctx, const struct scd_pipeline_window *w)
{
    struct windows *ws = ctx;
    if (!w->complete)
        return;
    ws->last = w->dec;
    ws->have_last = 1;
    if (w->dec.cls == SCD_DECISION_BASELINE && ws->n < MAXWIN && isfinite(w->dec.f.mean) &&
        isfinite(w->dec.msr.mean)) {
        ws->f[ws->n] = w->dec.f.mean;
        ws->msr[ws->n++] = w->dec.msr.mean;
    }
}

struct feed {
    struct scd_pipeline *pl;
    struct sim_noise *noise;
    uint64_t index;
    double *buf; /* [chunk x 3] */
};

static int feed_sink(void *ctx, const double *acc, long n, int warm)
{
    struct feed *fd = ctx;
    if (warm)
        return 0;
    for (long i = 0; i < n; i++) {
        double x[3] = {acc[3 * i], acc[3 * i + 1], acc[3 * i + 2]};
        sim_noise_apply(fd->noise, x);
        int32_t raw[3];
        sim_quantize(x, 3, DRV_PROTO_SCALE_DEFAULT, raw, fd->buf + 3 * i);
    }
    scd_pipeline_samples(fd->pl, fd->index, fd->buf, (size_t)n);
    fd->index += (uint64_t)n;
    return 0;
}

struct keep {
    double *x;
    long n, cap;
};

static int keep_sink(void *ctx, const double *acc, long n, int warm)
{
    struct keep *k = ctx;
    if (warm)
        return 0;
    for (long i = 0; i < n && k->n < k->cap; i++, k->n++)
        memcpy(k->x + 3 * k->n, acc + 3 * i, 3 * sizeof(double));
    return 0;
}

static int new_dyn(struct sim_model *m, uint64_t seed, struct sim_dyn **ret)
{
    struct sim_dyn_params dp;
    sim_dyn_params_default(&dp);
    dp.method = SIM_METHOD_MODAL;
    dp.nmodes = NMODES;
    dp.modal_equivalent = 1;
    dp.seed = seed;
    return sim_dyn_new(m, &dp, ret);
}

/* A monitored bridge: its model, its sensors' noise and the daemon's pipeline, fed in order. */
struct site {
    struct sim_model *m;
    struct scd_config cfg;
    struct feed fd;
    struct windows ws;
    uint64_t seed;
};

static struct site *site_free(struct site *st)
{
    if (!st)
        return NULL;
    scd_pipeline_free(st->fd.pl);
    sim_noise_free(st->fd.noise);
    free(st->fd.buf);
    sim_model_free(st->m);
    free(st);
    return NULL;
}

/* Simulates duration_s of ambient response at scour d into the pipeline (the sample index
 * continues; a new seed per call, a warm-up that is not fed). */
static int site_run(struct site *st, double scour_m, double duration_s)
{
    struct sim_state s;
    sim_state_default(&s);
    s.scour_m = scour_m;
    int r = sim_model_set_state(st->m, &s);
    struct sim_dyn *d = NULL;
    if (r == 0)
        r = new_dyn(st->m, st->seed++, &d);
    struct sim_run_params rp;
    sim_run_params_default(&rp);
    rp.start = s;
    rp.warmup_s = WARMUP_S;
    rp.duration_s = duration_s;
    if (r == 0)
        r = sim_run_exec(d, &rp, feed_sink, &st->fd, NULL);
    sim_dyn_free(d);
    return r;
}

/* Commissioning of the bridge p: hours of ambient response at SNR 20 through the pipeline,
 * every window a baseline window. */
static int site_new(const struct sim_model_params *p, double hours, uint64_t seed,
                    struct site **ret)
{
    struct site *st = calloc(1, sizeof(*st));
    if (!st)
        return -ENOMEM;
    st->seed = seed;
    struct sim_dyn *d = NULL;
    struct keep k = {0};
    int r = sim_model_new(p, &st->m);
    /* the noise's clean RMS: a reference record of the same bridge (own seed) */
    if (r == 0)
        r = new_dyn(st->m, seed ^ 0x5eedULL, &d);
    struct sim_run_params rp;
    sim_run_params_default(&rp);
    rp.warmup_s = WARMUP_S;
    rp.duration_s = REF_S;
    k.cap = (long)(REF_S * 100);
    k.x = calloc((size_t)k.cap * 3, sizeof(double));
    if (r == 0 && !k.x)
        r = -ENOMEM;
    if (r == 0)
        r = sim_run_exec(d, &rp, keep_sink, &k, NULL);
    double rms[3];
    if (r == 0)
        r = sim_noise_measure(k.x, k.n, 3, rms);
    if (r == 0)
        r = sim_noise_new(3, 20.0, seed ^ 0x401eULL, &st->fd.noise);
    if (r == 0)
        r = sim_noise_set_rms(st->fd.noise, rms);
    sim_dyn_free(d);
    free(k.x);
    scd_config_defaults(&st->cfg);
    double win_s = st->cfg.analysis.segment_s * st->cfg.analysis.segments_per_window;
    st->cfg.decision.baseline_windows = (unsigned)floor(hours * 3600 / win_s);
    char err[256];
    if (r == 0)
        r = scd_pipeline_new(&st->cfg, on_window, &st->ws, &st->fd.pl, err, sizeof(err));
    st->fd.buf = calloc((size_t)SIM_RUN_CHUNK_DEFAULT * 3, sizeof(double));
    if (r == 0 && !st->fd.buf)
        r = -ENOMEM;
    if (r == 0)
        r = site_run(st, 0.0, st->cfg.decision.baseline_windows * win_s);
    if (r < 0) {
        site_free(st);
        return r;
    }
    *ret = st;
    return 0;
}

static void mean_sd(const double *x, size_t n, double *ret_mean, double *ret_sd)
{
    double s = 0, s2 = 0;
    for (size_t i = 0; i < n; i++)
        s += x[i];
    double m = s / n;
    for (size_t i = 0; i < n; i++)
        s2 += (x[i] - m) * (x[i] - m);
    *ret_mean = m;
    *ret_sd = n > 1 ? sqrt(s2 / (n - 1)) : NAN;
}

/* ---- depth from a curve ------------------------------------------------------------------ */

/* Depth at which the piecewise-linear r(d) (decreasing) equals r; clamped to the curve. */
static double depth_of(const double *d, const double *rc, int n, double r)
{
    if (r >= rc[0])
        return d[0];
    for (int i = 1; i < n; i++)
        if (r >= rc[i])
            return d[i - 1] + (d[i] - d[i - 1]) * (rc[i - 1] - r) / (rc[i - 1] - rc[i]);
    return d[n - 1];
}

/* Relative MSR change curve r(d) at depths[NDEPTH] of p. */
static int curve_r(const struct sim_model_params *p, const double *depths, double *ret_r)
{
    double msr[NDEPTH], f[NDEPTH];
    struct sim_temps t;
    sim_temps_t0(&t);
    int r = sim_calib_curve(p, &t, depths, NDEPTH, msr, f);
    for (int i = 0; r == 0 && i < NDEPTH; i++)
        ret_r[i] = msr[i] / msr[0] - 1;
    return r;
}

static void nominal_bridge(struct sim_bridge *b)
{
    sim_bridge_default(b);
    b->p.span_m = SPAN_M;
    b->nfit = 2;
    double k = b->p.soil_k, ei = b->p.member[SIM_MEMBER_DECK].ei;
    b->fit[0] = (struct sim_bridge_fitparam){SIM_BRIDGE_SOIL_K, 0.5 * k, 2 * k};
    b->fit[1] =
        (struct sim_bridge_fitparam){SIM_BRIDGE_MEMBER_EI + SIM_MEMBER_DECK, 0.5 * ei, 2 * ei};
}

int main(int argc, char **argv)
{
    int ncases = 6, quiet = 0;
    double hours = 6;
    uint64_t seed0 = 1;
    for (int i = 1; i < argc; i++) {
        long long v;
        double h;
        if (!strcmp(argv[i], "--cases") && i + 1 < argc &&
            drv_text_int(argv[++i], 1, 10000, &v) == 0)
            ncases = (int)v;
        else if (!strcmp(argv[i], "--hours") && i + 1 < argc &&
                 drv_text_double(argv[++i], &h) == 0 && h >= 1 && h <= 240)
            hours = h;
        else if (!strcmp(argv[i], "--seed") && i + 1 < argc &&
                 drv_text_int(argv[++i], 0, 1LL << 62, &v) == 0)
            seed0 = (uint64_t)v;
        else if (!strcmp(argv[i], "--quiet"))
            quiet = 1;
        else {
            fprintf(stderr, "usage: bench_all_fit [--cases N] [--hours H (1..240)] [--seed S] "
                            "[--quiet]\n");
            return 64;
        }
    }
    double t0 = now_s();
    struct scd_config cfg;
    scd_config_defaults(&cfg);
    unsigned pool = cfg.decision.current_windows;
    double depths[NDEPTH];
    for (int i = 0; i < NDEPTH; i++)
        depths[i] = 0.5 * i;
    struct sim_temps tt;
    sim_temps_t0(&tt);

    /* the estimator bias, from the nominal bridge's own simulation (a long record) */
    struct sim_bridge nom;
    nominal_bridge(&nom);
    struct sim_state s0;
    sim_state_default(&s0);
    double vnom[SIM_FIT_NKINDS];
    struct site *site = NULL;
    if (sim_fit_model_values(&nom.p, &s0, vnom) < 0 ||
        site_new(&nom.p, 2 * hours, seed0 * 1000003, &site) < 0 || site->ws.n < 3) {
        fprintf(stderr, "bench_all_fit: the nominal bridge's bias run failed\n");
        return 1;
    }
    struct windows *wsp = &site->ws;
    double bf, bf_sd, bm, bm_sd;
    mean_sd(wsp->f, wsp->n, &bf, &bf_sd);
    mean_sd(wsp->msr, wsp->n, &bm, &bm_sd);
    double bias_f = bf / vnom[SIM_FIT_F1], bias_m = bm / vnom[SIM_FIT_MSR];
    double bias_f_se = bf_sd / sqrt(wsp->n) / vnom[SIM_FIT_F1],
           bias_m_se = bm_sd / sqrt(wsp->n) / vnom[SIM_FIT_MSR];
    printf("bench_all_fit: %d cases, %.3g h of commissioning each (%u windows of %g s), SNR 20, "
           "span %g m, soil_k and deck EI x U(0.7, 1.3)\n",
           ncases, hours, (unsigned)floor(hours * 3600 / 1000), 1000.0, SPAN_M);
    printf("estimator bias on the nominal bridge (%zu windows): f x %.5f (+- %.5f), MSR x %.5f "
           "(+- %.5f)\n",
           wsp->n, bias_f, bias_f_se, bias_m, bias_m_se);

    struct sim_model_params paper;
    sim_model_params_default(&paper);
    double r_paper[NDEPTH], paper_msr[NDEPTH], paper_f[NDEPTH];
    if (curve_r(&paper, depths, r_paper) < 0 ||
        sim_calib_curve(&paper, &tt, depths, NDEPTH, paper_msr, paper_f) < 0)
        return 1;
    /* simulated scour records through the daemon's decision engine with the fitted curve */
    int sim_n = 0, sim_cov[3] = {0}, sim_nodepth[3] = {0}, sim_cov_paper[3] = {0};
    double sim_hw2_sum = 0, sim_hw2_max = 0, sim_err_paper_max[3] = {0};

    int ok_k = 0, ok_ei = 0, ok_both = 0, ok1_k = 0, ok1_ei = 0, nfit_ok = 0, nident = 0;
    int cov_fit[3] = {0}, cov_paper[3] = {0}, ntests = 0;
    double hw2_fit_sum = 0, hw2_fit_max = 0, hw2_paper_sum = 0, err_paper_max[3] = {0};
    double se_k_sum = 0, se_ei_sum = 0;
    for (int c = 0; c < ncases; c++) {
        uint64_t rs = seed0 * 7919 + (uint64_t)c;
        double fk = 0.7 + 0.6 * sm_uniform(&rs), fe = 0.7 + 0.6 * sm_uniform(&rs);
        struct sim_model_params truth = nom.p;
        truth.soil_k *= fk;
        truth.member[SIM_MEMBER_DECK].ei *= fe;
        site = site_free(site);
        if (site_new(&truth, hours, rs, &site) < 0 || site->ws.n < 3) {
            printf("case %d: commissioning failed\n", c);
            continue;
        }
        wsp = &site->ws;
        double mf, sf, mm, smsr;
        mean_sd(wsp->f, wsp->n, &mf, &sf);
        mean_sd(wsp->msr, wsp->n, &mm, &smsr);
        struct sim_fit_obs obs[2];
        double f_c = mf / bias_f, m_c = mm / bias_m;
        obs[0] = (struct sim_fit_obs){SIM_FIT_F1, f_c,
                                      hypot(sf / sqrt(wsp->n) / bias_f, f_c * bias_f_se / bias_f)};
        obs[1] = (struct sim_fit_obs){
            SIM_FIT_MSR, m_c, hypot(smsr / sqrt(wsp->n) / bias_m, m_c * bias_m_se / bias_m)};
        struct sim_bridge fitted;
        struct sim_fit_report rep;
        int r = sim_fit_run(&nom, &s0, obs, 2, &fitted, &rep);
        if (r < 0) {
            printf("case %d: soil x%.3f deck EI x%.3f: fit failed (%s)\n", c, fk, fe, strerror(-r));
            continue;
        }
        nfit_ok++;
        nident += rep.identified[0] && rep.identified[1];
        double ek = log(fitted.p.soil_k / truth.soil_k),
               ee = log(fitted.p.member[SIM_MEMBER_DECK].ei / truth.member[SIM_MEMBER_DECK].ei);
        int in_k = fabs(ek) <= Z95 * rep.rel_se[0], in_e = fabs(ee) <= Z95 * rep.rel_se[1];
        ok_k += in_k;
        ok_ei += in_e;
        ok_both += in_k && in_e;
        ok1_k += fabs(ek) <= rep.rel_se[0];
        ok1_ei += fabs(ee) <= rep.rel_se[1];
        se_k_sum += rep.rel_se[0];
        se_ei_sum += rep.rel_se[1];
        /* depth */
        struct sim_calib_band band[NDEPTH];
        double r_true[NDEPTH], r_fit[NDEPTH], lo[NDEPTH], hi[NDEPTH];
        if (sim_calib_band(&fitted, &tt, depths, NDEPTH, band) < 0 ||
            curve_r(&truth, depths, r_true) < 0)
            continue;
        /* the measurement: window scatter of the MSR, relative, pooled P against B windows */
        double sd_meas = smsr / mm * sqrt(1.0 / pool + 1.0 / wsp->n);
        double hw2 = 0;
        for (int t = 0; t < 3; t++) {
            int it = (int)lround(test_depths[t] / 0.5);
            double rmeas = r_true[it] + sd_meas * sm_normal(&rs);
            for (int i = 0; i < NDEPTH; i++) {
                r_fit[i] = band[i].r_msr;
                double w = Z95 * hypot(band[i].sd_r_msr, sd_meas);
                lo[i] = r_fit[i] - w; /* the curve's lower and upper edges */
                hi[i] = r_fit[i] + w;
            }
            /* interval: depths where |r_fit(d) - rmeas| <= w(d): between the edges' inverses */
            double d_a = depth_of(depths, hi, NDEPTH, rmeas),
                   d_b = depth_of(depths, lo, NDEPTH, rmeas);
            double dl = fmin(d_a, d_b), dh = fmax(d_a, d_b);
            cov_fit[t] += test_depths[t] >= dl && test_depths[t] <= dh;
            double pw = Z95 * sd_meas, pl[NDEPTH], ph[NDEPTH];
            for (int i = 0; i < NDEPTH; i++) {
                pl[i] = r_paper[i] - pw;
                ph[i] = r_paper[i] + pw;
            }
            double qa = depth_of(depths, ph, NDEPTH, rmeas),
                   qb = depth_of(depths, pl, NDEPTH, rmeas);
            double ql = fmin(qa, qb), qh = fmax(qa, qb);
            cov_paper[t] += test_depths[t] >= ql && test_depths[t] <= qh;
            double ep = fabs(depth_of(depths, r_paper, NDEPTH, rmeas) - test_depths[t]);
            err_paper_max[t] = fmax(err_paper_max[t], ep);
            if (t == 1) {
                hw2 = 0.5 * (dh - dl);
                hw2_fit_sum += hw2;
                hw2_fit_max = fmax(hw2_fit_max, hw2);
                hw2_paper_sum += 0.5 * (qh - ql);
            }
        }
        ntests++;
        /* the fitted curve with its band into the daemon's config, then scour on the truth */
        struct scd_config cc = site->cfg;
        double fmsr[NDEPTH], ff[NDEPTH];
        if (sim_calib_curve(&fitted.p, &tt, depths, NDEPTH, fmsr, ff) == 0) {
            cc.calibration.n = NDEPTH;
            cc.calibration.band = true;
            for (int i = 0; i < NDEPTH; i++)
                cc.calibration.point[i] = (struct scd_config_cal_point){
                    depths[i], fmsr[i], ff[i], band[i].sd_r_msr, band[i].sd_r_f};
            char err[256];
            if (scd_pipeline_reconfigure(site->fd.pl, &cc, err, sizeof(err)) < 0) {
                printf("case %d: reconfigure: %s\n", c, err);
                continue;
            }
            sim_n++;
            for (int t = 0; t < 3; t++) {
                site->ws.have_last = 0;
                if (site_run(site, test_depths[t], SCOUR_WINDOWS * 1000.0) < 0 ||
                    !site->ws.have_last)
                    break;
                const struct scd_decision_result *d = &site->ws.last;
                if (d->depth_source == SCD_DECISION_DEPTH_NONE || !d->depth_interval) {
                    sim_nodepth[t]++;
                    continue;
                }
                sim_cov[t] += d->depth_lo_m <= test_depths[t] && test_depths[t] <= d->depth_hi_m;
                if (t == 1) {
                    double h = 0.5 * (d->depth_hi_m - d->depth_lo_m);
                    sim_hw2_sum += h;
                    sim_hw2_max = fmax(sim_hw2_max, h);
                }
                /* the same measured change on the paper curve (no band: measurement only) */
                const struct scd_decision_change *ch = &d->msr_vs_baseline;
                struct scd_depth_interval piv;
                if (scd_depth_interval(depths, paper_msr, NULL, NDEPTH, ch->rel,
                                       scd_depth_rel_sd(ch->rel, ch->stat), &piv) == 0)
                    sim_cov_paper[t] += piv.lo_m <= test_depths[t] && test_depths[t] <= piv.hi_m;
                double pd = depth_of(depths, r_paper, NDEPTH, ch->rel);
                sim_err_paper_max[t] = fmax(sim_err_paper_max[t], fabs(pd - test_depths[t]));
            }
        }
        if (!quiet)
            printf("case %2d: soil x%.3f deck EI x%.3f | %zu windows | fitted x%.4f (se %.2f %%) "
                   "x%.4f (se %.2f %%) | err %+.2f / %+.2f sd | depth hw at 2 m %.3f m\n",
                   c, fk, fe, wsp->n, fitted.p.soil_k / nom.p.soil_k, 100 * rep.rel_se[0],
                   fitted.p.member[SIM_MEMBER_DECK].ei / nom.p.member[SIM_MEMBER_DECK].ei,
                   100 * rep.rel_se[1], ek / rep.rel_se[0], ee / rep.rel_se[1], hw2);
        fflush(stdout);
    }
    printf("\nfits: %d of %d converged, %d with both parameters identified\n", nfit_ok, ncases,
           nident);
    if (nfit_ok > 0)
        printf("recovery within 1.96 reported sd: soil_k %d/%d (%.0f %%), deck_ei %d/%d (%.0f %%), "
               "both %d/%d (%.0f %%); within 1 sd: %.0f %%, %.0f %%; mean reported sd %.2f %%, "
               "%.2f %%\n",
               ok_k, nfit_ok, 100.0 * ok_k / nfit_ok, ok_ei, nfit_ok, 100.0 * ok_ei / nfit_ok,
               ok_both, nfit_ok, 100.0 * ok_both / nfit_ok, 100.0 * ok1_k / nfit_ok,
               100.0 * ok1_ei / nfit_ok, 100 * se_k_sum / nfit_ok, 100 * se_ei_sum / nfit_ok);
    if (ntests > 0) {
        printf(
            "depth interval (95 %%) contains the truth, fitted curve:   1 m %.0f %%, 2 m %.0f %%, "
            "3 m %.0f %%; half-width at 2 m mean %.3f m, max %.3f m\n",
            100.0 * cov_fit[0] / ntests, 100.0 * cov_fit[1] / ntests, 100.0 * cov_fit[2] / ntests,
            hw2_fit_sum / ntests, hw2_fit_max);
        printf("comparison row, unfitted paper curve (measurement interval): 1 m %.0f %%, 2 m %.0f "
               "%%, 3 m %.0f %%; half-width at 2 m mean %.3f m; largest point-depth error "
               "%.2f / %.2f / %.2f m\n",
               100.0 * cov_paper[0] / ntests, 100.0 * cov_paper[1] / ntests,
               100.0 * cov_paper[2] / ntests, hw2_paper_sum / ntests, err_paper_max[0],
               err_paper_max[1], err_paper_max[2]);
    }
    if (sim_n > 0) {
        printf("simulated scour records (%d windows per depth, SNR 20) through the daemon's "
               "decision engine with the fitted curve and band, %d cases:\n"
               "  interval contains the truth: 1 m %.0f %%, 2 m %.0f %%, 3 m %.0f %% (no depth "
               "reported: %d, %d, %d); half-width at 2 m mean %.3f m, max %.3f m\n"
               "  the same changes on the unfitted paper curve (measurement interval): 1 m %.0f "
               "%%, 2 m %.0f %%, 3 m %.0f %%; largest point-depth error %.2f / %.2f / %.2f m\n",
               SCOUR_WINDOWS, sim_n, 100.0 * sim_cov[0] / sim_n, 100.0 * sim_cov[1] / sim_n,
               100.0 * sim_cov[2] / sim_n, sim_nodepth[0], sim_nodepth[1], sim_nodepth[2],
               sim_hw2_sum / fmax(1, sim_n - sim_nodepth[1]), sim_hw2_max,
               100.0 * sim_cov_paper[0] / sim_n, 100.0 * sim_cov_paper[1] / sim_n,
               100.0 * sim_cov_paper[2] / sim_n, sim_err_paper_max[0], sim_err_paper_max[1],
               sim_err_paper_max[2]);
    }
    site_free(site);
    printf("wall %.1f s\n", now_s() - t0);
    return 0;
}
