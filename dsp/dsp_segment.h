/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* One-call analysis of one segment (the object the daemon and scour-analyze use):
 * samples [n x nch] -> (optional decimation) -> Welch cross-PSD -> FDD over the search band ->
 * mode peak -> frequency, MSR, S3/S2, quality figures, (optional) EFDD damping.
 *
 * Create once with the parameters, execute for every segment (never allocates), free at the end.
 * A segment whose data do not allow an estimate is not an error: execute returns 0 and sets
 * result.valid = 0 with a reason, so the window statistics can exclude and count it. Errors
 * (negative returns) are for bad arguments only.
 */
#ifndef DSP_SEGMENT_H
#define DSP_SEGMENT_H

#include <complex.h>
#include <stddef.h>
#include <stdint.h>

#include "dsp/dsp_error.h"
#include "dsp/dsp_fdd.h"
#include "dsp/dsp_window.h"

/* How the mode shape ratio MSR = phi(S1)/phi(S2) is estimated (measured bias and scatter in
 * dsp/README.md):
 *  SVD:      ratio of the components of the first singular vector at the peak line (the paper's).
 *  CROSS:    sum G[S1][S2] / sum G[S2][S2] over peak +- cross_halfwidth lines: unbiased by noise
 *            on S1 (uncorrelated with S2), biased low by noise on S2 (its power adds to G22).
 *  CROSSREF: sum G[S1][R] / sum G[S2][R] with a third channel R as reference (default S3):
 *            unbiased by uncorrelated noise on S1, S2 and R alike (only finite-average scatter).
 * S3/S2 uses the same estimator (CROSSREF with S1 as its reference). */
enum dsp_msr_estimator {
    DSP_MSR_SVD = 0,
    DSP_MSR_CROSS,
    DSP_MSR_CROSSREF,
};

/* "svd" | "cross" | "crossref" -> estimator. Returns 0 or -EINVAL. */
int dsp_msr_estimator_parse(const char *name, enum dsp_msr_estimator *ret);
const char *dsp_msr_estimator_name(enum dsp_msr_estimator e);

struct dsp_segment_params {
    double fs;       /* Hz, sample rate of the input rows */
    size_t nch;      /* channels, 2..DSP_MAX_CH */
    size_t n;        /* rows per segment (e.g. 10000 = 100 s at 100 Hz) */
    size_t decim;    /* integer decimation factor before Welch, 1 = none (see dsp_decim.h) */
    size_t nperseg;  /* Welch block length in (decimated) samples */
    size_t noverlap; /* Welch overlap in samples, < nperseg */
    size_t nfft;     /* FFT length >= nperseg (zero padding), even */
    enum dsp_window_kind window;
    int detrend_mean; /* 1: subtract each Welch block's mean per channel (dsp_welch.h) */
    double band_lo;   /* Hz, mode search band, 0 < band_lo < band_hi <= fs / decim / 2 */
    double band_hi;
    enum dsp_msr_estimator estimator;
    int ch_s1;               /* channel index of S1 (numerator of MSR) */
    int ch_s2;               /* channel index of S2 (denominator) */
    int ch_s3;               /* channel index of S3, or -1 (then msr_s3 is NaN) */
    int ch_ref;              /* reference channel of CROSSREF, or -1 = S3 */
    const double *ref_shape; /* [nch] real reference mode shape for the MAC, or NULL; copied */
    double min_valid_blocks; /* fraction of Welch blocks that must be usable, e.g. 0.5 */
    size_t cross_halfwidth;  /* lines each side of the peak for CROSS/CROSSREF, e.g. 8 */
    double clip_level;       /* |x| >= clip_level counts as clipped (units of x); 0 = off */
    double clip_level_ch[DSP_MAX_CH]; /* per channel, where > 0: overrides clip_level (sensors
                                         of different full scales); 0 = clip_level */
    int efdd;                         /* 1: estimate damping by EFDD (dsp_efdd.h) */
    enum dsp_fdd_solver solver;
};

/* The library's defaults, the paper's analysis (the daemon sets every field its configuration
 * covers, scd_pipeline_dsp_params): fs 100 Hz, nch 3, n 10000 (100 s), decim 1, Hann 2048 /
 * overlap 1024 / nfft 8192, mean removed per block, band 0.8-3 Hz, estimator SVD, S1/S2/S3 =
 * channels 0/1/2, min_valid_blocks 0.5, cross_halfwidth 8 (+-0.1 Hz), no clipping check, EFDD on,
 * zheevd. */
void dsp_segment_params_default(struct dsp_segment_params *ret);

struct dsp_segment_result {
    int valid;                      /* 1: the estimates below are usable */
    enum dsp_invalid_reason reason; /* why not, when valid == 0 */
    double f_hz;                    /* mode frequency, refined between lines (Hz) */
    double msr;            /* MSR = phi(S1)/phi(S2) by the configured estimator, signed real */
    double msr_phase;      /* rad, angle of the complex ratio from the real axis (quality) */
    double msr_s3;         /* phi(S3)/phi(S2), same estimator; NaN without S3 */
    double msr_s3_phase;   /* rad */
    double msr_svd;        /* the SVD estimate, always computed (for comparison) */
    double msr_cross;      /* the CROSS estimate, always computed */
    double msr_crossref;   /* the CROSSREF estimate; NaN without a reference channel */
    double sv_ratio;       /* s1/s2 at the peak line */
    double prominence_db;  /* peak prominence of s1 within the band, dB */
    double mac;            /* MAC of the shape against ref_shape; NaN without one */
    double valid_fraction; /* fraction of input samples valid (finite and not masked) */
    double block_fraction; /* fraction of Welch blocks used */
    double clip_fraction;  /* fraction of valid samples at or beyond their channel's clip level
                              (0 when off) */
    double zeta;           /* EFDD damping ratio; NaN when off or not found */
    double f_efdd_hz;      /* EFDD frequency; NaN when off or not found */
    size_t peak_line;      /* peak line index in the (decimated) spectrum */
    size_t nch;
    double complex shape[DSP_MAX_CH]; /* first singular vector at the peak (unit norm) */
};

struct dsp_segment;

/* Validates everything (band within Nyquist, n / decim >= nperseg, channel indices, ...) and
 * allocates all memory and FFTW plans into *ret. 0, -EINVAL or -ENOMEM; *ret untouched on
 * failure. */
int dsp_segment_new(const struct dsp_segment_params *p, struct dsp_segment **ret);
struct dsp_segment *dsp_segment_free(struct dsp_segment *s); /* accepts NULL; returns NULL */

/* x: [n x nch] row-major samples (units of the sensors, e.g. m/s^2); NaN/Inf mark invalid
 * samples; valid: [n] per-row flags (nonzero = valid) or NULL. Fills *ret (always, also when the
 * segment is invalid). Returns 0, or -EINVAL for NULL arguments. Never allocates. */
int dsp_segment_execute(struct dsp_segment *s, const double *x, const uint8_t *valid,
                        struct dsp_segment_result *ret);

/* Spectra of the last execute (pointers into the object, valid until the next execute/free).
 * execute computes the cross-spectra of the search band's lines only (all it reads) and those
 * of dsp_segment_set_lines; the other lines of G are written by dsp_segment_decompose or
 * dsp_segment_spectra over them. */
size_t dsp_segment_nf(const struct dsp_segment *s);               /* lines, nfft/2 + 1 */
double dsp_segment_df(const struct dsp_segment *s);               /* Hz per line */
const double complex *dsp_segment_G(const struct dsp_segment *s); /* [nf x nch x nch] */
/* Decomposes lines [lo, hi) of the last G (e.g. the whole spectrum for a plot; the lines beyond
 * the band are computed first, from the last execute's input, with the same numbers a full
 * Welch run gives) and returns the FDD object holding them; the band results of the last
 * execute are unaffected. Returns NULL with *ret_err set on failure (-EINVAL: also no usable
 * Welch block in the last execute, or lo >= hi or hi > nf; DSP_ESVD). Never allocates. */
struct dsp_fdd *dsp_segment_decompose(struct dsp_segment *s, size_t lo, size_t hi, int *ret_err);
/* Makes lines [lo, hi) of G those of the last execute's input, without decomposing them (the
 * first step of dsp_segment_decompose; the lines already there are not computed again): for a
 * caller that reads G beyond the band. 0, or -EINVAL (no usable Welch block in the last
 * execute, lo >= hi or hi > nf). Never allocates. */
int dsp_segment_spectra(struct dsp_segment *s, size_t lo, size_t hi);

/* Line ranges every execute computes besides the band: lines [lo[i], hi[i]) of G, i < n, for a
 * caller that reads them after every execute (the daemon's f2 / f3 search). They come from the
 * execute's own Welch pass (every FFT shared: what they cost is the accumulation of their
 * lines, where a dsp_segment_spectra after the execute runs all the FFTs again), the same
 * numbers. n = 0 (the default) removes them: the execute then computes the band only.
 * 0, or -EINVAL (n > DSP_SEGMENT_MAX_LINES, lo[i] >= hi[i], hi[i] > nf). Applies from the next
 * execute; never allocates. */
#define DSP_SEGMENT_MAX_LINES 4
int dsp_segment_set_lines(struct dsp_segment *s, size_t n, const size_t *lo, const size_t *hi);

#endif
