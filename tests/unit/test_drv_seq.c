/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Unit tests of the per-node sequence unwrap and classifier (drivers/drv_seq).
 *
 * Independent expectation: every expected 64-bit index, gap size and class below is worked out
 * by hand from the frame sequence (index arithmetic on the sender's side, before truncation to
 * 16 or 32 bits), not computed by the classifier. Integers: exact, zero tolerance.
 */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "drivers/drv_seq.h"

static struct drv_seq fresh(void)
{
    struct drv_seq s;
    struct drv_seq_params p;
    drv_seq_params_default(&p);
    assert_int_equal(drv_seq_init(&s, &p), 0);
    return s;
}

/* Feed a classic frame whose sender-side 64-bit index is full; check class and unwrapped index. */
static struct drv_seq_result classic(struct drv_seq *s, uint64_t full, enum drv_seq_class want,
                                     uint64_t want_index)
{
    struct drv_seq_result r;
    assert_int_equal(drv_seq_sample(s, (uint32_t)(full & 0xFFFF), 16, 2, &r), 0);
    assert_string_equal(drv_seq_class_name(r.cls), drv_seq_class_name(want));
    assert_int_equal(r.index, want_index);
    return r;
}

static struct drv_seq_result fd(struct drv_seq *s, uint64_t full, unsigned n,
                                enum drv_seq_class want, uint64_t want_index)
{
    struct drv_seq_result r;
    assert_int_equal(drv_seq_sample(s, (uint32_t)full, 32, n, &r), 0);
    assert_string_equal(drv_seq_class_name(r.cls), drv_seq_class_name(want));
    assert_int_equal(r.index, want_index);
    return r;
}

static struct drv_seq_result status(struct drv_seq *s, uint64_t full, enum drv_seq_class want,
                                    uint64_t want_index)
{
    struct drv_seq_result r;
    assert_int_equal(drv_seq_status(s, (uint32_t)full, &r), 0);
    assert_string_equal(drv_seq_class_name(r.cls), drv_seq_class_name(want));
    assert_int_equal(r.index, want_index);
    return r;
}

/* In order across the 16-bit wrap 65535 -> 0: indices keep counting up. */
static void test_wrap16(void **state)
{
    (void)state;
    struct drv_seq s = fresh();
    classic(&s, 65530, DRV_SEQ_FIRST, 65530);
    for (uint64_t i = 65532; i < 65536 + 70000; i += 2)
        classic(&s, i, DRV_SEQ_IN_ORDER, i);
    /* odd start so that one frame holds 65535 and 0 (seq 65535, samples 65535 and 65536) */
    struct drv_seq t = fresh();
    classic(&t, 65533, DRV_SEQ_FIRST, 65533);
    classic(&t, 65535, DRV_SEQ_IN_ORDER, 65535);
    classic(&t, 65537, DRV_SEQ_IN_ORDER, 65537); /* seq 1 */
    assert_int_equal(t.c.cls[DRV_SEQ_IN_ORDER], 2);
    assert_int_equal(t.c.frames, 3);
}

/* In order across the 32-bit wrap (FD frames). */
static void test_wrap32(void **state)
{
    (void)state;
    struct drv_seq s = fresh();
    uint64_t base = 0xFFFFFFF0ull;
    fd(&s, base, 20, DRV_SEQ_FIRST, base);
    fd(&s, base + 20, 20, DRV_SEQ_IN_ORDER, base + 20); /* wire value 4 */
    fd(&s, base + 40, 6, DRV_SEQ_IN_ORDER, base + 40);
    fd(&s, base + 46, 2, DRV_SEQ_IN_ORDER, base + 46);
}

static void test_gap(void **state)
{
    (void)state;
    struct drv_seq s = fresh();
    classic(&s, 100, DRV_SEQ_FIRST, 100);
    classic(&s, 102, DRV_SEQ_IN_ORDER, 102);
    struct drv_seq_result r = classic(&s, 110, DRV_SEQ_GAP, 110); /* 104..109 lost */
    assert_int_equal(r.gap, 6);
    assert_true(r.accept);
    classic(&s, 112, DRV_SEQ_IN_ORDER, 112);
    /* gap across the wrap: 65534 expected... */
    struct drv_seq t = fresh();
    classic(&t, 65530, DRV_SEQ_FIRST, 65530);
    r = classic(&t, 65536 + 10, DRV_SEQ_GAP, 65546); /* seq 10; 65532..65545 lost */
    assert_int_equal(r.gap, 14);
    assert_int_equal(t.c.gap_samples, 14);
    assert_int_equal(t.c.cls[DRV_SEQ_GAP], 1);
}

static void test_duplicate_and_late(void **state)
{
    (void)state;
    struct drv_seq s = fresh();
    classic(&s, 0, DRV_SEQ_FIRST, 0);
    classic(&s, 2, DRV_SEQ_IN_ORDER, 2);
    struct drv_seq_result r = classic(&s, 2, DRV_SEQ_DUPLICATE, 2);
    assert_false(r.accept);
    classic(&s, 0, DRV_SEQ_DUPLICATE, 0); /* an older frame repeated */
    r = classic(&s, 6, DRV_SEQ_GAP, 6);   /* 4, 5 missing ... */
    assert_int_equal(r.gap, 2);
    r = classic(&s, 4, DRV_SEQ_LATE, 4); /* ... and arrive after 6: late, dropped */
    assert_false(r.accept);
    classic(&s, 8, DRV_SEQ_IN_ORDER, 8); /* the late frame did not move the expectation */
    /* late across the wrap: expected 65540, frame 65534 (seq 65534) */
    struct drv_seq t = fresh();
    classic(&t, 65530, DRV_SEQ_FIRST, 65530);
    classic(&t, 65538, DRV_SEQ_GAP, 65538);
    classic(&t, 65534, DRV_SEQ_LATE, 65534);
    classic(&t, 65538, DRV_SEQ_DUPLICATE, 65538);
    assert_int_equal(t.c.cls[DRV_SEQ_LATE], 1);
    assert_int_equal(t.c.cls[DRV_SEQ_DUPLICATE], 1);
    assert_int_equal(s.c.cls[DRV_SEQ_DUPLICATE], 2);
    assert_int_equal(s.c.cls[DRV_SEQ_LATE], 1);
    assert_int_equal(s.c.frames, 7);
}

/* With a late horizon a frame overtaken by later ones is placed (accepted) when at most that far
 * behind the expectation, dropped beyond it; a repeat of a placed frame is a duplicate; the
 * expectation does not move. Horizon 40 samples: 20 frames of 2. */
static void test_late_placed(void **state)
{
    (void)state;
    struct drv_seq s;
    struct drv_seq_params p;
    drv_seq_params_default(&p);
    p.late_horizon = 40;
    assert_int_equal(drv_seq_init(&s, &p), 0);
    classic(&s, 0, DRV_SEQ_FIRST, 0);
    struct drv_seq_result r = classic(&s, 4, DRV_SEQ_GAP, 4); /* 2, 3 missing */
    assert_int_equal(r.gap, 2);
    for (uint64_t j = 6; j < 40; j += 2)
        classic(&s, j, DRV_SEQ_IN_ORDER, j);
    r = classic(&s, 2, DRV_SEQ_LATE, 2); /* expected 40: 38 behind, within 40 */
    assert_true(r.accept);
    r = classic(&s, 2, DRV_SEQ_DUPLICATE, 2); /* the same frame again */
    assert_false(r.accept);
    classic(&s, 40, DRV_SEQ_IN_ORDER, 40); /* expectation unchanged */
    r = classic(&s, 44, DRV_SEQ_GAP, 44);  /* 42, 43 missing */
    for (uint64_t j = 46; j < 90; j += 2)
        classic(&s, j, DRV_SEQ_IN_ORDER, j);
    r = classic(&s, 42, DRV_SEQ_LATE, 42); /* expected 90: 48 behind, beyond 40 */
    assert_false(r.accept);
    assert_int_equal(s.c.cls[DRV_SEQ_LATE], 2);
    assert_int_equal(s.c.late_placed, 1);
    assert_int_equal(s.c.gap_samples, 4);
    /* the horizon may not exceed the late window */
    p.late_horizon = p.late_window + 1;
    assert_int_equal(drv_seq_init(&s, &p), -EINVAL);
}

/* An FD index that jumps back by more than the late window is a reboot. */
static void test_reboot_fd(void **state)
{
    (void)state;
    struct drv_seq s = fresh();
    fd(&s, 100000, 20, DRV_SEQ_FIRST, 100000);
    fd(&s, 100020, 20, DRV_SEQ_IN_ORDER, 100020);
    fd(&s, 100040 - DRV_SEQ_LATE_WINDOW_DEFAULT, 20, DRV_SEQ_LATE, 100040 - 1024); /* edge */
    struct drv_seq_result r = fd(&s, 100039 - 1024, 20, DRV_SEQ_REBOOT, 100039 - 1024);
    assert_true(r.accept);
    struct drv_seq t = fresh();
    fd(&t, 100000, 20, DRV_SEQ_FIRST, 100000);
    fd(&t, 0, 20, DRV_SEQ_REBOOT, 0);
    fd(&t, 20, 20, DRV_SEQ_IN_ORDER, 20);
    assert_int_equal(t.c.reboots, 1);
    /* status after the frame-seen reboot: consistent, not a second reboot */
    status(&t, 45, DRV_SEQ_FIRST, 45);
    assert_int_equal(t.c.reboots, 1);
}

/* A status counter that jumps backwards is a reboot; the next frame restarts near it. */
static void test_reboot_status(void **state)
{
    (void)state;
    struct drv_seq s = fresh();
    status(&s, 50000, DRV_SEQ_FIRST, 50000);
    classic(&s, 50000, DRV_SEQ_FIRST, 50000);
    for (uint64_t i = 50002; i < 50200; i += 2)
        classic(&s, i, DRV_SEQ_IN_ORDER, i);
    status(&s, 50201, DRV_SEQ_IN_ORDER, 50201);
    status(&s, 5, DRV_SEQ_REBOOT, 5);
    classic(&s, 4, DRV_SEQ_FIRST, 4);
    classic(&s, 6, DRV_SEQ_IN_ORDER, 6);
    assert_int_equal(s.c.reboots, 1);
    assert_int_equal(s.c.status_cls[DRV_SEQ_REBOOT], 1);
    assert_int_equal(s.c.status, 3);
    /* a status slightly behind (reordered) is not a reboot */
    status(&s, 7, DRV_SEQ_IN_ORDER, 7);
    status(&s, 3, DRV_SEQ_IN_ORDER, 3);
    assert_int_equal(s.c.reboots, 1);
}

/* Classic nodes: a reboot to 0 from 50200 is 15336 forward mod 2^16, so the frame alone looks
 * like a gap (documented); the next status frame reports the backward jump. A jump back by more
 * than the late window but less than 32768 is a reboot at once, and the next status frame
 * neither counts it again nor moves the indices (shift 0). */
static void test_reboot_classic(void **state)
{
    (void)state;
    struct drv_seq s = fresh();
    status(&s, 50000, DRV_SEQ_FIRST, 50000);
    classic(&s, 50000, DRV_SEQ_FIRST, 50000);
    for (uint64_t i = 50002; i < 50200; i += 2)
        classic(&s, i, DRV_SEQ_IN_ORDER, i);
    struct drv_seq_result r = classic(&s, 65536, DRV_SEQ_GAP, 65536); /* really index 0 */
    assert_int_equal(r.gap, 65536 - 50200);
    status(&s, 3, DRV_SEQ_REBOOT, 3);
    classic(&s, 2, DRV_SEQ_FIRST, 2);
    assert_int_equal(s.c.reboots, 1);

    struct drv_seq t = fresh();
    status(&t, 50000, DRV_SEQ_FIRST, 50000);
    classic(&t, 50000, DRV_SEQ_FIRST, 50000);
    for (uint64_t i = 50002; i < 50200; i += 2)
        classic(&t, i, DRV_SEQ_IN_ORDER, i);
    classic(&t, 48200, DRV_SEQ_REBOOT, 48200);
    classic(&t, 48202, DRV_SEQ_IN_ORDER, 48202);
    r = status(&t, 48205, DRV_SEQ_IN_ORDER, 48205);
    assert_int_equal(r.shift, 0);
    classic(&t, 48204, DRV_SEQ_IN_ORDER, 48204);
    assert_int_equal(t.c.reboots, 1);
}

/* Long loss (200000 samples > 2^16) on a classic node: the status counter resynchronises the
 * unwrap, so the gap is measured correctly. */
static void test_status_resync(void **state)
{
    (void)state;
    struct drv_seq s = fresh();
    status(&s, 1000000, DRV_SEQ_FIRST, 1000000);
    classic(&s, 999998, DRV_SEQ_FIRST, 999998); /* seq 16958, unwrapped near the counter */
    classic(&s, 1000000, DRV_SEQ_IN_ORDER, 1000000);
    status(&s, 1200010, DRV_SEQ_IN_ORDER, 1200010);
    struct drv_seq_result r = classic(&s, 1200008, DRV_SEQ_GAP, 1200008);
    assert_int_equal(r.gap, 1200008 - 1000002);
    classic(&s, 1200010, DRV_SEQ_IN_ORDER, 1200010);
    /* status counter across its own 32-bit wrap */
    struct drv_seq t = fresh();
    status(&t, 0xFFFFFF00ull, DRV_SEQ_FIRST, 0xFFFFFF00ull);
    status(&t, 0x100000040ull, DRV_SEQ_IN_ORDER, 0x100000040ull);
    classic(&t, 0x100000040ull, DRV_SEQ_FIRST, 0x100000040ull);
}

/* Frames before the first status: high bits unknown (0); the first status rebases them. */
static void test_rebase(void **state)
{
    (void)state;
    struct drv_seq s = fresh();
    classic(&s, 3ull * 65536 + 100, DRV_SEQ_FIRST, 100);
    classic(&s, 3ull * 65536 + 102, DRV_SEQ_IN_ORDER, 102);
    struct drv_seq_result r = status(&s, 3ull * 65536 + 105, DRV_SEQ_FIRST, 3ull * 65536 + 105);
    assert_int_equal(r.shift, 3ull * 65536);
    classic(&s, 3ull * 65536 + 104, DRV_SEQ_IN_ORDER, 3ull * 65536 + 104);
    classic(&s, 3ull * 65536 + 104, DRV_SEQ_DUPLICATE, 3ull * 65536 + 104);
    classic(&s, 3ull * 65536 + 102, DRV_SEQ_DUPLICATE, 3ull * 65536 + 102); /* history moved too */
    assert_int_equal(s.c.cls[DRV_SEQ_GAP], 0);
    assert_int_equal(s.c.reboots, 0);
}

/* Mixed random-ish stream: counters add up to the frames seen. */
static void test_counters_sum(void **state)
{
    (void)state;
    struct drv_seq s = fresh();
    uint64_t idx = 40000;
    uint32_t x = 12345;
    for (int k = 0; k < 5000; k++) {
        x = x * 1103515245u + 12345u;
        unsigned op = (x >> 16) % 10;
        uint64_t send = idx;
        if (op == 0)
            send = idx + 2ull * ((x >> 8) % 5 + 1); /* jump ahead */
        else if (op == 1 && idx > 10)
            send = idx - 2;
        struct drv_seq_result r;
        assert_int_equal(drv_seq_sample(&s, (uint32_t)(send & 0xFFFF), 16, 2, &r), 0);
        if (r.accept)
            idx = r.index + 2;
    }
    uint64_t sum = 0;
    for (int c = 0; c < DRV_SEQ_N_CLASSES; c++)
        sum += s.c.cls[c];
    assert_int_equal(sum, 5000);
    assert_int_equal(s.c.frames, 5000);
    assert_int_equal(s.c.cls[DRV_SEQ_FIRST], 1);
    assert_int_equal(s.c.reboots, 0);
}

static void test_errors(void **state)
{
    (void)state;
    struct drv_seq s;
    struct drv_seq_params p = {.late_window = 0};
    assert_int_equal(drv_seq_init(&s, &p), -EINVAL);
    p.late_window = 32768;
    assert_int_equal(drv_seq_init(&s, &p), -EINVAL);
    p.late_window = 32767;
    assert_int_equal(drv_seq_init(&s, &p), 0);
    struct drv_seq_result r;
    assert_int_equal(drv_seq_sample(&s, 0, 8, 2, &r), -EINVAL);
    assert_int_equal(drv_seq_sample(&s, 0, 16, 0, &r), -EINVAL);
    assert_int_equal(drv_seq_sample(&s, 70000, 16, 2, &r), -EINVAL);
    assert_int_equal(s.c.frames, 0);
    assert_string_equal(drv_seq_class_name(DRV_SEQ_N_CLASSES), "?");
    assert_string_equal(drv_seq_class_name(DRV_SEQ_GAP), "gap");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wrap16),        cmocka_unit_test(test_wrap32),
        cmocka_unit_test(test_gap),           cmocka_unit_test(test_duplicate_and_late),
        cmocka_unit_test(test_late_placed),   cmocka_unit_test(test_reboot_fd),
        cmocka_unit_test(test_reboot_status), cmocka_unit_test(test_reboot_classic),
        cmocka_unit_test(test_status_resync), cmocka_unit_test(test_rebase),
        cmocka_unit_test(test_counters_sum),  cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
