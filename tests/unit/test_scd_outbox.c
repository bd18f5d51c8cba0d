/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Tests of the on-disk outbox (daemon/lib/scd_outbox.h) on real files in a temporary directory,
 * including a child process killed with SIGKILL while it appends.
 *
 * Expectations are independent of the implementation: the CRC-32 check value of "123456789"
 * is the published 0xCBF43926; record sizes come from the documented format (24-byte header +
 * topic + payload); everything else is exact counting (ids, order, bytes): no tolerance applies
 * because nothing here is approximate. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* The module itself, to reach the descriptors it writes through: a full disk is /dev/full put
 * in place of the log (every write fails with ENOSPC, as on a full file system), a directory
 * where no file can be made is /proc put in place of the state directory. */
#include "daemon/lib/scd_outbox.c"

#define TEST_TMPDIR_PREFIX "scd_outbox"
#include "tests/unit/test_swap_fd.h"
#include "tests/unit/test_tmpdir.h"

static struct scd_outbox *open_ob(uint64_t max_bytes, int *ret_err)
{
    struct scd_outbox_params p;
    struct scd_outbox *o = NULL;
    scd_outbox_params_default(&p);
    p.dir = dir;
    p.id_seed = 1;
    if (max_bytes)
        p.max_bytes = max_bytes;
    int r = scd_outbox_new(&p, &o);
    if (ret_err)
        *ret_err = r;
    return r == 0 ? o : NULL;
}

static void append_n(struct scd_outbox *o, int n, size_t payload_len)
{
    char *buf = malloc(payload_len + 32);
    assert_non_null(buf);
    for (int i = 0; i < n; i++) {
        uint64_t id = scd_outbox_next_id(o);
        memset(buf, 'a' + (int)(id % 26), payload_len);
        int len = snprintf(buf, payload_len + 32, "{\"msg_id\":%llu}", (unsigned long long)id);
        if ((size_t)len < payload_len)
            buf[len] = ' '; /* keep the requested length: the id text, then filler */
        assert_int_equal(scd_outbox_append(o, id, "b/win", buf,
                                           payload_len > (size_t)len ? payload_len : (size_t)len,
                                           false, 1),
                         0);
    }
    free(buf);
}

static off_t file_size(const char *name)
{
    char path[512];
    struct stat st;
    snprintf(path, sizeof(path), "%s/%s", dir, name);
    return stat(path, &st) == 0 ? st.st_size : -1;
}

static void test_crc32_check_value(void **state)
{
    (void)state;
    /* The CRC-32/ISO-HDLC check value from the CRC catalogue (same as zlib's crc32). */
    assert_int_equal(scd_outbox_crc32(0, "123456789", 9), 0xcbf43926u);
    /* Chaining: crc(a+b) = crc(crc(a), b). */
    assert_int_equal(scd_outbox_crc32(scd_outbox_crc32(0, "1234", 4), "56789", 5), 0xcbf43926u);
}

/* The bytes of one record, written by hand from the format in scd_outbox.h (integers
 * little-endian; an id whose eight bytes all differ, so a byte-order or width slip shows). */
static void test_record_bytes(void **state)
{
    (void)state;
    struct scd_outbox_params p;
    struct scd_outbox *o = NULL;
    scd_outbox_params_default(&p);
    p.dir = dir;
    p.id_seed = 0x0102030405060708ull;
    assert_int_equal(scd_outbox_new(&p, &o), 0);
    assert_int_equal(scd_outbox_append(o, 0x0102030405060708ull, "b/w", "xy", 2, true, 2), 0);
    o = scd_outbox_free(o);
    static const unsigned char want[] = {0x53, 0x4f, 0x42, 0x31, /* magic 0x31424f53, "SOB1" */
                                         0,    0,    0,    0,    /* crc: checked below */
                                         0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01, /* id */
                                         0x03, 0x00,             /* topic_len */
                                         0x01,                   /* flags: retain */
                                         0x02,                   /* qos */
                                         0x02, 0x00, 0x00, 0x00, /* payload_len */
                                         'b',  '/',  'w',  'x',  'y'};
    unsigned char got[sizeof(want) + 1];
    char path[512];
    snprintf(path, sizeof(path), "%s/outbox.log", dir);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    assert_int_equal(fread(got, 1, sizeof(got), f), sizeof(want));
    fclose(f);
    assert_memory_equal(got, want, 4);
    assert_memory_equal(got + 8, want + 8, sizeof(want) - 8);
    uint32_t crc =
        (uint32_t)got[4] | (uint32_t)got[5] << 8 | (uint32_t)got[6] << 16 | (uint32_t)got[7] << 24;
    assert_int_equal(crc, scd_outbox_crc32(0, want + 8, sizeof(want) - 8));
}

static void test_append_reopen_in_order(void **state)
{
    (void)state;
    struct scd_outbox *o = open_ob(0, NULL);
    struct scd_outbox_rec rec;
    struct scd_outbox_stats st;

    assert_non_null(o);
    assert_int_equal(scd_outbox_next_id(o), 1); /* id_seed = 1 */
    append_n(o, 5, 100);
    /* 5 records of 24 + 5 ("b/win") + 100 bytes = 645 bytes, written durably. */
    assert_int_equal(file_size("outbox.log"), 5 * (24 + 5 + 100));
    scd_outbox_free(o);

    o = open_ob(0, NULL);
    assert_non_null(o);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.loaded, 5);
    assert_int_equal(st.torn_bytes, 0);
    assert_int_equal(scd_outbox_next_id(o), 6);
    uint64_t after = 0;
    for (uint64_t want = 1; want <= 5; want++) {
        assert_int_equal(scd_outbox_next_after(o, after, &rec), 0);
        assert_int_equal(rec.id, want);
        assert_string_equal(rec.topic, "b/win");
        assert_int_equal(rec.len, 100);
        assert_int_equal(rec.qos, 1);
        assert_false(rec.retain);
        char head[32];
        int hl = snprintf(head, sizeof(head), "{\"msg_id\":%llu}", (unsigned long long)want);
        assert_memory_equal(rec.payload, head, (size_t)hl);
        after = rec.id;
    }
    assert_int_equal(scd_outbox_next_after(o, after, &rec), -ENOENT);
    scd_outbox_free(o);
}

static void test_wrong_id_and_bad_args(void **state)
{
    (void)state;
    struct scd_outbox *o = open_ob(0, NULL);
    assert_non_null(o);
    assert_int_equal(scd_outbox_append(o, 0, "t", "x", 1, false, 1), -EINVAL);
    assert_int_equal(scd_outbox_append(o, 1, "", "x", 1, false, 1), -EINVAL);  /* no topic */
    assert_int_equal(scd_outbox_append(o, 1, "t", "x", 1, false, 3), -EINVAL); /* qos 3 */
    assert_int_equal(scd_outbox_pending(o), 0);
    /* ids at or above the next one, gaps allowed; below it: -EALREADY, nothing stored */
    assert_int_equal(scd_outbox_append(o, 1, "t", "x", 1, false, 1), 0);
    assert_int_equal(scd_outbox_append(o, 1, "t", "y", 1, false, 1), -EALREADY);
    assert_int_equal(scd_outbox_append(o, 10, "t", "z", 1, false, 1), 0);
    assert_int_equal(scd_outbox_append(o, 5, "t", "w", 1, false, 1), -EALREADY);
    assert_int_equal(scd_outbox_next_id(o), 11);
    assert_int_equal(scd_outbox_pending(o), 2);
    scd_outbox_free(o);
    o = open_ob(0, NULL);
    assert_int_equal(scd_outbox_pending(o), 2);
    assert_int_equal(scd_outbox_next_id(o), 11);
    scd_outbox_free(o);
}

/* Slot ids: base + seq * 64 + j, the base kept over a reopen (in the meta), and above every id
 * used by an outbox that had none (an older version's). */
static void test_slot_ids(void **state)
{
    (void)state;
    struct scd_outbox *o = open_ob(0, NULL); /* id_seed 1: base 1 */
    assert_int_equal(scd_outbox_slot_id(o, 0, 0), 1);
    assert_int_equal(scd_outbox_slot_id(o, 3, 2), 1 + 3 * 64 + 2);
    assert_int_equal(scd_outbox_slot_id(o, 3, 64), 0);
    assert_int_equal(scd_outbox_slot_id(o, SCD_OUTBOX_ID_MAX / 64, 0), 0);
    uint64_t id = scd_outbox_slot_id(o, 3, 0);
    assert_int_equal(scd_outbox_append(o, id, "t", "w", 1, false, 1), 0);
    scd_outbox_free(o);
    o = open_ob(0, NULL);
    assert_int_equal(scd_outbox_slot_id(o, 3, 0), id);
    assert_int_equal(scd_outbox_append(o, id, "t", "w", 1, false, 1), -EALREADY);
    scd_outbox_free(o);
    /* a meta of an older version (no base): the base is the next id */
    char path[512];
    snprintf(path, sizeof(path), "%s/outbox.meta", dir);
    FILE *f = fopen(path, "w");
    fprintf(f, "{\"format\":\"scourd-outbox\",\"version\":1,\"acked\":0,\"next\":%llu}",
            (unsigned long long)id + 1);
    fclose(f);
    o = open_ob(0, NULL);
    assert_int_equal(scd_outbox_slot_id(o, 0, 0), id + 1);
    scd_outbox_free(o);
}

/* A full disk: the records are kept in memory, in order, not handed out, the error is ENOSPC
 * (not EIO); the oldest are dropped past the memory bound (4096 bytes: 3 records of 1029); when
 * space is back the rest is written in order and handed out. */
static void test_disk_full_kept_in_memory(void **state)
{
    (void)state;
    struct scd_outbox_params p;
    struct scd_outbox *o = NULL;
    struct scd_outbox_stats st;
    struct scd_outbox_rec rec;
    int saved;

    scd_outbox_params_default(&p);
    p.dir = dir;
    p.id_seed = 1;
    p.mem_max_bytes = 4096;
    assert_int_equal(scd_outbox_new(&p, &o), 0);
    append_n(o, 2, 1000);
    swap_fd(o->log_fd, "/dev/full", &saved);
    append_n(o, 2, 1000); /* ids 3, 4: in memory */
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.error, -ENOSPC);
    assert_int_equal(st.unstored, 2);
    assert_int_equal(st.unstored_bytes, 2 * 1029);
    assert_int_equal(st.pending, 4);
    assert_int_equal(scd_outbox_pending(o), 4);
    assert_int_equal(scd_outbox_next_after(o, 2, &rec), -ENOENT); /* not handed out */
    assert_int_equal(scd_outbox_retry(o), -ENOSPC);
    assert_int_equal(scd_outbox_flush(o), -ENOSPC);
    /* 3 more: 3 x 1029 fit in 4096, 4 do not: id 6 drops 3, id 7 drops 4; 5..7 stay */
    char buf[1000];
    memset(buf, 'q', sizeof(buf));
    assert_int_equal(scd_outbox_append(o, 5, "b/win", buf, sizeof(buf), false, 1), 0);
    assert_int_equal(scd_outbox_append(o, 6, "b/win", buf, sizeof(buf), false, 1), 1);
    assert_int_equal(scd_outbox_append(o, 7, "b/win", buf, sizeof(buf), false, 1), 1);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.dropped_unstored, 2);
    assert_int_equal(st.unstored, 3);
    assert_int_equal(file_size("outbox.log"), 2 * 1029); /* nothing partial left */
    swap_fd(o->log_fd, NULL, &saved);
    assert_int_equal(scd_outbox_retry(o), 0);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.error, 0);
    assert_int_equal(st.unstored, 0);
    assert_int_equal(st.pending, 5);
    assert_int_equal(file_size("outbox.log"), 5 * 1029);
    uint64_t want[] = {1, 2, 5, 6, 7}, after = 0;
    for (size_t i = 0; i < 5; i++) {
        assert_int_equal(scd_outbox_next_after(o, after, &rec), 0);
        assert_int_equal(rec.id, want[i]);
        after = rec.id;
    }
    scd_outbox_free(o);
    o = open_ob(0, NULL);
    assert_int_equal(scd_outbox_pending(o), 5);
    assert_int_equal(scd_outbox_next_id(o), 8);
    scd_outbox_free(o);
}

/* The outbox at its cap in a directory where no file can be made: the compaction that would
 * make room fails, so the new record waits in memory; nothing acknowledged-but-kept or pending
 * is dropped for it. With the directory back, the record is stored. */
static void test_compaction_fails_kept_in_memory(void **state)
{
    (void)state;
    struct scd_outbox *o = open_ob(4096, NULL);
    struct scd_outbox_stats st;
    int saved;
    char buf[1000];

    append_n(o, 3, 1000); /* 3087 bytes */
    assert_int_equal(scd_outbox_ack(o, 1), 0);
    swap_fd(o->dirfd, "/proc", &saved);
    memset(buf, 'z', sizeof(buf));
    assert_int_equal(scd_outbox_append(o, 4, "b/win", buf, sizeof(buf), false, 1), 0);
    scd_outbox_get_stats(o, &st);
    assert_true(st.error < 0 && st.error != -EIO);
    assert_int_equal(st.unstored, 1);
    assert_int_equal(st.dropped_full, 0);
    assert_int_equal(st.pending, 3);
    assert_int_equal(file_size("outbox.log"), 3 * 1029);
    swap_fd(o->dirfd, NULL, &saved);
    assert_int_equal(scd_outbox_flush(o), 0);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.error, 0);
    assert_int_equal(st.unstored, 0);
    assert_int_equal(st.dropped_full, 0); /* compaction of id 1 made the room */
    assert_int_equal(file_size("outbox.log"), 3 * 1029);
    scd_outbox_free(o);
}

static void test_ack_head_persisted(void **state)
{
    (void)state;
    struct scd_outbox *o = open_ob(0, NULL);
    struct scd_outbox_rec rec;
    struct scd_outbox_stats st;

    append_n(o, 5, 50);
    assert_int_equal(scd_outbox_ack(o, 1), 0);
    assert_int_equal(scd_outbox_ack(o, 2), 0);
    assert_int_equal(scd_outbox_ack(o, 4), 0);       /* out of order: head stays at 2 */
    assert_int_equal(scd_outbox_ack(o, 4), -ENOENT); /* duplicate PUBACK */
    assert_int_equal(scd_outbox_ack(o, 99), -ENOENT);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.acked_id, 2);
    assert_int_equal(st.pending, 2); /* 3 and 5 */
    assert_int_equal(scd_outbox_next_after(o, 0, &rec), 0);
    assert_int_equal(rec.id, 3);
    assert_int_equal(scd_outbox_next_after(o, 3, &rec), 0);
    assert_int_equal(rec.id, 5); /* 4 is acknowledged: skipped */
    assert_int_equal(scd_outbox_flush(o), 0);
    /* Crash now (no further flush): what survives is the persisted head 2, so 3, 4, 5 come
     * back; 4 again is the documented at-least-once duplicate. Simulate the crash by reading
     * the files from a second instance while the first is still open. */
    struct scd_outbox *o2 = open_ob(0, NULL);
    assert_non_null(o2);
    scd_outbox_get_stats(o2, &st);
    assert_int_equal(st.loaded, 3);
    assert_int_equal(scd_outbox_next_after(o2, 0, &rec), 0);
    assert_int_equal(rec.id, 3);
    scd_outbox_free(o2);
    scd_outbox_free(o);
}

static void test_compaction_keeps_ids_unique(void **state)
{
    (void)state;
    struct scd_outbox *o = open_ob(0, NULL);
    struct scd_outbox_stats st;

    append_n(o, 5, 50);
    for (uint64_t id = 1; id <= 5; id++)
        assert_int_equal(scd_outbox_ack(o, id), 0);
    assert_int_equal(scd_outbox_flush(o), 0); /* all acknowledged: the log is emptied */
    assert_int_equal(file_size("outbox.log"), 0);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.compactions, 1);
    scd_outbox_free(o);
    /* The log no longer proves that ids 1..5 were used; the meta must, or id 1 would be reused
     * and a consumer de-duplicating by id would drop the next message. */
    o = open_ob(0, NULL);
    assert_int_equal(scd_outbox_pending(o), 0);
    assert_int_equal(scd_outbox_next_id(o), 6);
    scd_outbox_free(o);
}

/* A crash mid-write leaves part of a record at the end: it is cut, saved aside, never used. */
static void test_torn_tail_set_aside(void **state)
{
    (void)state;
    struct scd_outbox *o = open_ob(0, NULL);
    struct scd_outbox_stats st;
    const off_t rec = 24 + 5 + 200;

    append_n(o, 3, 200);
    scd_outbox_free(o);
    char path[512];
    snprintf(path, sizeof(path), "%s/outbox.log", dir);
    assert_int_equal(truncate(path, 3 * rec - 100), 0); /* the third record is torn */

    o = open_ob(0, NULL);
    assert_non_null(o);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.loaded, 2);
    assert_int_equal(st.torn_bytes, rec - 100);
    assert_int_equal(file_size("outbox.log"), 2 * rec);
    assert_int_equal(count_files("outbox.log.torn-"), 1);
    assert_int_equal(file_size(st.last_aside), rec - 100);
    /* The torn record's id was never confirmed, so 3 may be reused: the next append is 3. */
    assert_int_equal(scd_outbox_next_id(o), 3);
    append_n(o, 1, 10);
    scd_outbox_free(o);
    o = open_ob(0, NULL);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.loaded, 3);
    assert_int_equal(st.torn_bytes, 0);
    scd_outbox_free(o);
}

/* A flipped bit in a record fails its CRC: it and everything after it is set aside. */
static void test_corrupt_record_crc(void **state)
{
    (void)state;
    struct scd_outbox *o = open_ob(0, NULL);
    struct scd_outbox_stats st;
    const off_t rec = 24 + 5 + 64;

    append_n(o, 3, 64);
    scd_outbox_free(o);
    char path[512];
    snprintf(path, sizeof(path), "%s/outbox.log", dir);
    int fd = open(path, O_RDWR);
    unsigned char c;
    assert_int_equal(pread(fd, &c, 1, rec + 24 + 5 + 30), 1); /* payload of record 2 */
    c ^= 0x10;
    assert_int_equal(pwrite(fd, &c, 1, rec + 24 + 5 + 30), 1);
    close(fd);

    o = open_ob(0, NULL);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.loaded, 1);
    assert_int_equal(st.torn_bytes, 2 * rec);
    assert_int_equal(file_size("outbox.log"), rec);
    scd_outbox_free(o);
}

static void test_corrupt_meta_set_aside(void **state)
{
    (void)state;
    struct scd_outbox *o = open_ob(0, NULL);
    struct scd_outbox_stats st;

    append_n(o, 4, 20);
    scd_outbox_ack(o, 1);
    scd_outbox_ack(o, 2);
    scd_outbox_flush(o);
    scd_outbox_free(o);
    char path[512];
    snprintf(path, sizeof(path), "%s/outbox.meta", dir);
    FILE *f = fopen(path, "w");
    fputs("{\"format\":\"scourd-outbox\",\"version\":99,\"acked\":2,\"next\":5}", f);
    fclose(f);

    o = open_ob(0, NULL);
    assert_non_null(o);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.meta_corrupt, 1);
    assert_int_equal(count_files("outbox.meta.corrupt-"), 1);
    /* renamed, not read again; a new one is written at once (it holds the slot id base) */
    assert_true(file_size("outbox.meta") > 0);
    /* Not trusted: the head is taken as 0, so the 2 acknowledged records still in the log are
     * sent again (duplicates, not loss). */
    assert_int_equal(st.loaded, 4);
    assert_int_equal(scd_outbox_next_id(o), 5);
    scd_outbox_free(o);
}

/* max_bytes 4096, records of 24 + 5 + 1000 = 1029 bytes: 3 fit (3087), a 4th (4116) drops the
 * oldest. */
static void test_full_drops_oldest(void **state)
{
    (void)state;
    struct scd_outbox *o = open_ob(4096, NULL);
    struct scd_outbox_stats st;
    struct scd_outbox_rec rec;
    char buf[1000];

    append_n(o, 3, 1000);
    memset(buf, 'z', sizeof(buf));
    assert_int_equal(scd_outbox_append(o, 4, "b/win", buf, sizeof(buf), false, 1), 1);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.dropped_full, 1);
    assert_int_equal(st.pending, 3);
    assert_int_equal(file_size("outbox.log"), 3 * 1029);
    assert_int_equal(scd_outbox_next_after(o, 0, &rec), 0);
    assert_int_equal(rec.id, 2);
    /* A record larger than the whole cap is refused and drops nothing. */
    char big[4096];
    memset(big, 'y', sizeof(big));
    assert_int_equal(scd_outbox_append(o, 5, "b/win", big, sizeof(big), false, 1), -EMSGSIZE);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.pending, 3);
    scd_outbox_free(o);
    o = open_ob(4096, NULL);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.loaded, 3);
    assert_int_equal(scd_outbox_next_after(o, 0, &rec), 0);
    assert_int_equal(rec.id, 2);
    scd_outbox_free(o);
}

/* Reopened with a smaller cap than the records were written under: the oldest are dropped as
 * for a full outbox (the daemon starts rather than refusing to). 5 x 1029 bytes, cap 4096: 3
 * fit (3087). */
static void test_lower_cap_at_open(void **state)
{
    (void)state;
    struct scd_outbox *o = open_ob(8192, NULL);
    struct scd_outbox_stats st;
    struct scd_outbox_rec rec;

    append_n(o, 5, 1000);
    scd_outbox_free(o);
    o = open_ob(4096, NULL);
    assert_non_null(o);
    scd_outbox_get_stats(o, &st);
    assert_int_equal(st.loaded, 5);
    assert_int_equal(st.dropped_full, 2);
    assert_int_equal(st.pending, 3);
    assert_int_equal(file_size("outbox.log"), 3 * 1029);
    assert_int_equal(scd_outbox_next_after(o, 0, &rec), 0);
    assert_int_equal(rec.id, 3);
    assert_int_equal(scd_outbox_next_id(o), 6); /* ids 1, 2 are gone but never reused */
    scd_outbox_free(o);
    o = open_ob(4096, NULL);
    assert_int_equal(scd_outbox_next_id(o), 6);
    assert_int_equal(scd_outbox_pending(o), 3);
    scd_outbox_free(o);
}

static void test_seed_from_clock(void **state)
{
    (void)state;
    struct scd_outbox_params p;
    struct scd_outbox *o = NULL;
    struct timespec a, b;

    scd_outbox_params_default(&p);
    p.dir = dir;
    clock_gettime(CLOCK_REALTIME, &a);
    assert_int_equal(scd_outbox_new(&p, &o), 0);
    clock_gettime(CLOCK_REALTIME, &b);
    uint64_t lo = (uint64_t)a.tv_sec * 1000000u + (uint64_t)a.tv_nsec / 1000u;
    uint64_t hi = (uint64_t)b.tv_sec * 1000000u + (uint64_t)b.tv_nsec / 1000u;
    assert_in_range(scd_outbox_next_id(o), lo, hi);
    scd_outbox_free(o);
}

/* A child appends as fast as it can and reports every id that append() confirmed; it is killed
 * with SIGKILL at some point. Every confirmed id must be in the reopened outbox, ids must be
 * consecutive from 1 (no hole, no reordering), and a record caught mid-write may only be cut. */
static void test_sigkill_mid_append(void **state)
{
    (void)state;
    int pfd[2];
    assert_int_equal(pipe(pfd), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        close(pfd[0]);
        struct scd_outbox *o = open_ob(67108864u, NULL);
        char payload[3000];
        memset(payload, 'k', sizeof(payload));
        if (!o)
            _exit(2);
        for (;;) {
            uint64_t id = scd_outbox_next_id(o);
            if (scd_outbox_append(o, id, "b/win", payload, sizeof(payload), false, 1) != 0)
                _exit(3);
            if (write(pfd[1], &id, sizeof(id)) != sizeof(id))
                _exit(4);
        }
    }
    close(pfd[1]);
    uint64_t id = 0, confirmed = 0;
    while (confirmed < 40 && read(pfd[0], &id, sizeof(id)) == sizeof(id))
        confirmed = id;
    kill(pid, SIGKILL);
    int status;
    waitpid(pid, &status, 0);
    assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    while (read(pfd[0], &id, sizeof(id)) == sizeof(id)) /* drain what was confirmed */
        confirmed = id;
    close(pfd[0]);

    struct scd_outbox *o = open_ob(67108864u, NULL);
    struct scd_outbox_stats st;
    struct scd_outbox_rec rec;
    assert_non_null(o);
    scd_outbox_get_stats(o, &st);
    uint64_t expect = 1, after = 0;
    while (scd_outbox_next_after(o, after, &rec) == 0) {
        assert_int_equal(rec.id, expect);
        assert_int_equal(rec.len, 3000);
        expect++;
        after = rec.id;
    }
    /* expect - 1 = last id present: at least every confirmed one, at most one more (written
     * and synced but killed before it could report). */
    assert_in_range(expect - 1, confirmed, confirmed + 1);
    assert_int_equal(file_size("outbox.log"), (off_t)((expect - 1) * (24 + 5 + 3000)));
    print_message("# sigkill: %llu confirmed, %llu present, %llu torn bytes cut\n",
                  (unsigned long long)confirmed, (unsigned long long)(expect - 1),
                  (unsigned long long)st.torn_bytes);
    scd_outbox_free(o);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc32_check_value),
        cmocka_unit_test_setup_teardown(test_record_bytes, setup, teardown),
        cmocka_unit_test_setup_teardown(test_append_reopen_in_order, setup, teardown),
        cmocka_unit_test_setup_teardown(test_wrong_id_and_bad_args, setup, teardown),
        cmocka_unit_test_setup_teardown(test_slot_ids, setup, teardown),
        cmocka_unit_test_setup_teardown(test_disk_full_kept_in_memory, setup, teardown),
        cmocka_unit_test_setup_teardown(test_compaction_fails_kept_in_memory, setup, teardown),
        cmocka_unit_test_setup_teardown(test_ack_head_persisted, setup, teardown),
        cmocka_unit_test_setup_teardown(test_compaction_keeps_ids_unique, setup, teardown),
        cmocka_unit_test_setup_teardown(test_torn_tail_set_aside, setup, teardown),
        cmocka_unit_test_setup_teardown(test_corrupt_record_crc, setup, teardown),
        cmocka_unit_test_setup_teardown(test_corrupt_meta_set_aside, setup, teardown),
        cmocka_unit_test_setup_teardown(test_full_drops_oldest, setup, teardown),
        cmocka_unit_test_setup_teardown(test_lower_cap_at_open, setup, teardown),
        cmocka_unit_test_setup_teardown(test_seed_from_clock, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sigkill_mid_append, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
