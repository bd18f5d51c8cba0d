/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The detection study under weather (issue 11, part 3): healthy bridges for 30 days, scour at a
 * random time of day, and the robustness cases, through the real decision engine for three
 * [compensation] modes on the same windows (off = the engine before compensation, covariates,
 * output-only), at SNR 20 and SNR 10. Method (validated by what this program prints; see
 * tests/bench/DETECTION.md, "The study under weather"):
 *
 *  a. The state-dependence from the model itself: member temperatures from sim_weather (the
 *     simulator's weather and lag model, seeded) at each segment's mid time, scour depth ->
 *     ln f1, ln MSR, ln f2, ln f3 of the model. Not by an eigen solve per segment (25 920 per
 *     run) but by a response surface: per scour depth, a full cubic in the deck, pier and
 *     abutment temperatures fitted by least squares to direct solves (sim_model_set_state +
 *     sim_eigen_solve) on a grid, its worst error against fresh direct solves at random
 *     states printed (the surface check).
 *  b. The estimation scatter from the real code: pools of 100 s segments simulated by
 *     sim_run_exec (the records, workers and noise model of
 *     the detection study, tests/bench/detection_pools.c), analysed by
 *     dsp_segment with scd_pipeline_dsp_params of the default config, f2 / f3 by
 *     scd_pipeline_band_peak in the bands of scd_pipeline_f23_lines (as the pipeline does), at
 *     SNR 20 and SNR 10. A segment's residual = ln(estimate) - ln(model value at its state),
 *     the four quantities of one segment kept together. Pools at the reference state (healthy,
 *     10 degC) and at two others (deck and pier +8 degC; 1.0 m of scour) to check that the
 *     scatter does not depend on the state (printed); the runs draw from the reference pool,
 *     with replacement: estimate = model value x exp(residual).
 *  c. The node temperatures: sim_thermo (offset, noise, 0.01 degC steps) of the air at the
 *     window's end: the pipeline's window temperature is each node's latest status frame.
 *  d. Each window (10 segments; f2 / f3 the means over its valid segments, as the pipeline
 *     forms them) through scd_decision_step with scd_pipeline_decision_params of the default
 *     config, [compensation] mode per engine.
 *
 * Usage: bench_all_weather [--quick | --full] [--grid] [--jobs N] [--seed N]
 *                          [--progress | --quiet]
 *   (no mode)  the surface check only (a few seconds; what `make bench` runs).
 *   --quick    small pools, 5 healthy runs of 10 days, 50 detection runs (about a minute).
 *   --full     the study of DETECTION.md: 20 healthy runs of 30 days, 200 detection runs.
 *   --grid     instead of the main tables, candidate operating points (grid_vars) on the same
 *              windows, default weather and drift, SNR 20 (and SNR 10 for the default weather).
 *   --leverage R1,R2,...  the main tables for off and, at each [compensation]
 *              max_leverage_ratio R (0 = no joint range check), covariates and output-only
 *              (at most 7 values).
 */
/* the detection study's records, workers, noise model and progress line; not all of its
 * helpers are used here */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include "tests/bench/detection_pools.c"
#pragma GCC diagnostic pop

#include <lapacke.h>

#include "sim/sim_eigen.h"
#include "sim/sim_thermo.h"
#include "sim/sim_weather.h"

#define NQ      5 /* ln f1, ln MSR, ln f2, ln f3, ln |MSR of S3| */
#define NTERM   20
#define NDEP    4
#define WLEV    2  /* SNR 20, SNR 10 (bench_all_detection's levels 1, 2) */
#define NMODE   3  /* the engines of the main tables */
#define MAXVAR  24 /* engines run on the same windows */
#define WIN_S   1000.0
#define DAY_W   86.4
#define SCOUR_W 87 /* scoured windows per detection run (a day) */

/* Windows of commissioning before anything is counted: the longest training of the engines
 * plus 7 (180 = 50 h for the default 48 h). */
static long K0 = 180;

static const double dep_m[NDEP] = {0.0, 0.5, 1.0, 2.0};
static const char *const q_name[NQ] = {"f1", "msr", "f2", "f3", "msr_s3"};
/* An engine: the default config with [compensation] mode and, where not 0, other values. */
struct variant {
    const char *name;
    enum scd_cfg_comp_mode mode;
    double training_h, tau_h[3], margin_c, margin_rel; /* tau_h[0] < 0: 0 h */
    unsigned current, raise, raise_w;                  /* P, N (and N_w with it), N_w alone */
    double alpha, min_rel_msr;
    double lev;     /* max_leverage_ratio; 0 = the default, < 0 = 0 (no joint check) */
    bool nolearn;   /* learning_h 0 and learn_new_weather false: the first fit is the model */
    double mean_h;  /* daily_mean_h; 0 = the default, < 0 = 0 (no daily-mean check) */
    double refit_h; /* refit_h; 0 = the default */
    bool pair;      /* [analysis] msr_nodes = s1s3 */
};

static const struct variant main_vars[NMODE] = {
    {.name = "off", .mode = SCD_CFG_COMP_OFF},
    {.name = "covariates", .mode = SCD_CFG_COMP_COVARIATES},
    {.name = "output-only", .mode = SCD_CFG_COMP_OUTPUT_ONLY},
};
/* --grid: candidate operating points (P = current_windows, N = raise_windows for every class,
 * Nw = raise_windows_warning alone; the default: N 2, Nw 3; "Nw2" is the engine before that
 * key, every class raised after 2). */
static const struct variant grid_vars[] = {
    {.name = "off", .mode = SCD_CFG_COMP_OFF},
    {.name = "off P4 N3", .mode = SCD_CFG_COMP_OFF, .current = 4, .raise = 3},
    {.name = "cov", .mode = SCD_CFG_COMP_COVARIATES},
    {.name = "cov nolearn", .mode = SCD_CFG_COMP_COVARIATES, .nolearn = true},
    {.name = "cov nomean", .mode = SCD_CFG_COMP_COVARIATES, .mean_h = -1},
    {.name = "cov P3", .mode = SCD_CFG_COMP_COVARIATES, .current = 3},
    {.name = "off s1s3", .mode = SCD_CFG_COMP_OFF, .pair = true},
    {.name = "cov s1s3", .mode = SCD_CFG_COMP_COVARIATES, .pair = true},
    {.name = "oo s1s3", .mode = SCD_CFG_COMP_OUTPUT_ONLY, .pair = true},
    {.name = "cov s1s3 m1%", .mode = SCD_CFG_COMP_COVARIATES, .pair = true, .min_rel_msr = 0.01},
    {.name = "cov s1s3 P3", .mode = SCD_CFG_COMP_COVARIATES, .pair = true, .current = 3},
    {.name = "cov s1s3 a.02", .mode = SCD_CFG_COMP_COVARIATES, .pair = true, .alpha = 0.02},
    {.name = "cov s1s3 a.05", .mode = SCD_CFG_COMP_COVARIATES, .pair = true, .alpha = 0.05},
    {.name = "oo s1s3 a.02", .mode = SCD_CFG_COMP_OUTPUT_ONLY, .pair = true, .alpha = 0.02},
    {.name = "cov m1%", .mode = SCD_CFG_COMP_COVARIATES, .min_rel_msr = 0.01},
    {.name = "cov P4", .mode = SCD_CFG_COMP_COVARIATES, .current = 4},
    {.name = "cov a.005", .mode = SCD_CFG_COMP_COVARIATES, .alpha = 0.005},
    {.name = "cov tau1,6,24", .mode = SCD_CFG_COMP_COVARIATES, .tau_h = {1, 6, 24}},
    {.name = "cov 96h", .mode = SCD_CFG_COMP_COVARIATES, .training_h = 96},
    {.name = "oo", .mode = SCD_CFG_COMP_OUTPUT_ONLY},
    {.name = "oo nolearn", .mode = SCD_CFG_COMP_OUTPUT_ONLY, .nolearn = true},
    {.name = "oo nomean", .mode = SCD_CFG_COMP_OUTPUT_ONLY, .mean_h = -1},
    {.name = "oo P4", .mode = SCD_CFG_COMP_OUTPUT_ONLY, .current = 4},
};
_Static_assert(sizeof(grid_vars) / sizeof(grid_vars[0]) <= MAXVAR, "MAXVAR");
/* --leverage: covariates and output-only at each max_leverage_ratio of the list */
static struct variant lev_vars[MAXVAR];
static char lev_names[MAXVAR][24];
static const struct variant *vars = main_vars;
static int nvar = NMODE;

/* ---- a. the model's state-dependence ------------------------------------------------------ */

static double beta_c = -0.0118, t0_c = 10.0; /* from sim_model_params_default in solver_new */

struct solver {
    struct sim_model *m;
    struct sim_eigen *e;
};

static int solver_new(struct solver *s)
{
    struct sim_model_params mp;
    sim_model_params_default(&mp);
    beta_c = mp.beta_per_c, t0_c = mp.t0_c;
    int rc = sim_model_new(&mp, &s->m);
    if (rc == 0)
        rc = sim_eigen_new(sim_model_n(s->m), sim_model_kd(s->m), 6, SIM_EIGEN_DEFAULT, &s->e);
    return rc;
}

static void solver_free(struct solver *s)
{
    s->e = sim_eigen_free(s->e);
    s->m = sim_model_free(s->m);
}

/* ln f1 (the sway mode), ln MSR, ln f2, ln f3 (the next two modes: the deck's vertical ones) at
 * depth d and member temperatures t[3] (deck, pier, abutment; piles 10 degC). */
static int direct(struct solver *s, double d, const double t[3], double q[NQ])
{
    struct sim_state ss;
    sim_state_default(&ss);
    ss.scour_m = d;
    ss.temp.deck_c = t[0], ss.temp.pier_c = t[1], ss.temp.abutment_c = t[2];
    int rc = sim_model_set_state(s->m, &ss);
    struct sim_modes md;
    if (rc == 0)
        rc = sim_eigen_solve(s->e, s->m, &md);
    if (rc < 0)
        return rc;
    int k[2] = {0, 0}, n = 0;
    for (int i = 0; i < md.nmodes && n < 2; i++)
        if (i != md.sway)
            k[n++] = i;
    if (n < 2)
        return -ERANGE; /* fewer than 3 modes solved */
    q[0] = log(md.f_sway_hz);
    q[1] = log(fabs(md.msr));
    q[2] = log(md.f_hz[k[0]]);
    q[3] = log(md.f_hz[k[1]]);
    q[4] = log(fabs(md.msr_s3));
    return 0;
}

/* The cubic's terms in x = ln(E(T) / E0) / 0.118 per member (Eq. 6: E = E0 (1 + beta (T - T0)),
 * beta = -0.0118 per degC, T0 = 10 degC; x = -(T - T0) / 10 degC for small changes): the
 * frequencies go as sqrt(E), so in ln E the surface is nearly linear. */

static void terms(const double t[3], double *r)
{
    double x = log1p(beta_c * (t[0] - t0_c)) / 0.118, y = log1p(beta_c * (t[1] - t0_c)) / 0.118,
           z = log1p(beta_c * (t[2] - t0_c)) / 0.118;
    const double v[NTERM] = {1,         x,         y,         z,         x * x,
                             y * y,     z * z,     x * y,     x * z,     y * z,
                             x * x * x, y * y * y, z * z * z, x * x * y, x * x * z,
                             y * y * x, y * y * z, z * z * x, z * z * y, x * y * z};
    memcpy(r, v, sizeof(v));
}

struct surface {
    double c[NDEP][NQ][NTERM];
};

/* Fitted range, degC: deck, pier, abutment (the weathers of the study stay inside it). */
static const double t_lo[3] = {-15, -10, -10}, t_hi[3] = {40, 35, 35};

static void surface_eval(const struct surface *s, int di, const double t[3], double q[NQ])
{
    double x[NTERM];
    terms(t, x);
    for (int j = 0; j < NQ; j++) {
        double a = 0;
        for (int k = 0; k < NTERM; k++)
            a += s->c[di][j][k] * x[k];
        q[j] = a;
    }
}

/* Fit on a g^3 grid per depth; worst error against nval direct solves at random states per
 * depth into worst[NQ]. */
static int surface_build(struct surface *sf, int g, int nval, double worst[NQ], double *ret_ms)
{
    struct solver s = {0};
    int rc = solver_new(&s);
    int n = g * g * g;
    double *a = malloc(sizeof(double) * (size_t)n * NTERM),
           *b = malloc(sizeof(double) * (size_t)n * NQ);
    if (rc == 0 && (!a || !b))
        rc = -ENOMEM;
    double t0 = now_s();
    long solves = 0;
    for (int di = 0; di < NDEP && rc == 0; di++) {
        int r = 0;
        for (int i = 0; i < g && rc == 0; i++)
            for (int j = 0; j < g && rc == 0; j++)
                for (int k = 0; k < g && rc == 0; k++, r++) {
                    double t[3] = {t_lo[0] + (t_hi[0] - t_lo[0]) * i / (g - 1),
                                   t_lo[1] + (t_hi[1] - t_lo[1]) * j / (g - 1),
                                   t_lo[2] + (t_hi[2] - t_lo[2]) * k / (g - 1)};
                    double q[NQ], x[NTERM];
                    rc = direct(&s, dep_m[di], t, q);
                    solves++;
                    terms(t, x);
                    for (int c = 0; c < NTERM; c++)
                        a[(size_t)r * NTERM + c] = x[c];
                    for (int c = 0; c < NQ; c++)
                        b[(size_t)r * NQ + c] = q[c];
                }
        if (rc == 0 && LAPACKE_dgels(LAPACK_ROW_MAJOR, 'N', n, NTERM, NQ, a, NTERM, b, NQ) != 0)
            rc = -EDOM;
        for (int c = 0; c < NQ && rc == 0; c++)
            for (int k = 0; k < NTERM; k++)
                sf->c[di][c][k] = b[(size_t)k * NQ + c];
    }
    *ret_ms = solves ? 1e3 * (now_s() - t0) / (double)solves : 0;
    struct sim_rng rng;
    sim_rng_seed(&rng, 0xC0BE, 1);
    for (int c = 0; c < NQ; c++)
        worst[c] = 0;
    for (int di = 0; di < NDEP && rc == 0; di++)
        for (int v = 0; v < nval && rc == 0; v++) {
            double t[3], q[NQ], p[NQ];
            for (int m = 0; m < 3; m++)
                t[m] = t_lo[m] + (t_hi[m] - t_lo[m]) * sim_rng_uniform(&rng);
            rc = direct(&s, dep_m[di], t, q);
            surface_eval(sf, di, t, p);
            for (int c = 0; c < NQ && rc == 0; c++)
                worst[c] = fmax(worst[c], fabs(p[c] - q[c]));
        }
    free(a);
    free(b);
    solver_free(&s);
    return rc;
}

/* ---- b. the estimation scatter (segment pools) ------------------------------------------- */

struct wseg {
    float r[NQ];      /* ln estimate - ln model value; f2, f3, MSR of S3 NaN when not found */
    unsigned char ok; /* dsp_segment valid (f1 and MSR) */
};

static struct wseg *wseg_e;           /* [nseg_total x WLEV], shared */
static double state_q[MAXSTATES][NQ]; /* model values of the pool states (direct solves) */

struct wctx {
    struct dsp_segment *dsp;
    double *work;
    size_t lo[2], hi[2];
};

static void weather_segment(void *ctx, const struct study *s, int state, int seg,
                            const double *clean, struct sim_noise *const *noise)
{
    const struct wctx *c = ctx;
    for (int l = 0; l < WLEV; l++) {
        struct wseg *w = &wseg_e[(s->st[state].off + (size_t)seg) * WLEV + (size_t)l];
        sensor_output(noise[l + 1], clean, c->work);
        struct dsp_segment_result r;
        dsp_segment_execute(c->dsp, c->work, NULL, &r);
        w->ok = r.valid && isfinite(r.f_hz) && r.f_hz > 0 && isfinite(r.msr) && r.msr != 0;
        w->r[0] = (float)(log(r.f_hz) - state_q[state][0]);
        w->r[1] = (float)(log(fabs(r.msr)) - state_q[state][1]);
        /* both bands' lines in one Welch run, as the pipeline's find_f23 */
        bool sp = w->ok && dsp_segment_spectra(c->dsp, c->lo[0], c->hi[1]) == 0;
        for (int i = 0; i < 2; i++) {
            double f = NAN;
            if (!sp || scd_pipeline_band_peak(c->dsp, c->lo[i], c->hi[i], &f) < 0)
                f = NAN;
            w->r[2 + i] = (float)(log(f) - state_q[state][2 + i]);
        }
        w->r[4] = isfinite(r.msr_s3) && r.msr_s3 != 0
                      ? (float)(log(fabs(r.msr_s3)) - state_q[state][4])
                      : NAN;
    }
}

static int weather_worker(struct study *s, const struct job *jobs, int wid)
{
    struct scd_config cfg;
    scd_config_defaults(&cfg); /* [compensation] auto: the pipeline searches f2 and f3 */
    struct dsp_segment *dsp = new_dsp();
    struct wctx c = {dsp, malloc(sizeof(double) * 3 * SEG_N), {0}, {0}};
    if (!dsp || !c.work || !scd_pipeline_f23_lines(&cfg, dsp, c.lo, c.hi))
        return 1;
    int status = run_jobs(s, jobs, wid, weather_segment, &c);
    free(c.work);
    dsp_segment_free(dsp);
    return status;
}

/* Pool statistics of residual q at level l: mean and std (ln units), n. */
static void wpool_stats(const struct study *s, int st, int l, int q, double *m, double *sd, int *n)
{
    double a = 0, a2 = 0;
    int k = 0;
    for (int g = 0; g < s->st[st].nseg; g++) {
        const struct wseg *w = &wseg_e[(s->st[st].off + (size_t)g) * WLEV + (size_t)l];
        if (!w->ok || !isfinite(w->r[q]))
            continue;
        a += w->r[q], a2 += (double)w->r[q] * w->r[q], k++;
    }
    *n = k;
    *m = k ? a / k : NAN;
    *sd = k > 1 ? sqrt(fmax(0, (a2 - a * a / k) / (k - 1))) : NAN;
}

/* ---- the weather cases -------------------------------------------------------------------- */

enum fail_kind { FAIL_NONE = 0, FAIL_STUCK, FAIL_MISSING };

struct wcase {
    const char *name;
    struct sim_weather_params a, b; /* b: blended in from blend_s over a day (hot spell) */
    double blend_s;                 /* INFINITY: a alone */
    int fail_node;                  /* -1: none */
    enum fail_kind fail;
    long fail_w;  /* window from which the node fails */
    long onset_w; /* detection: the onset is in [onset_w, onset_w + 87) */
};

struct gen {
    const struct wcase *c;
    struct sim_weather *wa, *wb;
    struct sim_thermo *th;
    struct sim_rng rng;
    const struct study *s;
    int st_ref, lev;
    const struct surface *sf;
    double stuck[3];
    double f[SEG_PER_W], msr[SEG_PER_W], temp[3], f2, f3;
    size_t nv;
    /* [analysis] msr_nodes = s1s3: the segments with S3's MSR, and the MSR of both mid-spans */
    double f_p[SEG_PER_W], msr_p[SEG_PER_W];
    size_t nv_p;
};

static void gen_free(struct gen *g)
{
    g->wa = sim_weather_free(g->wa);
    g->wb = sim_weather_free(g->wb);
    g->th = sim_thermo_free(g->th);
}

static int gen_init(struct gen *g, const struct wcase *c, const struct study *s, int st_ref,
                    int lev, const struct surface *sf, uint64_t seed)
{
    memset(g, 0, sizeof(*g));
    g->c = c, g->s = s, g->st_ref = st_ref, g->lev = lev, g->sf = sf;
    sim_rng_seed(&g->rng, seed, 0x3EA7);
    double clock = SIM_WEATHER_DAY_S * sim_rng_uniform(&g->rng);
    struct sim_weather_params pa = c->a, pb = c->b;
    pa.seed = mix(seed, 1), pb.seed = mix(seed, 2);
    struct sim_thermo_params tp;
    sim_thermo_params_default(&tp);
    int rc = sim_weather_new(&pa, 0, clock, &g->wa);
    if (rc == 0 && isfinite(c->blend_s))
        rc = sim_weather_new(&pb, 0, clock, &g->wb);
    if (rc == 0)
        rc = sim_thermo_new(3, &tp, mix(seed, 3), &g->th);
    return rc;
}

/* Air and members at t (the blend of a and b over the day after blend_s, smoothstep). */
static int gen_weather(struct gen *g, double t, struct sim_weather_out *o)
{
    int rc = sim_weather_at(g->wa, t, o);
    if (rc < 0 || !g->wb)
        return rc;
    struct sim_weather_out ob;
    if ((rc = sim_weather_at(g->wb, t, &ob)) < 0)
        return rc;
    double u = fmin(1, fmax(0, (t - g->c->blend_s) / SIM_WEATHER_DAY_S));
    u = u * u * (3 - 2 * u);
    o->air_c += u * (ob.air_c - o->air_c);
    o->temp.deck_c += u * (ob.temp.deck_c - o->temp.deck_c);
    o->temp.pier_c += u * (ob.temp.pier_c - o->temp.pier_c);
    o->temp.abutment_c += u * (ob.temp.abutment_c - o->temp.abutment_c);
    return 0;
}

/* Window k of the run at scour depth index di (-1: healthy). */
static int gen_window(struct gen *g, long k, int di)
{
    const struct state *st = &g->s->st[g->st_ref];
    double s2 = 0, s3 = 0;
    int n2 = 0, n3 = 0;
    g->nv = 0;
    g->nv_p = 0;
    for (int i = 0; i < SEG_PER_W; i++) {
        struct sim_weather_out o;
        int rc = gen_weather(g, k * WIN_S + (i + 0.5) * (WIN_S / SEG_PER_W), &o);
        if (rc < 0)
            return rc;
        double t[3] = {o.temp.deck_c, o.temp.pier_c, o.temp.abutment_c}, q[NQ];
        for (int m = 0; m < 3; m++)
            if (!(t[m] >= t_lo[m] && t[m] <= t_hi[m]))
                return -ERANGE; /* outside the fitted surface */
        surface_eval(g->sf, di < 0 ? 0 : di, t, q);
        long j = (long)(sim_rng_next(&g->rng) % (uint64_t)st->nseg);
        const struct wseg *w = &wseg_e[(st->off + (size_t)j) * WLEV + (size_t)g->lev];
        if (!w->ok)
            continue;
        g->f[g->nv] = exp(q[0] + w->r[0]);
        g->msr[g->nv] = exp(q[1] + w->r[1]);
        g->nv++;
        if (isfinite(w->r[4])) { /* scd_pipeline_msr_pair, in ln units */
            g->f_p[g->nv_p] = g->f[g->nv - 1];
            g->msr_p[g->nv_p] = exp(0.5 * (q[1] + w->r[1] + q[4] + w->r[4]));
            g->nv_p++;
        }
        if (isfinite(w->r[2]))
            s2 += exp(q[2] + w->r[2]), n2++;
        if (isfinite(w->r[3]))
            s3 += exp(q[3] + w->r[3]), n3++;
    }
    g->f2 = n2 ? s2 / n2 : NAN;
    g->f3 = n3 ? s3 / n3 : NAN;
    struct sim_weather_out o;
    int rc = gen_weather(g, (k + 1) * WIN_S, &o);
    for (int c = 0; c < 3 && rc == 0; c++) {
        int16_t centi;
        rc = sim_thermo_read(g->th, c, o.air_c, &centi);
        g->temp[c] = centi / 100.0;
        if (c == g->c->fail_node && k >= g->c->fail_w) {
            if (g->c->fail == FAIL_MISSING)
                g->temp[c] = NAN;
            else
                g->temp[c] = g->stuck[c];
        } else {
            g->stuck[c] = g->temp[c];
        }
    }
    return rc;
}

static int step(struct scd_decision *d, const struct gen *g, long k, bool pair,
                struct scd_decision_result *r)
{
    struct scd_decision_window w = {
        .seq = (uint64_t)k + 1,
        .f_hz = pair ? g->f_p : g->f,
        .msr = pair ? g->msr_p : g->msr,
        .n_valid = pair ? g->nv_p : g->nv,
        .n_invalid = SEG_PER_W - (pair ? g->nv_p : g->nv),
        .temp_c = g->temp,
        .n_temp = 3,
        .f2_hz = g->f2,
        .f3_hz = g->f3,
    };
    return scd_decision_step(d, &w, r);
}

static void variant_config(const struct variant *v, struct scd_config *cfg)
{
    scd_config_defaults(cfg);
    cfg->compensation.mode = v->mode;
    if (v->training_h > 0)
        cfg->compensation.training_h = v->training_h;
    if (v->tau_h[1] > 0) {
        cfg->compensation.tau_fast_h = fmax(0, v->tau_h[0]);
        cfg->compensation.tau_mid_h = v->tau_h[1];
        cfg->compensation.tau_slow_h = v->tau_h[2];
    }
    if (v->margin_c > 0)
        cfg->compensation.range_margin_c = v->margin_c;
    if (v->margin_rel > 0)
        cfg->compensation.range_margin_rel = v->margin_rel;
    if (v->current)
        cfg->decision.current_windows = v->current;
    if (v->raise)
        cfg->decision.raise_windows = cfg->decision.raise_windows_warning = v->raise;
    if (v->raise_w)
        cfg->decision.raise_windows_warning = v->raise_w;
    if (v->alpha > 0)
        cfg->decision.alpha = v->alpha;
    if (v->min_rel_msr > 0)
        cfg->decision.min_rel_change_msr = v->min_rel_msr;
    if (v->lev != 0)
        cfg->compensation.max_leverage_ratio = fmax(0, v->lev);
    if (v->nolearn) {
        cfg->compensation.learning_h = 0;
        cfg->compensation.learn_new_weather = false;
    }
    if (v->mean_h != 0)
        cfg->compensation.daily_mean_h = fmax(0, v->mean_h);
    if (v->refit_h > 0)
        cfg->compensation.refit_h = v->refit_h;
    if (v->pair)
        cfg->analysis.msr_nodes = SCD_CFG_MSR_NODES_S1S3;
}

static int engines_new(struct scd_decision *d[MAXVAR])
{
    for (int m = 0; m < nvar; m++) {
        struct scd_config cfg;
        variant_config(&vars[m], &cfg);
        struct scd_decision_params p;
        scd_pipeline_decision_params(&cfg, &p);
        if (scd_decision_new(&p, &d[m]) < 0)
            return -EINVAL;
    }
    return 0;
}

static void engines_free(struct scd_decision *d[MAXVAR])
{
    for (int m = 0; m < nvar; m++)
        d[m] = scd_decision_free(d[m]);
}

/* ---- d. healthy runs and detection runs --------------------------------------------------- */

struct hres {
    long windows, verdicts, cls[NCLS], outside, noinput, warn, crit, scour_v;
};

static int run_healthy(const struct study *s, const struct surface *sf, const struct wcase *c,
                       int lev, int runs, long days, uint64_t cell, struct hres res[MAXVAR])
{
    memset(res, 0, sizeof(struct hres) * MAXVAR);
    long nw = (long)ceil(days * DAY_W);
    for (int run = 0; run < runs; run++) {
        struct gen g;
        struct scd_decision *d[MAXVAR] = {0};
        int rc = gen_init(&g, c, s, 0, lev, sf, mix(s->seed, cell * 1000 + (uint64_t)run));
        if (rc == 0)
            rc = engines_new(d);
        for (long k = 0; k < K0 + nw && rc == 0; k++) {
            rc = gen_window(&g, k, -1);
            for (int m = 0; m < nvar && rc == 0; m++) {
                struct scd_decision_result r;
                if ((rc = step(d[m], &g, k, vars[m].pair, &r)) < 0 || k < K0)
                    continue;
                struct hres *h = &res[m];
                h->windows++;
                h->cls[r.cls]++;
                h->outside += r.comp.status == SCD_ENVCOMP_ST_OUTSIDE_RANGE;
                h->noinput += r.comp.status == SCD_ENVCOMP_ST_NO_INPUT;
                h->verdicts += r.cls != SCD_DECISION_INVALID && r.cls != SCD_DECISION_BASELINE;
                h->scour_v += r.cls == SCD_DECISION_SCOUR;
                for (size_t e = 0; e < r.n_events; e++)
                    if (r.events[e].type == SCD_DECISION_EV_RAISED) {
                        h->warn += r.events[e].severity == SCD_DECISION_SEV_WARNING;
                        h->crit += r.events[e].severity == SCD_DECISION_SEV_CRITICAL;
                    }
            }
        }
        engines_free(d);
        gen_free(&g);
        if (rc < 0)
            return rc;
    }
    return 0;
}

struct dres {
    int runs, pre_alert, det[3], alert4; /* det: verdict within 1, 2, 4 windows */
    long after, active;                  /* scoured windows after the raise; alert active */
    long scoured, invalid;               /* scoured windows; of them without a verdict */
};

static int run_detection(const struct study *s, const struct surface *sf, const struct wcase *c,
                         int lev, int di, int runs, uint64_t cell, struct dres res[MAXVAR])
{
    memset(res, 0, sizeof(struct dres) * MAXVAR);
    for (int run = 0; run < runs; run++) {
        struct gen g;
        struct scd_decision *d[MAXVAR] = {0};
        uint64_t seed = mix(s->seed, cell * 1000 + (uint64_t)run);
        int rc = gen_init(&g, c, s, 0, lev, sf, seed);
        if (rc == 0)
            rc = engines_new(d);
        long onset = c->onset_w + (long)(sim_rng_uniform(&g.rng) * DAY_W);
        int first_v[MAXVAR], first_a[MAXVAR];
        bool pre[MAXVAR];
        for (int m = 0; m < nvar; m++)
            first_v[m] = first_a[m] = -1, pre[m] = false;
        for (long k = 0; k < onset + SCOUR_W && rc == 0; k++) {
            bool sc = k >= onset;
            rc = gen_window(&g, k, sc ? di : -1);
            for (int m = 0; m < nvar && rc == 0; m++) {
                struct scd_decision_result r;
                if ((rc = step(d[m], &g, k, vars[m].pair, &r)) < 0)
                    break;
                struct scd_decision_alert a;
                scd_decision_alert_get(d[m], SCD_DECISION_SCOUR, &a);
                if (!sc) {
                    pre[m] = a.active;
                    continue;
                }
                int n = (int)(k - onset);
                struct dres *h = &res[m];
                h->scoured++;
                h->invalid += r.cls == SCD_DECISION_INVALID;
                if (r.cls == SCD_DECISION_SCOUR && first_v[m] < 0)
                    first_v[m] = n;
                if (scour_raised(&r) && first_a[m] < 0)
                    first_a[m] = n;
                if (first_a[m] >= 0 && n > first_a[m]) {
                    h->after++;
                    h->active += a.active;
                }
            }
        }
        for (int m = 0; m < nvar; m++) {
            struct dres *h = &res[m];
            h->runs++;
            h->pre_alert += pre[m];
            h->det[0] += first_v[m] == 0;
            h->det[1] += first_v[m] >= 0 && first_v[m] <= 1;
            h->det[2] += first_v[m] >= 0 && first_v[m] <= 3;
            h->alert4 += first_a[m] >= 0 && first_a[m] <= 3;
        }
        engines_free(d);
        gen_free(&g);
        if (rc < 0)
            return rc;
    }
    return 0;
}

/* ---- the study ---------------------------------------------------------------------------- */

static void print_healthy(const char *cs, const char *lev, const struct hres h[MAXVAR], long days,
                          int runs)
{
    for (int m = 0; m < nvar; m++) {
        const struct hres *x = &h[m];
        double months = runs * days / 30.0, weeks = runs * days / 7.0;
        double v = x->verdicts > 0 ? (double)x->verdicts : 1;
        printf(
            "H %-12s %-5s %-13s | %7ld %6.3f | %5.3f %5.3f %5.3f %5.3f %5.3f %5.3f | %6.3f %6.3f "
            "| %4ld %6.2f %6.2f | %4ld %6.2f\n",
            cs, lev, vars[m].name, x->windows, (double)x->verdicts / (double)x->windows,
            x->cls[SCD_DECISION_NORMAL] / v, x->cls[SCD_DECISION_SCOUR] / v,
            x->cls[SCD_DECISION_WARMING] / v, x->cls[SCD_DECISION_COOLING] / v,
            x->cls[SCD_DECISION_REFILLING] / v, x->cls[SCD_DECISION_INDETERMINATE] / v,
            (double)x->outside / (double)x->windows, (double)x->noinput / (double)x->windows,
            x->warn, x->warn / months, x->warn / weeks, x->crit, x->crit / months);
    }
}

static void print_detection(const char *cs, const char *lev, double depth,
                            const struct dres d[MAXVAR])
{
    for (int m = 0; m < nvar; m++) {
        const struct dres *x = &d[m];
        double lo, hi;
        wilson((double)x->det[1] / x->runs, x->runs, &lo, &hi);
        printf("D %-12s %-5s %3.1f %-13s | %4d | %5.3f %5.3f %5.3f (P2 95%% %5.3f-%5.3f) %5.3f | "
               "%7.4f %6ld | %5.3f | %d\n",
               cs, lev, depth, vars[m].name, x->runs, (double)x->det[0] / x->runs,
               (double)x->det[1] / x->runs, (double)x->det[2] / x->runs, lo, hi,
               (double)x->alert4 / x->runs, x->after ? (double)x->active / (double)x->after : NAN,
               x->after, x->scoured ? (double)x->invalid / (double)x->scoured : NAN, x->pre_alert);
    }
}

static void wcase_defaults(struct wcase *c, const char *name)
{
    memset(c, 0, sizeof(*c));
    c->name = name;
    sim_weather_params_default(&c->a);
    c->b = c->a;
    c->blend_s = INFINITY;
    c->fail_node = -1;
    c->onset_w = K0 + 87;
}

int main(int argc, char **argv)
{
    static struct study s;
    int quick = 0, full = 0, progress = 0, grid_mode = 0;
    s.jobs = 2;
    s.seed = 11;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quick") == 0)
            quick = 1;
        else if (strcmp(argv[i], "--full") == 0)
            full = 1;
        else if (strcmp(argv[i], "--grid") == 0)
            grid_mode = 1;
        else if (strcmp(argv[i], "--progress") == 0)
            progress = 1;
        else if (strcmp(argv[i], "--quiet") == 0)
            progress = -1;
        else if (strcmp(argv[i], "--jobs") == 0 && i + 1 < argc)
            s.jobs = atoi(argv[++i]);
        else if (strcmp(argv[i], "--seed") == 0 && i + 1 < argc)
            s.seed = strtoull(argv[++i], NULL, 10);
        else if (strcmp(argv[i], "--leverage") == 0 && i + 1 < argc) {
            char *q = argv[++i], *end;
            nvar = 0;
            lev_vars[nvar++] = main_vars[0];
            while (*q && nvar + 2 <= MAXVAR) {
                double r = strtod(q, &end);
                if (end == q || !(r >= 0) || (*end && *end != ','))
                    break;
                for (int m = 1; m <= 2; m++) {
                    lev_vars[nvar] = main_vars[m];
                    lev_vars[nvar].lev = r > 0 ? r : -1;
                    snprintf(lev_names[nvar], sizeof(lev_names[nvar]), "%s L%g",
                             m == 1 ? "cov" : "oo", r);
                    lev_vars[nvar].name = lev_names[nvar];
                    nvar++;
                }
                q = *end ? end + 1 : end;
            }
            if (*q) {
                fprintf(stderr, "bench_all_weather: --leverage: a list of ratios >= 0\n");
                return 2;
            }
            vars = lev_vars;
        } else {
            fprintf(stderr,
                    "usage: bench_all_weather [--quick | --full] [--grid] [--jobs N] [--seed N] "
                    "[--progress | --quiet] [--leverage R1,R2,...]\n");
            return 2;
        }
    }
    show_progress = progress > 0 || (progress == 0 && isatty(STDERR_FILENO));
    double t0 = now_s();
    struct timespec c0;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);

    /* a. the surface and its check */
    static struct surface sf;
    double worst[NQ], ms;
    int grid = quick || full ? 6 : 5, nval = full ? 100 : 20;
    if (surface_build(&sf, grid, nval, worst, &ms) < 0) {
        fprintf(stderr, "bench_all_weather: surface fit failed\n");
        return 1;
    }
    printf(
        "# surface check: full cubic in (deck, pier, abutment) per depth (0, 0.5, 1, 2 m), fitted "
        "to %d^3 direct solves on deck %g..%g, pier and abutments %g..%g degC (%.1f ms per "
        "solve); worst error at %d random states per depth: f1 %.1e, MSR %.1e, f2 %.1e, f3 "
        "%.1e, MSR of S3 %.1e (relative; limit 1e-3 of MSR, 2e-4 of f)\n",
        grid, t_lo[0], t_hi[0], t_lo[1], t_hi[1], ms, nval, worst[0], worst[1], worst[2], worst[3],
        worst[4]);
    int ok =
        worst[0] < 2e-4 && worst[1] < 1e-3 && worst[2] < 2e-4 && worst[3] < 2e-4 && worst[4] < 1e-3;
    printf("surface check: %s (%.1f s)\n", ok ? "ok" : "FAIL", now_s() - t0);
    if (!quick && !full)
        return ok ? 0 : 1;

    /* b. the pools */
    s.chunk = 50;
    if (rms_reference(s.rms_ref) < 0)
        return 1;
    int nref = full ? 2000 : 400, noth = full ? 500 : 100;
    add_state(&s, ST_DEPTH, 0.0, 0.0, nref);
    add_state(&s, ST_TEMP, 0.0, 8.0, noth);
    add_state(&s, ST_DEPTH, 1.0, 0.0, noth);
    {
        struct solver sv = {0};
        if (solver_new(&sv) < 0)
            return 1;
        for (int i = 0; i < s.nstates; i++) {
            struct sim_temps tt;
            state_temps(&s.st[i], &tt);
            double t[3] = {tt.deck_c, tt.pier_c, tt.abutment_c};
            if (direct(&sv, s.st[i].scour_m, t, state_q[i]) < 0)
                return 1;
        }
        solver_free(&sv);
    }
    s.sh = mmap(NULL, sizeof(struct shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1,
                0);
    wseg_e = mmap(NULL, sizeof(struct wseg) * WLEV * s.nseg_total, PROT_READ | PROT_WRITE,
                  MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (s.sh == MAP_FAILED || wseg_e == MAP_FAILED)
        return 1;
    double t1 = now_s();
    int nj = build_pools_with(&s, weather_worker);
    if (nj < 0) {
        fprintf(stderr, "bench_all_weather: pool generation failed\n");
        return 1;
    }
    double pool_cpu = pools_cpu_s(&s);
    printf("pools: %zu segments in %d records, %.1f s wall, %.1f s cpu over %d processes\n",
           s.nseg_total, nj, now_s() - t1, pool_cpu, s.jobs);
    printf("# residuals ln(estimate / model value) per pool: mean and std (%%), n valid\n");
    const char *st_name[3] = {"0 m, 10 degC", "0 m, +8 degC", "1.0 m, 10 degC"};
    for (int i = 0; i < s.nstates; i++)
        for (int l = 0; l < WLEV; l++) {
            printf("pool %-15s %-5s", st_name[i], lev_name[l + 1]);
            for (int q = 0; q < NQ; q++) {
                double m, sd;
                int n;
                wpool_stats(&s, i, l, q, &m, &sd, &n);
                printf(" | %s %+7.3f %6.3f n %4d", q_name[q], 100 * m, 100 * sd, n);
            }
            printf("\n");
        }
    printf("model values of the pool states: ");
    for (int i = 0; i < s.nstates; i++)
        printf("[%s] f1 %.5f msr %.5f f2 %.4f f3 %.4f  ", st_name[i], exp(state_q[i][0]),
               exp(state_q[i][1]), exp(state_q[i][2]), exp(state_q[i][3]));
    printf("\n");

    /* d. the runs */
    double t2 = now_s();
    int hruns = full ? 20 : 5, druns = full ? 200 : 50;
    long days = full ? 30 : 10;
    printf("# H: healthy, %d runs x %ld days after %ld commissioning windows; class shares of the "
           "verdict windows; outside/noinput: share of windows without a verdict for that reason; "
           "warning and critical: alerts raised (count, per bridge-month, per bridge-week)\n",
           hruns, days, K0);
    printf("H %-12s %-5s %-13s | %7s %6s | %5s %5s %5s %5s %5s %5s | %6s %6s | %4s %6s %6s | %4s "
           "%6s\n",
           "case", "noise", "mode", "windows", "verd", "norm", "scour", "warm", "cool", "refil",
           "indet", "outsd", "noinp", "warn", "/month", "/week", "crit", "/month");
    struct wcase base;
    wcase_defaults(&base, "default");
    if (grid_mode) {
        vars = grid_vars;
        nvar = (int)(sizeof(grid_vars) / sizeof(grid_vars[0]));
        K0 = 96 * 36 / 10 + 1 + 7; /* the longest training of grid_vars, 96 h */
        printf("# grid: candidate operating points on the same windows (default weather, and "
               "drift1), %ld commissioning windows\n",
               K0);
        struct wcase gc[2];
        wcase_defaults(&gc[0], "default");
        wcase_defaults(&gc[1], "drift1");
        gc[1].a.drift_c = 1.0;
        for (int c = 0; c < 2; c++) {
            struct hres h[MAXVAR];
            if (run_healthy(&s, &sf, &gc[c], 0, hruns, days, 1 + 99 * (uint64_t)c, h) < 0)
                return 1;
            print_healthy(gc[c].name, "SNR20", h, days, hruns);
            for (int l = 0; l < WLEV; l++)
                for (int di = 1; di <= 2; di++) {
                    if (c == 1 && l == 1)
                        continue;
                    struct dres d[MAXVAR];
                    uint64_t cell = 10 + (uint64_t)(l * NDEP + di) + 190 * (uint64_t)c;
                    if (run_detection(&s, &sf, &gc[c], l, di, druns, cell, d) < 0)
                        return 1;
                    print_detection(gc[c].name, lev_name[l + 1], dep_m[di], d);
                    fflush(stdout);
                }
        }
        printf("runtime: %.1f s wall in total\n", now_s() - t0);
        return ok ? 0 : 1;
    }
    for (int l = 0; l < WLEV; l++) {
        struct hres h[MAXVAR];
        if (run_healthy(&s, &sf, &base, l, hruns, days, 1 + (uint64_t)l, h) < 0)
            return 1;
        print_healthy(base.name, lev_name[l + 1], h, days, hruns);
        fflush(stdout);
    }
    printf("# D: scour at a uniformly random time of day (onset at a window boundary, on the "
           "second day after commissioning), %d runs per depth; P1 P2 P4: scour verdict within "
           "1, 2, 4 windows of the onset (windows without a verdict count as time); A4: scour "
           "alert raised within 4; active: share of the scoured windows after the raise (a day) "
           "with the scour alert active; noverd: share of scoured windows without a verdict; "
           "pre: runs with a scour alert before the onset\n",
           druns);
    printf("D %-12s %-5s %3s %-13s | %4s | %5s %5s %5s %21s %5s | %7s %6s | %5s | %s\n", "case",
           "noise", "m", "mode", "runs", "P1", "P2", "P4", "", "A4", "active", "n", "noverd",
           "pre");
    for (int l = 0; l < WLEV; l++)
        for (int di = 1; di < NDEP; di++) {
            struct dres d[MAXVAR];
            if (run_detection(&s, &sf, &base, l, di, druns, 10 + (uint64_t)(l * NDEP + di), d) < 0)
                return 1;
            print_detection(base.name, lev_name[l + 1], dep_m[di], d);
            fflush(stdout);
        }

    /* robustness, SNR 20 */
    struct wcase rc[6];
    wcase_defaults(&rc[0], "drift1");
    rc[0].a.drift_c = 1.0;
    wcase_defaults(&rc[1], "hotspell");
    rc[1].a.amplitude_c = 2.0; /* overcast training */
    rc[1].b.mean_c = 20.0;     /* then clear and 10 degC warmer */
    rc[1].blend_s = K0 * WIN_S;
    rc[1].onset_w = K0 + 2 * 87;
    wcase_defaults(&rc[2], "lag+50%");
    wcase_defaults(&rc[3], "lag-50%");
    for (int m = 0; m < SIM_WX_PILES; m++) {
        rc[2].a.lag_s[m] *= 1.5, rc[2].a.gain[m] *= 1.5;
        rc[3].a.lag_s[m] *= 0.5, rc[3].a.gain[m] *= 0.5;
    }
    wcase_defaults(&rc[4], "S2-stuck");
    rc[4].fail_node = 1, rc[4].fail = FAIL_STUCK, rc[4].fail_w = K0 + 10;
    wcase_defaults(&rc[5], "S1-missing");
    rc[5].fail_node = 0, rc[5].fail = FAIL_MISSING, rc[5].fail_w = K0 + 10;
    printf("# robustness (SNR 20): drift1 = the daily mean wanders 1 degC a day; hotspell = "
           "commissioning under a 10 +- 2 degC overcast sky, then over the next day the weather "
           "turns to 20 +- 8 degC (the scour on the day after); lag+-50%% = member lags and gains "
           "x1.5 / x0.5; S2-stuck / S1-missing = that node's temperature frozen at its last "
           "reading / unknown from 10 windows after commissioning\n");
    for (int i = 0; i < 6; i++) {
        struct hres h[MAXVAR];
        if (run_healthy(&s, &sf, &rc[i], 0, hruns, days, 100 + (uint64_t)i, h) < 0)
            return 1;
        print_healthy(rc[i].name, "SNR20", h, days, hruns);
        for (int di = 1; di <= 2; di++) {
            struct dres d[MAXVAR];
            if (run_detection(&s, &sf, &rc[i], 0, di, druns, 200 + (uint64_t)(i * 4 + di), d) < 0)
                return 1;
            print_detection(rc[i].name, "SNR20", dep_m[di], d);
        }
        fflush(stdout);
    }
    struct timespec c1;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
    double cpu = (double)(c1.tv_sec - c0.tv_sec) + 1e-9 * (double)(c1.tv_nsec - c0.tv_nsec);
    printf("runtime: %.1f s wall in total (surface %.1f s, pools %.1f s wall / %.1f s cpu, runs "
           "%.1f s); main process %.1f s cpu\n",
           now_s() - t0, t1 - t0, t2 - t1, pool_cpu, now_s() - t2, cpu);
    return ok ? 0 : 1;
}
