/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* libFuzzer: arbitrary bytes as samples (any double: NaN, Inf, subnormal, huge) and a validity
 * mask through dsp_segment_execute; it must return 0 and give either a valid result with finite
 * f and MSR or an invalid one with a reason, never crash or hang. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/dsp_segment.h"

#define N   512
#define NCH 3

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static struct dsp_segment *s;
    static double x[N * NCH];
    static uint8_t valid[N];
    if (!s) {
        struct dsp_segment_params p;
        dsp_segment_params_default(&p);
        p.fs = 10.0, p.n = N, p.nperseg = 128, p.noverlap = 64, p.nfft = 256;
        p.band_lo = 0.5, p.band_hi = 4.0, p.estimator = DSP_MSR_CROSSREF;
        if (dsp_segment_new(&p, &s) < 0)
            abort();
    }
    /* the input tiles the record so that short inputs still fill it */
    memset(x, 0, sizeof(x));
    memset(valid, 1, sizeof(valid));
    if (size > 0) {
        uint8_t *dst = (uint8_t *)x;
        for (size_t i = 0; i < sizeof(x); i++)
            dst[i] = data[i % size];
        for (size_t i = 0; i < N; i++)
            valid[i] = data[(i * 7) % size] != 0xff;
    }
    struct dsp_segment_result r;
    if (dsp_segment_execute(s, x, valid, &r) != 0)
        abort();
    if (r.valid && (!isfinite(r.f_hz) || !isfinite(r.msr)))
        abort();
    if (!r.valid && r.reason == DSP_SEG_OK)
        abort();
    return 0;
}
