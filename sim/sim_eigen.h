/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_eigen: the lowest modes of a sim_model, K phi = omega^2 M phi (generalised symmetric).
 *
 * Three LAPACKE paths on the same model:
 * - SIM_EIGEN_SUBSPACE (the default, SIM_EIGEN_DEFAULT): subspace iteration on the band storage
 *   of sim_model.h (Bathe): K factorised once per solve by banded Cholesky (dpbtrf), a block of
 *   p = nmodes + 8 vectors iterated with dpbtrs and a Rayleigh-Ritz step on the reduced p x p
 *   problem (dsygv), until every kept eigenvalue changes by less than 1e-13 relative. The block
 *   of the previous solve is the start of the next, so a sweep over nearby states converges in a
 *   few iterations. About 100x faster than the two below on this model (measured in
 *   tests/bench/bench_sim_eigen.c).
 * - SIM_EIGEN_BANDED: dsbgvx on the band storage, lowest nmodes only (its O(n^3) accumulation
 *   of the band reduction dominates: ~0.2 s here).
 * - SIM_EIGEN_DENSE: dsygvd on the expanded matrices (all pairs, first nmodes kept).
 * The three agree to round-off (tests/unit/test_sim_eigen.c). All workspace is made in
 * sim_eigen_new (sized with lwork = -1 queries); sim_eigen_solve does not allocate.
 *
 * Mode shapes are mass-normalised (phi' M phi = 1) and signed so that phi(S2) >= 0.
 * The global sway mode (the paper's "mode 1") is identified by its horizontal participation,
 * not its rank: the computed mode with the largest horizontal effective modal mass
 * (phi' M r)^2, r the unit horizontal translation of every node.
 */
#ifndef SIM_EIGEN_H
#define SIM_EIGEN_H

#include "sim/sim_model.h"

enum sim_eigen_method {
    SIM_EIGEN_BANDED = 0, /* dsbgvx, lowest nmodes only */
    SIM_EIGEN_DENSE,      /* dsygvd, all, first nmodes kept */
    SIM_EIGEN_SUBSPACE,   /* subspace iteration with banded Cholesky (fastest) */
};
#define SIM_EIGEN_DEFAULT SIM_EIGEN_SUBSPACE

#define SIM_EIGEN_MAX_MODES   32
#define SIM_EIGEN_TOL_DEFAULT 1e-13 /* subspace convergence, relative (sim_eigen_set_tol) */

struct sim_modes {
    int n;                             /* rows of phi: free DOFs of the model */
    int nmodes;                        /* modes kept, ascending frequency */
    double f_hz[SIM_EIGEN_MAX_MODES];  /* natural frequencies, Hz */
    double omega[SIM_EIGEN_MAX_MODES]; /* circular frequencies, rad/s */
    const double *phi; /* [n x nmodes] column-major: mode k is phi + k * n; owned by the
                          solver, valid until the next solve or sim_eigen_free */
    int iterations;    /* subspace iterations used (0 for the direct methods) */
    int sway;          /* 0-based index of the global sway mode among the kept modes */
    double f_sway_hz;  /* f_hz[sway] */
    double msr;        /* phi_sway(S1) / phi_sway(S2) (sim/bridge-model.md: about +0.095) */
    double msr_s3;     /* phi_sway(S3) / phi_sway(S2) (about -0.093) */
};

struct sim_eigen;

/* A solver for models of n free DOFs and half-bandwidth kd, keeping nmodes (1 ..
 * SIM_EIGEN_MAX_MODES, at most n) modes. Returns 0, -EINVAL or -ENOMEM. */
int sim_eigen_new(int n, int kd, int nmodes, enum sim_eigen_method method, struct sim_eigen **ret);
struct sim_eigen *sim_eigen_free(struct sim_eigen *e); /* accepts NULL; returns NULL */

/* Solves for the model's current state. Returns 0; -EINVAL if the model's size does not match
 * the solver; -EDOM if M or K is not positive definite or the solver failed to converge (LAPACK
 * info > 0, or no subspace convergence in 500 iterations); -ERANGE if no computed mode moves the
 * pier top. On failure ret is untouched. */
int sim_eigen_solve(struct sim_eigen *e, const struct sim_model *m, struct sim_modes *ret);

/* The subspace iteration's convergence test: every kept eigenvalue changes by less than tol
 * relative between two iterations (1e-13 .. 1e-6; default 1e-13, set by sim_eigen_new). A
 * looser tol for the small steps of a weather (sim_dyn_set_state_small) cuts their cost from
 * about 50 ms to 6.5 ms (sim/README.md).
 * 0 or -EINVAL. */
int sim_eigen_set_tol(struct sim_eigen *e, double tol);

/* Rayleigh coefficients C = a0 M + a1 K giving damping ratio zeta at circular frequencies w1 and
 * w2 (rad/s, w1 != w2): a0 = 2 zeta w1 w2 / (w1 + w2), a1 = 2 zeta / (w1 + w2). */
void sim_rayleigh_fit(double zeta, double w1, double w2, double *ret_a0, double *ret_a1);

#endif
