/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Aligner and segmenter on sample-index time; see scd_align.h. */
#include "daemon/lib/scd_align.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct slot {
    double *x;       /* [seg_len x nch] */
    uint8_t *filled; /* [seg_len x nch]: 1 once a sample (valid or not) was stored */
    size_t nfilled;  /* of those, how many are 1 */
};

struct scd_align {
    struct scd_align_params p;
    struct slot slot[SCD_ALIGN_SLOTS];
    bool started;
    uint64_t oldest;               /* segment number of the oldest open segment */
    uint64_t hw[SCD_ALIGN_MAX_CH]; /* per channel: index after the highest sample stored */
    uint64_t max_hw;               /* max over channels of hw */
    struct scd_align_stats st;
};

static void slot_clear(struct scd_align *a, struct slot *sl)
{
    size_t n = (size_t)a->p.seg_len * a->p.nch;
    for (size_t i = 0; i < n; i++)
        sl->x[i] = NAN;
    memset(sl->filled, 0, n);
    sl->nfilled = 0;
}

int scd_align_new(const struct scd_align_params *p, struct scd_align **ret)
{
    if (!p || !ret || p->nch < 1 || p->nch > SCD_ALIGN_MAX_CH || p->seg_len < 2 ||
        p->seg_per_window < 1 || !(p->min_valid_fraction >= 0.0 && p->min_valid_fraction <= 1.0) ||
        !p->on_segment)
        return -EINVAL;
    struct scd_align *a = calloc(1, sizeof(*a));
    if (!a)
        return -ENOMEM;
    a->p = *p;
    size_t n = (size_t)p->seg_len * p->nch;
    for (unsigned k = 0; k < SCD_ALIGN_SLOTS; k++) {
        a->slot[k].x = malloc(n * sizeof(double));
        a->slot[k].filled = malloc(n);
        if (!a->slot[k].x || !a->slot[k].filled) {
            scd_align_free(a);
            return -ENOMEM;
        }
    }
    *ret = a;
    return 0;
}

struct scd_align *scd_align_free(struct scd_align *a)
{
    if (!a)
        return NULL;
    for (unsigned k = 0; k < SCD_ALIGN_SLOTS; k++) {
        free(a->slot[k].x);
        free(a->slot[k].filled);
    }
    free(a);
    return NULL;
}

static struct slot *slot_of(struct scd_align *a, uint64_t s)
{
    return &a->slot[s % SCD_ALIGN_SLOTS];
}

static void start_at(struct scd_align *a, uint64_t s)
{
    a->started = true;
    a->oldest = s;
    for (unsigned k = 0; k < SCD_ALIGN_SLOTS; k++)
        slot_clear(a, &a->slot[k]);
}

/* Fill runs of missing (NaN) samples of channel ch that have a valid neighbour on both sides and
 * are at most max_interp long. Returns the number of samples filled. */
static uint32_t interpolate(const struct scd_align *a, double *x, unsigned ch)
{
    const unsigned nch = a->p.nch;
    const uint32_t len = a->p.seg_len;
    uint32_t filled = 0;
    uint32_t i = 0;
    while (i < len) {
        if (!isnan(x[(size_t)i * nch + ch])) {
            i++;
            continue;
        }
        uint32_t j = i;
        while (j < len && isnan(x[(size_t)j * nch + ch]))
            j++;
        /* run [i, j) is missing */
        if (i > 0 && j < len && j - i <= a->p.max_interp) {
            double y0 = x[(size_t)(i - 1) * nch + ch];
            double y1 = x[(size_t)j * nch + ch];
            double span = (double)(j - i + 1);
            for (uint32_t k = i; k < j; k++)
                x[(size_t)k * nch + ch] = y0 + (y1 - y0) * (double)(k - i + 1) / span;
            filled += j - i;
        }
        i = j;
    }
    return filled;
}

/* Deliver the oldest open segment and open the next one in its slot. */
static void close_oldest(struct scd_align *a, bool forced)
{
    const uint64_t s = a->oldest;
    struct slot *sl = slot_of(a, s);
    struct scd_segment seg = {
        .index = s,
        .start = s * a->p.seg_len,
        .window = s / a->p.seg_per_window,
        .pos = (unsigned)(s % a->p.seg_per_window),
        .nch = a->p.nch,
        .len = a->p.seg_len,
        .x = sl->x,
        .valid = true,
        .forced = forced,
    };
    for (unsigned ch = 0; ch < a->p.nch; ch++) {
        uint32_t missing = 0;
        for (uint32_t i = 0; i < a->p.seg_len; i++)
            missing += isnan(sl->x[(size_t)i * a->p.nch + ch]) ? 1u : 0u;
        seg.n_missing[ch] = missing;
        seg.n_interp[ch] = (missing && a->p.max_interp) ? interpolate(a, sl->x, ch) : 0;
        seg.valid_fraction[ch] =
            (double)(a->p.seg_len - missing + seg.n_interp[ch]) / (double)a->p.seg_len;
        if (seg.valid_fraction[ch] < a->p.min_valid_fraction)
            seg.valid = false;
    }
    a->st.segments++;
    if (!seg.valid)
        a->st.invalid++;
    a->p.on_segment(a->p.ctx, &seg);
    slot_clear(a, sl);
    a->oldest = s + 1;
}

/* Close the oldest segments while they are complete or overdue. */
static void close_ready(struct scd_align *a)
{
    for (;;) {
        uint64_t end = (a->oldest + 1) * a->p.seg_len;
        /* a segment with holes waits hold samples more for late ones; a full one closes now */
        bool full = slot_of(a, a->oldest)->nfilled == (size_t)a->p.seg_len * a->p.nch;
        uint64_t need = full ? end : end + a->p.hold;
        bool complete = true;
        for (unsigned ch = 0; ch < a->p.nch; ch++)
            if (a->hw[ch] < need)
                complete = false;
        if (complete)
            close_oldest(a, false);
        else if (a->max_hw >= end + a->p.max_lag)
            close_oldest(a, true);
        else
            return;
    }
}

/* Make segment s open: close older ones as they are (forced). A jump of more than
 * 2 * SCD_ALIGN_SLOTS segments skips the empty segments in between. */
static void advance_to(struct scd_align *a, uint64_t s)
{
    if (s >= a->oldest + 2u * (uint64_t)SCD_ALIGN_SLOTS) {
        a->st.jumps++;
        while (a->oldest * a->p.seg_len < a->max_hw && a->oldest < s)
            close_oldest(a, true);
        start_at(a, s);
        return;
    }
    while (s >= a->oldest + SCD_ALIGN_SLOTS)
        close_oldest(a, true);
}

int scd_align_put(struct scd_align *a, unsigned ch, uint64_t idx, const double *v, unsigned n)
{
    if (!a || ch >= a->p.nch || (n && !v))
        return -EINVAL;
    const uint32_t len = a->p.seg_len;
    int stored = 0;
    /* sample j = idx + i is row off of segment s: one division per call, not two per sample */
    uint64_t s = idx / len;
    size_t off = (size_t)(idx % len);
    for (unsigned i = 0; i < n; i++) {
        uint64_t j = idx + i;
        if (i > 0 && ++off == len) {
            off = 0;
            s++;
        }
        if (!a->started)
            start_at(a, s);
        if (s < a->oldest) {
            a->st.late++;
            continue;
        }
        if (s >= a->oldest + SCD_ALIGN_SLOTS)
            advance_to(a, s);
        struct slot *sl = slot_of(a, s);
        size_t k = off * a->p.nch + ch;
        if (sl->filled[k]) {
            a->st.dup++;
            continue;
        }
        sl->filled[k] = 1;
        sl->nfilled++;
        sl->x[k] = v[i];
        stored++;
        if (j + 1 > a->hw[ch])
            a->hw[ch] = j + 1;
        if (j + 1 > a->max_hw)
            a->max_hw = j + 1;
    }
    a->st.samples += (uint64_t)stored;
    close_ready(a);
    return stored;
}

int scd_align_flush(struct scd_align *a)
{
    if (!a || !a->started)
        return 0;
    int n = 0;
    while (a->oldest * a->p.seg_len < a->max_hw) {
        close_oldest(a, true);
        n++;
    }
    return n;
}

void scd_align_reset(struct scd_align *a)
{
    if (!a)
        return;
    a->started = false;
    memset(a->hw, 0, sizeof(a->hw));
    a->max_hw = 0;
}

void scd_align_get_stats(const struct scd_align *a, struct scd_align_stats *ret)
{
    *ret = a->st;
}
