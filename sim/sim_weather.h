/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_weather: air temperature over days and the effective temperature of each member that
 * follows it (sim/bridge-model.md, "Weather"), for the `weather` scenario directive and
 * `bridge-sim run --weather`.
 *
 * Air (deg C) at run time t (s):
 *     air(t) = L(t) + A cos(w (c(t) - peak)),   w = 2 pi / 86400 s,   c(t) = clock_s + t
 *     L(t)   = mean + season (t - t0) + D(t)    (the daily mean)
 * D is a seeded random walk: D = 0 at the weather's start t0, a step N(0, drift^2) every 24 h
 * after it (knots t0 + k 86400 s), linear between the knots, so the daily mean moves smoothly
 * and Var D(t0 + n d) = n drift^2.
 *
 * Members (deck, pier, abutment columns): the effective temperature, i.e. the uniform part of
 * the temperature over the member's section (the "uniform temperature component" of
 * EN 1991-1-5, 6.1.3, which drives its stiffness through Eq. 6), is a first-order lag of a
 * drive u(t) = L(t) + g A cos(w (c(t) - peak)):  tau dT/dt = u - T.  A sinusoid comes out
 * with the amplitude ratio 1 / sqrt(1 + (w tau)^2) and the phase lag atan(w tau) / w.
 * Piles: the ground, a lag of tau_piles (30 d) on ground + season (t - t0): no daily cycle, no
 * drift (constant when season = 0).
 * Defaults (a clear day of 10 +- 8 deg C peaking 14:00, chosen to give the member responses
 * observed on such a bridge: deck 10 +- 8 at 15:00, pier 10 +- 4 at 18:00, abutments
 * 10 +- 5 at 17:00); tau is the slowest conduction mode of a concrete wall of thickness H
 * heated on both faces, tau = H^2 / (pi^2 a), a = 1e-6 m^2/s:
 *     deck      tau 1 h   (H 0.19 m)  g 1.05 (sun on the exposed top)   -> +-8.1, peak +59 min
 *     pier      tau 6.6 h (H 0.48 m)  g 1.0                              -> +-4.0, peak +4.0 h
 *     abutment  tau 3.8 h (H 0.37 m)  g 0.9  (shaded by deck, embankment) -> +-5.1, peak +3.0 h
 * The solution is exact (closed form over each linear piece of L), so it does not depend on
 * how often it is asked; a member starts in the periodic steady state of its weather at t0.
 *
 * Use: sim_weather_new (allocates, draws the first drift step), then sim_weather_at with
 * non-decreasing times (no allocation), sim_weather_free.
 */
#ifndef SIM_WEATHER_H
#define SIM_WEATHER_H

#include <stddef.h>
#include <stdint.h>

#include "sim/sim_model.h"

#define SIM_WEATHER_DAY_S 86400.0

enum sim_weather_member {
    SIM_WX_DECK = 0,
    SIM_WX_PIER,
    SIM_WX_ABUTMENT, /* both abutments' columns */
    SIM_WX_PILES,    /* all piles: the ground */
    SIM_WX_MEMBERS
};

struct sim_weather_params {
    double mean_c;                /* daily mean of the air at the start, deg C (10) */
    double amplitude_c;           /* half the daily range of the air, deg C (8) */
    double peak_s;                /* time of day of the air's maximum, s after midnight (14:00) */
    double drift_c;               /* std of the daily mean's step every 24 h, deg C (0: none) */
    double season_c_per_day;      /* linear trend of the daily mean and the ground, deg C/day (0) */
    uint64_t seed;                /* the drift's random stream (1) */
    double every_s;               /* sim_run: the weather is looked at every every_s (60 s) ... */
    double step_c;                /* ... and applied to the model once a member has moved by step_c
                                     (0.1 deg C; 0: at every look) since it was last applied */
    double lag_s[SIM_WX_MEMBERS]; /* first-order time constants, s (3600, 23760, 13680,
                                     30 d) */
    double gain[SIM_WX_PILES];    /* gain of the daily cycle, deck, pier, abutment (1.05, 1.0,
                                     0.9); the mean passes with gain 1 */
    double ground_c;              /* the piles' temperature at the start, deg C (NAN: mean_c) */
};

void sim_weather_params_default(struct sim_weather_params *ret);

/* Parses `key=value` words separated by blanks or commas into ret, starting from base (NULL:
 * the defaults); keys not given keep base's values. Keys and values:
 *   mean=degC amplitude=degC peak=HH:MM[:SS] (or a duration after midnight: 14h)
 *   drift=degC[/day] season=degC[/day] seed=N every=DURATION ground=degC
 *   deck_lag= pier_lag= abutment_lag= piles_lag=DURATION  deck_gain= pier_gain= abutment_gain=X
 * (numbers and durations by drivers/drv_text.h). Returns 0, or -EINVAL with a message naming
 * the key and the rule in err[errlen] (ret untouched). */
int sim_weather_parse(const char *spec, const struct sim_weather_params *base,
                      struct sim_weather_params *ret, char *err, size_t errlen);

/* Air and members at one time. */
struct sim_weather_out {
    double air_c;          /* deg C */
    struct sim_temps temp; /* effective member temperatures, deg C */
};

struct sim_weather;

/* The weather of p starting at run time t0_s (s); clock_s = time of day at run time 0 (s after
 * midnight, 0 .. 86400). Returns 0, -EINVAL (bad parameters), -ENOMEM. */
int sim_weather_new(const struct sim_weather_params *p, double t0_s, double clock_s,
                    struct sim_weather **ret);
struct sim_weather *sim_weather_free(struct sim_weather *w); /* accepts NULL; returns NULL */

/* Air and member temperatures at t_s >= the last time asked (and >= t0). 0, or -EINVAL (time
 * going back, not finite). Does not allocate. */
int sim_weather_at(struct sim_weather *w, double t_s, struct sim_weather_out *ret);

/* The air alone at t_s: cheaper, for every sample. Times at or after the last call of either
 * kind move on as sim_weather_at does; an earlier time (a sample rounded to just before the
 * last update) is evaluated on the current day's piece of the mean. 0 or -EINVAL (not
 * finite). */
int sim_weather_air(struct sim_weather *w, double t_s, double *ret_c);

const struct sim_weather_params *sim_weather_params(const struct sim_weather *w);
double sim_weather_t0(const struct sim_weather *w); /* its start, s of run time */

#endif
