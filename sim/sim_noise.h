/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_noise: sensor noise at a given SNR and quantisation to the CAN scale
 * (sim/bridge-model.md, "Loads and noise"; drivers/README.md, the CAN protocol).
 *
 * SNR is the amplitude ratio RMS(clean) / RMS(noise) per channel: "SNR = 20, equating to 5 %
 * noise interference" means white Gaussian noise whose RMS is 5 % of the clean signal's RMS.
 * The clean RMS of each channel comes from a calibration window of clean samples: the record's
 * own first window (bridge-sim run, sim_noise_calibrate) or a reference record of the healthy
 * bridge (the detection study, sim_noise_measure then sim_noise_set_rms); see sim/README.md; each
 * channel has its own seeded stream (sim_load.h), keyed by (seed, channel), independent of the load
 * streams, which use the DOF indices with another seed derivation.
 *
 * Quantisation goes through the drivers' codec quantiser (drv_proto_quantize: round to nearest,
 * saturate at +-(2^23 - 1) LSB), so the simulator and the decoder agree to the bit.
 */
#ifndef SIM_NOISE_H
#define SIM_NOISE_H

#include <stdint.h>

#define SIM_NOISE_MAX_CH 8

struct sim_noise;

/* nch channels (1 .. SIM_NOISE_MAX_CH), snr > 0 (or 0: no noise), run seed. Returns 0, -EINVAL,
 * -ENOMEM. */
int sim_noise_new(int nch, double snr, uint64_t seed, struct sim_noise **ret);
struct sim_noise *sim_noise_free(struct sim_noise *n); /* accepts NULL; returns NULL */

/* Sets the clean RMS of each channel, rms[nch] (m/s^2, >= 0, finite): noise std = rms / snr.
 * Returns 0 or -EINVAL. */
int sim_noise_set_rms(struct sim_noise *n, const double *rms);
double sim_noise_sigma(const struct sim_noise *n, int ch); /* noise std of channel ch, m/s^2 */

/* Noise calibration: the clean RMS of each channel over a calibration window x [nrows x nch]
 * (m/s^2, row-major; nrows >= 0, 0 gives 0) into ret_rms[nch]. Returns 0 or -EINVAL. */
int sim_noise_measure(const double *x, long nrows, int nch, double *ret_rms);

/* sim_noise_measure over x [nrows x nch of n], then sim_noise_set_rms. Returns 0 or -EINVAL. */
int sim_noise_calibrate(struct sim_noise *n, const double *x, long nrows);

/* Adds noise to one sample of every channel, x[nch] in place. */
void sim_noise_apply(struct sim_noise *n, double *x);

/* Quantises x[nch] (m/s^2) with scale (m/s^2 per LSB) into raw[nch] and, if ret_q is not NULL,
 * the quantised values raw * scale. Returns the number of clipped samples (>= 0), -EINVAL (bad
 * scale) or -EDOM (a NaN). */
int sim_quantize(const double *x, int nch, double scale, int32_t *raw, double *ret_q);

/* RMS of x over a [nrows x ld] row-major block, channel ch. */
double sim_rms(const double *x, long nrows, int ld, int ch);

#endif
