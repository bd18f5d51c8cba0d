/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_road: ISO 8608 road profile by the sum-of-cosines method (sim/bridge-model.md: class A,
 * a well-maintained highway).
 *
 * Displacement PSD (one-sided, in spatial frequency n, cycles/m):
 *     G_d(n) = G_d(n0) (n / n0)^-w,  n0 = 0.1 cycles/m, w = 2,
 * class A: G_d(n0) = 16e-6 m^3 (the geometric mean of the class, 0 .. 32e-6; class B 64e-6,
 * C 256e-6, ...: each class 4x the previous). The profile is
 *     r(x) = sum_i sqrt(2 G_d(n_i) dn_i) cos(2 pi n_i x + phi_i),
 * over ncos bands equally spaced in log n from n_min to n_max (defaults 0.01 .. 10 cycles/m, 400
 * bands), n_i drawn uniformly inside band i and phi_i uniform in [0, 2 pi), both from a seeded
 * stream, so the profile is not periodic and is the same for the same seed. Its variance is
 * sum_i G_d(n_i) dn_i ~ int G_d dn = G_d(n0) n0^2 (1/n_min - 1/n_max) (about 1.6e-5 m^2, RMS 4 mm,
 * for class A).
 */
#ifndef SIM_ROAD_H
#define SIM_ROAD_H

#include <stdint.h>

struct sim_road_params {
    double gd_n0;        /* G_d(n0), m^3 (16e-6: ISO 8608 class A); 0: a perfectly smooth road */
    double n0;           /* 0.1 cycles/m */
    double waviness;     /* w (2) */
    double n_min, n_max; /* cycles/m (0.01, 10) */
    int ncos;            /* bands (400) */
};

void sim_road_params_default(struct sim_road_params *ret);
/* ISO 8608 class letter 'A' .. 'H' -> G_d(n0) = 16e-6 * 4^(class - 'A'); -EINVAL otherwise. */
int sim_road_class_gd(char cls, double *ret_gd);

struct sim_road;

int sim_road_new(const struct sim_road_params *p, uint64_t seed, struct sim_road **ret);
struct sim_road *sim_road_free(struct sim_road *r); /* accepts NULL; returns NULL */

double sim_road_height(const struct sim_road *r, double x); /* m, + up, at x (m) */
/* The variance the components carry, sum_i A_i^2 / 2, m^2. */
double sim_road_variance(const struct sim_road *r);

#endif
