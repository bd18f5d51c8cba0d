/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_dyn: the bridge's response in time: model (sim_model.h) + integrator (direct
 * Wilson-theta, sim_wilson.h, or modal superposition, sim_modal.h) + loads (ambient, sim_load.h;
 * truck over a road profile, sim_truck.h, sim_road.h), producing the accelerations at S1, S2, S3.
 *
 * Time: output samples at fs (100 Hz); each output step is `substeps` integration steps of
 * dt = 1 / (fs substeps). The ambient load is sampled at fs (one N(0, sigma^2) value per DOF per
 * output sample, sim_load.h) and interpolated linearly inside an output step, so the load does
 * not depend on `substeps` and finer integration only removes integration error.
 *
 * Vehicle-bridge interaction (per integration step while an axle is on the deck): the axle
 * forces of the previous iteration load the deck through the Hermitian shape functions
 * (sim_model_deck_shape), a trial bridge step gives the deck displacement under each axle, the
 * truck's trial step over road + deck heights gives new axle forces; repeat until the forces
 * agree within vbi_tol_n, then commit both. Off the deck the truck runs on the road alone; once
 * its rear axle has left, the bridge vibrates freely (plus ambient load if that is on).
 *
 * State changes (scour, temperature) re-assemble K with the same DOF numbering (sim_model.h) and
 * refactorise (direct) or re-solve the modes and project the modal state (modal): the response
 * continues from the current u, v.
 */
#ifndef SIM_DYN_H
#define SIM_DYN_H

#include <stdint.h>

#include "sim/sim_model.h"
#include "sim/sim_modal.h"
#include "sim/sim_road.h"
#include "sim/sim_truck.h"

enum sim_method {
    SIM_METHOD_WILSON = 0, /* direct Wilson-theta on the full banded model */
    SIM_METHOD_MODAL,      /* modal superposition on nmodes modes */
};

#define SIM_LOAD_AMBIENT 0x1u
#define SIM_LOAD_TRUCK   0x2u

struct sim_dyn_params {
    enum sim_method method;             /* SIM_METHOD_WILSON */
    double fs;                          /* output rate, Hz (100) */
    int substeps;                       /* integration steps per output sample (1) */
    double theta;                       /* Wilson theta (1.4) */
    int nmodes;                         /* modal: modes kept (32, at most SIM_EIGEN_MAX_MODES) */
    enum sim_modal_scheme modal_scheme; /* SIM_MODAL_EXACT */
    double sigma_n;                     /* ambient force std, N (100/3) */
    uint64_t seed;                      /* run seed: ambient streams and road profile (1) */
    struct sim_truck_params truck;      /* Table 2 */
    struct sim_road_params road;        /* ISO 8608 class A */
    double vbi_tol_n;                   /* axle-force agreement, N (1e-3) */
    int vbi_max_iter; /* iterations per step before the step counts as unconverged (50) */
    /* Modal only. 0 (default): the ambient forces of the per-DOF streams, projected (Phi_L' F,
     * one dgemm per block): the same realisation as the direct method. 1: the modal forces
     * drawn directly with the same covariance sigma^2 Phi_L' Phi_L (m streams instead of nl,
     * no projection): statistically identical, not the same realisation, much cheaper. */
    int modal_equivalent;
};

void sim_dyn_params_default(struct sim_dyn_params *ret);

struct sim_dyn;

/* The engine for `model` (not owned; it must outlive the engine; sim_dyn_set_state changes its
 * state). Starts at rest in the model's current state with no load. Returns 0, -EINVAL, -ENOMEM,
 * or the factorisation / eigen solver's error. */
int sim_dyn_new(struct sim_model *model, const struct sim_dyn_params *p, struct sim_dyn **ret);
struct sim_dyn *sim_dyn_free(struct sim_dyn *d); /* accepts NULL; returns NULL */

/* Changes scour / temperatures now; the response continues. Returns 0 or the error of
 * sim_model_set_state (-EINVAL for a bad state: nothing changed) or of the refactorisation. */
int sim_dyn_set_state(struct sim_dyn *d, const struct sim_state *s);

/* The same for a small change (the steps of a weather, a fraction of a degree): the modal
 * method's modes re-solved to SIM_DYN_SMALL_TOL (sim_eigen_set_tol) instead of 1e-13. */
#define SIM_DYN_SMALL_TOL 1e-9
int sim_dyn_set_state_small(struct sim_dyn *d, const struct sim_state *s);

/* Sets the loads (SIM_LOAD_* flags). Turning SIM_LOAD_TRUCK on (or passing it again) starts a
 * new crossing now: truck at rest, front axle `approach` m before the bridge. */
int sim_dyn_set_load(struct sim_dyn *d, unsigned loads);

/* Restarts the ambient streams and the road profile for run seed `seed`. */
int sim_dyn_reseed(struct sim_dyn *d, uint64_t seed);

/* Advances nsamples output samples; ret[3 k + s] = acceleration (m/s^2) at sensor s (S1, S2, S3,
 * signs of sim_model.h) at the end of sample k. Returns 0, -EINVAL. Does not allocate. */
int sim_dyn_advance(struct sim_dyn *d, long nsamples, double *ret);

double sim_dyn_time(const struct sim_dyn *d); /* s since start */
double sim_dyn_fs(const struct sim_dyn *d);   /* output rate, Hz (the parameter fs) */
/* Displacement (m or rad) of banded DOF i now. */
double sim_dyn_disp(const struct sim_dyn *d, int i);
/* Truck: 0 no crossing, 1 approaching, 2 an axle on the deck, 3 gone (free vibration). */
int sim_dyn_truck_phase(const struct sim_dyn *d);
double sim_dyn_truck_left_s(const struct sim_dyn *d); /* time its rear axle left, or -1 */
/* Vehicle-bridge iterations: largest per step, and steps that hit vbi_max_iter. */
void sim_dyn_vbi_stats(const struct sim_dyn *d, int *ret_max_iter, long *ret_unconverged);
/* Frequency of the lowest mode of the current state, Hz (modal: from its solve; direct: solved
 * on first request). */
double sim_dyn_f1_hz(struct sim_dyn *d);
struct sim_model *sim_dyn_model(const struct sim_dyn *d);

#endif
