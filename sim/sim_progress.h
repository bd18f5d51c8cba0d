/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_progress: the status line of a long simulation ("42.1 %  3600.0 / 86400.0 s  x 812 real
 * time  elapsed 0:00:04  ETA 0:01:42"), for bridge-sim run and the detection study.
 *
 * Formatting only: the caller owns the clock (any monotonic seconds) and the terminal; the
 * library does no I/O. Work is measured in simulated seconds, so the rate is "x real time"
 * (simulated seconds per wall-clock second) and the ETA is the remaining simulated time at the
 * average rate since the start.
 */
#ifndef SIM_PROGRESS_H
#define SIM_PROGRESS_H

#include <stddef.h>

#define SIM_PROGRESS_INTERVAL_S 0.25 /* default: at most four lines a second */
#define SIM_PROGRESS_LINE_MAX   128  /* a buffer this long always holds the whole line */

struct sim_progress {
    double total_s;    /* simulated seconds of the whole job (> 0) */
    double start_s;    /* clock at the start, s */
    double last_s;     /* clock of the last line, s */
    double interval_s; /* least clock time between two lines, s */
    int lines;         /* lines formatted so far */
    int width;         /* longest line so far (the padding of shorter ones) */
    int finished;      /* the 100 % line has been formatted */
};

/* Starts a job of total_s simulated seconds at clock now_s; interval SIM_PROGRESS_INTERVAL_S. */
void sim_progress_start(struct sim_progress *p, double total_s, double now_s);

/* The line for done_s simulated seconds (clamped to 0 .. total_s) at clock now_s, if one is due:
 * the interval has passed since the last line (or, for the first, since the start), or done_s
 * reached total_s (that line once, and only when an earlier line was due: a job shorter than
 * one interval prints nothing, so the caller writes a final newline only when p->lines > 0).
 * Returns its length (no newline, no '\r'; padded so that a shorter line overwrites a longer
 * one), 0 when none is due, -EINVAL for bad arguments. With n >= SIM_PROGRESS_LINE_MAX the
 * line is never truncated. */
int sim_progress_line(struct sim_progress *p, double done_s, double now_s, char *buf, size_t n);

#endif
