/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_thermo: the temperature sensor of a CAN node, for the status frames' temp_centi
 * (drivers/drv_proto.h): what the node would measure at its mounting, with a realistic error.
 *
 * reading = round((true + offset_n + noise) / lsb) lsb, saturated to the int16 range of the
 * frame (never DRV_PROTO_TEMP_UNKNOWN, which means "no sensor"):
 *   offset_n  per node, fixed for the run: uniform in [-offset_c, offset_c] (0.3 deg C: the
 *             initial accuracy class of common digital sensors, e.g. +-0.3 deg C), drawn from
 *             the run seed
 *   noise     per reading, N(0, noise_c^2) (0.05 deg C)
 *   lsb       0.01 deg C (the frame's resolution)
 * Each node has its own seeded stream (sim_load.h), keyed by (seed, node), independent of the
 * load and accelerometer-noise streams.
 */
#ifndef SIM_THERMO_H
#define SIM_THERMO_H

#include <stdint.h>

#define SIM_THERMO_MAX_NODES 8

struct sim_thermo_params {
    double offset_c; /* half-width of the per-node offset, deg C (0.3) */
    double noise_c;  /* std of the noise of a reading, deg C (0.05) */
    double lsb_c;    /* resolution, deg C (0.01) */
};

void sim_thermo_params_default(struct sim_thermo_params *ret);

struct sim_thermo;

/* nnodes (1 .. SIM_THERMO_MAX_NODES) sensors for run `seed`. 0, -EINVAL, -ENOMEM. */
int sim_thermo_new(int nnodes, const struct sim_thermo_params *p, uint64_t seed,
                   struct sim_thermo **ret);
struct sim_thermo *sim_thermo_free(struct sim_thermo *th); /* accepts NULL; returns NULL */

/* One reading of node `node` (0-based) of the true temperature true_c (deg C): the frame's
 * temp_centi (in units of lsb_c when lsb_c is not 0.01) into *ret. 0, -EINVAL (bad node), or
 * -EDOM (true_c not finite: *ret untouched; the caller sends DRV_PROTO_TEMP_UNKNOWN). */
int sim_thermo_read(struct sim_thermo *th, int node, double true_c, int16_t *ret);

/* The offset of node `node`, deg C (for tests). */
double sim_thermo_offset(const struct sim_thermo *th, int node);

#endif
