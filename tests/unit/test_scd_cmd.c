/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Tests of the command rate limit and the log summary of a command body (daemon/lib/scd_cmd.h).
 * Expectations from the documented numbers: a full bucket of SCD_CMD_BURST (10) commands, one
 * command back every 60000 / SCD_CMD_PER_MINUTE = 6000 ms; one rebaseline per 600 s; summaries
 * of at most SCD_CMD_EXCERPT_MAX (120) characters of the body, escaped, on one line. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "daemon/lib/scd_cmd.h"

/* A burst of 1000 at one instant: the first 10 pass, the rest are refused. */
static void test_burst(void **state)
{
    (void)state;
    struct scd_cmd_limit l;
    scd_cmd_limit_init(&l, 5000);
    int ok = 0;
    for (int i = 0; i < 1000; i++)
        ok += scd_cmd_limit_take(&l, 5000) == 0;
    assert_int_equal(ok, 10);
    assert_int_equal(scd_cmd_limit_take(&l, 5000), -EBUSY);
}

/* After the burst: one more per 6000 ms, never more than 10 banked. */
static void test_refill(void **state)
{
    (void)state;
    struct scd_cmd_limit l;
    scd_cmd_limit_init(&l, 0);
    for (int i = 0; i < 10; i++)
        assert_int_equal(scd_cmd_limit_take(&l, 0), 0);
    assert_int_equal(scd_cmd_limit_take(&l, 5999), -EBUSY);
    assert_int_equal(scd_cmd_limit_take(&l, 6000), 0);
    assert_int_equal(scd_cmd_limit_take(&l, 6000), -EBUSY);
    /* a steady 1000 commands over 10 minutes (one every 600 ms): 10 + 600000 / 6000 = 110 pass
     * (the burst, then one per 6 s), within one */
    int ok = 0;
    for (int i = 1; i <= 1000; i++)
        ok += scd_cmd_limit_take(&l, 6000 + (uint64_t)i * 600) == 0;
    assert_in_range(ok, 99, 101);
    /* an hour idle refills 10, not 600 */
    uint64_t t = 10000000;
    ok = 0;
    for (int i = 0; i < 50; i++)
        ok += scd_cmd_limit_take(&l, t) == 0;
    assert_int_equal(ok, 10);
}

static void test_rebaseline_interval(void **state)
{
    (void)state;
    struct scd_cmd_limit l;
    scd_cmd_limit_init(&l, 0);
    assert_int_equal(scd_cmd_limit_rebaseline(&l, 1000), 0);
    assert_int_equal(scd_cmd_limit_rebaseline(&l, 1000), -EAGAIN);
    assert_int_equal(scd_cmd_limit_rebaseline(&l, 1000 + 599999), -EAGAIN);
    assert_int_equal(scd_cmd_limit_rebaseline(&l, 1000 + 600000), 0);
    assert_int_equal(scd_cmd_limit_rebaseline(&l, 1000 + 600001), -EAGAIN);
}

static void test_summary_short(void **state)
{
    (void)state;
    char buf[SCD_CMD_SUMMARY_SIZE];
    const char *b = "{\"reason\":\"repair\"}";
    size_t n = scd_cmd_summary(b, strlen(b), buf, sizeof(buf));
    assert_string_equal(buf, "{\"reason\":\"repair\"} (19 bytes)");
    assert_int_equal(n, strlen(buf));
}

/* Newlines, CR, tab, backslash, DEL, a NUL and UTF-8 bytes: each escaped, one line. */
static void test_summary_escapes(void **state)
{
    (void)state;
    char buf[SCD_CMD_SUMMARY_SIZE];
    static const char b[] = "{\"a\":\n\"x\\\"y\"\r\t}\x7f\0\xc3\xa9";
    scd_cmd_summary(b, sizeof(b) - 1, buf, sizeof(buf));
    assert_string_equal(buf, "{\"a\":\\n\"x\\\\\"y\"\\r\\t}\\x7f\\x00\\xc3\\xa9 (19 bytes)");
    assert_null(strpbrk(buf, "\n\r\t"));
}

/* A 1 kB body: 120 characters of it, "...", the length; with escapes the cut falls before an
 * escape that would not fit whole. */
static void test_summary_bounded(void **state)
{
    (void)state;
    char body[1024], buf[SCD_CMD_SUMMARY_SIZE], want[200];
    memset(body, 'a', sizeof(body));
    scd_cmd_summary(body, sizeof(body), buf, sizeof(buf));
    memset(want, 'a', 120);
    snprintf(want + 120, sizeof(want) - 120, "... (1024 bytes)");
    assert_string_equal(buf, want);
    memset(body, '\n', sizeof(body)); /* "\n" is 2 characters: 60 of them */
    scd_cmd_summary(body, sizeof(body), buf, sizeof(buf));
    assert_int_equal(strlen(buf), 120 + strlen("... (1024 bytes)"));
    body[0] = 'x';
    memset(body + 1, 0x01, sizeof(body) - 1); /* "x" + 29 x "\x01" = 117; a 30th would be 121 */
    scd_cmd_summary(body, sizeof(body), buf, sizeof(buf));
    assert_int_equal(strlen(buf), 117 + strlen("... (1024 bytes)"));
    /* a short buffer is cut and terminated */
    char small[8];
    assert_int_equal(scd_cmd_summary(body, sizeof(body), small, sizeof(small)), 7);
    assert_int_equal(strlen(small), 7);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_burst),
        cmocka_unit_test(test_refill),
        cmocka_unit_test(test_rebaseline_interval),
        cmocka_unit_test(test_summary_short),
        cmocka_unit_test(test_summary_escapes),
        cmocka_unit_test(test_summary_bounded),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
