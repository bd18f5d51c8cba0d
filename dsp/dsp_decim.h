/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Integer decimation with an anti-alias FIR filter.
 *
 * Filter: linear-phase windowed-sinc (Blackman), 64*q + 1 taps, cut-off (-6 dB) at 0.45 * fs_out
 * (0.9 of the output Nyquist frequency); passband flat to about 0.8 of the output Nyquist,
 * stopband (Blackman side lobes, about -74 dB) from the output Nyquist on. Output sample k is
 * centred on input sample k*q (no delay). Near the record ends the input is mirrored (x[-i] =
 * x[i]). A non-finite input sample under the filter support makes the output sample NaN, so invalid
 * samples stay marked after decimation.
 */
#ifndef DSP_DECIM_H
#define DSP_DECIM_H

#include <stddef.h>

struct dsp_decim;

struct dsp_decim_params {
    size_t nch;  /* channels, 1..DSP_MAX_CH */
    size_t n_in; /* input rows per call */
    size_t q;    /* decimation factor, 1..64 (1 = copy) */
};

/* Allocates the filter into *ret. 0, -EINVAL or -ENOMEM; *ret untouched on failure. */
int dsp_decim_new(const struct dsp_decim_params *p, struct dsp_decim **ret);
struct dsp_decim *dsp_decim_free(struct dsp_decim *d); /* accepts NULL; returns NULL */

/* Output rows for the configured input: n_in / q (floor). */
size_t dsp_decim_n_out(const struct dsp_decim *d);

/* x: [n_in x nch] row-major input; ret_y: [n_out x nch] row-major output. Never allocates.
 * Returns 0 or -EINVAL. */
int dsp_decim_execute(const struct dsp_decim *d, const double *x, double *ret_y);

#endif
