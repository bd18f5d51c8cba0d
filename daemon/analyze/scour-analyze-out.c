/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scour-analyze: the per-segment and mode lines of the CSV analysis, as an aligned table or JSON
 * lines (jansson; NaN becomes null). The window lines are scour-analyze-report.c's. */
#include <complex.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>

#include "daemon/analyze/scour-analyze.h"

static json_t *num(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static void emit(const struct sa_report *o, json_t *j)
{
    json_dumpf(j, o->out, JSON_COMPACT | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(10));
    fputc('\n', o->out);
    json_decref(j);
}

void sa_print_params(const struct sa_report *o, const struct dsp_segment_params *p,
                     const char *rate_from)
{
    if (o->json) {
        json_t *j = json_object();
        json_object_set_new(j, "type", json_string("config"));
        json_object_set_new(j, "fs_hz", num(p->fs));
        json_object_set_new(j, "fs_from", json_string(rate_from));
        json_object_set_new(j, "segment_s", num((double)p->n / p->fs));
        json_object_set_new(j, "nch", json_integer((json_int_t)p->nch));
        json_object_set_new(j, "nperseg", json_integer((json_int_t)p->nperseg));
        json_object_set_new(j, "noverlap", json_integer((json_int_t)p->noverlap));
        json_object_set_new(j, "nfft", json_integer((json_int_t)p->nfft));
        json_object_set_new(j, "decim", json_integer((json_int_t)p->decim));
        json_object_set_new(j, "band_lo_hz", num(p->band_lo));
        json_object_set_new(j, "band_hi_hz", num(p->band_hi));
        json_object_set_new(j, "estimator", json_string(dsp_msr_estimator_name(p->estimator)));
        emit(o, j);
        return;
    }
    fprintf(o->out,
            "# fs %.6g Hz (%s), segment %.6g s, Welch nperseg %zu overlap %zu nfft %zu, band "
            "%.6g-%.6g Hz, MSR estimator %s\n",
            p->fs, rate_from, (double)p->n / p->fs, p->nperseg, p->noverlap, p->nfft, p->band_lo,
            p->band_hi, dsp_msr_estimator_name(p->estimator));
}

void sa_print_segment_header(const struct sa_report *o)
{
    fprintf(o->out, "%-8s %4s %9s %6s %-15s %10s %10s %10s %8s %8s %8s %8s %8s %6s\n", "type",
            "idx", "t0_s", "valid", "reason", "f_hz", "msr", "msr_s3", "phase", "sv_rat", "prom_db",
            "mac", "zeta", "vfrac");
}

/* As scd_report names it in the window's segments[]. */
static const char *reason(const struct scd_pipeline_seg *s)
{
    return !s->present    ? "no_data"
           : !s->analysed ? "missing_samples"
                          : dsp_reason_name(s->r.reason);
}

void sa_print_segment(const struct sa_report *o, uint64_t idx, const struct scd_pipeline_seg *s,
                      double mac)
{
    const struct dsp_segment_result *r = &s->r;
    double t0 = (double)(idx * o->seg_len) / o->fs, nan = NAN;
    int ok = s->analysed && r->valid, an = s->analysed;
    if (o->json) {
        json_t *j = json_object();
        json_object_set_new(j, "type", json_string("segment"));
        json_object_set_new(j, "index", json_integer((json_int_t)idx));
        json_object_set_new(j, "t0_s", num(t0));
        json_object_set_new(j, "valid", json_boolean(ok));
        json_object_set_new(j, "reason", json_string(reason(s)));
        json_object_set_new(j, "f_hz", num(an ? r->f_hz : nan));
        json_object_set_new(j, "msr", num(an ? r->msr : nan));
        json_object_set_new(j, "msr_phase_rad", num(an ? r->msr_phase : nan));
        json_object_set_new(j, "msr_s3", num(an ? r->msr_s3 : nan));
        json_object_set_new(j, "msr_s3_phase_rad", num(an ? r->msr_s3_phase : nan));
        json_object_set_new(j, "msr_svd", num(an ? r->msr_svd : nan));
        json_object_set_new(j, "msr_cross", num(an ? r->msr_cross : nan));
        json_object_set_new(j, "msr_crossref", num(an ? r->msr_crossref : nan));
        json_object_set_new(j, "sv_ratio", num(an ? r->sv_ratio : nan));
        json_object_set_new(j, "prominence_db", num(an ? r->prominence_db : nan));
        json_object_set_new(j, "mac", num(mac));
        json_object_set_new(j, "zeta", num(an ? r->zeta : nan));
        json_object_set_new(j, "f_efdd_hz", num(an ? r->f_efdd_hz : nan));
        json_object_set_new(j, "valid_fraction", num(s->present ? s->valid_fraction : 0.0));
        json_object_set_new(j, "block_fraction", num(an ? r->block_fraction : 0.0));
        json_object_set_new(j, "clip_fraction", num(an ? r->clip_fraction : nan));
        json_t *sh = json_array();
        for (size_t i = 0; ok && i < r->nch; i++)
            json_array_append_new(sh, num(creal(r->shape[i])));
        json_object_set_new(j, "shape_re", sh);
        emit(o, j);
        return;
    }
    fprintf(o->out,
            "%-8s %4llu %9.1f %6s %-15s %10.5f %10.5f %10.5f %8.4f %8.2f %8.2f %8.4f %8.5f "
            "%6.3f\n",
            "segment", (unsigned long long)idx, t0, ok ? "yes" : "no", reason(s),
            an ? r->f_hz : nan, an ? r->msr : nan, an ? r->msr_s3 : nan, an ? r->msr_phase : nan,
            an ? r->sv_ratio : nan, an ? r->prominence_db : nan, mac, an ? r->zeta : nan,
            s->present ? s->valid_fraction : 0.0);
}

void sa_print_mode(const struct sa_report *o, size_t rank, const struct dsp_peak *pk,
                   const double complex *shape, size_t nch)
{
    /* shape as signed reals relative to the largest component (which is real, positive) */
    if (o->json) {
        json_t *j = json_object(), *sh = json_array(), *ph = json_array();
        json_object_set_new(j, "type", json_string("mode"));
        json_object_set_new(j, "rank", json_integer((json_int_t)rank));
        json_object_set_new(j, "f_hz", num(pk->f_hz));
        json_object_set_new(j, "s1", num(pk->s1));
        json_object_set_new(j, "sv_ratio", num(pk->sv_ratio));
        json_object_set_new(j, "prominence_db", num(pk->prominence_db));
        for (size_t i = 0; i < nch; i++) {
            json_array_append_new(sh, num(creal(shape[i])));
            json_array_append_new(ph, num(carg(shape[i])));
        }
        json_object_set_new(j, "shape_re", sh);
        json_object_set_new(j, "shape_phase_rad", ph);
        emit(o, j);
        return;
    }
    fprintf(o->out, "%-8s %4zu f %.5f Hz  s1 %.4g  s1/s2 %.2f  prominence %.1f dB  shape", "mode",
            rank, pk->f_hz, pk->s1, pk->sv_ratio, pk->prominence_db);
    for (size_t i = 0; i < nch; i++)
        fprintf(o->out, " %+.4f", creal(shape[i]));
    fputc('\n', o->out);
}
