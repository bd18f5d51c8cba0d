/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_output: where the simulated sensor samples go: CSV, or CAN frames (protocol v1 through the
 * drivers' codec, drivers/drv_proto.h) handed to a frame consumer; the consumers that write a
 * candump log (drv_candump_write) or send to a SocketCAN interface (drv_cantx) are in drivers/.
 *
 * CSV: a header line "t_s,s1_ms2,s2_ms2,s3_ms2", then one line per sample: time (s, 6 decimals)
 * and the three accelerations (m/s^2, %.9e), C locale (the caller keeps LC_NUMERIC "C").
 *
 * Framer: collects samples per node; every `per_frame` samples (2 for classic CAN, up to 20 for
 * CAN FD) it emits one sample frame per node (S1, S2, S3 = nodes[0..2]) whose index is the
 * global sample index of its first sample, in node order; once per second of samples (every fs
 * samples, after the sample frames of that sample) one status frame per node (counter = index of
 * the next sample, the rate code of fs, the clip flag if a sample of that node saturated since
 * its last status frame, temp_centi as last set by sim_framer_set_temp: DRV_PROTO_TEMP_UNKNOWN
 * until then). sim_framer_flush pads a partial frame with invalid samples (0x800000).
 * Frame times: the time of the frame's last sample (status: of the last sample of the second).
 * Expected counts for N samples, when per_frame divides fs: sample frames 3 ceil(N / per_frame),
 * status frames 3 floor(N / fs).
 */
#ifndef SIM_OUTPUT_H
#define SIM_OUTPUT_H

#include <linux/can.h>
#include <stdint.h>
#include <stdio.h>

#include "drivers/drv_proto.h"

int sim_csv_header(FILE *f);
int sim_csv_row(FILE *f, double t_s, const double acc[3]); /* 0 or -EIO */

/* A frame consumer: returns 0 or -errno. t_s = simulated time of the frame. */
typedef int (*sim_frame_fn)(void *ctx, const struct canfd_frame *fr, double t_s);

struct sim_framer_params {
    struct drv_proto_ids ids; /* drv_proto_ids_default: 0x180/0x280 + nodes 1, 2, 3 */
    double scale;             /* m/s^2 per LSB (DRV_PROTO_SCALE_DEFAULT, 1e-5) */
    double fs;                /* Hz (100); must have a rate code for the status frames */
    unsigned per_frame;       /* samples per frame: 2 (classic) or an FD count (drv_proto_fd_len) */
    int status;               /* 1: emit 1 Hz status frames (default) */
};

void sim_framer_params_default(struct sim_framer_params *ret);

struct sim_framer;

int sim_framer_new(const struct sim_framer_params *p, sim_frame_fn fn, void *ctx,
                   struct sim_framer **ret);
struct sim_framer *sim_framer_free(struct sim_framer *fr); /* accepts NULL; returns NULL */

/* One sample of the three channels (m/s^2) at time t_s: quantised with drv_proto_quantize.
 * Returns the number of frames emitted (>= 0) or the consumer's / codec's -errno. */
int sim_framer_push(struct sim_framer *fr, const double acc[3], double t_s);
int sim_framer_flush(struct sim_framer *fr);
/* The temperature (0.01 deg C, or DRV_PROTO_TEMP_UNKNOWN) the status frames of channel 0..2
 * carry from now on. 0 or -EINVAL. */
int sim_framer_set_temp(struct sim_framer *fr, int channel, int16_t temp_centi);
/* 1 if the next sim_framer_push emits status frames (set their temperatures before it). */
int sim_framer_status_due(const struct sim_framer *fr);
/* Totals so far. */
void sim_framer_counts(const struct sim_framer *fr, long *ret_samples, long *ret_sample_frames,
                       long *ret_status_frames, long *ret_clipped);

#endif
