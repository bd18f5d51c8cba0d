/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_envcomp_query: what the model says of itself (trained, mode, fits, node flags) and the
 * names of its modes, statuses and features (scd_envcomp.h). */
#include "daemon/lib/scd_envcomp.h"
#include "daemon/lib/scd_envcomp_state.h"

#include <math.h>
#include <stdio.h>

bool scd_envcomp_trained(const struct scd_envcomp *e)
{
    return e->trained;
}

enum scd_envcomp_mode scd_envcomp_model_mode(const struct scd_envcomp *e)
{
    return e->trained ? e->model_mode : SCD_ENVCOMP_OFF;
}

unsigned scd_envcomp_n_train(const struct scd_envcomp *e)
{
    return e->n_rows;
}

unsigned scd_envcomp_train_needed(const struct scd_envcomp *e)
{
    return e->p.train_windows;
}

const struct scd_envcomp_fit *scd_envcomp_get_fit(const struct scd_envcomp *e, int q)
{
    if (!e->trained || q < 0 || q >= SCD_ENVCOMP_NY)
        return NULL;
    return e->alt_used ? &e->alt[q] : &e->fit[q];
}

unsigned scd_envcomp_node_flags(const struct scd_envcomp *e, unsigned node)
{
    return node < e->p.n_nodes ? e->flags[node] : 0;
}

bool scd_envcomp_node_used(const struct scd_envcomp *e, unsigned node)
{
    unsigned m = e->alt_used ? e->alt_used : e->used;
    return e->trained && e->model_mode == SCD_ENVCOMP_COVARIATES && node < e->p.n_nodes &&
           (m & (1u << node));
}

void scd_envcomp_feature_name(const struct scd_envcomp *e, int feat, char *buf, size_t len)
{
    if (feat == SCD_ENVCOMP_FEATURE_JOINT) {
        snprintf(buf, len, "joint");
        return;
    }
    if (feat <= SCD_ENVCOMP_FEATURE_MEAN(0) && feat > SCD_ENVCOMP_FEATURE_MEAN(SCD_ENVCOMP_NSIG)) {
        unsigned sg = (unsigned)(SCD_ENVCOMP_FEATURE_MEAN(0) - feat);
        double h = round(e->p.mean_windows * e->p.dt_s / 360.0) / 10.0; /* 0.1 h */
        if (sg >= SCD_ENVCOMP_SIG_F2)
            snprintf(buf, len, "ln_f%u_mean%gh", sg - SCD_ENVCOMP_SIG_F2 + 2, h);
        else
            snprintf(buf, len, "s%u_mean%gh", sg + 1, h);
        return;
    }
    unsigned i = (unsigned)feat / e->p.n_tau, k = (unsigned)feat % e->p.n_tau;
    if (e->model_mode == SCD_ENVCOMP_OUTPUT_ONLY) {
        if (e->p.tau_s[k] > 0.0)
            snprintf(buf, len, "ln_f%u_tau%gh", i + 2, e->p.tau_s[k] / 3600.0);
        else
            snprintf(buf, len, "ln_f%u", i + 2);
        return;
    }
    snprintf(buf, len, "s%u_tau%gh", i + 1, e->p.tau_s[k] / 3600.0);
}

const char *scd_envcomp_mode_name(enum scd_envcomp_mode m)
{
    switch (m) {
    case SCD_ENVCOMP_OFF:
        return "off";
    case SCD_ENVCOMP_COVARIATES:
        return "covariates";
    case SCD_ENVCOMP_OUTPUT_ONLY:
        return "output-only";
    case SCD_ENVCOMP_AUTO:
        return "auto";
    }
    return "unknown";
}

const char *scd_envcomp_status_name(enum scd_envcomp_status s)
{
    switch (s) {
    case SCD_ENVCOMP_ST_OFF:
        return "off";
    case SCD_ENVCOMP_ST_TRAINING:
        return "training";
    case SCD_ENVCOMP_ST_COMPENSATED:
        return "compensated";
    case SCD_ENVCOMP_ST_OUTSIDE_RANGE:
        return "outside_training_range";
    case SCD_ENVCOMP_ST_NO_INPUT:
        return "no_input";
    }
    return "unknown";
}
