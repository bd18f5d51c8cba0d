/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_envcomp_learn: the daily means of the model's inputs and the learning after the first fit
 * (scd_envcomp.h, "Daily mean" and "Learning after the first fit"). */
#include "daemon/lib/scd_envcomp.h"
#include "daemon/lib/scd_envcomp_state.h"

#include <errno.h>
#include <math.h>
#include <string.h>

/* The window's raw inputs into the daily-mean ring, and the daily means (scd_envcomp.h) into
 * dm[NSIG]. */
void scd_envcomp_step_means(struct scd_envcomp *e, const struct scd_envcomp_input *in,
                            const double *lf, double *dm)
{
    const struct scd_envcomp_params *p = &e->p;
    for (unsigned s = 0; s < SCD_ENVCOMP_NSIG; s++)
        dm[s] = NAN;
    unsigned k = p->mean_windows;
    if (k == 0)
        return;
    struct scd_envcomp_ring *slot = &e->ring[in->seq % k];
    slot->have = true;
    slot->seq = in->seq;
    for (unsigned s = 0; s < SCD_ENVCOMP_NSIG; s++)
        slot->v[s] = NAN;
    for (unsigned i = 0; i < p->n_nodes; i++) {
        double t = in->temp_c ? in->temp_c[i] : NAN;
        if (isfinite(t) && t >= p->temp_min_c && t <= p->temp_max_c)
            slot->v[i] = t;
    }
    slot->v[SCD_ENVCOMP_SIG_F2] = lf[0];
    slot->v[SCD_ENVCOMP_SIG_F2 + 1] = lf[1];
    double sum[SCD_ENVCOMP_NSIG] = {0};
    unsigned n[SCD_ENVCOMP_NSIG] = {0};
    uint64_t first[SCD_ENVCOMP_NSIG];
    for (unsigned s = 0; s < SCD_ENVCOMP_NSIG; s++)
        first[s] = in->seq;
    for (unsigned j = 0; j < k; j++) {
        const struct scd_envcomp_ring *w = &e->ring[j];
        if (!w->have || w->seq > in->seq || in->seq - w->seq >= k)
            continue; /* empty, or older than the day */
        for (unsigned s = 0; s < SCD_ENVCOMP_NSIG; s++)
            if (isfinite(w->v[s])) {
                sum[s] += w->v[s];
                n[s]++;
                if (w->seq < first[s])
                    first[s] = w->seq;
            }
    }
    /* a mean of the whole span: readings in 3/4 of its windows, from its first eighth on (a
     * part of a day would carry part of the daily cycle) */
    for (unsigned s = 0; s < SCD_ENVCOMP_NSIG; s++)
        if (4 * n[s] >= 3 * k && 8 * (in->seq - first[s]) >= 7 * (k - 1))
            dm[s] = sum[s] / n[s];
}

/* Range of the rows' daily means of the model's inputs (fit->mmin, mmax). */
void scd_envcomp_mean_ranges(const struct scd_envcomp *e, enum scd_envcomp_mode mode,
                             const int *feat, unsigned nf, unsigned n, struct scd_envcomp_fit *fit)
{
    bool in[SCD_ENVCOMP_NSIG] = {false};
    if (mode == SCD_ENVCOMP_OUTPUT_ONLY)
        in[SCD_ENVCOMP_SIG_F2] = in[SCD_ENVCOMP_SIG_F2 + 1] = true;
    else
        for (unsigned j = 0; j < nf; j++)
            in[(unsigned)feat[j] / e->p.n_tau] = true;
    for (unsigned s = 0; s < SCD_ENVCOMP_NSIG; s++) {
        double lo = INFINITY, hi = -INFINITY;
        for (unsigned r = 0; in[s] && r < n; r++)
            if (isfinite(e->rows[r].dm[s])) {
                lo = fmin(lo, e->rows[r].dm[s]);
                hi = fmax(hi, e->rows[r].dm[s]);
            }
        fit->mmin[s] = lo <= hi ? lo : NAN;
        fit->mmax[s] = lo <= hi ? hi : NAN;
    }
}

int scd_envcomp_learn(struct scd_envcomp *e, bool healthy)
{
    if (!e)
        return -EINVAL;
    bool have = e->have_last;
    e->have_last = false;
    if (!have || !healthy || !e->trained || e->n_rows >= SCD_ENVCOMP_MAX_TRAIN || e->n_fit < 1)
        return 0;
    const struct scd_envcomp_row *w = &e->last;
    bool learning = w->seq - e->rows[0].seq < e->p.learn_windows;
    bool outside = e->last_status == SCD_ENVCOMP_ST_OUTSIDE_RANGE;
    if (!learning && !(outside && e->p.learn_outside))
        return 0;
    e->rows[e->n_rows++] = *w;
    if (w->seq - e->rows[e->n_fit - 1].seq < e->p.refit_windows)
        return 1;
    int feat[SCD_ENVCOMP_MAX_X];
    unsigned nf = scd_envcomp_feature_list(e, e->model_mode, e->used, feat);
    struct scd_envcomp_fit fit[SCD_ENVCOMP_NY];
    if (scd_envcomp_fit_rows(e, e->model_mode, feat, nf, e->n_rows, fit) < 0)
        return 1; /* the old model stays; the rows wait for the next refit */
    memcpy(e->fit, fit, sizeof(fit));
    e->n_fit = e->n_rows;
    e->alt_used = 0;
    return 2;
}

unsigned scd_envcomp_n_fit(const struct scd_envcomp *e)
{
    return e->trained ? e->n_fit : 0;
}
