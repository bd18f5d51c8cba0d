/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Welch cross-power-spectral-density matrix for nch channels (FFTW, plans made once).
 *
 * Convention: G[k][i][j] = 2 / (fs * sum(w^2)) * mean over blocks of X_i(f_k) * conj(X_j(f_k)),
 * one-sided density (units^2 / Hz; DC and Nyquist lines not doubled), f_k = k * fs / nfft,
 * k = 0 .. nf-1, nf = nfft/2 + 1. So G = E[X X^H] is Hermitian and its first singular vector is
 * proportional to the mode shape (not its conjugate). scipy.signal.csd(x_j, x_i) gives the same
 * numbers (scipy conjugates its first argument).
 * Blocks of nperseg samples start every nperseg - noverlap samples; each is mean-removed (when
 * detrend_mean), windowed and zero-padded to nfft. A block holding any non-finite sample, or any
 * row masked invalid, is dropped and not averaged.
 */
#ifndef DSP_WELCH_H
#define DSP_WELCH_H

#include <complex.h>
#include <stddef.h>
#include <stdint.h>

#include "dsp/dsp_window.h"

struct dsp_welch;

struct dsp_welch_params {
    double fs;       /* Hz, > 0 */
    size_t nch;      /* channels, 1..DSP_MAX_CH */
    size_t nperseg;  /* samples per block, >= 8 */
    size_t noverlap; /* overlap in samples, < nperseg */
    size_t nfft;     /* FFT length, >= nperseg, even */
    enum dsp_window_kind window;
    int detrend_mean; /* 1: subtract each block's mean per channel (scipy detrend="constant") */
};

/* Plans FFTW (once, FFTW_ESTIMATE: no timing runs at start-up) and allocates all buffers into
 * *ret. 0, -EINVAL or -ENOMEM; *ret untouched on failure. */
int dsp_welch_new(const struct dsp_welch_params *p, struct dsp_welch **ret);
struct dsp_welch *dsp_welch_free(struct dsp_welch *w); /* accepts NULL; returns NULL */

size_t dsp_welch_nf(const struct dsp_welch *w);                /* nfft/2 + 1 lines */
double dsp_welch_df(const struct dsp_welch *w);                /* Hz per line, fs / nfft */
size_t dsp_welch_nblocks(const struct dsp_welch *w, size_t n); /* blocks that fit n rows */

/* x: [n x nch] row-major samples; valid: [n] per-row flags (nonzero = valid) or NULL;
 * ret_G: [nf x nch x nch] row-major, written in full when at least one block is used.
 * Returns the number of blocks averaged (0: ret_G not written, all blocks invalid) or -EINVAL
 * (n < nperseg, NULL). Never allocates. */
int dsp_welch_execute(struct dsp_welch *w, const double *x, size_t n, const uint8_t *valid,
                      double complex *ret_G);
/* The same for lines [lo, hi) only (lo < hi <= nf): the other lines of ret_G are not written,
 * and the lines written are the same numbers as dsp_welch_execute's. The FFTs are the same;
 * what a narrow band saves is the accumulation and scaling of the cross-spectra (a segment
 * analyses 0.8-3 Hz, about 190 of 4097 lines). -EINVAL also for a bad range. */
int dsp_welch_execute_lines(struct dsp_welch *w, const double *x, size_t n, const uint8_t *valid,
                            size_t lo, size_t hi, double complex *ret_G);

/* Lines [lo, hi) of a spectrum. */
struct dsp_welch_range {
    size_t lo, hi;
};

/* The same for the nr ranges r[0..nr) at once (each lo < hi <= nf, no two overlapping; any
 * order): one pass over the blocks, every FFT shared, so a range beyond the first costs only
 * the accumulation of its lines. The lines written are the same numbers as
 * dsp_welch_execute's. -EINVAL also for nr = 0, a bad or an overlapping range. */
int dsp_welch_execute_ranges(struct dsp_welch *w, const double *x, size_t n, const uint8_t *valid,
                             const struct dsp_welch_range *r, size_t nr, double complex *ret_G);

#endif
