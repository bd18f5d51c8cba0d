/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_wilson: Wilson-theta time integration of M a + C v + K u = r(t) on symmetric banded
 * matrices (sim/bridge-model.md, "Geometry and members"), with Rayleigh damping C = c_m M + c_k K.
 *
 * Scheme (Bathe, Finite Element Procedures, Table 9.3): with tau = theta dt and
 *   b0 = 6/tau^2, b1 = 3/tau, b2 = 6/tau, b3 = tau/2, b4 = b0/theta, b5 = -b2/theta,
 *   b6 = 1 - 3/theta, b7 = dt/2, b8 = dt^2/6,
 *   Keff = K + b0 M + b1 C,
 *   Keff u_tau = r_t + theta (r_t+dt - r_t) + M (b0 u + b2 v + 2 a) + C (b1 u + 2 v + b3 a),
 *   a' = b4 (u_tau - u) + b5 v + b6 a,  v' = v + b7 (a' + a),  u' = u + dt v + b8 (a' + 2 a).
 *
 * Formulation (why it is fast): with C = c_m M + c_k K, Keff = kappa K + mu M (kappa = 1 +
 * b1 c_k, mu = b0 + b1 c_m), so the K part of the right-hand side is (c_k/kappa) Keff q - (c_k
 * mu/kappa) M q with q = b1 u + 2 v + b3 a, and
 *   u_tau = Keff^-1 (r_tau + M s) + (c_k / kappa) q,   s = b0 u + b2 v + 2 a + (c_m - c_k mu /
 * kappa) q. One step is therefore ONE banded mat-vec (M s) and one pair of banded triangular solves
 * with Keff = U'U (dpbtrf once per system), instead of two mat-vecs (M and C) and dpbtrs. The
 * mat-vec is fused into the forward substitution, the state update into the back substitution,
 * pivots are stored as reciprocals, and every band row is stored contiguously (zero padded) so
 * the inner loops are fixed-length dot products. Measured on the bridge (n = 675, kd = 8): see
 * sim/README.md.
 *
 * Shapes: vectors are [n] in the solved (banded) DOF numbering; band matrices [(kd + 1) x n]
 * column-major LAPACK upper band storage, A(i, j) = ab[(kd + i - j) + j (kd + 1)].
 * Units: whatever the caller's M, K, r are in (SI: kg, N/m, N, m, s).
 */
#ifndef SIM_WILSON_H
#define SIM_WILSON_H

struct sim_wilson_params {
    double dt;    /* integration step, s (> 0) */
    double theta; /* Wilson theta (1.4; >= 1.37 for unconditional stability), 1 .. 3 */
};

void sim_wilson_params_default(struct sim_wilson_params *ret); /* dt 0.01 s, theta 1.4 */

struct sim_wilson;

/* An integrator for n DOFs of half-bandwidth kd (0 <= kd < n). The state starts at rest (u = v =
 * a = 0, r = 0) and there is no system until sim_wilson_set_system. All allocation is here.
 * Returns 0, -EINVAL, -ENOMEM. */
int sim_wilson_new(int n, int kd, const struct sim_wilson_params *p, struct sim_wilson **ret);
struct sim_wilson *sim_wilson_free(struct sim_wilson *w); /* accepts NULL; returns NULL */

/* Sets or changes the system (M, K band [(kd+1) x n], C = c_m M + c_k K) and factorises Keff.
 * The state (u, v, a, last load) is kept, so a response continues across a change of K (scour,
 * temperature) with continuous displacement and velocity. Copies the matrices; no allocation.
 * Returns 0, -EINVAL (NULL or non-finite input), -EDOM (Keff not positive definite: dpbtrf
 * info > 0); on error the previous system stays in force. */
int sim_wilson_set_system(struct sim_wilson *w, const double *m_band, const double *k_band,
                          double c_m, double c_k);

/* Sets the state at the current time: u, v [n] (NULL: zero) and the load r [n] acting now (NULL:
 * zero); the acceleration is taken from equilibrium, M a = r - C v - K u. Needs a system.
 * Returns 0, -EINVAL (no system yet), -EDOM (M not positive definite; a is then zero). */
int sim_wilson_set_state(struct sim_wilson *w, const double *u, const double *v, const double *r);

/* Advances one step dt with the load r1 [n] at t + dt (the load at t is the previous step's r1,
 * or set_state's r). Returns 0, -EINVAL (no system). Does not allocate. */
int sim_wilson_step(struct sim_wilson *w, const double *r1);

/* The same step, but the result is kept aside: sim_wilson_trial_u/_a read it, and
 * sim_wilson_commit makes it the current state (an iterative vehicle-bridge coupling calls trial
 * until the contact forces agree, then commit). A trial after a trial replaces it. */
int sim_wilson_trial(struct sim_wilson *w, const double *r1);
void sim_wilson_commit(struct sim_wilson *w);
const double *sim_wilson_trial_u(const struct sim_wilson *w); /* [n] displacement at t + dt */
const double *sim_wilson_trial_a(const struct sim_wilson *w); /* [n] acceleration at t + dt */

/* The current state, [n] each: displacement (m), velocity (m/s), acceleration (m/s^2). Valid
 * until the next step or commit. */
const double *sim_wilson_u(const struct sim_wilson *w);
const double *sim_wilson_v(const struct sim_wilson *w);
const double *sim_wilson_a(const struct sim_wilson *w);
long sim_wilson_steps(const struct sim_wilson *w); /* steps committed since new */

/* Per-mode form, for modal superposition and tests: one Wilson-theta step of the SDOF oscillator
 * x'' + 2 zeta w x' + w^2 x = g (unit mass) is linear, state' = T [x, x', x'', g0, g1]:
 * ret_t[3 x 5] row-major (rows x', x'', x''' = new x, v, a). Returns 0 or -EINVAL. */
int sim_wilson_sdof_map(double omega, double zeta, const struct sim_wilson_params *p,
                        double ret_t[15]);

/* y [n] = A x [n] for a symmetric band matrix A in LAPACK upper band storage, ab
 * [(kd + 1) x n] column-major (plain loops: for set_state and modal projections, not per step). */
void sim_wilson_band_mv(int n, int kd, const double *ab, const double *x, double *y);

#endif
