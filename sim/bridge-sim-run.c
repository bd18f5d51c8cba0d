/* bridge-sim run: model -> response (sim_dyn) -> sensor noise -> CSV / candump / SocketCAN.
 * Output is streamed: memory does not grow with the duration (the only buffer is the SNR
 * calibration window, 100 s by default).
 *
 * Long runs: a progress line on stderr when it is a terminal (sim_progress), and SIGINT/SIGTERM
 * end the run between two samples: the handler only records the signal, the sample loop sees
 * it, the outputs are flushed and closed whole, and the exit status is 128 + the signal. */
#include "sim/bridge-sim-run.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include "drivers/drv_candump.h"
#include "drivers/drv_cantx.h"
#include "sim/sim_dyn.h"
#include "sim/sim_noise.h"
#include "sim/sim_output.h"
#include "sim/sim_progress.h"
#include "sim/sim_scenario.h"

#define EXIT_FAIL   1
#define EXIT_USAGE  2
#define CHUNK       256
#define RUN_STOPPED 1  /* advance/push: a signal asked the run to end */
#define TICK        16 /* samples between two looks at the clock for the progress line */

static const char run_usage[] =
    "usage: bridge-sim run [OPTIONS]\n"
    "\n"
    "Accelerations at S1, S2, S3 (m/s^2) for a load case or a scenario, streamed to CSV, a\n"
    "candump log (CAN protocol v1) or a SocketCAN interface.\n"
    "\n"
    "load case (ignored where a scenario says otherwise):\n"
    "  --duration S          seconds (default 1000; with --load truck: until the truck has\n"
    "                        left plus 40 s of free vibration)\n"
    "  --scour M             pier scour depth, m, on the 0.5 m mesh (default 0)\n"
    "  --temperature SPEC    T0, Tk or member=degC,... (deck, pier, abutment, piles, all)\n"
    "  --load L              ambient (default), truck or both\n"
    "  --seed N              run seed: ambient streams, road profile, sensor noise (default 1)\n"
    "  --scenario FILE       a timeline of states and loads (format: bridge-sim(1))\n"
    "model and integration:\n"
    "  --span M              span length, m (default 25)\n"
    "  --method M            wilson (direct Wilson-theta, default) or modal\n"
    "  --modes N             modal: modes kept (default 32, at most 32)\n"
    "  --modal-load L        modal: exact (default; the per-DOF ambient streams projected, the\n"
    "                        same record as wilson) or equivalent (modal forces drawn with the\n"
    "                        same covariance: statistically identical, faster)\n"
    "  --fs HZ               output rate (default 100)\n"
    "  --substeps N          integration steps per output sample (default 1)\n"
    "  --theta X             Wilson theta (default 1.4)\n"
    "  --warmup S            simulate S seconds first and discard them (default 0)\n"
    "sensors:\n"
    "  --snr X               sensor noise: noise RMS = clean RMS / X per channel (20 = 5 %);\n"
    "                        0 = none (default)\n"
    "  --noise-window S      clean RMS measured over the first S seconds (default 100)\n"
    "  --scale LSB           CAN scale, m/s^2 per LSB (default 1e-5)\n"
    "  --quantize            CSV values quantised to the CAN scale too\n"
    "outputs (at least one):\n"
    "  --csv FILE|-          t_s,s1_ms2,s2_ms2,s3_ms2 lines\n"
    "  --candump FILE|-      candump log lines, protocol v1 frames\n"
    "  --can IFACE           live frames to a SocketCAN interface\n"
    "  --speed X|max         --can pacing: X times real time (default 1), max = no pacing\n"
    "  --iface-name NAME     interface name written in candump lines (default vcan0)\n"
    "  --fd N                CAN FD frames of N samples (2, 4, 5, 6, 9, 14, 20; default classic)\n"
    "  --start-epoch S       candump time of t = 0, s since 1970 (default 1767225600)\n"
    "  --json                a JSON summary at the end (stdout, or stderr when stdout\n"
    "                        carries data; fields in bridge-sim(1))\n"
    "  --progress            a progress line on stderr even when it is not a terminal\n"
    "  --quiet               no progress line (default: one when stderr is a terminal)\n"
    "  -h, --help            this text\n"
    "\n"
    "SIGINT or SIGTERM ends the run after the current sample: the outputs end with a complete\n"
    "line, stderr says how far the run got, and the exit status is 128 + the signal number\n"
    "(130, 143). Exit status otherwise: 0 done, 1 a failure while running, 2 bad usage.\n";

struct run_opts {
    double duration_s;
    int have_duration;
    const char *scenario;
    struct sim_state state;
    unsigned loads;
    unsigned long long seed;
    double snr, noise_window_s, scale;
    int quantize;
    struct sim_model_params mp;
    struct sim_dyn_params dp;
    double warmup_s;
    const char *csv, *candump, *can, *iface_name;
    double speed;
    unsigned per_frame;
    double epoch_s;
    int json;
    int progress; /* 1 forced (--progress), -1 off (--quiet), 0 when stderr is a terminal */
};

static int num(const char *s, double *ret)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(v))
        return -EINVAL;
    *ret = v;
    return 0;
}

static int bad(const char *opt, const char *val, const char *why)
{
    fprintf(stderr, "bridge-sim run: %s '%s': %s\n", opt, val, why);
    return -EINVAL;
}

static int parse(int argc, char **argv, struct run_opts *o)
{
    enum {
        O_DUR = 1000,
        O_SCN,
        O_SCOUR,
        O_TEMP,
        O_LOAD,
        O_SEED,
        O_SNR,
        O_NWIN,
        O_SCALE,
        O_QUANT,
        O_SPAN,
        O_METHOD,
        O_MODES,
        O_FS,
        O_SUB,
        O_THETA,
        O_WARM,
        O_CSV,
        O_CANDUMP,
        O_CAN,
        O_SPEED,
        O_IFNAME,
        O_FD,
        O_EPOCH,
        O_JSON,
        O_HELP,
        O_MLOAD,
        O_PROGRESS,
        O_QUIET
    };
    static const struct option lo[] = {
        {"duration", required_argument, NULL, O_DUR},
        {"scenario", required_argument, NULL, O_SCN},
        {"scour", required_argument, NULL, O_SCOUR},
        {"temperature", required_argument, NULL, O_TEMP},
        {"load", required_argument, NULL, O_LOAD},
        {"seed", required_argument, NULL, O_SEED},
        {"snr", required_argument, NULL, O_SNR},
        {"noise-window", required_argument, NULL, O_NWIN},
        {"scale", required_argument, NULL, O_SCALE},
        {"quantize", no_argument, NULL, O_QUANT},
        {"span", required_argument, NULL, O_SPAN},
        {"method", required_argument, NULL, O_METHOD},
        {"modes", required_argument, NULL, O_MODES},
        {"modal-load", required_argument, NULL, O_MLOAD},
        {"fs", required_argument, NULL, O_FS},
        {"substeps", required_argument, NULL, O_SUB},
        {"theta", required_argument, NULL, O_THETA},
        {"warmup", required_argument, NULL, O_WARM},
        {"csv", required_argument, NULL, O_CSV},
        {"candump", required_argument, NULL, O_CANDUMP},
        {"can", required_argument, NULL, O_CAN},
        {"speed", required_argument, NULL, O_SPEED},
        {"iface-name", required_argument, NULL, O_IFNAME},
        {"fd", required_argument, NULL, O_FD},
        {"start-epoch", required_argument, NULL, O_EPOCH},
        {"json", no_argument, NULL, O_JSON},
        {"progress", no_argument, NULL, O_PROGRESS},
        {"quiet", no_argument, NULL, O_QUIET},
        {"help", no_argument, NULL, O_HELP},
        {NULL, 0, NULL, 0},
    };
    sim_model_params_default(&o->mp);
    sim_dyn_params_default(&o->dp);
    sim_state_default(&o->state);
    o->duration_s = 1000;
    o->loads = SIM_LOAD_AMBIENT;
    o->seed = 1;
    o->noise_window_s = 100;
    o->scale = DRV_PROTO_SCALE_DEFAULT;
    o->speed = 1;
    o->iface_name = "vcan0";
    o->per_frame = DRV_PROTO_CLASSIC_N;
    o->epoch_s = 1767225600;
    const char *temp_spec = NULL;
    optind = 1;
    opterr = 0;
    int c;
    double v;
    while ((c = getopt_long(argc, argv, "h", lo, NULL)) != -1) {
        const char *a = optarg;
        switch (c) {
        case O_DUR:
            if (num(a, &v) < 0 || !(v > 0) || v > 1e8)
                return bad("--duration", a, "a positive number of seconds");
            o->duration_s = v, o->have_duration = 1;
            break;
        case O_SCN:
            o->scenario = a;
            break;
        case O_SCOUR:
            if (num(a, &v) < 0)
                return bad("--scour", a, "not a number");
            if (v < 0)
                return bad("--scour", a, "scour depth must not be negative");
            if (fabs(v / 0.5 - round(v / 0.5)) > 1e-9)
                return bad("--scour", a, "scour depth must be on the 0.5 m mesh");
            o->state.scour_m = v;
            break;
        case O_TEMP:
            temp_spec = a;
            break;
        case O_LOAD:
            if (!strcmp(a, "ambient"))
                o->loads = SIM_LOAD_AMBIENT;
            else if (!strcmp(a, "truck"))
                o->loads = SIM_LOAD_TRUCK;
            else if (!strcmp(a, "both"))
                o->loads = SIM_LOAD_AMBIENT | SIM_LOAD_TRUCK;
            else
                return bad("--load", a, "ambient, truck or both");
            break;
        case O_SEED: {
            char *end = NULL;
            errno = 0;
            o->seed = strtoull(a, &end, 10);
            if (errno || *end || end == a || a[0] == '-')
                return bad("--seed", a, "a non-negative integer");
            break;
        }
        case O_SNR:
            if (num(a, &v) < 0 || v < 0)
                return bad("--snr", a, "a non-negative number (0: no noise)");
            o->snr = v;
            break;
        case O_NWIN:
            if (num(a, &v) < 0 || !(v > 0) || v > 3600)
                return bad("--noise-window", a, "seconds, 0 < S <= 3600");
            o->noise_window_s = v;
            break;
        case O_SCALE:
            if (num(a, &v) < 0 || !(v > 0))
                return bad("--scale", a, "a positive number of m/s^2 per LSB");
            o->scale = v;
            break;
        case O_QUANT:
            o->quantize = 1;
            break;
        case O_SPAN:
            if (num(a, &v) < 0 || !(v > 0) || fabs(v - round(v)) > 1e-9 || v > 200)
                return bad("--span", a, "a whole number of metres");
            o->mp.span_m = v;
            break;
        case O_METHOD:
            if (!strcmp(a, "wilson"))
                o->dp.method = SIM_METHOD_WILSON;
            else if (!strcmp(a, "modal"))
                o->dp.method = SIM_METHOD_MODAL;
            else
                return bad("--method", a, "wilson or modal");
            break;
        case O_MODES:
            if (num(a, &v) < 0 || v < 1 || v > 32 || v != floor(v))
                return bad("--modes", a, "an integer 1 .. 32");
            o->dp.nmodes = (int)v;
            break;
        case O_MLOAD:
            if (!strcmp(a, "exact"))
                o->dp.modal_equivalent = 0;
            else if (!strcmp(a, "equivalent"))
                o->dp.modal_equivalent = 1;
            else
                return bad("--modal-load", a, "exact or equivalent");
            break;
        case O_FS:
            if (num(a, &v) < 0 || drv_proto_rate_code(v) < 0)
                return bad("--fs", a, "one of 10, 20, 25, 50, 100, 200, 250, 500, 1000 Hz");
            o->dp.fs = v;
            break;
        case O_SUB:
            if (num(a, &v) < 0 || v < 1 || v > 100 || v != floor(v))
                return bad("--substeps", a, "an integer 1 .. 100");
            o->dp.substeps = (int)v;
            break;
        case O_THETA:
            if (num(a, &v) < 0 || v < 1.37 || v > 3)
                return bad("--theta", a, "1.37 .. 3 (unconditionally stable)");
            o->dp.theta = v;
            break;
        case O_WARM:
            if (num(a, &v) < 0 || v < 0 || v > 1e6)
                return bad("--warmup", a, "seconds >= 0");
            o->warmup_s = v;
            break;
        case O_CSV:
            o->csv = a;
            break;
        case O_CANDUMP:
            o->candump = a;
            break;
        case O_CAN:
            o->can = a;
            break;
        case O_SPEED:
            if (!strcmp(a, "max"))
                o->speed = 0;
            else if (num(a, &v) < 0 || !(v > 0))
                return bad("--speed", a, "a positive factor of real time, or max");
            else
                o->speed = v;
            break;
        case O_IFNAME:
            if (!*a || strlen(a) >= 16 || strpbrk(a, " \t\n()#"))
                return bad("--iface-name", a, "1 .. 15 characters, no spaces");
            o->iface_name = a;
            break;
        case O_FD:
            if (num(a, &v) < 0 || v != floor(v) || v < 2 || drv_proto_fd_len((unsigned)v) < 0)
                return bad("--fd", a, "samples per FD frame: 2, 4, 5, 6, 9, 14 or 20");
            o->per_frame = (unsigned)v;
            break;
        case O_EPOCH:
            if (num(a, &v) < 0 || v < 0 || v > 1e11)
                return bad("--start-epoch", a, "seconds since 1970");
            o->epoch_s = v;
            break;
        case O_JSON:
            o->json = 1;
            break;
        case O_PROGRESS:
            o->progress = 1;
            break;
        case O_QUIET:
            o->progress = -1;
            break;
        case O_HELP:
        case 'h':
            fputs(run_usage, stdout);
            return 1;
        default:
            fprintf(stderr,
                    "bridge-sim run: unknown or incomplete option '%s' (see "
                    "bridge-sim run --help)\n",
                    argv[optind - 1]);
            return -EINVAL;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "bridge-sim run: unexpected argument '%s'\n", argv[optind]);
        return -EINVAL;
    }
    if (temp_spec) {
        struct sim_temps base = o->state.temp;
        if (sim_temps_parse(temp_spec, &base, &o->state.temp) < 0)
            return bad("--temperature", temp_spec,
                       "T0, Tk or member=degC,... (deck, pier, abutment, piles, all)");
    }
    if (!o->csv && !o->candump && !o->can) {
        fprintf(stderr, "bridge-sim run: no output: give --csv FILE|-, --candump FILE|- or "
                        "--can IFACE\n");
        return -EINVAL;
    }
    if (o->csv && o->candump && !strcmp(o->csv, "-") && !strcmp(o->candump, "-")) {
        fprintf(stderr, "bridge-sim run: --csv - and --candump - cannot both use stdout\n");
        return -EINVAL;
    }
    o->dp.seed = o->seed;
    return 0;
}

/* The running pipeline after the response: noise calibration buffer, noise, outputs. */
struct pipe {
    struct run_opts *o;
    FILE *csv;
    struct sim_framer *framer;
    struct sim_noise *noise;
    double *cal; /* [ncal x 3] clean samples held until the noise level is known */
    long ncal, ccal;
    int calibrated;
    long index; /* output sample index */
    double sum2[3];
    int err;
    long seen;                /* samples of response taken in (written or held for calibration) */
    double warm_s;            /* simulated warm-up seconds done before the output */
    struct sim_progress *bar; /* NULL: no progress line */
};

/* The signal that asks the run to end (0: none). The handler does nothing else. */
static volatile sig_atomic_t stop_signo;

static void on_stop_signal(int signo)
{
    stop_signo = signo;
}

/* SIGINT and SIGTERM end the run cleanly; a second one acts at once (SA_RESETHAND). A signal
 * ignored by the parent (a background job of a script, nohup) stays ignored. */
static void catch_stop_signals(void)
{
    static const int sigs[] = {SIGINT, SIGTERM};
    for (size_t i = 0; i < sizeof(sigs) / sizeof(sigs[0]); i++) {
        struct sigaction old, sa;
        if (sigaction(sigs[i], NULL, &old) == 0 && old.sa_handler == SIG_IGN)
            continue;
        memset(&sa, 0, sizeof(sa));
        sa.sa_handler = on_stop_signal;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_RESTART | SA_RESETHAND;
        sigaction(sigs[i], &sa, NULL);
    }
}

static double now_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* The progress line, if one is due: simulated seconds done = warm-up + response taken in. */
static void progress(struct pipe *p, int final)
{
    if (!p->bar)
        return;
    char line[SIM_PROGRESS_LINE_MAX];
    double done = final ? p->bar->total_s : p->warm_s + p->seen / p->o->dp.fs;
    if (sim_progress_line(p->bar, done, now_s(CLOCK_MONOTONIC), line, sizeof(line)) > 0)
        fprintf(stderr, "\rbridge-sim run: %s", line);
    if (final && p->bar->lines > 0)
        fputc('\n', stderr);
}

static int emit(struct pipe *p, const double clean[3])
{
    double x[3] = {clean[0], clean[1], clean[2]};
    sim_noise_apply(p->noise, x);
    double t = p->index / p->o->dp.fs;
    p->index++;
    if (p->csv) {
        double q[3];
        const double *row = x;
        if (p->o->quantize) {
            int32_t raw[3];
            if (sim_quantize(x, 3, p->o->scale, raw, q) < 0)
                return -EDOM;
            row = q;
        }
        if (sim_csv_row(p->csv, t, row) < 0)
            return -EIO;
    }
    if (p->framer) {
        int rc = sim_framer_push(p->framer, x, t);
        if (rc < 0)
            return rc;
    }
    return 0;
}

static int calibrate_and_flush(struct pipe *p)
{
    double rms[3];
    for (int c = 0; c < 3; c++)
        rms[c] = sim_rms(p->cal, p->ccal, 3, c);
    sim_noise_set_rms(p->noise, rms);
    p->calibrated = 1;
    for (long i = 0; i < p->ccal; i++) {
        int rc = emit(p, p->cal + 3 * i);
        if (rc < 0)
            return rc;
    }
    p->ccal = 0;
    return 0;
}

/* Returns 0, RUN_STOPPED (a signal came: samples from i on are dropped) or -errno. */
static int push(struct pipe *p, const double *acc, long n)
{
    for (long i = 0; i < n; i++) {
        if (stop_signo)
            return RUN_STOPPED;
        if (p->seen++ % TICK == 0)
            progress(p, 0);
        const double *a = acc + 3 * i;
        for (int c = 0; c < 3; c++)
            p->sum2[c] += a[c] * a[c];
        if (!p->calibrated) {
            memcpy(p->cal + 3 * p->ccal, a, 3 * sizeof(double));
            if (++p->ccal == p->ncal) {
                int rc = calibrate_and_flush(p);
                if (rc < 0)
                    return rc;
            }
            continue;
        }
        int rc = emit(p, a);
        if (rc < 0)
            return rc;
    }
    return 0;
}

struct runner {
    struct sim_dyn *dyn;
    struct pipe *pipe;
    double t_target; /* s of output requested so far (for rounding without drift) */
    long samples;    /* output samples produced */
    double acc[3 * CHUNK];
    long warm_left;
};

static int advance(struct runner *r, double seconds, double fs)
{
    r->t_target += seconds;
    long want = lround(r->t_target * fs) - r->samples;
    while (want > 0) {
        long n = want > CHUNK ? CHUNK : want;
        int rc = sim_dyn_advance(r->dyn, n, r->acc);
        if (rc < 0)
            return rc;
        rc = push(r->pipe, r->acc, n);
        if (rc != 0)
            return rc;
        r->samples += n;
        want -= n;
    }
    return 0;
}

static void interp_state(const struct sim_state *a, const struct sim_state *b, double f,
                         struct sim_state *ret)
{
    ret->scour_m = a->scour_m + f * (b->scour_m - a->scour_m);
    ret->scour_m = round(ret->scour_m / 0.5) * 0.5; /* scour ramps move in mesh steps */
    ret->temp.deck_c = a->temp.deck_c + f * (b->temp.deck_c - a->temp.deck_c);
    ret->temp.pier_c = a->temp.pier_c + f * (b->temp.pier_c - a->temp.pier_c);
    ret->temp.abutment_c = a->temp.abutment_c + f * (b->temp.abutment_c - a->temp.abutment_c);
    ret->temp.pile_c = a->temp.pile_c + f * (b->temp.pile_c - a->temp.pile_c);
}

static int set_state_line(struct sim_dyn *d, const struct sim_state *s, int line, long *changes)
{
    int rc = sim_dyn_set_state(d, s);
    if (rc < 0) {
        fprintf(stderr,
                "bridge-sim run: scenario line %d: state (scour %g m) rejected by the "
                "model: %s\n",
                line, s->scour_m, strerror(-rc));
        return rc;
    }
    (*changes)++;
    return 0;
}

/* Frame consumers of the framer: the drivers' candump writer and CAN transmitter. */
struct candump_out {
    FILE *f;
    const char *iface;
    double epoch_s;
};

static int candump_emit(void *ctx, const struct canfd_frame *fr, double t_s)
{
    const struct candump_out *c = ctx;
    return drv_candump_write(c->f, c->epoch_s + t_s, c->iface, fr);
}

static int can_emit(void *ctx, const struct canfd_frame *fr, double t_s)
{
    return drv_cantx_send(ctx, fr, t_s);
}

static void json_summary(FILE *f, const struct run_opts *o, struct runner *r, double f1,
                         long changes, int nseg, double wall, double cpu, const char *can_state)
{
    struct pipe *p = r->pipe;
    long samples = 0, sfr = 0, stfr = 0, clipped = 0;
    if (p->framer)
        sim_framer_counts(p->framer, &samples, &sfr, &stfr, &clipped);
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    int vmax;
    long vunc;
    sim_dyn_vbi_stats(r->dyn, &vmax, &vunc);
    long n = p->index;
    fprintf(f, "{\"command\": \"run\", \"method\": \"%s\", \"fs_hz\": %g, \"substeps\": %d, ",
            o->dp.method == SIM_METHOD_MODAL ? "modal" : "wilson", o->dp.fs, o->dp.substeps);
    if (o->dp.method == SIM_METHOD_MODAL)
        fprintf(f, "\"modes\": %d, \"modal_load\": \"%s\", ", o->dp.nmodes,
                o->dp.modal_equivalent ? "equivalent" : "exact");
    fprintf(f, "\"theta\": %g, \"samples\": %ld, \"duration_s\": %.6f, \"seed\": %llu, ",
            o->dp.theta, n, n / o->dp.fs, o->seed);
    fprintf(f, "\"scenario\": %s%s%s, \"segments\": %d, \"state_changes\": %ld, ",
            o->scenario ? "\"" : "", o->scenario ? o->scenario : "null", o->scenario ? "\"" : "",
            nseg, changes);
    fprintf(f, "\"f1_hz\": %.6f, \"snr\": %g, ", f1, o->snr);
    fprintf(f, "\"rms_ms2\": [%.6e, %.6e, %.6e], ", sqrt(p->sum2[0] / (n ? n : 1)),
            sqrt(p->sum2[1] / (n ? n : 1)), sqrt(p->sum2[2] / (n ? n : 1)));
    fprintf(f, "\"noise_sigma_ms2\": [%.6e, %.6e, %.6e], ", sim_noise_sigma(p->noise, 0),
            sim_noise_sigma(p->noise, 1), sim_noise_sigma(p->noise, 2));
    fprintf(f,
            "\"scale_ms2_per_lsb\": %g, \"frames_sample\": %ld, \"frames_status\": %ld, "
            "\"clipped\": %ld, ",
            o->scale, sfr, stfr, clipped);
    fprintf(f, "\"truck_left_s\": %.6f, \"vbi_max_iter\": %d, \"vbi_unconverged\": %ld, ",
            sim_dyn_truck_left_s(r->dyn), vmax, vunc);
    fprintf(f, "\"csv\": %s%s%s, \"candump\": %s%s%s, \"can\": %s%s%s, ", o->csv ? "\"" : "",
            o->csv ? o->csv : "null", o->csv ? "\"" : "", o->candump ? "\"" : "",
            o->candump ? o->candump : "null", o->candump ? "\"" : "", o->can ? "\"" : "",
            o->can ? can_state : "null", o->can ? "\"" : "");
    fprintf(f, "\"wall_s\": %.3f, \"cpu_s\": %.3f, \"max_rss_kib\": %ld}\n", wall, cpu,
            ru.ru_maxrss);
}

int bridge_sim_run(int argc, char **argv)
{
    struct run_opts o;
    memset(&o, 0, sizeof(o));
    int rc = parse(argc, argv, &o);
    if (rc == 1)
        return 0;
    if (rc < 0)
        return EXIT_USAGE;
    double wall0 = now_s(CLOCK_MONOTONIC), cpu0 = now_s(CLOCK_PROCESS_CPUTIME_ID);
    stop_signo = 0;
    catch_stop_signals();
    int status = EXIT_FAIL;
    struct sim_scenario *scn = NULL;
    struct sim_model *model = NULL;
    struct sim_dyn *dyn = NULL;
    struct sim_noise *noise = NULL;
    struct sim_framer *framer = NULL;
    FILE *csv = NULL, *cdf = NULL;
    struct drv_cantx *can = NULL;
    struct candump_out cds = {0};
    double *cal = NULL;
    struct pipe pipe;
    memset(&pipe, 0, sizeof(pipe));
    struct sim_progress bar;
    int stopped = 0;
    double dur = o.duration_s;
    long nw = 0;
    struct runner *run = calloc(1, sizeof(*run));
    if (!run)
        goto out;

    if (o.scenario) {
        char err[512];
        struct sim_scenario_limits lim;
        sim_scenario_limits_default(&lim);
        lim.max_scour_m = o.mp.pile_length_m;
        rc = sim_scenario_load(o.scenario, &o.state, &lim, &scn, err, sizeof(err));
        if (rc < 0) {
            fprintf(stderr, "bridge-sim run: scenario %s\n", err);
            status = EXIT_USAGE;
            goto out;
        }
    }
    rc = sim_model_new(&o.mp, &model);
    if (rc == 0)
        rc = sim_model_set_state(model, &o.state);
    if (rc < 0) {
        fprintf(stderr, "bridge-sim run: model: %s\n", strerror(-rc));
        status = rc == -EINVAL ? EXIT_USAGE : EXIT_FAIL;
        goto out;
    }
    rc = sim_dyn_new(model, &o.dp, &dyn);
    if (rc < 0) {
        fprintf(stderr, "bridge-sim run: integrator: %s\n", strerror(-rc));
        goto out;
    }
    /* f1 only for the summary: an eigen solve costs ~0.3 s */
    double f1 = o.json ? sim_dyn_f1_hz(dyn) : NAN;
    double fs = o.dp.fs;

    /* outputs */
    int stdout_data = 0;
    if (o.csv) {
        stdout_data |= !strcmp(o.csv, "-");
        csv = strcmp(o.csv, "-") ? fopen(o.csv, "w") : stdout;
        if (!csv) {
            fprintf(stderr, "bridge-sim run: --csv %s: %s\n", o.csv, strerror(errno));
            status = EXIT_USAGE;
            goto out;
        }
        if (sim_csv_header(csv) < 0)
            goto out;
    }
    struct sim_framer_params fp;
    sim_framer_params_default(&fp);
    fp.scale = o.scale;
    fp.fs = fs;
    fp.per_frame = o.per_frame;
    if (o.candump && o.can) {
        fprintf(stderr, "bridge-sim run: give --candump or --can, not both\n");
        status = EXIT_USAGE;
        goto out;
    }
    if (o.candump) {
        stdout_data |= !strcmp(o.candump, "-");
        cdf = strcmp(o.candump, "-") ? fopen(o.candump, "w") : stdout;
        if (!cdf) {
            fprintf(stderr, "bridge-sim run: --candump %s: %s\n", o.candump, strerror(errno));
            status = EXIT_USAGE;
            goto out;
        }
        cds.f = cdf;
        cds.iface = o.iface_name;
        cds.epoch_s = o.epoch_s;
        rc = sim_framer_new(&fp, candump_emit, &cds, &framer);
    } else if (o.can) {
        struct drv_cantx_params tp = {
            .iface = o.can, .fd = o.per_frame != DRV_PROTO_CLASSIC_N, .speed = o.speed};
        rc = drv_cantx_new(&tp, &can);
        if (rc == -EAFNOSUPPORT) {
            fprintf(stderr,
                    "bridge-sim run: --can %s: this kernel has no CAN support "
                    "(socket(AF_CAN) failed: %s); write a log with --candump FILE "
                    "instead, or run where the kernel has CAN (modprobe vcan)\n",
                    o.can, strerror(-rc));
            goto out;
        }
        if (rc < 0) {
            fprintf(stderr, "bridge-sim run: --can %s: %s\n", o.can,
                    rc == -ENODEV ? "no such CAN interface" : strerror(-rc));
            status = rc == -ENODEV ? EXIT_USAGE : EXIT_FAIL;
            goto out;
        }
        rc = sim_framer_new(&fp, can_emit, can, &framer);
    }
    if (rc < 0) {
        fprintf(stderr, "bridge-sim run: framer: %s\n", strerror(-rc));
        goto out;
    }

    /* noise: hold the first window to measure the clean RMS */
    rc = sim_noise_new(3, o.snr, o.seed, &noise);
    if (rc < 0)
        goto out;
    pipe.o = &o;
    pipe.csv = csv;
    pipe.framer = framer;
    pipe.noise = noise;
    if (o.snr > 0) {
        pipe.ncal = lround(o.noise_window_s * fs);
        cal = malloc(sizeof(double) * 3 * pipe.ncal);
        if (!cal)
            goto out;
        pipe.cal = cal;
    } else {
        pipe.calibrated = 1;
    }
    run->dyn = dyn;
    run->pipe = &pipe;

    /* the output's duration, for the progress line and the message on a signal */
    if (scn) {
        dur = scn->total_s;
    } else if ((o.loads & SIM_LOAD_TRUCK) && !o.have_duration) {
        const struct sim_truck_params *tp = &o.dp.truck;
        dur = (tp->approach_m + 2 * o.mp.span_m + tp->wheelbase_m) / tp->speed_mps + 40.0;
    }
    nw = lround(o.warmup_s * fs);
    /* automatic: stderr is a terminal, and stdout does not write data onto one */
    int tty = isatty(STDERR_FILENO) && !(stdout_data && isatty(STDOUT_FILENO));
    if (o.progress > 0 || (o.progress == 0 && tty)) {
        sim_progress_start(&bar, (double)nw / fs + dur, now_s(CLOCK_MONOTONIC));
        pipe.bar = &bar;
    }

    /* warm-up: simulated, not output */
    sim_dyn_set_load(dyn, o.loads & SIM_LOAD_AMBIENT);
    rc = 0;
    for (long k = 0; k < nw && rc == 0; k += CHUNK) {
        long n = nw - k > CHUNK ? CHUNK : nw - k;
        rc = stop_signo ? RUN_STOPPED : sim_dyn_advance(dyn, n, run->acc);
        pipe.warm_s = (double)(k + n) / fs;
        progress(&pipe, 0);
    }

    long changes = 0;
    int nseg = 0;
    if (rc != 0) {
        /* stopped (or failed) in the warm-up */
    } else if (!scn) {
        sim_dyn_set_load(dyn, o.loads);
        nseg = 1;
        rc = advance(run, dur, fs);
    } else {
        unsigned loads = o.loads;
        struct sim_state cur = o.state;
        for (int i = 0; i < scn->n && rc == 0; i++) {
            const struct sim_scn_event *e = &scn->ev[i];
            switch (e->kind) {
            case SIM_SCN_SEED:
                rc = sim_dyn_reseed(dyn, e->seed);
                break;
            case SIM_SCN_LOAD:
                loads = e->loads;
                rc = sim_dyn_set_load(dyn, loads & SIM_LOAD_AMBIENT);
                break;
            case SIM_SCN_STATE:
                rc = set_state_line(dyn, &e->state, e->line, &changes);
                cur = e->state;
                break;
            case SIM_SCN_RUN:
                nseg++;
                rc = sim_dyn_set_load(dyn, loads);
                if (rc == 0)
                    rc = advance(run, e->duration_s, fs);
                break;
            case SIM_SCN_RAMP: {
                nseg++;
                struct sim_state from = cur;
                rc = sim_dyn_set_load(dyn, loads);
                for (int k = 1; k <= e->nsteps && rc == 0; k++) {
                    struct sim_state s;
                    interp_state(&from, &e->state, (double)k / e->nsteps, &s);
                    rc = set_state_line(dyn, &s, e->line, &changes);
                    if (rc == 0)
                        rc = advance(run, e->duration_s / e->nsteps, fs);
                }
                cur = e->state;
                break;
            }
            }
        }
    }
    /* a signal: what was taken in is written out like the end of a shorter run */
    stopped = rc == RUN_STOPPED;
    if (stopped)
        rc = 0;
    if (rc == 0 && !pipe.calibrated)
        rc = calibrate_and_flush(&pipe); /* runs shorter than the noise window */
    if (rc == 0 && framer)
        rc = sim_framer_flush(framer);
    if (pipe.bar && rc == 0 && !stopped)
        progress(&pipe, 1); /* the 100 % line and its newline */
    else if (pipe.bar && pipe.bar->lines > 0)
        fputc('\n', stderr);
    pipe.bar = NULL;
    if (rc < 0) {
        fprintf(stderr, "bridge-sim run: %s\n", strerror(-rc));
        goto out;
    }
    if ((csv && fflush(csv) != 0) || (cdf && fflush(cdf) != 0)) {
        fprintf(stderr, "bridge-sim run: write error: %s\n", strerror(errno));
        goto out;
    }
    if (o.json) {
        double wall = now_s(CLOCK_MONOTONIC) - wall0, cpu = now_s(CLOCK_PROCESS_CPUTIME_ID) - cpu0;
        json_summary(stdout_data ? stderr : stdout, &o, run, f1, changes, nseg, wall, cpu, o.can);
    }
    status = 0;
out:
    if (csv && csv != stdout && fclose(csv) != 0 && status == 0) {
        fprintf(stderr, "bridge-sim run: --csv %s: %s\n", o.csv, strerror(errno));
        status = EXIT_FAIL;
    }
    if (cdf && cdf != stdout && fclose(cdf) != 0 && status == 0) {
        fprintf(stderr, "bridge-sim run: --candump %s: %s\n", o.candump, strerror(errno));
        status = EXIT_FAIL;
    }
    can = drv_cantx_free(can);
    if (status == 0 && stopped) { /* every output complete and closed */
        int sig = stop_signo;
        double t = pipe.index / fs;
        fprintf(stderr,
                "bridge-sim run: interrupted by %s at %.3f s of %g s (%.1f %%)%s; output ends "
                "with a complete %s\n",
                sig == SIGINT ? "SIGINT" : "SIGTERM", t, dur, 100.0 * t / dur,
                pipe.index == 0 && nw > 0 ? " (in the warm-up)" : "",
                o.can && !o.csv ? "frame" : "line");
        status = 128 + sig;
    }
    sim_framer_free(framer);
    sim_noise_free(noise);
    free(cal);
    free(run);
    sim_dyn_free(dyn);
    sim_model_free(model);
    sim_scenario_free(scn);
    return status;
}
