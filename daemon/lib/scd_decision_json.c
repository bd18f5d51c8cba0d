/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_decision_json: the engine state to and from JSON (jansson).
 *
 * Format (version 1), one object, every key required, no other keys:
 *   {"version":1, "windows_seen":N, "have_seq":bool, "last_seq":N,
 *    "baseline":{"ready":bool, "windows":N, "f":SUM, "msr":SUM},
 *    "clear_pending":bool, "previous":null|WSUM, "pool":[WSUM, ...oldest first],
 *    "next_alert_id":N, "episode":null|WSUM (optional: absent = null),
 *    "compensation":COMP (optional: absent = compensation off, or a state from before it),
 *    "alerts":{"scour":SLOT, "warming":SLOT, "refilling":SLOT, "cooling":SLOT,
 *              "indeterminate":SLOT}}
 *   SUM  = {"n":N, "mean":x, "m2":x}     (n segments, mean, sum of squared deviations)
 *   WSUM = {"seq":N, "f":SUM, "msr":SUM}
 *   SLOT = {"active":bool, "id":N, "raised_seq":N, "windows":N, "agree_run":N, "other_run":N}
 *   COMP = {"comp_pool":bool, "pool_pred":[[pf, pm, se_f, se_m] per pool window],
 *           "model":ENVCOMP}   (predictions in ln units; ENVCOMP: scd_envcomp_json.c)
 * Reals are printed with 17 significant digits, so a double survives the round trip exactly.
 */
#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_decision_state.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static json_t *sum_to(const struct scd_decision_summary *s)
{
    return json_pack("{s:I, s:f, s:f}", "n", (json_int_t)s->n, "mean", s->mean, "m2", s->m2);
}

static json_t *wsum_to(const struct scd_decision_wsum *w)
{
    if (w->seq > INT64_MAX)
        return NULL;
    return json_pack("{s:I, s:o, s:o}", "seq", (json_int_t)w->seq, "f", sum_to(&w->f), "msr",
                     sum_to(&w->msr));
}

static json_t *slot_to(const struct scd_decision_slot *sl)
{
    if (sl->id > INT64_MAX || sl->raised_seq > INT64_MAX)
        return NULL;
    return json_pack("{s:b, s:I, s:I, s:I, s:I, s:I}", "active", sl->active, "id",
                     (json_int_t)sl->id, "raised_seq", (json_int_t)sl->raised_seq, "windows",
                     (json_int_t)sl->windows, "agree_run", (json_int_t)sl->agree_run, "other_run",
                     (json_int_t)sl->other_run);
}

static int comp_to(const struct scd_decision *d, json_t *root)
{
    char *m = scd_envcomp_to_json(d->ec);
    json_t *model = m ? json_loads(m, 0, NULL) : NULL;
    free(m);
    json_t *pp = json_array();
    for (unsigned i = 0; pp && i < d->s.n_pool; i++) {
        const double *v = d->s.pool_pred[i];
        json_array_append_new(pp, json_pack("[f, f, f, f]", v[0], v[1], v[2], v[3]));
    }
    json_t *c =
        json_pack("{s:b, s:o, s:o}", "comp_pool", d->s.comp_pool, "pool_pred", pp, "model", model);
    return c ? json_object_set_new(root, "compensation", c) : -ENOMEM;
}

char *scd_decision_state_to_json(const struct scd_decision *d)
{
    const struct scd_decision_st *s = &d->s;
    if (s->windows_seen > INT64_MAX || s->last_seq > INT64_MAX || s->next_id > INT64_MAX)
        return NULL;
    json_t *pool = json_array();
    json_t *alerts = json_object();
    if (!pool || !alerts)
        goto fail;
    for (unsigned i = 0; i < s->n_pool; i++)
        if (json_array_append_new(pool, wsum_to(&s->pool[i])) < 0)
            goto fail;
    for (int i = 0; i < SCD_DECISION_N_SLOTS; i++) {
        const char *name = scd_decision_class_name(scd_decision_slot_class(i));
        if (json_object_set_new(alerts, name, slot_to(&s->slots[i])) < 0)
            goto fail;
    }
    json_t *prev = s->have_prev ? wsum_to(&s->prev) : json_null();
    json_t *episode = s->have_episode ? wsum_to(&s->episode) : json_null();
    json_t *root = json_pack(
        "{s:i, s:I, s:b, s:I, s:{s:b, s:I, s:o, s:o}, s:b, s:o, s:o, s:I, s:o, s:o}", "version",
        SCD_DECISION_STATE_JSON_VERSION, "windows_seen", (json_int_t)s->windows_seen, "have_seq",
        s->have_seq, "last_seq", (json_int_t)s->last_seq, "baseline", "ready", s->baseline_ready,
        "windows", (json_int_t)s->baseline_count, "f", sum_to(&s->base_f), "msr",
        sum_to(&s->base_msr), "clear_pending", s->clear_pending, "previous", prev, "pool", pool,
        "next_alert_id", (json_int_t)s->next_id, "alerts", alerts, "episode", episode);
    /* json_pack's "o" steals the references, also on failure */
    if (!root)
        return NULL;
    if (d->ec && comp_to(d, root) < 0) {
        json_decref(root);
        return NULL;
    }
    char *out = json_dumps(root, JSON_COMPACT | JSON_REAL_PRECISION(17));
    json_decref(root);
    return out;
fail:
    json_decref(pool);
    json_decref(alerts);
    return NULL;
}

/* ---- restore --------------------------------------------------------------------------------*/

static bool count_ok(json_int_t v, json_int_t max)
{
    return v >= 0 && v <= max;
}

static int sum_from(json_t *j, struct scd_decision_summary *ret)
{
    json_int_t n;
    double mean, m2;
    if (json_unpack(j, "{s:I, s:F, s:F !}", "n", &n, "mean", &mean, "m2", &m2) < 0)
        return -EINVAL;
    if (!count_ok(n, INT32_MAX) || !isfinite(mean) || !isfinite(m2) || m2 < 0.0)
        return -EINVAL;
    if ((n == 0 && (mean != 0.0 || m2 != 0.0)) || (n == 1 && m2 != 0.0))
        return -EINVAL;
    ret->n = (size_t)n;
    ret->mean = mean;
    ret->m2 = m2;
    return 0;
}

/* A valid window's summaries: the same segments for f and MSR, at least 2, f > 0. */
static int wsum_from(json_t *j, struct scd_decision_wsum *ret)
{
    json_int_t seq;
    json_t *f, *m;
    if (json_unpack(j, "{s:I, s:o, s:o !}", "seq", &seq, "f", &f, "msr", &m) < 0 || seq < 0)
        return -EINVAL;
    if (sum_from(f, &ret->f) < 0 || sum_from(m, &ret->msr) < 0)
        return -EINVAL;
    if (ret->f.n != ret->msr.n || ret->f.n < 2 || !(ret->f.mean > 0.0))
        return -EINVAL;
    ret->seq = (uint64_t)seq;
    return 0;
}

static int slot_from(json_t *j, struct scd_decision_slot *ret)
{
    int active;
    json_int_t id, raised, windows, agree, other;
    if (json_unpack(j, "{s:b, s:I, s:I, s:I, s:I, s:I !}", "active", &active, "id", &id,
                    "raised_seq", &raised, "windows", &windows, "agree_run", &agree, "other_run",
                    &other) < 0)
        return -EINVAL;
    if (id < 0 || raised < 0 || !count_ok(windows, UINT32_MAX) || !count_ok(agree, UINT32_MAX) ||
        !count_ok(other, UINT32_MAX))
        return -EINVAL;
    if (agree > 0 && other > 0)
        return -EINVAL;
    if (active && (id < 1 || windows < 1))
        return -EINVAL;
    ret->active = active;
    ret->id = (uint64_t)id;
    ret->raised_seq = (uint64_t)raised;
    ret->windows = (unsigned)windows;
    ret->agree_run = (unsigned)agree;
    ret->other_run = (unsigned)other;
    return 0;
}

static int baseline_from(json_t *j, struct scd_decision_st *s)
{
    int ready;
    json_int_t windows;
    json_t *f, *m;
    if (json_unpack(j, "{s:b, s:I, s:o, s:o !}", "ready", &ready, "windows", &windows, "f", &f,
                    "msr", &m) < 0)
        return -EINVAL;
    if (!count_ok(windows, SCD_DECISION_MAX_BASELINE))
        return -EINVAL;
    if (sum_from(f, &s->base_f) < 0 || sum_from(m, &s->base_msr) < 0)
        return -EINVAL;
    s->baseline_ready = ready;
    s->baseline_count = (unsigned)windows;
    if (s->base_f.n != s->base_msr.n || s->base_f.n < 2 * (size_t)windows)
        return -EINVAL;
    if ((windows == 0) != (s->base_f.n == 0) || (windows > 0 && !(s->base_f.mean > 0.0)))
        return -EINVAL;
    if (ready && windows < 1)
        return -EINVAL;
    return 0;
}

static int consistent(const struct scd_decision_st *s)
{
    if (!s->have_seq && (s->windows_seen != 0 || s->last_seq != 0 || s->have_prev ||
                         s->n_pool != 0 || s->baseline_count != 0))
        return -EINVAL;
    if (s->windows_seen < (uint64_t)s->baseline_count + s->n_pool)
        return -EINVAL;
    if (!s->baseline_ready && s->n_pool != 0)
        return -EINVAL;
    if (s->have_prev && s->prev.seq > s->last_seq)
        return -EINVAL;
    for (unsigned i = 0; i < s->n_pool; i++)
        if (s->pool[i].seq > s->last_seq || (i > 0 && s->pool[i].seq <= s->pool[i - 1].seq))
            return -EINVAL;
    /* the latest valid window is the prev reference, so it ends the pool when there is one */
    if (s->n_pool > 0 && (!s->have_prev || s->prev.seq != s->pool[s->n_pool - 1].seq))
        return -EINVAL;
    if (s->next_id < 1)
        return -EINVAL;
    for (int i = 0; i < SCD_DECISION_N_SLOTS; i++) {
        const struct scd_decision_slot *a = &s->slots[i];
        if (a->id >= s->next_id)
            return -EINVAL;
        if (a->active && a->raised_seq > s->last_seq)
            return -EINVAL;
        for (int k = 0; k < i; k++)
            if (a->id != 0 && s->slots[k].id == a->id)
                return -EINVAL;
    }
    return 0;
}

/* The compensation part: pool predictions into s, the model into ec (untouched on failure). */
static int comp_from(json_t *c, struct scd_decision_st *s, struct scd_envcomp *ec)
{
    int comp_pool;
    json_t *pp, *model;
    if (json_unpack(c, "{s:b, s:o, s:o !}", "comp_pool", &comp_pool, "pool_pred", &pp, "model",
                    &model) < 0)
        return -EINVAL;
    if (!json_is_array(pp) || json_array_size(pp) != s->n_pool)
        return -EINVAL;
    for (unsigned i = 0; i < s->n_pool; i++) {
        json_t *v = json_array_get(pp, i);
        if (!json_is_array(v) || json_array_size(v) != 4)
            return -EINVAL;
        for (unsigned k = 0; k < 4; k++) {
            json_t *x = json_array_get(v, k);
            if (!json_is_number(x) || !isfinite(json_number_value(x)))
                return -EINVAL;
            s->pool_pred[i][k] = json_number_value(x);
        }
    }
    s->comp_pool = comp_pool;
    if (!ec) { /* compensation off now: the saved model is dropped */
        if (s->comp_pool)
            scd_decision_comp_leave(s);
        return 0;
    }
    /* the model has seen the windows the engine has, no later one */
    json_t *ls = json_object_get(model, "last_seq");
    if (!json_is_integer(ls) || json_integer_value(ls) < 0 ||
        (uint64_t)json_integer_value(ls) > s->last_seq)
        return -EINVAL;
    char *m = json_dumps(model, JSON_COMPACT | JSON_REAL_PRECISION(17));
    if (!m)
        return -ENOMEM;
    int r = scd_envcomp_from_json(ec, m);
    free(m);
    if (r == 0 && s->comp_pool && !scd_envcomp_trained(ec))
        scd_decision_comp_leave(s); /* the model was dropped (another mode now): retraining */
    return r;
}

static int state_from(json_t *root, struct scd_decision_st *s, struct scd_envcomp *ec)
{
    int version, have_seq, clear_pending;
    json_int_t seen, last, next_id;
    json_t *base, *prev, *pool, *alerts, *episode = NULL, *comp = NULL;
    if (json_unpack(root, "{s:i, s:I, s:b, s:I, s:o, s:b, s:o, s:o, s:I, s:o, s?o, s?o !}",
                    "version", &version, "windows_seen", &seen, "have_seq", &have_seq, "last_seq",
                    &last, "baseline", &base, "clear_pending", &clear_pending, "previous", &prev,
                    "pool", &pool, "next_alert_id", &next_id, "alerts", &alerts, "episode",
                    &episode, "compensation", &comp) < 0)
        return -EINVAL;
    if (version != SCD_DECISION_STATE_JSON_VERSION || seen < 0 || last < 0 || next_id < 1)
        return -EINVAL;
    memset(s, 0, sizeof(*s));
    s->windows_seen = (uint64_t)seen;
    s->have_seq = have_seq;
    s->last_seq = (uint64_t)last;
    s->clear_pending = clear_pending;
    s->next_id = (uint64_t)next_id;
    if (baseline_from(base, s) < 0)
        return -EINVAL;
    if (!json_is_null(prev)) {
        if (wsum_from(prev, &s->prev) < 0)
            return -EINVAL;
        s->have_prev = true;
    }
    if (!json_is_array(pool) || json_array_size(pool) > SCD_DECISION_MAX_POOL)
        return -EINVAL;
    s->n_pool = (unsigned)json_array_size(pool);
    for (unsigned i = 0; i < s->n_pool; i++)
        if (wsum_from(json_array_get(pool, i), &s->pool[i]) < 0)
            return -EINVAL;
    if (episode && !json_is_null(episode)) {
        if (wsum_from(episode, &s->episode) < 0 || s->episode.seq > s->last_seq)
            return -EINVAL;
        s->have_episode = true;
    }
    if (!json_is_object(alerts) || json_object_size(alerts) != SCD_DECISION_N_SLOTS)
        return -EINVAL;
    for (int i = 0; i < SCD_DECISION_N_SLOTS; i++) {
        json_t *j = json_object_get(alerts, scd_decision_class_name(scd_decision_slot_class(i)));
        if (!j || slot_from(j, &s->slots[i]) < 0)
            return -EINVAL;
    }
    int r = consistent(s);
    if (r < 0)
        return r;
    if (comp)
        return comp_from(comp, s, ec); /* last: ec changes only when all else is valid */
    if (ec)
        scd_envcomp_reset(ec); /* a state without compensation: training starts again */
    return 0;
}

int scd_decision_state_from_json(struct scd_decision *d, const char *json)
{
    if (!d || !json)
        return -EINVAL;
    json_error_t err;
    json_t *root = json_loads(json, JSON_REJECT_DUPLICATES, &err);
    if (!root)
        return -EINVAL;
    struct scd_decision_st *s = malloc(sizeof(*s));
    if (!s) {
        json_decref(root);
        return -ENOMEM;
    }
    int r = state_from(root, s, d->ec);
    json_decref(root);
    if (r == 0) {
        scd_decision_state_adapt(s, &d->p);
        d->s = *s;
    }
    free(s);
    return r;
}
