/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Data windows for Welch averaging. */
#ifndef DSP_WINDOW_H
#define DSP_WINDOW_H

#include <stddef.h>

enum dsp_window_kind {
    DSP_WINDOW_HANN = 0, /* periodic Hann (scipy.signal.get_window("hann", n), fftbins) */
    DSP_WINDOW_HAMMING,  /* periodic Hamming */
    DSP_WINDOW_RECT,     /* rectangular (boxcar) */
};

/* Fills ret_w[n] with the window. Returns 0 or -EINVAL (n == 0, unknown kind, NULL). */
int dsp_window_fill(enum dsp_window_kind kind, size_t n, double *ret_w);

/* "hann" | "hamming" | "rect" (also "boxcar") -> kind. Returns 0 or -EINVAL. */
int dsp_window_parse(const char *name, enum dsp_window_kind *ret_kind);

#endif
