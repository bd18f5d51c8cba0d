/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Aligner/segmenter tests. The expectation is the input itself: every stored sample must come
 * out bit-identical at its place, missing ones as NaN, and interpolated gaps of a linear ramp must
 * equal the ramp (linear interpolation is exact on a line, so the tolerance is 1e-12 relative,
 * the rounding of one multiply-add). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <string.h>

#include "daemon/lib/scd_align.h"

#define LEN    100
#define NCH    3
#define MAXSEG 16

struct got {
    unsigned n;
    struct scd_segment seg[MAXSEG];
    double x[MAXSEG][LEN * NCH];
};

static void collect(void *ctx, const struct scd_segment *s)
{
    struct got *g = ctx;
    assert_true(g->n < MAXSEG);
    g->seg[g->n] = *s;
    memcpy(g->x[g->n], s->x, sizeof(double) * LEN * NCH);
    g->seg[g->n].x = g->x[g->n];
    g->n++;
}

/* The signal of channel ch at sample j: distinct for every (ch, j), exactly representable. */
static double sig(unsigned ch, uint64_t j)
{
    return (double)ch * 1e6 + (double)j;
}

static struct scd_align *mk(struct got *g, uint32_t max_lag, uint32_t max_interp, double minf)
{
    struct scd_align_params p = {
        .nch = NCH,
        .seg_len = LEN,
        .seg_per_window = 4,
        .max_lag = max_lag,
        .max_interp = max_interp,
        .min_valid_fraction = minf,
        .on_segment = collect,
        .ctx = g,
    };
    struct scd_align *a = NULL;
    assert_int_equal(scd_align_new(&p, &a), 0);
    return a;
}

/* Feed channel ch samples [from, to) in frames of 2 (as classic CAN frames carry them). */
static void feed(struct scd_align *a, unsigned ch, uint64_t from, uint64_t to)
{
    for (uint64_t j = from; j < to; j += 2) {
        double v[2] = {sig(ch, j), sig(ch, j + 1)};
        unsigned n = (j + 1 < to) ? 2 : 1;
        assert_true(scd_align_put(a, ch, j, v, n) >= 0);
    }
}

/* Feed the channels in mask [from, to) interleaved in chunks of 10 samples, as nodes on one
 * bus deliver them. */
static void feed_all(struct scd_align *a, unsigned mask, uint64_t from, uint64_t to)
{
    for (uint64_t t = from; t < to; t += 10)
        for (unsigned ch = 0; ch < NCH; ch++)
            if (mask & (1u << ch))
                feed(a, ch, t, t + 10 < to ? t + 10 : to);
}

static void test_in_order_exact(void **state)
{
    (void)state;
    static struct got g;
    memset(&g, 0, sizeof(g));
    struct scd_align *a = mk(&g, 50, 0, 0.9);
    /* channels interleaved with up to 30 samples of skew, as separate nodes would be */
    for (uint64_t t = 0; t < 250; t += 10) {
        feed(a, 0, t, t + 10);
        if (t >= 20)
            feed(a, 1, t - 20, t - 10);
        if (t >= 30)
            feed(a, 2, t - 30, t - 20);
    }
    feed(a, 1, 230, 250);
    feed(a, 2, 220, 250);
    assert_int_equal(g.n, 2); /* segments 0 and 1 complete; 2 is half full */
    for (unsigned s = 0; s < 2; s++) {
        assert_int_equal(g.seg[s].index, s);
        assert_int_equal(g.seg[s].start, s * LEN);
        assert_true(g.seg[s].valid);
        assert_false(g.seg[s].forced);
        for (unsigned i = 0; i < LEN; i++)
            for (unsigned ch = 0; ch < NCH; ch++)
                assert_true(g.x[s][i * NCH + ch] == sig(ch, s * LEN + i));
    }
    assert_int_equal(scd_align_flush(a), 1);
    assert_int_equal(g.n, 3);
    assert_true(g.seg[2].forced);
    assert_false(g.seg[2].valid); /* 50 of 100 samples < 0.9 */
    assert_int_equal(g.seg[2].n_missing[0], 50);
    assert_true(fabs(g.seg[2].valid_fraction[1] - 0.5) < 1e-15);
    struct scd_align_stats st;
    scd_align_get_stats(a, &st);
    assert_int_equal(st.samples, 750);
    assert_int_equal(st.segments, 3);
    assert_int_equal(st.invalid, 1);
    scd_align_free(a);
}

static void test_window_numbering(void **state)
{
    (void)state;
    static struct got g;
    memset(&g, 0, sizeof(g));
    struct scd_align *a = mk(&g, 50, 0, 0.9);
    /* start at sample 530: segment 5 (window 1, position 1) is partial */
    feed_all(a, 7, 530, 790);
    assert_int_equal(g.n, 2); /* 5 (partial but complete up to its end) and 6; 7 is open */
    assert_int_equal(g.seg[0].index, 5);
    assert_int_equal(g.seg[0].window, 1);
    assert_int_equal(g.seg[0].pos, 1);
    assert_int_equal(g.seg[0].n_missing[2], 30);
    assert_false(g.seg[0].valid);
    assert_int_equal(g.seg[1].window, 1);
    assert_int_equal(g.seg[1].pos, 2);
    assert_true(g.seg[1].valid);
    scd_align_free(a);
}

static void test_interpolation(void **state)
{
    (void)state;
    static struct got g;
    memset(&g, 0, sizeof(g));
    struct scd_align *a = mk(&g, 50, 5, 0.9);
    feed(a, 0, 0, 100);
    feed(a, 1, 0, 40);
    feed(a, 1, 43, 100); /* gap of 3: filled */
    feed(a, 2, 0, 40);
    feed(a, 2, 50, 100); /* gap of 10: left missing, still 90 % valid */
    assert_int_equal(g.n, 1);
    const struct scd_segment *s = &g.seg[0];
    assert_int_equal(s->n_missing[1], 3);
    assert_int_equal(s->n_interp[1], 3);
    for (unsigned i = 40; i < 43; i++)
        assert_true(fabs(g.x[0][i * NCH + 1] - sig(1, i)) <= 1e-12 * sig(1, i));
    assert_int_equal(s->n_missing[2], 10);
    assert_int_equal(s->n_interp[2], 0);
    for (unsigned i = 40; i < 50; i++)
        assert_true(isnan(g.x[0][i * NCH + 2]));
    assert_true(s->valid); /* 0.9 >= 0.9 */
    scd_align_free(a);
}

static void test_node_stops(void **state)
{
    (void)state;
    static struct got g;
    memset(&g, 0, sizeof(g));
    struct scd_align *a = mk(&g, 50, 0, 0.9);
    feed_all(a, 7, 0, 60); /* node 3 stops at 60 */
    feed_all(a, 3, 60, 160);
    /* segment 0 closes once ch 0/1 are 50 past its end (index 150) */
    assert_int_equal(g.n, 1);
    assert_true(g.seg[0].forced);
    assert_false(g.seg[0].valid);
    assert_int_equal(g.seg[0].n_missing[2], 40);
    /* its late samples are dropped and counted */
    feed(a, 2, 60, 100);
    struct scd_align_stats st;
    scd_align_get_stats(a, &st);
    assert_int_equal(st.late, 40);
    /* a duplicate of an open segment's sample is counted, not stored */
    double v = 1.0;
    assert_int_equal(scd_align_put(a, 0, 120, &v, 1), 0);
    scd_align_get_stats(a, &st);
    assert_int_equal(st.dup, 1);
    assert_true(g.n >= 1);
    scd_align_free(a);
}

static void test_forward_jump(void **state)
{
    (void)state;
    static struct got g;
    memset(&g, 0, sizeof(g));
    struct scd_align *a = mk(&g, 50, 0, 0.9);
    feed_all(a, 7, 0, 120);
    assert_int_equal(g.n, 1);
    /* all nodes jump 100 segments ahead: segment 1 is closed as it is, the empty ones between
     * are not delivered, and the timeline goes on at segment 100 */
    feed_all(a, 7, 10000, 10100);
    assert_int_equal(g.n, 3);
    assert_int_equal(g.seg[1].index, 1);
    assert_true(g.seg[1].forced);
    assert_int_equal(g.seg[2].index, 100);
    assert_true(g.seg[2].valid);
    struct scd_align_stats st;
    scd_align_get_stats(a, &st);
    assert_int_equal(st.jumps, 1);
    scd_align_free(a);
}

/* hold: a segment complete on every channel stays open until every channel is hold samples past
 * its end, so that samples arriving late (a frame overtaken by 26 later ones) are placed, bit
 * exact; without hold the same late samples find the segment closed and are dropped. */
static void test_hold_places_late(void **state)
{
    (void)state;
    for (int with_hold = 0; with_hold < 2; with_hold++) {
        static struct got g;
        memset(&g, 0, sizeof(g));
        struct scd_align_params p = {
            .nch = NCH,
            .seg_len = LEN,
            .seg_per_window = 4,
            .max_lag = 50,
            .hold = with_hold ? 30 : 0,
            .min_valid_fraction = 1.0,
            .on_segment = collect,
            .ctx = &g,
        };
        struct scd_align *a = NULL;
        assert_int_equal(scd_align_new(&p, &a), 0);
        /* channel 1's samples 98, 99 (the last frame of segment 0) come after 100..125 */
        feed_all(a, 5, 0, 130);
        feed(a, 1, 0, 98);
        feed(a, 1, 100, 126);
        assert_int_equal(g.n, with_hold ? 0 : 1); /* complete on every channel at 126 */
        feed(a, 1, 98, 100);
        feed(a, 1, 126, 130);
        assert_int_equal(g.n, 1); /* with hold: closes at 130 = end + 30 */
        struct scd_align_stats st;
        scd_align_get_stats(a, &st);
        assert_int_equal(st.late, with_hold ? 0 : 2);
        assert_false(g.seg[0].forced);
        assert_int_equal(g.seg[0].valid, with_hold);
        assert_int_equal(g.seg[0].n_missing[1], with_hold ? 0 : 2);
        if (with_hold)
            for (unsigned i = 0; i < LEN; i++)
                assert_true(g.x[0][i * NCH + 1] == sig(1, i));
        scd_align_free(a);
    }
}

static void test_bad_params(void **state)
{
    (void)state;
    struct got g;
    struct scd_align_params p = {
        .nch = 0, .seg_len = 100, .seg_per_window = 1, .on_segment = collect, .ctx = &g};
    struct scd_align *a = NULL;
    assert_int_equal(scd_align_new(&p, &a), -EINVAL);
    p.nch = SCD_ALIGN_MAX_CH + 1;
    assert_int_equal(scd_align_new(&p, &a), -EINVAL);
    p.nch = 3;
    p.min_valid_fraction = 1.5;
    assert_int_equal(scd_align_new(&p, &a), -EINVAL);
    p.min_valid_fraction = NAN;
    assert_int_equal(scd_align_new(&p, &a), -EINVAL);
    p.min_valid_fraction = 0.5;
    assert_int_equal(scd_align_new(&p, &a), 0);
    double v = 0;
    assert_int_equal(scd_align_put(a, 3, 0, &v, 1), -EINVAL);
    assert_null(scd_align_free(a));
    assert_null(scd_align_free(NULL));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_in_order_exact),   cmocka_unit_test(test_window_numbering),
        cmocka_unit_test(test_interpolation),    cmocka_unit_test(test_node_stops),
        cmocka_unit_test(test_forward_jump),     cmocka_unit_test(test_bad_params),
        cmocka_unit_test(test_hold_places_late),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
