/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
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
#include <jansson.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include "drivers/drv_candump.h"
#include "drivers/drv_cantx.h"
#include "drivers/drv_text.h"
#include "sim/sim_bridge.h"
#include "sim/sim_dyn.h"
#include "sim/sim_noise.h"
#include "sim/sim_output.h"
#include "sim/sim_progress.h"
#include "sim/sim_run.h"
#include "sim/sim_scenario.h"
#include "sim/sim_thermo.h"
#include "sim/sim_weather.h"

#define EXIT_FAIL   1
#define EXIT_USAGE  64 /* EX_USAGE of <sysexits.h>, as scourd and scour-analyze */
#define RUN_STOPPED 1  /* the sink: a signal asked the run to end */
#define TICK        16 /* samples between two looks at the clock for the progress line */

static const char run_usage[] =
    "usage: bridge-sim run [OPTIONS]\n"
    "\n"
    "Accelerations at S1, S2, S3 (m/s^2) for a load case or a scenario, streamed to CSV, a\n"
    "candump log (CAN protocol v1) or a SocketCAN interface.\n"
    "\n"
    "load case (ignored where a scenario says otherwise):\n"
    "  --duration T          seconds, or a number with a unit s, min, h or d (1.5h, 2d;\n"
    "                        default 1000 s; with --load truck: until the truck has left\n"
    "                        plus 40 s of free vibration)\n"
    "  --scour M             pier scour depth, m, on the 0.5 m mesh (default 0)\n"
    "  --temperature SPEC    T0, Tk or member=degC,... (deck, pier, abutment, piles, all)\n"
    "  --load L              ambient (default), truck or both\n"
    "  --seed N              run seed: ambient streams, road profile, sensor noise\n"
    "                        (0 .. 2^63-1, default 1)\n"
    "  --scenario FILE       a timeline of states and loads (format: bridge-sim(1))\n"
    "  --weather SPEC        member temperatures follow a daily air cycle: key=value words\n"
    "                        (mean, amplitude, peak, drift, season, seed, every, ground,\n"
    "                        deck_lag ..., deck_gain ...; bridge-sim(1)); the scenario's\n"
    "                        starting weather\n"
    "model and integration:\n"
    "  --span M              span length, m (default 25)\n"
    "  --bridge FILE         bridge description file (instead of --span; bridge-sim(1))\n"
    "  --method M            wilson (direct Wilson-theta, default) or modal\n"
    "  --modes N             modal: modes kept (default 32, at most 32)\n"
    "  --modal-load L        modal: exact (default; the per-DOF ambient streams projected, the\n"
    "                        same record as wilson) or equivalent (modal forces drawn with the\n"
    "                        same covariance: statistically identical, faster)\n"
    "  --fs HZ               output rate (default 100)\n"
    "  --substeps N          integration steps per output sample (default 1)\n"
    "  --theta X             Wilson theta (default 1.4)\n"
    "  --warmup T            simulate T first and discard it (a duration; default 0)\n"
    "sensors:\n"
    "  --snr X               sensor noise: noise RMS = clean RMS / X per channel (20 = 5 %);\n"
    "                        0 = none (default)\n"
    "  --noise-window T      clean RMS measured over the first T (a duration; default 100 s)\n"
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
    "(130, 143). Exit status otherwise: 0 done, 1 a failure while running, 64 bad usage.\n";

struct run_opts {
    double duration_s;
    int have_duration;
    const char *scenario;
    struct sim_state state;
    unsigned loads;
    uint64_t seed;
    double snr, noise_window_s, scale;
    int quantize;
    struct sim_model_params mp;
    struct sim_dyn_params dp;
    double warmup_s;
    const char *csv, *candump, *can, *iface_name;
    double speed;
    int per_frame;
    double epoch_s;
    int json;
    int progress; /* 1 forced (--progress), -1 off (--quiet), 0 when stderr is a terminal */
    int have_weather;
    struct sim_weather_params weather;
};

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
    O_QUIET,
    O_BRIDGE,
    O_WEATHER
};

static const struct option run_longopts[] = {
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
    {"weather", required_argument, NULL, O_WEATHER},
    {"help", no_argument, NULL, O_HELP},
    {"bridge", required_argument, NULL, O_BRIDGE},
    {NULL, 0, NULL, 0},
};

static int bad(const char *opt, const char *val, const char *why)
{
    fprintf(stderr, "bridge-sim run: %s '%s': %s\n", opt, val, why);
    return -EINVAL;
}

/* ---- numeric options: one rule each, read by drivers/drv_text ---------------------------- */

enum num_kind { V_REAL, V_INT, V_DUR };

struct num_opt {
    int code;
    const char *name;
    enum num_kind kind;
    double min, max; /* inclusive, except min when min_open */
    int min_open;
    size_t off;             /* of a double (V_REAL, V_DUR) or an int (V_INT) in run_opts */
    int (*extra)(double v); /* NULL or a further rule */
    const char *why;
};

static int whole(double v)
{
    return fabs(v - round(v)) <= 1e-9;
}

static int rate_ok(double v)
{
    return drv_proto_rate_code(v) >= 0;
}

static int fd_ok(double v)
{
    return drv_proto_fd_len((unsigned)v) >= 0;
}

#define RO(f) offsetof(struct run_opts, f)
static const struct num_opt num_opts[] = {
    {O_DUR, "--duration", V_DUR, 0, 1e8, 1, RO(duration_s), NULL,
     "a positive duration of at most 1e8 s: seconds, or a number with a unit s, min, h or d"},
    {O_SNR, "--snr", V_REAL, 0, HUGE_VAL, 0, RO(snr), NULL, "a non-negative number (0: no noise)"},
    {O_NWIN, "--noise-window", V_DUR, 0, 3600, 1, RO(noise_window_s), NULL,
     "a duration, 0 < T <= 3600 s"},
    {O_SCALE, "--scale", V_REAL, 0, HUGE_VAL, 1, RO(scale), NULL,
     "a positive number of m/s^2 per LSB"},
    {O_SPAN, "--span", V_REAL, 0, 200, 1, RO(mp.span_m), whole, "a whole number of metres"},
    {O_MODES, "--modes", V_INT, 1, 32, 0, RO(dp.nmodes), NULL, "an integer 1 .. 32"},
    {O_FS, "--fs", V_REAL, 0, 1000, 1, RO(dp.fs), rate_ok,
     "one of 10, 20, 25, 50, 100, 200, 250, 500, 1000 Hz"},
    {O_SUB, "--substeps", V_INT, 1, 100, 0, RO(dp.substeps), NULL, "an integer 1 .. 100"},
    {O_THETA, "--theta", V_REAL, 1.37, 3, 0, RO(dp.theta), NULL,
     "1.37 .. 3 (unconditionally stable)"},
    {O_WARM, "--warmup", V_DUR, 0, 1e6, 0, RO(warmup_s), NULL, "a duration >= 0, at most 1e6 s"},
    {O_FD, "--fd", V_INT, 2, 20, 0, RO(per_frame), fd_ok,
     "samples per FD frame: 2, 4, 5, 6, 9, 14 or 20"},
    {O_EPOCH, "--start-epoch", V_REAL, 0, 1e11, 0, RO(epoch_s), NULL, "seconds since 1970"},
};

static const struct num_opt *num_opt_of(int code)
{
    for (size_t i = 0; i < sizeof(num_opts) / sizeof(num_opts[0]); i++)
        if (num_opts[i].code == code)
            return &num_opts[i];
    return NULL;
}

static int parse_num(struct run_opts *o, const struct num_opt *n, const char *a)
{
    double v = 0;
    long long iv = 0;
    int rc = n->kind == V_DUR   ? drv_text_duration(a, &v)
             : n->kind == V_INT ? drv_text_int(a, (long long)n->min, (long long)n->max, &iv)
                                : drv_text_double(a, &v);
    if (n->kind == V_INT)
        v = (double)iv;
    if (rc < 0 || (n->min_open ? !(v > n->min) : v < n->min) || v > n->max ||
        (n->extra && !n->extra(v)))
        return bad(n->name, a, n->why);
    char *field = (char *)o + n->off;
    if (n->kind == V_INT)
        *(int *)(void *)field = (int)iv;
    else
        *(double *)(void *)field = v;
    if (n->code == O_DUR)
        o->have_duration = 1;
    return 0;
}

/* ---- the other options ------------------------------------------------------------------- */

static int parse_scour(struct run_opts *o, const char *a)
{
    double v;
    if (drv_text_double(a, &v) < 0)
        return bad("--scour", a, "not a number");
    if (v < 0)
        return bad("--scour", a, "scour depth must not be negative");
    if (!whole(v / o->mp.elem_len_m))
        return bad("--scour", a, "scour depth must be on the 0.5 m mesh");
    o->state.scour_m = v;
    return 0;
}

static int parse_word(struct run_opts *o, int c, const char *a)
{
    switch (c) {
    case O_LOAD:
        if (!strcmp(a, "ambient") || !strcmp(a, "truck") || !strcmp(a, "both")) {
            o->loads = a[0] == 'a'   ? SIM_LOAD_AMBIENT
                       : a[0] == 't' ? SIM_LOAD_TRUCK
                                     : SIM_LOAD_AMBIENT | SIM_LOAD_TRUCK;
            return 0;
        }
        return bad("--load", a, "ambient, truck or both");
    case O_METHOD:
        if (strcmp(a, "wilson") && strcmp(a, "modal"))
            return bad("--method", a, "wilson or modal");
        o->dp.method = !strcmp(a, "modal") ? SIM_METHOD_MODAL : SIM_METHOD_WILSON;
        return 0;
    case O_MLOAD:
        if (strcmp(a, "exact") && strcmp(a, "equivalent"))
            return bad("--modal-load", a, "exact or equivalent");
        o->dp.modal_equivalent = !strcmp(a, "equivalent");
        return 0;
    case O_SEED:
        if (drv_text_u64(a, INT64_MAX, &o->seed) < 0)
            return bad("--seed", a, "an integer 0 .. 2^63-1");
        return 0;
    case O_SPEED:
        if (!strcmp(a, "max")) {
            o->speed = 0;
            return 0;
        }
        if (drv_text_double(a, &o->speed) < 0 || !(o->speed > 0))
            return bad("--speed", a, "a positive factor of real time, or max");
        return 0;
    case O_IFNAME:
        if (!*a || strlen(a) >= 16 || strpbrk(a, " \t\n()#"))
            return bad("--iface-name", a, "1 .. 15 characters, no spaces");
        o->iface_name = a;
        return 0;
    }
    return -EINVAL;
}

static int parse_flag_or_path(struct run_opts *o, int c, const char *a)
{
    switch (c) {
    case O_SCN:
        o->scenario = a;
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
    case O_QUANT:
        o->quantize = 1;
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
    default:
        return parse_word(o, c, a);
    }
    return 0;
}

static void run_opts_default(struct run_opts *o)
{
    memset(o, 0, sizeof(*o));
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
}

/* What the options say together. */
static int check_opts(struct run_opts *o, const char *temp_spec)
{
    if (temp_spec) {
        struct sim_temps base = o->state.temp;
        if (sim_temps_parse(temp_spec, &base, &o->state.temp) < 0)
            return bad("--temperature", temp_spec,
                       "T0, Tk or member=degC,... (deck, pier, abutment, piles, all)");
    }
    if (temp_spec && o->have_weather) {
        fprintf(stderr, "bridge-sim run: give --temperature or --weather, not both (the weather "
                        "sets the temperatures)\n");
        return -EINVAL;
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
    if (o->candump && o->can) {
        fprintf(stderr, "bridge-sim run: give --candump or --can, not both\n");
        return -EINVAL;
    }
    o->dp.seed = o->seed;
    return 0;
}

/* 0, 1 (--help printed) or -EINVAL (message printed). */
static int parse(int argc, char **argv, struct run_opts *o)
{
    run_opts_default(o);
    const char *temp_spec = NULL, *bridge_path = NULL;
    int have_span = 0;
    optind = 1;
    opterr = 0;
    int c;
    while ((c = getopt_long(argc, argv, "h", run_longopts, NULL)) != -1) {
        have_span |= c == O_SPAN;
        const struct num_opt *n = num_opt_of(c);
        int rc;
        if (c == O_HELP || c == 'h') {
            fputs(run_usage, stdout);
            return 1;
        } else if (c == O_TEMP) {
            temp_spec = optarg;
            rc = 0;
        } else if (c == O_BRIDGE) {
            bridge_path = optarg;
            rc = 0;
        } else if (c == O_SCOUR) {
            rc = parse_scour(o, optarg);
        } else if (c == O_WEATHER) {
            char err[256];
            rc = sim_weather_parse(optarg, NULL, &o->weather, err, sizeof(err));
            if (rc < 0)
                fprintf(stderr, "bridge-sim run: --weather '%s': %s\n", optarg, err);
            o->have_weather = rc == 0;
        } else if (n) {
            rc = parse_num(o, n, optarg);
        } else if (c >= O_DUR && c <= O_QUIET) {
            rc = parse_flag_or_path(o, c, optarg);
        } else {
            fprintf(stderr,
                    "bridge-sim run: unknown or incomplete option '%s' (see "
                    "bridge-sim run --help)\n",
                    argv[optind - 1]);
            return -EINVAL;
        }
        if (rc < 0)
            return rc;
    }
    if (optind < argc) {
        fprintf(stderr, "bridge-sim run: unexpected argument '%s'\n", argv[optind]);
        return -EINVAL;
    }
    if (bridge_path) { /* sim/sim_bridge.h: the model's parameters from the file */
        struct sim_bridge b;
        char err[512];
        if (have_span) {
            fprintf(stderr,
                    "bridge-sim run: --span and --bridge: the bridge file sets the spans\n");
            return -EINVAL;
        }
        if (sim_bridge_read(bridge_path, &b, err, sizeof(err)) < 0) {
            fprintf(stderr, "bridge-sim run: %s\n", err);
            return -EINVAL;
        }
        o->mp = b.p;
    }
    return check_opts(o, temp_spec);
}

/* ---- signals and the clock --------------------------------------------------------------- */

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

/* ---- the outputs ------------------------------------------------------------------------- */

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

struct outputs {
    FILE *csv, *cdf;
    struct candump_out cds;
    struct drv_cantx *can;
    struct sim_framer *framer;
    int stdout_data; /* --csv - or --candump -: stdout carries data */
};

/* "-" is stdout. 0 or EXIT_USAGE (message printed). */
static int open_file(const char *opt, const char *path, FILE **ret, int *stdout_data)
{
    *stdout_data |= !strcmp(path, "-");
    *ret = strcmp(path, "-") ? fopen(path, "w") : stdout;
    if (!*ret) {
        fprintf(stderr, "bridge-sim run: %s %s: %s\n", opt, path, strerror(errno));
        return EXIT_USAGE;
    }
    return 0;
}

static int open_can(const struct run_opts *o, struct outputs *out)
{
    struct drv_cantx_params tp = {
        .iface = o->can, .fd = o->per_frame != DRV_PROTO_CLASSIC_N, .speed = o->speed};
    int rc = drv_cantx_new(&tp, &out->can);
    if (rc == -EAFNOSUPPORT) {
        fprintf(stderr,
                "bridge-sim run: --can %s: this kernel has no CAN support "
                "(socket(AF_CAN) failed: %s); write a log with --candump FILE "
                "instead, or run where the kernel has CAN (modprobe vcan)\n",
                o->can, strerror(-rc));
        return EXIT_FAIL;
    }
    if (rc < 0) {
        fprintf(stderr, "bridge-sim run: --can %s: %s\n", o->can,
                rc == -ENODEV ? "no such CAN interface" : strerror(-rc));
        return rc == -ENODEV ? EXIT_USAGE : EXIT_FAIL;
    }
    return 0;
}

/* 0 or the exit status (message printed). */
static int open_outputs(const struct run_opts *o, struct outputs *out)
{
    int st = 0, rc = 0;
    if (o->csv) {
        st = open_file("--csv", o->csv, &out->csv, &out->stdout_data);
        if (st == 0 && sim_csv_header(out->csv) < 0)
            st = EXIT_FAIL;
    }
    struct sim_framer_params fp;
    sim_framer_params_default(&fp);
    fp.scale = o->scale;
    fp.fs = o->dp.fs;
    fp.per_frame = (unsigned)o->per_frame;
    if (st == 0 && o->candump) {
        st = open_file("--candump", o->candump, &out->cdf, &out->stdout_data);
        out->cds = (struct candump_out){out->cdf, o->iface_name, o->epoch_s};
        if (st == 0)
            rc = sim_framer_new(&fp, candump_emit, &out->cds, &out->framer);
    } else if (st == 0 && o->can) {
        st = open_can(o, out);
        if (st == 0)
            rc = sim_framer_new(&fp, can_emit, out->can, &out->framer);
    }
    if (rc < 0) {
        fprintf(stderr, "bridge-sim run: framer: %s\n", strerror(-rc));
        st = EXIT_FAIL;
    }
    return st;
}

/* Closes the files (a close error fails a successful run), the CAN socket, the framer. */
static int close_outputs(const struct run_opts *o, struct outputs *out, int status)
{
    if (out->csv && out->csv != stdout && fclose(out->csv) != 0 && status == 0) {
        fprintf(stderr, "bridge-sim run: --csv %s: %s\n", o->csv, strerror(errno));
        status = EXIT_FAIL;
    }
    if (out->cdf && out->cdf != stdout && fclose(out->cdf) != 0 && status == 0) {
        fprintf(stderr, "bridge-sim run: --candump %s: %s\n", o->candump, strerror(errno));
        status = EXIT_FAIL;
    }
    out->can = drv_cantx_free(out->can);
    out->framer = sim_framer_free(out->framer);
    return status;
}

/* ---- the sample pipeline after the response: noise calibration, noise, outputs ----------- */

struct pipe {
    const struct run_opts *o;
    struct outputs *out;
    struct sim_noise *noise;
    double *cal;      /* [ncal x 3] clean samples held until the noise level is known */
    double *cal_temp; /* [ncal x 2] their mounting temperatures (sim_run.h), deg C */
    long ncal, ccal;
    struct sim_thermo *thermo; /* the nodes' temperature sensors */
    const double *mount;       /* [n x 2] of the current sink call */
    int calibrated;
    long index; /* output sample index */
    double sum2[3];
    long seen;                /* samples of response taken in (written or held for calibration) */
    long warm;                /* warm-up samples simulated before the output */
    struct sim_progress *bar; /* NULL: no progress line */
};

/* The progress line, if one is due: simulated seconds done = warm-up + response taken in. */
static void progress(struct pipe *p, int final)
{
    if (!p->bar)
        return;
    char line[SIM_PROGRESS_LINE_MAX];
    double done = final ? p->bar->total_s : (double)(p->warm + p->seen) / p->o->dp.fs;
    if (sim_progress_line(p->bar, done, now_s(CLOCK_MONOTONIC), line, sizeof(line)) > 0)
        fprintf(stderr, "\rbridge-sim run: %s", line);
    if (final && p->bar->lines > 0)
        fputc('\n', stderr);
}

/* The nodes' readings for the status frames due after this sample: S1 and S3 measure at the
 * deck, S2 at the pier top. */
static int node_temps(struct pipe *p, const double mount[2])
{
    for (int c = 0; c < 3; c++) {
        int16_t centi = DRV_PROTO_TEMP_UNKNOWN;
        int rc = sim_thermo_read(p->thermo, c, mount[c == 1], &centi);
        if (rc < 0 && rc != -EDOM)
            return rc;
        if ((rc = sim_framer_set_temp(p->out->framer, c, centi)) < 0)
            return rc;
    }
    return 0;
}

static int emit(struct pipe *p, const double clean[3], const double mount[2])
{
    double x[3] = {clean[0], clean[1], clean[2]};
    sim_noise_apply(p->noise, x);
    double t = p->index / p->o->dp.fs;
    p->index++;
    if (p->out->csv) {
        double q[3];
        const double *row = x;
        if (p->o->quantize) {
            int32_t raw[3];
            if (sim_quantize(x, 3, p->o->scale, raw, q) < 0)
                return -EDOM;
            row = q;
        }
        if (sim_csv_row(p->out->csv, t, row) < 0)
            return -EIO;
    }
    if (p->out->framer) {
        int rc = sim_framer_status_due(p->out->framer) ? node_temps(p, mount) : 0;
        if (rc == 0)
            rc = sim_framer_push(p->out->framer, x, t);
        if (rc < 0)
            return rc;
    }
    return 0;
}

/* The noise level from the held window (sim_noise_calibrate), then the window goes out. */
static int calibrate_and_flush(struct pipe *p)
{
    int rc = sim_noise_calibrate(p->noise, p->cal, p->ccal);
    p->calibrated = 1;
    for (long i = 0; i < p->ccal && rc == 0; i++)
        rc = emit(p, p->cal + 3 * i, p->cal_temp + 2 * i);
    p->ccal = 0;
    return rc;
}

/* The sink of sim_run_exec. Returns 0, RUN_STOPPED (a signal came: samples from there on are
 * dropped) or -errno. */
static int on_samples(void *ctx, const double *acc, long n, int warm)
{
    struct pipe *p = ctx;
    if (warm) {
        p->warm += n;
        progress(p, 0);
        return stop_signo ? RUN_STOPPED : 0;
    }
    for (long i = 0; i < n; i++) {
        if (stop_signo)
            return RUN_STOPPED;
        if (p->seen++ % TICK == 0)
            progress(p, 0);
        const double *a = acc + 3 * i;
        for (int c = 0; c < 3; c++)
            p->sum2[c] += a[c] * a[c];
        int rc = 0;
        const double *m = p->mount + 2 * i;
        if (!p->calibrated) {
            memcpy(p->cal + 3 * p->ccal, a, 3 * sizeof(double));
            memcpy(p->cal_temp + 2 * p->ccal, m, 2 * sizeof(double));
            if (++p->ccal == p->ncal)
                rc = calibrate_and_flush(p);
        } else {
            rc = emit(p, a, m);
        }
        if (rc < 0)
            return rc;
    }
    return 0;
}

/* The mounting temperatures of the samples of the next on_samples call (sim_run.h). */
static int on_mount(void *ctx, const double *mount_c, long n)
{
    (void)n;
    ((struct pipe *)ctx)->mount = mount_c;
    return 0;
}

static int pipe_init(struct pipe *p, const struct run_opts *o, struct outputs *out)
{
    p->o = o;
    p->out = out;
    struct sim_thermo_params tp;
    sim_thermo_params_default(&tp);
    int rc = sim_noise_new(3, o->snr, o->seed, &p->noise);
    if (rc == 0)
        rc = sim_thermo_new(3, &tp, o->seed, &p->thermo);
    if (rc == 0 && o->snr > 0) {
        p->ncal = lround(o->noise_window_s * o->dp.fs);
        p->cal = malloc(sizeof(double) * 3 * (size_t)p->ncal);
        p->cal_temp = malloc(sizeof(double) * 2 * (size_t)p->ncal);
        if (!p->cal || !p->cal_temp)
            rc = -ENOMEM;
    } else {
        p->calibrated = 1;
    }
    return rc;
}

static void pipe_done(struct pipe *p)
{
    p->noise = sim_noise_free(p->noise);
    p->thermo = sim_thermo_free(p->thermo);
    free(p->cal);
    free(p->cal_temp);
    p->cal = p->cal_temp = NULL;
}

/* ---- the summary ------------------------------------------------------------------------- */

static json_t *real_or_null(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

/* A path or name as a JSON string; bytes of a name that is not UTF-8 are written as '?'. */
static json_t *text_or_null(const char *s)
{
    if (!s)
        return json_null();
    json_t *j = json_string(s);
    if (j)
        return j;
    char *c = strdup(s);
    if (!c)
        return NULL;
    for (char *q = c; *q; q++)
        if ((unsigned char)*q >= 0x80)
            *q = '?';
    j = json_string(c);
    free(c);
    return j;
}

static json_t *triple(double a, double b, double c)
{
    json_t *j = json_array();
    json_array_append_new(j, real_or_null(a));
    json_array_append_new(j, real_or_null(b));
    json_array_append_new(j, real_or_null(c));
    return j;
}

#define SET(key, val) json_object_set_new(j, key, val)

static void summary_outputs(json_t *j, const struct run_opts *o, const struct pipe *p)
{
    long samples = 0, sfr = 0, stfr = 0, clipped = 0;
    if (p->out->framer)
        sim_framer_counts(p->out->framer, &samples, &sfr, &stfr, &clipped);
    SET("scale_ms2_per_lsb", json_real(o->scale));
    SET("frames_sample", json_integer(sfr));
    SET("frames_status", json_integer(stfr));
    SET("clipped", json_integer(clipped));
}

static int json_summary(FILE *f, const struct run_opts *o, struct sim_dyn *dyn,
                        const struct pipe *p, const struct sim_run_stats *rs, double f1,
                        double wall, double cpu)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    int vmax;
    long vunc, n = p->index;
    sim_dyn_vbi_stats(dyn, &vmax, &vunc);
    double nn = n ? (double)n : 1.0;
    json_t *j = json_object();
    if (!j)
        return -ENOMEM;
    SET("command", json_string("run"));
    SET("method", json_string(o->dp.method == SIM_METHOD_MODAL ? "modal" : "wilson"));
    SET("fs_hz", json_real(o->dp.fs));
    SET("substeps", json_integer(o->dp.substeps));
    if (o->dp.method == SIM_METHOD_MODAL) {
        SET("modes", json_integer(o->dp.nmodes));
        SET("modal_load", json_string(o->dp.modal_equivalent ? "equivalent" : "exact"));
    }
    SET("theta", json_real(o->dp.theta));
    SET("samples", json_integer(n));
    SET("duration_s", json_real((double)n / o->dp.fs));
    SET("seed", json_integer((json_int_t)o->seed)); /* --seed: at most 2^63-1 */
    SET("scenario", text_or_null(o->scenario));
    SET("segments", json_integer(rs->segments));
    SET("state_changes", json_integer(rs->state_changes));
    SET("f1_hz", real_or_null(f1));
    SET("snr", json_real(o->snr));
    SET("rms_ms2", triple(sqrt(p->sum2[0] / nn), sqrt(p->sum2[1] / nn), sqrt(p->sum2[2] / nn)));
    SET("noise_sigma_ms2", triple(sim_noise_sigma(p->noise, 0), sim_noise_sigma(p->noise, 1),
                                  sim_noise_sigma(p->noise, 2)));
    summary_outputs(j, o, p);
    SET("truck_left_s", json_real(sim_dyn_truck_left_s(dyn)));
    SET("vbi_max_iter", json_integer(vmax));
    SET("vbi_unconverged", json_integer(vunc));
    SET("csv", text_or_null(o->csv));
    SET("candump", text_or_null(o->candump));
    SET("can", text_or_null(o->can));
    SET("wall_s", json_real(wall));
    SET("cpu_s", json_real(cpu));
    SET("max_rss_kib", json_integer(ru.ru_maxrss));
    int rc = json_dumpf(j, f, JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(10));
    json_decref(j);
    if (rc < 0 || fputc('\n', f) == EOF)
        return -EIO;
    return 0;
}

#undef SET

/* ---- the command ------------------------------------------------------------------------- */

/* Scenario, model and engine. 0 or the exit status (message printed). */
static int build(struct run_opts *o, struct sim_scenario **scn, struct sim_model **model,
                 struct sim_dyn **dyn)
{
    if (o->scenario) {
        char err[512];
        struct sim_scenario_limits lim;
        sim_scenario_limits_default(&lim);
        lim.max_scour_m = o->mp.pile_length_m;
        lim.weather = o->have_weather ? &o->weather : NULL;
        if (sim_scenario_load(o->scenario, &o->state, &lim, scn, err, sizeof(err)) < 0) {
            fprintf(stderr, "bridge-sim run: scenario %s\n", err);
            return EXIT_USAGE;
        }
    }
    int rc = sim_model_new(&o->mp, model);
    if (rc == 0)
        rc = sim_model_set_state(*model, &o->state);
    if (rc < 0) {
        fprintf(stderr, "bridge-sim run: model: %s\n", strerror(-rc));
        return rc == -EINVAL ? EXIT_USAGE : EXIT_FAIL;
    }
    rc = sim_dyn_new(*model, &o->dp, dyn);
    if (rc < 0) {
        fprintf(stderr, "bridge-sim run: integrator: %s\n", strerror(-rc));
        return EXIT_FAIL;
    }
    return 0;
}

static void run_params(const struct run_opts *o, const struct sim_scenario *scn,
                       struct sim_run_params *rp)
{
    sim_run_params_default(rp);
    rp->warmup_s = o->warmup_s;
    rp->loads = o->loads;
    rp->start = o->state;
    rp->scn = scn;
    rp->duration_s = o->duration_s;
    rp->weather = o->have_weather ? &o->weather : NULL;
    rp->clock_s = fmod(o->epoch_s, SIM_WEATHER_DAY_S); /* UTC time of day of t = 0 */
    rp->mount = on_mount;
    if (!scn && (o->loads & SIM_LOAD_TRUCK) && !o->have_duration)
        rp->duration_s = sim_run_truck_duration_s(
            &o->dp.truck, 0.5 * (o->mp.span_m + sim_model_span_right(&o->mp)));
}

/* After the record: what was held is written, a partial frame padded, the outputs flushed, the
 * progress line ended. rc: sim_run_exec's result. Returns 0 or -errno. */
static int finish(struct pipe *p, int rc, int stopped)
{
    if (rc == 0 && !p->calibrated)
        rc = calibrate_and_flush(p); /* runs shorter than the noise window */
    if (rc == 0 && p->out->framer)
        rc = sim_framer_flush(p->out->framer);
    if (p->bar && rc == 0 && !stopped)
        progress(p, 1); /* the 100 % line and its newline */
    else if (p->bar && p->bar->lines > 0)
        fputc('\n', stderr);
    p->bar = NULL;
    if (rc == 0 &&
        ((p->out->csv && fflush(p->out->csv) != 0) || (p->out->cdf && fflush(p->out->cdf) != 0)))
        rc = -errno;
    return rc;
}

static void report_failure(int rc, const struct sim_run_stats *rs)
{
    if (rs->line > 0)
        fprintf(stderr,
                "bridge-sim run: scenario line %d: state (scour %g m; deck %.2f, pier %.2f, "
                "abutment %.2f, piles %.2f deg C) rejected by the model (temperatures -60 .. "
                "100 deg C): %s\n",
                rs->line, rs->failed.scour_m, rs->failed.temp.deck_c, rs->failed.temp.pier_c,
                rs->failed.temp.abutment_c, rs->failed.temp.pile_c, strerror(-rc));
    else
        fprintf(stderr, "bridge-sim run: %s\n", strerror(-rc));
}

static void report_stop(const struct run_opts *o, const struct pipe *p, double dur)
{
    int sig = stop_signo;
    double t = p->index / o->dp.fs;
    fprintf(stderr,
            "bridge-sim run: interrupted by %s at %.3f s of %g s (%.1f %%)%s; output ends "
            "with a complete %s\n",
            sig == SIGINT ? "SIGINT" : "SIGTERM", t, dur, 100.0 * t / dur,
            p->index == 0 && p->warm > 0 ? " (in the warm-up)" : "",
            o->can && !o->csv ? "frame" : "line");
}

/* The record through the pipeline, the summary. 0, EXIT_FAIL, or 128 + signal. */
static int execute(const struct run_opts *o, const struct sim_scenario *scn, struct sim_dyn *dyn,
                   struct pipe *p, double wall0, double cpu0)
{
    /* f1 only for the summary: an eigen solve costs ~0.3 s */
    double f1 = o->json ? sim_dyn_f1_hz(dyn) : NAN;
    struct sim_run_params rp;
    run_params(o, scn, &rp);
    double dur = sim_run_duration_s(&rp);
    /* automatic: stderr is a terminal, and stdout does not write data onto one */
    int tty = isatty(STDERR_FILENO) && !(p->out->stdout_data && isatty(STDOUT_FILENO));
    struct sim_progress bar;
    if (o->progress > 0 || (o->progress == 0 && tty)) {
        sim_progress_start(&bar, (double)lround(o->warmup_s * o->dp.fs) / o->dp.fs + dur,
                           now_s(CLOCK_MONOTONIC));
        p->bar = &bar;
    }
    struct sim_run_stats rs;
    int rc = sim_run_exec(dyn, &rp, on_samples, p, &rs);
    /* a signal: what was taken in is written out like the end of a shorter run */
    int stopped = rc == RUN_STOPPED;
    rc = finish(p, stopped ? 0 : rc, stopped);
    if (rc < 0) {
        report_failure(rc, &rs);
        return EXIT_FAIL;
    }
    if (o->json) {
        double wall = now_s(CLOCK_MONOTONIC) - wall0, cpu = now_s(CLOCK_PROCESS_CPUTIME_ID) - cpu0;
        if (json_summary(p->out->stdout_data ? stderr : stdout, o, dyn, p, &rs, f1, wall, cpu) <
            0) {
            fprintf(stderr, "bridge-sim run: --json: cannot write the summary\n");
            return EXIT_FAIL;
        }
    }
    return stopped ? 128 + stop_signo : 0;
}

int bridge_sim_run(int argc, char **argv)
{
    struct run_opts o;
    int rc = parse(argc, argv, &o);
    if (rc != 0)
        return rc == 1 ? 0 : EXIT_USAGE;
    double wall0 = now_s(CLOCK_MONOTONIC), cpu0 = now_s(CLOCK_PROCESS_CPUTIME_ID);
    stop_signo = 0;
    catch_stop_signals();
    struct sim_scenario *scn = NULL;
    struct sim_model *model = NULL;
    struct sim_dyn *dyn = NULL;
    struct outputs out = {0};
    struct pipe pipe = {0};
    int status = build(&o, &scn, &model, &dyn);
    if (status == 0)
        status = open_outputs(&o, &out);
    if (status == 0 && pipe_init(&pipe, &o, &out) < 0)
        status = EXIT_FAIL;
    if (status == 0)
        status = execute(&o, scn, dyn, &pipe, wall0, cpu0);
    int stopped = status > 128;
    status = close_outputs(&o, &out, stopped ? 0 : status);
    if (stopped && status == 0) { /* every output complete and closed */
        struct sim_run_params rp;
        run_params(&o, scn, &rp);
        report_stop(&o, &pipe, sim_run_duration_s(&rp));
        status = 128 + stop_signo;
    }
    pipe_done(&pipe);
    sim_dyn_free(dyn);
    sim_model_free(model);
    sim_scenario_free(scn);
    return status;
}
