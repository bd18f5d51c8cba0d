/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* libFuzzer target: the protocol v1 decoder and the sequence classifier on random frames.
 * Input: a sequence of records  ctl, idsel, len, data[len]  (short input is zero-padded):
 *   ctl bit 0: status base (0x280) instead of sample base (0x180); bit 1: CAN_EFF_FLAG;
 *   bit 2: CANFD_FDF; bit 3: CAN_RTR_FLAG; idsel % 6 = node (0, 4, 5 are not configured);
 *   len = byte % 72 (so invalid lengths, and a few above 64, occur).
 * Each decoded frame goes to its node's drv_seq. Checks: the decoder returns 0, -ENOMSG or
 * -EBADMSG; a decoded message re-encodes and decodes to the same values; the per-class
 * counters add up to the frames fed; accepted frames never move the expectation backwards
 * except on REBOOT. */
#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "drivers/drv_proto.h"
#include "drivers/drv_seq.h"

static void same_samples(const struct drv_proto_samples *a, const struct drv_proto_samples *b)
{
    if (a->node != b->node || a->channel != b->channel || a->fd != b->fd || a->index != b->index ||
        a->n != b->n || a->invalid != b->invalid)
        abort();
    for (unsigned i = 0; i < a->n; i++)
        if (a->raw[i] != b->raw[i])
            abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct drv_proto_ids ids;
    drv_proto_ids_default(&ids);
    struct drv_seq_params p;
    drv_seq_params_default(&p);
    struct drv_seq seq[3];
    for (int i = 0; i < 3; i++)
        if (drv_seq_init(&seq[i], &p) != 0)
            abort();
    uint64_t fed[3] = {0, 0, 0};

    size_t i = 0;
    while (i + 3 <= size) {
        uint8_t ctl = data[i], sel = data[i + 1], len = (uint8_t)(data[i + 2] % 72);
        i += 3;
        struct canfd_frame f;
        memset(&f, 0, sizeof(f));
        f.can_id = (canid_t)((ctl & 1 ? 0x280 : 0x180) + sel % 6);
        if (ctl & 2)
            f.can_id |= CAN_EFF_FLAG;
        if (ctl & 8)
            f.can_id |= CAN_RTR_FLAG;
        f.flags = ctl & 4 ? CANFD_FDF : 0;
        f.len = len;
        size_t take = len > CANFD_MAX_DLEN ? CANFD_MAX_DLEN : len;
        if (take > size - i)
            take = size - i;
        memcpy(f.data, data + i, take);
        i += take;

        struct drv_proto_msg m, m2;
        int r = drv_proto_decode(&ids, &f, &m);
        if (r == -ENOMSG || r == -EBADMSG)
            continue;
        if (r != 0)
            abort();
        struct canfd_frame g;
        if (m.kind == DRV_PROTO_KIND_SAMPLES) {
            const struct drv_proto_samples *s = &m.u.samples;
            if (s->channel >= 3 || s->n < 2 || s->n > DRV_PROTO_FD_MAX_N)
                abort();
            if (drv_proto_encode_samples(&ids, s, &g) != 0 || drv_proto_decode(&ids, &g, &m2))
                abort();
            same_samples(&m2.u.samples, s);
            double v[DRV_PROTO_FD_MAX_N];
            unsigned valid = drv_proto_to_ms2(s, 1e-5, v);
            if (valid + (unsigned)__builtin_popcount(s->invalid) != s->n)
                abort();
            struct drv_seq *q = &seq[s->channel];
            uint64_t before = q->expected;
            struct drv_seq_result res;
            if (drv_seq_sample(q, s->index, s->fd ? 32 : 16, s->n, &res) != 0)
                abort();
            fed[s->channel]++;
            if (res.accept && res.cls != DRV_SEQ_REBOOT && res.cls != DRV_SEQ_FIRST &&
                q->expected < before)
                abort();
            if (res.accept != (res.cls != DRV_SEQ_DUPLICATE && res.cls != DRV_SEQ_LATE))
                abort();
        } else if (m.kind == DRV_PROTO_KIND_STATUS) {
            const struct drv_proto_status *st = &m.u.status;
            if (st->channel >= 3)
                abort();
            if (drv_proto_encode_status(&ids, st, &g) != 0 || memcmp(g.data, f.data, 8) != 0)
                abort();
            struct drv_seq_result res;
            if (drv_seq_status(&seq[st->channel], st->counter, &res) != 0)
                abort();
            (void)drv_proto_rate_hz(st->rate_code);
        } else {
            abort();
        }
        /* the quantiser on a value taken from the frame bytes */
        double x;
        memcpy(&x, f.data, sizeof(x));
        int32_t q;
        int qr = drv_proto_quantize(x, 1e-5, &q);
        if (qr == 0 || qr == 1) {
            if (q > DRV_PROTO_RAW_MAX || q < -DRV_PROTO_RAW_MAX)
                abort();
        } else if (qr != -EDOM) {
            abort();
        }
    }
    for (int c = 0; c < 3; c++) {
        uint64_t sum = 0;
        for (int k = 0; k < DRV_SEQ_N_CLASSES; k++)
            sum += seq[c].c.cls[k];
        if (sum != fed[c] || seq[c].c.frames != fed[c])
            abort();
    }
    return 0;
}
