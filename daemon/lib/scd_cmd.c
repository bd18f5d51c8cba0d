/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_cmd: rate limit and log summary of commands (see scd_cmd.h). */
#include "daemon/lib/scd_cmd.h"

#include <errno.h>
#include <stdio.h>

#define COST_MS    (60000u / SCD_CMD_PER_MINUTE)
#define CREDIT_MAX ((uint64_t)SCD_CMD_BURST * COST_MS)

void scd_cmd_limit_init(struct scd_cmd_limit *l, uint64_t now_ms)
{
    *l = (struct scd_cmd_limit){.credit_ms = CREDIT_MAX, .last_ms = now_ms};
}

int scd_cmd_limit_take(struct scd_cmd_limit *l, uint64_t now_ms)
{
    if (now_ms > l->last_ms) {
        uint64_t dt = now_ms - l->last_ms;
        l->credit_ms = dt >= CREDIT_MAX - l->credit_ms ? CREDIT_MAX : l->credit_ms + dt;
        l->last_ms = now_ms;
    }
    if (l->credit_ms < COST_MS)
        return -EBUSY;
    l->credit_ms -= COST_MS;
    return 0;
}

int scd_cmd_limit_rebaseline(struct scd_cmd_limit *l, uint64_t now_ms)
{
    if (l->rebaselined && now_ms - l->rebaseline_ms < (uint64_t)SCD_CMD_REBASELINE_S * 1000u)
        return -EAGAIN;
    l->rebaselined = true;
    l->rebaseline_ms = now_ms;
    return 0;
}

/* The escape of byte c into esc (at most 5 bytes with the NUL); its length. */
static size_t escape(unsigned char c, char esc[5])
{
    switch (c) {
    case '\\':
        return (size_t)snprintf(esc, 5, "\\\\");
    case '\n':
        return (size_t)snprintf(esc, 5, "\\n");
    case '\r':
        return (size_t)snprintf(esc, 5, "\\r");
    case '\t':
        return (size_t)snprintf(esc, 5, "\\t");
    default:
        if (c >= 0x20 && c < 0x7f) {
            esc[0] = (char)c;
            esc[1] = '\0';
            return 1;
        }
        return (size_t)snprintf(esc, 5, "\\x%02x", c);
    }
}

size_t scd_cmd_summary(const char *body, size_t len, char *buf, size_t size)
{
    char text[SCD_CMD_EXCERPT_MAX + 1];
    size_t n = 0, i;

    for (i = 0; i < len; i++) {
        char esc[5];
        size_t k = escape((unsigned char)body[i], esc);
        if (n + k > SCD_CMD_EXCERPT_MAX)
            break;
        for (size_t j = 0; j < k; j++)
            text[n++] = esc[j];
    }
    text[n] = '\0';
    if (!size)
        return 0;
    int w = snprintf(buf, size, "%s%s (%zu bytes)", text, i < len ? "..." : "", len);
    if (w < 0) {
        buf[0] = '\0';
        return 0;
    }
    return (size_t)w < size ? (size_t)w : size - 1;
}
