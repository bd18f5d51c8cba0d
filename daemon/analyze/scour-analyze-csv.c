/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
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
#include <sysexits.h>

#include "daemon/analyze/scour-analyze.h"
#include "drivers/drv_text.h"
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
        if (user && drv_text_double(user->value, &unp) == 0 && unp > nf)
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
    const struct sa_plot_module *m;
    if (sa_plot_module_load(&m, stderr) < 0)
        return 1;
    if (m->plot(o->plot, dsp_fdd_sv(fdd), nf, p->nch, df, fmin(fmax, nyq), p->band_lo, p->band_hi,
                ppk) < 0) {
        fprintf(stderr, "scour-analyze: could not write the plot %s\n", o->plot);
        return 1;
    }
    return 0;
}

/* --modes and --plot: the whole record as one, every selected column. 0 or 1. */
static int whole_record(const struct sa_csv_opts *o, const struct scd_config *cfg, const double *x,
                        const struct sa_record *rec, const struct sa_report *out)
{
    struct dsp_segment_params p;
    scd_pipeline_dsp_params(cfg, &p);
    p.n = rec->n - rec->n % p.decim;
    p.nch = rec->nch;
    p.efdd = 0;
    struct dsp_segment *s = NULL;
    int err = dsp_segment_new(&p, &s);
    if (err < 0) {
        fprintf(stderr, "scour-analyze: whole-record analysis: %s\n", dsp_strerror(err));
        return 1;
    }
    struct dsp_segment_result r;
    dsp_segment_execute(s, x, NULL, &r);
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

struct run {
    const struct sa_csv_opts *o;
    FILE *out;
    struct scd_config base, cfg;
    struct sa_report rep;
    struct scd_pipeline *pl;
    const char *from;
    int status;  /* the exit status when start() stops the reading */
    size_t nch;  /* columns of the rows */
    double *all; /* [nall x nch] the whole record, for --modes and --plot */
    size_t nall, capall;
    double buf[4096 * SA_NCH];
};

/* The columns and the rate are known: the configuration, the pipeline, the header lines. */
static int start(void *ctx, const struct sa_record *rec)
{
    struct run *r = ctx;
    const struct sa_csv_opts *o = r->o;
    r->status = 1;
    r->nch = rec->nch;
    if (rec->nch < SA_NCH) {
        fprintf(stderr, "scour-analyze: %s: %zu acceleration columns; S1, S2 and S3 are needed\n",
                o->path, rec->nch);
        return -1;
    }
    struct sa_overrides ov = o->ov;
    double fs;
    if (choose_rate(o, rec, &r->base, &ov, &fs, &r->from) != 0)
        return -1;
    r->status = EX_USAGE;
    if (sa_config_apply(&r->base, &ov, &r->cfg, stderr) < 0)
        return -1;
    r->rep = (struct sa_report){.out = r->out,
                                .json = o->json,
                                .segments = 1,
                                .ref_shape = o->ref,
                                .fs = r->cfg.analysis.sample_rate_hz,
                                .seg_len = scd_config_segment_samples(&r->cfg)};
    char err[512];
    if (scd_pipeline_new(&r->cfg, sa_report_window, &r->rep, &r->pl, err, sizeof(err)) < 0) {
        fprintf(stderr, "scour-analyze: %s\n", err);
        return -1;
    }
    struct dsp_segment_params p;
    scd_pipeline_dsp_params(&r->cfg, &p);
    sa_print_params(&r->rep, &p, r->from);
    sa_report_begin(&r->rep);
    r->status = 0;
    return 0;
}

/* Rows: S1, S2, S3 (the first three columns) into the pipeline; all of them kept for --modes
 * and --plot. */
static int rows(void *ctx, uint64_t index, const double *x, size_t n)
{
    struct run *r = ctx;
    if (r->o->modes > 0 || r->o->plot) {
        if (r->nall + n > r->capall) {
            size_t cap = r->capall ? 2 * r->capall : 65536;
            cap = cap < r->nall + n ? r->nall + n : cap;
            double *a = realloc(r->all, cap * r->nch * sizeof(double));
            if (!a) {
                fprintf(stderr, "scour-analyze: %s\n", strerror(ENOMEM));
                r->status = 1;
                return -1;
            }
            r->all = a;
            r->capall = cap;
        }
        memcpy(r->all + r->nall * r->nch, x, n * r->nch * sizeof(double));
        r->nall += n;
    }
    if (r->nch == SA_NCH)
        return scd_pipeline_samples(r->pl, index, x, n);
    for (size_t i = 0; i < n; i += 4096) {
        size_t m = n - i < 4096 ? n - i : 4096;
        for (size_t k = 0; k < m; k++)
            memcpy(r->buf + k * SA_NCH, x + (i + k) * r->nch, SA_NCH * sizeof(double));
        scd_pipeline_samples(r->pl, index + i, r->buf, m);
    }
    return 0;
}

/* After the last row. The exit status. */
static int finish(struct run *r, const struct sa_record *rec)
{
    const struct sa_csv_opts *o = r->o;
    scd_pipeline_flush(r->pl);
    uint64_t seg = r->rep.seg_len;
    if (rec->n < seg) {
        fprintf(stderr,
                "scour-analyze: %s: %zu rows (%.6g s) is shorter than one segment of %llu "
                "rows (%.6g s at %.6g Hz)\n",
                o->path, rec->n, (double)rec->n / r->rep.fs, (unsigned long long)seg,
                r->cfg.analysis.segment_s, r->rep.fs);
        return 1;
    }
    size_t rest = rec->n % seg;
    if (rest)
        fprintf(stderr, "scour-analyze: the last %zu rows (%.6g s) do not fill a segment\n", rest,
                (double)rest / r->rep.fs);
    int status = o->modes > 0 || o->plot ? whole_record(o, &r->cfg, r->all, rec, &r->rep) : 0;
    summary(o, rec, &r->rep);
    return status;
}

int sa_csv_run(const struct sa_csv_opts *o, FILE *out, FILE *diag)
{
    static struct run r;
    memset(&r, 0, sizeof(r));
    r.o = o;
    r.out = out;
    r.from = "config";
    if (sa_config_base(o->config, &r.base, diag) < 0)
        return 1;
    FILE *f = strcmp(o->path, "-") == 0 ? stdin : fopen(o->path, "r");
    if (!f) {
        fprintf(diag, "scour-analyze: %s: %s\n", o->path, strerror(errno));
        return 1;
    }
    struct sa_record rec;
    struct sa_csv_sink sink = {.start = start, .rows = rows, .ctx = &r};
    int err = sa_csv_read(f, o->path, o->ncols ? o->cols : NULL, o->ncols, &rec, &sink, diag);
    if (f != stdin)
        fclose(f);
    int status = err == -ECANCELED ? r.status : err < 0 ? 1 : finish(&r, &rec);
    if (err < 0 && err != -EINVAL && err != -ECANCELED)
        fprintf(diag, "scour-analyze: %s: %s\n", o->path, strerror(-err));
    r.pl = scd_pipeline_free(r.pl);
    free(r.all);
    if (fflush(out) != 0)
        status = 1;
    return status;
}
