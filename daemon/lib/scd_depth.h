/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_depth: the interval of a scour depth read from a calibration curve with an uncertainty
 * band (bridge-sim calibrate --bridge FITTED writes the band as the 4th and 5th values of each
 * [calibration] point).
 *
 * The curve is a column col[n] (MSR or f at depth[n], depth[0] = 0, strictly increasing) turned
 * into relative changes r_i = col_i / col_0 - 1 (strictly monotone, as scd_decision requires),
 * with the model's standard deviation sd_i of r_i (0 at depth 0). A measured relative change
 * rel with its own standard deviation s (the test statistic's: |rel| / |z or t|) is consistent
 * with depth d when |r(d) - rel| <= Z sqrt(sd(d)^2 + s^2), Z = SCD_DEPTH_Z (95 %); the
 * interval is [lo, hi] of those depths on the piecewise-linear curve. When even the deepest
 * point's upper edge does not reach rel, hi is the deepest depth and hi_beyond is set (the
 * truth may lie beyond the curve: said, not hidden).
 */
#ifndef SCD_DEPTH_H
#define SCD_DEPTH_H

#include <stdbool.h>
#include <stddef.h>

#define SCD_DEPTH_Z 1.959963984540054 /* two-sided 95 % of a normal distribution */

struct scd_depth_interval {
    double lo_m, hi_m; /* m */
    bool hi_beyond;    /* the upper end is beyond the curve's deepest point */
};

/* depth[n], col[n], sd[n] (sd may be NULL: no model band), n >= 2; rel and s as above (s >= 0).
 * Returns 0, or -EINVAL for bad arguments (ret untouched). */
int scd_depth_interval(const double *depth, const double *col, const double *sd, size_t n,
                       double rel, double s, struct scd_depth_interval *ret);

/* The standard deviation of a relative change from its test statistic (z or Welch t):
 * |rel / stat|; 0 when stat is +-DBL_MAX (no scatter), NAN when stat is 0. */
double scd_depth_rel_sd(double rel, double stat);

#endif
