/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The detection studies' common part (included by bench_all_detection.c and, through it or
 * directly, by the other bench_all_* studies; not a program of its own): the simulator set-up,
 * the sensors' noise and quantiser, the daemon's segment analysis, the segment-pool records and
 * their worker processes, the progress line, the pools' statistics, the Monte Carlo draws and
 * the Wilson interval. The method is described in bench_all_detection.c and DETECTION.md. */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "daemon/lib/scd_config.h"
#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_pipeline.h"
#include "drivers/drv_proto.h"
#include "dsp/dsp_segment.h"
#include "sim/sim_dyn.h"
#include "sim/sim_load.h"
#include "sim/sim_model.h"
#include "sim/sim_noise.h"
#include "sim/sim_progress.h"
#include "sim/sim_run.h"

#define FS        100.0
#define SEG_N     10000 /* 100 s at 100 Hz */
#define SEG_PER_W 10
#define WARMUP_S  50.0
#define NLEV      3    /* noise levels */
#define NEST      3    /* MSR estimators */
static int NMODES = 8; /* reduced modal truncation (checked in check_truncation; --modes) */
#define MAXSTATES 64
#define NCLS      SCD_DECISION_N_CLASSES
#define DAY_S     86400.0

static const double lev_snr[NLEV] = {0.0, 20.0, 10.0};
static const char *const lev_name[NLEV] = {"off", "SNR20", "SNR10"};
static const char *const est_name[NEST] = {"svd", "cross", "crossref"};
static const char *const est_abbr[NEST] = {"svd", "crs", "crf"};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- progress of the long phases (stderr; the tables go to stdout) ----------------------- */

static int show_progress; /* stderr is a terminal, or --progress; 0 with --quiet */
static struct sim_progress bar;
static const char *bar_phase;

static void bar_start(const char *phase, double total_s)
{
    bar_phase = phase;
    sim_progress_start(&bar, total_s, now_s());
}

static void bar_tick(double done_s)
{
    char line[SIM_PROGRESS_LINE_MAX];
    if (show_progress && sim_progress_line(&bar, done_s, now_s(), line, sizeof(line)) > 0)
        fprintf(stderr, "\rbench_all_detection: %s: %s", bar_phase, line);
}

/* done: the 100 % line; not done (a failure): the line stays where it got to */
static void bar_end(int done)
{
    if (done)
        bar_tick(bar.total_s);
    if (show_progress && bar.lines > 0)
        fputc('\n', stderr);
}

/* ---- segment estimates ------------------------------------------------------------------ */

struct est {
    float f;          /* Hz */
    float msr[NEST];  /* by estimator */
    unsigned char ok; /* dsp_segment valid */
};

enum state_kind { ST_DEPTH = 0, ST_TEMP, ST_MASK };

struct state {
    enum state_kind kind;
    double scour_m;
    double dt_deck; /* deck and pier offset from 10 degC; abutment columns 5/8 of it */
    int nseg;       /* pool size */
    size_t off;     /* first segment in the estimate array */
};

/* Shared between the worker processes (one anonymous shared mapping). */
struct shared {
    int next_job;
    int njobs;
    int fail;
    long segs_done; /* segments simulated and analysed (the progress line) */
    double cpu_s[8];
};

struct study {
    int quick, full, grid, jobs;
    int pool_cap; /* --pool-cap: at most this many segments per pool (0: no cap) */
    uint64_t seed;
    int runs;       /* detection runs per cell */
    int fa_runs;    /* healthy runs (each fa_windows monitoring windows) */
    int fa_windows; /* monitoring windows per healthy run */
    int det_windows;
    int chunk; /* segments per simulated record */
    double temp_step;
    double rms_ref[3];
    int nstates;
    struct state st[MAXSTATES];
    int healthy;              /* index of the healthy T0 state */
    int depth_idx[8], ndepth; /* detection depths */
    int temp_idx[40], ntemp;  /* temperature levels (index by level offset) */
    int temp_level0;          /* level of offset 0 in temp_idx */
    int mask_idx[4], nmask;
    size_t nseg_total;
    struct est *e; /* [nseg_total x NLEV], shared */
    struct shared *sh;
    const char *plot;
};

static struct est *est_at(const struct study *s, int state, int seg, int lev)
{
    return &s->e[(s->st[state].off + (size_t)seg) * NLEV + (size_t)lev];
}

static void state_temps(const struct state *st, struct sim_temps *t)
{
    sim_temps_t0(t);
    t->deck_c += st->dt_deck;
    t->pier_c += st->dt_deck;
    t->abutment_c += st->dt_deck * 5.0 / 8.0;
}

static uint64_t mix(uint64_t a, uint64_t b)
{
    uint64_t z = a * 0x9E3779B97F4A7C15ull + b + 0x632BE59BD9B4E019ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* The daemon's analysis: default config -> scd_pipeline_dsp_params; EFDD off (damping is not
 * used by the decision, and f / MSR do not depend on it). */
static struct dsp_segment *new_dsp(void)
{
    struct scd_config cfg;
    scd_config_defaults(&cfg);
    struct dsp_segment_params dp;
    scd_pipeline_dsp_params(&cfg, &dp);
    dp.efdd = 0;
    struct dsp_segment *s = NULL;
    return dsp_segment_new(&dp, &s) < 0 ? NULL : s;
}

/* What a node sends of clean[SEG_N x 3]: sensor noise (own stream, none if NULL), then the
 * CAN quantiser; into work[SEG_N x 3], m/s^2. */
static void sensor_output(struct sim_noise *noise, const double *clean, double *work)
{
    for (size_t i = 0; i < SEG_N; i++) {
        double x[3] = {clean[3 * i], clean[3 * i + 1], clean[3 * i + 2]};
        if (noise)
            sim_noise_apply(noise, x);
        int32_t raw[3];
        sim_quantize(x, 3, DRV_PROTO_SCALE_DEFAULT, raw, work + 3 * i);
    }
}

/* The FDD of work[SEG_N x 3] (NaN = missing) into an estimate. */
static void estimate(struct dsp_segment *dsp, const double *work, struct est *ret)
{
    struct dsp_segment_result r;
    dsp_segment_execute(dsp, work, NULL, &r);
    ret->ok = r.valid && isfinite(r.f_hz) && r.f_hz > 0 && isfinite(r.msr_svd) &&
              isfinite(r.msr_cross) && isfinite(r.msr_crossref);
    ret->f = (float)r.f_hz;
    ret->msr[0] = (float)r.msr_svd;
    ret->msr[1] = (float)r.msr_cross;
    ret->msr[2] = (float)r.msr_crossref;
}

/* Analyse clean[SEG_N x 3] at noise level lev: noise (own stream), quantise, FDD. */
static void analyse(struct dsp_segment *dsp, struct sim_noise *noise, const double *clean,
                    double *work, struct est *ret)
{
    sensor_output(noise, clean, work);
    estimate(dsp, work, ret);
}

/* What is done with each simulated 100 s segment of a record: clean[SEG_N x 3] is the response,
 * noise[NLEV] the record's sensor noise streams by level (noise[0] = NULL: off). */
typedef void (*segment_fn)(void *ctx, const struct study *s, int state, int seg,
                           const double *clean, struct sim_noise *const *noise);

struct levels_ctx {
    struct dsp_segment *dsp;
    double *work;
};

/* The detection study's use of a segment: analysed at every noise level. */
static void analyse_levels(void *ctx, const struct study *s, int state, int seg,
                           const double *clean, struct sim_noise *const *noise)
{
    const struct levels_ctx *c = ctx;
    for (int l = 0; l < NLEV; l++)
        analyse(c->dsp, noise[l], clean, c->work, est_at(s, state, seg, l));
}

/* The sink of a pool record (sim_run_exec with one segment per chunk): each segment given to
 * fn with the record's noise streams. */
struct record_sink {
    const struct study *s;
    int state, seg;
    struct sim_noise **noise; /* [NLEV], [0] NULL */
    segment_fn fn;
    void *ctx;
};

static int record_segment(void *ctx, const double *acc, long n, int warm)
{
    struct record_sink *r = ctx;
    if (warm)
        return 0;
    if (n != SEG_N)
        return -EINVAL;
    r->fn(r->ctx, r->s, r->state, r->seg, acc, r->noise);
    r->seg++;
    __atomic_add_fetch(&r->s->sh->segs_done, 1, __ATOMIC_RELAXED);
    return 0;
}

/* The record parameters of the study: ambient load, WARMUP_S discarded, nseg segments, one
 * segment per chunk. */
static void record_params(const struct sim_state *ss, int nseg, struct sim_run_params *ret)
{
    sim_run_params_default(ret);
    ret->start = *ss;
    ret->loads = SIM_LOAD_AMBIENT;
    ret->warmup_s = WARMUP_S;
    ret->duration_s = nseg * (SEG_N / FS);
    ret->chunk = SEG_N;
}

/* One record: state st, seed, warm-up, nseg segments, each given to fn. */
static int simulate_record(struct sim_model *model, const struct study *s, int state, int seg0,
                           int nseg, uint64_t seed, segment_fn fn, void *ctx)
{
    const struct state *st = &s->st[state];
    struct sim_state ss;
    sim_state_default(&ss);
    ss.scour_m = st->scour_m;
    state_temps(st, &ss.temp);
    int rc = sim_model_set_state(model, &ss);
    if (rc < 0)
        return rc;
    struct sim_dyn_params dp;
    sim_dyn_params_default(&dp);
    dp.method = SIM_METHOD_MODAL;
    dp.nmodes = NMODES;
    dp.seed = seed;
    struct sim_dyn *d = NULL;
    rc = sim_dyn_new(model, &dp, &d);
    if (rc < 0)
        return rc;
    /* the sensors' noise, calibrated once on the reference record (rms_reference) */
    struct sim_noise *noise[NLEV] = {NULL};
    for (int l = 1; l < NLEV && rc == 0; l++) {
        rc = sim_noise_new(3, lev_snr[l], mix(seed, 77 + (uint64_t)l), &noise[l]);
        if (rc == 0)
            rc = sim_noise_set_rms(noise[l], s->rms_ref);
    }
    struct sim_run_params rp;
    record_params(&ss, nseg, &rp);
    struct record_sink rs = {s, state, seg0, noise, fn, ctx};
    if (rc == 0)
        rc = sim_run_exec(d, &rp, record_segment, &rs, NULL);
    for (int l = 0; l < NLEV; l++)
        sim_noise_free(noise[l]);
    sim_dyn_free(d);
    return rc;
}

/* ---- the model checks --------------------------------------------------------------------- */

/* The sink of the reference record: its samples, in order. */
struct keep_sink {
    double *x; /* [n x 3] */
    long n;
};

static int keep_samples(void *ctx, const double *acc, long n, int warm)
{
    struct keep_sink *k = ctx;
    if (!warm) {
        memcpy(k->x + 3 * k->n, acc, sizeof(double) * 3 * (size_t)n);
        k->n += n;
    }
    return 0;
}

/* The noise calibration: clean RMS per channel of the healthy T0 bridge, full model
 * (Wilson-theta, all 675 DOFs), 300 s after the warm-up (sim_noise_measure). */
static int rms_reference(double ret[3])
{
    struct sim_model_params mp;
    sim_model_params_default(&mp);
    struct sim_model *m = NULL;
    int rc = sim_model_new(&mp, &m);
    if (rc < 0)
        return rc;
    struct sim_dyn_params dp;
    sim_dyn_params_default(&dp);
    dp.seed = 4242;
    struct sim_dyn *d = NULL;
    rc = sim_dyn_new(m, &dp, &d);
    long n = 30000; /* 300 s */
    struct keep_sink k = {malloc(sizeof(double) * 3 * (size_t)n), 0};
    if (rc == 0 && !k.x)
        rc = -ENOMEM;
    struct sim_run_params rp;
    sim_run_params_default(&rp);
    rp.warmup_s = WARMUP_S;
    rp.duration_s = n / FS;
    rp.chunk = n;
    if (rc == 0)
        rc = sim_run_exec(d, &rp, keep_samples, &k, NULL);
    if (rc == 0)
        rc = sim_noise_measure(k.x, k.n, 3, ret);
    free(k.x);
    sim_dyn_free(d);
    sim_model_free(m);
    return rc;
}

/* The sink of a model-check record: f and MSR (svd) of each noise-free segment. */
struct check_sink {
    struct dsp_segment *dsp;
    double *work;
    double *f, *msr; /* [3] */
    int g;
    double *sim_done; /* s simulated (the progress line) */
};

static int check_segment(void *ctx, const double *acc, long n, int warm)
{
    struct check_sink *c = ctx;
    if (warm) {
        bar_tick(*c->sim_done += (double)n / FS);
        return 0;
    }
    if (n != SEG_N || c->g >= 3)
        return -EINVAL;
    struct est e;
    analyse(c->dsp, NULL, acc, c->work, &e);
    c->f[c->g] = e.f;
    c->msr[c->g] = e.msr[0];
    c->g++;
    bar_tick(*c->sim_done += SEG_N / FS);
    return 0;
}

/* f and MSR of a few noise-free segments: modal with NMODES modes against modal with 32 (the
 * truncation error alone) and against direct Wilson-theta on the full model (truncation plus
 * the integrators' difference). Same seed = same ambient load in all three. */
static int check_truncation(int *ret_ok)
{
    struct sim_model_params mp;
    sim_model_params_default(&mp);
    struct sim_model *m = NULL;
    int rc = sim_model_new(&mp, &m);
    if (rc < 0)
        return rc;
    struct dsp_segment *dsp = new_dsp();
    double *work = malloc(sizeof(double) * 3 * SEG_N);
    if (!dsp || !work) {
        rc = -ENOMEM;
        goto out;
    }
    printf("# model check: reduced modal truncation (%d modes) vs 32 modes vs full Wilson-theta, "
           "noise off, 3 segments per depth\n",
           NMODES);
    printf("%-6s %-4s %10s %10s %10s %10s %10s %10s %11s %11s\n", "depth", "seg", "f_8", "f_32",
           "f_wil", "msr_8", "msr_32", "msr_wil", "dmsr8/32_%", "dmsr8/wil_%");
    double worst_f = 0, worst_m = 0, worst_fw = 0, worst_mw = 0;
    const double depths[2] = {0.0, 3.0};
    double f2[2][3][3], msr2[2][3][3]; /* [depth][method][segment] */
    fflush(stdout);                    /* the rows follow the progress line */
    bar_start("model check", 2 * 3 * (WARMUP_S + 3 * SEG_N / FS));
    double sim_done = 0;
    for (int di = 0; di < 2 && rc == 0; di++) {
        struct sim_state ss;
        sim_state_default(&ss);
        ss.scour_m = depths[di];
        rc = sim_model_set_state(m, &ss);
        double(*f)[3] = f2[di], (*msr)[3] = msr2[di];
        for (int meth = 0; meth < 3 && rc == 0; meth++) {
            struct sim_dyn_params dp;
            sim_dyn_params_default(&dp);
            dp.seed = 900 + (uint64_t)di;
            dp.method = meth == 2 ? SIM_METHOD_WILSON : SIM_METHOD_MODAL;
            dp.nmodes = meth == 0 ? NMODES : 32;
            struct sim_dyn *d = NULL;
            rc = sim_dyn_new(m, &dp, &d);
            if (rc < 0)
                break;
            struct sim_run_params rp;
            record_params(&ss, 3, &rp);
            struct check_sink ck = {dsp, work, f[meth], msr[meth], 0, &sim_done};
            rc = sim_run_exec(d, &rp, check_segment, &ck, NULL);
            sim_dyn_free(d);
        }
    }
    bar_end(rc == 0);
    for (int di = 0; di < 2 && rc == 0; di++) {
        double(*f)[3] = f2[di], (*msr)[3] = msr2[di];
        for (int g = 0; g < 3; g++) {
            double df = fabs(f[0][g] / f[1][g] - 1), dm = fabs(msr[0][g] / msr[1][g] - 1);
            double dfw = fabs(f[0][g] / f[2][g] - 1), dmw = fabs(msr[0][g] / msr[2][g] - 1);
            worst_f = fmax(worst_f, df), worst_m = fmax(worst_m, dm);
            worst_fw = fmax(worst_fw, dfw), worst_mw = fmax(worst_mw, dmw);
            printf("%-6.1f %-4d %10.5f %10.5f %10.5f %10.5f %10.5f %10.5f %11.3f %11.3f\n",
                   depths[di], g, f[0][g], f[1][g], f[2][g], msr[0][g], msr[1][g], msr[2][g],
                   100 * (msr[0][g] / msr[1][g] - 1), 100 * (msr[0][g] / msr[2][g] - 1));
        }
    }
    /* Tolerance: the truncation must move a segment's f and MSR by far less than their
     * segment scatter (COV 0.96 % and 3.8 % at SNR 20): 0.1 % and 0.5 % are < 1/7 of it. */
    *ret_ok = worst_f < 1e-3 && worst_m < 5e-3;
    printf("truncation %d vs 32 modes: worst |df/f| %.2e, |dMSR/MSR| %.2e (limits 1e-3, 5e-3) "
           "-> %s; vs full Wilson: %.2e, %.2e\n",
           NMODES, worst_f, worst_m, *ret_ok ? "ok" : "FAIL", worst_fw, worst_mw);
out:
    free(work);
    dsp_segment_free(dsp);
    sim_model_free(m);
    return rc;
}

/* ---- pool generation (worker processes) --------------------------------------------------- */

struct job {
    int state, seg0, nseg;
};

static int make_jobs(const struct study *s, struct job **ret)
{
    int n = 0;
    for (int i = 0; i < s->nstates; i++)
        n += (s->st[i].nseg + s->chunk - 1) / s->chunk;
    struct job *j = calloc((size_t)n, sizeof(*j));
    if (!j)
        return -ENOMEM;
    int k = 0;
    for (int i = 0; i < s->nstates; i++)
        for (int g = 0; g < s->st[i].nseg; g += s->chunk) {
            j[k].state = i;
            j[k].seg0 = g;
            j[k].nseg = s->st[i].nseg - g < s->chunk ? s->st[i].nseg - g : s->chunk;
            k++;
        }
    *ret = j;
    return n;
}

/* A worker's loop: simulates the records of the jobs it takes from s->sh (a model of its own),
 * each segment given to fn; its CPU time goes to s->sh->cpu_s[wid]. 0, or 1 on a failure. */
static int run_jobs(struct study *s, const struct job *jobs, int wid, segment_fn fn, void *ctx)
{
    struct sim_model_params mp;
    sim_model_params_default(&mp);
    struct sim_model *m = NULL;
    if (sim_model_new(&mp, &m) < 0)
        return 1;
    int status = 0;
    struct timespec c0, c1;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
    while (!status) {
        int j = __atomic_fetch_add(&s->sh->next_job, 1, __ATOMIC_SEQ_CST);
        if (j >= s->sh->njobs)
            break;
        const struct job *jb = &jobs[j];
        uint64_t seed = mix(s->seed, (uint64_t)jb->state * 100003u + (uint64_t)jb->seg0);
        if (simulate_record(m, s, jb->state, jb->seg0, jb->nseg, seed, fn, ctx) < 0)
            status = 1;
    }
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
    s->sh->cpu_s[wid & 7] =
        (double)(c1.tv_sec - c0.tv_sec) + 1e-9 * (double)(c1.tv_nsec - c0.tv_nsec);
    sim_model_free(m);
    return status;
}

static int worker(struct study *s, const struct job *jobs, int wid)
{
    struct dsp_segment *dsp = new_dsp();
    double *work = malloc(sizeof(double) * 3 * SEG_N);
    struct levels_ctx lc = {dsp, work};
    int status = (!dsp || !work) ? 1 : run_jobs(s, jobs, wid, analyse_levels, &lc);
    free(work);
    dsp_segment_free(dsp);
    return status;
}

/* A pool worker: takes jobs from s->sh until none is left; its exit status. */
typedef int (*worker_fn)(struct study *s, const struct job *jobs, int wid);

/* Runs s->jobs worker processes over the jobs of s's states. */
static int build_pools_with(struct study *s, worker_fn work)
{
    struct job *jobs = NULL;
    int nj = make_jobs(s, &jobs);
    if (nj < 0)
        return nj;
    s->sh->njobs = nj;
    s->sh->next_job = 0;
    fflush(stdout);
    pid_t pid[8];
    int nw = s->jobs < 1 ? 1 : s->jobs > 8 ? 8 : s->jobs, fail = 0;
    bar_start("segment pools", 100.0 * (double)s->nseg_total);
    for (int w = 0; w < nw; w++) {
        pid[w] = fork();
        if (pid[w] == 0)
            _exit(work(s, jobs, w));
        if (pid[w] < 0)
            fail = 1;
    }
    /* wait for the workers, showing their progress (100 s of response per segment) */
    for (int left = nw; left > 0;) {
        left = 0;
        for (int w = 0; w < nw; w++) {
            int st = 0;
            if (pid[w] <= 0)
                continue;
            pid_t r = waitpid(pid[w], &st, WNOHANG);
            if (r == 0) {
                left++;
                continue;
            }
            if (r < 0 || !WIFEXITED(st) || WEXITSTATUS(st))
                fail = 1;
            pid[w] = 0;
        }
        bar_tick(100.0 * (double)__atomic_load_n(&s->sh->segs_done, __ATOMIC_RELAXED));
        if (left > 0)
            nanosleep(&(struct timespec){.tv_sec = 0, .tv_nsec = 50000000}, NULL);
    }
    bar_end(!fail);
    free(jobs);
    return fail ? -EIO : nj;
}

static int build_pools(struct study *s)
{
    return build_pools_with(s, worker);
}

/* CPU seconds the workers of the last build_pools spent. */
static double pools_cpu_s(const struct study *s)
{
    double cpu = 0;
    for (int w = 0; w < 8; w++)
        cpu += s->sh->cpu_s[w];
    return cpu;
}

/* ---- pool statistics and the independence check --------------------------------------- */

struct mstats {
    double mean, cov;
    int n;
};

static struct mstats pool_stats(const struct study *s, int state, int lev, int est)
{
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int g = 0; g < s->st[state].nseg; g++) {
        const struct est *e = est_at(s, state, g, lev);
        if (!e->ok)
            continue;
        double v = est < 0 ? e->f : e->msr[est];
        sum += v, sum2 += v * v, n++;
    }
    struct mstats r = {0, 0, n};
    if (n > 1) {
        r.mean = sum / n;
        r.cov = sqrt(fmax(0, (sum2 - sum * sum / n) / (n - 1))) / fabs(r.mean);
    }
    return r;
}

/* Lag-1 correlation of consecutive segments of the same record (est -1: f). */
static double lag1(const struct study *s, int state, int lev, int est, int *ret_pairs)
{
    struct mstats ms = pool_stats(s, state, lev, est);
    double num = 0, den = 0;
    int pairs = 0;
    for (int g = 0; g < s->st[state].nseg; g++) {
        const struct est *e = est_at(s, state, g, lev);
        if (!e->ok)
            continue;
        double v = (est < 0 ? e->f : e->msr[est]) - ms.mean;
        den += v * v;
        if (g % s->chunk == 0 || g == 0)
            continue; /* first of a record: no predecessor in the same record */
        const struct est *p = est_at(s, state, g - 1, lev);
        if (!p->ok)
            continue;
        num += v * ((est < 0 ? p->f : p->msr[est]) - ms.mean);
        pairs++;
    }
    *ret_pairs = pairs;
    return den > 0 && pairs > 0 ? (num / pairs) / (den / ms.n) : NAN;
}

/* ---- Monte Carlo over the pools ----------------------------------------------------------- */

struct pool {
    int n;
    int *perm;
    int used;
};

struct mc {
    const struct study *s;
    int lev, est;
    struct pool pool[MAXSTATES];
    long reuse; /* a run exhausted a pool (never, with the sizes used; printed) */
    struct sim_rng rng;
    double f[SEG_PER_W], msr[SEG_PER_W];
    uint64_t seq;
};

static int mc_init(struct mc *mc, const struct study *s)
{
    memset(mc, 0, sizeof(*mc));
    mc->s = s;
    for (int i = 0; i < s->nstates; i++) {
        mc->pool[i].n = s->st[i].nseg;
        mc->pool[i].perm = malloc(sizeof(int) * (size_t)s->st[i].nseg);
        if (!mc->pool[i].perm)
            return -ENOMEM;
        for (int k = 0; k < s->st[i].nseg; k++)
            mc->pool[i].perm[k] = k;
    }
    return 0;
}

static void mc_fini(struct mc *mc)
{
    for (int i = 0; i < MAXSTATES; i++)
        free(mc->pool[i].perm);
}

static void mc_new_run(struct mc *mc, uint64_t stream)
{
    sim_rng_seed(&mc->rng, mc->s->seed ^ 0x5EEDull, stream);
    for (int i = 0; i < mc->s->nstates; i++)
        mc->pool[i].used = 0;
    mc->seq = 0;
}

/* Draw without replacement (partial Fisher-Yates on a persistent permutation). */
static const struct est *mc_draw(struct mc *mc, int state)
{
    struct pool *p = &mc->pool[state];
    if (p->used >= p->n) {
        mc->reuse++;
        p->used = 0;
    }
    int k = p->used + (int)(sim_rng_next(&mc->rng) % (uint64_t)(p->n - p->used));
    int t = p->perm[k];
    p->perm[k] = p->perm[p->used];
    p->perm[p->used++] = t;
    return est_at(mc->s, state, t, mc->lev);
}

/* One window; state_of(ctx, segment index within the run) gives each segment's pool. */
typedef int (*state_fn)(void *ctx, long seg);

static int mc_window(struct mc *mc, struct scd_decision *d, state_fn fn, void *ctx, long seg0,
                     struct scd_decision_result *r)
{
    size_t nv = 0;
    for (int g = 0; g < SEG_PER_W; g++) {
        const struct est *e = mc_draw(mc, fn(ctx, seg0 + g));
        if (!e->ok)
            continue;
        mc->f[nv] = e->f;
        mc->msr[nv] = e->msr[mc->est];
        nv++;
    }
    struct scd_decision_window w = {
        .seq = ++mc->seq,
        .f_hz = mc->f,
        .msr = mc->msr,
        .n_valid = nv,
        .n_invalid = SEG_PER_W - nv,
    };
    return scd_decision_step(d, &w, r);
}

static int scour_raised(const struct scd_decision_result *r)
{
    for (size_t i = 0; i < r->n_events; i++)
        if (r->events[i].type == SCD_DECISION_EV_RAISED && r->events[i].cls == SCD_DECISION_SCOUR)
            return 1;
    return 0;
}

/* Wilson score interval (95 %, z = 1.96) of a proportion p of n runs: the error bars. */
static void wilson(double p, int n, double *ret_lo, double *ret_hi)
{
    const double z = 1.96;
    double d = 1.0 + z * z / n, c = (p + z * z / (2.0 * n)) / d;
    double h = z * sqrt(p * (1.0 - p) / n + z * z / (4.0 * (double)n * n)) / d;
    *ret_lo = fmax(0.0, c - h);
    *ret_hi = fmin(1.0, c + h);
}

/* A state with a pool of nseg segments (at most --pool-cap); its index, -1 when full. */
static int add_state(struct study *s, enum state_kind k, double scour, double dt, int nseg)
{
    if (s->nstates >= MAXSTATES)
        return -1;
    struct state *st = &s->st[s->nstates];
    if (s->pool_cap > 0 && nseg > s->pool_cap)
        nseg = s->pool_cap;
    st->kind = k;
    st->scour_m = scour;
    st->dt_deck = dt;
    st->nseg = nseg;
    st->off = s->nseg_total;
    s->nseg_total += (size_t)nseg;
    return s->nstates++;
}
