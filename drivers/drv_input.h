/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Input drivers: where CAN frames come from. One small interface (chrony's refclock pattern: an
 * opaque instance and a table of functions), one short file per driver:
 *   socketcan  drv_socketcan.c  a CAN_RAW socket on an interface (classic and FD frames)
 *   replay     drv_replay.c     a candump log from a file or standard input, fast or paced
 *
 * The daemon polls drv_input_fd() for readability (or, where it is -1, calls read whenever it
 * wants more), then drains with drv_input_read(). Frames come with a timestamp (kernel receive
 * time for socketcan, the log's time for replay). Errors are -errno; counters are kept in
 * struct drv_input_stats. Drivers never log.
 */
#ifndef DRV_INPUT_H
#define DRV_INPUT_H

#include <linux/can.h>
#include <stdbool.h>
#include <stdint.h>

#include "drivers/drv_proto.h"

/* One received frame. */
struct drv_rx {
    struct canfd_frame frame; /* FD frames have CANFD_FDF in flags; error frames CAN_ERR_FLAG */
    uint64_t ts_ns;           /* receive time, ns since the Unix epoch (0 = unknown) */
};

struct drv_input_stats {
    uint64_t frames;        /* frames delivered */
    uint64_t error_frames;  /* of those, CAN error frames (CAN_ERR_FLAG) */
    uint64_t drops;         /* frames the kernel dropped (SO_RXQ_OVFL), cumulative */
    uint64_t bad_lines;     /* replay: lines rejected by the candump parser (counted, skipped) */
    uint64_t last_bad_line; /* replay: line number of the latest rejected line */
    int last_bad_err;       /* replay: its error code (see drv_candump.h) */
    uint64_t lines;         /* replay: lines read */
    uint64_t link_losses;   /* socketcan: times the interface went down or away */
    uint64_t reopens;       /* socketcan: successful re-opens after a loss */
};

enum drv_input_kind { DRV_INPUT_SOCKETCAN = 1, DRV_INPUT_REPLAY = 2 };

struct drv_input_params {
    enum drv_input_kind kind;
    /* socketcan */
    const char *iface;        /* interface name, e.g. "can0" */
    bool fd;                  /* accept CAN FD frames (CAN_RAW_FD_FRAMES) */
    struct drv_proto_ids ids; /* exact-ID filters: the sample and status IDs of these nodes */
    int rcvbuf;               /* SO_RCVBUF(FORCE) bytes, 0 = kernel default */
    /* replay */
    const char *path;         /* candump log, "-" = standard input */
    double speed;             /* 0 = as fast as possible; 1 = real time; k = k times real time */
    uint64_t (*now_ns)(void); /* clock for pacing (NULL = CLOCK_MONOTONIC) */
};

struct drv_input;

/* Open. socketcan: -EAFNOSUPPORT when the kernel has no CAN, -ENODEV no such interface;
 * replay: -ENOENT etc. from open(). */
int drv_input_open(const struct drv_input_params *p, struct drv_input **ret);
struct drv_input *drv_input_close(struct drv_input *in);

/* File descriptor to poll for input, or -1 when the source is always ready (a regular file). */
int drv_input_fd(const struct drv_input *in);

/* Read up to max frames into rx[max]. Returns the number read (> 0); -EAGAIN nothing available
 * now (socket empty, pipe empty, or a paced replay's next frame not yet due: see
 * drv_input_next_due_ns); -EPIPE end of input (replay); -ENETDOWN / -ENODEV the interface went
 * down or away (socketcan: call drv_input_reopen later); other -errno. */
int drv_input_read(struct drv_input *in, struct drv_rx *rx, unsigned max);

/* Paced replay: CLOCK of the next frame's due time (0 if not pacing or none buffered). */
uint64_t drv_input_next_due_ns(const struct drv_input *in);

/* socketcan: close and open again (re-bind to the interface, re-apply filters). 0 when the
 * interface is back, -ENODEV / -ENETDOWN while it is not. replay: -EOPNOTSUPP. */
int drv_input_reopen(struct drv_input *in);

void drv_input_get_stats(const struct drv_input *in, struct drv_input_stats *ret);

const char *drv_input_name(const struct drv_input *in);

#endif
