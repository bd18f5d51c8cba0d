/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Window statistics against hand-computed values. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>

#include "dsp/dsp_stats.h"

/* {1, 2, 3, 4} valid, one NaN and one flagged invalid: n 4, n_invalid 2, mean 2.5,
 * sample std sqrt(5/3) = 1.2909944487, COV 0.5163977795 (by hand). 1e-12: rounding only. */
static void test_hand_values(void **state)
{
    (void)state;
    const double x[6] = {1, 2, NAN, 3, 100, 4};
    const uint8_t v[6] = {1, 1, 1, 1, 0, 1};
    struct dsp_stats s;
    assert_int_equal(dsp_stats_compute(x, v, 6, &s), 0);
    assert_int_equal(s.n, 4);
    assert_int_equal(s.n_invalid, 2);
    assert_true(fabs(s.mean - 2.5) < 1e-12);
    assert_true(fabs(s.std - 1.2909944487358056) < 1e-12);
    assert_true(fabs(s.cov - 0.5163977794943222) < 1e-12);
}

static void test_degenerate(void **state)
{
    (void)state;
    struct dsp_stats s;
    assert_int_equal(dsp_stats_compute(NULL, NULL, 0, &s), 0);
    assert_int_equal(s.n, 0);
    assert_true(isnan(s.mean) && isnan(s.std) && isnan(s.cov));
    const double one = 7.0;
    assert_int_equal(dsp_stats_compute(&one, NULL, 1, &s), 0);
    assert_true(s.mean == 7.0 && isnan(s.std)); /* one value: no spread */
    const double inf[2] = {INFINITY, -INFINITY};
    assert_int_equal(dsp_stats_compute(inf, NULL, 2, &s), 0);
    assert_true(s.n == 0 && s.n_invalid == 2);
    const double zm[2] = {-1, 1};
    assert_int_equal(dsp_stats_compute(zm, NULL, 2, &s), 0);
    assert_true(s.mean == 0.0 && isnan(s.cov)); /* COV undefined at zero mean */
    assert_int_equal(dsp_stats_compute(NULL, NULL, 3, &s), -EINVAL);
    assert_int_equal(dsp_stats_compute(zm, NULL, 2, NULL), -EINVAL);
}

/* Welford keeps precision with a large offset: 1e9 + {1, 2, 3} has std exactly 1 (a naive
 * sum of squares would lose about 8 digits). 1e-6 relative. */
static void test_offset_precision(void **state)
{
    (void)state;
    struct dsp_stats_acc a;
    dsp_stats_reset(&a);
    for (int i = 1; i <= 3; i++)
        dsp_stats_add(&a, 1e9 + i, 1);
    dsp_stats_add(&a, 5.0, 0);
    struct dsp_stats s;
    dsp_stats_result(&a, &s);
    assert_true(fabs(s.std - 1.0) < 1e-6);
    assert_true(fabs(s.mean - (1e9 + 2)) < 1e-6);
    assert_int_equal(s.n_invalid, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hand_values),
        cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_offset_precision),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
