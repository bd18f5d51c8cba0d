/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_scenario: a timeline of bridge states and loads in a small line-based text format
 * (documented with examples in sim/README.md, "Scenario files").
 *
 * One directive per line; '#' starts a comment; blank lines are ignored; words are separated by
 * spaces or tabs. DURATION is a number with an optional unit (s, sec, min, h, d), attached or
 * not: 3600, 3600 s, 60min, 1.5 h, 2d. Numbers, integers and durations follow the one set of
 * rules of drivers/drv_text.h (C locale, decimal, finite).
 *
 *   seed N                          ambient streams and road profile of run N (from here on)
 *   load ambient|truck|both|none    loads from the next segment on; with truck, each segment
 *                                   (run/healthy/ramp line) starts one truck crossing
 *   scour D                         pier scour depth now (m, >= 0, on the 0.5 m mesh)
 *   temperature SPEC                member temperatures now: T0, Tk, or member=degC words
 *                                   (deck, pier, abutment|columns, piles|pile, all), e.g.
 *                                   "temperature deck=26.5 pier=26.5"; members not named keep
 *                                   their current temperature
 *   run DURATION                    a segment in the current state (alias: hold)
 *   healthy DURATION                scour 0, temperature T0, then run DURATION
 *   scour D ramp DURATION           the depth moves to D in 0.5 m steps spread evenly over
 *                                   DURATION (the first step at the start, the last interval at D)
 *   temperature SPEC ramp DURATION [every DURATION]
 *                                   temperatures move linearly to SPEC, updated every 60 s (or
 *                                   the given interval), the last interval at SPEC
 *   weather [key=value ...]         from now on the member temperatures follow the weather of
 *                                   sim_weather.h (keys: sim_weather_parse; those not given
 *                                   keep the previous weather's values) during the following
 *                                   run, healthy and scour lines (sim_run.h: looked at every
 *                                   `every`, applied once a member has moved by `step`);
 *                                   healthy then means scour 0 only. temperature lines are
 *                                   refused while it is on.
 *   weather off                     the members keep the temperatures the weather left them
 *                                   at; a following temperature line names every member (T0,
 *                                   Tk, all=, or deck, pier, abutment and piles)
 *
 * Errors: sim_scenario_parse returns -EINVAL and writes "line N: what is wrong" into err (for
 * example "line 4: scour depth 0.3 m is not on the 0.5 m mesh", "line 2: unknown keyword
 * 'scoure'", "line 3: weather: amplitude '-2': deg C, 0 .. 50", "the scenario has no segment
 * (run, healthy or ramp line)"); sim_scenario_load puts the file name in front ("FILE: line
 * N: ...").
 */
#ifndef SIM_SCENARIO_H
#define SIM_SCENARIO_H

#include <stddef.h>
#include <stdint.h>

#include "sim/sim_model.h"
#include "sim/sim_weather.h"

enum sim_scn_kind {
    SIM_SCN_SEED = 0, /* seed */
    SIM_SCN_LOAD,     /* loads (SIM_LOAD_* flags of sim_dyn.h) */
    SIM_SCN_STATE,    /* state: the whole state after the change */
    SIM_SCN_RUN,      /* duration_s in the current state */
    SIM_SCN_RAMP,     /* from the current state to `state` over duration_s in nsteps steps: at
                         the start of interval i (1 .. nsteps) the state is current + i/nsteps of
                         the way (scour: the i-th mesh step) */
    SIM_SCN_WEATHER,  /* weather_on: the weather `weather` from now on; 0: off (the members keep
                         the temperatures it left them at) */
};

struct sim_scn_event {
    enum sim_scn_kind kind;
    int line; /* 1-based source line */
    uint64_t seed;
    unsigned loads;
    struct sim_state state; /* temperatures only meaningful where temp_set */
    int temp_set;           /* STATE, RAMP: 1 if the line sets temperatures (temperature,
                               healthy without weather); 0: they stay as they are (scour lines;
                               while the weather is on, it sets them) */
    double duration_s;
    int nsteps;                        /* SIM_SCN_RAMP */
    int weather_on;                    /* SIM_SCN_WEATHER */
    struct sim_weather_params weather; /* SIM_SCN_WEATHER, weather_on */
};

struct sim_scenario {
    int n;
    struct sim_scn_event *ev;
    double total_s; /* sum of the durations */
};

struct sim_scenario_limits {
    double mesh_m;      /* scour mesh (0.5) */
    double max_scour_m; /* deepest scour (15: the pile length) */
    double max_total_s; /* longest timeline accepted (1e8 s) */
    /* The weather at the start of the timeline (bridge-sim run --weather), or NULL: none.
     * Keys a weather line does not give keep the previous weather line's values, or this
     * one's, or the defaults of sim_weather.h. */
    const struct sim_weather_params *weather;
};

void sim_scenario_limits_default(struct sim_scenario_limits *ret);

/* Parses text[len] (need not be NUL-terminated). The timeline starts in state `start` (NULL:
 * no scour, T0). Returns 0 and *ret (free with sim_scenario_free), -EINVAL with a message in
 * err[errlen], or -ENOMEM. */
int sim_scenario_parse(const char *text, size_t len, const struct sim_state *start,
                       const struct sim_scenario_limits *lim, struct sim_scenario **ret, char *err,
                       size_t errlen);
/* Reads and parses a file; -errno of open/read (message names the file), or as above. */
int sim_scenario_load(const char *path, const struct sim_state *start,
                      const struct sim_scenario_limits *lim, struct sim_scenario **ret, char *err,
                      size_t errlen);
struct sim_scenario *sim_scenario_free(struct sim_scenario *s); /* accepts NULL; returns NULL */

/* Parses a DURATION from one or two words (b may be NULL): seconds into *ret_s; returns the
 * number of words used (1 or 2) or -EINVAL. */
int sim_scenario_duration(const char *a, const char *b, double *ret_s);

#endif
