/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Tests of the state directory (daemon/lib/scd_state.h) and the atomic file primitives
 * (daemon/lib/scd_file.h) on real files, including a writer killed with SIGKILL mid-replace.
 *
 * Expectations: documents compare equal to what was saved as JSON values (jansson's json_equal,
 * exact); file names and counts follow the documented layout; all checks are exact (no numeric
 * approximation is involved). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <jansson.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "daemon/lib/scd_file.h"
/* The module itself, to reach its descriptors: /dev/full in place of the history file is a full
 * disk (ENOSPC), /proc in place of the directory one where no file can be made. */
#include "daemon/lib/scd_state.c"

#define TEST_TMPDIR_PREFIX "scd_state"
#include "tests/unit/test_swap_fd.h"
#include "tests/unit/test_tmpdir.h"

static struct scd_state *open_state(unsigned history_max)
{
    struct scd_state_params p;
    struct scd_state *s = NULL;
    scd_state_params_default(&p);
    p.dir = dir;
    if (history_max)
        p.history_max = history_max;
    assert_int_equal(scd_state_new(&p, &s), 0);
    return s;
}

static void write_file(const char *name, const char *text)
{
    char path[512];
    snprintf(path, sizeof(path), "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static char *read_file(const char *name)
{
    char path[512];
    snprintf(path, sizeof(path), "%s/%s", dir, name);
    FILE *f = fopen(path, "r");
    if (!f)
        return NULL;
    static char buf[1 << 16];
    size_t n = fread(buf, 1, sizeof(buf) - 1, f);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

static int file_lines(const char *name)
{
    char *t = read_file(name);
    int n = 0;
    if (!t)
        return -1;
    for (; *t; t++)
        n += *t == '\n';
    return n;
}

static void test_atomic_replace(void **state)
{
    (void)state;
    int dfd = open(dir, O_RDONLY | O_DIRECTORY);
    assert_int_equal(scd_file_write_atomic(dfd, "x.json", "old", 3, 0600), 0);
    assert_int_equal(scd_file_write_atomic(dfd, "x.json", "new!", 4, 0600), 0);
    assert_string_equal(read_file("x.json"), "new!");
    assert_int_equal(count_files("x.json.tmp-"), 0); /* no temporary left behind */
    struct stat st;
    assert_int_equal(fstatat(dfd, "x.json", &st, 0), 0);
    assert_int_equal(st.st_mode & 0777, 0600);
    assert_int_equal(scd_file_write_atomic(dfd, "../escape", "x", 1, 0600), -EINVAL);
    close(dfd);
}

/* A child replaces a 256 KiB file again and again with all-'A' or all-'B' content and is
 * killed with SIGKILL at an arbitrary moment; the file must always be one whole version. */
static void test_atomic_replace_sigkill(void **state)
{
    (void)state;
    enum { SIZE = 256 * 1024, ROUNDS = 8 };
    static char want_a[SIZE], want_b[SIZE];
    memset(want_a, 'A', SIZE);
    memset(want_b, 'B', SIZE);
    int dfd = open(dir, O_RDONLY | O_DIRECTORY);
    assert_int_equal(scd_file_write_atomic(dfd, "f.bin", want_a, SIZE, 0600), 0);
    for (int round = 0; round < ROUNDS; round++) {
        int pfd[2];
        assert_int_equal(pipe(pfd), 0);
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            for (unsigned i = 0;; i++) {
                if (scd_file_write_atomic(dfd, "f.bin", i % 2 ? want_b : want_a, SIZE, 0600))
                    _exit(3);
                if (i == 2 && write(pfd[1], "x", 1) != 1)
                    _exit(4);
            }
        }
        char c;
        assert_int_equal(read(pfd[0], &c, 1), 1); /* it is well into its loop */
        usleep(1000u * (unsigned)(round * 3));    /* vary the moment of the kill */
        kill(pid, SIGKILL);
        waitpid(pid, NULL, 0);
        close(pfd[0]);
        close(pfd[1]);
        char *data = NULL;
        size_t len = 0;
        assert_int_equal(scd_file_read_all(dfd, "f.bin", (size_t)SIZE * 2, &data, &len), 0);
        assert_int_equal(len, SIZE);
        assert_true(memcmp(data, want_a, SIZE) == 0 || memcmp(data, want_b, SIZE) == 0);
        free(data);
    }
    close(dfd);
    /* Temporaries of the killed writers (some rounds leave one) are removed at the next open. */
    int left = count_files("f.bin.tmp-");
    struct scd_state *s = open_state(0);
    struct scd_state_stats st;
    scd_state_get_stats(s, &st);
    assert_int_equal(st.stale_tmp_removed, left);
    assert_int_equal(count_files("f.bin.tmp-"), 0);
    assert_int_equal(count_files("f.bin"), 1);
    print_message("# %d of %d kills left a temporary file\n", left, ROUNDS);
    scd_state_free(s);
}

static void test_set_aside_never_overwrites(void **state)
{
    (void)state;
    int dfd = open(dir, O_RDONLY | O_DIRECTORY);
    char n1[SCD_FILE_NAME_MAX], n2[SCD_FILE_NAME_MAX];
    const time_t t = 1767323045; /* 2026-01-02T03:04:05Z */
    write_file("a.json", "one");
    assert_int_equal(scd_file_set_aside(dfd, "a.json", "corrupt", t, n1, sizeof(n1)), 0);
    assert_string_equal(n1, "a.json.corrupt-20260102T030405Z");
    write_file("a.json", "two");
    assert_int_equal(scd_file_set_aside(dfd, "a.json", "corrupt", t, n2, sizeof(n2)), 0);
    assert_string_equal(n2, "a.json.corrupt-20260102T030405Z-1");
    assert_string_equal(read_file(n1), "one");
    assert_string_equal(read_file(n2), "two");
    assert_int_equal(scd_file_set_aside(dfd, "a.json", "corrupt", t, NULL, 0), -ENOENT);
    close(dfd);
}

static void test_baseline_roundtrip(void **state)
{
    (void)state;
    struct scd_state *s = open_state(0);
    const char *data = "{\"baseline\":{\"n\":50,\"f_mean\":1.8123456789012345,\"msr\":-0.75},"
                       "\"alert_id\":7,\"names\":[\"S1\",\"S2\"]}";
    char *back = NULL;

    assert_int_equal(scd_state_load_json(s, SCD_STATE_BASELINE, 0, &back), -ENOENT);
    assert_int_equal(scd_state_save_json(s, SCD_STATE_BASELINE, data, 1767323045), 0);
    assert_int_equal(scd_state_load_json(s, SCD_STATE_BASELINE, 0, &back), 0);
    json_t *a = json_loads(data, 0, NULL), *b = json_loads(back, 0, NULL);
    assert_true(json_equal(a, b)); /* doubles too: jansson writes 17 significant digits */
    json_decref(a);
    json_decref(b);
    free(back);
    /* The envelope as documented. */
    json_t *env = json_loads(read_file(SCD_STATE_BASELINE), 0, NULL);
    assert_non_null(env);
    assert_string_equal(json_string_value(json_object_get(env, "format")), "scourd-state");
    assert_int_equal(json_integer_value(json_object_get(env, "version")), 1);
    assert_string_equal(json_string_value(json_object_get(env, "saved_utc")),
                        "2026-01-02T03:04:05Z");
    json_decref(env);
    assert_int_equal(scd_state_save_json(s, SCD_STATE_BASELINE, "{not json", 0), -EINVAL);
    scd_state_free(s);
}

static void expect_set_aside(const char *content)
{
    struct scd_state *s = open_state(0);
    struct scd_state_stats st;
    char *back = NULL;

    write_file(SCD_STATE_BASELINE, content);
    assert_int_equal(scd_state_load_json(s, SCD_STATE_BASELINE, 1767323045, &back), -EBADMSG);
    assert_null(back);
    scd_state_get_stats(s, &st);
    assert_int_equal(st.set_aside, 1);
    assert_string_equal(st.last_aside, "baseline.json.corrupt-20260102T030405Z");
    assert_string_equal(read_file(st.last_aside), content); /* kept as it was */
    /* Gone from its place: the next load finds nothing rather than the bad file again. */
    assert_int_equal(scd_state_load_json(s, SCD_STATE_BASELINE, 0, &back), -ENOENT);
    scd_state_free(s);
}

static void test_corrupt_json_set_aside(void **state)
{
    (void)state;
    expect_set_aside("{\"format\":\"scourd-state\",\"version\":1,\"name\":\"baseline.json\",\"da");
}

static void test_wrong_version_set_aside(void **state)
{
    (void)state;
    expect_set_aside("{\"format\":\"scourd-state\",\"version\":2,\"name\":\"baseline.json\","
                     "\"saved_utc\":\"x\",\"data\":{}}\n");
}

static void test_wrong_name_set_aside(void **state)
{
    (void)state;
    expect_set_aside("{\"format\":\"scourd-state\",\"version\":1,\"name\":\"other.json\","
                     "\"saved_utc\":\"x\",\"data\":{}}\n");
}

struct collect {
    int n;
    int ids[64];
};

static int collect_fn(void *ud, const char *line, size_t len)
{
    struct collect *c = ud;
    json_t *j = json_loadb(line, len, 0, NULL);
    assert_non_null(j);
    c->ids[c->n++] = (int)json_integer_value(json_object_get(j, "seq"));
    json_decref(j);
    return 0;
}

/* history_max 3, 7 appends: rotations after the 3rd and the 6th -> history.jsonl.1 holds 4..6,
 * history.jsonl holds 7; windows 1..3 are gone (bounded). */
static void test_history_rotation(void **state)
{
    (void)state;
    struct scd_state *s = open_state(3);
    struct scd_state_stats st;
    char line[64];

    for (int i = 1; i <= 7; i++) {
        snprintf(line, sizeof(line), "{\"seq\":%d}", i);
        assert_int_equal(scd_state_history_append(s, line), 0);
    }
    scd_state_get_stats(s, &st);
    assert_int_equal(st.history_rotations, 2);
    assert_int_equal(st.history_lines, 1);
    assert_int_equal(file_lines(SCD_STATE_HISTORY_PREV), 3);
    assert_int_equal(file_lines(SCD_STATE_HISTORY), 1);
    struct collect c = {0};
    assert_int_equal(scd_state_history_load(s, 10, collect_fn, &c), 4);
    assert_int_equal(c.n, 4);
    for (int i = 0; i < 4; i++)
        assert_int_equal(c.ids[i], 4 + i);
    struct collect c2 = {0};
    assert_int_equal(scd_state_history_load(s, 2, collect_fn, &c2), 2); /* newest 2 */
    assert_int_equal(c2.ids[0], 6);
    assert_int_equal(c2.ids[1], 7);
    assert_int_equal(scd_state_history_append(s, "[1,2]"), -EINVAL);       /* not an object */
    assert_int_equal(scd_state_history_append(s, "{\"a\":\n1}"), -EINVAL); /* two lines */
    scd_state_free(s);
    /* Reopened, the line count is taken from the file. */
    s = open_state(3);
    scd_state_get_stats(s, &st);
    assert_int_equal(st.history_lines, 1);
    scd_state_free(s);
}

/* A window decided again after a crash (same msg_id) is not appended twice, also after a
 * reopen (the last line's msg_id is read back) and right after a rotation (history.jsonl empty:
 * the last line of history.jsonl.1); lines without a msg_id are always appended. Expected line
 * counts and return codes worked out by hand from the header's contract. */
static void test_history_duplicates(void **state)
{
    (void)state;
    struct scd_state *s = open_state(3);
    struct scd_state_stats st;
    assert_int_equal(scd_state_history_append(s, "{\"msg_id\":100,\"seq\":1}"), 0);
    assert_int_equal(scd_state_history_append(s, "{\"msg_id\":164,\"seq\":2}"), 0);
    assert_int_equal(scd_state_history_append(s, "{\"msg_id\":164,\"seq\":2}"), 2);
    assert_int_equal(scd_state_history_append(s, "{\"msg_id\":100,\"seq\":1}"), 2);
    assert_int_equal(scd_state_history_append(s, "{\"seq\":2}"), 0); /* no msg_id: appended */
    scd_state_get_stats(s, &st);
    assert_int_equal(st.history_duplicates, 2);
    assert_int_equal(file_lines(SCD_STATE_HISTORY), 3);
    scd_state_free(s);
    /* reopened on a history whose last line has msg_id 164: that id is read back */
    write_file(SCD_STATE_HISTORY, "{\"msg_id\":100,\"seq\":1}\n{\"msg_id\":164,\"seq\":2}\n");
    s = open_state(2);
    assert_int_equal(scd_state_history_append(s, "{\"msg_id\":164,\"seq\":2}"), 2);
    assert_int_equal(scd_state_history_append(s, "{\"msg_id\":228,\"seq\":3}"), 0); /* rotates */
    assert_int_equal(file_lines(SCD_STATE_HISTORY), 1);
    assert_int_equal(file_lines(SCD_STATE_HISTORY_PREV), 2);
    scd_state_free(s);
    /* rotated, then a crash before the next append: history.jsonl empty, .1 holds the last id */
    write_file(SCD_STATE_HISTORY, "");
    write_file(SCD_STATE_HISTORY_PREV, "{\"msg_id\":100,\"seq\":1}\n{\"msg_id\":228,\"seq\":3}\n");
    s = open_state(2);
    assert_int_equal(scd_state_history_append(s, "{\"msg_id\":228,\"seq\":3}"), 2);
    assert_int_equal(scd_state_history_append(s, "{\"msg_id\":292,\"seq\":4}"), 0);
    assert_int_equal(file_lines(SCD_STATE_HISTORY), 1);
    scd_state_get_stats(s, &st);
    assert_int_equal(st.history_duplicates, 1);
    scd_state_free(s);
}

/* A full disk: history lines wait in memory in order (ENOSPC, not EIO), the oldest dropped past
 * the bound (4096 bytes: lines of 1500 bytes, 2 fit), written in order once space is back. */
static void test_history_disk_full(void **state)
{
    (void)state;
    struct scd_state_params p;
    struct scd_state *s = NULL;
    struct scd_state_stats st;
    char line[1500];
    int saved;

    scd_state_params_default(&p);
    p.dir = dir;
    p.mem_max_bytes = 4096;
    assert_int_equal(scd_state_new(&p, &s), 0);
    for (int i = 1; i <= 5; i++) {
        if (i == 2)
            swap_fd(s->hist_fd, "/dev/full", &saved);
        int n = snprintf(line, sizeof(line), "{\"seq\":%d,\"pad\":\"", i);
        memset(line + n, 'x', sizeof(line) - (size_t)n - 3);
        strcpy(line + sizeof(line) - 3, "\"}");
        assert_int_equal(scd_state_history_append(s, line), i == 1 ? 0 : 1);
    }
    scd_state_get_stats(s, &st);
    assert_int_equal(st.error, -ENOSPC);
    assert_int_equal(st.history_waiting, 2); /* 4 and 5; 2 and 3 dropped */
    assert_int_equal(st.history_dropped, 2);
    assert_int_equal(file_lines(SCD_STATE_HISTORY), 1);
    assert_int_equal(scd_state_retry(s), -ENOSPC);
    swap_fd(s->hist_fd, NULL, &saved);
    assert_int_equal(scd_state_retry(s), 0);
    scd_state_get_stats(s, &st);
    assert_int_equal(st.error, 0);
    assert_int_equal(st.history_waiting, 0);
    struct collect c = {0};
    assert_int_equal(scd_state_history_load(s, 10, collect_fn, &c), 3);
    assert_int_equal(c.ids[0], 1);
    assert_int_equal(c.ids[1], 4);
    assert_int_equal(c.ids[2], 5);
    scd_state_free(s);
}

/* A directory where no file can be made: the latest version of a document waits and is saved
 * by the retry; the error is the directory's own, as it is. */
static void test_document_kept_until_saved(void **state)
{
    (void)state;
    struct scd_state *s = open_state(0);
    struct scd_state_stats st;
    char *js = NULL;
    int saved;

    swap_fd(s->dirfd, "/proc", &saved);
    assert_int_equal(scd_state_save_json(s, SCD_STATE_BASELINE, "{\"v\":1}", 0), 1);
    assert_int_equal(scd_state_save_json(s, SCD_STATE_BASELINE, "{\"v\":2}", 0), 1);
    scd_state_get_stats(s, &st);
    assert_int_equal(st.docs_waiting, 1);
    assert_true(st.error < 0 && st.error != -EIO);
    assert_true(scd_state_retry(s) < 0);
    swap_fd(s->dirfd, NULL, &saved);
    assert_int_equal(scd_state_retry(s), 0);
    scd_state_get_stats(s, &st);
    assert_int_equal(st.docs_waiting, 0);
    assert_int_equal(st.error, 0);
    assert_int_equal(scd_state_load_json(s, SCD_STATE_BASELINE, 0, &js), 0);
    assert_string_equal(js, "{\"v\":2}");
    free(js);
    scd_state_free(s);
}

static void test_history_torn_and_bad_lines(void **state)
{
    (void)state;
    write_file(SCD_STATE_HISTORY, "{\"seq\":1}\nnot json\n{\"seq\":3}\n{\"seq\":");
    struct scd_state *s = open_state(100);
    struct scd_state_stats st;
    scd_state_get_stats(s, &st);
    assert_int_equal(st.history_torn_bytes, 7); /* {"seq": */
    assert_int_equal(st.history_lines, 3);
    assert_int_equal(count_files("history.jsonl.torn-"), 1);
    assert_string_equal(read_file(st.last_aside), "{\"seq\":");
    assert_string_equal(read_file(SCD_STATE_HISTORY), "{\"seq\":1}\nnot json\n{\"seq\":3}\n");
    struct collect c = {0};
    assert_int_equal(scd_state_history_load(s, 100, collect_fn, &c), 2);
    assert_int_equal(c.ids[0], 1);
    assert_int_equal(c.ids[1], 3);
    scd_state_get_stats(s, &st);
    assert_int_equal(st.history_bad_lines, 1);
    assert_int_equal(scd_state_history_append(s, "{\"seq\":4}"), 0);
    assert_string_equal(read_file(SCD_STATE_HISTORY),
                        "{\"seq\":1}\nnot json\n{\"seq\":3}\n{\"seq\":4}\n");
    scd_state_free(s);
}

/* The state directory belongs to systemd (StateDirectory=) or the operator: opening a missing
 * one fails with -ENOENT and creates nothing (issue 13: a trial run must not leave a
 * /var/lib/scourd behind). */
static void test_missing_dir_not_created(void **state)
{
    (void)state;
    char missing[600];
    snprintf(missing, sizeof(missing), "%s/absent", dir);
    struct scd_state_params p;
    struct scd_state *s = NULL;
    scd_state_params_default(&p);
    p.dir = missing;
    assert_int_equal(scd_state_new(&p, &s), -ENOENT);
    assert_null(s);
    struct stat sb;
    assert_int_equal(stat(missing, &sb), -1);
    assert_int_equal(errno, ENOENT);
    assert_int_equal(count_files(""), 2); /* "." and ".." only */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_atomic_replace, setup, teardown),
        cmocka_unit_test_setup_teardown(test_atomic_replace_sigkill, setup, teardown),
        cmocka_unit_test_setup_teardown(test_set_aside_never_overwrites, setup, teardown),
        cmocka_unit_test_setup_teardown(test_baseline_roundtrip, setup, teardown),
        cmocka_unit_test_setup_teardown(test_corrupt_json_set_aside, setup, teardown),
        cmocka_unit_test_setup_teardown(test_wrong_version_set_aside, setup, teardown),
        cmocka_unit_test_setup_teardown(test_wrong_name_set_aside, setup, teardown),
        cmocka_unit_test_setup_teardown(test_history_rotation, setup, teardown),
        cmocka_unit_test_setup_teardown(test_history_duplicates, setup, teardown),
        cmocka_unit_test_setup_teardown(test_history_disk_full, setup, teardown),
        cmocka_unit_test_setup_teardown(test_document_kept_until_saved, setup, teardown),
        cmocka_unit_test_setup_teardown(test_history_torn_and_bad_lines, setup, teardown),
        cmocka_unit_test_setup_teardown(test_missing_dir_not_created, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
