/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_scenario: line-based timeline parser; see sim_scenario.h for the format. */
#include "sim/sim_scenario.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drivers/drv_text.h"
#include "sim/sim_dyn.h"

#define MAX_WORDS 32
#define MAX_LINE  1024

void sim_scenario_limits_default(struct sim_scenario_limits *ret)
{
    ret->mesh_m = 0.5;
    ret->max_scour_m = 15.0;
    ret->max_total_s = 1e8;
    ret->weather = NULL;
}

int sim_scenario_duration(const char *a, const char *b, double *ret_s)
{
    double v, f, plain;
    if (!a || !ret_s || drv_text_duration(a, &v) < 0)
        return -EINVAL;
    int words = 1;
    if (b && drv_text_double(a, &plain) == 0 && drv_text_duration_unit(b, &f) == 0) {
        v *= f; /* "1.5" "h" */
        words = 2;
    }
    if (!(v > 0) || !isfinite(v))
        return -EINVAL;
    *ret_s = v;
    return words;
}

struct parser {
    const struct sim_scenario_limits *lim;
    struct sim_scenario *s;
    int cap;
    struct sim_state cur; /* temperatures NAN where unknown (after 'weather off') */
    int weather_on;
    struct sim_weather_params weather; /* the last weather given (the start of a new one) */
    char *err;
    size_t errlen;
    int line;
};

static int fail(struct parser *p, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (p->err && p->errlen) {
        int n = snprintf(p->err, p->errlen, "line %d: ", p->line);
        if (n < 0)
            n = 0;
        /* va_start is above; clang-tidy 14 reports a false valist.Uninitialized here */
        if ((size_t)n < p->errlen)
            // NOLINTNEXTLINE(clang-analyzer-valist.Uninitialized)
            vsnprintf(p->err + n, p->errlen - n, fmt, ap);
    }
    va_end(ap);
    return -EINVAL;
}

static struct sim_scn_event *push(struct parser *p, enum sim_scn_kind k)
{
    if (p->s->n == p->cap) {
        int nc = p->cap ? 2 * p->cap : 16;
        struct sim_scn_event *e = realloc(p->s->ev, sizeof(*e) * nc);
        if (!e)
            return NULL;
        p->s->ev = e;
        p->cap = nc;
    }
    struct sim_scn_event *e = &p->s->ev[p->s->n++];
    memset(e, 0, sizeof(*e));
    e->kind = k;
    e->line = p->line;
    return e;
}

static int check_depth(struct parser *p, const char *word, double *ret)
{
    double d = 0;
    if (drv_text_double(word, &d) < 0)
        return fail(p, "scour depth '%s' is not a number", word);
    if (d < 0)
        return fail(p, "scour depth %g m is negative", d);
    double steps = d / p->lim->mesh_m;
    if (fabs(steps - round(steps)) > 1e-9)
        return fail(p, "scour depth %g m is not on the %g m mesh", d, p->lim->mesh_m);
    if (d > p->lim->max_scour_m + 1e-9)
        return fail(p, "scour depth %g m is deeper than %g m", d, p->lim->max_scour_m);
    *ret = round(steps) * p->lim->mesh_m;
    return 0;
}

/* Temperature words w[0..n) up to a "ramp" word: joined with commas for sim_temps_parse. */
static int parse_temps(struct parser *p, char **w, int n, struct sim_temps *ret)
{
    char spec[MAX_LINE];
    size_t off = 0;
    if (n == 0)
        return fail(p, "temperature needs a preset (T0, Tk) or member=degC words");
    for (int i = 0; i < n; i++) {
        size_t l = strlen(w[i]);
        if (off + l + 2 > sizeof(spec))
            return fail(p, "temperature spec too long");
        if (i)
            spec[off++] = ',';
        memcpy(spec + off, w[i], l);
        off += l;
    }
    spec[off] = '\0';
    if (p->weather_on)
        return fail(p, "temperature: the weather sets the temperatures (give 'weather off' "
                       "first)");
    if (sim_temps_parse(spec, &p->cur.temp, ret) < 0)
        return fail(p,
                    "bad temperature spec '%s' (a preset T0 or Tk, or member=degC with "
                    "members deck, pier, abutment, piles, all; -60 .. 100 deg C)",
                    spec);
    if (isnan(ret->deck_c) || isnan(ret->pier_c) || isnan(ret->abutment_c) || isnan(ret->pile_c))
        return fail(p,
                    "temperature '%s': after 'weather off' name every member (T0, Tk, all=, "
                    "or deck, pier, abutment and piles)",
                    spec);
    return 0;
}

static int add_duration(struct parser *p, double d)
{
    if (p->s->total_s + d > p->lim->max_total_s)
        return fail(p, "the timeline is longer than %g s", p->lim->max_total_s);
    p->s->total_s += d;
    return 0;
}

static int need_duration(struct parser *p, char **w, int n, int at, double *ret, int *ret_used)
{
    if (at >= n)
        return fail(p, "missing duration");
    int used = sim_scenario_duration(w[at], at + 1 < n ? w[at + 1] : NULL, ret);
    if (used < 0)
        return fail(p, "bad duration '%s' (a positive number of s, min, h or d)", w[at]);
    *ret_used = used;
    return 0;
}

static int line_seed(struct parser *p, char **w, int n)
{
    uint64_t v;
    if (n != 2)
        return fail(p, "seed takes one integer");
    if (drv_text_u64(w[1], UINT64_MAX, &v) < 0)
        return fail(p, "seed '%s' is not a non-negative integer", w[1]);
    struct sim_scn_event *e = push(p, SIM_SCN_SEED);
    if (!e)
        return -ENOMEM;
    e->seed = v;
    return 0;
}

static int line_load(struct parser *p, char **w, int n)
{
    static const struct {
        const char *name;
        unsigned flags;
    } loads[] = {{"ambient", SIM_LOAD_AMBIENT},
                 {"truck", SIM_LOAD_TRUCK},
                 {"both", SIM_LOAD_AMBIENT | SIM_LOAD_TRUCK},
                 {"none", 0}};
    if (n != 2)
        return fail(p, "load takes one of ambient, truck, both, none");
    size_t i = 0;
    while (i < 4 && strcmp(w[1], loads[i].name) != 0)
        i++;
    if (i == 4)
        return fail(p, "unknown load '%s' (ambient, truck, both, none)", w[1]);
    struct sim_scn_event *e = push(p, SIM_SCN_LOAD);
    if (!e)
        return -ENOMEM;
    e->loads = loads[i].flags;
    return 0;
}

/* A state change now (no ramp); temp_set: the temperatures are part of it. */
static int state_now(struct parser *p, const struct sim_state *target, int temp_set)
{
    p->cur = *target;
    struct sim_scn_event *e = push(p, SIM_SCN_STATE);
    if (!e)
        return -ENOMEM;
    e->state = *target;
    e->temp_set = temp_set;
    return 0;
}

/* A run (steps 0) or ramp segment of dur seconds to target. */
static int segment(struct parser *p, const struct sim_state *target, double dur, int steps,
                   int temp_set)
{
    int rc = add_duration(p, dur);
    if (rc < 0)
        return rc;
    struct sim_scn_event *e = push(p, steps ? SIM_SCN_RAMP : SIM_SCN_RUN);
    if (!e)
        return -ENOMEM;
    e->state = *target;
    e->temp_set = temp_set;
    e->duration_s = dur;
    e->nsteps = steps;
    p->cur = *target;
    return 0;
}

static int line_run(struct parser *p, char **w, int n)
{
    double dur = 0;
    int used = 0, rc = need_duration(p, w, n, 1, &dur, &used);
    if (rc < 0)
        return rc;
    if (1 + used != n)
        return fail(p, "unexpected '%s' after the duration", w[1 + used]);
    if (!strcmp(w[0], "healthy")) {
        struct sim_state h;
        sim_state_default(&h);
        if (p->weather_on) /* scour 0; the weather keeps the temperatures */
            h.temp = p->cur.temp;
        if ((rc = state_now(p, &h, !p->weather_on)) < 0)
            return rc;
    }
    struct sim_state cur = p->cur;
    return segment(p, &cur, dur, 0, 0);
}

static int line_scour(struct parser *p, char **w, int n)
{
    if (n < 2)
        return fail(p, "scour needs a depth in m");
    double d = 0, dur = 0;
    int used = 0, rc = check_depth(p, w[1], &d);
    if (rc < 0)
        return rc;
    struct sim_state target = p->cur;
    target.scour_m = d;
    if (n == 2)
        return state_now(p, &target, 0);
    if (strcmp(w[2], "ramp") != 0)
        return fail(p, "unexpected '%s' after the depth (expected 'ramp DURATION')", w[2]);
    if ((rc = need_duration(p, w, n, 3, &dur, &used)) < 0)
        return rc;
    if (3 + used != n)
        return fail(p, "unexpected '%s' after the duration", w[3 + used]);
    return segment(p, &target, dur, (int)lround(fabs(d - p->cur.scour_m) / p->lim->mesh_m), 0);
}

/* "every DURATION" at w[at] (if any): the ramp's update interval (60 s). */
static int ramp_every(struct parser *p, char **w, int n, int at, double *ret)
{
    *ret = 60.0;
    if (at >= n)
        return 0;
    if (strcmp(w[at], "every") != 0)
        return fail(p, "unexpected '%s' after the duration (expected 'every DURATION')", w[at]);
    int used = 0, rc = need_duration(p, w, n, at + 1, ret, &used);
    if (rc < 0)
        return rc;
    if (at + 1 + used != n)
        return fail(p, "unexpected '%s' after the interval", w[at + 1 + used]);
    return 0;
}

static int line_temperature(struct parser *p, char **w, int n)
{
    int r = 1;
    while (r < n && strcmp(w[r], "ramp") != 0)
        r++;
    struct sim_state target = p->cur;
    int used = 0, rc = parse_temps(p, w + 1, r - 1, &target.temp);
    if (rc < 0)
        return rc;
    if (r == n)
        return state_now(p, &target, 1);
    double dur = 0, every;
    if ((rc = need_duration(p, w, n, r + 1, &dur, &used)) < 0)
        return rc;
    if ((rc = ramp_every(p, w, n, r + 1 + used, &every)) < 0)
        return rc;
    int steps = (int)ceil(dur / every - 1e-9);
    if (steps < 1)
        steps = 1;
    if (steps > 1000000)
        return fail(p, "ramp interval too short (more than 1e6 steps)");
    return segment(p, &target, dur, steps, 1);
}

/* weather [key=value ...] | weather off */
static int line_weather(struct parser *p, char **w, int n)
{
    struct sim_scn_event *e;
    if (n == 2 && !strcmp(w[1], "off")) {
        if (!p->weather_on)
            return fail(p, "weather off: the weather is not on");
        p->weather_on = 0;
        p->cur.temp = (struct sim_temps){NAN, NAN, NAN, NAN}; /* where the weather left them */
        return push(p, SIM_SCN_WEATHER) ? 0 : -ENOMEM;
    }
    char spec[MAX_LINE] = "", msg[256];
    size_t off = 0;
    for (int i = 1; i < n; i++) {
        size_t l = strlen(w[i]);
        if (off + l + 2 > sizeof(spec))
            return fail(p, "weather spec too long");
        if (i > 1)
            spec[off++] = ' ';
        memcpy(spec + off, w[i], l);
        off += l;
        spec[off] = '\0';
    }
    struct sim_weather_params wp;
    if (sim_weather_parse(spec, &p->weather, &wp, msg, sizeof(msg)) < 0)
        return fail(p, "%s", msg);
    p->weather = wp;
    p->weather_on = 1;
    if (!(e = push(p, SIM_SCN_WEATHER)))
        return -ENOMEM;
    e->weather_on = 1;
    e->weather = wp;
    return 0;
}

static int parse_line(struct parser *p, char **w, int n)
{
    static const struct {
        const char *key;
        int (*fn)(struct parser *p, char **w, int n);
    } keys[] = {
        {"seed", line_seed},
        {"load", line_load},
        {"run", line_run},
        {"hold", line_run},
        {"healthy", line_run},
        {"scour", line_scour},
        {"temperature", line_temperature},
        {"weather", line_weather},
    };
    for (size_t i = 0; i < sizeof(keys) / sizeof(keys[0]); i++)
        if (!strcmp(w[0], keys[i].key))
            return keys[i].fn(p, w, n);
    return fail(p,
                "unknown keyword '%s' (seed, load, scour, temperature, weather, run, hold, "
                "healthy)",
                w[0]);
}

int sim_scenario_parse(const char *text, size_t len, const struct sim_state *start,
                       const struct sim_scenario_limits *lim, struct sim_scenario **ret, char *err,
                       size_t errlen)
{
    struct sim_scenario_limits dl;
    if (!lim) {
        sim_scenario_limits_default(&dl);
        lim = &dl;
    }
    if (err && errlen)
        err[0] = '\0';
    if (!ret || (!text && len))
        return -EINVAL;
    struct parser p = {.lim = lim, .err = err, .errlen = errlen};
    if (start)
        p.cur = *start;
    else
        sim_state_default(&p.cur);
    if (lim->weather) {
        p.weather = *lim->weather;
        p.weather_on = 1;
    } else {
        sim_weather_params_default(&p.weather);
    }
    p.s = calloc(1, sizeof(*p.s));
    if (!p.s)
        return -ENOMEM;
    int rc = 0;
    size_t pos = 0;
    while (pos < len && rc == 0) {
        size_t eol = pos;
        while (eol < len && text[eol] != '\n')
            eol++;
        p.line++;
        char buf[MAX_LINE];
        size_t l = eol - pos;
        if (l >= sizeof(buf)) {
            rc = fail(&p, "line longer than %d characters", MAX_LINE - 1);
            break;
        }
        memcpy(buf, text + pos, l);
        buf[l] = '\0';
        pos = eol + 1;
        if (memchr(buf, '\0', l)) {
            rc = fail(&p, "NUL byte in the line");
            break;
        }
        char *hash = strchr(buf, '#');
        if (hash)
            *hash = '\0';
        char *w[MAX_WORDS];
        int n = 0;
        for (char *save = NULL, *t = strtok_r(buf, " \t\r\f\v", &save); t;
             t = strtok_r(NULL, " \t\r\f\v", &save)) {
            if (n == MAX_WORDS) {
                rc = fail(&p, "more than %d words", MAX_WORDS);
                break;
            }
            w[n++] = t;
        }
        if (rc == 0 && n > 0)
            rc = parse_line(&p, w, n);
    }
    if (rc == 0) {
        int segs = 0;
        for (int i = 0; i < p.s->n; i++)
            segs += p.s->ev[i].kind == SIM_SCN_RUN || p.s->ev[i].kind == SIM_SCN_RAMP;
        if (segs == 0) {
            if (err && errlen)
                snprintf(err, errlen, "the scenario has no segment (run, healthy or ramp line)%s",
                         p.line == 0 ? ": the file is empty" : "");
            rc = -EINVAL;
        }
    }
    if (rc < 0) {
        sim_scenario_free(p.s);
        return rc;
    }
    *ret = p.s;
    return 0;
}

int sim_scenario_load(const char *path, const struct sim_state *start,
                      const struct sim_scenario_limits *lim, struct sim_scenario **ret, char *err,
                      size_t errlen)
{
    if (!path || !ret)
        return -EINVAL;
    FILE *f = fopen(path, "rb");
    if (!f) {
        int e = errno;
        if (err && errlen)
            snprintf(err, errlen, "%s: %s", path, strerror(e));
        return -e;
    }
    size_t cap = 4096, len = 0;
    char *buf = malloc(cap);
    int rc = buf ? 0 : -ENOMEM;
    while (rc == 0) {
        if (len == cap) {
            if (cap >= (size_t)16 << 20) {
                rc = -EFBIG;
                if (err && errlen)
                    snprintf(err, errlen, "%s: larger than 16 MiB", path);
                break;
            }
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                rc = -ENOMEM;
                break;
            }
            buf = nb;
            cap *= 2;
        }
        size_t r = fread(buf + len, 1, cap - len, f);
        len += r;
        if (r == 0) {
            if (ferror(f)) {
                rc = -EIO;
                if (err && errlen)
                    snprintf(err, errlen, "%s: read error", path);
            }
            break;
        }
    }
    fclose(f);
    if (rc == 0) {
        char msg[256];
        rc = sim_scenario_parse(buf, len, start, lim, ret, msg, sizeof(msg));
        if (rc < 0 && err && errlen)
            snprintf(err, errlen, "%s: %s", path, msg);
    }
    free(buf);
    return rc;
}

struct sim_scenario *sim_scenario_free(struct sim_scenario *s)
{
    if (!s)
        return NULL;
    free(s->ev);
    free(s);
    return NULL;
}
