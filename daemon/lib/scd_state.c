/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_state: the state directory: versioned JSON documents and the window history
 * (see scd_state.h). */
#include "daemon/lib/scd_state.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <jansson.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define STATE_FORMAT "scourd-state"
#define CHUNK        65536
#define DOCS_MAX     8 /* documents waiting for the disk (one per name) */

struct waiting_doc {
    char name[SCD_FILE_NAME_MAX];
    char *text; /* the whole file */
    size_t len;
};

struct scd_state {
    char *dir;
    int dirfd;
    int hist_fd; /* history.jsonl, O_APPEND */
    uint64_t hist_size;
    unsigned history_max;
    uint64_t mem_max_bytes;
    /* history lines (with their '\n') the disk refused, oldest first: q[q_first..q_n) */
    char **q;
    size_t q_first, q_n, q_cap;
    uint64_t q_bytes;
    struct waiting_doc docs[DOCS_MAX];
    int hist_error, doc_error; /* latest outcome of writing the history / the documents */
    uint64_t hist_last_id;     /* highest "msg_id" of the history (on disk or waiting), 0 none */
    struct scd_state_stats st;
};

void scd_state_params_default(struct scd_state_params *p)
{
    memset(p, 0, sizeof(*p));
    p->dir = "/var/lib/scourd";
    p->history_max = 100000;
    p->mem_max_bytes = 1048576;
}

static void note_aside(struct scd_state *s, const char *name)
{
    s->st.set_aside++;
    snprintf(s->st.last_aside, sizeof(s->st.last_aside), "%s", name);
}

/* Counts the lines of the open history file by streaming it (never the whole file in memory)
 * and cuts an unterminated last line, which can only come from a crash mid-append. */
static int history_scan(struct scd_state *s, time_t now)
{
    char *buf = malloc(CHUNK);
    uint64_t off = 0, last_nl_end = 0, lines = 0;
    int r = 0;

    if (!buf)
        return -ENOMEM;
    for (;;) {
        ssize_t got = pread(s->hist_fd, buf, CHUNK, (off_t)off);
        if (got < 0) {
            if (errno == EINTR)
                continue;
            r = -errno;
            goto out;
        }
        if (got == 0)
            break;
        for (ssize_t i = 0; i < got; i++) {
            if (buf[i] == '\n') {
                lines++;
                last_nl_end = off + (uint64_t)i + 1;
            }
        }
        off += (uint64_t)got;
    }
    if (off > last_nl_end) {
        uint64_t torn = off - last_nl_end;
        char name[SCD_FILE_NAME_MAX];
        char *tail = torn <= SCD_STATE_LINE_MAX + 1 ? malloc(torn) : NULL;
        /* A torn line longer than any accepted line is saved only in its first bytes: it is
         * garbage either way, the point is that the operator can see that it happened. */
        size_t keep = tail ? (size_t)torn : 0;
        if (tail && pread(s->hist_fd, tail, keep, (off_t)last_nl_end) != (ssize_t)keep)
            keep = 0;
        r = scd_file_save_aside(s->dirfd, SCD_STATE_HISTORY, "torn", now, tail, keep, name,
                                sizeof(name));
        free(tail);
        if (r < 0)
            goto out;
        note_aside(s, name);
        if (ftruncate(s->hist_fd, (off_t)last_nl_end) < 0 || fdatasync(s->hist_fd) < 0) {
            r = -errno;
            goto out;
        }
        s->st.history_torn_bytes += torn;
        off = last_nl_end;
    }
    s->st.history_lines = lines;
    s->hist_size = off;
out:
    free(buf);
    return r;
}

/* Whether line[0..len) is one JSON object; *msg_id = its integer "msg_id" member (> 0), else 0. */
static bool line_is_object(const char *line, size_t len, uint64_t *msg_id)
{
    json_error_t jerr;
    json_t *j, *id;
    bool ok;

    *msg_id = 0;
    if (len == 0 || memchr(line, '\n', len))
        return false;
    j = json_loadb(line, len, JSON_REJECT_DUPLICATES, &jerr);
    ok = j && json_is_object(j);
    id = ok ? json_object_get(j, "msg_id") : NULL;
    if (json_is_integer(id) && json_integer_value(id) > 0)
        *msg_id = (uint64_t)json_integer_value(id);
    json_decref(j);
    return ok;
}

/* The "msg_id" of the last complete line of the file `name` (0: none, or no such file): reads
 * its last SCD_STATE_LINE_MAX + 1 bytes at most. */
static uint64_t last_line_id(struct scd_state *s, const char *name)
{
    uint64_t id = 0;
    struct stat sb;
    int fd = openat(s->dirfd, name, O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0)
        return 0;
    if (fstat(fd, &sb) == 0 && S_ISREG(sb.st_mode) && sb.st_size > 1) {
        size_t want =
            (size_t)(sb.st_size < SCD_STATE_LINE_MAX + 1 ? sb.st_size : SCD_STATE_LINE_MAX + 1);
        char *buf = malloc(want);
        ssize_t got = buf ? pread(fd, buf, want, sb.st_size - (off_t)want) : -1;
        if (got == (ssize_t)want) {
            size_t end = want; /* past the last '\n' */
            while (end > 0 && buf[end - 1] != '\n')
                end--;
            if (end > 0) {
                size_t start = end - 1;
                while (start > 0 && buf[start - 1] != '\n')
                    start--;
                (void)line_is_object(buf + start, end - 1 - start, &id);
            }
        }
        free(buf);
    }
    close(fd);
    return id;
}

/* Removes "<name>.tmp-<pid>" files left by a writer that died between creating and renaming
 * them (scd_file_write_atomic and the outbox compaction): never valid data, only clutter. */
static void remove_stale_tmp(struct scd_state *s)
{
    int fd = dup(s->dirfd);
    DIR *d = fd >= 0 ? fdopendir(fd) : NULL;
    struct dirent *de;

    if (!d) {
        if (fd >= 0)
            close(fd);
        return;
    }
    while ((de = readdir(d))) {
        const char *t = strstr(de->d_name, ".tmp-");
        if (!t || t == de->d_name || !t[5] || strspn(t + 5, "0123456789") != strlen(t + 5))
            continue;
        if (unlinkat(s->dirfd, de->d_name, 0) == 0)
            s->st.stale_tmp_removed++;
    }
    closedir(d);
}

static int history_open(struct scd_state *s)
{
    s->hist_fd = openat(s->dirfd, SCD_STATE_HISTORY, O_RDWR | O_APPEND | O_CREAT | O_CLOEXEC, 0600);
    return s->hist_fd < 0 ? -errno : 0;
}

int scd_state_new(const struct scd_state_params *p, struct scd_state **ret)
{
    struct scd_state *s;
    int r;

    if (!p || !ret || !p->dir || !*p->dir || p->history_max < 1 || p->history_max > 10000000 ||
        p->mem_max_bytes < 4096)
        return -EINVAL;
    s = calloc(1, sizeof(*s));
    if (!s)
        return -ENOMEM;
    s->dirfd = s->hist_fd = -1;
    s->history_max = p->history_max;
    s->mem_max_bytes = p->mem_max_bytes;
    s->dir = strdup(p->dir);
    if (!s->dir) {
        r = -ENOMEM;
        goto fail;
    }
    /* never created here: the directory is systemd's (StateDirectory=) or the operator's */
    s->dirfd = open(p->dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (s->dirfd < 0) {
        r = -errno;
        goto fail;
    }
    remove_stale_tmp(s);
    r = history_open(s);
    if (r < 0)
        goto fail;
    r = history_scan(s, time(NULL));
    if (r < 0)
        goto fail;
    s->hist_last_id = last_line_id(s, SCD_STATE_HISTORY);
    if (s->st.history_lines == 0) /* just rotated */
        s->hist_last_id = last_line_id(s, SCD_STATE_HISTORY_PREV);
    *ret = s;
    return 0;
fail:
    scd_state_free(s);
    return r;
}

struct scd_state *scd_state_free(struct scd_state *s)
{
    if (!s)
        return NULL;
    if (s->hist_fd >= 0)
        close(s->hist_fd);
    if (s->dirfd >= 0)
        close(s->dirfd);
    for (size_t i = s->q_first; i < s->q_n; i++)
        free(s->q[i]);
    free(s->q);
    for (size_t i = 0; i < DOCS_MAX; i++)
        free(s->docs[i].text);
    free(s->dir);
    free(s);
    return NULL;
}

int scd_state_dirfd(const struct scd_state *s)
{
    return s->dirfd;
}

const char *scd_state_dir(const struct scd_state *s)
{
    return s->dir;
}

void scd_state_get_stats(const struct scd_state *s, struct scd_state_stats *ret)
{
    *ret = s->st;
    ret->history_waiting = s->q_n - s->q_first;
    ret->history_waiting_bytes = s->q_bytes;
    ret->docs_waiting = 0;
    ret->docs_waiting_bytes = 0;
    for (size_t i = 0; i < DOCS_MAX; i++)
        if (s->docs[i].text) {
            ret->docs_waiting++;
            ret->docs_waiting_bytes += s->docs[i].len;
        }
    ret->error = s->hist_error ? s->hist_error : ret->docs_waiting ? s->doc_error : 0;
}

/* ---- versioned JSON documents ------------------------------------------------------------ */

static struct waiting_doc *doc_slot(struct scd_state *s, const char *name, bool make)
{
    struct waiting_doc *free_slot = NULL;

    for (size_t i = 0; i < DOCS_MAX; i++) {
        if (s->docs[i].text && strcmp(s->docs[i].name, name) == 0)
            return &s->docs[i];
        if (!s->docs[i].text && !free_slot)
            free_slot = &s->docs[i];
    }
    if (make && free_slot)
        snprintf(free_slot->name, sizeof(free_slot->name), "%s", name);
    return make ? free_slot : NULL;
}

/* Writes text (malloc'ed, taken) as name. If the disk refuses it, it is kept (replacing an older
 * waiting version of the same document) for scd_state_retry: 1. 0 written; -errno otherwise. */
static int doc_store(struct scd_state *s, const char *name, char *text, size_t len)
{
    struct waiting_doc *d = doc_slot(s, name, false);
    int r = scd_file_write_atomic(s->dirfd, name, text, len, 0600);

    if (r == 0 || r == -EINVAL || r == -ENOMEM) { /* not the disk's doing: nothing to retry */
        if (d && r == 0) {                        /* an older version is superseded */
            free(d->text);
            d->text = NULL;
        }
        free(text);
        return r;
    }
    s->doc_error = r;
    s->st.store_failures++;
    if (!d)
        d = doc_slot(s, name, true);
    if (!d) { /* more names than slots: reported, not kept */
        free(text);
        return r;
    }
    free(d->text);
    d->text = text;
    d->len = len;
    return 1;
}

int scd_state_save_json(struct scd_state *s, const char *name, const char *data_json, time_t now)
{
    json_error_t jerr;
    json_t *data, *env;
    char ts[32], *text;
    struct tm tm;

    if (!s || !name || !data_json)
        return -EINVAL;
    data = json_loads(data_json, JSON_DECODE_ANY | JSON_REJECT_DUPLICATES, &jerr);
    if (!data)
        return -EINVAL;
    if (!gmtime_r(&now, &tm))
        memset(&tm, 0, sizeof(tm));
    strftime(ts, sizeof(ts), "%Y-%m-%dT%H:%M:%SZ", &tm);
    env = json_pack("{s:s, s:i, s:s, s:s, s:o}", "format", STATE_FORMAT, "version",
                    SCD_STATE_VERSION, "name", name, "saved_utc", ts, "data", data);
    if (!env)
        return -ENOMEM; /* json_pack's "o" has consumed data either way */
    text = json_dumps(env, JSON_COMPACT | JSON_PRESERVE_ORDER | JSON_ENCODE_ANY);
    json_decref(env);
    if (!text)
        return -ENOMEM;
    size_t len = strlen(text);
    char *line = realloc(text, len + 2); /* newline at the end: friendlier for cat and diff */
    if (!line) {
        free(text);
        return -ENOMEM;
    }
    line[len] = '\n';
    line[len + 1] = '\0';
    return doc_store(s, name, line, len + 1);
}

static int set_aside(struct scd_state *s, const char *name, time_t now)
{
    char aside[SCD_FILE_NAME_MAX];
    int r = scd_file_set_aside(s->dirfd, name, "corrupt", now, aside, sizeof(aside));
    if (r < 0)
        return r;
    note_aside(s, aside);
    return 0;
}

int scd_state_load_json(struct scd_state *s, const char *name, time_t now, char **ret_data_json)
{
    json_error_t jerr;
    json_t *env = NULL, *data, *v;
    char *text = NULL, *out;
    size_t len;
    int r;

    if (!s || !name || !ret_data_json)
        return -EINVAL;
    r = scd_file_read_all(s->dirfd, name, SCD_STATE_DOC_MAX, &text, &len);
    if (r == -EFBIG) {
        r = set_aside(s, name, now);
        return r < 0 ? r : -EFBIG;
    }
    if (r < 0)
        return r;
    env = json_loadb(text, len, JSON_REJECT_DUPLICATES, &jerr);
    free(text);
    if (!env || !json_is_object(env))
        goto corrupt;
    v = json_object_get(env, "format");
    if (!json_is_string(v) || strcmp(json_string_value(v), STATE_FORMAT) != 0)
        goto corrupt;
    v = json_object_get(env, "version");
    if (!json_is_integer(v) || json_integer_value(v) != SCD_STATE_VERSION)
        goto corrupt;
    v = json_object_get(env, "name");
    if (!json_is_string(v) || strcmp(json_string_value(v), name) != 0)
        goto corrupt; /* a file copied over another one */
    data = json_object_get(env, "data");
    if (!data)
        goto corrupt;
    out = json_dumps(data, JSON_COMPACT | JSON_PRESERVE_ORDER | JSON_ENCODE_ANY);
    json_decref(env);
    if (!out)
        return -ENOMEM;
    *ret_data_json = out;
    return 0;
corrupt:
    json_decref(env);
    r = set_aside(s, name, now);
    return r < 0 ? r : -EBADMSG;
}

/* ---- window history ---------------------------------------------------------------------- */

static int history_rotate(struct scd_state *s)
{
    int r;

    if (renameat(s->dirfd, SCD_STATE_HISTORY, s->dirfd, SCD_STATE_HISTORY_PREV) < 0)
        return -errno;
    close(s->hist_fd);
    s->hist_fd = -1;
    r = history_open(s);
    if (r < 0)
        return r;
    r = scd_file_sync_dir(s->dirfd);
    if (r < 0)
        return r;
    s->st.history_rotations++;
    s->st.history_lines = 0;
    s->hist_size = 0;
    return 0;
}

/* Writes one line (with its '\n') durably; a short write is continued (scd_file_write_full), so
 * the error is the disk's own (ENOSPC, not EIO). Never leaves half a line behind. */
static int history_write(struct scd_state *s, const char *line, size_t len)
{
    int r;

    if (s->hist_fd < 0) { /* a failed rotation earlier: try again */
        r = history_open(s);
        if (r < 0)
            return r;
    }
    if (s->st.history_lines >= s->history_max) {
        r = history_rotate(s);
        if (r < 0)
            return r;
    }
    r = scd_file_write_full(s->hist_fd, line, len);
    if (r == 0 && fdatasync(s->hist_fd) < 0)
        r = -errno;
    if (r < 0) {
        /* cut back to the last complete line */
        if (ftruncate(s->hist_fd, (off_t)s->hist_size) == 0)
            (void)fdatasync(s->hist_fd);
        return r;
    }
    s->hist_size += len;
    s->st.history_lines++;
    return 0;
}

/* Writes the waiting lines, oldest first, as far as the disk allows. 0 or -errno. */
static int history_drain(struct scd_state *s)
{
    while (s->q_first < s->q_n) {
        char *line = s->q[s->q_first];
        size_t len = strlen(line);
        int r = history_write(s, line, len);
        s->hist_error = r;
        if (r < 0) {
            s->st.store_failures++;
            return r;
        }
        free(line);
        s->q_bytes -= len;
        if (++s->q_first == s->q_n)
            s->q_first = s->q_n = 0;
    }
    return 0;
}

static int history_queue(struct scd_state *s, const char *json_line, size_t len)
{
    char *copy = malloc(len + 2);

    if (!copy)
        return -ENOMEM;
    if (s->q_n == s->q_cap) {
        if (s->q_first > 0) {
            memmove(s->q, s->q + s->q_first, (s->q_n - s->q_first) * sizeof(*s->q));
            s->q_n -= s->q_first;
            s->q_first = 0;
        } else {
            size_t cap = s->q_cap ? 2 * s->q_cap : 64;
            char **nq = realloc(s->q, cap * sizeof(*nq));
            if (!nq) {
                free(copy);
                return -ENOMEM;
            }
            s->q = nq;
            s->q_cap = cap;
        }
    }
    memcpy(copy, json_line, len);
    copy[len] = '\n';
    copy[len + 1] = '\0';
    s->q[s->q_n++] = copy;
    s->q_bytes += len + 1;
    return 0;
}

/* Over the memory bound the oldest waiting lines are dropped (never the newest). */
static void history_bound(struct scd_state *s)
{
    while (s->q_n - s->q_first > 1 && s->q_bytes > s->mem_max_bytes) {
        s->q_bytes -= strlen(s->q[s->q_first]);
        free(s->q[s->q_first++]);
        s->st.history_dropped++;
    }
}

int scd_state_history_append(struct scd_state *s, const char *json_line)
{
    size_t len;
    int r;

    if (!s || !json_line)
        return -EINVAL;
    len = strlen(json_line);
    uint64_t id;
    if (len > SCD_STATE_LINE_MAX || !line_is_object(json_line, len, &id))
        return -EINVAL;
    if (id && id <= s->hist_last_id) {
        s->st.history_duplicates++;
        return 2;
    }
    r = history_queue(s, json_line, len); /* behind any line still waiting */
    if (r < 0)
        return r;
    if (id)
        s->hist_last_id = id;
    if (history_drain(s) == 0)
        return 0;
    history_bound(s);
    return 1;
}

int scd_state_retry(struct scd_state *s)
{
    int r = history_drain(s);

    if (r < 0) {
        history_bound(s);
        return r;
    }
    for (size_t i = 0; i < DOCS_MAX; i++) {
        struct waiting_doc *d = &s->docs[i];
        if (!d->text)
            continue;
        int w = scd_file_write_atomic(s->dirfd, d->name, d->text, d->len, 0600);
        if (w < 0) {
            s->doc_error = w;
            s->st.store_failures++;
            r = r ? r : w;
            continue;
        }
        free(d->text);
        d->text = NULL;
    }
    return r;
}

/* Walks the lines of one history file: skip the first `skip` lines, pass the others. */
static int history_walk(struct scd_state *s, const char *name, uint64_t skip,
                        int (*fn)(void *, const char *, size_t), void *userdata, int *count)
{
    char *line = NULL;
    size_t cap = 0;
    ssize_t n;
    FILE *f;
    int fd, r = 0;
    uint64_t id;

    fd = openat(s->dirfd, name, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return errno == ENOENT ? 0 : -errno;
    f = fdopen(fd, "r");
    if (!f) {
        close(fd);
        return -ENOMEM;
    }
    while ((n = getline(&line, &cap, f)) >= 0) {
        if (n == 0 || line[n - 1] != '\n')
            break; /* unterminated: being written or torn; never passed on */
        line[--n] = '\0';
        if (skip > 0) {
            skip--;
            continue;
        }
        if ((size_t)n > SCD_STATE_LINE_MAX || !line_is_object(line, (size_t)n, &id)) {
            s->st.history_bad_lines++;
            continue;
        }
        r = fn(userdata, line, (size_t)n);
        if (r != 0)
            break;
        (*count)++;
    }
    free(line);
    fclose(f);
    return r;
}

static int64_t count_lines(int dirfd, const char *name)
{
    char buf[CHUNK];
    int64_t lines = 0;
    ssize_t got;
    int fd = openat(dirfd, name, O_RDONLY | O_CLOEXEC);

    if (fd < 0)
        return errno == ENOENT ? 0 : -errno;
    while ((got = read(fd, buf, sizeof(buf))) != 0) {
        if (got < 0) {
            if (errno == EINTR)
                continue;
            lines = -errno;
            break;
        }
        for (ssize_t i = 0; i < got; i++)
            lines += buf[i] == '\n';
    }
    close(fd);
    return lines;
}

int scd_state_history_load(struct scd_state *s, size_t max_lines,
                           int (*fn)(void *userdata, const char *line, size_t len), void *userdata)
{
    int64_t n_prev, n_cur;
    uint64_t total, skip;
    int count = 0, r;

    if (!s || !fn)
        return -EINVAL;
    n_prev = count_lines(s->dirfd, SCD_STATE_HISTORY_PREV);
    if (n_prev < 0)
        return (int)n_prev;
    n_cur = count_lines(s->dirfd, SCD_STATE_HISTORY);
    if (n_cur < 0)
        return (int)n_cur;
    total = (uint64_t)n_prev + (uint64_t)n_cur;
    skip = total > max_lines ? total - max_lines : 0;
    r = history_walk(s, SCD_STATE_HISTORY_PREV, skip, fn, userdata, &count);
    if (r != 0)
        return r;
    skip = skip > (uint64_t)n_prev ? skip - (uint64_t)n_prev : 0;
    r = history_walk(s, SCD_STATE_HISTORY, skip, fn, userdata, &count);
    if (r != 0)
        return r;
    return count;
}
