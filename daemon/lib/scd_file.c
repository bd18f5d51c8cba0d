/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_file: atomic replace, whole-file read and setting files aside (see scd_file.h). */
#include "daemon/lib/scd_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static bool name_ok(const char *name)
{
    size_t n;

    if (!name || !*name || strchr(name, '/') || !strcmp(name, ".") || !strcmp(name, ".."))
        return false;
    n = strlen(name);
    return n + 32 < SCD_FILE_NAME_MAX; /* room for ".tmp-<pid>" or ".corrupt-<time>-<k>" */
}

int scd_file_write_full(int fd, const void *buf, size_t len)
{
    const char *p = buf;

    while (len > 0) {
        ssize_t w = write(fd, p, len);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            return -errno;
        }
        if (w == 0)
            return -EIO;
        p += w;
        len -= (size_t)w;
    }
    return 0;
}

int scd_file_sync_dir(int dirfd)
{
    if (fsync(dirfd) < 0)
        return -errno;
    return 0;
}

int scd_file_write_atomic(int dirfd, const char *name, const void *data, size_t len, mode_t mode)
{
    char tmp[SCD_FILE_NAME_MAX];
    int fd, r;

    if (!name_ok(name) || (len > 0 && !data))
        return -EINVAL;
    snprintf(tmp, sizeof(tmp), "%s.tmp-%ld", name, (long)getpid());
    (void)unlinkat(dirfd, tmp, 0); /* a stale one of a crashed process with our pid */
    fd = openat(dirfd, tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
    if (fd < 0)
        return -errno;
    r = scd_file_write_full(fd, data, len);
    if (r == 0 && fsync(fd) < 0)
        r = -errno;
    if (close(fd) < 0 && r == 0)
        r = -errno;
    if (r == 0 && renameat(dirfd, tmp, dirfd, name) < 0)
        r = -errno;
    if (r < 0) {
        (void)unlinkat(dirfd, tmp, 0);
        return r;
    }
    return scd_file_sync_dir(dirfd);
}

int scd_file_read_all(int dirfd, const char *name, size_t max_len, char **ret_data, size_t *ret_len)
{
    struct stat st;
    char *buf = NULL;
    size_t cap, n = 0;
    int fd, r = 0;

    if (!name_ok(name) || !ret_data || !ret_len)
        return -EINVAL;
    fd = openat(dirfd, name, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return -errno;
    if (fstat(fd, &st) < 0) {
        r = -errno;
        goto out;
    }
    if (!S_ISREG(st.st_mode)) {
        r = -EINVAL;
        goto out;
    }
    if ((uint64_t)st.st_size > max_len) {
        r = -EFBIG;
        goto out;
    }
    cap = (size_t)st.st_size + 1;
    buf = malloc(cap);
    if (!buf) {
        r = -ENOMEM;
        goto out;
    }
    for (;;) {
        ssize_t got;
        if (n + 1 >= cap) { /* the file grew while reading: accept up to max_len */
            char *nb;
            if (cap > max_len) {
                r = -EFBIG;
                goto out;
            }
            cap = cap > max_len / 2 ? max_len + 1 : cap * 2; /* cap >= 1: it started at 1+ */
            nb = realloc(buf, cap);
            if (!nb) {
                r = -ENOMEM;
                goto out;
            }
            buf = nb;
        }
        got = read(fd, buf + n, cap - 1 - n);
        if (got < 0) {
            if (errno == EINTR)
                continue;
            r = -errno;
            goto out;
        }
        if (got == 0)
            break;
        n += (size_t)got;
    }
    buf[n] = '\0';
    *ret_data = buf;
    *ret_len = n;
    buf = NULL;
out:
    free(buf);
    close(fd);
    return r;
}

/* "<name>.<tag>-<UTC>" plus "-k" for the k-th collision. */
static void aside_name(char *out, size_t size, const char *name, const char *tag, time_t now,
                       unsigned k)
{
    struct tm tm;
    char ts[32];

    if (!gmtime_r(&now, &tm))
        memset(&tm, 0, sizeof(tm));
    strftime(ts, sizeof(ts), "%Y%m%dT%H%M%SZ", &tm);
    if (k == 0)
        snprintf(out, size, "%s.%s-%s", name, tag, ts);
    else
        snprintf(out, size, "%s.%s-%s-%u", name, tag, ts, k);
}

static bool tag_ok(const char *tag)
{
    return tag && *tag && strlen(tag) <= 16 && !strchr(tag, '/');
}

int scd_file_set_aside(int dirfd, const char *name, const char *tag, time_t now, char *ret_newname,
                       size_t ret_size)
{
    char dst[SCD_FILE_NAME_MAX];

    if (!name_ok(name) || !tag_ok(tag))
        return -EINVAL;
    for (unsigned k = 0; k < 1000; k++) {
        aside_name(dst, sizeof(dst), name, tag, now, k);
        if (renameat2(dirfd, name, dirfd, dst, RENAME_NOREPLACE) == 0) {
            if (ret_newname && ret_size > 0)
                snprintf(ret_newname, ret_size, "%s", dst);
            return scd_file_sync_dir(dirfd);
        }
        if (errno != EEXIST)
            return -errno;
    }
    return -EEXIST;
}

int scd_file_save_aside(int dirfd, const char *name, const char *tag, time_t now, const void *data,
                        size_t len, char *ret_newname, size_t ret_size)
{
    char dst[SCD_FILE_NAME_MAX];

    if (!name_ok(name) || !tag_ok(tag) || (len > 0 && !data))
        return -EINVAL;
    for (unsigned k = 0; k < 1000; k++) {
        int fd, r;
        aside_name(dst, sizeof(dst), name, tag, now, k);
        fd = openat(dirfd, dst, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
        if (fd < 0) {
            if (errno == EEXIST)
                continue;
            return -errno;
        }
        r = scd_file_write_full(fd, data, len);
        if (r == 0 && fsync(fd) < 0)
            r = -errno;
        close(fd);
        if (r < 0) {
            (void)unlinkat(dirfd, dst, 0);
            return r;
        }
        if (ret_newname && ret_size > 0)
            snprintf(ret_newname, ret_size, "%s", dst);
        return scd_file_sync_dir(dirfd);
    }
    return -EEXIST;
}
