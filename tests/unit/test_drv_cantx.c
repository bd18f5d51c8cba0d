/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Unit tests of the CAN transmit socket (drivers/drv_cantx) that need no CAN interface: bad
 * parameters are refused before any socket is made, and opening a missing interface fails the
 * way the kernel says it must. The expectation comes from the kernel itself: a plain
 * socket(PF_CAN, SOCK_RAW, CAN_RAW) made by the test tells whether this kernel has CAN
 * (-EAFNOSUPPORT where it has none, as on this project's CI) or not (then the interface is
 * missing: -ENODEV). Frames on a real bus: tests/integration/test_sim_run_vcan.sh (vcan). */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmocka.h>

#include "drivers/drv_cantx.h"

static void test_bad_params(void **state)
{
    (void)state;
    struct drv_cantx *tx = NULL;
    struct drv_cantx_params p = {.iface = "", .speed = 1};
    assert_int_equal(drv_cantx_new(&p, &tx), -EINVAL);
    p.iface = "sixteen_chars_xx"; /* IFNAMSIZ is 16 with the NUL */
    assert_int_equal(drv_cantx_new(&p, &tx), -EINVAL);
    p.iface = "vcan0";
    p.speed = -1;
    assert_int_equal(drv_cantx_new(&p, &tx), -EINVAL);
    assert_int_equal(drv_cantx_new(NULL, &tx), -EINVAL);
    assert_null(tx);
    assert_null(drv_cantx_free(NULL));
    assert_int_equal(drv_cantx_send(NULL, NULL, 0), -EINVAL);
    assert_int_equal(drv_cantx_sent(NULL), 0);
}

static void test_missing_interface(void **state)
{
    (void)state;
    int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    int want = s < 0 ? -errno : -ENODEV;
    if (s >= 0)
        close(s);
    struct drv_cantx *tx = NULL;
    struct drv_cantx_params p = {.iface = "nosuchcan9", .fd = true, .speed = 0};
    assert_int_equal(drv_cantx_new(&p, &tx), want);
    assert_null(tx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad_params),
        cmocka_unit_test(test_missing_interface),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
