/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_cmd: the pure parts of scourd's command policy (scourd(8), COMMANDS): the rate limit and
 * the one-line summary of a command body for the log. No I/O, no logging, no clock of its own:
 * the caller passes CLOCK_MONOTONIC milliseconds.
 *
 * Rate limit: a token bucket over every command that reaches the program (known or not, acted
 * on or refused later): at most SCD_CMD_BURST at once and SCD_CMD_PER_MINUTE a minute on
 * average (one token back every 60000 / SCD_CMD_PER_MINUTE ms). On top of it a rebaseline is
 * accepted at most once per SCD_CMD_REBASELINE_S: it restarts the commissioning of the baseline,
 * so a stream of them would keep the bridge without a baseline (and hide scour that has
 * happened). A command refused by either limit is counted as rejected by the caller.
 */
#ifndef SCD_CMD_H
#define SCD_CMD_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define SCD_CMD_BURST        10u  /* commands at once */
#define SCD_CMD_PER_MINUTE   10u  /* commands a minute, on average */
#define SCD_CMD_REBASELINE_S 600u /* s: shortest time between two accepted rebaselines */
#define SCD_CMD_EXCERPT_MAX  120u /* characters of a body in its summary, escapes included */
#define SCD_CMD_SUMMARY_SIZE (SCD_CMD_EXCERPT_MAX + 40u) /* bytes: a summary buffer */

struct scd_cmd_limit {
    uint64_t credit_ms;     /* bucket content, ms of refill: a command costs 60000/PER_MINUTE */
    uint64_t last_ms;       /* when credit_ms was brought up to date */
    uint64_t rebaseline_ms; /* the latest accepted rebaseline */
    bool rebaselined;       /* rebaseline_ms is set */
};

/* A full bucket, no rebaseline yet. */
void scd_cmd_limit_init(struct scd_cmd_limit *l, uint64_t now_ms);

/* A command arrives: 0 = within the rate (a token taken); -EBUSY = over it (nothing taken). */
int scd_cmd_limit_take(struct scd_cmd_limit *l, uint64_t now_ms);

/* A rebaseline is about to be acted on: 0 = allowed (now the latest); -EAGAIN = within
 * SCD_CMD_REBASELINE_S of the latest accepted one. */
int scd_cmd_limit_rebaseline(struct scd_cmd_limit *l, uint64_t now_ms);

/* The body (len bytes, not necessarily NUL-terminated) on one bounded line, for the log: its
 * first bytes, printable ASCII as they are, '\' as "\\", newline, CR and tab as "\n" "\r" "\t",
 * every other byte as "\xHH", at most SCD_CMD_EXCERPT_MAX characters of that, "..." when cut,
 * then " (N bytes)". buf: size >= SCD_CMD_SUMMARY_SIZE (less is cut, still NUL-terminated).
 * Returns strlen(buf). */
size_t scd_cmd_summary(const char *body, size_t len, char *buf, size_t size);

#endif
