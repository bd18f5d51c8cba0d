/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Loss study (issue 14): what lost CAN frames do to f, the MSR and scour detection, and which
 * gap policy of the daemon keeps them closest to the lossless figures. It reuses the detection
 * study (bench_all_detection.c, included below: the same simulator set-up, segment pools, worker
 * processes, Monte Carlo over the pools and decision engine), and puts every segment through the
 * daemon's own aligner (scd_align: placement, gap interpolation, valid fraction) and analysis
 * (dsp_segment with the default config's parameters; Welch leaves out every block that holds a
 * missing sample), as scd_pipeline does.
 *
 * Each 100 s segment (SNR 20 sensor noise, quantised to the CAN scale) is sent as classic CAN
 * frames of 2 samples per node, 5 000 frames per node per segment, and frames are lost:
 *   random  each frame of each node on its own with probability r
 *   burst   the bus loses every node's frames for a burst of frame periods (geometric, mean 10
 *           periods = 0.2 s = 20 samples: EMI, error frames, a gateway stall), bursts starting
 *           at random so that the share of frames lost is r
 * at r = 1e-5, 1e-4, 1e-3, 1e-2, the same losses for every gap policy:
 *   old     max_gap_interp_samples 0, min_valid_fraction 1 (the defaults before issue 14)
 *   drop    no interpolation; Welch leaves out the blocks that touch a gap (min_valid_fraction
 *           0.5, the analysis needs half its blocks)
 *   iK      gaps of at most K samples interpolated (K = 4, 8, 16, 32), longer ones as drop
 * Reported per condition: share of segments with an estimate, bias (mean) and RMS of the
 * relative change of f and of the MSR (CROSS, the default estimator) against the lossless
 * estimate of the same segment, the share of 1000 s windows with at least min_window_segments
 * estimates (binomial over the segment share: losses are independent between segments), and
 * P(scour verdict within 2 windows) at 1.0 m against a healthy baseline, both lossy alike.
 *
 * Usage: bench_all_loss [--full] [--healthy N] [--scour N] [--runs N] [--jobs N] [--seed N]
 *                       [--quiet]
 *   (no option)  a quick run for `make bench`: 60 healthy and 40 segments at 1.0 m, 50
 *                detection runs (~10 s CPU; the figures scatter)
 *   --full       the figures of DETECTION.md: 300 + 300 segments, 200 runs (~45 s CPU) */
#define main detection_main
#include "tests/bench/bench_all_detection.c"
#undef main

#include "daemon/lib/scd_align.h"

#define LEV    1 /* SNR 20: the noise level of the study's goal */
#define NPAT   2
#define NRATE  4
#define NMETH  6
#define NCOND  (1 + NPAT * NRATE * NMETH) /* condition 0: lossless */
#define NFRAME (SEG_N / 2)                /* frames per node per segment */
#define BURST  10.0                       /* mean burst, frame periods */

static const char *const pat_name[NPAT] = {"random", "burst"};
static const double rate_val[NRATE] = {1e-5, 1e-4, 1e-3, 1e-2};
static const char *const meth_name[NMETH] = {"old", "drop", "i4", "i8", "i16", "i32"};
static const unsigned meth_interp[NMETH] = {0, 0, 4, 8, 16, 32};
static const double meth_minf[NMETH] = {1.0, 0.5, 0.5, 0.5, 0.5, 0.5};

static int cond_of(int pat, int rate, int meth)
{
    return 1 + (pat * NRATE + rate) * NMETH + meth;
}

/* Estimates: NCOND copies of the study's array (each [nseg_total x NLEV], level LEV used). */
static struct est *loss_e;

static struct est *cond_est(const struct study *s, int cond)
{
    return loss_e + (size_t)cond * s->nseg_total * NLEV;
}

/* Frames lost in one segment: lost[frame * 3 + node]; returns how many. */
static unsigned loss_mask(int pat, double r, uint64_t seed, unsigned char *lost)
{
    struct sim_rng rng;
    sim_rng_seed(&rng, seed, 0x1055);
    unsigned n = 0;
    if (pat == 0) {
        for (int k = 0; k < NFRAME * 3; k++)
            n += lost[k] = sim_rng_uniform(&rng) < r;
        return n;
    }
    /* two-state chain per frame period: a burst starts with q and ends with 1 / BURST; the
     * stationary share of periods in a burst is q BURST / (1 + q BURST) = r */
    double q = r / (BURST * (1.0 - r));
    int in = 0;
    for (int k = 0; k < NFRAME; k++) {
        in = in ? sim_rng_uniform(&rng) >= 1.0 / BURST : sim_rng_uniform(&rng) < q;
        for (int c = 0; c < 3; c++)
            n += lost[k * 3 + c] = (unsigned char)in;
    }
    return n;
}

struct loss_ctx {
    struct dsp_segment *dsp;
    struct scd_align *align[NMETH];
    double *work;
    unsigned char *lost;
    struct est *out; /* where the aligner's segment goes */
    long lost_frames[NPAT][NRATE];
};

static void on_aligned(void *ctx, const struct scd_segment *seg)
{
    struct loss_ctx *c = ctx;
    if (seg->valid)
        estimate(c->dsp, seg->x, c->out);
    else
        memset(c->out, 0, sizeof(*c->out));
}

/* The frames of work[SEG_N x 3] that were not lost, through aligner a, into *out. */
static void through_aligner(struct loss_ctx *c, struct scd_align *a, struct est *out)
{
    c->out = out;
    scd_align_reset(a);
    for (int k = 0; k < NFRAME; k++)
        for (unsigned ch = 0; ch < 3; ch++) {
            if (c->lost[k * 3 + ch])
                continue;
            double v[2] = {c->work[(2 * k) * 3 + ch], c->work[(2 * k + 1) * 3 + ch]};
            scd_align_put(a, ch, 2 * (uint64_t)k, v, 2);
        }
    scd_align_flush(a);
}

static void loss_segment(void *ctx, const struct study *s, int state, int seg, const double *clean,
                         struct sim_noise *const *noise)
{
    struct loss_ctx *c = ctx;
    sensor_output(noise[LEV], clean, c->work);
    size_t at = (s->st[state].off + (size_t)seg) * NLEV + LEV;
    estimate(c->dsp, c->work, cond_est(s, 0) + at);
    for (int p = 0; p < NPAT; p++)
        for (int r = 0; r < NRATE; r++) {
            uint64_t seed = mix(s->seed, ((uint64_t)state * 100003u + (uint64_t)seg) * 16 +
                                             (uint64_t)(p * NRATE + r));
            c->lost_frames[p][r] += loss_mask(p, rate_val[r], seed, c->lost);
            for (int m = 0; m < NMETH; m++)
                through_aligner(c, c->align[m], cond_est(s, cond_of(p, r, m)) + at);
        }
}

static struct shared_loss {
    long lost_frames[NPAT][NRATE];
} * lsh;

static int loss_worker(struct study *s, const struct job *jobs, int wid)
{
    static struct loss_ctx c;
    memset(&c, 0, sizeof(c));
    c.dsp = new_dsp();
    c.work = malloc(sizeof(double) * 3 * SEG_N);
    c.lost = malloc(NFRAME * 3);
    int status = (!c.dsp || !c.work || !c.lost) ? 1 : 0;
    for (int k = 0; k < NMETH && !status; k++) {
        struct scd_align_params ap = {
            .nch = 3,
            .seg_len = SEG_N,
            .seg_per_window = SEG_PER_W,
            .max_lag = 500,
            .max_interp = meth_interp[k],
            .min_valid_fraction = meth_minf[k],
            .on_segment = on_aligned,
            .ctx = &c,
        };
        status = scd_align_new(&ap, &c.align[k]) < 0;
    }
    if (!status)
        status = run_jobs(s, jobs, wid, loss_segment, &c);
    for (int p = 0; p < NPAT; p++)
        for (int r = 0; r < NRATE; r++)
            __atomic_add_fetch(&lsh->lost_frames[p][r], c.lost_frames[p][r], __ATOMIC_RELAXED);
    for (int k = 0; k < NMETH; k++)
        scd_align_free(c.align[k]);
    free(c.work);
    free(c.lost);
    dsp_segment_free(c.dsp);
    return status;
}

/* P(at least k of n segments valid) for independent segments valid with probability p. */
static double binom_tail(int n, int k, double p)
{
    double sum = 0;
    for (int i = k; i <= n; i++) {
        double c = 1;
        for (int j = 0; j < i; j++)
            c = c * (n - j) / (j + 1);
        sum += c * pow(p, i) * pow(1 - p, n - i);
    }
    return sum;
}

struct bias {
    double valid;             /* share of segments with an estimate */
    double f_mean, f_rms;     /* relative change of f against lossless, where both valid */
    double msr_mean, msr_rms; /* the same for the CROSS MSR */
    int n;                    /* segments valid in both */
};

static struct bias bias_of(const struct study *s, int state, int cond)
{
    struct bias b = {0};
    int ok = 0;
    double sf = 0, sf2 = 0, sm = 0, sm2 = 0;
    for (int g = 0; g < s->st[state].nseg; g++) {
        size_t at = (s->st[state].off + (size_t)g) * NLEV + LEV;
        const struct est *e0 = cond_est(s, 0) + at, *e = cond_est(s, cond) + at;
        ok += e->ok;
        if (!e->ok || !e0->ok)
            continue;
        double df = e->f / e0->f - 1, dm = e->msr[1] / e0->msr[1] - 1;
        sf += df, sf2 += df * df, sm += dm, sm2 += dm * dm, b.n++;
    }
    b.valid = (double)ok / s->st[state].nseg;
    if (b.n) {
        b.f_mean = sf / b.n, b.f_rms = sqrt(sf2 / b.n);
        b.msr_mean = sm / b.n, b.msr_rms = sqrt(sm2 / b.n);
    }
    return b;
}

static void report_cond(const struct study *base, const struct scd_decision_params *p, int target,
                        int cond, const char *pat, double rate, const char *meth)
{
    struct bias h = bias_of(base, base->healthy, cond), t = bias_of(base, target, cond);
    double vs = 0.5 * (h.valid + t.valid);
    double pw = binom_tail(SEG_PER_W, (int)p->min_valid_segments, vs);
    printf("%-7s %-7.0e %-5s | %6.3f %6.3f | %+8.4f %7.4f | %+8.4f %7.4f | %7.3f |", pat, rate,
           meth, h.valid, t.valid, 100 * h.f_mean, 100 * h.f_rms, 100 * h.msr_mean, 100 * h.msr_rms,
           pw);
    if (pw < 0.2) {
        printf("      -      - (windows invalid)\n");
        return;
    }
    struct study s = *base;
    s.e = cond_est(base, cond);
    struct mc mc;
    if (mc_init(&mc, &s) < 0)
        return;
    mc.est = 1; /* CROSS */
    mc.lev = LEV;
    struct det_res r;
    run_detection(&mc, p, target, 7000 + (uint64_t)cond, &r);
    printf(" %6.3f %6.3f\n", r.p_within[1], r.p_alert[1]);
    mc_fini(&mc);
}

int main(int argc, char **argv)
{
    static struct study s;
    s.jobs = 2;
    s.seed = 2026;
    int n_h = 60, n_s = 40, quiet = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--full"))
            n_h = 300, n_s = 300, s.runs = 200;
        else if (!strcmp(argv[i], "--healthy") && i + 1 < argc)
            n_h = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--scour") && i + 1 < argc)
            n_s = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--runs") && i + 1 < argc)
            s.runs = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--jobs") && i + 1 < argc)
            s.jobs = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--seed") && i + 1 < argc)
            s.seed = strtoull(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--quiet"))
            quiet = 1;
        else {
            fprintf(stderr, "usage: bench_all_loss [--full] [--healthy N] [--scour N] [--runs N] "
                            "[--jobs N] [--seed N] [--quiet]\n");
            return 2;
        }
    }
    if (n_h < 60 || n_s < 40) {
        fprintf(stderr, "bench_all_loss: need at least 60 healthy and 40 scoured segments\n");
        return 2;
    }
    show_progress = !quiet && isatty(STDERR_FILENO);
    double t0 = now_s();
    if (!s.runs)
        s.runs = 50;
    s.det_windows = 4;
    s.chunk = 50;
    if (rms_reference(s.rms_ref) < 0)
        return 1;
    s.healthy = add_state(&s, ST_DEPTH, 0.0, 0.0, n_h);
    int target = add_state(&s, ST_DEPTH, 1.0, 0.0, n_s);
    s.sh = mmap(NULL, sizeof(struct shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1,
                0);
    lsh = mmap(NULL, sizeof(*lsh), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    loss_e = mmap(NULL, sizeof(struct est) * NLEV * s.nseg_total * NCOND, PROT_READ | PROT_WRITE,
                  MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (s.sh == MAP_FAILED || lsh == MAP_FAILED || loss_e == MAP_FAILED)
        return 1;
    memset(lsh, 0, sizeof(*lsh));
    s.e = cond_est(&s, 0);
    int nj = build_pools_with(&s, loss_worker);
    if (nj < 0) {
        fprintf(stderr, "bench_all_loss: pool generation failed\n");
        return 1;
    }
    double cpu = pools_cpu_s(&s);
    printf("# loss study: %d healthy + %d segments at 1.0 m (SNR 20, CROSS), each under %d loss "
           "conditions; %.1f s wall, %.1f s cpu over %d processes\n",
           n_h, n_s, NCOND - 1, now_s() - t0, cpu, s.jobs);
    printf("# frames lost per condition (of %ld per pattern and rate):",
           (long)s.nseg_total * NFRAME * 3);
    for (int p = 0; p < NPAT; p++)
        for (int r = 0; r < NRATE; r++)
            printf(" %s/%.0e %ld", pat_name[p], rate_val[r], lsh->lost_frames[p][r]);
    printf("\n");

    struct scd_decision_params dp;
    scd_pipeline_decision_defaults(&dp);
    struct bias h0 = bias_of(&s, s.healthy, 0), t0b = bias_of(&s, target, 0);
    printf("# seg_ok = share of segments with an estimate (healthy, 1.0 m); df, dmsr = mean and "
           "RMS of the relative change against the lossless estimate of the same healthy segment "
           "(%%); win_ok = share of windows with >= %u estimates; P2 = P(scour verdict within 2 "
           "windows), A2 = P(scour alert by window 2), 1.0 m, %d runs\n",
           dp.min_valid_segments, s.runs);
    printf("%-7s %-7s %-5s | %-13s | %-16s | %-16s | %-7s | %6s %6s\n", "pattern", "rate", "gaps",
           "seg_ok h/1m", "df% mean rms", "dmsr% mean rms", "win_ok", "P2", "A2");
    printf("%-7s %-7s %-5s | %6.3f %6.3f | %+8.4f %7.4f | %+8.4f %7.4f | %7.3f |", "none", "0", "-",
           h0.valid, t0b.valid, 0.0, 0.0, 0.0, 0.0,
           binom_tail(SEG_PER_W, (int)dp.min_valid_segments, 0.5 * (h0.valid + t0b.valid)));
    {
        struct mc mc;
        if (mc_init(&mc, &s) == 0) {
            mc.est = 1;
            mc.lev = LEV;
            struct det_res r;
            run_detection(&mc, &dp, target, 7000, &r);
            printf(" %6.3f %6.3f\n", r.p_within[1], r.p_alert[1]);
            mc_fini(&mc);
        }
    }
    for (int p = 0; p < NPAT; p++)
        for (int r = 0; r < NRATE; r++)
            for (int m = 0; m < NMETH; m++)
                report_cond(&s, &dp, target, cond_of(p, r, m), pat_name[p], rate_val[r],
                            meth_name[m]);
    printf("total: %.1f s\n", now_s() - t0);
    return 0;
}
