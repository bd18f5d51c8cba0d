/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_modal: modal superposition on the first m mass-normalised modes (phi' M phi = 1) with
 * Rayleigh damping C = c_m M + c_k K, so mode k obeys
 *     eta_k'' + (c_m + c_k w_k^2) eta_k' + w_k^2 eta_k = g_k(t) = phi_k' r(t).
 *
 * Per-mode recurrence, for a load linear between steps (the same piecewise-linear load the
 * direct Wilson-theta integration assumes):
 *   SIM_MODAL_EXACT   the exact solution over a step, from the matrix exponential of the
 *                     augmented system [eta, eta', g, g'] (no period error, no numerical damping);
 *   SIM_MODAL_WILSON  the same Wilson-theta step as sim_wilson applied per mode (so that, with
 *                     all modes kept, modal and direct agree to rounding).
 * Either is a fixed linear map [eta, eta', eta'', g0, g1] -> [eta, eta', eta''] per mode.
 *
 * Load projection is batched: for a block of B steps whose loads act on the nl DOFs load_dofs,
 * F is [B x nl] column-major (sim_ambient_fill's layout) and the modal forces G = F Phi_L
 * ([B x m]) come from ONE dgemm (BLAS-3), instead of B mat-vecs. Outputs are accelerations at
 * nout DOFs, a [B x nout] row-major block.
 *
 * State change: new modes (same DOF numbering) take over the physical state of the old ones by
 * the M-orthogonal projection eta_new = Phi_new' M Phi_old eta_old (likewise eta'), so the
 * displacement is continuous up to the part outside the kept subspace.
 */
#ifndef SIM_MODAL_H
#define SIM_MODAL_H

enum sim_modal_scheme {
    SIM_MODAL_EXACT = 0,
    SIM_MODAL_WILSON,
};

struct sim_modal_params {
    double dt;    /* step, s */
    double theta; /* Wilson theta for SIM_MODAL_WILSON (1.4) */
    enum sim_modal_scheme scheme;
};

struct sim_modal;

/* n DOFs of half-bandwidth kd (for M), up to mmax modes, loads on nl DOFs load_dofs[nl], outputs
 * at nout DOFs out_dofs[nout], blocks of at most bmax steps. Returns 0, -EINVAL, -ENOMEM. */
int sim_modal_new(int n, int kd, int mmax, int nl, const int *load_dofs, int nout,
                  const int *out_dofs, int bmax, const struct sim_modal_params *p,
                  struct sim_modal **ret);
struct sim_modal *sim_modal_free(struct sim_modal *mo); /* accepts NULL; returns NULL */

/* Sets the modes: phi [n x m] column-major, mass-normalised w.r.t. m_band ([(kd+1) x n] upper band
 * storage), omega[m] rad/s, Rayleigh c_m, c_k. On the first call the state is at rest; later
 * calls project the state onto the new modes (see top). Returns 0 or -EINVAL. */
int sim_modal_set_modes(struct sim_modal *mo, int m, const double *phi, const double *omega,
                        double c_m, double c_k, const double *m_band);

/* Advances nb (<= bmax) steps with the loads of F ([ld x nl] column-major, row k = load at the
 * END of step k; the load at the start of the block is the previous block's last row, zero at
 * first) and writes the accelerations at the output DOFs to ret [nb x nout] row-major.
 * Returns 0 or -EINVAL. Does not allocate. */
int sim_modal_advance(struct sim_modal *mo, int nb, const double *F, int ld, double *ret);

/* The same with the modal forces given: G [nb x m] column-major (leading dimension ldg), row k
 * the modal force at the end of step k. Returns 0 or -EINVAL. */
int sim_modal_advance_g(struct sim_modal *mo, int nb, const double *G, int ldg, double *ret);

/* Sets the modal force acting now (the start of the next step), g0[m]; after a change of modes
 * the caller knows it exactly (set_modes only projects it). Returns 0 or -EINVAL. */
int sim_modal_set_g0(struct sim_modal *mo, const double *g0);

/* Only the batched projection: ret_g [nb x m] column-major (leading dimension ldg >= nb) = F
 * Phi_L, the modal forces of nb load rows of F ([ld x nl] as above). Returns 0 or -EINVAL. */
int sim_modal_project(const struct sim_modal *mo, int nb, const double *F, int ld, double *ret_g,
                      int ldg);

/* One step with a modal force vector g1[m] at the end of the step (for the vehicle coupling):
 * trial computes into a side state, commit accepts it. sim_modal_trial_disp gives sum_k
 * w[k] eta_k at the trial state for given per-mode weights w[m]. */
int sim_modal_trial(struct sim_modal *mo, const double *g1);
void sim_modal_commit(struct sim_modal *mo);
double sim_modal_trial_disp(const struct sim_modal *mo, const double *w);
const double *sim_modal_trial_out_acc(const struct sim_modal *mo); /* [nout] at trial state */

int sim_modal_m(const struct sim_modal *mo);
const double *sim_modal_phi(const struct sim_modal *mo); /* [n x m] current modes */
/* Physical displacement (m) of DOF i at the current state: sum_k phi[i, k] eta_k. */
double sim_modal_disp(const struct sim_modal *mo, int i);

/* The exact per-mode map of SIM_MODAL_EXACT, ret_t[3 x 5] row-major as sim_wilson_sdof_map. */
int sim_modal_exact_map(double omega, double zeta, double dt, double ret_t[15]);

#endif
