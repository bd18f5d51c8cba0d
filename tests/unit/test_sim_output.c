/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Protocol v1 framing of the simulator's samples: frames decoded with the drivers' own decoder
 * (drv_proto_decode) give back the quantised samples, indices, invalid padding, status
 * counters, rate code and clip flags. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "drivers/drv_proto.h"
#include "sim/sim_output.h"

#define MAXF 64
struct cap {
    int n;
    struct canfd_frame f[MAXF];
    double t[MAXF];
};

static int capture(void *ctx, const struct canfd_frame *fr, double t_s)
{
    struct cap *c = ctx;
    if (c->n == MAXF)
        return -ENOSPC;
    c->f[c->n] = *fr;
    c->t[c->n++] = t_s;
    return 0;
}

/* 7 classic samples: 3 full frames per node and a 4th padded with one invalid sample; the raw
 * values are the samples / 1e-5 rounded (hand-checked: 1.234e-3 -> 123), in node order. */
static void test_classic_odd(void **state)
{
    (void)state;
    struct sim_framer_params p;
    sim_framer_params_default(&p);
    struct cap c = {0};
    struct sim_framer *fr = NULL;
    assert_int_equal(sim_framer_new(&p, capture, &c, &fr), 0);
    for (int k = 0; k < 7; k++) {
        double acc[3] = {1.234e-3 + k * 1e-5, -2e-4 * k, 5e-5};
        assert_true(sim_framer_push(fr, acc, k * 0.01) >= 0);
    }
    assert_int_equal(sim_framer_flush(fr), 3);
    assert_int_equal(c.n, 12);
    struct drv_proto_ids ids;
    drv_proto_ids_default(&ids);
    for (int i = 0; i < 12; i++) {
        struct drv_proto_msg m;
        assert_int_equal(drv_proto_decode(&ids, &c.f[i], &m), 0);
        assert_int_equal(m.kind, DRV_PROTO_KIND_SAMPLES);
        assert_int_equal(m.u.samples.node, 1 + i % 3);
        int frame = i / 3;
        assert_int_equal(m.u.samples.index, 2 * frame);
        for (unsigned s = 0; s < 2; s++) {
            int k = 2 * frame + (int)s;
            if (k == 7) {
                assert_true(m.u.samples.invalid & (1u << s));
                continue;
            }
            int32_t expect = i % 3 == 0 ? 123 + k : i % 3 == 1 ? -20 * k : 5;
            assert_int_equal(m.u.samples.raw[s], expect);
        }
    }
    assert_true(fabs(c.t[0] - 0.01) < 1e-12); /* time of the frame's last sample */
    long ns, nsf, nst, ncl;
    sim_framer_counts(fr, &ns, &nsf, &nst, &ncl);
    assert_int_equal(ns, 7);
    assert_int_equal(nsf, 12);
    assert_int_equal(nst, 0);
    sim_framer_free(fr);
}

/* CAN FD, 20 samples per frame, 100 samples at 100 Hz: 5 frames per node, then one status
 * frame per node with counter 100, rate code 5 (100 Hz) and the clip flag on node 2 only,
 * whose sample 50 saturated at +(2^23 - 1); the temperatures set just before the sample that
 * completes the second (status due then, not before), "unknown" for a node never set. */
static void test_fd_status_clip(void **state)
{
    (void)state;
    struct sim_framer_params p;
    sim_framer_params_default(&p);
    p.per_frame = 20;
    struct cap c = {0};
    struct sim_framer *fr = NULL;
    assert_int_equal(sim_framer_new(&p, capture, &c, &fr), 0);
    for (int k = 0; k < 100; k++) {
        double acc[3] = {1e-4, k == 50 ? 1000.0 : 0.0, -1e-4};
        assert_int_equal(sim_framer_status_due(fr), k == 99);
        if (k == 99) {
            assert_int_equal(sim_framer_set_temp(fr, 0, 1234), 0);
            assert_int_equal(sim_framer_set_temp(fr, 1, -525), 0);
        }
        assert_true(sim_framer_push(fr, acc, k * 0.01) >= 0);
    }
    assert_int_equal(sim_framer_set_temp(fr, 3, 0), -EINVAL);
    assert_int_equal(c.n, 18);
    struct drv_proto_ids ids;
    drv_proto_ids_default(&ids);
    for (int i = 0; i < 18; i++) {
        struct drv_proto_msg m;
        assert_int_equal(drv_proto_decode(&ids, &c.f[i], &m), 0);
        if (i < 15) {
            assert_int_equal(m.kind, DRV_PROTO_KIND_SAMPLES);
            assert_true(m.u.samples.fd);
            assert_int_equal(m.u.samples.n, 20);
            assert_int_equal(m.u.samples.index, 20 * (i / 3));
            if (i == 7) /* node 2, frame 2: samples 40..59, sample 50 clipped */
                assert_int_equal(m.u.samples.raw[10], DRV_PROTO_RAW_MAX);
        } else {
            assert_int_equal(m.kind, DRV_PROTO_KIND_STATUS);
            assert_int_equal(m.u.status.node, i - 14);
            assert_int_equal(m.u.status.counter, 100);
            assert_int_equal(m.u.status.rate_code, 5);
            assert_int_equal(m.u.status.flags, i == 16 ? DRV_PROTO_ST_CLIP : 0);
            assert_int_equal(m.u.status.temp_centi, i == 15   ? 1234
                                                    : i == 16 ? -525
                                                              : DRV_PROTO_TEMP_UNKNOWN);
        }
    }
    long ncl;
    sim_framer_counts(fr, NULL, NULL, NULL, &ncl);
    assert_int_equal(ncl, 1);
    sim_framer_free(fr);
}

/* Bad parameters. */
static void test_bad_params(void **state)
{
    (void)state;
    struct sim_framer_params p;
    sim_framer_params_default(&p);
    struct cap c = {0};
    struct sim_framer *fr = NULL;
    p.per_frame = 7; /* not an FD count */
    assert_int_equal(sim_framer_new(&p, capture, &c, &fr), -EINVAL);
    sim_framer_params_default(&p);
    p.fs = 123; /* no rate code */
    assert_int_equal(sim_framer_new(&p, capture, &c, &fr), -EINVAL);
    sim_framer_params_default(&p);
    p.scale = 0;
    assert_int_equal(sim_framer_new(&p, capture, &c, &fr), -EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_classic_odd),
        cmocka_unit_test(test_fd_status_clip),
        cmocka_unit_test(test_bad_params),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
