/* scour-analyze: the analysis of scourd, offline, on a recorded file.
 *
 *   scour-analyze --csv FILE --fs HZ [--columns 1,2,3] [--segment S] [--segments-per-window N]
 *                 [--band LO:HI] [--nperseg N] [--nfft N] [--overlap F] [--decim Q]
 *                 [--estimator svd|cross|crossref] [--json] [--modes K] [--plot FILE.png]
 *                 [--plot-fmax HZ] [--ref-shape A,B,C]
 *   scour-analyze --candump FILE [-c scourd.conf] [--json]     scourd's pipeline, offline
 *   scour-analyze --windows FILE --plot FILE.png [-c scourd.conf]   the monitoring plot
 *
 * Per segment: f, MSR (= S1/S2, the first two selected columns), S3/S2 (third column), quality;
 * per window: mean, std, COV and counts of the valid segments. --modes and --plot analyse the
 * whole record as one (Welch over all of it). Exit status: 0 done, 1 input or runtime error,
 * 2 usage error. */
#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/lib/scd_config.h"
#include "daemon/analyze/scour-analyze.h"
#include "dsp/dsp_error.h"

struct opts {
    const char *csv, *plot, *candump, *windows, *config;
    double fs, segment_s, overlap, band_lo, band_hi, plot_fmax;
    long per_window, nperseg, nfft, modes, decim;
    int cols[SA_MAX_COLS];
    size_t ncols;
    double ref[SA_MAX_COLS]; /* --ref-shape: reference mode shape for the MAC, one per column */
    size_t nref;
    int json;
    enum dsp_msr_estimator estimator;
};

static void usage(FILE *f)
{
    fputs("usage: scour-analyze --csv FILE --fs HZ [--columns 1,2,3] [--segment S]\n"
          "         [--segments-per-window N] [--band LO:HI] [--nperseg N] [--nfft N]\n"
          "         [--overlap F] [--decim Q] [--estimator svd|cross|crossref] [--json]\n"
          "         [--modes K] [--plot FILE.png] [--plot-fmax HZ] [--ref-shape A,B,C]\n"
          "       scour-analyze --candump FILE [-c|--config scourd.conf] [--json]\n"
          "       scour-analyze --windows FILE --plot FILE.png [-c scourd.conf]\n"
          "--candump: a candump log through scourd's own pipeline and decision, with the\n"
          "daemon's config (default: the built-in defaults); prints its windows and alerts.\n"
          "--windows: window JSON lines (scourd's history.jsonl, --candump --json output or a\n"
          "mosquitto_sub -v capture) drawn as f and MSR per window.\n"
          "Columns: S1, S2[, S3, ...] in this order (1-based; default: all columns).\n"
          "Defaults: segment 100 s, 10 segments per window, band 0.8:3 Hz, nperseg 2048,\n"
          "nfft 8192, overlap 0.5, estimator svd.\n",
          f);
}

static int parse_double(const char *s, double *ret)
{
    char *end;
    double v = strtod(s, &end);
    if (end == s || *end || !isfinite(v))
        return -1;
    *ret = v;
    return 0;
}

static int parse_long(const char *s, long *ret)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (end == s || *end || errno)
        return -1;
    *ret = v;
    return 0;
}

static int parse_columns(const char *s, struct opts *o)
{
    char buf[512];
    if (strlen(s) >= sizeof(buf))
        return -1;
    strcpy(buf, s);
    o->ncols = 0;
    for (char *save = NULL, *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        long c;
        if (o->ncols == SA_MAX_COLS || parse_long(t, &c) < 0 || c < 1 || c > 100000)
            return -1;
        o->cols[o->ncols++] = (int)c;
    }
    return o->ncols >= 2 ? 0 : -1;
}

static int parse_shape(const char *s, struct opts *o)
{
    char buf[1024];
    if (strlen(s) >= sizeof(buf))
        return -1;
    strcpy(buf, s);
    o->nref = 0;
    for (char *save = NULL, *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save))
        if (o->nref == SA_MAX_COLS || parse_double(t, &o->ref[o->nref++]) < 0)
            return -1;
    return o->nref >= 2 ? 0 : -1;
}

static int parse_band(const char *s, struct opts *o)
{
    char buf[128];
    const char *colon = strchr(s, ':');
    if (!colon || (size_t)(colon - s) >= sizeof(buf))
        return -1;
    memcpy(buf, s, (size_t)(colon - s));
    buf[colon - s] = '\0';
    if (parse_double(buf, &o->band_lo) < 0 || parse_double(colon + 1, &o->band_hi) < 0)
        return -1;
    return o->band_lo > 0 && o->band_hi > o->band_lo ? 0 : -1;
}

/* Returns 0, or 2 after printing a message (usage error). */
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
                                       {"config", required_argument, NULL, 'K'},
                                       {"help", no_argument, NULL, 'h'},
                                       {NULL, 0, NULL, 0}};
    *o = (struct opts){.fs = NAN,
                       .segment_s = 100.0,
                       .overlap = 0.5,
                       .band_lo = 0.8,
                       .band_hi = 3.0,
                       .plot_fmax = NAN,
                       .per_window = 10,
                       .nperseg = 2048,
                       .nfft = 8192,
                       .decim = 1,
                       .estimator = DSP_MSR_SVD};
    int c;
    opterr = 0;
    while ((c = getopt_long(argc, argv, "c:", lo, NULL)) != -1) {
        const char *bad = NULL;
        switch (c) {
        case 'V':
            o->csv = optarg;
            break;
        case 'D':
            o->candump = optarg;
            break;
        case 'W':
            o->windows = optarg;
            break;
        case 'c': /* -c FILE: the daemon's config, as for scourd */
        case 'K':
            o->config = optarg;
            break;
        case 'f':
            if (parse_double(optarg, &o->fs) < 0 || !(o->fs > 0))
                bad = "--fs: a positive number of Hz";
            break;
        case 'C':
            if (parse_columns(optarg, o) < 0)
                bad = "--columns: at least two 1-based column numbers, e.g. 1,2,3";
            break;
        case 's':
            if (parse_double(optarg, &o->segment_s) < 0 || !(o->segment_s > 0))
                bad = "--segment: a positive number of seconds";
            break;
        case 'w':
            if (parse_long(optarg, &o->per_window) < 0 || o->per_window < 1)
                bad = "--segments-per-window: a positive integer";
            break;
        case 'b':
            if (parse_band(optarg, o) < 0)
                bad = "--band: LO:HI in Hz with 0 < LO < HI";
            break;
        case 'n':
            if (parse_long(optarg, &o->nperseg) < 0 || o->nperseg < 8 || o->nperseg > 1 << 22)
                bad = "--nperseg: an integer of at least 8";
            break;
        case 'N':
            if (parse_long(optarg, &o->nfft) < 0 || o->nfft < 8 || o->nfft % 2 || o->nfft > 1 << 24)
                bad = "--nfft: an even integer";
            break;
        case 'o':
            if (parse_double(optarg, &o->overlap) < 0 || o->overlap < 0 || o->overlap >= 1)
                bad = "--overlap: a fraction in [0, 1)";
            break;
        case 'd':
            if (parse_long(optarg, &o->decim) < 0 || o->decim < 1 || o->decim > 64)
                bad = "--decim: an integer 1..64";
            break;
        case 'e':
            if (dsp_msr_estimator_parse(optarg, &o->estimator) < 0)
                bad = "--estimator: svd, cross or crossref";
            break;
        case 'j':
            o->json = 1;
            break;
        case 'm':
            if (parse_long(optarg, &o->modes) < 0 || o->modes < 1 || o->modes > 100)
                bad = "--modes: an integer 1..100";
            break;
        case 'p':
            o->plot = optarg;
            break;
        case 'P':
            if (parse_double(optarg, &o->plot_fmax) < 0 || !(o->plot_fmax > 0))
                bad = "--plot-fmax: a positive number of Hz";
            break;
        case 'r':
            if (parse_shape(optarg, o) < 0)
                bad = "--ref-shape: comma-separated numbers, one per selected column";
            break;
        case 'h':
            usage(stdout);
            exit(0);
        default:
            fprintf(stderr, "scour-analyze: unknown or incomplete option '%s'\n", argv[optind - 1]);
            usage(stderr);
            return 2;
        }
        if (bad) {
            fprintf(stderr, "scour-analyze: bad value '%s' for %s\n", optarg, bad);
            return 2;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "scour-analyze: unexpected argument '%s'\n", argv[optind]);
        return 2;
    }
    if (o->candump || o->windows) {
        if ((o->candump && o->windows) || o->csv) {
            fprintf(stderr, "scour-analyze: give one of --csv, --candump and --windows\n");
            return 2;
        }
        if (o->windows && !o->plot) {
            fprintf(stderr, "scour-analyze: --windows needs --plot FILE.png\n");
            return 2;
        }
        return 0;
    }
    if (o->config) {
        fprintf(stderr, "scour-analyze: -c is for --candump and --windows\n");
        return 2;
    }
    if (!o->csv || !isfinite(o->fs)) {
        fprintf(stderr, "scour-analyze: --csv FILE and --fs HZ are required\n");
        usage(stderr);
        return 2;
    }
    if (o->nfft < o->nperseg) {
        fprintf(stderr, "scour-analyze: --nfft %ld is smaller than --nperseg %ld\n", o->nfft,
                o->nperseg);
        return 2;
    }
    return 0;
}

/* Segment parameters for n rows; prints why they are unusable (returns -1). */
static int make_params(const struct opts *o, size_t nch, size_t n, struct dsp_segment_params *p)
{
    dsp_segment_params_default(p);
    p->fs = o->fs;
    p->nch = nch;
    p->n = n;
    p->decim = (size_t)o->decim;
    p->nperseg = (size_t)o->nperseg;
    p->noverlap = (size_t)lround(o->overlap * (double)o->nperseg);
    if (p->noverlap >= p->nperseg)
        p->noverlap = p->nperseg - 1;
    p->nfft = (size_t)o->nfft;
    p->band_lo = o->band_lo;
    p->band_hi = o->band_hi;
    p->estimator = o->estimator;
    p->ch_s1 = 0;
    p->ch_s2 = 1;
    p->ch_s3 = nch >= 3 ? 2 : -1;
    if (o->nref) {
        if (o->nref != nch) {
            fprintf(stderr, "scour-analyze: --ref-shape has %zu values for %zu columns\n", o->nref,
                    nch);
            return -1;
        }
        p->ref_shape = o->ref;
    }
    double nyq = o->fs / (double)o->decim / 2.0;
    if (o->band_hi > nyq) {
        fprintf(stderr, "scour-analyze: band %g:%g Hz reaches beyond the Nyquist frequency %g Hz\n",
                o->band_lo, o->band_hi, nyq);
        return -1;
    }
    if (n / p->decim < p->nperseg) {
        fprintf(stderr,
                "scour-analyze: a segment of %zu samples (after decimation by %zu) is shorter "
                "than one Welch block of %zu\n",
                n / p->decim, p->decim, p->nperseg);
        return -1;
    }
    if (o->estimator == DSP_MSR_CROSSREF && nch < 3) {
        fprintf(stderr, "scour-analyze: --estimator crossref needs a third column (S3)\n");
        return -1;
    }
    return 0;
}

static void window_out(const struct sa_out *out, size_t w, size_t first, size_t nseg, int complete,
                       struct dsp_stats_acc acc[4])
{
    struct dsp_stats st[4];
    for (int i = 0; i < 4; i++)
        dsp_stats_result(&acc[i], &st[i]);
    sa_print_window(out, w, first, nseg, complete, &st[0], &st[1], &st[2], &st[3]);
    for (int i = 0; i < 4; i++)
        dsp_stats_reset(&acc[i]);
}

/* Whole record as one analysis: --modes list and --plot. Returns 0 or 1. */
static int whole_record(const struct opts *o, const struct sa_record *rec, const struct sa_out *out)
{
    struct dsp_segment_params p;
    if (make_params(o, rec->nch, rec->n, &p) < 0)
        return 1;
    p.efdd = 0;
    int err;
    struct dsp_segment *s = dsp_segment_new(&p, &err);
    if (!s) {
        fprintf(stderr, "scour-analyze: whole-record analysis: %s\n", dsp_strerror(err));
        return 1;
    }
    struct dsp_segment_result r;
    dsp_segment_execute(s, rec->x, NULL, &r);
    size_t nf = dsp_segment_nf(s);
    double df = dsp_segment_df(s);
    struct dsp_fdd *fdd = r.block_fraction > 0 ? dsp_segment_decompose(s, 1, nf, &err) : NULL;
    if (!fdd) {
        fprintf(stderr, "scour-analyze: whole-record analysis: no usable Welch block (%s)\n",
                dsp_reason_name(r.reason));
        dsp_segment_free(s);
        return 1;
    }
    int status = 0;
    if (o->modes > 0) {
        struct dsp_peak pk[100];
        /* two resolution cells of the window apart: Hann side lumps are not modes */
        size_t min_sep = 2 * p.nfft / p.nperseg;
        int np = dsp_fdd_peaks(fdd, 1, nf, df, min_sep, (size_t)o->modes, pk);
        for (int i = 0; i < np; i++)
            sa_print_mode(out, (size_t)i + 1, &pk[i], dsp_fdd_u1(fdd) + pk[i].line * rec->nch,
                          rec->nch);
        if (np < o->modes)
            fprintf(stderr, "scour-analyze: only %d peaks found (%ld asked)\n", np, o->modes);
    }
    if (o->plot) {
        struct dsp_peak pk, *ppk = NULL;
        size_t lo = (size_t)floor(o->band_lo / df), hi = (size_t)ceil(o->band_hi / df) + 2;
        if (lo < 1)
            lo = 1;
        if (hi > nf)
            hi = nf;
        if (dsp_fdd_peak(fdd, lo, hi, df, &pk) == 0)
            ppk = &pk;
        double nyq = o->fs / (double)o->decim / 2.0;
        double fmax = isfinite(o->plot_fmax) ? o->plot_fmax : fmin(nyq, 4.0 * o->band_hi);
        if (sa_plot(o->plot, dsp_fdd_sv(fdd), nf, rec->nch, df, fmin(fmax, nyq), o->band_lo,
                    o->band_hi, ppk) < 0) {
            fprintf(stderr, "scour-analyze: could not write the plot %s\n", o->plot);
            status = 1;
        }
    }
    dsp_segment_free(s);
    return status;
}

int main(int argc, char **argv)
{
    struct opts o;
    int rc = parse_opts(argc, argv, &o);
    if (rc)
        return rc;
    if (o.candump || o.windows) {
        static struct scd_config cfg;
        char cerr[512];
        if (o.config) {
            if (scd_config_load(o.config, &cfg, cerr, sizeof(cerr)) < 0) {
                fprintf(stderr, "scour-analyze: %s\n", cerr);
                return 1;
            }
        } else {
            scd_config_defaults(&cfg);
        }
        if (o.candump)
            return sa_candump_run(o.candump, &cfg, o.json, stdout, stderr) < 0 ? 1 : 0;
        return sa_windows_plot(o.windows, o.plot, &cfg, stderr) < 0 ? 1 : 0;
    }
    FILE *f = fopen(o.csv, "r");
    if (!f) {
        fprintf(stderr, "scour-analyze: %s: %s\n", o.csv, strerror(errno));
        return 1;
    }
    struct sa_record rec;
    int err = sa_csv_read(f, o.csv, o.ncols ? o.cols : NULL, o.ncols, &rec, stderr);
    fclose(f);
    if (err < 0) {
        if (err != -EINVAL)
            fprintf(stderr, "scour-analyze: %s: %s\n", o.csv, strerror(-err));
        return 1;
    }
    if (rec.nch < 2) {
        fprintf(stderr, "scour-analyze: %s: need at least two columns (S1, S2), have %zu\n", o.csv,
                rec.nch);
        sa_record_free(&rec);
        return 1;
    }
    size_t seg_n = (size_t)lround(o.segment_s * o.fs);
    if (seg_n < 1 || rec.n < seg_n) {
        fprintf(stderr,
                "scour-analyze: %s: %zu rows (%.6g s) is shorter than one segment of %zu rows "
                "(%.6g s at %.6g Hz)\n",
                o.csv, rec.n, (double)rec.n / o.fs, seg_n, o.segment_s, o.fs);
        sa_record_free(&rec);
        return 1;
    }
    struct dsp_segment_params p;
    if (make_params(&o, rec.nch, seg_n, &p) < 0) {
        sa_record_free(&rec);
        return 2;
    }
    struct dsp_segment *s = dsp_segment_new(&p, &err);
    if (!s) {
        fprintf(stderr, "scour-analyze: analysis parameters refused: %s\n", dsp_strerror(err));
        sa_record_free(&rec);
        return 2;
    }
    struct sa_out out = {.f = stdout, .json = o.json, .fs = o.fs};
    sa_print_header(&out, &p);
    size_t nseg = rec.n / seg_n, n_invalid = 0, w = 0, in_window = 0;
    struct dsp_stats_acc acc[4];
    for (int i = 0; i < 4; i++)
        dsp_stats_reset(&acc[i]);
    for (size_t g = 0; g < nseg; g++) {
        struct dsp_segment_result r;
        dsp_segment_execute(s, rec.x + g * seg_n * rec.nch, NULL, &r);
        sa_print_segment(&out, g, (double)(g * seg_n) / o.fs, &r);
        n_invalid += !r.valid;
        dsp_stats_add(&acc[0], r.f_hz, r.valid);
        dsp_stats_add(&acc[1], r.msr, r.valid);
        dsp_stats_add(&acc[2], r.msr_s3, r.valid);
        dsp_stats_add(&acc[3], r.zeta, r.valid);
        if (++in_window == (size_t)o.per_window) {
            window_out(&out, w++, g + 1 - in_window, in_window, 1, acc);
            in_window = 0;
        }
    }
    if (in_window)
        window_out(&out, w++, nseg - in_window, in_window, 0, acc);
    dsp_segment_free(s);
    size_t rest = rec.n - nseg * seg_n;
    if (rest)
        fprintf(stderr, "scour-analyze: last %zu rows (%.6g s) do not fill a segment, ignored\n",
                rest, (double)rest / o.fs);
    int status = 0;
    if (o.modes > 0 || o.plot)
        status = whole_record(&o, &rec, &out);
    if (o.json) {
        json_t *j =
            json_pack("{s:s, s:I, s:I, s:I, s:I, s:I, s:I}", "type", "summary", "n_rows",
                      (json_int_t)rec.n, "n_malformed", (json_int_t)rec.n_malformed, "n_nonfinite",
                      (json_int_t)rec.n_nonfinite, "n_segments", (json_int_t)nseg, "n_invalid",
                      (json_int_t)n_invalid, "n_windows", (json_int_t)w);
        json_dumpf(j, stdout, JSON_COMPACT | JSON_PRESERVE_ORDER);
        fputc('\n', stdout);
        json_decref(j);
    }
    fprintf(stderr,
            "scour-analyze: %zu rows, %zu malformed lines, %zu non-finite values; %zu segments "
            "(%zu invalid), %zu windows\n",
            rec.n, rec.n_malformed, rec.n_nonfinite, nseg, n_invalid, w);
    sa_record_free(&rec);
    if (fflush(stdout) != 0)
        status = 1;
    return status;
}
