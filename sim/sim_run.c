/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_run: warm-up, load case or scenario timeline on a sim_dyn (see sim_run.h). */
#include "sim/sim_run.h"

#include "sim/sim_weather.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>

void sim_run_params_default(struct sim_run_params *ret)
{
    ret->warmup_s = 0;
    ret->loads = SIM_LOAD_AMBIENT;
    sim_state_default(&ret->start);
    ret->scn = NULL;
    ret->duration_s = 1000;
    ret->chunk = SIM_RUN_CHUNK_DEFAULT;
    ret->weather = NULL;
    ret->clock_s = 0;
    ret->mount = NULL;
}

double sim_run_duration_s(const struct sim_run_params *p)
{
    return p->scn ? p->scn->total_s : p->duration_s;
}

double sim_run_truck_duration_s(const struct sim_truck_params *tp, double span_m)
{
    return (tp->approach_m + 2 * span_m + tp->wheelbase_m) / tp->speed_mps + SIM_RUN_TRUCK_FREE_S;
}

struct exec {
    struct sim_dyn *d;
    const struct sim_run_params *p;
    sim_run_sink_fn sink;
    void *ctx;
    struct sim_run_stats *st;
    double *buf;            /* [chunk x 3] */
    double *mount;          /* [chunk x 2] (p->mount only) */
    double fs;              /* Hz */
    double t_target;        /* s of output requested so far */
    double mesh_m;          /* scour mesh of the model */
    struct sim_state cur;   /* the model's state */
    struct sim_weather *wx; /* the weather while it is on */
    double wx_next;         /* its next update, s */
    int wx_fresh;           /* 1: the next update is applied whatever it moved */
};

#define T_EPS 1e-6 /* s: two breakpoints closer than this coincide */

static int warm_up(struct exec *x)
{
    long nw = lround(x->p->warmup_s * x->fs), chunk = x->p->chunk;
    int rc = sim_dyn_set_load(x->d, x->p->loads & SIM_LOAD_AMBIENT);
    for (long k = 0; k < nw && rc == 0; k += chunk) {
        long n = nw - k > chunk ? chunk : nw - k;
        rc = sim_dyn_advance(x->d, n, x->buf);
        if (rc == 0) {
            x->st->warm_samples += n;
            rc = x->sink(x->ctx, x->buf, n, 1);
        }
    }
    return rc;
}

/* The mounting temperatures of samples first .. first + n - 1. */
static int fill_mount(struct exec *x, long first, long n)
{
    for (long i = 0; i < n; i++) {
        double *m = x->mount + 2 * i;
        if (x->wx) {
            int rc = sim_weather_air(x->wx, (double)(first + i) / x->fs, &m[0]);
            if (rc < 0)
                return rc;
            m[1] = m[0];
        } else {
            m[0] = x->cur.temp.deck_c;
            m[1] = x->cur.temp.pier_c;
        }
    }
    return x->p->mount(x->ctx, x->mount, n);
}

static int advance(struct exec *x, double seconds)
{
    x->t_target += seconds;
    long want = lround(x->t_target * x->fs) - x->st->samples, chunk = x->p->chunk;
    while (want > 0) {
        long n = want > chunk ? chunk : want;
        int rc = sim_dyn_advance(x->d, n, x->buf);
        if (rc < 0)
            return rc;
        if (x->mount && (rc = fill_mount(x, x->st->samples, n)) < 0)
            return rc;
        x->st->samples += n;
        want -= n;
        rc = x->sink(x->ctx, x->buf, n, 0);
        if (rc != 0)
            return rc;
    }
    return 0;
}

static void interp_state(const struct sim_state *a, const struct sim_state *b, double f,
                         double mesh, struct sim_state *ret)
{
    ret->scour_m = a->scour_m + f * (b->scour_m - a->scour_m);
    ret->scour_m = round(ret->scour_m / mesh) * mesh; /* scour ramps move in mesh steps */
    ret->temp.deck_c = a->temp.deck_c + f * (b->temp.deck_c - a->temp.deck_c);
    ret->temp.pier_c = a->temp.pier_c + f * (b->temp.pier_c - a->temp.pier_c);
    ret->temp.abutment_c = a->temp.abutment_c + f * (b->temp.abutment_c - a->temp.abutment_c);
    ret->temp.pile_c = a->temp.pile_c + f * (b->temp.pile_c - a->temp.pile_c);
}

static int set_state_how(struct exec *x, const struct sim_state *s, int line, int small)
{
    int rc = small ? sim_dyn_set_state_small(x->d, s) : sim_dyn_set_state(x->d, s);
    if (rc < 0) {
        x->st->line = line;
        x->st->failed = *s;
        return rc;
    }
    x->cur = *s;
    x->st->state_changes++;
    return 0;
}

static int set_state(struct exec *x, const struct sim_state *s, int line)
{
    return set_state_how(x, s, line, 0);
}

/* The event's target: its temperatures only if it sets them, else the current ones. */
static struct sim_state target_of(const struct exec *x, const struct sim_scn_event *e)
{
    struct sim_state s = e->state;
    if (!e->temp_set)
        s.temp = x->cur.temp;
    return s;
}

static int ramp(struct exec *x, const struct sim_scn_event *e, const struct sim_state *from)
{
    int rc = 0;
    struct sim_state target = target_of(x, e);
    for (int k = 1; k <= e->nsteps && rc == 0; k++) {
        struct sim_state s;
        interp_state(from, &target, (double)k / e->nsteps, x->mesh_m, &s);
        rc = set_state(x, &s, e->line);
        if (rc == 0)
            rc = advance(x, e->duration_s / e->nsteps);
    }
    return rc;
}

/* ---- weather ----------------------------------------------------------------------------- */

static int weather_start(struct exec *x, const struct sim_weather_params *wp, int line)
{
    x->wx = sim_weather_free(x->wx);
    int rc = sim_weather_new(wp, x->t_target, x->p->clock_s, &x->wx);
    if (rc < 0) {
        x->st->line = line;
        return rc;
    }
    x->wx_next = x->t_target; /* applied at the next segment's start */
    x->wx_fresh = 1;
    return 0;
}

/* The weather's member temperatures at t into x->cur if one of them has moved by at least
 * step_c since they were last applied (or force); the next update after t. Returns 1 if
 * x->cur changed, 0 if not, or < 0. */
static int weather_temps(struct exec *x, double t, int force)
{
    struct sim_weather_out o;
    int rc = sim_weather_at(x->wx, t, &o);
    if (rc < 0)
        return rc;
    const struct sim_weather_params *wp = sim_weather_params(x->wx);
    double ev = wp->every_s, t0 = sim_weather_t0(x->wx);
    x->wx_next = t0 + (floor((t - t0) / ev + T_EPS) + 1) * ev;
    const struct sim_temps *a = &x->cur.temp, *b = &o.temp;
    double moved = fmax(fmax(fabs(a->deck_c - b->deck_c), fabs(a->pier_c - b->pier_c)),
                        fmax(fabs(a->abutment_c - b->abutment_c), fabs(a->pile_c - b->pile_c)));
    if (!force && moved < wp->step_c)
        return 0;
    x->cur.temp = o.temp;
    return 1;
}

/* A run (e NULL: duration dur) or scour-ramp segment while the weather is on: at each
 * breakpoint (a ramp step, a weather update, both) one state change, then on to the next. */
static int segment_weather(struct exec *x, const struct sim_scn_event *e, double dur,
                           const struct sim_state *from)
{
    int n = e && e->kind == SIM_SCN_RAMP ? e->nsteps : 0, k = 1, line = e ? e->line : 0;
    double t_start = x->t_target, t_end = t_start + dur, step = n ? dur / n : 0;
    double t = t_start;
    for (;;) {
        int changed = 0, stepped = 0, fresh = x->wx_fresh, rc;
        if (t >= t_end - T_EPS) /* what falls due at the end is the next segment's */
            return 0;
        if (k <= n && t >= t_start + (k - 1) * step - T_EPS) {
            double f = (double)k / n, sc = from->scour_m + f * (e->state.scour_m - from->scour_m);
            x->cur.scour_m = round(sc / x->mesh_m) * x->mesh_m;
            k++;
            changed = stepped = 1;
        }
        if (t >= x->wx_next - T_EPS) {
            if ((rc = weather_temps(x, t, x->wx_fresh)) < 0)
                return rc;
            changed |= rc;
            x->wx_fresh = 0;
        }
        /* the weather's own small steps: modes to SIM_DYN_SMALL_TOL (sim_dyn.h) */
        if (changed && (rc = set_state_how(x, &x->cur, line, !stepped && !fresh)) < 0)
            return rc;
        double tn = t_end;
        if (k <= n && t_start + (k - 1) * step < tn)
            tn = t_start + (k - 1) * step;
        if (x->wx_next < tn)
            tn = x->wx_next;
        if ((rc = advance(x, tn - x->t_target)) != 0)
            return rc;
        t = tn;
    }
}

static int timeline(struct exec *x, const struct sim_scenario *scn)
{
    unsigned loads = x->p->loads;
    struct sim_state cur = x->cur;
    int rc = 0;
    for (int i = 0; i < scn->n && rc == 0; i++) {
        const struct sim_scn_event *e = &scn->ev[i];
        switch (e->kind) {
        case SIM_SCN_SEED:
            rc = sim_dyn_reseed(x->d, e->seed);
            break;
        case SIM_SCN_LOAD:
            loads = e->loads;
            rc = sim_dyn_set_load(x->d, loads & SIM_LOAD_AMBIENT);
            break;
        case SIM_SCN_STATE:
            cur = target_of(x, e);
            rc = set_state(x, &cur, e->line);
            x->cur = cur;
            break;
        case SIM_SCN_RUN:
            x->st->segments++;
            rc = sim_dyn_set_load(x->d, loads);
            if (rc == 0)
                rc = x->wx ? segment_weather(x, e, e->duration_s, &cur) : advance(x, e->duration_s);
            cur = x->cur;
            break;
        case SIM_SCN_RAMP:
            x->st->segments++;
            rc = sim_dyn_set_load(x->d, loads);
            if (rc == 0 && x->wx) {
                rc = segment_weather(x, e, e->duration_s, &cur);
                cur = x->cur;
            } else if (rc == 0) {
                struct sim_state target = target_of(x, e);
                rc = ramp(x, e, &cur);
                cur = x->cur = target;
            }
            break;
        case SIM_SCN_WEATHER:
            if (e->weather_on)
                rc = weather_start(x, &e->weather, e->line);
            else
                x->wx = sim_weather_free(x->wx); /* the temperatures stay */
            break;
        }
    }
    return rc;
}

int sim_run_exec(struct sim_dyn *d, const struct sim_run_params *p, sim_run_sink_fn sink, void *ctx,
                 struct sim_run_stats *stats)
{
    struct sim_run_stats local;
    struct sim_run_stats *st = stats ? stats : &local;
    *st = (struct sim_run_stats){0};
    if (!d || !p || !sink || p->chunk < 1 || !(p->warmup_s >= 0) || !isfinite(p->warmup_s) ||
        (!p->scn && (!(p->duration_s >= 0) || !isfinite(p->duration_s))))
        return -EINVAL;
    struct exec x = {
        .d = d,
        .p = p,
        .sink = sink,
        .ctx = ctx,
        .st = st,
        .buf = malloc(sizeof(double) * 3 * (size_t)p->chunk),
        .fs = sim_dyn_fs(d),
        .mesh_m = sim_model_params(sim_dyn_model(d))->elem_len_m,
    };
    x.cur = p->start;
    if (p->mount)
        x.mount = malloc(sizeof(double) * 2 * (size_t)p->chunk);
    int rc = !x.buf || (p->mount && !x.mount) ? -ENOMEM : 0;
    if (rc == 0 && p->weather && (rc = weather_start(&x, p->weather, 0)) == 0 &&
        (rc = weather_temps(&x, 0, 1)) > 0) {
        x.wx_fresh = 0;
        rc = set_state(&x, &x.cur, 0); /* the warm-up in the weather's state at t = 0 */
    }
    if (rc == 0)
        rc = warm_up(&x);
    if (rc == 0 && !p->scn) {
        st->segments = 1;
        rc = sim_dyn_set_load(d, p->loads);
        if (rc == 0)
            rc = x.wx ? segment_weather(&x, NULL, p->duration_s, &x.cur)
                      : advance(&x, p->duration_s);
    } else if (rc == 0) {
        rc = timeline(&x, p->scn);
    }
    sim_weather_free(x.wx);
    free(x.mount);
    free(x.buf);
    return rc;
}
