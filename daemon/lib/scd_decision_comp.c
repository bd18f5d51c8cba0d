/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_decision_comp: the decision engine's use of the compensation model (scd_envcomp): the
 * step of the model with each window and the compensated changes of the pooled current sample
 * (the rules: scd_decision.h, "Compensation"). */
#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_decision_state.h"
#include "daemon/lib/scd_decision_stats.h"
#include "daemon/lib/scd_envcomp.h"

#include <float.h>
#include <math.h>
#include <string.h>

/* Compensated change (see "Compensation" in the header): cur against the model's reference ref
 * (the training mean), n_cw windows pooled, residual scatter sigma and prediction SE pse (ln
 * units), df residual degrees of freedom. */
static void change_comp(const struct scd_decision_params *p, double min_rel, double ref,
                        const struct scd_decision_summary *cur, unsigned n_cw, double sigma,
                        double pse, unsigned df, struct scd_decision_change *ret)
{
    memset(ret, 0, sizeof(*ret));
    if (cur->n < 2 || ref == 0.0 || cur->mean == 0.0 || (cur->mean > 0.0) != (ref > 0.0) ||
        n_cw == 0)
        return;
    ret->valid = true;
    ret->ref_mean = ref;
    ret->delta = cur->mean - ref;
    ret->rel = ret->delta / fabs(ref);
    double l = log(fabs(cur->mean) / fabs(ref));
    double own = scd_decision_summary_var(cur) / ((double)cur->n * cur->mean * cur->mean);
    double var = fmax(sigma * sigma / n_cw, own) + pse * pse;
    double se = sqrt(var);
    double z = se > 0.0 ? l / se : (l == 0.0 ? 0.0 : (l < 0.0 ? -DBL_MAX : DBL_MAX));
    if (p->test == SCD_DECISION_TEST_KSIGMA) {
        ret->stat = fabs(z);
        ret->df = 0.0;
        ret->p = erfc(fabs(z) / sqrt(2.0));
        ret->passes_test = fabs(z) > p->k;
    } else {
        ret->stat = z;
        ret->df = df > 0 ? (double)df : 1.0;
        ret->p = scd_decision_t_two_sided_p(z, ret->df);
        ret->passes_test = ret->p < p->alpha;
    }
    ret->big_enough = fabs(ret->rel) >= min_rel;
    if (ret->passes_test && ret->big_enough)
        ret->direction = ret->delta < 0.0 ? -1 : 1;
}

static void summary_scaled(const struct scd_decision_summary *a, double c,
                           struct scd_decision_summary *ret)
{
    ret->n = a->n;
    ret->mean = a->mean * c;
    ret->m2 = a->m2 * c * c;
}

/* Step the compensation model with this window; fills r->comp. true when the model has been
 * trained before this window (the window is then judged against it). */
bool scd_decision_comp_step(struct scd_decision *d, const struct scd_decision_window *win,
                            const struct scd_decision_wsum *cur, struct scd_envcomp_output *eo,
                            struct scd_decision_result *r)
{
    bool was = scd_envcomp_trained(d->ec);
    bool valid = win->n_valid >= d->p.min_valid_segments;
    struct scd_envcomp_input ei = {
        .seq = win->seq,
        .temp_c = win->n_temp == d->p.comp.n_nodes ? win->temp_c : NULL,
        .f2_hz = win->f2_hz,
        .f3_hz = win->f3_hz,
        .train = valid,
        .y = {log(cur->f.mean), log(fabs(cur->msr.mean))},
    };
    if (scd_envcomp_execute(d->ec, &ei, eo) < 0) {
        memset(eo, 0, sizeof(*eo));
        eo->status = SCD_ENVCOMP_ST_NO_INPUT; /* a restored model ahead of the windows */
    }
    r->comp.status = was || !scd_envcomp_trained(d->ec) ? eo->status : SCD_ENVCOMP_ST_TRAINING;
    r->comp.mode = scd_envcomp_model_mode(d->ec);
    r->comp.training_windows = scd_envcomp_n_train(d->ec);
    r->comp.training_needed = scd_envcomp_train_needed(d->ec);
    const struct scd_envcomp_fit *ff = scd_envcomp_get_fit(d->ec, 0);
    const struct scd_envcomp_fit *fm = scd_envcomp_get_fit(d->ec, 1);
    r->comp.f_resid_sd = ff ? ff->sigma : 0.0;
    r->comp.msr_resid_sd = fm ? fm->sigma : 0.0;
    r->comp.model_windows = scd_envcomp_n_fit(d->ec);
    if (eo->status == SCD_ENVCOMP_ST_OUTSIDE_RANGE && eo->outside_feature != -1)
        scd_envcomp_feature_name(d->ec, eo->outside_feature, r->comp.outside,
                                 sizeof(r->comp.outside));
    return was;
}

/* After the verdict: the window joins the model's training when it shows no sign of scour
 * (scd_decision.h, "Compensation"). */
void scd_decision_comp_learn(struct scd_decision *d, const struct scd_decision_window *win,
                             struct scd_decision_result *r)
{
    const struct scd_decision_slot *sl = &d->s.slots[scd_decision_slot_of(SCD_DECISION_SCOUR)];
    bool healthy = win->n_valid >= d->p.min_valid_segments && !sl->active && sl->agree_run == 0 &&
                   r->cls_baseline != SCD_DECISION_SCOUR && !r->masking;
    int lr = scd_envcomp_learn(d->ec, healthy);
    r->comp.learned = lr >= 1;
    r->comp.refitted = lr == 2;
    if (lr == 2)
        r->comp.model_windows = scd_envcomp_n_fit(d->ec);
}

/* The pooled current sample, compensated, and its changes against the model. */
void scd_decision_comp_changes(struct scd_decision *d, struct scd_decision_summary *pf,
                               struct scd_decision_summary *pm, struct scd_decision_result *r)
{
    const struct scd_decision_params *p = &d->p;
    struct scd_decision_st *s = &d->s;
    const struct scd_envcomp_fit *ff = scd_envcomp_get_fit(d->ec, 0);
    const struct scd_envcomp_fit *fm = scd_envcomp_get_fit(d->ec, 1);
    struct scd_decision_summary rf = {0}, rm = {0};
    double vf = 0.0, vm = 0.0;
    for (unsigned i = 0; i < s->n_pool; i++) {
        struct scd_decision_summary a;
        summary_scaled(&s->pool[i].f, exp(-s->pool_pred[i][0]), &a);
        scd_decision_summary_pool(pf, &a);
        summary_scaled(&s->pool[i].msr, exp(-s->pool_pred[i][1]), &a);
        scd_decision_summary_pool(pm, &a);
        scd_decision_summary_pool(&rf, &s->pool[i].f);
        scd_decision_summary_pool(&rm, &s->pool[i].msr);
        vf += s->pool_pred[i][2] * s->pool_pred[i][2] / s->n_pool;
        vm += s->pool_pred[i][3] * s->pool_pred[i][3] / s->n_pool;
    }
    double ref_f = exp(ff->ybar);
    double ref_m = (pm->mean < 0.0 ? -1.0 : 1.0) * exp(fm->ybar);
    change_comp(p, p->min_rel_f, ref_f, pf, s->n_pool, ff->sigma, sqrt(vf), ff->df,
                &r->f_vs_baseline);
    change_comp(p, p->min_rel_msr, ref_m, pm, s->n_pool, fm->sigma, sqrt(vm), fm->df,
                &r->msr_vs_baseline);
    r->comp.f_raw_rel = (rf.mean - ref_f) / fabs(ref_f);
    r->comp.msr_raw_rel = (rm.mean - ref_m) / fabs(ref_m);
    r->comp.f_temp_rel = (rf.mean - pf->mean) / fabs(ref_f);
    r->comp.msr_temp_rel = (rm.mean - pm->mean) / fabs(ref_m);
}
