/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_decision_depth: the depth estimate of a window from the calibration curve, and its
 * interval (the rules: scd_decision.h, "Depth estimate"). */
#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_decision_state.h"
#include "daemon/lib/scd_depth.h"

#include <math.h>

bool scd_decision_f_curve_present(const struct scd_decision_params *p)
{
    return p->n_cal >= 2 && p->cal_f_hz[0] != 0.0;
}

/* Depth from a measured relative change against one calibration column (piecewise linear in
 * the relative change, which is strictly monotone in depth). */
static double depth_from(const struct scd_decision_params *p, const double *col, double rel,
                         bool *ret_beyond)
{
    size_t n = p->n_cal;
    /* u_i = sgn * (col_i / col_0 - 1) increases with depth */
    double sgn = col[n - 1] / col[0] - 1.0 > 0.0 ? 1.0 : -1.0;
    double u = sgn * rel;
    *ret_beyond = false;
    if (u <= 0.0)
        return p->cal_depth_m[0];
    double u_prev = 0.0;
    for (size_t i = 1; i < n; i++) {
        double ui = sgn * (col[i] / col[0] - 1.0);
        if (u <= ui) {
            double w = (u - u_prev) / (ui - u_prev);
            return p->cal_depth_m[i - 1] + w * (p->cal_depth_m[i] - p->cal_depth_m[i - 1]);
        }
        u_prev = ui;
    }
    *ret_beyond = true;
    return p->cal_depth_m[n - 1];
}

/* The depth's 95 % interval when the curve has a band (scd_depth.h). */
static void depth_interval(const struct scd_decision_params *p, struct scd_decision_result *r)
{
    r->depth_interval = false;
    r->depth_lo_m = r->depth_hi_m = 0.0;
    r->depth_hi_beyond = false;
    if (!p->cal_band || r->depth_source == SCD_DECISION_DEPTH_NONE)
        return;
    bool msr = r->depth_source == SCD_DECISION_DEPTH_MSR;
    const struct scd_decision_change *c = msr ? &r->msr_vs_baseline : &r->f_vs_baseline;
    double s = scd_depth_rel_sd(c->rel, c->stat);
    struct scd_depth_interval iv;
    if (!isfinite(s) ||
        scd_depth_interval(p->cal_depth_m, msr ? p->cal_msr : p->cal_f_hz,
                           msr ? p->cal_sd_rel_msr : p->cal_sd_rel_f, p->n_cal, c->rel, s, &iv) < 0)
        return;
    r->depth_interval = true;
    r->depth_lo_m = iv.lo_m;
    r->depth_hi_m = iv.hi_m;
    r->depth_hi_beyond = iv.hi_beyond;
}

void scd_decision_estimate_depth(const struct scd_decision_params *p, struct scd_decision_result *r)
{
    r->depth_source = SCD_DECISION_DEPTH_NONE;
    r->depth_m = 0.0;
    r->depth_beyond = false;
    if (p->n_cal < 2)
        return;
    int dm = r->msr_vs_baseline.direction, dfr = r->f_vs_baseline.direction;
    if (r->cls == SCD_DECISION_SCOUR || (r->cls == SCD_DECISION_INDETERMINATE && dm < 0)) {
        r->depth_source = SCD_DECISION_DEPTH_MSR;
        r->depth_m = depth_from(p, p->cal_msr, r->msr_vs_baseline.rel, &r->depth_beyond);
    } else if (r->cls == SCD_DECISION_INDETERMINATE && dfr < 0 && scd_decision_f_curve_present(p)) {
        r->depth_source = SCD_DECISION_DEPTH_F;
        r->depth_m = depth_from(p, p->cal_f_hz, r->f_vs_baseline.rel, &r->depth_beyond);
    }
    depth_interval(p, r);
}
