/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Input driver dispatch; see drv_input.h. */
#include "drivers/drv_input_impl.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

int drv_input_open(const struct drv_input_params *p, struct drv_input **ret)
{
    if (!p || !ret)
        return -EINVAL;
    const struct drv_input_ops *ops;
    switch (p->kind) {
    case DRV_INPUT_SOCKETCAN:
        ops = &drv_socketcan_ops;
        if (!p->iface || !*p->iface || strlen(p->iface) >= IFNAMSIZ)
            return -EINVAL;
        if (drv_proto_ids_check(&p->ids) < 0)
            return -EINVAL;
        break;
    case DRV_INPUT_REPLAY:
        ops = &drv_replay_ops;
        if (!p->path || !*p->path || strlen(p->path) >= sizeof(((struct drv_input *)0)->path) ||
            !(p->speed >= 0.0))
            return -EINVAL;
        break;
    default:
        return -EINVAL;
    }
    struct drv_input *in = calloc(1, sizeof(*in));
    if (!in)
        return -ENOMEM;
    in->ops = ops;
    in->p = *p;
    in->fd = -1;
    if (p->iface)
        strcpy(in->iface, p->iface);
    if (p->path)
        strcpy(in->path, p->path);
    in->p.iface = in->iface;
    in->p.path = in->path;
    int r = ops->open(in);
    if (r < 0) {
        free(in);
        return r;
    }
    *ret = in;
    return 0;
}

struct drv_input *drv_input_close(struct drv_input *in)
{
    if (!in)
        return NULL;
    in->ops->close(in);
    free(in);
    return NULL;
}

int drv_input_fd(const struct drv_input *in)
{
    return in->pollable ? in->fd : -1;
}

int drv_input_read(struct drv_input *in, struct drv_rx *rx, unsigned max)
{
    if (!in || !rx || max == 0)
        return -EINVAL;
    return in->ops->read(in, rx, max);
}

uint64_t drv_input_next_due_ns(const struct drv_input *in)
{
    return in->ops->next_due_ns ? in->ops->next_due_ns(in) : 0;
}

int drv_input_reopen(struct drv_input *in)
{
    if (!in->ops->reopen)
        return -EOPNOTSUPP;
    return in->ops->reopen(in);
}

void drv_input_get_stats(const struct drv_input *in, struct drv_input_stats *ret)
{
    *ret = in->st;
}

const char *drv_input_name(const struct drv_input *in)
{
    return in->ops->name;
}
