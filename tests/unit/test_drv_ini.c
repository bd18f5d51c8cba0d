/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Unit tests of the INI readers' shared pieces (drivers/drv_ini).
 *
 * Independent expectations: the lines and messages below are written by hand from the rules in
 * drv_ini.h (what a reader of the file should see); comparisons are exact.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "drivers/drv_ini.h"

static void expect_line(const char **pos, unsigned *lineno, const char *want)
{
    size_t len = 12345;
    const char *s = drv_ini_next_line(pos, lineno, &len);
    assert_non_null(s);
    assert_int_equal(len, strlen(want));
    assert_memory_equal(s, want, len);
}

static void test_next_line(void **state)
{
    (void)state;
    const char *text = "[a]\r\nk = 1\n\n  x\r\r\nlast";
    const char *pos = text;
    unsigned lineno = 0;
    expect_line(&pos, &lineno, "[a]");
    assert_int_equal(lineno, 1);
    expect_line(&pos, &lineno, "k = 1");
    expect_line(&pos, &lineno, "");
    expect_line(&pos, &lineno, "  x\r"); /* only the one CR before the '\n' */
    expect_line(&pos, &lineno, "last");  /* no '\n' at the end */
    assert_int_equal(lineno, 5);
    assert_ptr_equal(pos, text + strlen(text));
    size_t len = 777;
    assert_null(drv_ini_next_line(&pos, &lineno, &len));
    assert_int_equal(len, 777);
    assert_int_equal(lineno, 5);

    const char *empty = "", *p = empty;
    assert_null(drv_ini_next_line(&p, &lineno, &len));
    assert_ptr_equal(p, empty);
    const char *nl = "\n", *q = nl;
    expect_line(&q, &lineno, "");
    assert_int_equal(lineno, 6);
    assert_null(drv_ini_next_line(&q, &lineno, &len));
}

static void test_format_error(void **state)
{
    (void)state;
    char err[128];
    drv_ini_format_error(err, sizeof(err), "b.ini", 4, "pier", "ei_nm2", "0 out of range");
    assert_string_equal(err, "b.ini:4: [pier] ei_nm2: 0 out of range");
    drv_ini_format_error(err, sizeof(err), "b.ini", 7, "pier", NULL, "given twice");
    assert_string_equal(err, "b.ini:7: [pier]: given twice");
    drv_ini_format_error(err, sizeof(err), "b.ini", 2, NULL, "k", "key outside any section");
    assert_string_equal(err, "b.ini:2: k: key outside any section");
    drv_ini_format_error(err, sizeof(err), "b.ini", 9, NULL, NULL, "line too long");
    assert_string_equal(err, "b.ini:9: line too long");
    drv_ini_format_error(err, sizeof(err), "b.ini", 0, "mqtt", "port", "needs tls");
    assert_string_equal(err, "b.ini: [mqtt] port: needs tls");
    drv_ini_format_error(err, sizeof(err), NULL, 3, "mqtt", "port", "needs tls");
    assert_string_equal(err, "[mqtt] port: needs tls");
    drv_ini_format_error(err, sizeof(err), NULL, 0, NULL, NULL, "bad");
    assert_string_equal(err, "bad");

    char small[8];
    drv_ini_format_error(small, sizeof(small), "b.ini", 4, "pier", "ei_nm2", "x");
    assert_string_equal(small, "b.ini:4"); /* cut to fit, terminated */
    memset(small, 'z', sizeof(small));
    drv_ini_format_error(small, 0, "b.ini", 4, NULL, NULL, "x");
    assert_int_equal(small[0], 'z');                             /* errlen 0: nothing written */
    drv_ini_format_error(NULL, 16, "b.ini", 4, NULL, NULL, "x"); /* no buffer: no crash */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_next_line),
        cmocka_unit_test(test_format_error),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
