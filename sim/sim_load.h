/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_load: seeded random streams and the ambient load of sim/bridge-model.md ("Loads and noise").
 *
 * Generator: xoshiro256+ (Blackman & Vigna) whose 256-bit state is filled by splitmix64 from
 * (seed, stream): every (run seed, DOF) pair has its own independent, reproducible stream, and
 * the value a DOF gets at step k does not depend on the block size or on the other DOFs.
 * Normal deviates: the ziggurat method (Marsaglia & Tsang 2000, 256 layers, exact tail by
 * Marsaglia's 1964 method), one 64-bit draw per deviate on the fast path (about 99 %).
 *
 * Ambient load: zero-mean white Gaussian force on each listed DOF, N(0, sigma^2) per load step,
 * sigma = 100/3 N by default, so 99.73 % of the values lie within +-100 N (the papers: "most values
 * within +-100 N"). Between load samples the integrators interpolate linearly, so the force's
 * two-sided PSD at low frequency is sigma^2 dt_load / (2 pi) N^2 s/rad (exactly that times
 * sinc^4(omega dt_load / 2)).
 */
#ifndef SIM_LOAD_H
#define SIM_LOAD_H

#include <stdint.h>

#define SIM_AMBIENT_SIGMA_DEFAULT (100.0 / 3.0) /* N */

struct sim_rng {
    uint64_t s[4];
};

/* Seeds the stream `stream` of run `seed`. */
void sim_rng_seed(struct sim_rng *r, uint64_t seed, uint64_t stream);
uint64_t sim_rng_next(struct sim_rng *r);
double sim_rng_uniform(struct sim_rng *r); /* [0, 1), 53 bits */
double sim_rng_normal(struct sim_rng *r);  /* standard normal */

struct sim_ambient;

/* An ambient load on ndofs DOFs dofs[ndofs] (banded indices; the stream of a DOF is keyed by
 * its index, not its position in the list), sigma in N (> 0, finite), for run `seed`.
 * Returns 0, -EINVAL, -ENOMEM. */
int sim_ambient_new(int ndofs, const int *dofs, double sigma, uint64_t seed,
                    struct sim_ambient **ret);
struct sim_ambient *sim_ambient_free(struct sim_ambient *a); /* accepts NULL; returns NULL */

/* Restarts every stream for run `seed` (step 0). */
void sim_ambient_reseed(struct sim_ambient *a, uint64_t seed);

/* The next nsteps load samples of every DOF: ret[k + d * ld] is the force (N) on dofs[d] at
 * step k (k < nsteps <= ld): column d of a column-major [ld x ndofs] block, the layout a
 * batched projection F' Phi takes directly. Returns 0 or -EINVAL. Does not allocate. */
int sim_ambient_fill(struct sim_ambient *a, int nsteps, int ld, double *ret);

int sim_ambient_count(const struct sim_ambient *a);
const int *sim_ambient_dofs(const struct sim_ambient *a);

#endif
