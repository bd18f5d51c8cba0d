/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scourd's logging: scourd_logf() for every message of the program (scourd.h says where a
 * message goes and in which form).
 *
 * The journal test is systemd's own rule (systemd.exec(5), $JOURNAL_STREAM): a process whose
 * stderr is the stream systemd connected to the journal logs natively, so that its structured
 * fields reach the journal; a child whose stderr was redirected elsewhere inherits the variable
 * but not the stream, and prints plain lines. Nothing is allocated per message: the message and
 * the iovec array are on the stack (sd_journal_sendv() itself may allocate). */
#include "daemon/scourd/scourd.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <systemd/sd-journal.h>
#include <unistd.h>

enum dest {
    DEST_UNKNOWN,  /* not yet decided */
    DEST_JOURNAL,  /* native protocol */
    DEST_PLAIN,    /* "scourd: LEVEL: message" (terminal, regular file) */
    DEST_PREFIXED, /* "<N>message" (pipe, socket, the journal stream as a fallback) */
};

static int log_level = LOG_INFO;
static enum dest dest = DEST_UNKNOWN;
static char bridge_field[sizeof("BRIDGE_ID=") + SCD_CONFIG_ID_MAX];

static const char *const level_names[] = {"emerg",   "alert",  "crit", "err",
                                          "warning", "notice", "info", "debug"};

void scourd_set_log_level(int prio)
{
    log_level = prio;
}

void scourd_log_set_bridge_id(const char *bridge_id)
{
    if (bridge_id && *bridge_id)
        snprintf(bridge_field, sizeof(bridge_field), "BRIDGE_ID=%s", bridge_id);
    else
        bridge_field[0] = '\0';
}

/* $JOURNAL_STREAM is "DEV:INODE" (decimal) of the stream systemd connected stdout/stderr to. */
static bool stderr_is_journal(const struct stat *st)
{
    const char *e = getenv("JOURNAL_STREAM");
    if (!e || !*e)
        return false;
    char *end;
    errno = 0;
    unsigned long long dev = strtoull(e, &end, 10);
    if (errno || end == e || *end != ':')
        return false;
    const char *p = end + 1;
    unsigned long long ino = strtoull(p, &end, 10);
    if (errno || end == p || *end)
        return false;
    return (unsigned long long)st->st_dev == dev && (unsigned long long)st->st_ino == ino;
}

static enum dest decide(void)
{
    struct stat st;
    if (fstat(STDERR_FILENO, &st) < 0)
        return DEST_PREFIXED;
    if (stderr_is_journal(&st))
        return DEST_JOURNAL;
    if (isatty(STDERR_FILENO) || S_ISREG(st.st_mode))
        return DEST_PLAIN;
    return DEST_PREFIXED;
}

/* 0, or -errno of sd_journal_sendv() */
static int send_journal(int prio, const char *const *fields, const char *msg_field)
{
    char prio_field[sizeof("PRIORITY=") + 4];
    snprintf(prio_field, sizeof(prio_field), "PRIORITY=%d", prio);
    struct iovec iov[4 + SCOURD_FIELDS_MAX];
    size_t n = 0;
    iov[n++] = (struct iovec){(void *)msg_field, strlen(msg_field)};
    iov[n++] = (struct iovec){prio_field, strlen(prio_field)};
    static const char ident[] = "SYSLOG_IDENTIFIER=scourd";
    iov[n++] = (struct iovec){(void *)ident, sizeof(ident) - 1};
    if (bridge_field[0])
        iov[n++] = (struct iovec){bridge_field, strlen(bridge_field)};
    for (size_t i = 0; fields && fields[i] && n < sizeof(iov) / sizeof(iov[0]); i++)
        iov[n++] = (struct iovec){(void *)fields[i], strlen(fields[i])};
    return sd_journal_sendv(iov, (int)n);
}

void scourd_logf(int prio, const char *const *fields, const char *fmt, ...)
{
    if (prio > log_level)
        return;
    if (prio < LOG_EMERG || prio > LOG_DEBUG)
        prio = LOG_ERR;
    if (dest == DEST_UNKNOWN)
        dest = decide();
    static const char key[] = "MESSAGE=";
    char buf[sizeof(key) - 1 + 1024];
    memcpy(buf, key, sizeof(key) - 1);
    char *msg = buf + sizeof(key) - 1;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof(buf) - (sizeof(key) - 1), fmt,
              ap); // NOLINT(clang-analyzer-valist.Uninitialized): false positive
    va_end(ap);
    if (dest == DEST_JOURNAL && send_journal(prio, fields, buf) >= 0)
        return;
    if (dest == DEST_PLAIN)
        fprintf(stderr, "scourd: %s: %s\n", level_names[prio], msg);
    else
        fprintf(stderr, "<%d>%s\n", prio, msg);
}

void scourd_fields_add(struct scourd_fields *f, const char *fmt, ...)
{
    if (f->n >= SCOURD_FIELDS_MAX || f->used >= sizeof(f->buf))
        return;
    size_t room = sizeof(f->buf) - f->used;
    va_list ap;
    va_start(ap, fmt);
    int len = vsnprintf(f->buf + f->used, room, fmt,
                        ap); // NOLINT(clang-analyzer-valist.Uninitialized): false positive
    va_end(ap);
    if (len < 0 || (size_t)len >= room) {
        f->buf[f->used] = '\0';
        return;
    }
    f->v[f->n++] = f->buf + f->used;
    f->v[f->n] = NULL;
    f->used += (size_t)len + 1;
}
