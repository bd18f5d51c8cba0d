/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Input drivers. replay: a log written by our own candump writer plus hand-made bad lines must
 * give back exactly the good frames (bit-identical) and count each bad line with its number;
 * pacing is checked on an injected clock (exact: due times are integer nanoseconds).
 * socketcan: on a kernel without CAN the open must fail with -EAFNOSUPPORT, and with CAN, a
 * missing interface must fail with -ENODEV (the real socket path runs in the vcan tests). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "drivers/drv_candump.h"
#include "drivers/drv_input.h"

static uint64_t fake_now;
static uint64_t fake_clock(void)
{
    return fake_now;
}

static struct drv_candump_rec rec_at(uint64_t sec, uint32_t usec, canid_t id, uint8_t b0)
{
    struct drv_candump_rec r = {.sec = sec, .usec = usec};
    strcpy(r.iface, "vcan0");
    r.frame.can_id = id;
    r.frame.len = 8;
    for (int i = 0; i < 8; i++)
        r.frame.data[i] = (uint8_t)(b0 + i);
    return r;
}

static void put_rec(FILE *f, const struct drv_candump_rec *r)
{
    char buf[DRV_CANDUMP_BUF_SIZE];
    assert_true(drv_candump_format(r, buf, sizeof(buf)) > 0);
    fputs(buf, f);
}

static char *write_log(int *ret_good)
{
    static char path[] = "/tmp/test_drv_input_XXXXXX";
    strcpy(path, "/tmp/test_drv_input_XXXXXX");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    struct drv_candump_rec r;
    r = rec_at(1700000000, 0, 0x181, 0x10); /* line 1 */
    put_rec(f, &r);
    fputs("# a comment\n\n", f);                        /* lines 2, 3 */
    fputs("(1700000000.100000) vcan0 181#01020G\n", f); /* 4: bad hex */
    for (int i = 0; i < 300; i++)                       /* 5: overlong */
        fputc('A', f);
    fputc('\n', f);
    r = rec_at(1700000000, 500000, 0x182, 0x20); /* 6 */
    put_rec(f, &r);
    fputs("(17000x0000.100000) vcan0 181#0102\n", f); /* 7: bad timestamp */
    r = rec_at(1700000001, 0, 0x183, 0x30);           /* 8 */
    put_rec(f, &r);
    r = rec_at(1700000001, 0, 0x281, 0x40); /* 9 */
    put_rec(f, &r);
    fputs("(1700000001.000000) vcan0 181#0102", f); /* 10: last line, no newline: good */
    fclose(f);
    *ret_good = 5;
    return path;
}

static void test_replay_fast(void **state)
{
    (void)state;
    int good;
    char *path = write_log(&good);
    struct drv_input_params p = {.kind = DRV_INPUT_REPLAY, .path = path, .speed = 0};
    struct drv_input *in = NULL;
    assert_int_equal(drv_input_open(&p, &in), 0);
    assert_int_equal(drv_input_fd(in), -1); /* regular file: always ready */
    struct drv_rx rx[16];
    int total = 0, r;
    while ((r = drv_input_read(in, rx + total, 2)) > 0)
        total += r;
    assert_int_equal(r, -EPIPE);
    assert_int_equal(total, good);
    assert_int_equal(rx[0].frame.can_id, 0x181);
    assert_int_equal(rx[0].frame.data[7], 0x17);
    assert_int_equal(rx[0].ts_ns, 1700000000ull * 1000000000ull);
    assert_int_equal(rx[1].frame.can_id, 0x182);
    assert_int_equal(rx[1].ts_ns, 1700000000500000000ull);
    assert_int_equal(rx[4].frame.len, 2);
    struct drv_input_stats st;
    drv_input_get_stats(in, &st);
    assert_int_equal(st.frames, 5);
    assert_int_equal(st.bad_lines, 3);
    assert_int_equal(st.last_bad_line, 7);
    assert_int_equal(st.last_bad_err, -EINVAL);
    assert_int_equal(st.lines, 10);
    assert_null(drv_input_close(in));
    unlink(path);
}

static void test_replay_paced(void **state)
{
    (void)state;
    int good;
    char *path = write_log(&good);
    struct drv_input_params p = {
        .kind = DRV_INPUT_REPLAY, .path = path, .speed = 2.0, .now_ns = fake_clock};
    struct drv_input *in = NULL;
    assert_int_equal(drv_input_open(&p, &in), 0);
    struct drv_rx rx[16];
    fake_now = 1000;
    assert_int_equal(drv_input_read(in, rx, 16), 1); /* t = 0 is due at once */
    /* the next frame is stamped 0.5 s later: due 0.25 s later at speed 2 */
    assert_int_equal(drv_input_read(in, rx, 16), -EAGAIN);
    assert_int_equal(drv_input_next_due_ns(in), 1000 + 250000000ull);
    fake_now = 1000 + 250000000ull - 1;
    assert_int_equal(drv_input_read(in, rx, 16), -EAGAIN);
    fake_now = 1000 + 250000000ull;
    assert_int_equal(drv_input_read(in, rx, 16), 1);
    assert_int_equal(rx[0].frame.can_id, 0x182);
    fake_now = 1000 + 500000000ull; /* t = 1.0 s: the three remaining frames */
    assert_int_equal(drv_input_read(in, rx, 16), 3);
    assert_int_equal(drv_input_read(in, rx, 16), -EPIPE);
    drv_input_close(in);
    unlink(path);
}

/* Times at the end of the range: a timestamp past the year 2554 (2^64 ns) is a bad timestamp
 * (the parser's -EINVAL, "bad timestamp"), and a slow replay of a log spanning centuries has a
 * next due time past the clock's range: never (UINT64_MAX), computed without a float-to-integer
 * overflow (undefined behaviour; `make check-ubsan` traps it). */
static void test_replay_far_times(void **state)
{
    (void)state;
    char path[] = "/tmp/test_drv_input_far_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fputs("(0000000001.000000) vcan0 181#0102\n", f);
    fputs("(18446744073.000000) vcan0 181#0102\n", f); /* 2^64 ns is 18446744073.7 s: bad */
    fputs("(18446744072.000000) vcan0 181#0102\n", f); /* the last second that fits */
    fclose(f);
    struct drv_input_params p = {
        .kind = DRV_INPUT_REPLAY, .path = path, .speed = 0.5, .now_ns = fake_clock};
    struct drv_input *in = NULL;
    assert_int_equal(drv_input_open(&p, &in), 0);
    struct drv_rx rx[4];
    fake_now = 1000;
    assert_int_equal(drv_input_read(in, rx, 4), 1);
    /* (18446744072 - 1) s at half speed is 3.7e19 ns: beyond 2^64 */
    assert_int_equal(drv_input_read(in, rx, 4), -EAGAIN);
    assert_true(drv_input_next_due_ns(in) == UINT64_MAX);
    struct drv_input_stats st;
    drv_input_get_stats(in, &st);
    assert_int_equal(st.bad_lines, 1);
    assert_int_equal(st.last_bad_line, 2);
    assert_int_equal(st.last_bad_err, -EINVAL);
    assert_string_equal(drv_candump_strerror(st.last_bad_err), "bad timestamp");
    drv_input_close(in);
    unlink(path);
}

static void test_replay_stdin_pipe(void **state)
{
    (void)state;
    int pfd[2];
    assert_int_equal(pipe(pfd), 0);
    int saved = dup(STDIN_FILENO);
    assert_true(dup2(pfd[0], STDIN_FILENO) >= 0);
    close(pfd[0]);
    struct drv_input_params p = {.kind = DRV_INPUT_REPLAY, .path = "-"};
    struct drv_input *in = NULL;
    assert_int_equal(drv_input_open(&p, &in), 0);
    assert_int_equal(drv_input_fd(in), STDIN_FILENO); /* a pipe is pollable */
    struct drv_rx rx[4];
    assert_int_equal(drv_input_read(in, rx, 4), -EAGAIN); /* empty pipe: no blocking */
    const char *half = "(1700000000.000000) vcan0 18";
    const char *rest = "1#0102030405060708\n";
    assert_int_equal(write(pfd[1], half, strlen(half)), (ssize_t)strlen(half));
    assert_int_equal(drv_input_read(in, rx, 4), -EAGAIN); /* half a line is not a frame */
    assert_int_equal(write(pfd[1], rest, strlen(rest)), (ssize_t)strlen(rest));
    assert_int_equal(drv_input_read(in, rx, 4), 1);
    assert_int_equal(rx[0].frame.can_id, 0x181);
    close(pfd[1]);
    assert_int_equal(drv_input_read(in, rx, 4), -EPIPE);
    drv_input_close(in);
    dup2(saved, STDIN_FILENO);
    close(saved);
}

static void test_socketcan_open_errors(void **state)
{
    (void)state;
    struct drv_input_params p = {.kind = DRV_INPUT_SOCKETCAN, .iface = "nosuchcan9"};
    drv_proto_ids_default(&p.ids);
    struct drv_input *in = NULL;
    int r = drv_input_open(&p, &in);
    /* no CAN in the kernel (this CI host), or CAN but no such interface */
    assert_true(r == -EAFNOSUPPORT || r == -ENODEV);
    assert_null(in);
    p.iface = "a_name_longer_than_ifnamsiz";
    assert_int_equal(drv_input_open(&p, &in), -EINVAL);
    struct drv_input_params q = {.kind = DRV_INPUT_REPLAY, .path = "/nonexistent/log"};
    assert_int_equal(drv_input_open(&q, &in), -ENOENT);
    q.speed = -1;
    assert_int_equal(drv_input_open(&q, &in), -EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_replay_fast),           cmocka_unit_test(test_replay_paced),
        cmocka_unit_test(test_replay_far_times),      cmocka_unit_test(test_replay_stdin_pipe),
        cmocka_unit_test(test_socketcan_open_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
