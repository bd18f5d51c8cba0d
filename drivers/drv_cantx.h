/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* drv_cantx: the transmit side of SocketCAN: a CAN_RAW socket bound to one interface that sends
 * frames (classic and, when enabled, CAN FD), paced against CLOCK_MONOTONIC. Used by the
 * simulator to put its frames on a bus; the receive side is the socketcan input driver
 * (drv_input.h). Drivers never log.
 *
 * Pacing: a frame of time t_s (s after the start of the stream) is sent no earlier than
 * start + t_s / speed, start chosen so that the first frame is due when it is sent (the time
 * spent before it, e.g. the simulator building its model, does not make the first frames late
 * and come in a burst); speed 1: real time; 10: ten times faster; 0: as fast as possible. A full
 * transmit queue (ENOBUFS, EAGAIN) is waited out in 0.5 ms pauses: POLLOUT on CAN_RAW is not a
 * reliable signal of room.
 */
#ifndef DRV_CANTX_H
#define DRV_CANTX_H

#include <linux/can.h>
#include <stdbool.h>

struct drv_cantx_params {
    const char *iface; /* interface name, 1 .. IFNAMSIZ - 1 characters, e.g. "vcan0" */
    bool fd;           /* enable CAN FD frames (CAN_RAW_FD_FRAMES) */
    double speed;      /* pacing factor, >= 0 (0: no pacing) */
};

struct drv_cantx;

/* Opens and binds the socket. 0, -EINVAL (bad parameters), -EAFNOSUPPORT (the kernel has no CAN,
 * as on this project's CI kernel), -ENODEV (no such interface), -ENOMEM, other -errno. */
int drv_cantx_new(const struct drv_cantx_params *p, struct drv_cantx **ret);
struct drv_cantx *drv_cantx_free(struct drv_cantx *tx); /* accepts NULL; returns NULL */

/* Sends one frame (an FD frame, CANFD_FDF in flags, needs p->fd) when it is due. 0 or -errno
 * (-ENETDOWN: the interface went down). */
int drv_cantx_send(struct drv_cantx *tx, const struct canfd_frame *fr, double t_s);

long drv_cantx_sent(const struct drv_cantx *tx); /* frames sent so far */

#endif
