/* scour-analyze --csv FILE: a CSV record through scourd's pipeline. The rows go in at the
 * sample level (scd_pipeline_samples), so segments, windows, the FDD, the decision and the
 * window JSON are scourd's; the configuration is scourd's (defaults or -c) with the options'
 * keys, and the rate is the record's: the time column's when there is one (an --fs that
 * disagrees is an error), and then the Welch lengths follow the rate unless given
 * (scd_pipeline_welch_at_rate). --modes and --plot analyse the whole record as one Welch
 * estimate with the same dsp parameters. */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/analyze/scour-analyze.h"
#include "dsp/dsp_error.h"

/* The rate of the record and where it came from; sets the overrides it implies. 0, or 1 (input
 * error, message on diag). */
static int choose_rate(const struct sa_csv_opts *o, const struct sa_record *rec,
                       const struct scd_config *base, struct sa_overrides *ov, double *ret_fs,
                       const char **ret_from)
{
    double fs = base->analysis.sample_rate_hz;
    if (rec->time_col) {
        if (isfinite(o->fs) && fabs(o->fs / rec->fs_time - 1) > 1e-6) {
            fprintf(stderr,
                    "scour-analyze: --fs %.9g Hz disagrees with the time column of %s "
                    "(column %d: %.9g Hz)\n",
                    o->fs, o->path, rec->time_col, rec->fs_time);
            return 1;
        }
        fs = rec->fs_time;
        *ret_from = "time column";
        char v[40];
        snprintf(v, sizeof(v), "%.15g", fs);
        if (fs != base->analysis.sample_rate_hz || isfinite(o->fs))
            sa_override_set(ov, "the time column's rate", "analysis", "sample_rate_hz", v);
    } else if (isfinite(o->fs)) {
        fs = o->fs; /* its override is the option's own text */
        *ret_from = "--fs";
    } else if (o->config) {
        *ret_from = o->config;
    } else {
        fprintf(stderr,
                "scour-analyze: %s has no time column (t_s, time, ...): give its rate "
                "with --fs HZ, or -c with its sample_rate_hz\n",
                o->path);
        return 1;
    }
    if (fs != base->analysis.sample_rate_hz) {
        unsigned np, nf;
        scd_pipeline_welch_at_rate(base, fs, &np, &nf);
        const struct sa_override *user = sa_override_get(ov, "welch_nperseg");
        double unp;
        if (user && sa_parse_number(user->value, &unp) && unp > nf)
            for (nf = 16; nf < unp && nf < 1u << 20;)
                nf *= 2; /* an explicit nperseg longer than the scaled FFT: the FFT follows */
        char v[2][16];
        snprintf(v[0], sizeof(v[0]), "%u", np);
        snprintf(v[1], sizeof(v[1]), "%u", nf);
        if (!user)
            sa_override_set(ov, "the Welch length for the rate", "analysis", "welch_nperseg", v[0]);
        if (!sa_override_get(ov, "welch_nfft"))
            sa_override_set(ov, "the FFT length for the rate", "analysis", "welch_nfft", v[1]);
    }
    *ret_fs = fs;
    return 0;
}

/* S1, S2, S3 (the first three selected columns) of every row into the pipeline. */
static void feed(struct scd_pipeline *pl, const struct sa_record *rec)
{
    if (rec->nch == SA_NCH) {
        scd_pipeline_samples(pl, 0, rec->x, rec->n);
        return;
    }
    double buf[4096 * SA_NCH];
    for (size_t i = 0; i < rec->n; i += 4096) {
        size_t m = rec->n - i < 4096 ? rec->n - i : 4096;
        for (size_t k = 0; k < m; k++)
            memcpy(buf + k * SA_NCH, rec->x + (i + k) * rec->nch, SA_NCH * sizeof(double));
        scd_pipeline_samples(pl, i, buf, m);
    }
}

static void modes(const struct sa_csv_opts *o, const struct sa_report *out, struct dsp_fdd *fdd,
                  const struct dsp_segment_params *p, size_t nf, double df)
{
    struct dsp_peak pk[100];
    /* two resolution cells of the window apart: Hann side lumps are not modes */
    size_t min_sep = 2 * p->nfft / p->nperseg;
    int np = dsp_fdd_peaks(fdd, 1, nf, df, min_sep, (size_t)o->modes, pk);
    for (int i = 0; i < np; i++)
        sa_print_mode(out, (size_t)i + 1, &pk[i], dsp_fdd_u1(fdd) + pk[i].line * p->nch, p->nch);
    if (np < o->modes)
        fprintf(stderr, "scour-analyze: only %d peaks found (%ld asked)\n", np, o->modes);
}

static int plot(const struct sa_csv_opts *o, struct dsp_fdd *fdd,
                const struct dsp_segment_params *p, size_t nf, double df)
{
    struct dsp_peak pk, *ppk = NULL;
    size_t lo = (size_t)floor(p->band_lo / df), hi = (size_t)ceil(p->band_hi / df) + 2;
    lo = lo < 1 ? 1 : lo;
    hi = hi > nf ? nf : hi;
    if (dsp_fdd_peak(fdd, lo, hi, df, &pk) == 0)
        ppk = &pk;
    double nyq = p->fs / (double)p->decim / 2.0;
    double fmax = isfinite(o->plot_fmax) ? o->plot_fmax : fmin(nyq, 4.0 * p->band_hi);
    if (sa_plot(o->plot, dsp_fdd_sv(fdd), nf, p->nch, df, fmin(fmax, nyq), p->band_lo, p->band_hi,
                ppk) < 0) {
        fprintf(stderr, "scour-analyze: could not write the plot %s\n", o->plot);
        return 1;
    }
    return 0;
}

/* --modes and --plot: the whole record as one, every selected column. 0 or 1. */
static int whole_record(const struct sa_csv_opts *o, const struct scd_config *cfg,
                        const struct sa_record *rec, const struct sa_report *out)
{
    struct dsp_segment_params p;
    scd_pipeline_dsp_params(cfg, &p);
    p.n = rec->n - rec->n % p.decim;
    p.nch = rec->nch;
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
    int status = 0;
    if (!fdd) {
        fprintf(stderr, "scour-analyze: whole-record analysis: no usable Welch block (%s)\n",
                dsp_reason_name(r.reason));
        status = 1;
    } else {
        if (o->modes > 0)
            modes(o, out, fdd, &p, nf, df);
        if (o->plot)
            status = plot(o, fdd, &p, nf, df);
    }
    dsp_segment_free(s);
    return status;
}

static void summary(const struct sa_csv_opts *o, const struct sa_record *rec,
                    const struct sa_report *r)
{
    if (o->json) {
        json_t *j =
            json_pack("{s:s, s:I, s:I, s:I, s:I, s:I, s:I, s:I}", "type", "summary", "n_rows",
                      (json_int_t)rec->n, "n_malformed", (json_int_t)rec->n_malformed,
                      "n_nonfinite", (json_int_t)rec->n_nonfinite, "n_missing_rows",
                      (json_int_t)rec->n_gap, "n_segments", (json_int_t)r->segs, "n_invalid",
                      (json_int_t)r->invalid_segs, "n_windows", (json_int_t)r->windows);
        json_dumpf(j, r->out, JSON_COMPACT | JSON_PRESERVE_ORDER);
        fputc('\n', r->out);
        json_decref(j);
    }
    fprintf(stderr,
            "scour-analyze: %zu rows, %zu malformed lines, %zu non-finite values, %zu rows "
            "missing from the time column; %u segments (%u invalid), %u complete windows, %u "
            "alerts\n",
            rec->n, rec->n_malformed, rec->n_nonfinite, rec->n_gap, r->segs, r->invalid_segs,
            r->windows, r->alerts);
}

/* The record through the pipeline with cfg; prints everything. The exit status. */
static int analyse(const struct sa_csv_opts *o, const struct scd_config *cfg,
                   const struct sa_record *rec, const char *rate_from, FILE *out)
{
    uint64_t seg = scd_config_segment_samples(cfg);
    if (rec->n < seg) {
        fprintf(stderr,
                "scour-analyze: %s: %zu rows (%.6g s) is shorter than one segment of %llu "
                "rows (%.6g s at %.6g Hz)\n",
                o->path, rec->n, (double)rec->n / cfg->analysis.sample_rate_hz,
                (unsigned long long)seg, cfg->analysis.segment_s, cfg->analysis.sample_rate_hz);
        return 1;
    }
    struct sa_report r = {.out = out,
                          .json = o->json,
                          .segments = 1,
                          .ref_shape = o->ref,
                          .fs = cfg->analysis.sample_rate_hz,
                          .seg_len = seg};
    struct scd_pipeline *pl = NULL;
    char err[512];
    if (scd_pipeline_new(cfg, sa_report_window, &r, &pl, err, sizeof(err)) < 0) {
        fprintf(stderr, "scour-analyze: %s\n", err);
        return 2;
    }
    struct dsp_segment_params p;
    scd_pipeline_dsp_params(cfg, &p);
    sa_print_params(&r, &p, rate_from);
    sa_report_begin(&r);
    feed(pl, rec);
    scd_pipeline_flush(pl);
    scd_pipeline_free(pl);
    size_t rest = rec->n % seg;
    if (rest)
        fprintf(stderr, "scour-analyze: the last %zu rows (%.6g s) do not fill a segment\n", rest,
                (double)rest / r.fs);
    int status = o->modes > 0 || o->plot ? whole_record(o, cfg, rec, &r) : 0;
    summary(o, rec, &r);
    return status;
}

int sa_csv_run(const struct sa_csv_opts *o, FILE *out, FILE *diag)
{
    struct scd_config base, cfg;
    if (sa_config_base(o->config, &base, diag) < 0)
        return 1;
    FILE *f = strcmp(o->path, "-") == 0 ? stdin : fopen(o->path, "r");
    if (!f) {
        fprintf(diag, "scour-analyze: %s: %s\n", o->path, strerror(errno));
        return 1;
    }
    struct sa_record rec;
    int err = sa_csv_read(f, o->path, o->ncols ? o->cols : NULL, o->ncols, &rec, diag);
    if (f != stdin)
        fclose(f);
    if (err < 0) {
        if (err != -EINVAL)
            fprintf(diag, "scour-analyze: %s: %s\n", o->path, strerror(-err));
        return 1;
    }
    int status = 1;
    struct sa_overrides ov = o->ov;
    double fs;
    const char *from = "config";
    if (rec.nch < SA_NCH)
        fprintf(diag, "scour-analyze: %s: %zu acceleration columns; S1, S2 and S3 are needed\n",
                o->path, rec.nch);
    else if (choose_rate(o, &rec, &base, &ov, &fs, &from) == 0)
        status =
            sa_config_apply(&base, &ov, &cfg, diag) < 0 ? 2 : analyse(o, &cfg, &rec, from, out);
    sa_record_free(&rec);
    if (fflush(out) != 0)
        status = 1;
    return status;
}
