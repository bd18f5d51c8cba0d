/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Per-node sequence unwrap and frame classification; see drv_seq.h for the classes. */
#include "drivers/drv_seq.h"

#include <errno.h>
#include <string.h>

void drv_seq_params_default(struct drv_seq_params *ret)
{
    ret->late_window = DRV_SEQ_LATE_WINDOW_DEFAULT;
    ret->late_horizon = 0;
}

int drv_seq_init(struct drv_seq *s, const struct drv_seq_params *p)
{
    if (p->late_window < 1 || p->late_window > 32767 || p->late_horizon > p->late_window)
        return -EINVAL;
    memset(s, 0, sizeof(*s));
    s->p = *p;
    return 0;
}

/* The 64-bit value congruent to v mod 2^bits nearest to ref (ties resolved forwards); values
 * that would be negative are moved up by 2^bits. */
static uint64_t unwrap(uint64_t ref, uint32_t v, unsigned bits)
{
    uint64_t m = (uint64_t)1 << bits;
    uint64_t d = ((uint64_t)v - ref) & (m - 1); /* forward distance, 0..m-1 */
    if (d < m / 2)
        return ref + d;
    uint64_t back = m - d;
    return back <= ref ? ref - back : ref + d;
}

static void hist_push(struct drv_seq *s, uint64_t idx)
{
    s->hist[s->hist_pos] = idx;
    s->hist_pos = (s->hist_pos + 1) % DRV_SEQ_HISTORY;
    if (s->hist_n < DRV_SEQ_HISTORY)
        s->hist_n++;
}

static int hist_has(const struct drv_seq *s, uint64_t idx)
{
    for (unsigned i = 0; i < s->hist_n; i++)
        if (s->hist[i] == idx)
            return 1;
    return 0;
}

/* Restart the timeline at a frame starting at idx with n samples. */
static void restart(struct drv_seq *s, uint64_t idx, unsigned n)
{
    s->hist_n = 0;
    s->hist_pos = 0;
    s->have_frame = true;
    s->expected = idx + n;
    s->ref = s->expected;
    s->have_ref = true;
    hist_push(s, idx);
}

int drv_seq_sample(struct drv_seq *s, uint32_t index, unsigned bits, unsigned n,
                   struct drv_seq_result *ret)
{
    if ((bits != 16 && bits != 32) || n < 1)
        return -EINVAL;
    if (bits == 16 && index > 0xFFFF)
        return -EINVAL;

    struct drv_seq_result r = {.cls = DRV_SEQ_FIRST, .gap = 0, .accept = true, .shift = 0};
    uint64_t idx = s->have_ref ? unwrap(s->ref, index, bits) : index;
    r.index = idx;
    s->c.frames++;

    if (!s->have_frame) {
        bool guessed = !s->have_ref && bits == 16;
        restart(s, idx, n);
        s->guessed = guessed;
    } else if (idx >= s->expected) {
        r.cls = idx == s->expected ? DRV_SEQ_IN_ORDER : DRV_SEQ_GAP;
        r.gap = idx - s->expected;
        s->c.gap_samples += r.gap;
        s->expected = idx + n;
        s->ref = s->expected;
        hist_push(s, idx);
    } else if (s->expected - idx > s->p.late_window) {
        r.cls = DRV_SEQ_REBOOT;
        s->c.reboots++;
        restart(s, idx, n);
        /* the old status counter no longer applies; a classic seq's high bits are unknown again
         * (the next status frame rebases them, without counting the reboot twice) */
        s->last_status = 0;
        s->guessed = bits == 16;
    } else {
        r.cls = hist_has(s, idx) ? DRV_SEQ_DUPLICATE : DRV_SEQ_LATE;
        r.accept = r.cls == DRV_SEQ_LATE && s->expected - idx <= s->p.late_horizon;
        if (r.accept) {
            /* a frame that overtook: its samples fill (part of) an earlier gap; remembered so
             * that a repeat of it is a duplicate; the expectation stays */
            s->c.late_placed++;
            hist_push(s, idx);
        }
    }
    s->c.cls[r.cls]++;
    *ret = r;
    return 0;
}

int drv_seq_status(struct drv_seq *s, uint32_t counter, struct drv_seq_result *ret)
{
    struct drv_seq_result r = {.cls = DRV_SEQ_IN_ORDER, .gap = 0, .accept = true, .shift = 0};
    bool frames = s->have_frame && !s->guessed; /* expected is a trustworthy reference */
    uint64_t ref = frames ? s->expected : 0;
    if (s->have_status && s->last_status > ref)
        ref = s->last_status;
    uint64_t c = (frames || s->have_status) ? unwrap(ref, counter, 32) : counter;
    r.index = c;
    s->c.status++;

    if ((frames || s->have_status) && c + s->p.late_window < ref) {
        /* backwards beyond the window: the node restarted its counter */
        r.cls = DRV_SEQ_REBOOT;
        s->c.reboots++;
        s->have_frame = false;
        s->guessed = false;
        s->hist_n = 0;
        s->hist_pos = 0;
    } else if (!s->have_status) {
        r.cls = DRV_SEQ_FIRST;
    }
    if (s->have_frame && s->guessed) {
        /* the timeline began with a classic seq of unknown high bits: move it next to c */
        uint64_t e = unwrap(c, (uint32_t)(s->expected & 0xFFFF), 16);
        r.shift = (int64_t)(e - s->expected);
        for (unsigned i = 0; i < s->hist_n; i++)
            s->hist[i] += (uint64_t)r.shift;
        s->expected = e;
        s->guessed = false;
    }
    if (!s->have_status || r.cls == DRV_SEQ_REBOOT || c > s->last_status)
        s->last_status = c;
    s->have_status = true;
    /* unwrap the next sample frame near the counter when it is ahead of what we received */
    if (!s->have_frame || c > s->expected)
        s->ref = c;
    else
        s->ref = s->expected;
    s->have_ref = true;
    s->c.status_cls[r.cls]++;
    *ret = r;
    return 0;
}

const char *drv_seq_class_name(enum drv_seq_class c)
{
    static const char *const names[DRV_SEQ_N_CLASSES] = {"first",     "in-order", "gap",
                                                         "duplicate", "late",     "reboot"};
    return (unsigned)c < DRV_SEQ_N_CLASSES ? names[c] : "?";
}
