/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_run: the executor of a simulated record, shared by bridge-sim run and the detection study:
 * a warm-up (simulated, not output), then one segment of a load case or the timeline of a
 * scenario (sim_scenario.h: seeds, loads, state changes, runs and ramps) on a sim_dyn, the
 * output samples handed to the caller's sink in chunks. Nothing is written or logged here.
 *
 * Timing: segment durations are summed in seconds and rounded to samples only at the running
 * total (lround(t fs)), so a timeline of many short steps does not drift. Ramps: at the start
 * of interval i of n the state is i/n of the way from the state before the ramp to its target
 * (scour rounded to the element mesh, so a scour ramp moves in mesh steps).
 *
 * Weather (sim_weather.h; `weather` scenario lines, or `weather` below from t = 0): while it is
 * on, the member temperatures are the weather's, applied to the model at the start of the
 * weather and then looked at every `every_s` after it (t0 + k every_s) and applied when a
 * member has moved by `step_c` since the last application, combined with the steps of a scour
 * ramp where both fall due (one state change); what falls due at a segment's end is the next
 * segment's; the warm-up runs in the weather's state at t = 0. A timeline without weather runs
 * exactly as before (the same samples to the bit).
 *
 * Mounting temperatures (for the nodes' temperature sensors): with a `mount` callback, before
 * each sink call of output samples, mount_c[n x 2] per sample: [0] at the deck (S1, S3),
 * [1] at the pier top (S2), deg C: the air at sample time i / fs while the weather is on, else
 * the model's deck and pier temperatures (the member as a proxy of the air around it).
 */
#ifndef SIM_RUN_H
#define SIM_RUN_H

#include "sim/sim_dyn.h"
#include "sim/sim_scenario.h"

#define SIM_RUN_CHUNK_DEFAULT 256  /* samples per sim_dyn_advance call and per sink call */
#define SIM_RUN_TRUCK_FREE_S  40.0 /* free vibration after the truck has left, s */

struct sim_run_params {
    double warmup_s;        /* simulated first, not output (0) */
    unsigned loads;         /* SIM_LOAD_* at the start (SIM_LOAD_AMBIENT); warm-up: ambient */
    struct sim_state start; /* the model's state at the start: ramps start from it */
    const struct sim_scenario *scn; /* a timeline; NULL: one segment of duration_s */
    double duration_s;              /* without a scenario (1000) */
    long chunk;                     /* samples per advance and per sink call (256); the buffer */
    const struct sim_weather_params *weather; /* on from t = 0, or NULL (off) */
    double clock_s; /* time of day at t = 0, s after midnight (0), for the weather */
    /* NULL, or called (with the sink's ctx) before each sink call of output samples: mount_c
     * [n x 2] row-major, deg C (see above). Returns 0 or < 0 (an error, returned). */
    int (*mount)(void *ctx, const double *mount_c, long n);
};

void sim_run_params_default(struct sim_run_params *ret);

/* The sink: n samples acc[n x 3] (m/s^2 at S1, S2, S3, row-major), warm = 1 for warm-up samples
 * (not output; given for progress and to allow a stop). Returns 0 to go on, > 0 to stop the run
 * early (sim_run_exec returns that value), < 0 an error (returned). */
typedef int (*sim_run_sink_fn)(void *ctx, const double *acc, long n, int warm);

/* What was done, kept up to date while the run goes (valid also after an early end). */
struct sim_run_stats {
    long warm_samples;       /* warm-up samples simulated */
    long samples;            /* output samples handed to the sink */
    int segments;            /* run and ramp segments begun */
    long state_changes;      /* states applied (state lines and ramp steps) */
    int line;                /* scenario line of the event that failed, 0 if none */
    struct sim_state failed; /* the state the model rejected (line > 0 and -EINVAL) */
};

/* Runs the record on d (its model in state p->start). Returns 0, the sink's stop value (> 0),
 * -EINVAL (bad parameters; a state the model rejects: stats->line, stats->failed), -ENOMEM or
 * the engine's error. stats may be NULL. */
int sim_run_exec(struct sim_dyn *d, const struct sim_run_params *p, sim_run_sink_fn sink, void *ctx,
                 struct sim_run_stats *stats);

/* Output seconds of the run: the scenario's total, else duration_s. */
double sim_run_duration_s(const struct sim_run_params *p);

/* A truck load case's natural length: until the rear axle has left the two spans (approach,
 * 2 span, wheelbase at the truck's speed) plus SIM_RUN_TRUCK_FREE_S of free vibration
 * (58.66 s for the defaults). */
double sim_run_truck_duration_s(const struct sim_truck_params *tp, double span_m);

#endif
