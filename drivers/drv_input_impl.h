/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Internal to drivers/: the instance and the driver table behind drv_input.h. */
#ifndef DRV_INPUT_IMPL_H
#define DRV_INPUT_IMPL_H

#include <net/if.h>

#include "drivers/drv_input.h"

struct drv_input_ops {
    const char *name;
    int (*open)(struct drv_input *in);   /* sets in->fd, in->pollable, in->priv */
    void (*close)(struct drv_input *in); /* releases what open made; fd and priv */
    int (*read)(struct drv_input *in, struct drv_rx *rx, unsigned max);
    int (*reopen)(struct drv_input *in);                 /* NULL: not supported */
    uint64_t (*next_due_ns)(const struct drv_input *in); /* NULL: never paced */
};

struct drv_input {
    const struct drv_input_ops *ops;
    struct drv_input_params p;
    char iface[IFNAMSIZ];
    char path[4096];
    int fd;
    bool pollable;
    struct drv_input_stats st;
    void *priv;
};

extern const struct drv_input_ops drv_socketcan_ops;
extern const struct drv_input_ops drv_replay_ops;

/* Binds CAN_RAW socket s to interface iface by name (receive and transmit sides, drv_cantx.c):
 * 0, -ENODEV (no such interface) or bind's -errno. */
int drv_socketcan_bind(int s, const char *iface);

#endif
