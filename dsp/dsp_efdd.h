/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Enhanced FDD: damping ratio (and frequency) from the first singular value around a peak.
 *
 * The "SDOF bell": lines around the peak whose first singular vector has MAC >= mac_threshold
 * with the peak's vector (contiguous, at most max_halfwidth lines each side, within the range
 * decomposed). The bell of s1 (zero elsewhere) goes through an inverse real FFT of length nfft
 * to the normalised auto-correlation function of the SDOF system. The damping comes from the
 * logarithmic decrement of its extrema between the levels r_hi and r_lo of the normalised
 * correlation (least-squares line through ln|extremum| against extremum index; delta = -2*slope
 * because extrema are half a period apart), zeta = delta / sqrt(4 pi^2 + delta^2); the frequency
 * from the zero crossings in the same interval (least-squares period), corrected for damping.
 * Bias: the Welch window's leakage widens the bell; keep the window's main lobe (about 2 fs /
 * nperseg for Hann) well below the half-power bandwidth 2 zeta f. See tests/unit/test_dsp_efdd.c.
 */
#ifndef DSP_EFDD_H
#define DSP_EFDD_H

#include <complex.h>
#include <stddef.h>

struct dsp_efdd;

struct dsp_efdd_params {
    size_t nch;           /* channels of the sv / u1 arrays */
    size_t nfft;          /* FFT length the spectra were made with; nf = nfft/2 + 1 */
    double fs;            /* Hz, sample rate of the spectra (fs / nfft per line) */
    double mac_threshold; /* e.g. 0.8 */
    size_t max_halfwidth; /* lines, e.g. nfft / 64 */
    double r_hi, r_lo;    /* correlation levels bounding the fit, e.g. 0.9 and 0.1 */
};

struct dsp_efdd_result {
    double zeta;      /* damping ratio (fraction of critical) */
    double f_hz;      /* undamped natural frequency from the zero crossings */
    size_t n_extrema; /* extrema used in the fit (>= 3 for a result) */
    size_t line_lo;   /* bell: lines [line_lo, line_hi) */
    size_t line_hi;
};

/* Plans the inverse FFT and allocates into *ret. 0, -EINVAL or -ENOMEM; *ret untouched on
 * failure. */
int dsp_efdd_new(const struct dsp_efdd_params *p, struct dsp_efdd **ret);
struct dsp_efdd *dsp_efdd_free(struct dsp_efdd *e); /* accepts NULL; returns NULL */

/* sv: [nf x nch], u1: [nf x nch] (as from dsp_fdd, valid on lines [lo, hi)); peak: peak line.
 * Returns 0, -EINVAL, or -ENOENT (fewer than 3 usable extrema). Never allocates. */
int dsp_efdd_execute(struct dsp_efdd *e, const double *sv, const double complex *u1, size_t lo,
                     size_t hi, size_t peak, struct dsp_efdd_result *ret);

#endif
