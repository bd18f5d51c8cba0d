/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_decision_state: the engine's internal state, shared by scd_decision.c (logic) and
 * scd_decision_json.c (persistence). Not for other modules: use scd_decision.h. */
#ifndef SCD_DECISION_STATE_H
#define SCD_DECISION_STATE_H

#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_decision_stats.h"

#include <stdbool.h>
#include <stdint.h>

/* Alertable classes in slot order: scour, warming, refilling, cooling, indeterminate. */
#define SCD_DECISION_N_SLOTS 5

/* One valid window summarised. */
struct scd_decision_wsum {
    uint64_t seq;
    struct scd_decision_summary f;   /* Hz */
    struct scd_decision_summary msr; /* dimensionless */
};

struct scd_decision_slot {
    bool active;
    uint64_t id;         /* id of the current/last alert of this class, 0 = never */
    uint64_t raised_seq; /* seq of the raise (when active) */
    unsigned windows;    /* verdict windows of this class since the raise */
    unsigned agree_run;  /* consecutive verdict windows of this class */
    unsigned other_run;  /* consecutive verdict windows of another class */
};

/* Everything that scd_decision_state_to_json saves. */
struct scd_decision_st {
    uint64_t windows_seen; /* steps accepted, valid and invalid */
    bool have_seq;
    uint64_t last_seq;
    bool baseline_ready;
    unsigned baseline_count; /* windows pooled into the baseline */
    struct scd_decision_summary base_f, base_msr;
    bool clear_pending; /* rebaseline requested: clear active alerts at the next valid window */
    bool have_prev;
    struct scd_decision_wsum prev;
    unsigned n_pool; /* pool[0] oldest */
    struct scd_decision_wsum pool[SCD_DECISION_MAX_POOL];
    uint64_t next_id; /* >= 1 */
    /* While a scour alert is active: the pooled current sample of the latest window classed
     * scour, the "scoured state" that later windows are also compared with (see the header). */
    bool have_episode;
    struct scd_decision_wsum episode;
    struct scd_decision_slot slots[SCD_DECISION_N_SLOTS];
    /* Compensation: the pool holds compensated windows (the model has taken over), and each
     * pooled window's prediction (ln units): pred[i][0..1] f, MSR; pred[i][2..3] their SEs. */
    bool comp_pool;
    double pool_pred[SCD_DECISION_MAX_POOL][4];
};

struct scd_decision {
    struct scd_decision_params p;
    struct scd_decision_st s;
    struct scd_envcomp *ec; /* NULL when comp.mode is off */
};

/* Slot index of an alertable class, or -1. */
int scd_decision_slot_of(enum scd_decision_class cls);
enum scd_decision_class scd_decision_slot_class(int slot);

/* Compensation (scd_decision_comp.c). Steps d->ec with the window (summaries cur) and fills
 * r->comp; true when the model was trained before this window (the window is judged against
 * it). */
bool scd_decision_comp_step(struct scd_decision *d, const struct scd_decision_window *win,
                            const struct scd_decision_wsum *cur, struct scd_envcomp_output *eo,
                            struct scd_decision_result *r);
/* The pooled current sample compensated into pf, pm (zeroed by the caller) and its changes
 * against the model into r (f_vs_baseline, msr_vs_baseline, comp.*_rel). */
void scd_decision_comp_changes(struct scd_decision *d, struct scd_decision_summary *pf,
                               struct scd_decision_summary *pm, struct scd_decision_result *r);

/* After the window's verdict and alerts: offers it to the model's learning (r->comp.learned,
 * refitted). */
void scd_decision_comp_learn(struct scd_decision *d, const struct scd_decision_window *win,
                             struct scd_decision_result *r);

/* The compensated pool's model is gone (compensation off, or retraining): the pool and the
 * scour episode reference, made against it, are dropped; verdicts are raw again. */
void scd_decision_comp_leave(struct scd_decision_st *s);

/* scd_decision_depth.c: the window's depth estimate (r->depth_*) from its class and changes;
 * whether the calibration curve has an f column. */
void scd_decision_estimate_depth(const struct scd_decision_params *p,
                                 struct scd_decision_result *r);
bool scd_decision_f_curve_present(const struct scd_decision_params *p);

/* Adapt a state to params (trim the pool to P, complete a long-enough baseline). */
void scd_decision_state_adapt(struct scd_decision_st *s, const struct scd_decision_params *p);

#endif
