/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The depth interval of a calibration curve with a band (scd_depth) and the alert sentence that
 * carries it (scd_report_alert_text). Expectations by hand on a linear curve, r(d) = -0.1 d
 * (MSR falls 10 % per metre): with a measured change of -20 % and a measurement sd of 2 %,
 * the 95 % interval is where |0.1 d - 0.2| <= 1.96 sqrt(sd_model^2 + 0.02^2). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <float.h>
#include <math.h>
#include <string.h>

#include "daemon/lib/scd_depth.h"
#include "daemon/lib/scd_report.h"

static const double depth[5] = {0, 1, 2, 3, 4};
static const double msr[5] = {0.095, 0.0855, 0.076, 0.0665, 0.057}; /* 0.095 (1 - 0.1 d) */

static void test_measurement_only(void **state)
{
    (void)state;
    struct scd_depth_interval iv;
    assert_int_equal(scd_depth_interval(depth, msr, NULL, 5, -0.2, 0.02, &iv), 0);
    double w = SCD_DEPTH_Z * 0.02; /* 0.0392 */
    /* tolerance 1e-9: the curve's r_i are computed from the msr column (round-off 1e-16) */
    assert_true(fabs(iv.lo_m - (0.2 - w) / 0.1) < 1e-9); /* 1.608 */
    assert_true(fabs(iv.hi_m - (0.2 + w) / 0.1) < 1e-9); /* 2.392 */
    assert_false(iv.hi_beyond);
}

static void test_with_band(void **state)
{
    (void)state;
    const double sd[5] = {0, 0.01, 0.01, 0.01, 0.01};
    struct scd_depth_interval iv;
    assert_int_equal(scd_depth_interval(depth, msr, sd, 5, -0.2, 0.02, &iv), 0);
    double w = SCD_DEPTH_Z * sqrt(0.01 * 0.01 + 0.02 * 0.02);
    assert_true(fabs(iv.lo_m - (0.2 - w) / 0.1) < 1e-9);
    assert_true(fabs(iv.hi_m - (0.2 + w) / 0.1) < 1e-9);
    /* beyond the curve: -39 % reaches 4 m on the lower edge only beyond it */
    assert_int_equal(scd_depth_interval(depth, msr, NULL, 5, -0.39, 0.02, &iv), 0);
    assert_true(iv.hi_beyond);
    assert_true(iv.hi_m == 4.0);
    assert_true(fabs(iv.lo_m - (0.39 - SCD_DEPTH_Z * 0.02) / 0.1) < 1e-9);
    /* a small change: the interval starts at 0 */
    assert_int_equal(scd_depth_interval(depth, msr, NULL, 5, -0.01, 0.02, &iv), 0);
    assert_true(iv.lo_m == 0.0);
    assert_true(fabs(iv.hi_m - (0.01 + SCD_DEPTH_Z * 0.02) / 0.1) < 1e-9);
    /* bad input */
    assert_int_equal(scd_depth_interval(depth, msr, NULL, 1, -0.2, 0.02, &iv), -EINVAL);
    assert_int_equal(scd_depth_interval(depth, msr, NULL, 5, NAN, 0.02, &iv), -EINVAL);
    assert_int_equal(scd_depth_interval(depth, msr, NULL, 5, -0.2, -1, &iv), -EINVAL);
}

static void test_rel_sd(void **state)
{
    (void)state;
    assert_true(fabs(scd_depth_rel_sd(-0.2, 10.0) - 0.02) < 1e-15);
    assert_true(fabs(scd_depth_rel_sd(-0.2, -10.0) - 0.02) < 1e-15); /* Welch t is signed */
    assert_true(scd_depth_rel_sd(-0.2, DBL_MAX) == 0.0);
    assert_true(isnan(scd_depth_rel_sd(0.0, 0.0)));
}

static void test_alert_sentence(void **state)
{
    (void)state;
    struct scd_decision_event ev;
    memset(&ev, 0, sizeof(ev));
    ev.type = SCD_DECISION_EV_RAISED;
    ev.cls = SCD_DECISION_SCOUR;
    ev.windows = 2;
    ev.f_change.valid = ev.msr_change.valid = true;
    ev.f_change.rel = -0.05;
    ev.msr_change.rel = -0.2;
    ev.depth_source = SCD_DECISION_DEPTH_MSR;
    ev.depth_m = 2.0;
    char text[400];
    scd_report_alert_text(&ev, text, sizeof(text));
    assert_non_null(strstr(text, "; estimated scour depth 2.0 m.")); /* no band: as before */
    ev.depth_interval = true;
    ev.depth_lo_m = 1.608; /* rounded outwards: 1.6 .. 2.4 */
    ev.depth_hi_m = 2.392;
    scd_report_alert_text(&ev, text, sizeof(text));
    if (!strstr(text, "; estimated scour depth 1.6-2.4 m."))
        fail_msg("%s", text);
    ev.depth_lo_m = 3.508;
    ev.depth_hi_m = 4.0;
    ev.depth_hi_beyond = true;
    scd_report_alert_text(&ev, text, sizeof(text));
    if (!strstr(text, "; estimated scour depth 3.5 m to beyond 4.0 m."))
        fail_msg("%s", text);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_measurement_only),
        cmocka_unit_test(test_with_band),
        cmocka_unit_test(test_rel_sd),
        cmocka_unit_test(test_alert_sentence),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
