/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Data windows (periodic, as scipy.signal.get_window with fftbins=True). */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "dsp/dsp_window.h"

int dsp_window_fill(enum dsp_window_kind kind, size_t n, double *ret_w)
{
    if (n == 0 || !ret_w)
        return -EINVAL;
    for (size_t i = 0; i < n; i++) {
        double c = cos(2.0 * M_PI * (double)i / (double)n);
        switch (kind) {
        case DSP_WINDOW_HANN:
            ret_w[i] = 0.5 - 0.5 * c;
            break;
        case DSP_WINDOW_HAMMING:
            ret_w[i] = 0.54 - 0.46 * c;
            break;
        case DSP_WINDOW_RECT:
            ret_w[i] = 1.0;
            break;
        default:
            return -EINVAL;
        }
    }
    return 0;
}

int dsp_window_parse(const char *name, enum dsp_window_kind *ret_kind)
{
    if (!name || !ret_kind)
        return -EINVAL;
    if (strcmp(name, "hann") == 0 || strcmp(name, "hanning") == 0)
        *ret_kind = DSP_WINDOW_HANN;
    else if (strcmp(name, "hamming") == 0)
        *ret_kind = DSP_WINDOW_HAMMING;
    else if (strcmp(name, "rect") == 0 || strcmp(name, "boxcar") == 0)
        *ret_kind = DSP_WINDOW_RECT;
    else
        return -EINVAL;
    return 0;
}
