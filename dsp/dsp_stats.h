/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Statistics of per-segment estimates over a window: mean, sample standard deviation, COV and
 * count, invalid segments excluded and counted. Welford's update (numerically stable). No
 * allocation; the accumulator is a plain struct. */
#ifndef DSP_STATS_H
#define DSP_STATS_H

#include <stddef.h>
#include <stdint.h>

struct dsp_stats {
    size_t n;         /* valid values */
    size_t n_invalid; /* values excluded (flagged invalid or non-finite) */
    double mean;      /* NaN when n == 0 */
    double std;       /* sample standard deviation (n - 1 denominator); NaN when n < 2 */
    double cov;       /* std / |mean|; NaN when n < 2 or mean == 0 */
};

struct dsp_stats_acc {
    size_t n, n_invalid;
    double mean, m2; /* running mean and sum of squared deviations */
};

void dsp_stats_reset(struct dsp_stats_acc *a);
/* Adds one value; valid == 0 or a non-finite value counts it as invalid instead. */
void dsp_stats_add(struct dsp_stats_acc *a, double value, int valid);
void dsp_stats_result(const struct dsp_stats_acc *a, struct dsp_stats *ret);

/* One call over x[n]; valid: [n] flags or NULL (all valid, non-finite still excluded).
 * Returns 0 or -EINVAL (NULL x with n > 0, NULL ret). */
int dsp_stats_compute(const double *x, const uint8_t *valid, size_t n, struct dsp_stats *ret);

#endif
