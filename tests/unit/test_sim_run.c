/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The executor of a simulated record (sim/sim_run): sample counts of warm-up and output worked
 * out by hand from the durations and the rate; the output is bit for bit the record a twin
 * engine gives when advanced directly (same seed, same model: the executor adds nothing to the
 * samples); a scenario's ramp applies the states the format defines (scour 0 -> 1 m over 2 s
 * at 100 Hz: 0.5 m for 100 samples, then 1.0 m; state changes and segments counted by hand);
 * a sink's stop value ends the run at once, in the warm-up too; a state the model rejects is
 * reported with its scenario line; the truck case lasts 58.66 s (sim/README.md: the rear axle
 * leaves at 18.66 s, plus 40 s); with weather, the mounting temperatures are the analytic air
 * at each sample's time and the state changes and the temperatures kept after 'weather off'
 * are those the rules of sim_run.h give. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim_dyn.h"
#include "sim/sim_run.h"
#include "sim/sim_scenario.h"

struct rec {
    long warm, out, calls, max_n;
    double *x; /* [cap x 3] output samples */
    long cap;
    int stop_at_call; /* > 0: return 7 on that call */
    struct sim_dyn *d;
    double scour_at[4]; /* the model's scour after output samples 50, 150, 250, 350 */
};

static int sink(void *ctx, const double *acc, long n, int warm)
{
    struct rec *r = ctx;
    r->calls++;
    if (n > r->max_n)
        r->max_n = n;
    if (warm) {
        r->warm += n;
    } else {
        for (long i = 0; i < n && r->out + i < r->cap; i++)
            memcpy(r->x + 3 * (r->out + i), acc + 3 * i, 3 * sizeof(double));
        for (int k = 0; k < 4; k++)
            if (r->d && r->out <= 50 + 100 * k && 50 + 100 * k < r->out + n) {
                struct sim_state s;
                sim_model_state(sim_dyn_model(r->d), &s);
                r->scour_at[k] = s.scour_m;
            }
        r->out += n;
    }
    return r->calls == r->stop_at_call ? 7 : 0;
}

static struct sim_model *model_new(void)
{
    struct sim_model_params mp;
    sim_model_params_default(&mp);
    struct sim_model *m = NULL;
    assert_int_equal(sim_model_new(&mp, &m), 0);
    return m;
}

static struct sim_dyn *dyn_new(struct sim_model *m, uint64_t seed)
{
    struct sim_dyn_params dp;
    sim_dyn_params_default(&dp);
    dp.seed = seed;
    struct sim_dyn *d = NULL;
    assert_int_equal(sim_dyn_new(m, &dp, &d), 0);
    return d;
}

/* warm-up 1 s, 2.5 s out, chunk 64 at 100 Hz: 100 warm samples in 2 calls, 250 out in 4 */
static void test_counts_and_identity(void **state)
{
    (void)state;
    struct sim_model *m = model_new(), *m2 = model_new();
    struct sim_dyn *d = dyn_new(m, 5), *twin = dyn_new(m2, 5);
    struct rec r = {.cap = 250, .x = calloc(3 * 250, sizeof(double))};
    struct sim_run_params p;
    sim_run_params_default(&p);
    p.warmup_s = 1.0;
    p.duration_s = 2.5;
    p.chunk = 64;
    struct sim_run_stats st;
    assert_int_equal(sim_run_exec(d, &p, sink, &r, &st), 0);
    assert_int_equal(r.warm, 100);
    assert_int_equal(r.out, 250);
    assert_int_equal(r.calls, 2 + 4);
    assert_int_equal(r.max_n, 64);
    assert_int_equal(st.warm_samples, 100);
    assert_int_equal(st.samples, 250);
    assert_int_equal(st.segments, 1);
    assert_int_equal(st.state_changes, 0);
    double *w = malloc(sizeof(double) * 3 * 350);
    assert_int_equal(sim_dyn_set_load(twin, SIM_LOAD_AMBIENT), 0);
    assert_int_equal(sim_dyn_advance(twin, 350, w), 0);
    assert_memory_equal(r.x, w + 3 * 100, sizeof(double) * 3 * 250);
    free(w);
    free(r.x);
    sim_dyn_free(d), sim_dyn_free(twin);
    sim_model_free(m), sim_model_free(m2);
}

static void test_scenario_ramp(void **state)
{
    (void)state;
    static const char text[] = "seed 3\nscour 1.0 ramp 2 s\nrun 1.5 s\nscour 0.5\nrun 0.5 s\n";
    struct sim_scenario *scn = NULL;
    char err[128];
    assert_int_equal(sim_scenario_parse(text, strlen(text), NULL, NULL, &scn, err, sizeof(err)), 0);
    struct sim_model *m = model_new();
    struct sim_dyn *d = dyn_new(m, 1);
    struct rec r = {.d = d};
    struct sim_run_params p;
    sim_run_params_default(&p);
    p.scn = scn;
    struct sim_run_stats st;
    assert_int_equal(sim_run_exec(d, &p, sink, &r, &st), 0);
    assert_int_equal(r.out, 400);
    assert_true(sim_run_duration_s(&p) == 4.0);
    assert_int_equal(st.segments, 3);
    assert_int_equal(st.state_changes, 3); /* two ramp steps, one state line */
    assert_true(r.scour_at[0] == 0.5 && r.scour_at[1] == 1.0 && r.scour_at[2] == 1.0 &&
                r.scour_at[3] == 0.5);
    sim_dyn_free(d);
    sim_model_free(m);
    sim_scenario_free(scn);
}

static void test_stop_and_reject(void **state)
{
    (void)state;
    struct sim_model *m = model_new();
    struct sim_dyn *d = dyn_new(m, 1);
    struct sim_run_params p;
    sim_run_params_default(&p);
    p.warmup_s = 10;
    p.duration_s = 10;
    struct rec r = {.stop_at_call = 2};
    struct sim_run_stats st;
    assert_int_equal(sim_run_exec(d, &p, sink, &r, &st), 7); /* in the warm-up */
    assert_int_equal(r.out, 0);
    assert_int_equal(st.warm_samples, 512);
    /* scenario limits wider than the model: the model refuses scour 20 m (piles are 15 m) */
    static const char text[] = "run 1 s\nscour 20\nrun 1 s\n";
    struct sim_scenario_limits lim;
    sim_scenario_limits_default(&lim);
    lim.max_scour_m = 100;
    struct sim_scenario *scn = NULL;
    char err[128];
    assert_int_equal(sim_scenario_parse(text, strlen(text), NULL, &lim, &scn, err, sizeof(err)), 0);
    p.warmup_s = 0;
    p.scn = scn;
    struct rec r2 = {0};
    assert_int_equal(sim_run_exec(d, &p, sink, &r2, &st), -EINVAL);
    assert_int_equal(st.line, 2);
    assert_true(st.failed.scour_m == 20.0);
    assert_int_equal(r2.out, 100);
    p.chunk = 0;
    assert_int_equal(sim_run_exec(d, &p, sink, &r2, &st), -EINVAL);
    sim_scenario_free(scn);
    sim_dyn_free(d);
    sim_model_free(m);
}

static void test_truck_duration(void **state)
{
    (void)state;
    struct sim_dyn_params dp;
    sim_dyn_params_default(&dp);
    double t = sim_run_truck_duration_s(&dp.truck, 25.0);
    assert_true(fabs(t - 58.66) < 0.005);
}

/* Weather: the mounting temperatures are the air at each sample's time i / fs (the analytic
 * 10 + 8 cos(w (t - peak)), within 1e-12) while it is on, the model's deck and pier after
 * 'weather off'; the state changes fall where the executor's rules put them (ramp steps at 0
 * and 1.5 s, weather looks at 0 and 2 s, the first two together: 3); after 'weather off' the
 * model keeps the members' temperatures of the last update (an independent sim_weather at 2 s). */
struct wrec {
    long n, bad_air, bad_after;
    double fs, last_deck, last_pier;
    const double *mount;
    struct sim_dyn *d;
};

static int wmount(void *ctx, const double *m, long n)
{
    (void)n;
    ((struct wrec *)ctx)->mount = m;
    return 0;
}

static int wsink(void *ctx, const double *acc, long n, int warm)
{
    (void)acc;
    struct wrec *r = ctx;
    if (warm)
        return 0;
    struct sim_state st;
    sim_model_state(sim_dyn_model(r->d), &st);
    for (long i = 0; i < n; i++, r->n++) {
        double t = r->n / r->fs, air = 10 + 8 * cos(2 * M_PI / 86400 * (t - 3600));
        const double *m = r->mount + 2 * i;
        if (t < 3.0 - 1e-9)
            r->bad_air += !(fabs(m[0] - air) < 1e-12 && m[1] == m[0]);
        else
            r->bad_after += !(m[0] == st.temp.deck_c && m[1] == st.temp.pier_c);
    }
    return 0;
}

static void test_weather(void **state)
{
    (void)state;
    static const char text[] = "weather mean=10 amplitude=8 peak=01:00 every=2s step=0 "
                               "deck_lag=10s pier_lag=20s abutment_lag=30s\n"
                               "scour 1.0 ramp 3 s\n"
                               "weather off\n"
                               "run 1 s\n";
    struct sim_scenario *scn = NULL;
    char err[256];
    assert_int_equal(sim_scenario_parse(text, strlen(text), NULL, NULL, &scn, err, sizeof(err)), 0);
    struct sim_model *m = model_new();
    struct sim_dyn *d = dyn_new(m, 1);
    struct wrec r = {.fs = 100, .d = d};
    struct sim_run_params p;
    sim_run_params_default(&p);
    p.scn = scn;
    p.mount = wmount;
    struct sim_run_stats st;
    assert_int_equal(sim_run_exec(d, &p, wsink, &r, &st), 0);
    assert_int_equal(r.n, 400);
    assert_int_equal(r.bad_air, 0);
    assert_int_equal(r.bad_after, 0);
    assert_int_equal(st.state_changes, 3);
    struct sim_weather *w = NULL;
    assert_int_equal(sim_weather_new(&scn->ev[0].weather, 0, 0, &w), 0);
    struct sim_weather_out o;
    assert_int_equal(sim_weather_at(w, 2.0, &o), 0);
    struct sim_state s;
    sim_model_state(m, &s);
    assert_true(s.scour_m == 1.0);
    assert_true(fabs(s.temp.deck_c - o.temp.deck_c) < 1e-12);
    assert_true(fabs(s.temp.pier_c - o.temp.pier_c) < 1e-12);
    assert_true(fabs(s.temp.pile_c - 10.0) < 1e-12);
    sim_weather_free(w);
    sim_scenario_free(scn);
    /* a weather that starts between two samples: its updates fall between samples too, and
     * the sample just before each (rounded to it) still has its air */
    static const char text2[] = "run 0.333 s\nweather every=1s step=0\nrun 3 s\n";
    assert_int_equal(sim_scenario_parse(text2, strlen(text2), NULL, NULL, &scn, err, sizeof(err)),
                     0);
    p.scn = scn;
    struct wrec r2 = {.fs = 100, .d = d};
    assert_int_equal(sim_run_exec(d, &p, wsink, &r2, &st), 0);
    assert_int_equal(r2.n, 333);
    assert_int_equal(st.state_changes, 3); /* at 0.333, 1.333, 2.333 s */
    sim_scenario_free(scn);
    sim_dyn_free(d);
    sim_model_free(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_counts_and_identity),
        cmocka_unit_test(test_scenario_ramp),
        cmocka_unit_test(test_stop_and_reject),
        cmocka_unit_test(test_truck_duration),
        cmocka_unit_test(test_weather),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
