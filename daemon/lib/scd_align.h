/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Aligner and segmenter: puts the per-node sample streams side by side on the common sample
 * index (all nodes sample on one bus clock; drivers/README.md) and cuts them into segments of
 * seg_len samples, numbered on sample-index time: segment s covers [s * seg_len, (s + 1) * seg_len)
 * and belongs to window s / seg_per_window at position s % seg_per_window. Wall-clock time plays no
 * part, so a replayed log and the live bus give the same segments.
 *
 * A segment is closed, and handed to the on_segment callback, when every channel has delivered
 * samples up to its end and none is missing, or, with samples missing, when every channel is
 * hold samples past its end (room for frames that arrive late; 0 = at its end), or when any
 * channel has run max_lag samples past its end (a node that stopped sending, or is far behind).
 * Missing samples are NaN; gaps of at most max_interp samples between two valid samples are filled
 * by linear interpolation (0 = never); a segment is valid when, after that, every channel has at
 * least min_valid_fraction of its samples.
 *
 * At most SCD_ALIGN_SLOTS segments are open at once. A sample older than the oldest open segment
 * is late: dropped and counted. A sample more than SCD_ALIGN_SLOTS segments ahead of the oldest
 * open one closes the open segments as they are (their missing samples stay missing) and the
 * timeline continues at the new index. No allocation after scd_align_new.
 */
#ifndef SCD_ALIGN_H
#define SCD_ALIGN_H

#include <stdbool.h>
#include <stdint.h>

#define SCD_ALIGN_MAX_CH 8
#define SCD_ALIGN_SLOTS  3

struct scd_segment {
    uint64_t index;  /* segment number s (start sample = s * seg_len) */
    uint64_t start;  /* sample index of the first sample */
    uint64_t window; /* window number: s / seg_per_window */
    unsigned pos;    /* position in the window, 0..seg_per_window-1 */
    unsigned nch;
    uint32_t len;                            /* seg_len */
    const double *x;                         /* [len x nch] row-major, m/s^2, NaN = missing */
    uint32_t n_missing[SCD_ALIGN_MAX_CH];    /* samples missing before interpolation */
    uint32_t n_interp[SCD_ALIGN_MAX_CH];     /* of those, filled by interpolation */
    double valid_fraction[SCD_ALIGN_MAX_CH]; /* after interpolation, 0..1 */
    bool valid;                              /* every channel >= min_valid_fraction */
    bool forced;                             /* closed by max_lag or a jump, not by completion */
};

/* Called for every closed segment, in increasing segment order; seg is valid only during the
 * call. */
typedef void (*scd_align_segment_fn)(void *ctx, const struct scd_segment *seg);

struct scd_align_params {
    unsigned nch;              /* channels, 1..SCD_ALIGN_MAX_CH */
    uint32_t seg_len;          /* samples per segment, >= 2 */
    unsigned seg_per_window;   /* >= 1 */
    uint32_t max_lag;          /* samples a channel may run past a segment end before it closes */
    uint32_t hold;             /* samples every channel must be past the end of a segment with
                                  missing samples before it closes as complete (late samples
                                  still find it open); 0 = at once; at or beyond max_lag it
                                  closes by max_lag */
    uint32_t max_interp;       /* longest gap filled by interpolation, samples; 0 = never */
    double min_valid_fraction; /* 0..1 */
    scd_align_segment_fn on_segment;
    void *ctx;
};

struct scd_align_stats {
    uint64_t samples;  /* samples stored */
    uint64_t late;     /* samples dropped: older than the oldest open segment */
    uint64_t dup;      /* samples dropped: that slot already held a value for that channel */
    uint64_t jumps;    /* forward jumps that closed open segments early */
    uint64_t segments; /* segments closed */
    uint64_t invalid;  /* of those, not valid */
};

struct scd_align;

/* -EINVAL for bad parameters, -ENOMEM. */
int scd_align_new(const struct scd_align_params *p, struct scd_align **ret);
struct scd_align *scd_align_free(struct scd_align *a);

/* Store n samples of channel ch, the first at sample index idx (NaN = invalid sample). May close
 * segments (callback runs before this returns). Returns the number of samples stored (late and
 * duplicate ones are counted, not stored), or -EINVAL for a bad channel. */
int scd_align_put(struct scd_align *a, unsigned ch, uint64_t idx, const double *v, unsigned n);

/* Close every open segment as it is (end of input). Returns the number closed. */
int scd_align_flush(struct scd_align *a);

/* Forget all open segments without delivering them (e.g. after a rebaseline of the timeline). */
void scd_align_reset(struct scd_align *a);

void scd_align_get_stats(const struct scd_align *a, struct scd_align_stats *ret);

#endif
