/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* CAN wire protocol v1 codec; see drv_proto.h and drivers/README.md for the byte layout. */
#include "drivers/drv_proto.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "drivers/drv_le.h"

/* FD sample-frame payload lengths and the sample counts that fill them: n = (len - 4) / 3. */
static const uint8_t fd_lens[] = {12, 16, 20, 24, 32, 48, 64};
static const uint8_t fd_ns[] = {2, 4, 5, 6, 9, 14, 20};
#define N_FD (sizeof(fd_lens) / sizeof(fd_lens[0]))

static const double rate_hz[DRV_PROTO_RATE_CODES] = {0.0,   10.0,  20.0,  25.0,  50.0,
                                                     100.0, 200.0, 250.0, 500.0, 1000.0};

void drv_proto_ids_default(struct drv_proto_ids *ret)
{
    memset(ret, 0, sizeof(*ret));
    ret->sample_base = DRV_PROTO_SAMPLE_BASE_DEFAULT;
    ret->status_base = DRV_PROTO_STATUS_BASE_DEFAULT;
    ret->n_nodes = 3;
    ret->nodes[0] = 1;
    ret->nodes[1] = 2;
    ret->nodes[2] = 3;
}

int drv_proto_ids_check(const struct drv_proto_ids *ids)
{
    if (ids->n_nodes < 1 || ids->n_nodes > DRV_PROTO_MAX_NODES)
        return -EINVAL;
    for (unsigned i = 0; i < ids->n_nodes; i++) {
        unsigned a = ids->sample_base + ids->nodes[i];
        unsigned b = ids->status_base + ids->nodes[i];
        if (a > CAN_SFF_MASK || b > CAN_SFF_MASK)
            return -EINVAL;
        for (unsigned j = 0; j < ids->n_nodes; j++) {
            if (j != i && ids->nodes[j] == ids->nodes[i])
                return -EINVAL;
            /* a sample ID of one node must not be the status ID of any node */
            if (a == (unsigned)ids->status_base + ids->nodes[j])
                return -EINVAL;
        }
    }
    return 0;
}

/* Channel of node, or -1. */
static int channel_of(const struct drv_proto_ids *ids, unsigned node)
{
    for (unsigned i = 0; i < ids->n_nodes && i < DRV_PROTO_MAX_NODES; i++)
        if (ids->nodes[i] == node)
            return (int)i;
    return -1;
}

int drv_proto_fd_len(unsigned n)
{
    for (unsigned i = 0; i < N_FD; i++)
        if (fd_ns[i] == n)
            return fd_lens[i];
    return -EINVAL;
}

unsigned drv_proto_fd_fit(unsigned n)
{
    unsigned best = 0;
    for (unsigned i = 0; i < N_FD; i++)
        if (fd_ns[i] <= n)
            best = fd_ns[i];
    return best;
}

int drv_proto_encode_samples(const struct drv_proto_ids *ids, const struct drv_proto_samples *s,
                             struct canfd_frame *ret)
{
    int len, off;

    if (channel_of(ids, s->node) < 0)
        return -EINVAL;
    if (s->fd) {
        len = drv_proto_fd_len(s->n);
        if (len < 0)
            return len;
        off = 4;
    } else {
        if (s->n != DRV_PROTO_CLASSIC_N)
            return -EINVAL;
        len = DRV_PROTO_CLASSIC_LEN;
        off = 2;
    }
    for (unsigned i = 0; i < s->n; i++)
        if (!(s->invalid & (1u << i)) &&
            (s->raw[i] > DRV_PROTO_RAW_MAX || s->raw[i] < -DRV_PROTO_RAW_MAX))
            return -ERANGE;

    struct canfd_frame f;
    memset(&f, 0, sizeof(f));
    f.can_id = (canid_t)(ids->sample_base + s->node);
    f.len = (uint8_t)len;
    if (s->fd) {
        f.flags = CANFD_FDF;
        drv_le_put32(f.data, s->index);
    } else {
        drv_le_put16(f.data, (uint16_t)(s->index & 0xFFFF));
    }
    for (unsigned i = 0; i < s->n; i++) {
        /* two's complement 24-bit: the low 24 bits of the int32 */
        uint32_t w =
            (s->invalid & (1u << i)) ? DRV_PROTO_INVALID_WIRE : ((uint32_t)s->raw[i] & 0xFFFFFFu);
        drv_le_put24(f.data + off + (size_t)3 * i, w);
    }
    *ret = f;
    return 0;
}

int drv_proto_encode_status(const struct drv_proto_ids *ids, const struct drv_proto_status *st,
                            struct canfd_frame *ret)
{
    if (channel_of(ids, st->node) < 0)
        return -EINVAL;
    struct canfd_frame f;
    memset(&f, 0, sizeof(f));
    f.can_id = (canid_t)(ids->status_base + st->node);
    f.len = DRV_PROTO_STATUS_LEN;
    drv_le_put32(f.data, st->counter);
    drv_le_put16(f.data + 4, (uint16_t)st->temp_centi);
    f.data[6] = st->flags;
    f.data[7] = st->rate_code;
    *ret = f;
    return 0;
}

static void decode_samples(const struct canfd_frame *f, unsigned node, int ch,
                           struct drv_proto_samples *s)
{
    unsigned off;
    memset(s, 0, sizeof(*s));
    s->node = (uint8_t)node;
    s->channel = (uint8_t)ch;
    if (f->len == DRV_PROTO_CLASSIC_LEN) {
        s->fd = false;
        s->index = drv_le_get16(f->data);
        s->n = DRV_PROTO_CLASSIC_N;
        off = 2;
    } else {
        s->fd = true;
        s->index = drv_le_get32(f->data);
        s->n = (f->len - 4u) / 3u;
        off = 4;
    }
    for (unsigned i = 0; i < s->n; i++) {
        uint32_t w = drv_le_get24(f->data + off + (size_t)3 * i);
        if (w == DRV_PROTO_INVALID_WIRE) {
            s->invalid |= 1u << i;
            s->raw[i] = 0;
        } else {
            /* sign-extend 24 -> 32 bits without shifting into the sign bit */
            s->raw[i] = (w & 0x800000u) ? (int32_t)w - 0x1000000 : (int32_t)w;
        }
    }
}

int drv_proto_decode(const struct drv_proto_ids *ids, const struct canfd_frame *f,
                     struct drv_proto_msg *ret)
{
    if (f->can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG))
        return -ENOMSG;
    unsigned id = f->can_id & CAN_SFF_MASK;
    for (unsigned i = 0; i < ids->n_nodes && i < DRV_PROTO_MAX_NODES; i++) {
        unsigned node = ids->nodes[i];
        if (id == ids->sample_base + node) {
            bool ok = f->len == DRV_PROTO_CLASSIC_LEN;
            for (unsigned k = 0; k < N_FD && !ok; k++)
                ok = f->len == fd_lens[k];
            if (!ok)
                return -EBADMSG;
            ret->kind = DRV_PROTO_KIND_SAMPLES;
            decode_samples(f, node, (int)i, &ret->u.samples);
            return 0;
        }
        if (id == ids->status_base + node) {
            if (f->len != DRV_PROTO_STATUS_LEN)
                return -EBADMSG;
            struct drv_proto_status *st = &ret->u.status;
            ret->kind = DRV_PROTO_KIND_STATUS;
            memset(st, 0, sizeof(*st));
            st->node = (uint8_t)node;
            st->channel = (uint8_t)i;
            st->counter = drv_le_get32(f->data);
            uint32_t t = drv_le_get16(f->data + 4);
            st->temp_centi = (t & 0x8000u) ? (int16_t)((int32_t)t - 0x10000) : (int16_t)t;
            st->flags = f->data[6];
            st->rate_code = f->data[7];
            return 0;
        }
    }
    return -ENOMSG;
}

int drv_proto_quantize(double value, double scale, int32_t *ret_raw)
{
    if (!(scale > 0.0) || !isfinite(scale))
        return -EINVAL;
    if (isnan(value))
        return -EDOM;
    double q = value / scale; /* may be +-inf for huge values or tiny scales */
    if (q >= DRV_PROTO_RAW_MAX + 0.5) {
        *ret_raw = DRV_PROTO_RAW_MAX;
        return 1;
    }
    if (q <= -(DRV_PROTO_RAW_MAX + 0.5)) {
        *ret_raw = -DRV_PROTO_RAW_MAX;
        return 1;
    }
    *ret_raw = (int32_t)round(q); /* ties away from zero */
    return 0;
}

unsigned drv_proto_to_ms2(const struct drv_proto_samples *s, double scale, double *ret)
{
    unsigned valid = 0;
    for (unsigned i = 0; i < s->n && i < DRV_PROTO_FD_MAX_N; i++) {
        if (s->invalid & (1u << i)) {
            ret[i] = NAN;
        } else {
            ret[i] = s->raw[i] * scale;
            valid++;
        }
    }
    return valid;
}

double drv_proto_rate_hz(uint8_t code)
{
    return code < DRV_PROTO_RATE_CODES ? rate_hz[code] : 0.0;
}

int drv_proto_rate_code(double hz)
{
    for (int c = 1; c < DRV_PROTO_RATE_CODES; c++)
        if (hz == rate_hz[c])
            return c;
    return -EINVAL;
}
