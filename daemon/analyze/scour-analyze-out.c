/* scour-analyze: output as an aligned table or JSON lines (jansson; NaN becomes null). */
#include <complex.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>

#include "daemon/analyze/scour-analyze.h"

static json_t *num(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static void emit(const struct sa_out *o, json_t *j)
{
    json_dumpf(j, o->f, JSON_COMPACT | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(10));
    fputc('\n', o->f);
    json_decref(j);
}

void sa_print_header(const struct sa_out *o, const struct dsp_segment_params *p)
{
    if (o->json) {
        json_t *j = json_object();
        json_object_set_new(j, "type", json_string("config"));
        json_object_set_new(j, "fs_hz", num(p->fs));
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
    fprintf(o->f,
            "# fs %.6g Hz, segment %.6g s, Welch nperseg %zu overlap %zu nfft %zu, band "
            "%.6g-%.6g Hz, MSR estimator %s\n",
            p->fs, (double)p->n / p->fs, p->nperseg, p->noverlap, p->nfft, p->band_lo, p->band_hi,
            dsp_msr_estimator_name(p->estimator));
    fprintf(o->f, "%-8s %4s %9s %6s %-13s %10s %10s %10s %8s %8s %8s %8s %8s %6s\n", "type", "idx",
            "t0_s", "valid", "reason", "f_hz", "msr", "msr_s3", "phase", "sv_rat", "prom_db", "mac",
            "zeta", "vfrac");
}

void sa_print_segment(const struct sa_out *o, size_t idx, double t0,
                      const struct dsp_segment_result *r)
{
    if (o->json) {
        json_t *j = json_object();
        json_object_set_new(j, "type", json_string("segment"));
        json_object_set_new(j, "index", json_integer((json_int_t)idx));
        json_object_set_new(j, "t0_s", num(t0));
        json_object_set_new(j, "valid", json_boolean(r->valid));
        json_object_set_new(j, "reason", json_string(dsp_reason_name(r->reason)));
        json_object_set_new(j, "f_hz", num(r->f_hz));
        json_object_set_new(j, "msr", num(r->msr));
        json_object_set_new(j, "msr_phase_rad", num(r->msr_phase));
        json_object_set_new(j, "msr_s3", num(r->msr_s3));
        json_object_set_new(j, "msr_s3_phase_rad", num(r->msr_s3_phase));
        json_object_set_new(j, "msr_svd", num(r->msr_svd));
        json_object_set_new(j, "msr_cross", num(r->msr_cross));
        json_object_set_new(j, "msr_crossref", num(r->msr_crossref));
        json_object_set_new(j, "sv_ratio", num(r->sv_ratio));
        json_object_set_new(j, "prominence_db", num(r->prominence_db));
        json_object_set_new(j, "mac", num(r->mac));
        json_object_set_new(j, "zeta", num(r->zeta));
        json_object_set_new(j, "f_efdd_hz", num(r->f_efdd_hz));
        json_object_set_new(j, "valid_fraction", num(r->valid_fraction));
        json_object_set_new(j, "block_fraction", num(r->block_fraction));
        json_object_set_new(j, "clip_fraction", num(r->clip_fraction));
        json_t *sh = json_array();
        for (size_t i = 0; r->valid && i < r->nch; i++)
            json_array_append_new(sh, num(creal(r->shape[i])));
        json_object_set_new(j, "shape_re", sh);
        emit(o, j);
        return;
    }
    fprintf(o->f,
            "%-8s %4zu %9.1f %6s %-13s %10.5f %10.5f %10.5f %8.4f %8.2f %8.2f %8.4f %8.5f "
            "%6.3f\n",
            "segment", idx, t0, r->valid ? "yes" : "no", dsp_reason_name(r->reason), r->f_hz,
            r->msr, r->msr_s3, r->msr_phase, r->sv_ratio, r->prominence_db, r->mac, r->zeta,
            r->valid_fraction);
}

static void put_stats(json_t *j, const char *name, const struct dsp_stats *s)
{
    char key[64];
    snprintf(key, sizeof(key), "%s_mean", name);
    json_object_set_new(j, key, num(s->mean));
    snprintf(key, sizeof(key), "%s_std", name);
    json_object_set_new(j, key, num(s->std));
    snprintf(key, sizeof(key), "%s_cov", name);
    json_object_set_new(j, key, num(s->cov));
}

void sa_print_window(const struct sa_out *o, size_t idx, size_t first_seg, size_t nseg,
                     int complete, const struct dsp_stats *f, const struct dsp_stats *msr,
                     const struct dsp_stats *msr_s3, const struct dsp_stats *zeta)
{
    if (o->json) {
        json_t *j = json_object();
        json_object_set_new(j, "type", json_string("window"));
        json_object_set_new(j, "index", json_integer((json_int_t)idx));
        json_object_set_new(j, "first_segment", json_integer((json_int_t)first_seg));
        json_object_set_new(j, "complete", json_boolean(complete));
        put_stats(j, "f", f);
        put_stats(j, "msr", msr);
        put_stats(j, "msr_s3", msr_s3);
        put_stats(j, "zeta", zeta);
        json_object_set_new(j, "n_segments", json_integer((json_int_t)nseg));
        json_object_set_new(j, "n_valid", json_integer((json_int_t)msr->n));
        json_object_set_new(j, "n_invalid", json_integer((json_int_t)msr->n_invalid));
        emit(o, j);
        return;
    }
    fprintf(o->f,
            "%-8s %4zu segments %zu-%zu%s: f %.5f +- %.5f Hz (COV %.2f %%), MSR %.5f +- %.5f "
            "(COV %.2f %%), S3/S2 %.5f +- %.5f, valid %zu, invalid %zu\n",
            "window", idx, first_seg, first_seg + nseg - 1, complete ? "" : " (incomplete)",
            f->mean, f->std, 100 * f->cov, msr->mean, msr->std, 100 * msr->cov, msr_s3->mean,
            msr_s3->std, msr->n, msr->n_invalid);
}

void sa_print_mode(const struct sa_out *o, size_t rank, const struct dsp_peak *pk,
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
    fprintf(o->f, "%-8s %4zu f %.5f Hz  s1 %.4g  s1/s2 %.2f  prominence %.1f dB  shape", "mode",
            rank, pk->f_hz, pk->s1, pk->sv_ratio, pk->prominence_db);
    for (size_t i = 0; i < nch; i++)
        fprintf(o->f, " %+.4f", creal(shape[i]));
    fputc('\n', o->f);
}
