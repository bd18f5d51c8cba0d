/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_decision: the decision engine (see scd_decision.h for the rules). */
#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_decision_state.h"
#include "daemon/lib/scd_decision_stats.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const enum scd_decision_class slot_classes[SCD_DECISION_N_SLOTS] = {
    SCD_DECISION_SCOUR,   SCD_DECISION_WARMING,       SCD_DECISION_REFILLING,
    SCD_DECISION_COOLING, SCD_DECISION_INDETERMINATE,
};

/* Relative changes of a calibration column must be strictly monotone in depth. */
static bool column_monotone(const double *v, size_t n)
{
    int sgn = 0;
    for (size_t i = 1; i < n; i++) {
        double d = v[i] - v[i - 1];
        int s = d > 0.0 ? 1 : d < 0.0 ? -1 : 0;
        if (s == 0 || (sgn != 0 && s != sgn))
            return false;
        sgn = s;
    }
    return true;
}

int scd_decision_params_check(const struct scd_decision_params *p)
{
    if (!p)
        return -EINVAL;
    if (p->baseline_windows < 1 || p->baseline_windows > SCD_DECISION_MAX_BASELINE)
        return -EINVAL;
    if (p->test != SCD_DECISION_TEST_KSIGMA && p->test != SCD_DECISION_TEST_TTEST)
        return -EINVAL;
    if (!(p->k > 0.0) || !isfinite(p->k) || !(p->alpha > 0.0) || !(p->alpha <= 0.5))
        return -EINVAL;
    if (p->pool_windows < 1 || p->pool_windows > SCD_DECISION_MAX_POOL)
        return -EINVAL;
    if (!(p->min_rel_f >= 0.0) || !isfinite(p->min_rel_f) || !(p->min_rel_msr >= 0.0) ||
        !isfinite(p->min_rel_msr))
        return -EINVAL;
    if (p->raise_windows < 1 || p->raise_windows > SCD_DECISION_MAX_PERSIST ||
        p->raise_windows_warning > SCD_DECISION_MAX_PERSIST || p->clear_windows < 1 ||
        p->clear_windows > SCD_DECISION_MAX_PERSIST)
        return -EINVAL;
    if (p->min_valid_segments < 2)
        return -EINVAL;
    if (p->comp.mode != SCD_ENVCOMP_OFF && scd_envcomp_params_check(&p->comp) < 0)
        return -EINVAL;
    if (p->n_cal == 1 || p->n_cal > SCD_DECISION_MAX_CAL)
        return -EINVAL;
    if (p->n_cal == 0)
        return 0;
    for (size_t i = 0; i < p->n_cal; i++) {
        if (!isfinite(p->cal_depth_m[i]) || !isfinite(p->cal_msr[i]) || p->cal_msr[i] == 0.0 ||
            !isfinite(p->cal_f_hz[i]))
            return -EINVAL;
        if (i > 0 && !(p->cal_depth_m[i] > p->cal_depth_m[i - 1]))
            return -EINVAL;
        if (p->cal_band && !(p->cal_sd_rel_msr[i] >= 0 && isfinite(p->cal_sd_rel_msr[i]) &&
                             p->cal_sd_rel_f[i] >= 0 && isfinite(p->cal_sd_rel_f[i])))
            return -EINVAL;
    }
    if (!column_monotone(p->cal_msr, p->n_cal))
        return -EINVAL;
    if (scd_decision_f_curve_present(p)) {
        for (size_t i = 0; i < p->n_cal; i++)
            if (!(p->cal_f_hz[i] > 0.0))
                return -EINVAL;
        if (!column_monotone(p->cal_f_hz, p->n_cal))
            return -EINVAL;
    } else {
        for (size_t i = 0; i < p->n_cal; i++)
            if (p->cal_f_hz[i] != 0.0)
                return -EINVAL; /* f column absent means all zero */
    }
    return 0;
}

int scd_decision_slot_of(enum scd_decision_class cls)
{
    for (int i = 0; i < SCD_DECISION_N_SLOTS; i++)
        if (slot_classes[i] == cls)
            return i;
    return -1;
}

enum scd_decision_class scd_decision_slot_class(int slot)
{
    return slot_classes[slot];
}

static enum scd_decision_severity severity_of(enum scd_decision_class cls)
{
    switch (cls) {
    case SCD_DECISION_SCOUR:
        return SCD_DECISION_SEV_CRITICAL;
    case SCD_DECISION_INDETERMINATE:
    case SCD_DECISION_REFILLING:
        return SCD_DECISION_SEV_WARNING;
    default:
        return SCD_DECISION_SEV_INFO;
    }
}

/* Agreeing windows that raise the alert of cls: N_w for the warning severity, N otherwise. */
static unsigned raise_windows_of(const struct scd_decision_params *p, enum scd_decision_class cls)
{
    if (severity_of(cls) == SCD_DECISION_SEV_WARNING && p->raise_windows_warning > 0)
        return p->raise_windows_warning;
    return p->raise_windows;
}

void scd_decision_comp_leave(struct scd_decision_st *s)
{
    s->comp_pool = false;
    s->n_pool = 0;
    s->have_episode = false; /* a compensated reference: taken again at the next scour */
}

void scd_decision_state_adapt(struct scd_decision_st *s, const struct scd_decision_params *p)
{
    if (s->n_pool > p->pool_windows) {
        unsigned drop = s->n_pool - p->pool_windows;
        memmove(s->pool, s->pool + drop, p->pool_windows * sizeof(s->pool[0]));
        memmove(s->pool_pred, s->pool_pred + drop, p->pool_windows * sizeof(s->pool_pred[0]));
        s->n_pool = p->pool_windows;
    }
    if (!s->baseline_ready && s->baseline_count >= p->baseline_windows)
        s->baseline_ready = true;
}

static void state_init(struct scd_decision_st *s)
{
    memset(s, 0, sizeof(*s));
    s->next_id = 1;
}

int scd_decision_new(const struct scd_decision_params *params, struct scd_decision **ret)
{
    int r = ret ? scd_decision_params_check(params) : -EINVAL;
    if (r < 0)
        return r;
    struct scd_decision *d = calloc(1, sizeof(*d));
    if (!d)
        return -ENOMEM;
    d->p = *params;
    state_init(&d->s);
    if (params->comp.mode != SCD_ENVCOMP_OFF && (r = scd_envcomp_new(&params->comp, &d->ec)) < 0) {
        free(d);
        return r;
    }
    *ret = d;
    return 0;
}

struct scd_decision *scd_decision_free(struct scd_decision *d)
{
    if (d)
        scd_envcomp_free(d->ec);
    free(d);
    return NULL;
}

const struct scd_envcomp *scd_decision_envcomp(const struct scd_decision *d)
{
    return d->ec;
}

int scd_decision_set_params(struct scd_decision *d, const struct scd_decision_params *params)
{
    int r = scd_decision_params_check(params);
    if (r < 0)
        return r;
    int fresh = 0; /* a model starts training */
    if (params->comp.mode == SCD_ENVCOMP_OFF) {
        d->ec = scd_envcomp_free(d->ec);
    } else if (!d->ec) {
        if ((r = scd_envcomp_new(&params->comp, &d->ec)) < 0)
            return r;
        fresh = 1;
    } else if ((r = scd_envcomp_set_params(d->ec, &params->comp)) < 0) {
        return r;
    } else {
        fresh = r;
    }
    if ((!d->ec || !scd_envcomp_trained(d->ec)) && d->s.comp_pool)
        scd_decision_comp_leave(&d->s); /* off, or retraining */
    d->p = *params;
    scd_decision_state_adapt(&d->s, &d->p);
    return fresh;
}

void scd_decision_rebaseline(struct scd_decision *d)
{
    struct scd_decision_st *s = &d->s;
    s->baseline_ready = false;
    s->baseline_count = 0;
    memset(&s->base_f, 0, sizeof(s->base_f));
    memset(&s->base_msr, 0, sizeof(s->base_msr));
    s->n_pool = 0;
    s->clear_pending = true;
    s->comp_pool = false;
    if (d->ec)
        scd_envcomp_reset(d->ec);
}

static void stats_of(const struct scd_decision_summary *s, struct scd_decision_stats *ret)
{
    ret->n = s->n;
    ret->mean = s->mean;
    ret->std = sqrt(scd_decision_summary_var(s));
}

/* Change of one quantity from ref to cur under the configured test. */
static void change_of(const struct scd_decision_params *p, double min_rel,
                      const struct scd_decision_summary *ref,
                      const struct scd_decision_summary *cur, struct scd_decision_change *ret)
{
    memset(ret, 0, sizeof(*ret));
    if (ref->n < 2 || cur->n < 2 || ref->mean == 0.0)
        return;
    ret->valid = true;
    ret->ref_mean = ref->mean;
    ret->delta = cur->mean - ref->mean;
    ret->rel = ret->delta / fabs(ref->mean);
    if (p->test == SCD_DECISION_TEST_KSIGMA) {
        /* std of the difference of the two means, scatter from the reference segments */
        double se =
            sqrt(scd_decision_summary_var(ref)) * sqrt(1.0 / (double)ref->n + 1.0 / (double)cur->n);
        double z = se > 0.0 ? fabs(ret->delta) / se : (ret->delta == 0.0 ? 0.0 : DBL_MAX);
        if (z > DBL_MAX)
            z = DBL_MAX;
        ret->stat = z;
        ret->df = 0.0;
        ret->p = erfc(z / sqrt(2.0));
        ret->passes_test = z > p->k;
    } else {
        (void)scd_decision_welch(ref, cur, &ret->stat, &ret->df, &ret->p);
        ret->passes_test = ret->p < p->alpha;
    }
    ret->big_enough = fabs(ret->rel) >= min_rel;
    if (ret->passes_test && ret->big_enough)
        ret->direction = ret->delta < 0.0 ? -1 : 1;
}

static enum scd_decision_class classify(int dmsr, int df, bool *ret_masking)
{
    *ret_masking = df < 0 && dmsr == 0;
    if (dmsr == 0 && df == 0)
        return SCD_DECISION_NORMAL;
    if (dmsr == 0 || df == 0)
        return SCD_DECISION_INDETERMINATE;
    if (dmsr < 0)
        return df < 0 ? SCD_DECISION_SCOUR : SCD_DECISION_COOLING;
    return df < 0 ? SCD_DECISION_WARMING : SCD_DECISION_REFILLING;
}

static void push_event(struct scd_decision_result *r, enum scd_decision_event_type type, int slot,
                       const struct scd_decision_slot *sl)
{
    struct scd_decision_event *e = &r->events[r->n_events++];
    memset(e, 0, sizeof(*e));
    e->type = type;
    e->cls = slot_classes[slot];
    e->severity = severity_of(e->cls);
    e->alert_id = sl->id;
    e->raised_seq = sl->raised_seq;
    e->seq = r->seq;
    e->windows = sl->windows;
    /* evidence: the step's changes (all zero/invalid for the clears of a rebaseline) */
    e->f_vs_baseline = r->f_vs_baseline;
    e->msr_vs_baseline = r->msr_vs_baseline;
    e->against_episode = r->episode && e->cls != SCD_DECISION_SCOUR && e->cls == r->cls;
    e->comp_status = r->comp.status;
    e->f_change = e->against_episode ? r->f_vs_episode : r->f_vs_baseline;
    e->msr_change = e->against_episode ? r->msr_vs_episode : r->msr_vs_baseline;
    if (type != SCD_DECISION_EV_CLEARED) {
        e->depth_source = r->depth_source;
        e->depth_m = r->depth_m;
        e->depth_beyond = r->depth_beyond;
        e->depth_interval = r->depth_interval;
        e->depth_lo_m = r->depth_lo_m;
        e->depth_hi_m = r->depth_hi_m;
        e->depth_hi_beyond = r->depth_hi_beyond;
    }
}

static bool still_down(const struct scd_decision_change *c)
{
    return c->valid && c->delta < 0.0 && c->p < 2.0 * SCD_DECISION_HOLD_P;
}

/* Persistence: one verdict window of class cls (normal or an alertable class). */
static void update_alerts(const struct scd_decision_params *p, struct scd_decision_st *s,
                          struct scd_decision_result *r)
{
    for (int i = 0; i < SCD_DECISION_N_SLOTS; i++) {
        struct scd_decision_slot *sl = &s->slots[i];
        /* the scour alert follows the class against the baseline (see "scour episode") */
        enum scd_decision_class c =
            slot_classes[i] == SCD_DECISION_SCOUR ? r->cls_baseline : r->cls;
        /* an active scour alert is held while f or the MSR is still significantly down, even by
         * less than the minimum change (scd_decision.h, "Holding a scour alert") */
        if (slot_classes[i] == SCD_DECISION_SCOUR && sl->active && c != SCD_DECISION_SCOUR &&
            (still_down(&r->f_vs_baseline) || still_down(&r->msr_vs_baseline)))
            continue;
        if (slot_classes[i] == c) {
            if (sl->agree_run < UINT32_MAX)
                sl->agree_run++;
            sl->other_run = 0;
            if (sl->active) {
                if (sl->windows < UINT32_MAX)
                    sl->windows++;
                push_event(r, SCD_DECISION_EV_UPDATED, i, sl);
            } else if (sl->agree_run >= raise_windows_of(p, slot_classes[i])) {
                sl->active = true;
                sl->id = s->next_id++;
                sl->raised_seq = r->seq;
                sl->windows = sl->agree_run;
                push_event(r, SCD_DECISION_EV_RAISED, i, sl);
            }
        } else {
            sl->agree_run = 0;
            if (sl->other_run < UINT32_MAX)
                sl->other_run++;
            if (sl->active && sl->other_run >= p->clear_windows) {
                sl->active = false;
                push_event(r, SCD_DECISION_EV_CLEARED, i, sl);
            }
        }
    }
}

static int check_window(const struct scd_decision_st *s, const struct scd_decision_window *w)
{
    if (!w || (w->n_valid > 0 && (!w->f_hz || !w->msr)))
        return -EINVAL;
    if (s->have_seq && w->seq <= s->last_seq)
        return -EINVAL;
    for (size_t i = 0; i < w->n_valid; i++)
        if (!isfinite(w->f_hz[i]) || !(w->f_hz[i] > 0.0) || !isfinite(w->msr[i]))
            return -EINVAL;
    return 0;
}

int scd_decision_step(struct scd_decision *d, const struct scd_decision_window *win,
                      struct scd_decision_result *ret)
{
    if (!d || !ret)
        return -EINVAL;
    int rc = check_window(&d->s, win);
    if (rc < 0)
        return rc;
    const struct scd_decision_params *p = &d->p;
    struct scd_decision_st *s = &d->s;
    struct scd_decision_result *r = ret;
    memset(r, 0, sizeof(*r));

    struct scd_decision_wsum cur = {.seq = win->seq};
    scd_decision_summary_of(win->f_hz, win->n_valid, &cur.f);
    scd_decision_summary_of(win->msr, win->n_valid, &cur.msr);

    s->windows_seen++;
    s->have_seq = true;
    s->last_seq = win->seq;
    r->seq = win->seq;
    r->n_invalid = win->n_invalid;
    stats_of(&cur.f, &r->f);
    stats_of(&cur.msr, &r->msr);

    struct scd_envcomp_output eo;
    bool comp_on = d->ec && scd_decision_comp_step(d, win, &cur, &eo, r);

    if (win->n_valid < p->min_valid_segments) {
        r->cls = SCD_DECISION_INVALID; /* skipped: references and counters untouched */
        goto refs;
    }

    if (comp_on && eo.status != SCD_ENVCOMP_ST_COMPENSATED) {
        r->cls = SCD_DECISION_INVALID; /* outside the training range or no input: no verdict */
        goto refs;
    }

    if (s->clear_pending) {
        for (int i = 0; i < SCD_DECISION_N_SLOTS; i++) {
            struct scd_decision_slot *sl = &s->slots[i];
            if (sl->active) {
                sl->active = false;
                push_event(r, SCD_DECISION_EV_CLEARED, i, sl);
            }
            sl->agree_run = 0;
            sl->other_run = 0;
        }
        s->clear_pending = false;
    }

    if (s->have_prev) {
        change_of(p, p->min_rel_f, &s->prev.f, &cur.f, &r->f_vs_previous);
        change_of(p, p->min_rel_msr, &s->prev.msr, &cur.msr, &r->msr_vs_previous);
    }
    s->prev = cur;
    s->have_prev = true;

    if (!s->baseline_ready) {
        scd_decision_summary_pool(&s->base_f, &cur.f);
        scd_decision_summary_pool(&s->base_msr, &cur.msr);
        s->baseline_count++;
        if (s->baseline_count >= p->baseline_windows)
            s->baseline_ready = true;
        r->cls = SCD_DECISION_BASELINE;
        goto refs;
    }

    if (comp_on && !s->comp_pool) { /* the model takes over: a pool of compensated windows */
        s->n_pool = 0;
        s->comp_pool = true;
        s->have_episode = false; /* an uncompensated reference: taken again at the next scour */
    }
    if (s->n_pool == p->pool_windows) {
        memmove(s->pool, s->pool + 1, (s->n_pool - 1) * sizeof(s->pool[0]));
        memmove(s->pool_pred, s->pool_pred + 1, (s->n_pool - 1) * sizeof(s->pool_pred[0]));
        s->n_pool--;
    }
    s->pool[s->n_pool] = cur;
    if (comp_on) {
        s->pool_pred[s->n_pool][0] = eo.pred[0];
        s->pool_pred[s->n_pool][1] = eo.pred[1];
        s->pool_pred[s->n_pool][2] = eo.pred_se[0];
        s->pool_pred[s->n_pool][3] = eo.pred_se[1];
    } else {
        memset(s->pool_pred[s->n_pool], 0, sizeof(s->pool_pred[0]));
    }
    s->n_pool++;
    struct scd_decision_summary pf = {0}, pm = {0};
    if (comp_on) {
        scd_decision_comp_changes(d, &pf, &pm, r);
    } else {
        for (unsigned i = 0; i < s->n_pool; i++) {
            scd_decision_summary_pool(&pf, &s->pool[i].f);
            scd_decision_summary_pool(&pm, &s->pool[i].msr);
        }
        change_of(p, p->min_rel_f, &s->base_f, &pf, &r->f_vs_baseline);
        change_of(p, p->min_rel_msr, &s->base_msr, &pm, &r->msr_vs_baseline);
    }
    r->current_windows = s->n_pool;
    stats_of(&pf, &r->f_current);
    stats_of(&pm, &r->msr_current);
    r->cls = classify(r->msr_vs_baseline.direction, r->f_vs_baseline.direction, &r->masking);
    r->cls_baseline = r->cls;
    int sc = scd_decision_slot_of(SCD_DECISION_SCOUR);
    /* the episode reference moves on only while the scoured state is steady or deepening
     * (no change, or both down, against it); a single significant quantity may be the start
     * of a slow change, which a creeping reference would never see */
    bool move_ref = true;
    if (s->slots[sc].active && s->have_episode) {
        change_of(p, p->min_rel_f, &s->episode.f, &pf, &r->f_vs_episode);
        change_of(p, p->min_rel_msr, &s->episode.msr, &pm, &r->msr_vs_episode);
        bool m;
        enum scd_decision_class ce =
            classify(r->msr_vs_episode.direction, r->f_vs_episode.direction, &m);
        r->episode = true;
        if (ce == SCD_DECISION_WARMING || ce == SCD_DECISION_COOLING ||
            ce == SCD_DECISION_REFILLING) {
            r->cls = ce;
            r->masking = false;
        }
        move_ref = ce == SCD_DECISION_NORMAL || ce == SCD_DECISION_SCOUR;
    }
    /* depth from the window's own class: a warm or cool spell on a scoured bridge moves the MSR
     * for another reason, and the curve would read a wrong depth from it */
    scd_decision_estimate_depth(p, r);
    update_alerts(p, s, r);
    if (s->slots[sc].active && r->cls == SCD_DECISION_SCOUR && move_ref) {
        s->episode = (struct scd_decision_wsum){.seq = win->seq, .f = pf, .msr = pm};
        s->have_episode = true;
    } else if (!s->slots[sc].active) {
        s->have_episode = false;
    }

refs:
    if (r->cls == SCD_DECISION_INVALID || r->cls == SCD_DECISION_BASELINE)
        r->cls_baseline = r->cls;
    if (d->ec)
        scd_decision_comp_learn(d, win, r);
    r->baseline_windows = s->baseline_count;
    r->baseline_ready = s->baseline_ready;
    if (s->baseline_count > 0) {
        stats_of(&s->base_f, &r->f_baseline);
        stats_of(&s->base_msr, &r->msr_baseline);
    }
    return 0;
}

bool scd_decision_baseline_ready(const struct scd_decision *d)
{
    return d->s.baseline_ready;
}

uint64_t scd_decision_windows_seen(const struct scd_decision *d)
{
    return d->s.windows_seen;
}

uint64_t scd_decision_last_seq(const struct scd_decision *d)
{
    return d->s.have_seq ? d->s.last_seq : 0;
}

uint64_t scd_decision_next_alert_id(const struct scd_decision *d)
{
    return d->s.next_id;
}

int scd_decision_alert_get(const struct scd_decision *d, enum scd_decision_class cls,
                           struct scd_decision_alert *ret)
{
    int i = scd_decision_slot_of(cls);
    if (i < 0)
        return -EINVAL;
    const struct scd_decision_slot *sl = &d->s.slots[i];
    ret->active = sl->active;
    ret->severity = severity_of(cls);
    ret->alert_id = sl->id;
    ret->raised_seq = sl->active ? sl->raised_seq : 0;
    ret->windows = sl->active ? sl->windows : 0;
    ret->agree_run = sl->agree_run;
    ret->other_run = sl->other_run;
    return 0;
}
