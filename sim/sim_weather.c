/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_weather: daily air cycle, seeded drift of the daily mean, first-order member lags
 * (see sim_weather.h for the model and its defaults). */
#include "sim/sim_weather.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drivers/drv_text.h"
#include "sim/sim_load.h"

#define OMEGA        (2.0 * M_PI / SIM_WEATHER_DAY_S)
#define DRIFT_STREAM 0x5745415448455255ull /* the drift's stream of sim_rng ("WEATHERU") */

void sim_weather_params_default(struct sim_weather_params *ret)
{
    *ret = (struct sim_weather_params){
        .mean_c = 10.0,
        .amplitude_c = 8.0,
        .peak_s = 14 * 3600.0,
        .drift_c = 0,
        .season_c_per_day = 0,
        .seed = 1,
        .every_s = 60.0,
        .step_c = 0.1,
        .lag_s = {3600.0, 6.6 * 3600.0, 3.8 * 3600.0, 30 * SIM_WEATHER_DAY_S},
        .gain = {1.05, 1.0, 0.9},
        .ground_c = NAN,
    };
}

/* ---- parsing ----------------------------------------------------------------------------- */

static int perr(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (err && errlen)
        vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return -EINVAL;
}

/* "HH:MM" or "HH:MM:SS" (0 .. 24 h), or a duration after midnight. */
static int time_of_day(const char *v, double *ret)
{
    const char *c1 = strchr(v, ':');
    double s;
    if (!c1) {
        if (drv_text_duration(v, &s) < 0)
            return -EINVAL;
    } else {
        long long h, m, sec = 0;
        char buf[32];
        size_t l = strlen(v);
        if (l >= sizeof(buf))
            return -EINVAL;
        memcpy(buf, v, l + 1);
        char *p1 = buf + (c1 - v), *p2 = strchr(p1 + 1, ':');
        *p1 = '\0';
        if (p2)
            *p2 = '\0';
        if (drv_text_int(buf, 0, 24, &h) < 0 || drv_text_int(p1 + 1, 0, 59, &m) < 0 ||
            (p2 && drv_text_int(p2 + 1, 0, 59, &sec) < 0))
            return -EINVAL;
        s = 3600.0 * h + 60.0 * m + sec;
    }
    if (s > SIM_WEATHER_DAY_S)
        return -EINVAL;
    *ret = s;
    return 0;
}

/* A number with an optional "/day" or "/d". */
static int per_day(const char *v, double *ret)
{
    const char *sl = strchr(v, '/');
    if (sl && strcmp(sl, "/day") != 0 && strcmp(sl, "/d") != 0)
        return -EINVAL;
    return drv_text_double_n(v, sl ? (size_t)(sl - v) : strlen(v), ret);
}

enum vkind { K_REAL, K_RATE, K_DUR, K_TOD, K_SEED };

struct key {
    const char *name;
    enum vkind kind;
    double min, max;
    size_t off; /* of the double (or the uint64_t for K_SEED) in the params */
    const char *rule;
};

#define WO(f) offsetof(struct sim_weather_params, f)
static const struct key keys[] = {
    {"mean", K_REAL, -60, 100, WO(mean_c), "deg C, -60 .. 100"},
    {"amplitude", K_REAL, 0, 50, WO(amplitude_c), "deg C, 0 .. 50"},
    {"peak", K_TOD, 0, 86400, WO(peak_s), "a time of day HH:MM[:SS] or a duration, <= 24 h"},
    {"drift", K_RATE, 0, 20, WO(drift_c), "deg C per day, 0 .. 20 (e.g. 1.5/day)"},
    {"season", K_RATE, -5, 5, WO(season_c_per_day), "deg C per day, -5 .. 5 (e.g. 0.1/day)"},
    {"seed", K_SEED, 0, 0, WO(seed), "an integer 0 .. 2^64-1"},
    {"every", K_DUR, 1, 86400, WO(every_s), "a duration, 1 s .. 1 d"},
    {"step", K_REAL, 0, 5, WO(step_c), "deg C, 0 .. 5"},
    {"ground", K_REAL, -60, 100, WO(ground_c), "deg C, -60 .. 100"},
    {"deck_lag", K_DUR, 1, 1e9, WO(lag_s[SIM_WX_DECK]), "a duration, 1 s .. 1e9 s"},
    {"pier_lag", K_DUR, 1, 1e9, WO(lag_s[SIM_WX_PIER]), "a duration, 1 s .. 1e9 s"},
    {"abutment_lag", K_DUR, 1, 1e9, WO(lag_s[SIM_WX_ABUTMENT]), "a duration, 1 s .. 1e9 s"},
    {"piles_lag", K_DUR, 1, 1e9, WO(lag_s[SIM_WX_PILES]), "a duration, 1 s .. 1e9 s"},
    {"deck_gain", K_REAL, 0, 3, WO(gain[SIM_WX_DECK]), "0 .. 3"},
    {"pier_gain", K_REAL, 0, 3, WO(gain[SIM_WX_PIER]), "0 .. 3"},
    {"abutment_gain", K_REAL, 0, 3, WO(gain[SIM_WX_ABUTMENT]), "0 .. 3"},
};
#define NKEYS (sizeof(keys) / sizeof(keys[0]))

static int one_word(const char *w, struct sim_weather_params *p, char *err, size_t errlen)
{
    const char *eq = strchr(w, '=');
    if (!eq || eq == w)
        return perr(err, errlen, "weather: '%s' is not key=value", w);
    size_t kl = (size_t)(eq - w);
    const char *v = eq + 1;
    const struct key *k = NULL;
    for (size_t i = 0; i < NKEYS && !k; i++)
        if (strlen(keys[i].name) == kl && !strncmp(w, keys[i].name, kl))
            k = &keys[i];
    if (!k)
        return perr(err, errlen,
                    "weather: unknown key '%.*s' (mean, amplitude, peak, drift, season, seed, "
                    "every, step, ground, deck_lag, pier_lag, abutment_lag, piles_lag, deck_gain, "
                    "pier_gain, abutment_gain)",
                    (int)kl, w);
    char *field = (char *)p + k->off;
    if (k->kind == K_SEED) {
        uint64_t s;
        if (drv_text_u64(v, UINT64_MAX, &s) < 0)
            return perr(err, errlen, "weather: %s '%s': %s", k->name, v, k->rule);
        memcpy(field, &s, sizeof(s));
        return 0;
    }
    double x = 0;
    int rc = k->kind == K_REAL   ? drv_text_double(v, &x)
             : k->kind == K_RATE ? per_day(v, &x)
             : k->kind == K_DUR  ? drv_text_duration(v, &x)
                                 : time_of_day(v, &x);
    if (rc < 0 || x < k->min || x > k->max)
        return perr(err, errlen, "weather: %s '%s': %s", k->name, v, k->rule);
    memcpy(field, &x, sizeof(x));
    return 0;
}

int sim_weather_parse(const char *spec, const struct sim_weather_params *base,
                      struct sim_weather_params *ret, char *err, size_t errlen)
{
    if (err && errlen)
        err[0] = '\0';
    if (!spec || !ret)
        return perr(err, errlen, "weather: no spec");
    struct sim_weather_params p;
    if (base)
        p = *base;
    else
        sim_weather_params_default(&p);
    char buf[1024];
    size_t l = strlen(spec);
    if (l >= sizeof(buf))
        return perr(err, errlen, "weather: spec longer than %zu characters", sizeof(buf) - 1);
    memcpy(buf, spec, l + 1);
    for (char *save = NULL, *t = strtok_r(buf, " \t,", &save); t;
         t = strtok_r(NULL, " \t,", &save)) {
        int rc = one_word(t, &p, err, errlen);
        if (rc < 0)
            return rc;
    }
    *ret = p;
    return 0;
}

/* ---- the model --------------------------------------------------------------------------- */

struct sim_weather {
    struct sim_weather_params p;
    double t0, clock;
    struct sim_rng rng;
    double ground0;             /* deg C */
    double knot_t, knot_next;   /* current linear piece of D: [knot_t, knot_next) */
    double d_now, d_next;       /* D at the two knots */
    double t;                   /* time of T[] */
    double T[SIM_WX_MEMBERS];   /* member temperatures at t */
    double rho[SIM_WX_MEMBERS]; /* 1 / sqrt(1 + (w tau)^2) */
    double phi[SIM_WX_MEMBERS]; /* atan(w tau), rad */
};

/* Daily mean L(t) and its slope on the current piece. */
static double mean_at(const struct sim_weather *w, double t, double *ret_slope)
{
    double s = (w->d_next - w->d_now) / SIM_WEATHER_DAY_S;
    if (ret_slope)
        *ret_slope = w->p.season_c_per_day / SIM_WEATHER_DAY_S + s;
    return w->p.mean_c + w->p.season_c_per_day * (t - w->t0) / SIM_WEATHER_DAY_S + w->d_now +
           s * (t - w->knot_t);
}

static double cycle_phase(const struct sim_weather *w, double t)
{
    return OMEGA * (w->clock + t - w->p.peak_s);
}

/* The particular (periodic + ramp) solution of member m on the current piece at t. */
static double particular(const struct sim_weather *w, int m, double t)
{
    double tau = w->p.lag_s[m];
    if (m == SIM_WX_PILES) {
        double r = w->p.season_c_per_day / SIM_WEATHER_DAY_S;
        return w->ground0 + r * (t - w->t0 - tau);
    }
    double slope, L = mean_at(w, t, &slope);
    return L - slope * tau +
           w->p.gain[m] * w->p.amplitude_c * w->rho[m] * cos(cycle_phase(w, t) - w->phi[m]);
}

/* The lag's exact solution from w->t to t within one piece. */
static void step_to(struct sim_weather *w, double t)
{
    for (int m = 0; m < SIM_WX_MEMBERS; m++) {
        double e = exp(-(t - w->t) / w->p.lag_s[m]);
        w->T[m] = particular(w, m, t) + (w->T[m] - particular(w, m, w->t)) * e;
    }
    w->t = t;
}

static void next_piece(struct sim_weather *w)
{
    w->knot_t = w->knot_next;
    w->knot_next += SIM_WEATHER_DAY_S;
    w->d_now = w->d_next;
    w->d_next = w->d_now + (w->p.drift_c > 0 ? w->p.drift_c * sim_rng_normal(&w->rng) : 0);
}

static int params_ok(const struct sim_weather_params *p)
{
    int ok = isfinite(p->mean_c) && p->amplitude_c >= 0 && isfinite(p->amplitude_c) &&
             p->peak_s >= 0 && p->peak_s <= SIM_WEATHER_DAY_S && p->drift_c >= 0 &&
             isfinite(p->drift_c) && isfinite(p->season_c_per_day) && p->every_s > 0 &&
             isfinite(p->every_s) && p->step_c >= 0 && isfinite(p->step_c) &&
             (isnan(p->ground_c) || isfinite(p->ground_c));
    for (int m = 0; m < SIM_WX_MEMBERS; m++)
        ok = ok && p->lag_s[m] > 0 && isfinite(p->lag_s[m]);
    for (int m = 0; m < SIM_WX_PILES; m++)
        ok = ok && p->gain[m] >= 0 && isfinite(p->gain[m]);
    return ok;
}

int sim_weather_new(const struct sim_weather_params *p, double t0_s, double clock_s,
                    struct sim_weather **ret)
{
    if (!p || !ret || !params_ok(p) || !isfinite(t0_s) || !isfinite(clock_s))
        return -EINVAL;
    struct sim_weather *w = calloc(1, sizeof(*w));
    if (!w)
        return -ENOMEM;
    w->p = *p;
    w->t0 = t0_s;
    w->clock = clock_s;
    w->ground0 = isnan(p->ground_c) ? p->mean_c : p->ground_c;
    sim_rng_seed(&w->rng, p->seed, DRIFT_STREAM);
    for (int m = 0; m < SIM_WX_MEMBERS; m++) {
        double wt = OMEGA * p->lag_s[m];
        w->rho[m] = 1.0 / sqrt(1.0 + wt * wt);
        w->phi[m] = atan(wt);
    }
    w->knot_next = t0_s;
    w->d_next = 0;
    next_piece(w); /* [t0, t0 + 1 d): D from 0 to the first step */
    w->t = t0_s;
    for (int m = 0; m < SIM_WX_MEMBERS; m++)
        w->T[m] = particular(w, m, t0_s); /* the periodic steady state */
    *ret = w;
    return 0;
}

struct sim_weather *sim_weather_free(struct sim_weather *w)
{
    free(w);
    return NULL;
}

int sim_weather_at(struct sim_weather *w, double t_s, struct sim_weather_out *ret)
{
    if (!w || !ret || !isfinite(t_s) || t_s < w->t)
        return -EINVAL;
    double air = 0;
    int rc = sim_weather_air(w, t_s, &air); /* moves to t_s's piece of the mean */
    if (rc < 0)
        return rc;
    step_to(w, t_s);
    ret->air_c = air;
    ret->temp.deck_c = w->T[SIM_WX_DECK];
    ret->temp.pier_c = w->T[SIM_WX_PIER];
    ret->temp.abutment_c = w->T[SIM_WX_ABUTMENT];
    ret->temp.pile_c = w->T[SIM_WX_PILES];
    return 0;
}

int sim_weather_air(struct sim_weather *w, double t_s, double *ret_c)
{
    if (!w || !ret_c || !isfinite(t_s))
        return -EINVAL;
    while (t_s >= w->knot_next) {
        step_to(w, w->knot_next);
        next_piece(w);
    }
    *ret_c = mean_at(w, t_s, NULL) + w->p.amplitude_c * cos(cycle_phase(w, t_s));
    return 0;
}

const struct sim_weather_params *sim_weather_params(const struct sim_weather *w)
{
    return &w->p;
}

double sim_weather_t0(const struct sim_weather *w)
{
    return w->t0;
}
