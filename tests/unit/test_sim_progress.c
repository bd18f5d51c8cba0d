/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The progress line: when one is due, and its numbers (percent, simulated time, rate, ETA)
 * against hand-computed values. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <string.h>

#include "sim/sim_progress.h"

/* 86400 s job started at clock 100 s. At 102 s, 3600 s done: 4.2 %, x 1800 real time, elapsed
 * 2 s, remaining 82800 s / 1800 = 46 s. */
static void test_numbers(void **state)
{
    (void)state;
    struct sim_progress p;
    char buf[SIM_PROGRESS_LINE_MAX];
    sim_progress_start(&p, 86400, 100);
    int n = sim_progress_line(&p, 3600, 102, buf, sizeof(buf));
    assert_int_equal(n, (int)strlen(buf));
    assert_string_equal(buf, "  4.2 %   3600.0 / 86400.0 s  x 1800 real time  elapsed 0:00:02  "
                             "ETA 0:00:46");
    /* 1 h 1 min 1 s left at x 2.5: elapsed 1000 s, done 2500 s of 2500 + 9152.5 */
    sim_progress_start(&p, 11652.5, 0);
    n = sim_progress_line(&p, 2500, 1000, buf, sizeof(buf));
    assert_true(n > 0);
    assert_non_null(strstr(buf, " 21.5 %"));
    assert_non_null(strstr(buf, "x 2.50 real time"));
    assert_non_null(strstr(buf, "elapsed 0:16:40"));
    assert_non_null(strstr(buf, "ETA 1:01:01"));
    /* nothing done yet: no rate, no ETA */
    sim_progress_start(&p, 10, 0);
    n = sim_progress_line(&p, 0, 1, buf, sizeof(buf));
    assert_true(n > 0);
    assert_non_null(strstr(buf, "x - real time"));
    assert_non_null(strstr(buf, "ETA --:--:--"));
}

/* At most one line per interval; the first one interval after the start; the 100 % line once,
 * whenever it comes; a line shorter than an earlier one is padded to its length. */
static void test_due(void **state)
{
    (void)state;
    struct sim_progress p;
    char buf[SIM_PROGRESS_LINE_MAX];
    sim_progress_start(&p, 1000, 0);
    assert_int_equal(sim_progress_line(&p, 10, 0.1, buf, sizeof(buf)), 0);
    int n1 = sim_progress_line(&p, 20, 0.3, buf, sizeof(buf));
    assert_true(n1 > 0);
    assert_int_equal(sim_progress_line(&p, 30, 0.5, buf, sizeof(buf)), 0);
    assert_true(sim_progress_line(&p, 40, 0.56, buf, sizeof(buf)) > 0);
    int n = sim_progress_line(&p, 1000, 0.6, buf, sizeof(buf));
    assert_true(n >= n1);
    assert_non_null(strstr(buf, "100.0 %"));
    assert_non_null(strstr(buf, "1000.0 / 1000.0 s"));
    assert_non_null(strstr(buf, "ETA 0:00:00"));
    assert_int_equal(sim_progress_line(&p, 1000, 5, buf, sizeof(buf)), 0);
    assert_int_equal(p.lines, 3);

    /* x 25.0 then x 200: ETA 11:06:40 (39 999.6 s) then 0:00:05; the later, shorter line is
     * padded to the first one's length */
    sim_progress_start(&p, 1e6, 0);
    n1 = sim_progress_line(&p, 10, 0.4, buf, sizeof(buf));
    assert_non_null(strstr(buf, "x 25.0 real time  elapsed 0:00:00  ETA 11:06:40"));
    n = sim_progress_line(&p, 999000, 4995, buf, sizeof(buf));
    assert_non_null(strstr(buf, "x 200 real time  elapsed 1:23:15  ETA 0:00:05 "));
    assert_int_equal(n, n1);
    assert_int_equal(buf[n - 1], ' ');

    /* a job shorter than one interval prints nothing, not even 100 % */
    sim_progress_start(&p, 10, 0);
    assert_int_equal(sim_progress_line(&p, 10, 0.1, buf, sizeof(buf)), 0);
    assert_int_equal(p.lines, 0);
}

static void test_bad(void **state)
{
    (void)state;
    struct sim_progress p;
    char buf[8];
    sim_progress_start(&p, 0, 0);
    assert_int_equal(sim_progress_line(&p, 1, 1, buf, sizeof(buf)), -EINVAL);
    sim_progress_start(&p, 100, 0);
    assert_int_equal(sim_progress_line(&p, 1, 1, NULL, 8), -EINVAL);
    /* a short buffer truncates, terminated */
    int n = sim_progress_line(&p, 50, 1, buf, sizeof(buf));
    assert_int_equal(n, 7);
    assert_string_equal(buf, " 50.0 %");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_numbers),
        cmocka_unit_test(test_due),
        cmocka_unit_test(test_bad),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
