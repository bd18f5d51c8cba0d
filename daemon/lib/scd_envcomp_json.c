/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_envcomp_json: the compensation state to and from JSON, and the health summary (jansson).
 *
 * State (version 2), every key required:
 *   {"version":2, "have_seq":bool, "last_seq":N,
 *    "nodes":[NODE x n_nodes], "rows":[ROW, ... oldest first], "n_fit":N (rows in the model),
 *    "ring":[[seq, x|null x NSIG], ...] (the daily-mean ring's windows, any order),
 *    "trained":bool, "mode":"covariates"|"output-only"|"off", "used":N (node bit mask),
 *    "model":null|MODEL}
 *   NODE  = {"filt":[x|null x n_tau] or null, "stuck_ref":x|null, "stuck_run":N, "flags":N}
 *   ROW   = {"seq":N, "x":[x|null x n_nodes*n_tau], "lf":[x|null x 2*n_tau], "y":[x, x],
 *            "dm":[x|null x NSIG], "trust":N}
 *   "lf_filt":[[x x n_tau]|null, same] (the ln f2, ln f3 filters)
 * Version 1 (before the daily means and the learning after the fit: no "n_fit", "ring", "dm")
 * is read as well: its rows have no daily means, all of them are the model's; its lf were
 * the unfiltered ln f2, ln f3, so an output-only model of version 1 is dropped (retrained).
 *   MODEL = {"f":FIT, "msr":FIT} as in the health summary (written for the record; the model is
 *           refitted from the rows on load, which gives the same numbers).
 * Reals with 17 significant digits; NaN is null.
 *
 * Health summary: {"mode_requested", "mode", "status":"training"|"trained", "training_windows",
 *   "training_needed", "nodes":[{"node":"s1", "flags":["stuck",...], "used":bool}],
 *   "f":FIT|null, "msr":FIT|null}
 *   "model_windows":N (rows in the model; training_windows - model_windows joined it since and
 *   wait for the next refit),
 *   FIT = {"ybar":x, "resid_sd":x, "r2":x, "df":N, "coef":[{"name":s, "b":x, "se":x,
 *          "train_min":x, "train_max":x}],   (b per degC, or per unit of ln f2 / ln f3)
 *          "daily_mean":[{"name":s, "train_min":x, "train_max":x}]}
 */
#include "daemon/lib/scd_envcomp.h"
#include "daemon/lib/scd_envcomp_state.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static json_t *num(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static json_t *num_array(const double *v, unsigned n)
{
    json_t *a = json_array();
    for (unsigned i = 0; a && i < n; i++)
        if (json_array_append_new(a, num(v[i])) < 0) {
            json_decref(a);
            return NULL;
        }
    return a;
}

static json_t *fit_to(const struct scd_envcomp *e, const struct scd_envcomp_fit *f)
{
    json_t *coef = json_array();
    for (unsigned j = 0; coef && j < f->p; j++) {
        char name[32];
        scd_envcomp_feature_name(e, f->feat[j], name, sizeof(name));
        json_array_append_new(coef, json_pack("{s:s, s:o, s:o, s:o, s:o}", "name", name, "b",
                                              num(f->b[j]), "se", num(f->b_se[j]), "train_min",
                                              num(f->xmin[j]), "train_max", num(f->xmax[j])));
    }
    json_t *means = json_array();
    for (unsigned sg = 0; means && sg < SCD_ENVCOMP_NSIG; sg++) {
        if (!isfinite(f->mmin[sg]))
            continue;
        char name[32];
        scd_envcomp_feature_name(e, SCD_ENVCOMP_FEATURE_MEAN(sg), name, sizeof(name));
        json_array_append_new(means, json_pack("{s:s, s:o, s:o}", "name", name, "train_min",
                                               num(f->mmin[sg]), "train_max", num(f->mmax[sg])));
    }
    return json_pack("{s:o, s:o, s:o, s:I, s:o, s:o}", "ybar", num(f->ybar), "resid_sd",
                     num(f->sigma), "r2", num(f->r2), "df", (json_int_t)f->df, "coef", coef,
                     "daily_mean", means);
}

static json_t *model_to(const struct scd_envcomp *e)
{
    if (!e->trained)
        return json_null();
    return json_pack("{s:o, s:o}", "f", fit_to(e, &e->fit[0]), "msr", fit_to(e, &e->fit[1]));
}

char *scd_envcomp_to_json(const struct scd_envcomp *e)
{
    if (e->last_seq > INT64_MAX)
        return NULL;
    json_t *nodes = json_array(), *rows = json_array();
    if (!nodes || !rows)
        goto fail;
    for (unsigned i = 0; i < e->p.n_nodes; i++) {
        json_t *filt = e->have_filt[i] ? num_array(e->filt[i], e->p.n_tau) : json_null();
        json_t *n = json_pack("{s:o, s:o, s:I, s:I}", "filt", filt, "stuck_ref",
                              e->have_ref[i] ? num(e->stuck_ref[i]) : json_null(), "stuck_run",
                              (json_int_t)e->stuck_run[i], "flags", (json_int_t)e->flags[i]);
        if (json_array_append_new(nodes, n) < 0)
            goto fail;
    }
    unsigned nx = e->p.n_nodes * e->p.n_tau;
    for (unsigned r = 0; r < e->n_rows; r++) {
        const struct scd_envcomp_row *w = &e->rows[r];
        if (w->seq > INT64_MAX)
            goto fail;
        json_t *o = json_pack("{s:I, s:o, s:o, s:o, s:o, s:I}", "seq", (json_int_t)w->seq, "x",
                              num_array(w->x, nx), "lf", num_array(w->lf, 2 * e->p.n_tau), "y",
                              num_array(w->y, SCD_ENVCOMP_NY), "dm",
                              num_array(w->dm, SCD_ENVCOMP_NSIG), "trust", (json_int_t)w->trust);
        if (json_array_append_new(rows, o) < 0)
            goto fail;
    }
    json_t *ring = json_array();
    for (unsigned j = 0; ring && j < e->p.mean_windows; j++) {
        const struct scd_envcomp_ring *w = &e->ring[j];
        if (!w->have || w->seq > INT64_MAX)
            continue;
        json_t *o = num_array(w->v, SCD_ENVCOMP_NSIG);
        if (!o || json_array_insert_new(o, 0, json_integer((json_int_t)w->seq)) < 0 ||
            json_array_append_new(ring, o) < 0) {
            json_decref(ring);
            goto fail;
        }
    }
    if (!ring)
        goto fail;
    json_t *lff =
        json_pack("[o, o]", e->have_lfilt[0] ? num_array(e->lfilt[0], e->p.n_tau) : json_null(),
                  e->have_lfilt[1] ? num_array(e->lfilt[1], e->p.n_tau) : json_null());
    json_t *root = json_pack(
        "{s:i, s:o, s:b, s:I, s:o, s:o, s:I, s:o, s:b, s:s, s:I, s:o}", "version", 2, "lf_filt",
        lff, "have_seq", e->have_seq, "last_seq", (json_int_t)e->last_seq, "nodes", nodes, "rows",
        rows, "n_fit", (json_int_t)(e->trained ? e->n_fit : 0), "ring", ring, "trained", e->trained,
        "mode", scd_envcomp_mode_name(e->trained ? e->model_mode : SCD_ENVCOMP_OFF), "used",
        (json_int_t)e->used, "model", model_to(e));
    if (!root)
        return NULL;
    char *out = json_dumps(root, JSON_COMPACT | JSON_REAL_PRECISION(17));
    json_decref(root);
    return out;
fail:
    json_decref(nodes);
    json_decref(rows);
    return NULL;
}

/* v: real, integer or null (NaN); 0 or -EINVAL. */
static int get_num(json_t *v, bool allow_null, double *ret)
{
    if (json_is_null(v) && allow_null) {
        *ret = NAN;
        return 0;
    }
    if (!json_is_number(v))
        return -EINVAL;
    *ret = json_number_value(v);
    return isfinite(*ret) ? 0 : -EINVAL;
}

static int get_nums(json_t *a, unsigned n, bool allow_null, double *ret)
{
    if (!json_is_array(a) || json_array_size(a) != n)
        return -EINVAL;
    for (unsigned i = 0; i < n; i++)
        if (get_num(json_array_get(a, i), allow_null, &ret[i]) < 0)
            return -EINVAL;
    return 0;
}

static int get_uint(json_t *v, uint64_t max, uint64_t *ret)
{
    if (!json_is_integer(v) || json_integer_value(v) < 0 || (uint64_t)json_integer_value(v) > max)
        return -EINVAL;
    *ret = (uint64_t)json_integer_value(v);
    return 0;
}

int scd_envcomp_from_json(struct scd_envcomp *e, const char *json)
{
    if (!e || !json)
        return -EINVAL;
    json_t *root = json_loads(json, JSON_REJECT_DUPLICATES, NULL);
    if (!root)
        return -EINVAL;
    /* parse into a copy, the rows into the scratch area: e is untouched until all is valid */
    struct scd_envcomp t = *e;
    t.rows = e->rows_tmp;
    t.rows_tmp = e->rows;
    int rc = -EINVAL;
    uint64_t u;
    json_t *nodes = json_object_get(root, "nodes"), *rows = json_object_get(root, "rows");
    json_int_t version = json_integer_value(json_object_get(root, "version"));
    bool v1 = version == 1;
    json_t *ring = json_object_get(root, "ring");
    if (!json_is_object(root) || (version != 1 && version != 2) ||
        json_object_size(root) != (v1 ? 9u : 12u) || (!v1 && !json_is_array(ring)) ||
        !json_is_integer(json_object_get(root, "version")) ||
        !json_is_boolean(json_object_get(root, "have_seq")) ||
        !json_is_boolean(json_object_get(root, "trained")) || !json_is_array(nodes) ||
        json_array_size(nodes) != e->p.n_nodes || !json_is_array(rows) ||
        json_array_size(rows) > SCD_ENVCOMP_MAX_TRAIN || !json_object_get(root, "model"))
        goto out;
    t.have_seq = json_is_true(json_object_get(root, "have_seq"));
    if (get_uint(json_object_get(root, "last_seq"), INT64_MAX, &u) < 0)
        goto out;
    t.last_seq = u;
    for (unsigned i = 0; i < e->p.n_nodes; i++) {
        json_t *n = json_array_get(nodes, i), *f = json_object_get(n, "filt");
        if (!json_is_object(n) || json_object_size(n) != 4)
            goto out;
        t.have_filt[i] = !json_is_null(f);
        if (t.have_filt[i] && get_nums(f, e->p.n_tau, false, t.filt[i]) < 0)
            goto out;
        double sr;
        if (get_num(json_object_get(n, "stuck_ref"), true, &sr) < 0)
            goto out;
        t.have_ref[i] = isfinite(sr);
        t.stuck_ref[i] = t.have_ref[i] ? sr : 0.0;
        if (get_uint(json_object_get(n, "stuck_run"), UINT32_MAX, &u) < 0)
            goto out;
        t.stuck_run[i] = (unsigned)u;
        if (get_uint(json_object_get(n, "flags"), 7, &u) < 0)
            goto out;
        t.flags[i] = (unsigned)u;
    }
    const char *mode = json_string_value(json_object_get(root, "mode"));
    if (!mode)
        goto out;
    if (strcmp(mode, "covariates") == 0)
        t.model_mode = SCD_ENVCOMP_COVARIATES;
    else if (strcmp(mode, "output-only") == 0)
        t.model_mode = SCD_ENVCOMP_OUTPUT_ONLY;
    else if (strcmp(mode, "off") == 0)
        t.model_mode = SCD_ENVCOMP_OFF;
    else
        goto out;
    t.trained = json_is_true(json_object_get(root, "trained"));
    if (get_uint(json_object_get(root, "used"), (1u << e->p.n_nodes) - 1, &u) < 0)
        goto out;
    t.used = (unsigned)u;
    if (t.trained != (t.model_mode != SCD_ENVCOMP_OFF) ||
        (t.model_mode == SCD_ENVCOMP_COVARIATES) != (t.used != 0))
        goto out;
    /* rows: checked first, copied after */
    unsigned nx = e->p.n_nodes * e->p.n_tau;
    size_t nr = json_array_size(rows);
    uint64_t prev = 0;
    for (size_t r = 0; r < nr; r++) {
        json_t *o = json_array_get(rows, r);
        struct scd_envcomp_row w = {0};
        if (!json_is_object(o) || json_object_size(o) != (v1 ? 5u : 6u) ||
            get_uint(json_object_get(o, "seq"), INT64_MAX, &u) < 0 || (r > 0 && u <= prev) ||
            get_nums(json_object_get(o, "x"), nx, true, w.x) < 0 ||
            get_nums(json_object_get(o, "lf"), v1 ? 2 : 2 * e->p.n_tau, true, w.lf) < 0 ||
            get_nums(json_object_get(o, "y"), SCD_ENVCOMP_NY, false, w.y) < 0 ||
            (!v1 && get_nums(json_object_get(o, "dm"), SCD_ENVCOMP_NSIG, true, w.dm) < 0))
            goto out;
        prev = u;
        if (get_uint(json_object_get(o, "trust"), (1u << e->p.n_nodes) - 1, &u) < 0)
            goto out;
    }
    if (t.have_seq && nr > 0 && prev > t.last_seq)
        goto out;
    for (size_t r = 0; r < nr; r++) {
        json_t *o = json_array_get(rows, r);
        struct scd_envcomp_row *w = &t.rows[r];
        memset(w, 0, sizeof(*w));
        w->seq = (uint64_t)json_integer_value(json_object_get(o, "seq"));
        (void)get_nums(json_object_get(o, "x"), nx, true, w->x);
        for (unsigned j = nx; j < SCD_ENVCOMP_MAX_X; j++)
            w->x[j] = NAN;
        for (unsigned j = 0; j < SCD_ENVCOMP_MAX_LF; j++)
            w->lf[j] = NAN;
        if (!v1)
            (void)get_nums(json_object_get(o, "lf"), 2 * e->p.n_tau, true, w->lf);
        (void)get_nums(json_object_get(o, "y"), SCD_ENVCOMP_NY, false, w->y);
        for (unsigned sg = 0; sg < SCD_ENVCOMP_NSIG; sg++)
            w->dm[sg] = NAN;
        if (!v1)
            (void)get_nums(json_object_get(o, "dm"), SCD_ENVCOMP_NSIG, true, w->dm);
        w->trust = (unsigned)json_integer_value(json_object_get(o, "trust"));
    }
    t.n_rows = (unsigned)nr;
    t.n_fit = (unsigned)nr;
    if (!v1) {
        if (get_uint(json_object_get(root, "n_fit"), nr, &u) < 0 || (t.trained && u < 2) ||
            (!t.trained && u != 0))
            goto out;
        t.n_fit = (unsigned)u;
    }
    memset(t.have_lfilt, 0, sizeof(t.have_lfilt));
    for (unsigned q = 0; !v1 && q < 2; q++) {
        json_t *lf = json_array_get(json_object_get(root, "lf_filt"), q);
        if (!lf || (!json_is_null(lf) && get_nums(lf, e->p.n_tau, false, t.lfilt[q]) < 0))
            goto out;
        t.have_lfilt[q] = !json_is_null(lf);
    }
    memset(t.ring, 0, sizeof(t.ring));
    for (size_t j = 0; !v1 && j < json_array_size(ring); j++) {
        json_t *o = json_array_get(ring, j);
        double v[SCD_ENVCOMP_NSIG];
        if (e->p.mean_windows == 0)
            break; /* no daily means now: the saved ones are dropped */
        if (!json_is_array(o) || json_array_size(o) != SCD_ENVCOMP_NSIG + 1 ||
            get_uint(json_array_get(o, 0), t.last_seq, &u) < 0)
            goto out;
        for (unsigned k = 0; k < SCD_ENVCOMP_NSIG; k++)
            if (get_num(json_array_get(o, k + 1), true, &v[k]) < 0)
                goto out;
        struct scd_envcomp_ring *w = &t.ring[u % e->p.mean_windows];
        if (w->have && w->seq > u)
            continue; /* a daily mean of another length before: the newer reading stays */
        w->have = true;
        w->seq = u;
        memcpy(w->v, v, sizeof(w->v));
    }
    t.alt_used = 0;
    if (t.trained && ((e->p.mode != SCD_ENVCOMP_AUTO && e->p.mode != t.model_mode) ||
                      (v1 && t.model_mode == SCD_ENVCOMP_OUTPUT_ONLY))) {
        /* a model of another mode than the one now asked for (the config changed between
         * runs): dropped, training starts again; the filters and node checks are kept */
        t.trained = false;
        t.model_mode = SCD_ENVCOMP_OFF;
        t.used = 0;
        t.n_rows = 0;
        t.n_fit = 0;
        memset(t.fit, 0, sizeof(t.fit));
    }
    if (t.trained) {
        int feat[SCD_ENVCOMP_MAX_X];
        unsigned nf = scd_envcomp_feature_list(&t, t.model_mode, t.used, feat);
        struct scd_envcomp_fit fit[SCD_ENVCOMP_NY];
        if (scd_envcomp_fit_rows(&t, t.model_mode, feat, nf, t.n_fit, fit) < 0)
            goto out; /* the rows do not make a model: not a state we wrote */
        memcpy(t.fit, fit, sizeof(fit));
    }
    t.have_last = false;
    *e = t;
    rc = 0;
out:
    json_decref(root);
    return rc;
}

char *scd_envcomp_health_json(const struct scd_envcomp *e)
{
    static const char *const flag_names[] = {"missing", "absurd", "stuck"};
    json_t *nodes = json_array();
    for (unsigned i = 0; nodes && i < e->p.n_nodes; i++) {
        json_t *fl = json_array();
        for (unsigned b = 0; fl && b < 3; b++)
            if (e->flags[i] & (1u << b))
                json_array_append_new(fl, json_string(flag_names[b]));
        char name[16];
        snprintf(name, sizeof(name), "s%u", i + 1);
        json_array_append_new(nodes, json_pack("{s:s, s:o, s:b}", "node", name, "flags", fl, "used",
                                               scd_envcomp_node_used(e, i)));
    }
    json_t *root = json_pack(
        "{s:s, s:s, s:s, s:I, s:I, s:I, s:o, s:o, s:o}", "mode_requested",
        scd_envcomp_mode_name(e->p.mode), "mode", scd_envcomp_mode_name(scd_envcomp_model_mode(e)),
        "status", e->trained ? "trained" : "training", "training_windows", (json_int_t)e->n_rows,
        "model_windows", (json_int_t)scd_envcomp_n_fit(e), "training_needed",
        (json_int_t)e->p.train_windows, "nodes", nodes, "f",
        e->trained ? fit_to(e, e->alt_used ? &e->alt[0] : &e->fit[0]) : json_null(), "msr",
        e->trained ? fit_to(e, e->alt_used ? &e->alt[1] : &e->fit[1]) : json_null());
    if (!root)
        return NULL;
    char *out = json_dumps(root, JSON_COMPACT | JSON_REAL_PRECISION(17));
    json_decref(root);
    return out;
}
