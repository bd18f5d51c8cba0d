/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Unit tests of the CAN wire protocol v1 codec (drivers/drv_proto).
 *
 * Independent expectations: the byte arrays below were written by hand from the layout tables
 * in drivers/README.md (little-endian u16/u32, signed 24-bit two's complement), not produced by
 * the encoder; quantisation expectations are worked out by hand from "round to nearest, ties away
 * from zero, saturate at +-(2^23-1)". All comparisons are exact (integers, or doubles that are
 * exactly representable: scale 0.5 and 1.0 keep every product exact), so the tolerance is zero.
 */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "drivers/drv_le.h"
#include "drivers/drv_proto.h"

static struct drv_proto_ids ids3(void)
{
    struct drv_proto_ids ids;
    drv_proto_ids_default(&ids);
    return ids;
}

static void assert_frame(const struct canfd_frame *f, canid_t id, unsigned len, uint8_t flags,
                         const uint8_t *bytes)
{
    assert_int_equal(f->can_id, id);
    assert_int_equal(f->len, len);
    assert_int_equal(f->flags, flags);
    assert_memory_equal(f->data, bytes, len);
    for (unsigned i = len; i < CANFD_MAX_DLEN; i++)
        assert_int_equal(f->data[i], 0); /* the encoder zeroes everything past len */
}

/* Field-by-field comparison (memcmp would also compare padding bytes). */
static void assert_samples_equal(const struct drv_proto_samples *a,
                                 const struct drv_proto_samples *b)
{
    assert_int_equal(a->node, b->node);
    assert_int_equal(a->channel, b->channel);
    assert_int_equal(a->fd, b->fd);
    assert_int_equal(a->index, b->index);
    assert_int_equal(a->n, b->n);
    assert_int_equal(a->invalid, b->invalid);
    for (unsigned i = 0; i < a->n; i++)
        assert_int_equal(a->raw[i], b->raw[i]);
}

static void assert_status_equal(const struct drv_proto_status *a, const struct drv_proto_status *b)
{
    assert_int_equal(a->node, b->node);
    assert_int_equal(a->channel, b->channel);
    assert_int_equal(a->counter, b->counter);
    assert_int_equal(a->temp_centi, b->temp_centi);
    assert_int_equal(a->flags, b->flags);
    assert_int_equal(a->rate_code, b->rate_code);
}

/* Classic sample frame: node 1, index 0x12345 -> seq 0x2345; samples 1000 and -12. */
static void test_classic_bytes(void **state)
{
    (void)state;
    struct drv_proto_ids ids = ids3();
    struct drv_proto_samples s = {.node = 1, .fd = false, .index = 0x12345, .n = 2};
    s.raw[0] = 1000; /* 0x0003E8 -> E8 03 00 */
    s.raw[1] = -12;  /* 0xFFFFF4 -> F4 FF FF */
    const uint8_t want[8] = {0x45, 0x23, 0xE8, 0x03, 0x00, 0xF4, 0xFF, 0xFF};
    struct canfd_frame f;
    assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), 0);
    assert_frame(&f, 0x181, 8, 0, want);

    struct drv_proto_msg m;
    assert_int_equal(drv_proto_decode(&ids, &f, &m), 0);
    assert_int_equal(m.kind, DRV_PROTO_KIND_SAMPLES);
    assert_int_equal(m.u.samples.node, 1);
    assert_int_equal(m.u.samples.channel, 0);
    assert_false(m.u.samples.fd);
    assert_int_equal(m.u.samples.index, 0x2345); /* the wire keeps 16 bits */
    assert_int_equal(m.u.samples.n, 2);
    assert_int_equal(m.u.samples.invalid, 0);
    assert_int_equal(m.u.samples.raw[0], 1000);
    assert_int_equal(m.u.samples.raw[1], -12);
}

/* Decoding hand-made bytes: extremes of the 24-bit range and the invalid marker. */
static void test_classic_decode_extremes(void **state)
{
    (void)state;
    struct drv_proto_ids ids = ids3();
    struct canfd_frame f = {.can_id = 0x183, .len = 8};
    const uint8_t b[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0x7F, 0x01, 0x00, 0x80};
    memcpy(f.data, b, 8);
    struct drv_proto_msg m;
    assert_int_equal(drv_proto_decode(&ids, &f, &m), 0);
    assert_int_equal(m.u.samples.node, 3);
    assert_int_equal(m.u.samples.channel, 2);
    assert_int_equal(m.u.samples.index, 0xFFFF);
    assert_int_equal(m.u.samples.raw[0], 8388607);  /* 7F FF FF = 2^23 - 1 */
    assert_int_equal(m.u.samples.raw[1], -8388607); /* 80 00 01 = -(2^23 - 1) */
    assert_int_equal(m.u.samples.invalid, 0);
}

/* 0x800000 decodes to the invalid flag, never to a number; and the encoder writes it. */
static void test_invalid_marker(void **state)
{
    (void)state;
    struct drv_proto_ids ids = ids3();
    struct canfd_frame f = {.can_id = 0x181, .len = 8};
    const uint8_t b[8] = {0x01, 0x00, 0x00, 0x00, 0x80, 0x05, 0x00, 0x00};
    memcpy(f.data, b, 8);
    struct drv_proto_msg m;
    assert_int_equal(drv_proto_decode(&ids, &f, &m), 0);
    assert_int_equal(m.u.samples.invalid, 0x1);
    assert_int_equal(m.u.samples.raw[0], 0);
    assert_int_equal(m.u.samples.raw[1], 5);

    double v[2];
    assert_int_equal(drv_proto_to_ms2(&m.u.samples, 0.5, v), 1);
    assert_true(isnan(v[0]));
    assert_true(v[1] == 2.5); /* 5 * 0.5, exact */

    struct drv_proto_samples s = {.node = 1, .index = 1, .n = 2, .invalid = 0x1};
    s.raw[0] = 12345; /* ignored: the sample is marked invalid */
    s.raw[1] = 5;
    struct canfd_frame g;
    assert_int_equal(drv_proto_encode_samples(&ids, &s, &g), 0);
    assert_frame(&g, 0x181, 8, 0, b);
}

/* FD, 16 bytes: node 2, index 0xA1B2C3D4, 4 samples 1, -1, invalid, 0x123456. */
static void test_fd_bytes(void **state)
{
    (void)state;
    struct drv_proto_ids ids = ids3();
    struct drv_proto_samples s = {.node = 2, .fd = true, .index = 0xA1B2C3D4, .n = 4};
    s.raw[0] = 1;
    s.raw[1] = -1;
    s.invalid = 1u << 2;
    s.raw[3] = 0x123456;
    const uint8_t want[16] = {0xD4, 0xC3, 0xB2, 0xA1, 0x01, 0x00, 0x00, 0xFF,
                              0xFF, 0xFF, 0x00, 0x00, 0x80, 0x56, 0x34, 0x12};
    struct canfd_frame f;
    assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), 0);
    assert_frame(&f, 0x182, 16, CANFD_FDF, want);
    assert_true(drv_frame_is_fd(&f));

    struct drv_proto_msg m;
    assert_int_equal(drv_proto_decode(&ids, &f, &m), 0);
    assert_true(m.u.samples.fd);
    assert_int_equal(m.u.samples.index, 0xA1B2C3D4);
    assert_int_equal(m.u.samples.n, 4);
    assert_int_equal(m.u.samples.invalid, 1u << 2);
    assert_int_equal(m.u.samples.raw[0], 1);
    assert_int_equal(m.u.samples.raw[1], -1);
    assert_int_equal(m.u.samples.raw[2], 0);
    assert_int_equal(m.u.samples.raw[3], 0x123456);
}

/* FD, 12 bytes: 2 samples and 2 zero padding bytes; non-zero padding is ignored on decode. */
static void test_fd_padding(void **state)
{
    (void)state;
    struct drv_proto_ids ids = ids3();
    struct drv_proto_samples s = {.node = 1, .fd = true, .index = 7, .n = 2};
    s.raw[0] = 2;
    s.raw[1] = 3;
    const uint8_t want[12] = {7, 0, 0, 0, 2, 0, 0, 3, 0, 0, 0, 0};
    struct canfd_frame f;
    assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), 0);
    assert_frame(&f, 0x181, 12, CANFD_FDF, want);
    f.data[10] = 0xAA;
    f.data[11] = 0x55;
    struct drv_proto_msg m;
    assert_int_equal(drv_proto_decode(&ids, &f, &m), 0);
    assert_int_equal(m.u.samples.n, 2);
    assert_int_equal(m.u.samples.raw[1], 3);
}

/* Round trip at every FD length; expected n per length from n = floor((len - 4) / 3). */
static void test_fd_round_trip_all_lengths(void **state)
{
    (void)state;
    static const unsigned lens[] = {12, 16, 20, 24, 32, 48, 64};
    static const unsigned ns[] = {2, 4, 5, 6, 9, 14, 20};
    struct drv_proto_ids ids = ids3();
    for (unsigned k = 0; k < 7; k++) {
        assert_int_equal(drv_proto_fd_len(ns[k]), (int)lens[k]);
        assert_int_equal((lens[k] - 4) / 3, ns[k]);
        struct drv_proto_samples s = {.node = 3, .fd = true, .index = 0xFFFFFFF0u + k, .n = ns[k]};
        for (unsigned i = 0; i < ns[k]; i++)
            s.raw[i] = (int32_t)((i * 2654435761u) % 16777215u) - 8388607; /* spread over range */
        s.invalid = ns[k] > 3 ? (1u << (ns[k] - 1)) : 0;
        s.raw[ns[k] - 1] = s.invalid ? 0 : s.raw[ns[k] - 1];
        struct canfd_frame f;
        assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), 0);
        assert_int_equal(f.len, lens[k]);
        struct drv_proto_msg m;
        assert_int_equal(drv_proto_decode(&ids, &f, &m), 0);
        assert_int_equal(m.kind, DRV_PROTO_KIND_SAMPLES);
        s.channel = 2; /* what the decoder fills in */
        assert_samples_equal(&m.u.samples, &s);
    }
    /* sample counts that do not fill an FD length are refused */
    for (unsigned n = 0; n <= 21; n++) {
        int want = -EINVAL;
        for (unsigned k = 0; k < 7; k++)
            if (ns[k] == n)
                want = (int)lens[k];
        assert_int_equal(drv_proto_fd_len(n), want);
    }
    assert_int_equal(drv_proto_fd_fit(7), 6);
    assert_int_equal(drv_proto_fd_fit(25), 20);
    assert_int_equal(drv_proto_fd_fit(1), 0);
    assert_int_equal(drv_proto_fd_fit(13), 9);
}

/* Classic round trip over many seq values including the wrap. */
static void test_classic_round_trip(void **state)
{
    (void)state;
    struct drv_proto_ids ids = ids3();
    for (uint32_t idx = 65530; idx < 65546; idx++) {
        struct drv_proto_samples s = {.node = 2, .index = idx, .n = 2};
        s.raw[0] = (int32_t)idx * 97 - 3000000;
        s.raw[1] = -(int32_t)idx;
        struct canfd_frame f;
        assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), 0);
        struct drv_proto_msg m;
        assert_int_equal(drv_proto_decode(&ids, &f, &m), 0);
        assert_int_equal(m.u.samples.index, idx & 0xFFFF);
        assert_int_equal(m.u.samples.raw[0], s.raw[0]);
        assert_int_equal(m.u.samples.raw[1], s.raw[1]);
    }
}

/* Status frame: node 3, counter 0x00010203, -5.25 degC (-525 = 0xFDF3), FAULT|UNSYNC, 100 Hz. */
static void test_status_bytes(void **state)
{
    (void)state;
    struct drv_proto_ids ids = ids3();
    struct drv_proto_status st = {.node = 3,
                                  .counter = 0x00010203,
                                  .temp_centi = -525,
                                  .flags = DRV_PROTO_ST_FAULT | DRV_PROTO_ST_UNSYNC,
                                  .rate_code = 5};
    const uint8_t want[8] = {0x03, 0x02, 0x01, 0x00, 0xF3, 0xFD, 0x05, 0x05};
    struct canfd_frame f;
    assert_int_equal(drv_proto_encode_status(&ids, &st, &f), 0);
    assert_frame(&f, 0x283, 8, 0, want);

    struct drv_proto_msg m;
    assert_int_equal(drv_proto_decode(&ids, &f, &m), 0);
    assert_int_equal(m.kind, DRV_PROTO_KIND_STATUS);
    st.channel = 2;
    assert_status_equal(&m.u.status, &st);
    assert_true(drv_proto_rate_hz(m.u.status.rate_code) == 100.0);

    /* round trip of the extremes */
    struct drv_proto_status e = {.node = 1,
                                 .counter = 0xFFFFFFFF,
                                 .temp_centi = DRV_PROTO_TEMP_UNKNOWN,
                                 .flags = 0xFF,
                                 .rate_code = 0xFF};
    assert_int_equal(drv_proto_encode_status(&ids, &e, &f), 0);
    const uint8_t want2[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0x00, 0x80, 0xFF, 0xFF};
    assert_frame(&f, 0x281, 8, 0, want2);
    assert_int_equal(drv_proto_decode(&ids, &f, &m), 0);
    assert_status_equal(&m.u.status, &e); /* channel 0 for node 1 */
}

/* Custom bases and node numbers. */
static void test_custom_ids(void **state)
{
    (void)state;
    struct drv_proto_ids ids = {.sample_base = 0x400, .status_base = 0x500, .n_nodes = 2};
    ids.nodes[0] = 0x20;
    ids.nodes[1] = 0x7;
    assert_int_equal(drv_proto_ids_check(&ids), 0);
    struct drv_proto_samples s = {.node = 0x7, .index = 3, .n = 2};
    struct canfd_frame f;
    assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), 0);
    assert_int_equal(f.can_id, 0x407);
    struct drv_proto_msg m;
    assert_int_equal(drv_proto_decode(&ids, &f, &m), 0);
    assert_int_equal(m.u.samples.node, 7);
    assert_int_equal(m.u.samples.channel, 1);
    f.can_id = 0x181; /* a default ID is not ours any more */
    assert_int_equal(drv_proto_decode(&ids, &f, &m), -ENOMSG);
}

static void test_ids_check(void **state)
{
    (void)state;
    struct drv_proto_ids ids = ids3();
    assert_int_equal(drv_proto_ids_check(&ids), 0);
    ids.nodes[1] = 1; /* duplicate node */
    assert_int_equal(drv_proto_ids_check(&ids), -EINVAL);
    ids = ids3();
    ids.sample_base = 0x7FE; /* 0x7FE + 2 > 0x7FF */
    assert_int_equal(drv_proto_ids_check(&ids), -EINVAL);
    ids = ids3();
    ids.sample_base = 0x280;
    ids.status_base = 0x282; /* sample ID of node 3 (0x283) == status ID of node 1 */
    assert_int_equal(drv_proto_ids_check(&ids), -EINVAL);
    ids = ids3();
    ids.n_nodes = 0;
    assert_int_equal(drv_proto_ids_check(&ids), -EINVAL);
    ids.n_nodes = DRV_PROTO_MAX_NODES + 1;
    assert_int_equal(drv_proto_ids_check(&ids), -EINVAL);
}

/* Every decode error path, and that *ret is untouched on error. */
static void test_decode_errors(void **state)
{
    (void)state;
    struct drv_proto_ids ids = ids3();
    struct drv_proto_msg m, before;
    memset(&m, 0x5A, sizeof(m));
    memcpy(&before, &m, sizeof(m));
    struct canfd_frame f = {.can_id = 0x184, .len = 8}; /* node 4 is not configured */
    assert_int_equal(drv_proto_decode(&ids, &f, &m), -ENOMSG);
    f.can_id = 0x180; /* node 0 is not configured either */
    assert_int_equal(drv_proto_decode(&ids, &f, &m), -ENOMSG);
    f.can_id = 0x181 | CAN_EFF_FLAG;
    assert_int_equal(drv_proto_decode(&ids, &f, &m), -ENOMSG);
    f.can_id = 0x181 | CAN_RTR_FLAG;
    assert_int_equal(drv_proto_decode(&ids, &f, &m), -ENOMSG);
    f.can_id = 0x181 | CAN_ERR_FLAG;
    assert_int_equal(drv_proto_decode(&ids, &f, &m), -ENOMSG);
    /* sample frame lengths: only 8, 12, 16, 20, 24, 32, 48, 64 */
    f.can_id = 0x181;
    for (unsigned len = 0; len <= 64; len++) {
        f.len = (uint8_t)len;
        int ok = len == 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 ||
                 len == 48 || len == 64;
        assert_int_equal(drv_proto_decode(&ids, &f, &m), ok ? 0 : -EBADMSG);
        if (!ok)
            assert_memory_equal(&m, &before, sizeof(m));
        memcpy(&m, &before, sizeof(m));
    }
    f.len = 65; /* corrupt struct from a caller */
    assert_int_equal(drv_proto_decode(&ids, &f, &m), -EBADMSG);
    f.len = 255;
    assert_int_equal(drv_proto_decode(&ids, &f, &m), -EBADMSG);
    /* status frames: only 8 */
    f.can_id = 0x282;
    for (unsigned len = 0; len <= 64; len++) {
        f.len = (uint8_t)len;
        assert_int_equal(drv_proto_decode(&ids, &f, &m), len == 8 ? 0 : -EBADMSG);
    }
}

static void test_encode_errors(void **state)
{
    (void)state;
    struct drv_proto_ids ids = ids3();
    struct canfd_frame f;
    memset(&f, 0x5A, sizeof(f));
    struct canfd_frame before = f;
    struct drv_proto_samples s = {.node = 1, .n = 1};
    assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), -EINVAL); /* classic needs n = 2 */
    s.n = 3;
    s.fd = true;
    assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), -EINVAL); /* 3 does not fill 16 */
    s.n = 21;
    assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), -EINVAL);
    s.n = 2;
    s.node = 9;
    assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), -EINVAL); /* unknown node */
    s.node = 1;
    s.raw[1] = 8388608;
    assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), -ERANGE);
    s.raw[1] = -8388608; /* the marker value is not a valid number: use the invalid mask */
    assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), -ERANGE);
    assert_memory_equal(&f, &before, sizeof(f));
    s.invalid = 0x2;
    assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), 0);
    struct drv_proto_status st = {.node = 4};
    assert_int_equal(drv_proto_encode_status(&ids, &st, &f), -EINVAL);
}

/* Quantisation: exact expectations with scales that are powers of two (no rounding error). */
static void test_quantize(void **state)
{
    (void)state;
    int32_t q = 77;
    assert_int_equal(drv_proto_quantize(0.75, 0.5, &q), 0); /* 1.5 -> 2 (tie away from 0) */
    assert_int_equal(q, 2);
    assert_int_equal(drv_proto_quantize(1.25, 0.5, &q), 0); /* 2.5 -> 3 */
    assert_int_equal(q, 3);
    assert_int_equal(drv_proto_quantize(-1.25, 0.5, &q), 0); /* -2.5 -> -3 */
    assert_int_equal(q, -3);
    assert_int_equal(drv_proto_quantize(1.2, 0.5, &q), 0); /* 2.4 -> 2 */
    assert_int_equal(q, 2);
    assert_int_equal(drv_proto_quantize(-0.2, 0.5, &q), 0); /* -0.4 -> 0 */
    assert_int_equal(q, 0);
    assert_int_equal(drv_proto_quantize(8388606.5, 1.0, &q), 0); /* -> 8388607, not clipped */
    assert_int_equal(q, 8388607);
    assert_int_equal(drv_proto_quantize(8388607.0, 1.0, &q), 0);
    assert_int_equal(q, 8388607);
    assert_int_equal(drv_proto_quantize(8388607.5, 1.0, &q), 1); /* would round to 2^23 */
    assert_int_equal(q, 8388607);
    assert_int_equal(drv_proto_quantize(-8388607.5, 1.0, &q), 1);
    assert_int_equal(q, -8388607); /* never the invalid marker -2^23 */
    assert_int_equal(drv_proto_quantize(1e300, 1e-5, &q), 1);
    assert_int_equal(q, 8388607);
    assert_int_equal(drv_proto_quantize(-INFINITY, 1e-5, &q), 1);
    assert_int_equal(q, -8388607);
    /* default scale: 2e-3 m/s^2 -> 200 LSB (2e-3 / 1e-5 = 200 within 1 ulp, far from a tie) */
    assert_int_equal(drv_proto_quantize(2e-3, DRV_PROTO_SCALE_DEFAULT, &q), 0);
    assert_int_equal(q, 200);
    q = 77;
    assert_int_equal(drv_proto_quantize(NAN, 1e-5, &q), -EDOM);
    assert_int_equal(q, 77);
    assert_int_equal(drv_proto_quantize(1.0, 0.0, &q), -EINVAL);
    assert_int_equal(drv_proto_quantize(1.0, -1e-5, &q), -EINVAL);
    assert_int_equal(drv_proto_quantize(1.0, INFINITY, &q), -EINVAL);
    assert_int_equal(drv_proto_quantize(1.0, NAN, &q), -EINVAL);
    assert_int_equal(q, 77);
}

/* Quantise -> encode -> decode -> scale: error at most half an LSB (the definition of rounding
 * to nearest), checked for values spread over +-80 m/s^2 at the default scale. */
static void test_quantize_round_trip(void **state)
{
    (void)state;
    struct drv_proto_ids ids = ids3();
    const double scale = DRV_PROTO_SCALE_DEFAULT;
    for (int k = -1000; k <= 1000; k++) {
        double v[2] = {k * 0.0831, -k * 1.7e-4};
        struct drv_proto_samples s = {.node = 1, .index = (uint32_t)(k + 5000), .n = 2};
        for (int i = 0; i < 2; i++)
            assert_int_equal(drv_proto_quantize(v[i], scale, &s.raw[i]), 0);
        struct canfd_frame f;
        struct drv_proto_msg m;
        assert_int_equal(drv_proto_encode_samples(&ids, &s, &f), 0);
        assert_int_equal(drv_proto_decode(&ids, &f, &m), 0);
        double out[2];
        assert_int_equal(drv_proto_to_ms2(&m.u.samples, scale, out), 2);
        for (int i = 0; i < 2; i++)
            assert_true(fabs(out[i] - v[i]) <= 0.5 * scale * (1 + 1e-9));
    }
}

static void test_rate_table(void **state)
{
    (void)state;
    static const double hz[] = {0, 10, 20, 25, 50, 100, 200, 250, 500, 1000};
    for (int c = 0; c < 10; c++) {
        assert_true(drv_proto_rate_hz((uint8_t)c) == hz[c]);
        if (c > 0)
            assert_int_equal(drv_proto_rate_code(hz[c]), c);
    }
    assert_true(drv_proto_rate_hz(10) == 0.0);
    assert_true(drv_proto_rate_hz(255) == 0.0);
    assert_int_equal(drv_proto_rate_code(0.0), -EINVAL);
    assert_int_equal(drv_proto_rate_code(123.0), -EINVAL);
}

/* drv_le: bytes written by hand, least significant first. */
static void test_le_helpers(void **state)
{
    (void)state;
    uint8_t b[8];
    drv_le_put16(b, 0xA1B2);
    assert_memory_equal(b, "\xB2\xA1", 2);
    drv_le_put24(b, 0x00123456);
    assert_memory_equal(b, "\x56\x34\x12", 3);
    drv_le_put32(b, 0xA1B2C3D4u);
    assert_memory_equal(b, "\xD4\xC3\xB2\xA1", 4);
    drv_le_put64(b, 0x0102030405060708ull);
    assert_memory_equal(b, "\x08\x07\x06\x05\x04\x03\x02\x01", 8);
    static const uint8_t w[8] = {0xF4, 0xFF, 0x80, 0x00, 0x01, 0x02, 0x03, 0xFE};
    assert_int_equal(drv_le_get16(w), 0xFFF4);
    assert_int_equal(drv_le_get24(w), 0x80FFF4);
    assert_int_equal(drv_le_get32(w), 0x0080FFF4);
    assert_true(drv_le_get64(w) == 0xFE0302010080FFF4ull);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_classic_bytes),      cmocka_unit_test(test_classic_decode_extremes),
        cmocka_unit_test(test_invalid_marker),     cmocka_unit_test(test_fd_bytes),
        cmocka_unit_test(test_fd_padding),         cmocka_unit_test(test_fd_round_trip_all_lengths),
        cmocka_unit_test(test_classic_round_trip), cmocka_unit_test(test_status_bytes),
        cmocka_unit_test(test_custom_ids),         cmocka_unit_test(test_ids_check),
        cmocka_unit_test(test_decode_errors),      cmocka_unit_test(test_encode_errors),
        cmocka_unit_test(test_quantize),           cmocka_unit_test(test_quantize_round_trip),
        cmocka_unit_test(test_rate_table),         cmocka_unit_test(test_le_helpers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
