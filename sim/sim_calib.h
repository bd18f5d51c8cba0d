/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_calib: the scour calibration curve of a bridge (MSR and sway frequency against pier
 * scour depth) and its uncertainty band from a fitted bridge file (sim_bridge.h [fitted]).
 *
 * The band is first-order propagation of the covariance of the ln-parameters C (nfit x nfit):
 * var(q(d)) = g(d)' C g(d), g the central-difference derivative (step 1e-3 in ln) of the
 * quantity q at depth d. It is given for the relative changes the decision engine uses,
 * r_msr(d) = msr(d) / msr(0) - 1 and r_f(d) = f(d) / f(0) - 1 (daemon/lib/scd_decision.h), whose
 * uncertainty is smaller than that of msr(d) itself because a common factor cancels; and as a
 * depth half-width, sd_depth(d) = sd(r_msr(d)) / |d r_msr / d depth| (the local slope of the
 * curve): the standard uncertainty of a depth read from the curve when the measured change
 * equals the curve's at d.
 */
#ifndef SIM_CALIB_H
#define SIM_CALIB_H

#include <stddef.h>

#include "sim/sim_bridge.h"
#include "sim/sim_model.h"

/* msr[n], f_hz[n] of the sway mode at depths[n] (m, on the mesh) and temperatures t.
 * 0 or the model's / eigen solver's error. */
int sim_calib_curve(const struct sim_model_params *p, const struct sim_temps *t,
                    const double *depths, size_t n, double *ret_msr, double *ret_f_hz);

struct sim_calib_band {
    double r_msr, r_f;       /* relative changes against depth 0 on the nominal curve */
    double sd_r_msr, sd_r_f; /* their standard deviations from the fit */
    double sd_msr, sd_f_hz;  /* standard deviations of msr and f themselves */
    double sd_depth_m;       /* depth standard uncertainty from sd_r_msr and the slope, m
                                (NAN where the slope is 0) */
};

/* The band of a fitted bridge (b->fitted) at depths[n] (depths[0] = 0, increasing), ret[n].
 * Returns 0, -EINVAL (not fitted, bad depths), or the model's error. */
int sim_calib_band(const struct sim_bridge *b, const struct sim_temps *t, const double *depths,
                   size_t n, struct sim_calib_band *ret);

#endif
