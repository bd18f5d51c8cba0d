/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_progress: the status line of a long simulation (formatting only). */
#include "sim/sim_progress.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

void sim_progress_start(struct sim_progress *p, double total_s, double now_s)
{
    memset(p, 0, sizeof(*p));
    p->total_s = total_s;
    p->start_s = now_s;
    p->last_s = now_s;
    p->interval_s = SIM_PROGRESS_INTERVAL_S;
}

/* H:MM:SS, or --:--:-- when unknown (no rate yet) or absurd. */
static void hms(double s, char *buf, size_t n)
{
    if (!(s >= 0) || s > 1e8) {
        snprintf(buf, n, "--:--:--");
        return;
    }
    unsigned long t = (unsigned long)lround(s);
    snprintf(buf, n, "%lu:%02lu:%02lu", t / 3600, t / 60 % 60, t % 60);
}

int sim_progress_line(struct sim_progress *p, double done_s, double now_s, char *buf, size_t n)
{
    if (!p || !buf || n == 0 || !(p->total_s > 0) || !isfinite(done_s) || !isfinite(now_s))
        return -EINVAL;
    if (done_s < 0)
        done_s = 0;
    if (done_s >= p->total_s) {
        if (p->finished)
            return 0;
        p->finished = 1;
        if (p->lines == 0)
            return 0; /* a job shorter than one interval stays silent */
        done_s = p->total_s;
    } else if (p->finished || now_s - p->last_s < p->interval_s) {
        return 0; /* the first line, too, waits one interval after the start */
    }
    p->last_s = now_s;
    p->lines++;
    double elapsed = now_s - p->start_s;
    double rate = elapsed > 0 ? done_s / elapsed : NAN; /* simulated s per wall s */
    char rs[32], es[32], ts[32];
    if (!(rate > 0))
        snprintf(rs, sizeof(rs), "-");
    else if (rate >= 100)
        snprintf(rs, sizeof(rs), "%.0f", rate);
    else if (rate >= 10)
        snprintf(rs, sizeof(rs), "%.1f", rate);
    else
        snprintf(rs, sizeof(rs), "%.2f", rate);
    hms(elapsed, es, sizeof(es));
    hms(rate > 0 ? (p->total_s - done_s) / rate : NAN, ts, sizeof(ts));
    char tot[32];
    int tw = snprintf(tot, sizeof(tot), "%.1f", p->total_s);
    int len = snprintf(buf, n, "%5.1f %%  %*.1f / %s s  x %s real time  elapsed %s  ETA %s",
                       100.0 * done_s / p->total_s, tw, done_s, tot, rs, es, ts);
    if (len < 0)
        return -EINVAL;
    while (len < p->width && (size_t)len + 1 < n)
        buf[len++] = ' ';
    buf[(size_t)len < n ? (size_t)len : n - 1] = '\0';
    if (len > p->width)
        p->width = len;
    return (size_t)len < n ? len : (int)n - 1;
}
