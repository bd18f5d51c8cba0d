/* sim_run: warm-up, load case or scenario timeline on a sim_dyn (see sim_run.h). */
#include "sim/sim_run.h"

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
    double *buf;     /* [chunk x 3] */
    double fs;       /* Hz */
    double t_target; /* s of output requested so far */
    double mesh_m;   /* scour mesh of the model */
};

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

static int advance(struct exec *x, double seconds)
{
    x->t_target += seconds;
    long want = lround(x->t_target * x->fs) - x->st->samples, chunk = x->p->chunk;
    while (want > 0) {
        long n = want > chunk ? chunk : want;
        int rc = sim_dyn_advance(x->d, n, x->buf);
        if (rc < 0)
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

static int set_state(struct exec *x, const struct sim_state *s, int line)
{
    int rc = sim_dyn_set_state(x->d, s);
    if (rc < 0) {
        x->st->line = line;
        x->st->failed = *s;
        return rc;
    }
    x->st->state_changes++;
    return 0;
}

static int ramp(struct exec *x, const struct sim_scn_event *e, const struct sim_state *from)
{
    int rc = 0;
    for (int k = 1; k <= e->nsteps && rc == 0; k++) {
        struct sim_state s;
        interp_state(from, &e->state, (double)k / e->nsteps, x->mesh_m, &s);
        rc = set_state(x, &s, e->line);
        if (rc == 0)
            rc = advance(x, e->duration_s / e->nsteps);
    }
    return rc;
}

static int timeline(struct exec *x, const struct sim_scenario *scn)
{
    unsigned loads = x->p->loads;
    struct sim_state cur = x->p->start;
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
            rc = set_state(x, &e->state, e->line);
            cur = e->state;
            break;
        case SIM_SCN_RUN:
            x->st->segments++;
            rc = sim_dyn_set_load(x->d, loads);
            if (rc == 0)
                rc = advance(x, e->duration_s);
            break;
        case SIM_SCN_RAMP:
            x->st->segments++;
            rc = sim_dyn_set_load(x->d, loads);
            if (rc == 0)
                rc = ramp(x, e, &cur);
            cur = e->state;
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
    if (!x.buf)
        return -ENOMEM;
    int rc = warm_up(&x);
    if (rc == 0 && !p->scn) {
        st->segments = 1;
        rc = sim_dyn_set_load(d, p->loads);
        if (rc == 0)
            rc = advance(&x, p->duration_s);
    } else if (rc == 0) {
        rc = timeline(&x, p->scn);
    }
    free(x.buf);
    return rc;
}
