/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Messages for dsp error codes and invalid-segment reasons. */
#include <string.h>

#include "dsp/dsp_error.h"

const char *dsp_strerror(int err)
{
    switch (err) {
    case 0:
        return "success";
    case -EINVAL:
        return "invalid argument or parameter";
    case -ENOMEM:
        return "out of memory";
    case -ENOENT:
        return "no spectral peak found";
    case DSP_ESVD:
        return "SVD / eigen decomposition did not converge (LAPACK info > 0)";
    default:
        return "unknown dsp error";
    }
}

const char *dsp_reason_name(enum dsp_invalid_reason r)
{
    switch (r) {
    case DSP_SEG_OK:
        return "ok";
    case DSP_SEG_TOO_FEW_VALID:
        return "too_few_valid";
    case DSP_SEG_FLAT_CHANNEL:
        return "flat_channel";
    case DSP_SEG_NO_PEAK:
        return "no_peak";
    case DSP_SEG_SVD_FAILED:
        return "svd_failed";
    case DSP_SEG_MSR_UNDEFINED:
        return "msr_undefined";
    case DSP_SEG_OVERFLOW:
        return "overflow";
    }
    return "unknown";
}
