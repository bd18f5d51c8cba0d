/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Tests of the non-blocking host-name lookup (daemon/lib/scd_resolve.h). Expectations: what
 * getaddrinfo(3) itself answers, called directly here, for the same names (a second
 * implementation: the C library's synchronous call); inet_pton's grammar for numeric addresses.
 * The hanging and NXDOMAIN cases need a private resolv.conf: tests/integration/test_mqtt_dns.sh. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <errno.h>
#include <netdb.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>

#include "daemon/lib/scd_resolve.h"

/* Polls every 1 ms for up to 10 s; returns the final poll result. */
static int wait_done(struct scd_resolve *r, size_t *n, int *gai)
{
    struct timespec ms = {0, 1000000};
    int rc = -EINPROGRESS;
    for (int i = 0; i < 10000 && rc == -EINPROGRESS; i++) {
        rc = scd_resolve_poll(r, n, gai);
        if (rc == -EINPROGRESS)
            nanosleep(&ms, NULL);
    }
    return rc;
}

static void test_numeric(void **state)
{
    (void)state;
    static const char *const yes[] = {"127.0.0.1", "192.0.2.10", "::1", "2001:db8::5",
                                      "::ffff:192.0.2.1"};
    static const char *const no[] = {
        "localhost", "broker.example", "1.2.3", "127.0.0.1 ", "256.0.0.1", "", "[::1]"};
    for (size_t i = 0; i < sizeof(yes) / sizeof(yes[0]); i++)
        assert_true(scd_resolve_is_numeric(yes[i]));
    for (size_t i = 0; i < sizeof(no) / sizeof(no[0]); i++)
        assert_false(scd_resolve_is_numeric(no[i]));
    assert_false(scd_resolve_is_numeric(NULL));
}

/* The same addresses, in the same order, as getaddrinfo called directly with the same hints. */
static void check_same_as_getaddrinfo(const char *host)
{
    struct addrinfo hints = {.ai_family = AF_UNSPEC, .ai_socktype = SOCK_STREAM};
    struct addrinfo *res = NULL, *a;
    struct scd_resolve *r = NULL;
    char want[SCD_RESOLVE_MAX_ADDRS][SCD_RESOLVE_ADDR_MAX];
    size_t nwant = 0, n = 0;
    int gai = -1;

    assert_int_equal(getaddrinfo(host, NULL, &hints, &res), 0);
    for (a = res; a && nwant < SCD_RESOLVE_MAX_ADDRS; a = a->ai_next)
        assert_int_equal(getnameinfo(a->ai_addr, a->ai_addrlen, want[nwant++], SCD_RESOLVE_ADDR_MAX,
                                     NULL, 0, NI_NUMERICHOST),
                         0);
    freeaddrinfo(res);

    assert_int_equal(scd_resolve_start(host, &r), 0);
    assert_int_equal(wait_done(r, &n, &gai), 0);
    assert_int_equal(gai, 0);
    assert_int_equal(n, nwant);
    for (size_t i = 0; i < n; i++)
        assert_string_equal(scd_resolve_addr(r, i), want[i]);
    assert_null(scd_resolve_addr(r, n));
    assert_null(scd_resolve_abandon(r));
}

static void test_localhost_and_numeric(void **state)
{
    (void)state;
    check_same_as_getaddrinfo("localhost"); /* /etc/hosts */
    check_same_as_getaddrinfo("127.0.0.1");
    check_same_as_getaddrinfo("::1");
}

/* A name that cannot exist (an empty label is invalid): the lookup fails, and the code is
 * the one getaddrinfo gives for it directly. */
static void test_failure_code(void **state)
{
    (void)state;
    struct addrinfo hints = {.ai_family = AF_UNSPEC, .ai_socktype = SOCK_STREAM};
    struct addrinfo *res = NULL;
    struct scd_resolve *r = NULL;
    const char *bad = "bad..name";
    size_t n = 7;
    int gai = 0, want = getaddrinfo(bad, NULL, &hints, &res);

    if (want == 0)
        freeaddrinfo(res);
    assert_int_not_equal(want, 0);
    assert_int_equal(scd_resolve_start(bad, &r), 0);
    assert_int_equal(wait_done(r, &n, &gai), -ENOENT);
    assert_int_equal(gai, want);
    assert_int_equal(n, 0);
    assert_null(scd_resolve_addr(r, 0));
    scd_resolve_abandon(r);
}

/* Abandoned while (probably) still running: the thread frees the job (LeakSanitizer and
 * valgrind see no leak once it has finished, 50 ms later). */
static void test_abandon_running(void **state)
{
    (void)state;
    struct timespec wait = {0, 50000000};
    for (int i = 0; i < 20; i++) {
        struct scd_resolve *r = NULL;
        assert_int_equal(scd_resolve_start("localhost", &r), 0);
        assert_null(scd_resolve_abandon(r));
    }
    nanosleep(&wait, NULL);
    assert_null(scd_resolve_abandon(NULL));
}

static void test_bad_arguments(void **state)
{
    (void)state;
    char longname[300];
    struct scd_resolve *r = NULL;
    memset(longname, 'a', sizeof(longname) - 1);
    longname[sizeof(longname) - 1] = '\0';
    assert_int_equal(scd_resolve_start("", &r), -EINVAL);
    assert_int_equal(scd_resolve_start(NULL, &r), -EINVAL);
    assert_int_equal(scd_resolve_start(longname, &r), -EINVAL);
    assert_int_equal(scd_resolve_start("localhost", NULL), -EINVAL);
    assert_null(r);
    assert_int_equal(scd_resolve_poll(NULL, NULL, NULL), -EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_numeric),       cmocka_unit_test(test_localhost_and_numeric),
        cmocka_unit_test(test_failure_code),  cmocka_unit_test(test_abandon_running),
        cmocka_unit_test(test_bad_arguments),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
