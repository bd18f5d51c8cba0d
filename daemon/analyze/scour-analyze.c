/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scour-analyze: the analysis of scourd, offline, on a recorded file.
 *
 *   scour-analyze --csv FILE [--fs HZ] [--columns 1,2,3] [ANALYSIS OPTIONS] [-c scourd.conf]
 *                 [--json] [--modes K] [--plot FILE] [--plot-fmax HZ] [--ref-shape A,B,C]
 *   scour-analyze --candump FILE [ANALYSIS OPTIONS] [-c scourd.conf] [--json]
 *   scour-analyze --windows FILE --plot FILE [-c scourd.conf]   the monitoring plot
 *   scour-analyze --version
 *
 * --csv and --candump are one analysis: scourd's pipeline (scd_pipeline) and decision with
 * scourd's configuration (defaults, or -c), the analysis options setting its keys. Exit status:
 * 0 done, 1 input or runtime error, 64 (EX_USAGE, as scourd and bridge-sim) usage error. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sysexits.h>

#include "daemon/analyze/scour-analyze.h"
#include "drivers/drv_text.h"
#include "drivers/drv_version.h"

struct opts {
    const char *candump, *windows, *export;
    char set[SA_MAX_OVERRIDES][2][48]; /* --set: section and key of each */
    size_t nset;
    struct sa_csv_opts csv;
    int cols[SA_MAX_COLS];
    double ref[SA_MAX_COLS];
    int csv_only; /* an option of the CSV analysis only was given */
};

static void usage(FILE *f)
{
    fputs("usage: scour-analyze --csv FILE [--fs HZ] [--columns 1,2,3] [ANALYSIS OPTIONS]\n"
          "         [-c|--config scourd.conf] [--json] [--modes K] [--plot FILE]\n"
          "         [--plot-fmax HZ] [--ref-shape A,B,C]\n"
          "       scour-analyze --candump FILE [ANALYSIS OPTIONS] [-c scourd.conf] [--json]\n"
          "       scour-analyze --windows FILE --plot FILE [-c scourd.conf]\n"
          "       scour-analyze --windows FILE --export OUT.csv\n"
          "       scour-analyze --version\n"
          "analysis options (each sets the [analysis] key of scourd.conf in brackets):\n"
          "  --segment S (segment_s)  --segments-per-window N (segments_per_window)\n"
          "  --band LO:HI (band_low_hz, band_high_hz)  --nperseg N (welch_nperseg)\n"
          "  --nfft N (welch_nfft)  --overlap F (welch_overlap)  --decim Q (decimation)\n"
          "  --estimator svd|cross (msr_estimator)  --fs HZ (sample_rate_hz)\n"
          "  --set SECTION.KEY=VALUE (any key of scourd.conf, e.g. decision.baseline_windows=2)\n"
          "--csv and --candump run scourd's pipeline and decision with scourd's configuration\n"
          "(the built-in defaults, or -c) and print its windows and alerts; --csv also each\n"
          "segment. A CSV time column (t_s, time, ...) gives the rate (--fs must agree) and the\n"
          "Welch lengths follow it unless given. Columns: S1, S2, S3[, ...] (1-based; default:\n"
          "all but the time). --windows: window JSON lines drawn as f and MSR per window,\n"
          "or (--export) written as CSV, one row per window, for spreadsheets and pandas.\n"
          "Plots: .png, .svg or .pdf.\n",
          f);
}

/* Option values are numbers as drivers/drv_text.h reads them (the CSV's data fields have a
 * parser of their own, sa_parse_number, for speed). */
static int parse_double(const char *s, double *ret)
{
    return drv_text_double(s, ret) < 0 ? -1 : 0;
}

static int parse_columns(const char *s, struct opts *o)
{
    double v[SA_MAX_COLS];
    int n = drv_text_double_list(s, v, SA_MAX_COLS);
    for (int i = 0; i < n; i++) {
        if (v[i] != floor(v[i]) || v[i] < 1 || v[i] > SA_MAX_COLS)
            return -1;
        o->cols[i] = (int)v[i];
    }
    o->csv.ncols = n > 0 ? (size_t)n : 0;
    o->csv.cols = o->cols;
    return n >= SA_NCH ? 0 : -1;
}

static int parse_shape(const char *s, struct opts *o)
{
    int n = drv_text_double_list(s, o->ref, SA_NCH);
    o->csv.nref = n > 0 ? (size_t)n : 0;
    o->csv.ref = o->ref;
    return n == SA_NCH ? 0 : -1;
}

/* --band LO:HI as two keys. */
static int set_band(const char *s, struct sa_overrides *ov)
{
    const char *colon = strchr(s, ':');
    char lo[64];
    if (!colon || (size_t)(colon - s) >= sizeof(lo))
        return -1;
    snprintf(lo, sizeof(lo), "%.*s", (int)(colon - s), s);
    return sa_override_set(ov, "--band", "analysis", "band_low_hz", lo) < 0 ||
                   sa_override_set(ov, "--band", "analysis", "band_high_hz", colon + 1) < 0
               ? -1
               : 0;
}

/* --set SECTION.KEY=VALUE: any key; the config parser checks that it exists and its value. */
static int set_key(const char *s, struct opts *o)
{
    const char *dot = strchr(s, '.'), *eq = strchr(s, '=');
    if (!dot || !eq || dot > eq || o->nset == SA_MAX_OVERRIDES ||
        (size_t)(dot - s) >= sizeof(o->set[0][0]) || (size_t)(eq - dot - 1) >= sizeof(o->set[0][1]))
        return -1;
    char(*sk)[48] = o->set[o->nset++];
    snprintf(sk[0], sizeof(sk[0]), "%.*s", (int)(dot - s), s);
    snprintf(sk[1], sizeof(sk[1]), "%.*s", (int)(eq - dot - 1), dot + 1);
    return sa_override_set(&o->csv.ov, "--set", sk[0], sk[1], eq + 1);
}

/* The options that set a config key: option name -> [analysis] key. */
static const struct {
    int code;
    const char *opt, *key;
} keyopts[] = {{'f', "--fs", "sample_rate_hz"},
               {'s', "--segment", "segment_s"},
               {'w', "--segments-per-window", "segments_per_window"},
               {'n', "--nperseg", "welch_nperseg"},
               {'N', "--nfft", "welch_nfft"},
               {'o', "--overlap", "welch_overlap"},
               {'d', "--decim", "decimation"},
               {'e', "--estimator", "msr_estimator"}};

/* One option of the CSV analysis or a config key. NULL, or what is wrong with the value. */
static const char *take_opt(int c, const char *arg, struct opts *o)
{
    for (size_t i = 0; i < sizeof(keyopts) / sizeof(keyopts[0]); i++)
        if (keyopts[i].code == c) {
            if (c == 'f' && parse_double(arg, &o->csv.fs) < 0)
                return "--fs: a number of Hz";
            return sa_override_set(&o->csv.ov, keyopts[i].opt, "analysis", keyopts[i].key, arg) < 0
                       ? "a value of at most 63 characters"
                       : NULL;
        }
    o->csv_only |= c != 'b' && c != 'S';
    switch (c) {
    case 'b':
        return set_band(arg, &o->csv.ov) < 0 ? "--band: LO:HI in Hz" : NULL;
    case 'S':
        return set_key(arg, o) < 0 ? "--set: SECTION.KEY=VALUE (at most 16)" : NULL;
    case 'C':
        return parse_columns(arg, o) < 0 ? "--columns: at least three 1-based column numbers"
                                         : NULL;
    case 'm': {
        long long v;
        if (drv_text_int(arg, 1, 100, &v) < 0)
            return "--modes: an integer 1..100";
        o->csv.modes = (long)v;
        return NULL;
    }
    case 'P':
        return parse_double(arg, &o->csv.plot_fmax) < 0 || !(o->csv.plot_fmax > 0)
                   ? "--plot-fmax: a positive number of Hz"
                   : NULL;
    case 'r':
        return parse_shape(arg, o) < 0 ? "--ref-shape: three numbers, for S1, S2, S3" : NULL;
    default:
        return "?";
    }
}

/* The combination of modes and options. 0, or EX_USAGE after a message. */
static int check_modes(const struct opts *o)
{
    const char *why = NULL;
    int modes = !!o->csv.path + !!o->candump + !!o->windows;
    if (modes != 1)
        why = "give one of --csv, --candump and --windows";
    else if (o->windows && !o->csv.plot == !o->export)
        why = "--windows needs one of --plot FILE and --export FILE";
    else if (o->export && !o->windows)
        why = "--export is for --windows";
    else if (o->windows && (o->csv.json || o->csv_only))
        why = "--windows takes only --plot, -c and config keys";
    else if (o->candump && (o->csv_only || o->csv.plot))
        why = "--columns, --modes, --plot, --plot-fmax and --ref-shape are for --csv";
    else if (o->csv.plot && !sa_plot_device(o->csv.plot))
        why = "--plot: a .png, .svg or .pdf file";
    if (why) {
        fprintf(stderr, "scour-analyze: %s\n", why);
        return EX_USAGE;
    }
    return 0;
}

/* Returns 0, or EX_USAGE after printing a message (usage error). */
static int parse_opts(int argc, char **argv, struct opts *o)
{
    static const struct option lo[] = {{"csv", required_argument, NULL, 'V'},
                                       {"fs", required_argument, NULL, 'f'},
                                       {"columns", required_argument, NULL, 'C'},
                                       {"segment", required_argument, NULL, 's'},
                                       {"segments-per-window", required_argument, NULL, 'w'},
                                       {"band", required_argument, NULL, 'b'},
                                       {"nperseg", required_argument, NULL, 'n'},
                                       {"nfft", required_argument, NULL, 'N'},
                                       {"overlap", required_argument, NULL, 'o'},
                                       {"decim", required_argument, NULL, 'd'},
                                       {"estimator", required_argument, NULL, 'e'},
                                       {"json", no_argument, NULL, 'j'},
                                       {"modes", required_argument, NULL, 'm'},
                                       {"plot", required_argument, NULL, 'p'},
                                       {"plot-fmax", required_argument, NULL, 'P'},
                                       {"ref-shape", required_argument, NULL, 'r'},
                                       {"candump", required_argument, NULL, 'D'},
                                       {"windows", required_argument, NULL, 'W'},
                                       {"export", required_argument, NULL, 'X'},
                                       {"config", required_argument, NULL, 'K'},
                                       {"set", required_argument, NULL, 'S'},
                                       {"help", no_argument, NULL, 'h'},
                                       {"version", no_argument, NULL, 'v'},
                                       {NULL, 0, NULL, 0}};
    memset(o, 0, sizeof(*o));
    o->csv.fs = NAN;
    o->csv.plot_fmax = NAN;
    int c;
    opterr = 0;
    while ((c = getopt_long(argc, argv, "c:h", lo, NULL)) != -1) {
        const char *bad = NULL;
        switch (c) {
        case 'V':
            o->csv.path = optarg;
            break;
        case 'D':
            o->candump = optarg;
            break;
        case 'W':
            o->windows = optarg;
            break;
        case 'X':
            o->export = optarg;
            break;
        case 'c': /* -c FILE: the daemon's config, as for scourd */
        case 'K':
            o->csv.config = optarg;
            break;
        case 'j':
            o->csv.json = 1;
            break;
        case 'p':
            o->csv.plot = optarg;
            break;
        case 'h':
            usage(stdout);
            exit(0);
        case 'v':
            printf("scour-analyze %s (scourwatch; CAN protocol v1)\n", SCOURWATCH_VERSION);
            exit(0);
        case '?':
        case ':':
            fprintf(stderr, "scour-analyze: unknown or incomplete option '%s'\n", argv[optind - 1]);
            usage(stderr);
            return EX_USAGE;
        default:
            bad = take_opt(c, optarg, o);
        }
        if (bad) {
            fprintf(stderr, "scour-analyze: bad value '%s' for %s\n", optarg, bad);
            return EX_USAGE;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "scour-analyze: unexpected argument '%s'\n", argv[optind]);
        return EX_USAGE;
    }
    return check_modes(o);
}

int main(int argc, char **argv)
{
    static struct opts o;
    int rc = parse_opts(argc, argv, &o);
    if (rc)
        return rc;
    if (o.csv.path)
        return sa_csv_run(&o.csv, stdout, stderr);
    if (o.export)
        return sa_windows_export(o.windows, o.export, stderr) < 0 ? 1 : 0;
    struct scd_config base, cfg;
    if (sa_config_base(o.csv.config, &base, stderr) < 0)
        return 1;
    if (sa_config_apply(&base, &o.csv.ov, &cfg, stderr) < 0)
        return EX_USAGE;
    if (o.candump)
        rc = sa_candump_run(o.candump, &cfg, o.csv.json, stdout, stderr) < 0 ? 1 : 0;
    else {
        const struct sa_plot_module *m;
        rc = sa_plot_module_load(&m, stderr) < 0 ||
                     m->windows_plot(o.windows, o.csv.plot, &cfg, stderr) < 0
                 ? 1
                 : 0;
    }
    if (fflush(stdout) != 0)
        rc = 1;
    return rc;
}
