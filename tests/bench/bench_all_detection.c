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

/* Wilson score interval (95 %, z = 1.96) of a proportion p of n runs: the error bars. */
static void wilson(double p, int n, double *ret_lo, double *ret_hi)
{
    const double z = 1.96;
    double d = 1.0 + z * z / n, c = (p + z * z / (2.0 * n)) / d;
    double h = z * sqrt(p * (1.0 - p) / n + z * z / (4.0 * (double)n * n)) / d;
    *ret_lo = fmax(0.0, c - h);
    *ret_hi = fmin(1.0, c + h);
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
