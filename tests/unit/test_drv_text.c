/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Unit tests of the number and duration parser (drivers/drv_text).
 *
 * Independent expectations: every value below is written by hand from the rules in drv_text.h
 * (what a person types and what it means); doubles that are exact in binary are compared
 * exactly, the others within 1 ulp-scale (1e-15 relative). A German LC_NUMERIC (decimal comma),
 * where the system has it, must not change any result.
 */
#include <errno.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "drivers/drv_text.h"

static void expect_double(const char *s, double want)
{
    double v = -12345.0;
    assert_int_equal(drv_text_double(s, &v), 0);
    assert_true(fabs(v - want) <= 1e-15 * fabs(want));
}

static void expect_double_err(const char *s, int err)
{
    double v = -12345.0;
    assert_int_equal(drv_text_double(s, &v), err);
    assert_true(v == -12345.0); /* untouched on failure */
}

static void test_double(void **state)
{
    (void)state;
    expect_double("3", 3.0);
    expect_double("-0.5", -0.5);
    expect_double("+1e3", 1000.0);
    expect_double(".5", 0.5);
    expect_double("2.", 2.0);
    expect_double("1.5E-3", 1.5e-3);
    expect_double("0e-999", 0.0);
    expect_double("1767225600", 1767225600.0);
    static const char *const bad[] = {"",     " 1",   "1 ",  "1,5",   "0x10",   "0x1p-7", "1e",
                                      "1e+",  "e5",   ".",   "+",     "--1",    "1.2.3",  "1x",
                                      "1\n",  "1e5s", "- 1", "1 e5",  "nan(1)", "1nan",   "infx",
                                      " inf", "in",   "na",  "++inf", "inf "};
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++)
        expect_double_err(bad[i], -EINVAL);
    /* the names of non-finite values: -EDOM, so that a caller can say "not a finite number" */
    static const char *const nonfinite[] = {"inf", "nan",  "Inf",      "-inf",
                                            "NaN", "+NAN", "infinity", "-Infinity"};
    for (size_t i = 0; i < sizeof(nonfinite) / sizeof(nonfinite[0]); i++)
        expect_double_err(nonfinite[i], -EDOM);
    expect_double_err("1e999", -ERANGE);
    expect_double_err("-1e999", -ERANGE);
    expect_double_err("1e-400", -ERANGE);
    assert_int_equal(drv_text_double(NULL, &(double){0}), -EINVAL);
}

static void test_double_n(void **state)
{
    (void)state;
    double v = 0;
    assert_int_equal(drv_text_double_n("26.5,pier=3", 4, &v), 0);
    assert_true(v == 26.5);
    assert_int_equal(drv_text_double_n("26.5", 0, &v), -EINVAL);
    assert_int_equal(drv_text_double_n("26.5", 3, &v), 0); /* "26." */
    assert_true(v == 26.0);
}

/* The decimal point is '.' whatever LC_NUMERIC says. */
static void test_locale(void **state)
{
    (void)state;
    if (!setlocale(LC_NUMERIC, "de_DE.UTF-8") && !setlocale(LC_NUMERIC, "de_DE"))
        skip();
    expect_double("1.5", 1.5);
    expect_double_err("1,5", -EINVAL);
    double d = 0;
    assert_int_equal(drv_text_duration("1.5 h", &d), 0);
    assert_true(d == 5400.0);
    setlocale(LC_NUMERIC, "C");
}

static void test_int(void **state)
{
    (void)state;
    long long v = 7;
    assert_int_equal(drv_text_int("32", 1, 32, &v), 0);
    assert_int_equal(v, 32);
    assert_int_equal(drv_text_int("-3", -5, 5, &v), 0);
    assert_int_equal(v, -3);
    assert_int_equal(drv_text_int("+4", 0, 5, &v), 0);
    assert_int_equal(v, 4);
    v = 7;
    assert_int_equal(drv_text_int("33", 1, 32, &v), -ERANGE);
    assert_int_equal(drv_text_int("0", 1, 32, &v), -ERANGE);
    assert_int_equal(drv_text_int("-1", 0, 32, &v), -EINVAL); /* no '-' where none is allowed */
    assert_int_equal(drv_text_int("99999999999999999999", 0, 32, &v), -ERANGE);
    static const char *const bad[] = {"", "3.0", "3e1", " 3", "3 ", "0x3", "3a", "+", "-"};
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++)
        assert_int_equal(drv_text_int(bad[i], -100, 100, &v), -EINVAL);
    assert_int_equal(v, 7);
}

/* Hexadecimal only where asked for (DRV_TEXT_HEX: CAN identifiers), never with a sign. */
static void test_int_hex(void **state)
{
    (void)state;
    long long v = 7;
    assert_int_equal(drv_text_int_opt("0x180", DRV_TEXT_HEX, 0, 0x7FF, &v), 0);
    assert_int_equal(v, 0x180);
    assert_int_equal(drv_text_int_opt("0X7fF", DRV_TEXT_HEX, 0, 0x7FF, &v), 0);
    assert_int_equal(v, 0x7FF);
    assert_int_equal(drv_text_int_opt("384", DRV_TEXT_HEX, 0, 0x7FF, &v), 0); /* decimal too */
    assert_int_equal(v, 384);
    assert_int_equal(drv_text_int_opt("-12", DRV_TEXT_HEX, -20, 20, &v), 0);
    assert_int_equal(v, -12);
    assert_int_equal(drv_text_int_opt("0x7fffffffffffffff", DRV_TEXT_HEX, LLONG_MIN, LLONG_MAX, &v),
                     0);
    assert_true(v == LLONG_MAX);
    v = 7;
    assert_int_equal(drv_text_int_opt("0x800", DRV_TEXT_HEX, 0, 0x7FF, &v), -ERANGE);
    assert_int_equal(drv_text_int_opt("0x8000000000000000", DRV_TEXT_HEX, LLONG_MIN, LLONG_MAX, &v),
                     -ERANGE);
    assert_int_equal(drv_text_int_opt("0x180", 0, 0, 0x7FF, &v), -EINVAL); /* not asked for */
    static const char *const bad[] = {"0x",   "0x18G", "-0x1",  "+0x1", " 0x1", "0x1 ",
                                      "0x-1", "0x 1",  "0x0x1", "x1",   "0h1",  "1x"};
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++)
        assert_int_equal(drv_text_int_opt(bad[i], DRV_TEXT_HEX, LLONG_MIN, LLONG_MAX, &v), -EINVAL);
    assert_int_equal(v, 7);
    assert_int_equal(drv_text_int_opt(NULL, DRV_TEXT_HEX, 0, 1, &v), -EINVAL);
}

/* Comma-separated lists (calibration points, option values such as --ref-shape). */
static void test_list(void **state)
{
    (void)state;
    double v[4] = {-1, -1, -1, -1};
    assert_int_equal(drv_text_double_list("0, 0.095, 1.42", v, 3), 3);
    assert_true(v[0] == 0 && v[1] == 0.095 && v[2] == 1.42); /* both correctly rounded */
    assert_int_equal(drv_text_double_list("1,2,3", v, 4), 3);
    assert_true(v[0] == 1 && v[1] == 2 && v[2] == 3 && v[3] == -1);
    assert_int_equal(drv_text_double_list(" \t-2.5e1 ", v, 1), 1);
    assert_true(v[0] == -25);
    double w[3] = {-1, -1, -1};
    static const char *const bad[] = {"",    " ",   ",",       "1,",    ",1",    "1,,2",
                                      "1 2", "1;2", "1,2,3,4", "0x1,2", "1,5,a", "1,\n2"};
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++)
        assert_int_equal(drv_text_double_list(bad[i], w, 3), -EINVAL);
    assert_int_equal(drv_text_double_list("1, nan, 2", w, 3), -EDOM);
    assert_int_equal(drv_text_double_list("1, 2, 1e999", w, 3), -ERANGE);
    assert_true(w[0] == -1 && w[1] == -1 && w[2] == -1); /* untouched on failure */
    assert_int_equal(drv_text_double_list(NULL, w, 3), -EINVAL);
    assert_int_equal(drv_text_double_list("1", w, 0), -EINVAL);
}

static void test_u64(void **state)
{
    (void)state;
    uint64_t v = 5;
    assert_int_equal(drv_text_u64("18446744073709551615", UINT64_MAX, &v), 0);
    assert_true(v == UINT64_MAX);
    assert_int_equal(drv_text_u64("0", UINT64_MAX, &v), 0);
    assert_true(v == 0);
    v = 5;
    assert_int_equal(drv_text_u64("18446744073709551616", UINT64_MAX, &v), -ERANGE);
    assert_int_equal(drv_text_u64("11", 10, &v), -ERANGE);
    assert_int_equal(drv_text_u64("-1", UINT64_MAX, &v), -EINVAL); /* strtoull would wrap it */
    assert_int_equal(drv_text_u64("+1", UINT64_MAX, &v), -EINVAL);
    assert_int_equal(drv_text_u64("1.0", UINT64_MAX, &v), -EINVAL);
    assert_int_equal(drv_text_u64("", UINT64_MAX, &v), -EINVAL);
    assert_true(v == 5);
}

static void test_duration(void **state)
{
    (void)state;
    static const struct {
        const char *s;
        double want;
    } ok[] = {{"3600", 3600},     {"3600 s", 3600}, {"3600s", 3600}, {"10 sec", 10},
              {"60min", 3600},    {"1.5 h", 5400},  {"1h", 3600},    {"2d", 172800},
              {"0.25\td", 21600}, {"0", 0},         {"1e3 s", 1000}, {"-0", 0}};
    for (size_t i = 0; i < sizeof(ok) / sizeof(ok[0]); i++) {
        double d = -1;
        assert_int_equal(drv_text_duration(ok[i].s, &d), 0);
        assert_true(d == ok[i].want);
        assert_false(signbit(d));
    }
    static const char *const bad[] = {"",   "h",   "1 hr",  "1H",    "-1 s", "1 s ", "1 ",
                                      " 1", "1ms", "1 h h", "inf s", "1,5h", "0x1 h"};
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
        double d = -1;
        assert_int_equal(drv_text_duration(bad[i], &d), -EINVAL);
        assert_true(d == -1);
    }
    double d;
    assert_int_equal(drv_text_duration("1e308 d", &d), -ERANGE);
    double f = 0;
    assert_int_equal(drv_text_duration_unit("min", &f), 0);
    assert_true(f == 60);
    assert_int_equal(drv_text_duration_unit("mins", &f), -EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_double),  cmocka_unit_test(test_double_n),
        cmocka_unit_test(test_locale),  cmocka_unit_test(test_int),
        cmocka_unit_test(test_int_hex), cmocka_unit_test(test_list),
        cmocka_unit_test(test_u64),     cmocka_unit_test(test_duration),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
