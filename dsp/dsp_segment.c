/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* One segment: validate and copy -> decimate -> Welch -> FDD over the band -> peak -> MSR,
 * quality, EFDD. All memory comes from dsp_segment_new. */
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/dsp_decim.h"
#include "dsp/dsp_efdd.h"
#include "dsp/dsp_segment.h"
#include "dsp/dsp_welch.h"

struct dsp_segment {
    struct dsp_segment_params p;
    double ref[DSP_MAX_CH];
    int has_ref;
    int ch_ref;               /* resolved CROSSREF reference, or -1 */
    size_t n_dec, nf, lo, hi; /* decimated rows, lines, band lines [lo, hi) */
    double fs_dec, df;
    double *xin;       /* [n x nch] cleaned copy (masked rows -> NaN) */
    double *xd;        /* [n_dec x nch] decimated (NULL without decimation: xin is used) */
    double complex *G; /* [nf x nch x nch]; the lines flagged in have, from the last execute */
    uint8_t *have;     /* [nf] 1: line of G computed from the current input */
    int g_ok;          /* 0: no Welch block used on the current input (no G at all) */
    /* the lines every execute computes: the band and the set_lines ranges, sorted, merged */
    struct dsp_welch_range wr[1 + DSP_SEGMENT_MAX_LINES];
    size_t nwr;
    struct dsp_decim *decim;
    struct dsp_welch *welch;
    struct dsp_fdd *fdd;  /* band decomposition of each execute */
    struct dsp_fdd *full; /* on-demand decomposition (plots, mode lists) */
    struct dsp_efdd *efdd;
};

void dsp_segment_params_default(struct dsp_segment_params *ret)
{
    memset(ret, 0, sizeof(*ret));
    ret->fs = 100.0;
    ret->nch = 3;
    ret->n = 10000;
    ret->decim = 1;
    ret->nperseg = 2048;
    ret->noverlap = 1024;
    ret->nfft = 8192;
    ret->window = DSP_WINDOW_HANN;
    ret->detrend_mean = 1;
    ret->band_lo = 0.8;
    ret->band_hi = 3.0;
    ret->estimator = DSP_MSR_SVD;
    ret->ch_s1 = 0;
    ret->ch_s2 = 1;
    ret->ch_s3 = 2;
    ret->ch_ref = -1;
    ret->ref_shape = NULL;
    ret->min_valid_blocks = 0.5;
    ret->cross_halfwidth = 8;
    ret->clip_level = 0.0;
    ret->efdd = 1;
    ret->solver = DSP_FDD_ZHEEVD;
}

int dsp_msr_estimator_parse(const char *name, enum dsp_msr_estimator *ret)
{
    if (!name || !ret)
        return -EINVAL;
    if (strcmp(name, "svd") == 0)
        *ret = DSP_MSR_SVD;
    else if (strcmp(name, "cross") == 0)
        *ret = DSP_MSR_CROSS;
    else if (strcmp(name, "crossref") == 0)
        *ret = DSP_MSR_CROSSREF;
    else
        return -EINVAL;
    return 0;
}

const char *dsp_msr_estimator_name(enum dsp_msr_estimator e)
{
    switch (e) {
    case DSP_MSR_SVD:
        return "svd";
    case DSP_MSR_CROSS:
        return "cross";
    case DSP_MSR_CROSSREF:
        return "crossref";
    }
    return "unknown";
}

struct dsp_segment *dsp_segment_free(struct dsp_segment *s)
{
    if (!s)
        return NULL;
    dsp_decim_free(s->decim);
    dsp_welch_free(s->welch);
    dsp_fdd_free(s->fdd);
    dsp_fdd_free(s->full);
    dsp_efdd_free(s->efdd);
    free(s->xin);
    free(s->xd);
    free(s->G);
    free(s->have);
    free(s);
    return NULL;
}

static int ch_ok(int c, size_t nch)
{
    return c >= 0 && (size_t)c < nch;
}

static int validate(const struct dsp_segment_params *p)
{
    if (!(p->fs > 0.0) || !isfinite(p->fs) || p->nch < 2 || p->nch > DSP_MAX_CH || p->n < 1 ||
        p->decim < 1 || p->decim > 64 || p->nperseg < 8 || p->noverlap >= p->nperseg ||
        p->nfft < p->nperseg || p->nfft % 2 || p->n / p->decim < p->nperseg)
        return -EINVAL;
    double nyq = p->fs / (double)p->decim / 2.0;
    if (!(p->band_lo > 0.0) || !(p->band_hi > p->band_lo) || !(p->band_hi <= nyq))
        return -EINVAL;
    if (!ch_ok(p->ch_s1, p->nch) || !ch_ok(p->ch_s2, p->nch) || p->ch_s1 == p->ch_s2)
        return -EINVAL;
    if (p->ch_s3 != -1 &&
        (!ch_ok(p->ch_s3, p->nch) || p->ch_s3 == p->ch_s2 || p->ch_s3 == p->ch_s1))
        return -EINVAL;
    if (p->ch_ref != -1 && !ch_ok(p->ch_ref, p->nch))
        return -EINVAL;
    if (!(p->min_valid_blocks >= 0.0 && p->min_valid_blocks <= 1.0) || !(p->clip_level >= 0.0))
        return -EINVAL;
    for (size_t c = 0; c < p->nch; c++)
        if (!(p->clip_level_ch[c] >= 0.0))
            return -EINVAL;
    if (p->estimator != DSP_MSR_SVD && p->estimator != DSP_MSR_CROSS &&
        p->estimator != DSP_MSR_CROSSREF)
        return -EINVAL;
    int ref = p->ch_ref != -1 ? p->ch_ref : p->ch_s3;
    if (p->estimator == DSP_MSR_CROSSREF && (ref < 0 || ref == p->ch_s1 || ref == p->ch_s2))
        return -EINVAL;
    if (p->ref_shape) {
        for (size_t i = 0; i < p->nch; i++)
            if (!isfinite(p->ref_shape[i]))
                return -EINVAL;
    }
    return 0;
}

int dsp_segment_new(const struct dsp_segment_params *p, struct dsp_segment **ret)
{
    int err = p && ret ? validate(p) : -EINVAL;
    struct dsp_segment *s = NULL;
    if (err < 0)
        goto fail;
    err = -ENOMEM;
    s = calloc(1, sizeof(*s));
    if (!s)
        goto fail;
    s->p = *p;
    s->p.ref_shape = NULL;
    if (p->ref_shape) {
        memcpy(s->ref, p->ref_shape, p->nch * sizeof(double));
        s->has_ref = 1;
    }
    int ref = p->ch_ref != -1 ? p->ch_ref : p->ch_s3;
    s->ch_ref = (ref >= 0 && ref != p->ch_s1 && ref != p->ch_s2) ? ref : -1;
    const size_t nch = p->nch;
    s->n_dec = p->n / p->decim;
    s->fs_dec = p->fs / (double)p->decim;
    s->nf = p->nfft / 2 + 1;
    s->df = s->fs_dec / (double)p->nfft;
    s->xin = malloc(p->n * nch * sizeof(double));
    s->G = malloc(s->nf * nch * nch * sizeof(double complex));
    s->have = calloc(s->nf, 1);
    if (!s->xin || !s->G || !s->have)
        goto fail;
    if (p->decim > 1) {
        struct dsp_decim_params dp = {.nch = nch, .n_in = p->n, .q = p->decim};
        err = dsp_decim_new(&dp, &s->decim);
        if (err < 0)
            goto fail;
        s->xd = malloc(s->n_dec * nch * sizeof(double));
        err = -ENOMEM;
        if (!s->xd)
            goto fail;
    }
    struct dsp_welch_params wp = {.fs = s->fs_dec,
                                  .nch = nch,
                                  .nperseg = p->nperseg,
                                  .noverlap = p->noverlap,
                                  .nfft = p->nfft,
                                  .window = p->window,
                                  .detrend_mean = p->detrend_mean};
    err = dsp_welch_new(&wp, &s->welch);
    if (err < 0)
        goto fail;
    struct dsp_fdd_params fp = {.nch = nch, .nf = s->nf, .solver = p->solver};
    err = dsp_fdd_new(&fp, &s->fdd);
    if (err < 0)
        goto fail;
    err = dsp_fdd_new(&fp, &s->full);
    if (err < 0)
        goto fail;
    /* band lines: one line of margin each side so the band edges can be interior peaks */
    size_t lo = (size_t)floor(p->band_lo / s->df), hi = (size_t)ceil(p->band_hi / s->df) + 2;
    s->lo = lo > 0 ? lo - 1 : 0;
    s->hi = hi < s->nf ? hi : s->nf;
    err = -EINVAL;
    if (s->hi < s->lo + 3)
        goto fail;
    s->wr[0] = (struct dsp_welch_range){s->lo, s->hi};
    s->nwr = 1;
    if (p->efdd) {
        size_t hw = p->nfft / 64 > 4 ? p->nfft / 64 : 4;
        struct dsp_efdd_params ep = {.nch = nch,
                                     .nfft = p->nfft,
                                     .fs = s->fs_dec,
                                     .mac_threshold = 0.8,
                                     .max_halfwidth = hw,
                                     .r_hi = 0.9,
                                     .r_lo = 0.1};
        err = dsp_efdd_new(&ep, &s->efdd);
        if (err < 0)
            goto fail;
    }
    *ret = s;
    return 0;
fail:
    dsp_segment_free(s);
    return err;
}

size_t dsp_segment_nf(const struct dsp_segment *s)
{
    return s->nf;
}

double dsp_segment_df(const struct dsp_segment *s)
{
    return s->df;
}

const double complex *dsp_segment_G(const struct dsp_segment *s)
{
    return s->G;
}

/* The input of the Welch runs: the decimated rows, or the cleaned copy. */
static const double *welch_input(const struct dsp_segment *s)
{
    return s->decim ? s->xd : s->xin;
}

int dsp_segment_set_lines(struct dsp_segment *s, size_t n, const size_t *lo, const size_t *hi)
{
    if (!s || n > DSP_SEGMENT_MAX_LINES || (n && (!lo || !hi)))
        return -EINVAL;
    for (size_t i = 0; i < n; i++)
        if (lo[i] >= hi[i] || hi[i] > s->nf)
            return -EINVAL;
    struct dsp_welch_range r[1 + DSP_SEGMENT_MAX_LINES];
    size_t nr = 0;
    r[nr++] = (struct dsp_welch_range){s->lo, s->hi};
    for (size_t i = 0; i < n; i++) { /* insertion by lo */
        size_t k = nr++;
        for (; k > 0 && r[k - 1].lo > lo[i]; k--)
            r[k] = r[k - 1];
        r[k] = (struct dsp_welch_range){lo[i], hi[i]};
    }
    /* overlapping or adjacent ranges merged: each line accumulated once (the same numbers) */
    s->nwr = 0;
    for (size_t i = 0; i < nr; i++) {
        struct dsp_welch_range *t = s->nwr ? &s->wr[s->nwr - 1] : NULL;
        if (t && r[i].lo <= t->hi)
            t->hi = r[i].hi > t->hi ? r[i].hi : t->hi;
        else
            s->wr[s->nwr++] = r[i];
    }
    return 0; /* G and its flags stay those of the last execute */
}

int dsp_segment_spectra(struct dsp_segment *s, size_t lo, size_t hi)
{
    if (!s || !s->g_ok || lo >= hi || hi > s->nf)
        return -EINVAL;
    while (lo < hi && s->have[lo]) /* the lines already there are not computed again */
        lo++;
    while (hi > lo && s->have[hi - 1])
        hi--;
    if (lo == hi)
        return 0;
    /* the lines beyond those of the execute, from the same input: the same numbers */
    int err = dsp_welch_execute_lines(s->welch, welch_input(s), s->n_dec, NULL, lo, hi, s->G);
    if (err < 0)
        return err;
    memset(s->have + lo, 1, hi - lo);
    return 0;
}

struct dsp_fdd *dsp_segment_decompose(struct dsp_segment *s, size_t lo, size_t hi, int *ret_err)
{
    int err = dsp_segment_spectra(s, lo, hi);
    if (err >= 0)
        err = dsp_fdd_execute(s->full, s->G, lo, hi);
    if (ret_err)
        *ret_err = err;
    return err < 0 ? NULL : s->full;
}

/* Copies x into xin with masked rows set to NaN; counts valid and clipped samples and finds
 * flat channels. Returns 1 if some channel is flat (no two different valid values). */
static int load_input(struct dsp_segment *s, const double *x, const uint8_t *valid,
                      struct dsp_segment_result *ret)
{
    const size_t nch = s->p.nch, n = s->p.n;
    double vmin[DSP_MAX_CH], vmax[DSP_MAX_CH];
    for (size_t c = 0; c < nch; c++) {
        vmin[c] = INFINITY;
        vmax[c] = -INFINITY;
    }
    size_t nvalid = 0, nclip = 0;
    double clip[DSP_MAX_CH];
    for (size_t c = 0; c < nch; c++)
        clip[c] = s->p.clip_level_ch[c] > 0.0 ? s->p.clip_level_ch[c] : s->p.clip_level;
    for (size_t r = 0; r < n; r++) {
        const double *src = x + r * nch;
        double *dst = s->xin + r * nch;
        int row_ok = !valid || valid[r];
        for (size_t c = 0; c < nch; c++) {
            double v = src[c];
            if (!row_ok || !isfinite(v)) {
                dst[c] = NAN;
                continue;
            }
            dst[c] = v;
            nvalid++;
            if (clip[c] > 0.0 && fabs(v) >= clip[c])
                nclip++;
            if (v < vmin[c])
                vmin[c] = v;
            if (v > vmax[c])
                vmax[c] = v;
        }
    }
    ret->valid_fraction = (double)nvalid / (double)(n * nch);
    ret->clip_fraction = nvalid ? (double)nclip / (double)nvalid : 0.0;
    int flat = 0;
    for (size_t c = 0; c < nch; c++)
        if (!(vmax[c] > vmin[c]))
            flat = 1;
    return flat;
}

/* sum over peak +- h (within the band) of G[a][r] / sum G[b][r], as a signed real. */
static double cross_ratio(const struct dsp_segment *s, size_t peak, int a, int b, int r,
                          double *ret_phase)
{
    const size_t nch = s->p.nch, h = s->p.cross_halfwidth;
    size_t k0 = peak >= s->lo + h ? peak - h : s->lo, k1 = peak + h + 1;
    if (k1 > s->hi)
        k1 = s->hi;
    double complex num = 0, den = 0;
    for (size_t k = k0; k < k1; k++) {
        const double complex *G = s->G + k * nch * nch;
        num += G[(size_t)a * nch + (size_t)r];
        den += G[(size_t)b * nch + (size_t)r];
    }
    return dsp_signed_ratio(num, den, ret_phase);
}

static void clear_result(struct dsp_segment_result *ret, size_t nch)
{
    memset(ret, 0, sizeof(*ret));
    ret->nch = nch;
    ret->f_hz = ret->msr = ret->msr_phase = ret->msr_s3 = ret->msr_s3_phase = NAN;
    ret->msr_svd = ret->msr_cross = ret->msr_crossref = NAN;
    ret->sv_ratio = ret->prominence_db = ret->mac = NAN;
    ret->zeta = ret->f_efdd_hz = NAN;
}

int dsp_segment_execute(struct dsp_segment *s, const double *x, const uint8_t *valid,
                        struct dsp_segment_result *ret)
{
    if (!s || !x || !ret)
        return -EINVAL;
    const size_t nch = s->p.nch;
    const int s1 = s->p.ch_s1, s2 = s->p.ch_s2, s3 = s->p.ch_s3;
    clear_result(ret, nch);
    ret->reason = DSP_SEG_OK;
    s->g_ok = 0;
    if (load_input(s, x, valid, ret)) {
        ret->reason = DSP_SEG_FLAT_CHANNEL;
        return 0;
    }
    if (s->decim)
        dsp_decim_execute(s->decim, s->xin, s->xd);
    /* the band's lines and those of set_lines only, in one pass: the analysis reads no other
     * (dsp_segment_spectra adds them) */
    int used =
        dsp_welch_execute_ranges(s->welch, welch_input(s), s->n_dec, NULL, s->wr, s->nwr, s->G);
    if (used < 0)
        return used;
    if (used > 0) {
        memset(s->have, 0, s->nf);
        for (size_t i = 0; i < s->nwr; i++)
            memset(s->have + s->wr[i].lo, 1, s->wr[i].hi - s->wr[i].lo);
        s->g_ok = 1;
    }
    size_t nb = dsp_welch_nblocks(s->welch, s->n_dec);
    ret->block_fraction = nb ? (double)used / (double)nb : 0.0;
    if (used == 0 || ret->block_fraction < s->p.min_valid_blocks) {
        ret->reason = DSP_SEG_TOO_FEW_VALID;
        return 0;
    }
    /* a channel whose valid blocks carry no power is flat as far as the spectrum goes */
    for (size_t c = 0; c < nch; c++) {
        double pw = 0.0;
        for (size_t k = s->lo; k < s->hi; k++)
            pw += creal(s->G[k * nch * nch + c * nch + c]);
        if (!isfinite(pw)) {
            ret->reason = DSP_SEG_OVERFLOW;
            return 0;
        }
        if (!(pw > 0.0)) {
            ret->reason = DSP_SEG_FLAT_CHANNEL;
            return 0;
        }
    }
    /* cross terms can overflow where the auto terms did not; LAPACK gets finite input only */
    for (size_t k = s->lo; k < s->hi; k++)
        for (size_t i = 0; i < nch * nch; i++)
            if (!isfinite(creal(s->G[k * nch * nch + i])) ||
                !isfinite(cimag(s->G[k * nch * nch + i]))) {
                ret->reason = DSP_SEG_OVERFLOW;
                return 0;
            }
    if (dsp_fdd_execute(s->fdd, s->G, s->lo, s->hi) < 0) {
        ret->reason = DSP_SEG_SVD_FAILED;
        return 0;
    }
    struct dsp_peak pk;
    if (dsp_fdd_peak(s->fdd, s->lo, s->hi, s->df, &pk) < 0 || pk.f_hz < s->p.band_lo - s->df ||
        pk.f_hz > s->p.band_hi + s->df) {
        ret->reason = DSP_SEG_NO_PEAK;
        return 0;
    }
    ret->f_hz = pk.f_hz;
    ret->peak_line = pk.line;
    ret->sv_ratio = pk.sv_ratio;
    ret->prominence_db = pk.prominence_db;
    const double complex *u = dsp_fdd_u1(s->fdd) + pk.line * nch;
    memcpy(ret->shape, u, nch * sizeof(double complex));
    if (s->has_ref)
        ret->mac = dsp_mac_real(u, s->ref, nch);

    double ph_svd, ph_cross, ph_cref = NAN;
    ret->msr_svd = dsp_signed_ratio(u[s1], u[s2], &ph_svd);
    ret->msr_cross = cross_ratio(s, pk.line, s1, s2, s2, &ph_cross);
    if (s->ch_ref >= 0)
        ret->msr_crossref = cross_ratio(s, pk.line, s1, s2, s->ch_ref, &ph_cref);
    switch (s->p.estimator) {
    case DSP_MSR_SVD:
        ret->msr = ret->msr_svd;
        ret->msr_phase = ph_svd;
        if (s3 >= 0)
            ret->msr_s3 = dsp_signed_ratio(u[s3], u[s2], &ret->msr_s3_phase);
        break;
    case DSP_MSR_CROSS:
        ret->msr = ret->msr_cross;
        ret->msr_phase = ph_cross;
        if (s3 >= 0)
            ret->msr_s3 = cross_ratio(s, pk.line, s3, s2, s2, &ret->msr_s3_phase);
        break;
    case DSP_MSR_CROSSREF:
        ret->msr = ret->msr_crossref;
        ret->msr_phase = ph_cref;
        if (s3 >= 0)
            ret->msr_s3 = cross_ratio(s, pk.line, s3, s2, s1, &ret->msr_s3_phase);
        break;
    }
    if (s->efdd) {
        struct dsp_efdd_result er;
        if (dsp_efdd_execute(s->efdd, dsp_fdd_sv(s->fdd), dsp_fdd_u1(s->fdd), s->lo, s->hi, pk.line,
                             &er) == 0) {
            ret->zeta = er.zeta;
            ret->f_efdd_hz = er.f_hz;
        }
    }
    if (!isfinite(ret->msr)) {
        ret->reason = DSP_SEG_MSR_UNDEFINED;
        return 0;
    }
    ret->valid = 1;
    return 0;
}
