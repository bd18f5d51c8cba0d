/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Unit tests of the candump log line reader and writer (drivers/drv_candump).
 *
 * Independent expectations: the log lines below are written by hand in the format of can-utils'
 * `candump -L` (its man page and lib.c: "(%010lu.%06lu) %s %03X#%02X.." / "##%X" for FD), and
 * the bytes and values each line must yield are worked out by hand from that text. Writer output
 * is compared character by character with hand-written lines. Integers: exact, zero tolerance.
 *
 * This binary also serves tests/integration/test_drv_canutils.sh, which needs a program that
 * writes and reads logs with our code so that can-utils' own tools can judge them:
 *   test_drv_candump --write-log FILE   write the canonical log (CANON_FRAMES lines, below)
 *   test_drv_candump --parse-log FILE   print each frame as "ID LEN BYTES..." ("ID LEN R" for
 *                                       remote frames), the form the script makes of log2long
 *   test_drv_candump --decode-log FILE  print each frame decoded with drv_proto (default IDs)
 * Without arguments it runs the cmocka tests. This keeps test-only programs out of the shipped
 * programs and the Makefile: the binary is built by `make` like every unit test.
 */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "drivers/drv_candump.h"
#include "drivers/drv_proto.h"

#define CANON_FRAMES 24 /* lines in the canonical log; the integration script expects 24 too */

static int parse_str(const char *line, struct drv_candump_rec *r)
{
    return drv_candump_parse(line, strlen(line), r);
}

/* The canonical log: 11 classic sample frames (nodes 1-3, seq across the 16-bit wrap, one invalid
 * sample), 7 FD sample frames (every FD length, BRS on every other one), 2 status frames, 2 remote
 * frames (without and with a length), 1 error frame, 1 extended-ID frame: 24 lines. */
static size_t canonical(struct drv_candump_rec *recs)
{
    struct drv_proto_ids ids;
    drv_proto_ids_default(&ids);
    size_t k = 0;
    uint64_t t_us = 1700000000ull * 1000000ull + 5;
    for (unsigned i = 0; i < 11; i++) {
        struct drv_proto_samples s = {
            .node = (uint8_t)(1 + i % 3), .index = 65530 + 2 * (i / 3), .n = 2};
        s.raw[0] = (int32_t)(i * 104729u % 16777215u) - 8388607;
        s.raw[1] = -(int32_t)i * 1000;
        s.invalid = i == 4 ? 0x2 : 0;
        struct drv_candump_rec *r = &recs[k++];
        memset(r, 0, sizeof(*r));
        assert_int_equal(drv_proto_encode_samples(&ids, &s, &r->frame), 0);
        t_us += 3333;
        r->sec = t_us / 1000000;
        r->usec = (uint32_t)(t_us % 1000000);
        strcpy(r->iface, "vcan0");
    }
    static const unsigned ns[] = {2, 4, 5, 6, 9, 14, 20};
    for (unsigned i = 0; i < 7; i++) {
        struct drv_proto_samples s = {
            .node = 2, .fd = true, .index = 0xFFFFFFF0u + 20 * i, .n = ns[i]};
        for (unsigned j = 0; j < ns[i]; j++)
            s.raw[j] = (int32_t)(j * 7919u) - 4000;
        struct drv_candump_rec *r = &recs[k++];
        memset(r, 0, sizeof(*r));
        assert_int_equal(drv_proto_encode_samples(&ids, &s, &r->frame), 0);
        if (i % 2)
            r->frame.flags |= CANFD_BRS;
        t_us += 1000;
        r->sec = t_us / 1000000;
        r->usec = (uint32_t)(t_us % 1000000);
        strcpy(r->iface, "can1");
    }
    for (unsigned i = 0; i < 2; i++) {
        struct drv_proto_status st = {.node = (uint8_t)(1 + i),
                                      .counter = 65542 + i,
                                      .temp_centi = (int16_t)(1234 - 3000 * (int)i),
                                      .flags = (uint8_t)i,
                                      .rate_code = 5};
        struct drv_candump_rec *r = &recs[k++];
        memset(r, 0, sizeof(*r));
        assert_int_equal(drv_proto_encode_status(&ids, &st, &r->frame), 0);
        r->sec = 1700000001;
        r->usec = 999999;
        strcpy(r->iface, "vcan0");
    }
    struct drv_candump_rec *r;
    r = &recs[k++];
    memset(r, 0, sizeof(*r));
    r->sec = 1700000002;
    strcpy(r->iface, "vcan0");
    r->frame.can_id = 0x123 | CAN_RTR_FLAG;
    r = &recs[k++];
    memset(r, 0, sizeof(*r));
    r->sec = 1700000002;
    strcpy(r->iface, "vcan0");
    r->frame.can_id = 0x123 | CAN_RTR_FLAG;
    r->frame.len = 4;
    r = &recs[k++];
    memset(r, 0, sizeof(*r));
    r->sec = 1700000002;
    r->usec = 10;
    strcpy(r->iface, "vcan0");
    r->frame.can_id = CAN_ERR_FLAG | 0x4; /* controller problem */
    r->frame.len = 8;
    r->frame.data[1] = 0x04; /* rx warning */
    r = &recs[k++];
    memset(r, 0, sizeof(*r));
    r->sec = 1700000002;
    r->usec = 20;
    strcpy(r->iface, "vcan0");
    r->frame.can_id = 0x12345678 | CAN_EFF_FLAG;
    r->frame.len = 3;
    r->frame.data[0] = 0xDE;
    r->frame.data[1] = 0xAD;
    r->frame.data[2] = 0x01;
    return k;
}

static void assert_rec_equal(const struct drv_candump_rec *a, const struct drv_candump_rec *b)
{
    assert_int_equal(a->sec, b->sec);
    assert_int_equal(a->usec, b->usec);
    assert_string_equal(a->iface, b->iface);
    assert_int_equal(a->frame.can_id, b->frame.can_id);
    assert_int_equal(a->frame.len, b->frame.len);
    assert_int_equal(a->frame.flags, b->frame.flags);
    if (!(a->frame.can_id & CAN_RTR_FLAG))
        assert_memory_equal(a->frame.data, b->frame.data, a->frame.len);
}

/* A hand-written candump -L line decodes to hand-computed values. */
static void test_parse_classic(void **state)
{
    (void)state;
    struct drv_candump_rec r;
    assert_int_equal(parse_str("(1700000000.123456) vcan0 181#0100E8030000F4FF\n", &r), 1);
    assert_int_equal(r.sec, 1700000000);
    assert_int_equal(r.usec, 123456);
    assert_string_equal(r.iface, "vcan0");
    assert_int_equal(r.frame.can_id, 0x181);
    assert_int_equal(r.frame.len, 8);
    assert_int_equal(r.frame.flags, 0);
    const uint8_t b[8] = {0x01, 0x00, 0xE8, 0x03, 0x00, 0x00, 0xF4, 0xFF};
    assert_memory_equal(r.frame.data, b, 8);

    struct drv_proto_ids ids;
    drv_proto_ids_default(&ids);
    struct drv_proto_msg m;
    assert_int_equal(drv_proto_decode(&ids, &r.frame, &m), 0);
    assert_int_equal(m.kind, DRV_PROTO_KIND_SAMPLES);
    assert_int_equal(m.u.samples.index, 1);
    assert_int_equal(m.u.samples.raw[0], 1000);  /* E8 03 00 */
    assert_int_equal(m.u.samples.raw[1], -3072); /* 00 F4 FF = 0xFFF400 - 2^24 */

    /* lower-case hex, tabs, CRLF, a short timestamp: all accepted */
    assert_int_equal(parse_str("(5.000001)\tcan0\t\t283#0302010 0", &r), -EILSEQ);
    assert_int_equal(parse_str("(5.000001)\tcan0\t\t283#03020100f3fd0505\r\n", &r), 1);
    assert_int_equal(r.sec, 5);
    assert_int_equal(r.usec, 1);
    assert_int_equal(drv_proto_decode(&ids, &r.frame, &m), 0);
    assert_int_equal(m.kind, DRV_PROTO_KIND_STATUS);
    assert_int_equal(m.u.status.node, 3);
    assert_int_equal(m.u.status.counter, 0x00010203);
    assert_int_equal(m.u.status.temp_centi, -525);
    assert_int_equal(m.u.status.flags, 5);
    assert_int_equal(m.u.status.rate_code, 5);
    /* zero-length data frame */
    assert_int_equal(parse_str("(0000000000.000000) vcan0 7FF#", &r), 1);
    assert_int_equal(r.frame.can_id, 0x7FF);
    assert_int_equal(r.frame.len, 0);
}

static void test_parse_fd(void **state)
{
    (void)state;
    struct drv_candump_rec r;
    assert_int_equal(
        parse_str("(1700000000.223456) can1 182##1D4C3B2A1010000FFFFFF000080563412\n", &r), 1);
    assert_int_equal(r.frame.can_id, 0x182);
    assert_int_equal(r.frame.len, 16);
    assert_int_equal(r.frame.flags, CANFD_FDF | CANFD_BRS);
    struct drv_proto_ids ids;
    drv_proto_ids_default(&ids);
    struct drv_proto_msg m;
    assert_int_equal(drv_proto_decode(&ids, &r.frame, &m), 0);
    assert_int_equal(m.u.samples.index, 0xA1B2C3D4);
    assert_int_equal(m.u.samples.n, 4);
    assert_int_equal(m.u.samples.raw[0], 1);
    assert_int_equal(m.u.samples.raw[1], -1);
    assert_int_equal(m.u.samples.invalid, 0x4);
    assert_int_equal(m.u.samples.raw[3], 0x123456);
    /* FD with ESI, zero length */
    assert_int_equal(parse_str("(1.000000) can1 181##2", &r), 1);
    assert_int_equal(r.frame.flags, CANFD_FDF | CANFD_ESI);
    assert_int_equal(r.frame.len, 0);
    /* 64 bytes */
    char line[256];
    int n = snprintf(line, sizeof(line), "(1.000000) can1 181##0");
    for (int i = 0; i < 64; i++)
        n += snprintf(line + n, sizeof(line) - (size_t)n, "%02X", i);
    assert_int_equal(parse_str(line, &r), 1);
    assert_int_equal(r.frame.len, 64);
    assert_int_equal(r.frame.data[63], 63);
}

static void test_parse_remote_error_eff(void **state)
{
    (void)state;
    struct drv_candump_rec r;
    assert_int_equal(parse_str("(1.000000) vcan0 123#R", &r), 1);
    assert_int_equal(r.frame.can_id, 0x123 | CAN_RTR_FLAG);
    assert_int_equal(r.frame.len, 0);
    assert_int_equal(parse_str("(1.000000) vcan0 123#r8", &r), 1);
    assert_int_equal(r.frame.can_id, 0x123 | CAN_RTR_FLAG);
    assert_int_equal(r.frame.len, 8);
    assert_int_equal(parse_str("(1.000000) vcan0 00000123#R2", &r), 1);
    assert_int_equal(r.frame.can_id, 0x123 | CAN_RTR_FLAG | CAN_EFF_FLAG);
    assert_int_equal(parse_str("(1.000000) vcan0 20000004#0004000000000000", &r), 1);
    assert_int_equal(r.frame.can_id, CAN_ERR_FLAG | 0x4);
    assert_int_equal(r.frame.len, 8);
    assert_int_equal(r.frame.data[1], 4);
    assert_int_equal(parse_str("(1.000000) vcan0 1FFFFFFF#11", &r), 1);
    assert_int_equal(r.frame.can_id, 0x1FFFFFFF | CAN_EFF_FLAG);
    assert_int_equal(parse_str("(1.000000) vcan0 00000181#0100E8030000F4FF", &r), 1);
    /* an extended frame is never a protocol frame, whatever its number */
    struct drv_proto_ids ids;
    drv_proto_ids_default(&ids);
    struct drv_proto_msg m;
    assert_int_equal(drv_proto_decode(&ids, &r.frame, &m), -ENOMSG);
}

static void test_blank_and_comment(void **state)
{
    (void)state;
    struct drv_candump_rec r;
    memset(&r, 0x5A, sizeof(r));
    struct drv_candump_rec before = r;
    assert_int_equal(parse_str("", &r), 0);
    assert_int_equal(parse_str("\n", &r), 0);
    assert_int_equal(parse_str("  \t\r\n", &r), 0);
    assert_int_equal(parse_str("# a comment (1.000000) vcan0 181#00", &r), 0);
    assert_memory_equal(&r, &before, sizeof(r));
}

/* Every reader error path, each with its own code; *ret untouched. */
static void test_parse_errors(void **state)
{
    (void)state;
    static const struct {
        const char *line;
        int err;
    } cases[] = {
        /* bad timestamp */
        {"1700000000.123456 vcan0 181#00", -EINVAL},
        {"(1700000000.12345) vcan0 181#00", -EINVAL},
        {"(1700000000.1234567) vcan0 181#00", -EINVAL},
        {"(1700000000,123456) vcan0 181#00", -EINVAL},
        {"(.123456) vcan0 181#00", -EINVAL},
        {"(17a0000000.123456) vcan0 181#00", -EINVAL},
        {"(1700000000.123456 vcan0 181#00", -EINVAL},
        {"(1234567890123456789.000000) vcan0 181#00", -EINVAL}, /* 19 digits */
        {"(-1.000000) vcan0 181#00", -EINVAL},
        {"(1.000000)vcan0 181#00", -EINVAL},
        /* bad hex */
        {"(1.000000) vcan0 18G#00", -EILSEQ},
        {"(1.000000) vcan0 181#0G", -EILSEQ},
        {"(1.000000) vcan0 181#012", -EILSEQ},
        {"(1.000000) vcan0 1810#00", -EILSEQ},
        {"(1.000000) vcan0 18#00", -EILSEQ},
        {"(1.000000) vcan0 #00", -EILSEQ},
        {"(1.000000) vcan0 800#00", -EILSEQ},
        {"(1.000000) vcan0 40000000#00", -EILSEQ},
        {"(1.000000) vcan0 181##G00", -EILSEQ},
        {"(1.000000) vcan0 181##", -EILSEQ},
        {"(1.000000) vcan0 181#R1x", -EILSEQ},
        {"(1.000000) vcan0 181#Rx", -EILSEQ},
        {"(1.000000) vcan0 20000004#R", -EILSEQ},
        {"(1.000000) vcan0 181#00 extra", -EILSEQ},
        {"(1.000000) vcan0 181#00.11", -EILSEQ},
        /* wrong length */
        {"(1.000000) vcan0 181#000102030405060708", -EBADMSG},
        {"(1.000000) vcan0 181##0000102030405060708", -EBADMSG},
        {"(1.000000) vcan0 181##0000102030405060708090A0B0C", -EBADMSG}, /* 13 bytes */
        {"(1.000000) vcan0 181#R9", -EBADMSG},
        /* missing fields */
        {"(1.000000)", -ENODATA},
        {"(1.000000) ", -ENODATA},
        {"(1.000000) vcan0", -ENODATA},
        {"(1.000000) vcan0   ", -ENODATA},
        {"(1.000000) vcan0 181", -ENODATA},
        {"(1.000000) vcan0 1810203", -ENODATA},
        /* interface name */
        {"(1.000000) abcdefghijklmnop 181#00", -ENAMETOOLONG},
    };
    struct drv_candump_rec r;
    memset(&r, 0x5A, sizeof(r));
    struct drv_candump_rec before = r;
    for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        int got = parse_str(cases[i].line, &r);
        if (got != cases[i].err)
            fail_msg("line \"%s\": got %d (%s), want %d (%s)", cases[i].line, got,
                     drv_candump_strerror(got), cases[i].err, drv_candump_strerror(cases[i].err));
    }
    assert_memory_equal(&r, &before, sizeof(r));
    assert_int_equal(parse_str("(1.000000) abcdefghijklmno 181#00", &r), 1); /* 15 chars: ok */
    /* 65 bytes of FD data: still wrong length, not overlong (line < 256) */
    char line[400];
    int n = snprintf(line, sizeof(line), "(1.000000) can1 181##0");
    for (int i = 0; i < 65; i++)
        n += snprintf(line + n, sizeof(line) - (size_t)n, "%02X", i);
    assert_int_equal(parse_str(line, &r), -EBADMSG);
    /* overlong: 257 characters before the newline; exactly 256 is judged on content */
    static const char head[] = "(1.000000) vcan0 181#00";
    memset(line, ' ', 257);
    memcpy(line, head, sizeof(head) - 1); /* a length-delimited line, no NUL needed */
    line[257] = '\n';
    assert_int_equal(drv_candump_parse(line, 258, &r), -EMSGSIZE);
    assert_int_equal(drv_candump_parse(line, 257, &r), -EMSGSIZE);
    assert_int_equal(drv_candump_parse(line, 256, &r), 1); /* trailing blanks are allowed */
    /* a NUL byte inside the line */
    char nul[] = "(1.000000) vcan0 181#00";
    nul[18] = '\0';
    assert_int_equal(drv_candump_parse(nul, sizeof(nul) - 1, &r), -EILSEQ);
    /* distinct codes */
    assert_string_equal(drv_candump_strerror(-EMSGSIZE), "overlong line");
    assert_string_equal(drv_candump_strerror(-EINVAL), "bad timestamp");
    assert_string_equal(drv_candump_strerror(-EILSEQ), "bad hex");
    assert_string_equal(drv_candump_strerror(-EBADMSG), "wrong length");
    assert_string_equal(drv_candump_strerror(-ENODATA), "missing fields");
}

/* Writer output against hand-written lines, character by character. */
static void test_format_exact(void **state)
{
    (void)state;
    struct drv_candump_rec r;
    memset(&r, 0, sizeof(r));
    r.sec = 1700000000;
    r.usec = 123456;
    strcpy(r.iface, "vcan0");
    r.frame.can_id = 0x181;
    r.frame.len = 8;
    const uint8_t b[8] = {0x01, 0x00, 0xE8, 0x03, 0x00, 0x00, 0xF4, 0xFF};
    memcpy(r.frame.data, b, 8);
    char buf[DRV_CANDUMP_BUF_SIZE];
    const char *want = "(1700000000.123456) vcan0 181#0100E8030000F4FF\n";
    assert_int_equal(drv_candump_format(&r, buf, sizeof(buf)), (int)strlen(want));
    assert_string_equal(buf, want);

    r.sec = 5;
    r.usec = 1;
    r.frame.can_id = 0x00A;
    r.frame.len = 1;
    r.frame.data[0] = 0xAB;
    drv_candump_format(&r, buf, sizeof(buf));
    assert_string_equal(buf, "(0000000005.000001) vcan0 00A#AB\n");

    r.frame.can_id = 0x1ABCDEF | CAN_EFF_FLAG;
    drv_candump_format(&r, buf, sizeof(buf));
    assert_string_equal(buf, "(0000000005.000001) vcan0 01ABCDEF#AB\n");

    r.frame.can_id = 0x123 | CAN_RTR_FLAG;
    r.frame.len = 0;
    drv_candump_format(&r, buf, sizeof(buf));
    assert_string_equal(buf, "(0000000005.000001) vcan0 123#R\n");
    r.frame.len = 4;
    drv_candump_format(&r, buf, sizeof(buf));
    assert_string_equal(buf, "(0000000005.000001) vcan0 123#R4\n");

    r.frame.can_id = CAN_ERR_FLAG | 0x4;
    r.frame.len = 8;
    memset(r.frame.data, 0, 8);
    r.frame.data[1] = 0x04;
    drv_candump_format(&r, buf, sizeof(buf));
    assert_string_equal(buf, "(0000000005.000001) vcan0 20000004#0004000000000000\n");

    const uint8_t fdb[16] = {0xD4, 0xC3, 0xB2, 0xA1, 0x01, 0x00, 0x00, 0xFF,
                             0xFF, 0xFF, 0x00, 0x00, 0x80, 0x56, 0x34, 0x12};
    r.frame.can_id = 0x182;
    r.frame.len = 16;
    r.frame.flags = CANFD_FDF | CANFD_BRS;
    memcpy(r.frame.data, fdb, 16);
    strcpy(r.iface, "can1");
    drv_candump_format(&r, buf, sizeof(buf));
    assert_string_equal(buf, "(0000000005.000001) can1 182##1D4C3B2A1010000FFFFFF000080563412\n");
    r.frame.len = 0;
    r.frame.flags = CANFD_FDF;
    drv_candump_format(&r, buf, sizeof(buf));
    assert_string_equal(buf, "(0000000005.000001) can1 182##0\n");
    /* an undefined flag bit (0x08) survives a round trip; FDF itself is implied by "##" */
    r.frame.flags = CANFD_FDF | 0x08 | CANFD_ESI;
    drv_candump_format(&r, buf, sizeof(buf));
    assert_string_equal(buf, "(0000000005.000001) can1 182##A\n");
}

static void test_format_errors(void **state)
{
    (void)state;
    struct drv_candump_rec r;
    memset(&r, 0, sizeof(r));
    strcpy(r.iface, "vcan0");
    r.frame.can_id = 0x181;
    r.frame.len = 8;
    char buf[DRV_CANDUMP_BUF_SIZE];
    /* "(0000000000.000000) vcan0 181#0000000000000000\n" is 47 characters + NUL */
    assert_int_equal(drv_candump_format(&r, buf, 48), 47);
    assert_int_equal(drv_candump_format(&r, buf, 47), -ENOBUFS);
    r.usec = 1000000;
    assert_int_equal(drv_candump_format(&r, buf, sizeof(buf)), -EINVAL);
    r.usec = 0;
    r.frame.len = 9;
    assert_int_equal(drv_candump_format(&r, buf, sizeof(buf)), -EINVAL);
    r.frame.flags = CANFD_FDF;
    r.frame.len = 13;
    assert_int_equal(drv_candump_format(&r, buf, sizeof(buf)), -EINVAL);
    r.frame.len = 65;
    assert_int_equal(drv_candump_format(&r, buf, sizeof(buf)), -EINVAL);
    r.frame.flags = 0;
    r.frame.len = 8;
    r.frame.can_id = 0x800; /* not 11-bit without CAN_EFF_FLAG */
    assert_int_equal(drv_candump_format(&r, buf, sizeof(buf)), -EINVAL);
    r.frame.can_id = 0x181;
    strcpy(r.iface, "");
    assert_int_equal(drv_candump_format(&r, buf, sizeof(buf)), -EINVAL);
    strcpy(r.iface, "a b");
    assert_int_equal(drv_candump_format(&r, buf, sizeof(buf)), -EINVAL);
    memset(r.iface, 'x', sizeof(r.iface)); /* not NUL-terminated */
    assert_int_equal(drv_candump_format(&r, buf, sizeof(buf)), -EINVAL);
}

/* Writer -> reader round trip: the canonical log and a sweep over lengths and IDs. */
static void test_round_trip(void **state)
{
    (void)state;
    struct drv_candump_rec recs[CANON_FRAMES + 4], back;
    size_t n = canonical(recs);
    assert_int_equal(n, CANON_FRAMES);
    char buf[DRV_CANDUMP_BUF_SIZE];
    for (size_t i = 0; i < n; i++) {
        int len = drv_candump_format(&recs[i], buf, sizeof(buf));
        assert_true(len > 0);
        assert_int_equal(drv_candump_parse(buf, (size_t)len, &back), 1);
        assert_rec_equal(&back, &recs[i]);
    }
    uint32_t x = 1;
    for (unsigned k = 0; k < 2000; k++) {
        struct drv_candump_rec r;
        memset(&r, 0, sizeof(r));
        x = x * 1664525u + 1013904223u;
        r.sec = x;
        r.usec = x % 1000000;
        snprintf(r.iface, sizeof(r.iface), "can%u", k % 100);
        unsigned kind = k % 4;
        r.frame.can_id = kind == 1 ? (x & CAN_EFF_MASK) | CAN_EFF_FLAG : (x >> 5) & CAN_SFF_MASK;
        if (kind == 2) {
            static const uint8_t fdl[] = {0, 1, 7, 8, 12, 16, 20, 24, 32, 48, 64};
            r.frame.flags = (uint8_t)(CANFD_FDF | (x >> 3 & 3));
            r.frame.len = fdl[k % 11];
        } else {
            r.frame.len = (uint8_t)(k % 9);
        }
        if (kind == 3 && k % 8 == 3)
            r.frame.can_id |= CAN_RTR_FLAG;
        for (unsigned i = 0; i < r.frame.len; i++)
            r.frame.data[i] = (uint8_t)(x >> (i % 24) ^ i * 37);
        int len = drv_candump_format(&r, buf, sizeof(buf));
        assert_true(len > 0);
        assert_int_equal(drv_candump_parse(buf, (size_t)len, &back), 1);
        assert_rec_equal(&back, &r);
    }
}

static int write_log(const char *path)
{
    struct drv_candump_rec recs[CANON_FRAMES + 4];
    size_t n = canonical(recs);
    FILE *f = fopen(path, "w");
    if (!f) {
        perror(path);
        return 1;
    }
    char buf[DRV_CANDUMP_BUF_SIZE];
    for (size_t i = 0; i < n; i++) {
        if (drv_candump_format(&recs[i], buf, sizeof(buf)) < 0)
            return 1;
        fputs(buf, f);
    }
    return fclose(f) != 0;
}

static int read_log(const char *path, int decode)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        perror(path);
        return 1;
    }
    struct drv_proto_ids ids;
    drv_proto_ids_default(&ids);
    char line[1024];
    int status = 0;
    while (fgets(line, sizeof(line), f)) {
        struct drv_candump_rec r;
        int k = drv_candump_parse(line, strlen(line), &r);
        if (k < 0) {
            printf("error %s\n", drv_candump_strerror(k));
            status = 1;
            continue;
        }
        if (k == 0)
            continue;
        const struct canfd_frame *fr = &r.frame;
        if (!decode) {
            if (fr->can_id & (CAN_ERR_FLAG | CAN_EFF_FLAG))
                printf("%08X %u", (unsigned)(fr->can_id & (CAN_ERR_FLAG | CAN_EFF_MASK)), fr->len);
            else
                printf("%03X %u", (unsigned)(fr->can_id & CAN_SFF_MASK), fr->len);
            if (fr->can_id & CAN_RTR_FLAG)
                printf(" R");
            else
                for (unsigned i = 0; i < fr->len; i++)
                    printf(" %02X", fr->data[i]);
            printf("\n");
            continue;
        }
        struct drv_proto_msg m;
        int e = drv_proto_decode(&ids, fr, &m);
        if (e == -ENOMSG && (fr->can_id & CAN_ERR_FLAG)) {
            printf("error-frame class=0x%X\n", (unsigned)(fr->can_id & CAN_ERR_MASK));
        } else if (e == -ENOMSG && (fr->can_id & CAN_RTR_FLAG)) {
            printf("remote id=0x%X len=%u\n", (unsigned)(fr->can_id & CAN_EFF_MASK), fr->len);
        } else if (e < 0) {
            printf("other id=0x%X err=%d\n", (unsigned)(fr->can_id & CAN_EFF_MASK), e);
        } else if (m.kind == DRV_PROTO_KIND_SAMPLES) {
            const struct drv_proto_samples *s = &m.u.samples;
            printf("samples node=%u %s index=%u n=%u raw=", s->node, s->fd ? "fd" : "classic",
                   (unsigned)s->index, s->n);
            for (unsigned i = 0; i < s->n; i++) {
                if (s->invalid & (1u << i))
                    printf("%sinvalid", i ? "," : "");
                else
                    printf("%s%d", i ? "," : "", (int)s->raw[i]);
            }
            printf("\n");
        } else {
            const struct drv_proto_status *st = &m.u.status;
            printf("status node=%u counter=%u temp_centi=%d flags=0x%02X rate=%u\n", st->node,
                   (unsigned)st->counter, st->temp_centi, st->flags, st->rate_code);
        }
    }
    fclose(f);
    return status;
}

/* The stdio writer: the time epoch + t rounded to the microsecond, a line the reader parses back
 * to the same frame; bad time and interface refused, nothing written. */
static void test_write_stream(void **state)
{
    (void)state;
    char buf[512] = {0};
    FILE *f = fmemopen(buf, sizeof(buf), "w");
    assert_non_null(f);
    struct canfd_frame fr = {.can_id = 0x181, .len = 8, .data = {1, 2, 3, 4, 5, 6, 7, 8}};
    assert_int_equal(drv_candump_write(f, 1767225600.0 + 12.3456784, "vcan0", &fr), 0);
    assert_int_equal(drv_candump_write(f, -1.0, "vcan0", &fr), -EINVAL);
    assert_int_equal(drv_candump_write(f, 1e12, "vcan0", &fr), -EINVAL);
    assert_int_equal(drv_candump_write(f, 1.0, "", &fr), -EINVAL);
    assert_int_equal(drv_candump_write(f, 1.0, "a_name_of_16_chr", &fr), -EINVAL);
    fclose(f);
    assert_string_equal(buf, "(1767225612.345678) vcan0 181#0102030405060708\n");
    struct drv_candump_rec r;
    assert_int_equal(parse_str(buf, &r), 1);
    assert_int_equal(r.frame.can_id, 0x181);
    assert_memory_equal(r.frame.data, fr.data, 8);
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--write-log") == 0)
        return write_log(argv[2]);
    if (argc == 3 && strcmp(argv[1], "--parse-log") == 0)
        return read_log(argv[2], 0);
    if (argc == 3 && strcmp(argv[1], "--decode-log") == 0)
        return read_log(argv[2], 1);
    if (argc != 1) {
        fprintf(stderr, "usage: %s [--write-log|--parse-log|--decode-log FILE]\n", argv[0]);
        return 2;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_classic),          cmocka_unit_test(test_parse_fd),
        cmocka_unit_test(test_parse_remote_error_eff), cmocka_unit_test(test_blank_and_comment),
        cmocka_unit_test(test_parse_errors),           cmocka_unit_test(test_format_exact),
        cmocka_unit_test(test_format_errors),          cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_write_stream),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
