/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* replay input driver: a candump log (drv_candump.h) from a file or standard input. Lines are
 * split from a fixed buffer (no allocation after open); a line the parser rejects is counted,
 * with its number and error, and skipped; an overlong line is skipped up to its newline.
 * Pacing: with speed k > 0, a frame stamped t is due at start + (t - t_first) / k on the
 * driver's clock; earlier calls return -EAGAIN and drv_input_next_due_ns() says when. Pipes and
 * terminals are read non-blocking and are pollable; regular files and devices are always
 * ready. */
#include "drivers/drv_input_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "drivers/drv_candump.h"

#define RBUF 65536

struct rp_priv {
    char buf[RBUF];
    size_t head, tail; /* unparsed bytes are buf[head..tail) */
    bool eof;
    bool skipping;     /* inside an overlong line: discard up to the next newline */
    bool have_pending; /* a parsed frame waits for its due time */
    struct drv_rx pending;
    bool have_t0;
    uint64_t t0_log_ns, t0_clock_ns;
    bool own_fd;
};

static uint64_t mono_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static uint64_t rp_now(const struct drv_input *in)
{
    return in->p.now_ns ? in->p.now_ns() : mono_ns();
}

static int rp_open(struct drv_input *in)
{
    struct rp_priv *p = calloc(1, sizeof(*p));
    if (!p)
        return -ENOMEM;
    int fd;
    if (strcmp(in->path, "-") == 0) {
        fd = STDIN_FILENO;
    } else {
        fd = open(in->path, O_RDONLY | O_CLOEXEC);
        if (fd < 0) {
            int e = errno;
            free(p);
            return -e;
        }
        p->own_fd = true;
    }
    struct stat sb;
    /* only pipes, sockets and terminals can be polled: epoll refuses regular files and most
     * devices (/dev/null), which are always ready anyway */
    bool pollable =
        fstat(fd, &sb) == 0 && (S_ISFIFO(sb.st_mode) || S_ISSOCK(sb.st_mode) || isatty(fd));
    if (!pollable) {
        in->pollable = false;
    } else {
        in->pollable = true;
        int fl = fcntl(fd, F_GETFL);
        if (fl >= 0)
            (void)fcntl(fd, F_SETFL, fl | O_NONBLOCK);
    }
    in->fd = fd;
    in->priv = p;
    return 0;
}

static void rp_close(struct drv_input *in)
{
    struct rp_priv *p = in->priv;
    if (p && p->own_fd && in->fd >= 0)
        close(in->fd);
    in->fd = -1;
    free(p);
    in->priv = NULL;
}

/* Refill the buffer. Returns bytes read, 0 at EOF, -EAGAIN, or -errno. */
static int rp_fill(struct drv_input *in)
{
    struct rp_priv *p = in->priv;
    if (p->head > 0) {
        memmove(p->buf, p->buf + p->head, p->tail - p->head);
        p->tail -= p->head;
        p->head = 0;
    }
    if (p->tail == RBUF) {
        /* a full buffer without a newline: only possible inside an overlong line */
        p->skipping = true;
        p->tail = 0;
    }
    ssize_t r = read(in->fd, p->buf + p->tail, RBUF - p->tail);
    if (r < 0)
        return (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) ? -EAGAIN : -errno;
    if (r == 0)
        p->eof = true;
    p->tail += (size_t)r;
    return (int)r;
}

/* Parse the next frame into p->pending. 1 = got one, 0 = need more input, -EPIPE = end. */
static int rp_next(struct drv_input *in)
{
    struct rp_priv *p = in->priv;
    for (;;) {
        char *start = p->buf + p->head;
        size_t avail = p->tail - p->head;
        char *nl = memchr(start, '\n', avail);
        size_t len;
        if (nl) {
            len = (size_t)(nl - start);
        } else if (p->eof && avail > 0) {
            len = avail; /* last line without a newline */
        } else if (p->eof) {
            return -EPIPE;
        } else {
            if (avail > DRV_CANDUMP_LINE_MAX + 1 && !p->skipping) {
                /* overlong: count it now, then discard through its newline */
                in->st.lines++;
                in->st.bad_lines++;
                in->st.last_bad_line = in->st.lines;
                in->st.last_bad_err = -EMSGSIZE;
                p->skipping = true;
                p->head = p->tail;
            } else if (p->skipping) {
                p->head = p->tail;
            }
            return 0;
        }
        p->head += len + (nl ? 1 : 0);
        if (p->skipping) {
            p->skipping = false; /* this was the tail of an overlong line, already counted */
            continue;
        }
        in->st.lines++;
        struct drv_candump_rec rec;
        int r = drv_candump_parse(start, len, &rec);
        if (r == 0)
            continue;
        if (r > 0 && rec.sec > UINT64_MAX / 1000000000u - 1)
            r = -EINVAL; /* a time beyond the year 2554 does not fit in ns: a bad timestamp */
        if (r < 0) {
            in->st.bad_lines++;
            in->st.last_bad_line = in->st.lines;
            in->st.last_bad_err = r;
            continue;
        }
        p->pending.frame = rec.frame;
        p->pending.ts_ns = rec.sec * 1000000000u + (uint64_t)rec.usec * 1000u;
        p->have_pending = true;
        return 1;
    }
}

static uint64_t rp_due(const struct drv_input *in)
{
    const struct rp_priv *p = in->priv;
    if (!p->have_pending || !(in->p.speed > 0.0) || !p->have_t0)
        return 0;
    if (p->pending.ts_ns < p->t0_log_ns)
        return p->t0_clock_ns; /* a log that goes back in time is replayed at once */
    double dt = (double)(p->pending.ts_ns - p->t0_log_ns) / in->p.speed;
    /* a due time past the clock's range (a slow replay of a log spanning centuries) is never */
    if (!(dt < 18446744073709551616.0))
        return UINT64_MAX;
    uint64_t d = (uint64_t)dt;
    return d > UINT64_MAX - p->t0_clock_ns ? UINT64_MAX : p->t0_clock_ns + d;
}

static int rp_read(struct drv_input *in, struct drv_rx *rx, unsigned max)
{
    struct rp_priv *p = in->priv;
    unsigned out = 0;
    while (out < max) {
        if (!p->have_pending) {
            int r = rp_next(in);
            if (r == 0) {
                int f = rp_fill(in);
                if (f == -EAGAIN)
                    break;
                if (f < 0)
                    return out ? (int)out : f;
                continue;
            }
            if (r < 0) {
                if (out)
                    break;
                return r;
            }
        }
        if (in->p.speed > 0.0) {
            if (!p->have_t0) {
                p->have_t0 = true;
                p->t0_log_ns = p->pending.ts_ns;
                p->t0_clock_ns = rp_now(in);
            }
            if (rp_now(in) < rp_due(in))
                break;
        }
        rx[out++] = p->pending;
        p->have_pending = false;
        if (p->pending.frame.can_id & CAN_ERR_FLAG)
            in->st.error_frames++;
        in->st.frames++;
    }
    return out ? (int)out : -EAGAIN;
}

const struct drv_input_ops drv_replay_ops = {
    .name = "replay",
    .open = rp_open,
    .close = rp_close,
    .read = rp_read,
    .next_due_ns = rp_due,
};
