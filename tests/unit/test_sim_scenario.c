/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Scenario files: a full example parses into the expected timeline; every kind of bad input is
 * rejected with a message naming the line and the problem. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sim/sim_dyn.h"
#include "sim/sim_scenario.h"

static struct sim_scenario *parse_ok(const char *text)
{
    struct sim_scenario *s = NULL;
    char err[256];
    int rc = sim_scenario_parse(text, strlen(text), NULL, NULL, &s, err, sizeof(err));
    if (rc != 0)
        print_message("# unexpected error: %s\n", err);
    assert_int_equal(rc, 0);
    return s;
}

/* The example of sim/README.md, checked event by event against the format's definition. */
static void test_example(void **state)
{
    (void)state;
    const char *text = "# a flood\n"
                       "seed 42\n"
                       "load ambient\n"
                       "healthy 1 h            # baseline\n"
                       "scour 2.0 ramp 1800 s\n"
                       "run 600s\n"
                       "temperature deck=26.5 pier=26.5\n"
                       "hold 10 min\n"
                       "temperature T0 ramp 3600 s every 600 s\n"
                       "load both\n"
                       "scour 0 ramp 2 h\n";
    struct sim_scenario *s = parse_ok(text);
    assert_int_equal(s->n, 11);
    assert_int_equal(s->ev[0].kind, SIM_SCN_SEED);
    assert_int_equal(s->ev[0].seed, 42);
    assert_int_equal(s->ev[1].kind, SIM_SCN_LOAD);
    assert_int_equal(s->ev[1].loads, SIM_LOAD_AMBIENT);
    assert_int_equal(s->ev[2].kind, SIM_SCN_STATE); /* healthy = state + run */
    assert_int_equal(s->ev[3].kind, SIM_SCN_RUN);
    assert_true(s->ev[3].duration_s == 3600);
    assert_int_equal(s->ev[3].line, 4);
    assert_int_equal(s->ev[4].kind, SIM_SCN_RAMP);
    assert_true(s->ev[4].state.scour_m == 2.0);
    assert_int_equal(s->ev[4].nsteps, 4); /* 0 -> 2 m in 0.5 m steps */
    assert_true(s->ev[4].duration_s == 1800);
    assert_int_equal(s->ev[5].kind, SIM_SCN_RUN);
    assert_true(s->ev[5].duration_s == 600);
    assert_int_equal(s->ev[6].kind, SIM_SCN_STATE);
    assert_true(s->ev[6].state.temp.deck_c == 26.5 && s->ev[6].state.temp.pier_c == 26.5);
    assert_true(s->ev[6].state.temp.pile_c == 10.0); /* not named: unchanged */
    assert_true(s->ev[6].state.scour_m == 2.0);      /* the scour persists */
    assert_true(s->ev[7].duration_s == 600);
    assert_int_equal(s->ev[8].kind, SIM_SCN_RAMP);
    assert_int_equal(s->ev[8].nsteps, 6);
    assert_true(s->ev[8].state.temp.deck_c == 10.0);
    assert_int_equal(s->ev[9].loads, SIM_LOAD_AMBIENT | SIM_LOAD_TRUCK);
    assert_int_equal(s->ev[10].kind, SIM_SCN_RAMP);
    assert_int_equal(s->ev[10].nsteps, 4);
    assert_true(s->ev[10].duration_s == 7200);
    assert_int_equal(s->ev[10].line, 11);
    assert_true(fabs(s->total_s - (3600 + 1800 + 600 + 600 + 3600 + 7200)) < 1e-9);
    sim_scenario_free(s);
}

/* Each bad input: -EINVAL and a message with the line number and the problem. */
static void test_bad_inputs(void **state)
{
    (void)state;
    const struct {
        const char *text, *expect;
    } cases[] = {
        {"", "the file is empty"},
        {"# only a comment\n\n", "no segment"},
        {"seed 1\nscour 1.0\n", "no segment"},
        {"run 10 s\nscour -0.5\n", "line 2: scour depth -0.5 m is negative"},
        {"scour 0.3 ramp 10 s\n", "line 1: scour depth 0.3 m is not on the 0.5 m mesh"},
        {"scour 20\nrun 1\n", "line 1: scour depth 20 m is deeper than 15 m"},
        {"run 5\nscoure 1.0\n", "line 2: unknown keyword 'scoure'"},
        {"run\n", "line 1: missing duration"},
        {"run ten\n", "line 1: bad duration 'ten'"},
        {"run 10 fortnights\n", "line 1: unexpected 'fortnights'"},
        {"run -5 s\n", "line 1: bad duration '-5'"},
        {"load wind\nrun 1\n", "line 1: unknown load 'wind'"},
        {"temperature deck=hot\nrun 1\n", "line 1: bad temperature spec 'deck=hot'"},
        {"temperature\nrun 1\n", "line 1: temperature needs a preset"},
        {"seed -3\nrun 1\n", "line 1: seed '-3' is not a non-negative integer"},
        {"scour abc\n", "line 1: scour depth 'abc' is not a number"},
        {"scour 1.0 slowly 10 s\n", "line 1: unexpected 'slowly'"},
        {"run 1e9\n", "line 1: the timeline is longer"},
    };
    for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        struct sim_scenario *s = NULL;
        char err[256];
        int rc = sim_scenario_parse(cases[i].text, strlen(cases[i].text), NULL, NULL, &s, err,
                                    sizeof(err));
        if (rc != -EINVAL || !strstr(err, cases[i].expect))
            print_message("# case %zu: rc %d, message '%s', expected '%s'\n", i, rc, err,
                          cases[i].expect);
        assert_int_equal(rc, -EINVAL);
        assert_null(s);
        assert_non_null(strstr(err, cases[i].expect));
    }
}

/* Durations: units attached or separate. */
static void test_durations(void **state)
{
    (void)state;
    double d;
    assert_int_equal(sim_scenario_duration("90", NULL, &d), 1);
    assert_true(d == 90);
    assert_int_equal(sim_scenario_duration("1.5", "h", &d), 2);
    assert_true(d == 5400);
    assert_int_equal(sim_scenario_duration("2min", "x", &d), 1);
    assert_true(d == 120);
    assert_int_equal(sim_scenario_duration("0", NULL, &d), -EINVAL);
    assert_int_equal(sim_scenario_duration("5q", NULL, &d), -EINVAL);
    /* the one duration rule (drivers/drv_text.h): days, no hex, no infinity */
    assert_int_equal(sim_scenario_duration("1", "d", &d), 2);
    assert_true(d == 86400);
    assert_int_equal(sim_scenario_duration("0.5d", NULL, &d), 1);
    assert_true(d == 43200);
    assert_int_equal(sim_scenario_duration("0x10", NULL, &d), -EINVAL);
    assert_int_equal(sim_scenario_duration("1e999", "s", &d), -EINVAL);
    /* a scenario seed is the whole u64 range, nothing else */
    static const char seeds[] = "seed 18446744073709551615\nrun 1\n";
    struct sim_scenario *sc = NULL;
    char err[128];
    assert_int_equal(sim_scenario_parse(seeds, strlen(seeds), NULL, NULL, &sc, err, sizeof(err)),
                     0);
    assert_true(sc->ev[0].seed == UINT64_MAX);
    sc = sim_scenario_free(sc);
    static const char bad_seed[] = "seed +5\nrun 1\n";
    assert_int_equal(
        sim_scenario_parse(bad_seed, strlen(bad_seed), NULL, NULL, &sc, err, sizeof(err)), -EINVAL);
    assert_string_equal(err, "line 1: seed '+5' is not a non-negative integer");
}

/* Weather lines: the events, what healthy and scour lines mean while it is on, and each
 * misuse with the line and the key in the message. */
static void test_weather(void **state)
{
    (void)state;
    const char *text = "weather mean=12 amplitude=6 peak=15:00 drift=1.5/day seed=7\n"
                       "healthy 1 d\n"
                       "weather amplitude=3\n" /* starts from the previous weather */
                       "scour 1.0 ramp 2 h\n"
                       "weather off\n"
                       "scour 0.5\n"
                       "temperature all=15\n"
                       "run 1 h\n";
    struct sim_scenario *s = parse_ok(text);
    assert_int_equal(s->n, 9);
    assert_int_equal(s->ev[0].kind, SIM_SCN_WEATHER);
    assert_int_equal(s->ev[0].weather_on, 1);
    assert_true(s->ev[0].weather.mean_c == 12 && s->ev[0].weather.amplitude_c == 6);
    assert_true(s->ev[0].weather.peak_s == 15 * 3600.0 && s->ev[0].weather.seed == 7);
    assert_int_equal(s->ev[1].kind, SIM_SCN_STATE); /* healthy: scour 0 only */
    assert_int_equal(s->ev[1].temp_set, 0);
    assert_int_equal(s->ev[3].kind, SIM_SCN_WEATHER);
    assert_true(s->ev[3].weather.amplitude_c == 3 && s->ev[3].weather.mean_c == 12);
    assert_int_equal(s->ev[4].kind, SIM_SCN_RAMP);
    assert_int_equal(s->ev[4].temp_set, 0);
    assert_int_equal(s->ev[5].kind, SIM_SCN_WEATHER);
    assert_int_equal(s->ev[5].weather_on, 0);
    assert_int_equal(s->ev[6].temp_set, 0);
    assert_int_equal(s->ev[7].temp_set, 1);
    assert_true(s->ev[7].state.temp.pile_c == 15 && s->ev[7].state.scour_m == 0.5);
    sim_scenario_free(s);

    const struct {
        const char *text, *expect;
    } cases[] = {
        {"weather amplitude=-2\nrun 1\n", "line 1: weather: amplitude '-2': deg C, 0 .. 50"},
        {"run 1\nweather peak=25:00\n", "line 2: weather: peak '25:00': a time of day"},
        {"weather sunshine=3\nrun 1\n", "line 1: weather: unknown key 'sunshine'"},
        {"weather drift=2/week\nrun 1\n", "line 1: weather: drift '2/week'"},
        {"weather\nrun 1\ntemperature Tk\n",
         "line 3: temperature: the weather sets the temperatures (give 'weather off' first)"},
        {"weather\ntemperature T0 ramp 1 h\n", "line 2: temperature: the weather sets"},
        {"run 1\nweather off\n", "line 2: weather off: the weather is not on"},
        {"weather\nrun 1\nweather off\ntemperature deck=20\nrun 1\n",
         "line 4: temperature 'deck=20': after 'weather off' name every member"},
    };
    for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        struct sim_scenario *sc = NULL;
        char err[256];
        int rc = sim_scenario_parse(cases[i].text, strlen(cases[i].text), NULL, NULL, &sc, err,
                                    sizeof(err));
        if (rc != -EINVAL || !strstr(err, cases[i].expect))
            print_message("# case %zu: rc %d, message '%s', expected '%s'\n", i, rc, err,
                          cases[i].expect);
        assert_int_equal(rc, -EINVAL);
        assert_non_null(strstr(err, cases[i].expect));
    }
    /* --weather as the start: a temperature line is refused from line 1 */
    struct sim_weather_params wp;
    sim_weather_params_default(&wp);
    struct sim_scenario_limits lim;
    sim_scenario_limits_default(&lim);
    lim.weather = &wp;
    static const char t[] = "temperature Tk\nrun 1\n";
    char err[256];
    assert_int_equal(sim_scenario_parse(t, strlen(t), NULL, &lim, &s, err, sizeof(err)), -EINVAL);
    assert_non_null(strstr(err, "line 1: temperature: the weather sets"));
    /* a file: "FILE: line N: weather: key ..." */
    char path[] = "/tmp/test_sim_scenario_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fputs("seed 1\nweather mean=10 every=0s\nrun 1 h\n", f);
    fclose(f);
    assert_int_equal(sim_scenario_load(path, NULL, NULL, &s, err, sizeof(err)), -EINVAL);
    unlink(path);
    char want[128];
    snprintf(want, sizeof(want), "%s: line 2: weather: every '0s': a duration, 1 s .. 1 d", path);
    assert_string_equal(err, want);
}

/* A missing file names the file. */
static void test_load_missing(void **state)
{
    (void)state;
    struct sim_scenario *s = NULL;
    char err[256];
    assert_int_equal(sim_scenario_load("/nonexistent/x.scn", NULL, NULL, &s, err, sizeof(err)),
                     -ENOENT);
    assert_non_null(strstr(err, "/nonexistent/x.scn"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_example),   cmocka_unit_test(test_bad_inputs),
        cmocka_unit_test(test_durations), cmocka_unit_test(test_load_missing),
        cmocka_unit_test(test_weather),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
