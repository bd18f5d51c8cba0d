/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* dsp error codes and invalid-segment reasons.
 *
 * Every dsp function returns 0 (or a count) on success and a negative errno on failure:
 *   -EINVAL  bad parameters or arguments (NULL, sizes, band outside Nyquist, ...)
 *   -ENOMEM  allocation failed (only in _new)
 *   -ENOENT  no peak found where one was asked for
 *   DSP_ESVD (-EDOM): LAPACK returned info > 0 (the SVD / eigen solver did not converge).
 * dsp never logs and never exits; dsp_strerror() gives a message for a program to print.
 */
#ifndef DSP_ERROR_H
#define DSP_ERROR_H

#include <errno.h>

/* LAPACK info > 0: the decomposition did not converge. */
#define DSP_ESVD (-EDOM)

/* Largest channel count any dsp object accepts (fixed-size arrays in result structs). */
#define DSP_MAX_CH 16

/* Why a segment gave no estimate (struct dsp_segment_result.reason). */
enum dsp_invalid_reason {
    DSP_SEG_OK = 0,
    DSP_SEG_TOO_FEW_VALID, /* too many Welch blocks dropped for NaN/Inf/masked samples */
    DSP_SEG_FLAT_CHANNEL,  /* a channel has zero variance (flat or all zero) */
    DSP_SEG_NO_PEAK,       /* first singular value has no interior maximum in the band */
    DSP_SEG_SVD_FAILED,    /* LAPACK did not converge on some line */
    DSP_SEG_MSR_UNDEFINED, /* the S2 component of the shape / cross-spectrum is zero */
    DSP_SEG_OVERFLOW,      /* the spectrum overflowed (samples near DBL_MAX) */
};

/* Static message for a negative error code from dsp (never NULL). */
const char *dsp_strerror(int err);
/* Static name of an invalid-segment reason, e.g. "flat_channel" (never NULL). */
const char *dsp_reason_name(enum dsp_invalid_reason r);

#endif
