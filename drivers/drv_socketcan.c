/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* socketcan input driver: a CAN_RAW socket bound to one interface, exact-ID filters for the
 * configured nodes' sample and status frames, all error classes, kernel receive timestamps
 * (SO_TIMESTAMP), the socket's drop counter (SO_RXQ_OVFL) and batched receive (recvmmsg).
 * When the interface goes down (ENETDOWN) or away (ENODEV) the read returns that error; the
 * caller retries drv_input_reopen() until the interface is back, which re-binds by name (the
 * ifindex of a re-created interface differs) and re-applies the filters. */
#include "drivers/drv_input_impl.h"

#include <errno.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#define BATCH 64

struct sc_priv {
    struct mmsghdr msg[BATCH];
    struct iovec iov[BATCH];
    struct canfd_frame buf[BATCH];
    /* room for SO_TIMESTAMP (struct timeval) and SO_RXQ_OVFL (u32) control messages */
    char ctrl[BATCH][CMSG_SPACE(sizeof(struct timeval)) + CMSG_SPACE(sizeof(uint32_t))];
    uint32_t last_ovfl;  /* kernel's cumulative drop count at the last message */
    uint64_t drops_base; /* drops counted by sockets closed before this one */
};

int drv_socketcan_bind(int s, const char *iface)
{
    unsigned idx = if_nametoindex(iface);
    if (idx == 0)
        return -ENODEV;
    struct sockaddr_can addr = {.can_family = AF_CAN, .can_ifindex = (int)idx};
    return bind(s, (struct sockaddr *)&addr, sizeof(addr)) < 0 ? -errno : 0;
}

static int sc_socket(struct drv_input *in)
{
    int s = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (s < 0)
        return -errno;
    int r = 0;
    const struct drv_proto_ids *ids = &in->p.ids;
    struct can_filter flt[2 * DRV_PROTO_MAX_NODES];
    for (unsigned i = 0; i < ids->n_nodes; i++) {
        canid_t mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
        flt[2 * (size_t)i] = (struct can_filter){ids->sample_base + ids->nodes[i], mask};
        flt[2 * (size_t)i + 1] = (struct can_filter){ids->status_base + ids->nodes[i], mask};
    }
    can_err_mask_t err_mask = CAN_ERR_MASK;
    int one = 1;
    if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, flt,
                   (socklen_t)(2 * (size_t)ids->n_nodes * sizeof(flt[0]))) < 0 ||
        setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) < 0 ||
        setsockopt(s, SOL_SOCKET, SO_TIMESTAMP, &one, sizeof(one)) < 0 ||
        setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof(one)) < 0) {
        r = -errno;
        goto fail;
    }
    if (in->p.fd && setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof(one)) < 0) {
        r = -errno;
        goto fail;
    }
    if (in->p.rcvbuf > 0) {
        /* FORCE needs CAP_NET_ADMIN; without it the plain option is capped by rmem_max */
        if (setsockopt(s, SOL_SOCKET, SO_RCVBUFFORCE, &in->p.rcvbuf, sizeof(int)) < 0)
            (void)setsockopt(s, SOL_SOCKET, SO_RCVBUF, &in->p.rcvbuf, sizeof(int));
    }
    r = drv_socketcan_bind(s, in->iface);
    if (r < 0)
        goto fail;
    return s;
fail:
    close(s);
    return r;
}

static int sc_open(struct drv_input *in)
{
    struct sc_priv *p = calloc(1, sizeof(*p));
    if (!p)
        return -ENOMEM;
    for (unsigned i = 0; i < BATCH; i++) {
        p->iov[i] = (struct iovec){&p->buf[i], sizeof(p->buf[i])};
        p->msg[i].msg_hdr.msg_iov = &p->iov[i];
        p->msg[i].msg_hdr.msg_iovlen = 1;
    }
    int s = sc_socket(in);
    if (s < 0) {
        free(p);
        return s;
    }
    in->priv = p;
    in->fd = s;
    in->pollable = true;
    return 0;
}

static void sc_close(struct drv_input *in)
{
    if (in->fd >= 0)
        close(in->fd);
    in->fd = -1;
    free(in->priv);
    in->priv = NULL;
}

static int sc_reopen(struct drv_input *in)
{
    struct sc_priv *p = in->priv;
    int s = sc_socket(in);
    if (s < 0)
        return s;
    if (in->fd >= 0)
        close(in->fd);
    in->fd = s;
    /* the new socket's overflow counter starts at 0 */
    p->drops_base = in->st.drops;
    p->last_ovfl = 0;
    in->st.reopens++;
    return 0;
}

static void sc_cmsg(struct drv_input *in, struct msghdr *mh, struct drv_rx *rx)
{
    struct sc_priv *p = in->priv;
    rx->ts_ns = 0;
    for (struct cmsghdr *c = CMSG_FIRSTHDR(mh); c; c = CMSG_NXTHDR(mh, c)) {
        if (c->cmsg_level != SOL_SOCKET)
            continue;
        if (c->cmsg_type == SO_TIMESTAMP && c->cmsg_len >= CMSG_LEN(sizeof(struct timeval))) {
            struct timeval tv;
            memcpy(&tv, CMSG_DATA(c), sizeof(tv));
            rx->ts_ns = (uint64_t)tv.tv_sec * 1000000000u + (uint64_t)tv.tv_usec * 1000u;
        } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(uint32_t))) {
            uint32_t ovfl;
            memcpy(&ovfl, CMSG_DATA(c), sizeof(ovfl));
            p->last_ovfl = ovfl; /* cumulative for this socket (wraps at 2^32: unsigned diff) */
            in->st.drops = p->drops_base + ovfl;
        }
    }
}

static int sc_read(struct drv_input *in, struct drv_rx *rx, unsigned max)
{
    struct sc_priv *p = in->priv;
    unsigned n = max < BATCH ? max : BATCH;
    for (unsigned i = 0; i < n; i++) {
        p->msg[i].msg_hdr.msg_control = p->ctrl[i];
        p->msg[i].msg_hdr.msg_controllen = sizeof(p->ctrl[i]);
        p->msg[i].msg_hdr.msg_name = NULL;
        p->msg[i].msg_hdr.msg_namelen = 0;
        p->msg[i].msg_hdr.msg_flags = 0;
    }
    int got = recvmmsg(in->fd, p->msg, n, MSG_DONTWAIT, NULL);
    if (got < 0) {
        int e = errno;
        if (e == EAGAIN || e == EWOULDBLOCK || e == EINTR)
            return -EAGAIN;
        if (e == ENETDOWN || e == ENODEV || e == ENXIO) {
            in->st.link_losses++;
            return e == ENETDOWN ? -ENETDOWN : -ENODEV;
        }
        return -e;
    }
    int out = 0;
    for (int i = 0; i < got; i++) {
        unsigned len = p->msg[i].msg_len;
        struct canfd_frame *f = &p->buf[i];
        if (len == CANFD_MTU) {
            f->flags |= CANFD_FDF; /* kernels before 6.0 do not set it */
        } else if (len == CAN_MTU) {
            f->flags = 0;
        } else {
            continue; /* not a CAN frame: cannot happen on CAN_RAW, counted nowhere */
        }
        rx[out].frame = *f;
        sc_cmsg(in, &p->msg[i].msg_hdr, &rx[out]);
        if (f->can_id & CAN_ERR_FLAG)
            in->st.error_frames++;
        in->st.frames++;
        out++;
    }
    return out > 0 ? out : -EAGAIN;
}

const struct drv_input_ops drv_socketcan_ops = {
    .name = "socketcan",
    .open = sc_open,
    .close = sc_close,
    .read = sc_read,
    .reopen = sc_reopen,
};
