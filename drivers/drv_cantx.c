/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* drv_cantx: paced CAN_RAW transmit socket (see drv_cantx.h). */
#include "drivers/drv_cantx.h"

#include <errno.h>
#include <linux/can/raw.h>
#include <math.h>
#include <net/if.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "drivers/drv_input_impl.h"

struct drv_cantx {
    int fd;
    bool fd_frames;
    double speed;
    double start_mono_s; /* the stream's t = 0 on CLOCK_MONOTONIC, set at the first frame */
    long sent;
};

static double mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int drv_cantx_new(const struct drv_cantx_params *p, struct drv_cantx **ret)
{
    if (!p || !ret || !p->iface || !*p->iface || strlen(p->iface) >= IFNAMSIZ || !(p->speed >= 0) ||
        !isfinite(p->speed))
        return -EINVAL;
    int s = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (s < 0)
        return -errno;
    int one = 1, r = 0;
    if (p->fd && setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof(one)) < 0)
        r = -errno;
    if (r == 0)
        r = drv_socketcan_bind(s, p->iface);
    struct drv_cantx *tx = r == 0 ? calloc(1, sizeof(*tx)) : NULL;
    if (r == 0 && !tx)
        r = -ENOMEM;
    if (r < 0) {
        close(s);
        return r;
    }
    tx->fd = s;
    tx->fd_frames = p->fd;
    tx->speed = p->speed;
    *ret = tx;
    return 0;
}

struct drv_cantx *drv_cantx_free(struct drv_cantx *tx)
{
    if (tx) {
        close(tx->fd);
        free(tx);
    }
    return NULL;
}

static void wait_until(double due)
{
    struct timespec ts = {.tv_sec = (time_t)due, .tv_nsec = (long)((due - floor(due)) * 1e9)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR)
        ;
}

int drv_cantx_send(struct drv_cantx *tx, const struct canfd_frame *fr, double t_s)
{
    if (!tx || !fr || !isfinite(t_s))
        return -EINVAL;
    bool fd = (fr->flags & CANFD_FDF) != 0;
    if (fd && !tx->fd_frames)
        return -EINVAL;
    if (tx->speed > 0) {
        if (tx->sent == 0) /* the first frame goes now, whatever came before it */
            tx->start_mono_s = mono_s() - t_s / tx->speed;
        wait_until(tx->start_mono_s + t_s / tx->speed);
    }
    size_t len = fd ? CANFD_MTU : CAN_MTU;
    for (;;) {
        ssize_t w = write(tx->fd, fr, len);
        if (w == (ssize_t)len) {
            tx->sent++;
            return 0;
        }
        if (w < 0 && errno == EINTR)
            continue;
        if (w < 0 && (errno == ENOBUFS || errno == EAGAIN)) {
            struct timespec pause = {.tv_sec = 0, .tv_nsec = 500000};
            nanosleep(&pause, NULL);
            continue;
        }
        return w < 0 ? -errno : -EIO;
    }
}

long drv_cantx_sent(const struct drv_cantx *tx)
{
    return tx ? tx->sent : 0;
}
