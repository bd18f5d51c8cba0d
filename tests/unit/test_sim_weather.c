/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Weather and node thermometers: the member lags against an independent RK4 integration of
 * tau dT/dt = u - T and against the analytic amplitude ratio 1 / sqrt(1 + (w tau)^2) and phase
 * lag atan(w tau) / w; the drift's reproducibility and its variance n drift^2 after n days; the
 * answer does not depend on how often it is asked; the sensors' offsets, noise and 0.01 deg C
 * quantisation; the parser's messages. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim/sim_thermo.h"
#include "sim/sim_weather.h"

#define DAY   SIM_WEATHER_DAY_S
#define OMEGA (2.0 * M_PI / DAY)

static double member(const struct sim_weather_out *o, int m)
{
    return m == SIM_WX_DECK       ? o->temp.deck_c
           : m == SIM_WX_PIER     ? o->temp.pier_c
           : m == SIM_WX_ABUTMENT ? o->temp.abutment_c
                                  : o->temp.pile_c;
}

/* Amplitude and time of the maximum of the daily harmonic of member m (-1: the air) over day
 * `day` (samples every 60 s, one-bin DFT). */
static void harmonic(struct sim_weather *w, int m, int day, double *ret_amp, double *ret_peak_s)
{
    double c = 0, s = 0;
    int n = 1440;
    for (int i = 0; i < n; i++) {
        double t = day * DAY + i * 60.0;
        struct sim_weather_out o;
        assert_int_equal(sim_weather_at(w, t, &o), 0);
        double v = m < 0 ? o.air_c : member(&o, m);
        c += v * cos(OMEGA * t);
        s += v * sin(OMEGA * t);
    }
    *ret_amp = 2.0 * hypot(c, s) / n;
    double ph = atan2(s, c); /* v ~ A cos(w t - ph): maximum at t = ph / w */
    *ret_peak_s = fmod(ph / OMEGA + 2 * DAY, DAY);
}

/* Analytic sinusoid response, every member, defaults and an override. */
static void test_lag_sinusoid(void **state)
{
    (void)state;
    struct sim_weather_params p;
    sim_weather_params_default(&p);
    p.lag_s[SIM_WX_PIER] = 5 * 3600.0; /* an override, checked too */
    struct sim_weather *w = NULL;
    assert_int_equal(sim_weather_new(&p, 0, 0, &w), 0);
    double amp, peak;
    harmonic(w, -1, 0, &amp, &peak);
    assert_true(fabs(amp - 8.0) < 1e-9);
    assert_true(fabs(peak - 14 * 3600.0) < 1e-6);
    for (int m = 0; m < SIM_WX_PILES; m++) {
        double wt = OMEGA * p.lag_s[m];
        double want_amp = p.gain[m] * 8.0 / sqrt(1 + wt * wt);
        double want_peak = 14 * 3600.0 + atan(wt) / OMEGA;
        harmonic(w, m, 1 + m, &amp, &peak);
        print_message("# member %d: amplitude %.4f (analytic %.4f), peak %.1f s (%.1f s)\n", m, amp,
                      want_amp, peak, want_peak);
        assert_true(fabs(amp - want_amp) < 1e-9 * want_amp + 1e-9); /* closed form: round-off */
        assert_true(fabs(peak - want_peak) < 1e-3);
    }
    sim_weather_free(w);
}

/* The defaults give the member responses observed on such a bridge (sim_weather.h): deck
 * 10 +- 8 at 15:00, pier 10 +- 4 at 18:00, abutments 10 +- 5 at 17:00, within 0.25 deg C and
 * 10 min; the mean of each member is the air's mean. */
static void test_defaults_observed(void **state)
{
    (void)state;
    struct sim_weather_params p;
    sim_weather_params_default(&p);
    struct sim_weather *w = NULL;
    assert_int_equal(sim_weather_new(&p, 0, 0, &w), 0);
    const double want_amp[3] = {8, 4, 5}, want_h[3] = {15, 18, 17};
    for (int m = 0; m < 3; m++) {
        double amp, peak;
        harmonic(w, m, m, &amp, &peak);
        assert_true(fabs(amp - want_amp[m]) < 0.25);
        assert_true(fabs(peak - want_h[m] * 3600.0) < 600.0);
    }
    struct sim_weather_out o;
    assert_int_equal(sim_weather_at(w, 5 * DAY, &o), 0);
    assert_true(o.temp.pile_c == 10.0); /* the ground, no season: constant */
    sim_weather_free(w);
}

/* RK4 on tau dT/dt = air - T (gain 1: the drive is the air itself) with drift and season,
 * 3 days in 10 s steps from the same start: the closed form agrees within 1e-6 deg C. */
static void test_lag_rk4(void **state)
{
    (void)state;
    struct sim_weather_params p;
    sim_weather_params_default(&p);
    p.drift_c = 2.0;
    p.season_c_per_day = 0.3;
    p.seed = 99;
    p.gain[SIM_WX_DECK] = p.gain[SIM_WX_PIER] = p.gain[SIM_WX_ABUTMENT] = 1.0;
    struct sim_weather *w = NULL, *air = NULL;
    assert_int_equal(sim_weather_new(&p, 100.0, 3 * 3600.0, &w), 0);
    assert_int_equal(sim_weather_new(&p, 100.0, 3 * 3600.0, &air), 0);
    struct sim_weather_out o;
    assert_int_equal(sim_weather_at(w, 100.0, &o), 0);
    double T[3] = {o.temp.deck_c, o.temp.pier_c, o.temp.abutment_c}, h = 10.0, maxerr = 0;
    for (long k = 0; k < (long)(3 * DAY / h); k++) {
        double t = 100.0 + k * h, a0, a1, a2;
        assert_int_equal(sim_weather_air(air, t, &a0), 0);
        assert_int_equal(sim_weather_air(air, t + h / 2, &a1), 0);
        assert_int_equal(sim_weather_air(air, t + h, &a2), 0);
        for (int m = 0; m < 3; m++) {
            double tau = p.lag_s[m];
            double k1 = (a0 - T[m]) / tau, k2 = (a1 - (T[m] + h / 2 * k1)) / tau;
            double k3 = (a1 - (T[m] + h / 2 * k2)) / tau, k4 = (a2 - (T[m] + h * k3)) / tau;
            T[m] += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        }
        if ((k + 1) % 360 == 0) { /* every hour */
            assert_int_equal(sim_weather_at(w, t + h, &o), 0);
            for (int m = 0; m < 3; m++)
                maxerr = fmax(maxerr, fabs(member(&o, m) - T[m]));
        }
    }
    print_message("# closed form vs RK4: max |dT| = %.3g deg C\n", maxerr);
    assert_true(maxerr < 1e-6);
    sim_weather_free(w);
    sim_weather_free(air);
}

/* Asked every second or every hour: the same answer (within round-off). */
static void test_query_independent(void **state)
{
    (void)state;
    struct sim_weather_params p;
    sim_weather_params_default(&p);
    p.drift_c = 1.5;
    struct sim_weather *a = NULL, *b = NULL;
    assert_int_equal(sim_weather_new(&p, 0, 0, &a), 0);
    assert_int_equal(sim_weather_new(&p, 0, 0, &b), 0);
    struct sim_weather_out oa, ob;
    for (long t = 1; t <= 2 * (long)DAY; t++) {
        assert_int_equal(sim_weather_at(a, (double)t, &oa), 0);
        if (t % 3600 == 0) {
            assert_int_equal(sim_weather_at(b, (double)t, &ob), 0);
            for (int m = 0; m < SIM_WX_MEMBERS; m++)
                assert_true(fabs(member(&oa, m) - member(&ob, m)) < 1e-9);
            assert_true(fabs(oa.air_c - ob.air_c) < 1e-12);
        }
    }
    assert_int_equal(sim_weather_at(a, 10.0, &oa), -EINVAL); /* back in time */
    sim_weather_free(a);
    sim_weather_free(b);
}

/* The daily mean's random walk: the same seed gives the same weather, another seed another;
 * over 2000 seeds the variance after n days is n drift^2 (relative standard error of a
 * variance from 2000 samples: sqrt(2/1999) = 3.2 %; tolerance 4 of those, 13 %). */
static void test_drift(void **state)
{
    (void)state;
    struct sim_weather_params p;
    sim_weather_params_default(&p);
    p.amplitude_c = 0; /* air = the daily mean */
    p.drift_c = 1.5;
    const int days[3] = {1, 4, 16}, nseed = 2000;
    double sum[3] = {0}, sum2[3] = {0};
    for (int s = 0; s < nseed; s++) {
        p.seed = 1000 + (uint64_t)s;
        struct sim_weather *w = NULL;
        assert_int_equal(sim_weather_new(&p, 0, 0, &w), 0);
        for (int i = 0; i < 3; i++) {
            double a;
            assert_int_equal(sim_weather_air(w, days[i] * DAY, &a), 0);
            sum[i] += a - 10.0;
            sum2[i] += (a - 10.0) * (a - 10.0);
        }
        sim_weather_free(w);
    }
    for (int i = 0; i < 3; i++) {
        double var = (sum2[i] - sum[i] * sum[i] / nseed) / (nseed - 1);
        double want = days[i] * 1.5 * 1.5;
        print_message("# drift: day %d variance %.3f (n drift^2 = %.3f)\n", days[i], var, want);
        assert_true(fabs(var / want - 1) < 0.13);
    }
    /* reproducible, and seeded */
    double x[3];
    for (int k = 0; k < 3; k++) {
        p.seed = k < 2 ? 7 : 8;
        struct sim_weather *w = NULL;
        assert_int_equal(sim_weather_new(&p, 0, 0, &w), 0);
        assert_int_equal(sim_weather_air(w, 3.5 * DAY, &x[k]), 0);
        sim_weather_free(w);
    }
    assert_true(x[0] == x[1]);
    assert_true(x[0] != x[2]);
}

/* Node sensors: offsets within +-0.3 deg C and different per node; without noise a reading is
 * round((T + offset) / 0.01); with noise the mean of 20 000 readings is T + offset within
 * 4 standard errors (4 x 0.05 / sqrt(20000) = 0.0014 deg C, plus the 0.01 step's 0.003
 * rounding spread averaged out) and their std 0.05 within 3 %. */
static void test_thermo(void **state)
{
    (void)state;
    struct sim_thermo_params tp;
    sim_thermo_params_default(&tp);
    struct sim_thermo *th = NULL;
    assert_int_equal(sim_thermo_new(3, &tp, 42, &th), 0);
    for (int n = 0; n < 3; n++)
        assert_true(fabs(sim_thermo_offset(th, n)) <= 0.3);
    assert_true(sim_thermo_offset(th, 0) != sim_thermo_offset(th, 1));
    int nr = 20000;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < nr; i++) {
        int16_t r;
        assert_int_equal(sim_thermo_read(th, 1, 12.345, &r), 0);
        sum += r / 100.0;
        sum2 += (r / 100.0) * (r / 100.0);
    }
    double mean = sum / nr, sd = sqrt((sum2 - sum * sum / nr) / (nr - 1));
    assert_true(fabs(mean - (12.345 + sim_thermo_offset(th, 1))) < 0.002);
    assert_true(fabs(sd / 0.05 - 1) < 0.03);
    int16_t r;
    assert_int_equal(sim_thermo_read(th, 3, 10, &r), -EINVAL);
    assert_int_equal(sim_thermo_read(th, 0, NAN, &r), -EDOM);
    sim_thermo_free(th);

    tp.noise_c = 0;
    assert_int_equal(sim_thermo_new(3, &tp, 42, &th), 0);
    double off = sim_thermo_offset(th, 2);
    for (int k = 0; k < 16000; k++) {
        double t = -20 + 0.0037 * k;
        assert_int_equal(sim_thermo_read(th, 2, t, &r), 0);
        assert_true(fabs(r / 100.0 - (t + off)) <= 0.005 + 1e-9); /* nearest 0.01 */
    }
    assert_int_equal(sim_thermo_read(th, 2, 1e6, &r), 0);
    assert_int_equal(r, INT16_MAX);
    assert_int_equal(sim_thermo_read(th, 2, -1e6, &r), 0);
    assert_int_equal(r, INT16_MIN + 1); /* never "unknown" */
    sim_thermo_free(th);
}

/* The parser: every key, units, and messages that name the key and the rule. */
static void test_parse(void **state)
{
    (void)state;
    struct sim_weather_params p;
    char err[256];
    assert_int_equal(sim_weather_parse("mean=12.5 amplitude=6 peak=15:30 drift=1.5/day "
                                       "season=-0.1/d seed=7 every=2min step=0.05 ground=9,"
                                       "deck_lag=30min,pier_lag=5h abutment_lag=3h "
                                       "piles_lag=60d deck_gain=1.2 pier_gain=0.8 "
                                       "abutment_gain=1",
                                       NULL, &p, err, sizeof(err)),
                     0);
    assert_true(p.mean_c == 12.5 && p.amplitude_c == 6 && p.peak_s == 55800);
    assert_true(p.drift_c == 1.5 && p.season_c_per_day == -0.1 && p.seed == 7);
    assert_true(p.every_s == 120 && p.step_c == 0.05 && p.ground_c == 9);
    assert_true(p.lag_s[0] == 1800 && p.lag_s[1] == 18000 && p.lag_s[2] == 10800);
    assert_true(p.lag_s[3] == 60 * DAY);
    assert_true(p.gain[0] == 1.2 && p.gain[1] == 0.8 && p.gain[2] == 1);
    /* keys not given keep the base's values */
    struct sim_weather_params q;
    assert_int_equal(sim_weather_parse("amplitude=3", &p, &q, err, sizeof(err)), 0);
    assert_true(q.amplitude_c == 3 && q.mean_c == 12.5 && q.seed == 7);
    assert_int_equal(sim_weather_parse("peak=14h", NULL, &q, err, sizeof(err)), 0);
    assert_true(q.peak_s == 50400);
    static const struct {
        const char *spec, *msg;
    } bad[] = {
        {"amplitude=-2", "weather: amplitude '-2': deg C, 0 .. 50"},
        {"mean=abc", "weather: mean 'abc': deg C, -60 .. 100"},
        {"peak=25:00", "weather: peak '25:00': a time of day"},
        {"peak=14:61", "weather: peak '14:61'"},
        {"drift=1.5/week", "weather: drift '1.5/week': deg C per day"},
        {"deck_lag=-1h", "weather: deck_lag '-1h': a duration"},
        {"sun=3", "weather: unknown key 'sun'"},
        {"mean", "weather: 'mean' is not key=value"},
        {"seed=-1", "weather: seed '-1'"},
    };
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
        err[0] = '\0';
        assert_int_equal(sim_weather_parse(bad[i].spec, NULL, &q, err, sizeof(err)), -EINVAL);
        if (strncmp(err, bad[i].msg, strlen(bad[i].msg)) != 0)
            fail_msg("'%s': message '%s', expected '%s...'", bad[i].spec, err, bad[i].msg);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lag_sinusoid), cmocka_unit_test(test_defaults_observed),
        cmocka_unit_test(test_lag_rk4),      cmocka_unit_test(test_query_independent),
        cmocka_unit_test(test_drift),        cmocka_unit_test(test_thermo),
        cmocka_unit_test(test_parse),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
