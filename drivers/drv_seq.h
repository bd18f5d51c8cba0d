/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Per-node sequence tracking: unwraps the wire sample index of each sample frame (u16 seq of a
 * classic frame, u32 index of an FD frame) into a 64-bit global sample index, and classifies the
 * frame. Status frames (u32 full sample counter) resynchronise the unwrap and reveal reboots.
 * Pure functions over a caller-owned state (one struct drv_seq per node); no allocation.
 *
 * Classes of a sample frame, with expected = index after the last accepted frame:
 *   FIRST      first frame since init or since a reboot seen in a status frame: accepted
 *   IN_ORDER   index == expected: accepted
 *   GAP        index > expected: accepted; ret->gap = index - expected samples are missing
 *   DUPLICATE  index < expected and equal to the start of one of the last DRV_SEQ_HISTORY
 *              accepted frames: drop
 *   LATE       expected - late_window <= index < expected otherwise (a frame arriving after a
 *              later one, or overlapping accepted samples): accepted ("placed") when index >=
 *              expected - late_horizon, else dropped; the caller puts a placed frame's samples
 *              where they belong (scd_align keeps the samples it already has)
 *   REBOOT     index < expected - late_window (the counter jumped backwards): accepted, the
 *              node's timeline restarts at this frame
 * Unwrapping picks the 64-bit value nearest the reference (expected, or the last status counter
 * when that is ahead), so a 16-bit seq is unambiguous within +-32768 samples of it; a node that
 * reboots and is seen only through classic frames may look like a GAP until its next status frame
 * reports the backward jump (then REBOOT). late_window must be below 32768. After a REBOOT seen in
 * a sample frame the old status counter is forgotten, so the next status frame does not count the
 * reboot again (for a classic node it rebases the high bits, see below).
 *
 * Classes of a status frame (counter C unwrapped to 64 bits near max(expected, last status)):
 *   FIRST      first status since init
 *   IN_ORDER   C >= expected - late_window: consistent; if C is ahead of expected, later frames
 *              are unwrapped near C (this is the resynchronisation after long losses)
 *   REBOOT     C < expected - late_window (counter jumped backwards): state restarts, the next
 *              sample frame is FIRST and is unwrapped near C
 * Before a node's first status frame, a timeline started by a classic frame has unknown high bits
 * (taken as 0: index = seq); the first status frame then rebases it to the 64-bit value nearest
 * its counter, without counting a gap: ret->shift says by how much (a multiple of 65536) the
 * indices returned so far moved. FD frames carry 32 bits and are taken as they are.
 * Frames of a node go to its own struct drv_seq; the caller maps CAN IDs to nodes (drv_proto).
 */
#ifndef DRV_SEQ_H
#define DRV_SEQ_H

#include <stdbool.h>
#include <stdint.h>

#define DRV_SEQ_HISTORY             8    /* accepted frame starts remembered for duplicates */
#define DRV_SEQ_LATE_WINDOW_DEFAULT 1024 /* samples (10 s at 100 Hz) */

enum drv_seq_class {
    DRV_SEQ_FIRST = 0,
    DRV_SEQ_IN_ORDER,
    DRV_SEQ_GAP,
    DRV_SEQ_DUPLICATE,
    DRV_SEQ_LATE,
    DRV_SEQ_REBOOT,
    DRV_SEQ_N_CLASSES
};

struct drv_seq_params {
    uint32_t late_window;  /* samples, 1..32767: how far back a frame is late, not a reboot */
    uint32_t late_horizon; /* samples, 0..late_window: how far back a late frame is still
                              accepted (placed); 0 = late frames are dropped */
};

struct drv_seq_counters {
    uint64_t frames;                        /* sample frames seen */
    uint64_t status;                        /* status frames seen */
    uint64_t cls[DRV_SEQ_N_CLASSES];        /* sample frames per class */
    uint64_t status_cls[DRV_SEQ_N_CLASSES]; /* status frames per class (FIRST, IN_ORDER, REBOOT) */
    uint64_t gap_samples;                   /* sum of ret->gap over GAP frames (a gap later
                                               filled by late frames still counts) */
    uint64_t late_placed;                   /* of the LATE frames, those accepted */
    uint64_t reboots;                       /* reboots seen in sample or status frames */
};

struct drv_seq_result {
    enum drv_seq_class cls;
    uint64_t index; /* unwrapped 64-bit index of the frame's first sample (status: of C) */
    uint64_t gap;   /* GAP: samples missing before this frame; else 0 */
    bool accept;    /* true for FIRST, IN_ORDER, GAP, REBOOT and a placed LATE frame (sample
                       frames); false for drops */
    int64_t shift;  /* status: samples added to the node's earlier indices by a rebase, else 0 */
};

/* Per-node state; treat as opaque, set up with drv_seq_init. */
struct drv_seq {
    struct drv_seq_params p;
    bool have_frame;      /* a sample frame has been accepted since init/reboot */
    bool have_status;     /* a status frame has been seen since init */
    bool have_ref;        /* ref is meaningful */
    bool guessed;         /* timeline started from a classic seq before any status: high bits 0 */
    uint64_t expected;    /* index after the last accepted frame */
    uint64_t ref;         /* unwrap reference for the next sample frame */
    uint64_t last_status; /* unwrapped counter of the last status frame */
    uint64_t hist[DRV_SEQ_HISTORY];
    unsigned hist_n, hist_pos;
    struct drv_seq_counters c;
};

/* Default parameters (late_window = DRV_SEQ_LATE_WINDOW_DEFAULT, late_horizon = 0: the
 * daemon sets its own from [analysis] late_horizon_samples). */
void drv_seq_params_default(struct drv_seq_params *ret);

/* Initialise (or reset) one node's state; counters are zeroed. -EINVAL for a bad late_window or
 * a late_horizon beyond it. */
int drv_seq_init(struct drv_seq *s, const struct drv_seq_params *p);

/* Classify a sample frame: index is the wire value (seq16 of a classic frame: bits = 16; u32 of
 * an FD frame: bits = 32), n the number of samples (>= 1). 0 on success, -EINVAL bad bits/n. */
int drv_seq_sample(struct drv_seq *s, uint32_t index, unsigned bits, unsigned n,
                   struct drv_seq_result *ret);

/* Feed a status frame's u32 counter. 0 on success. */
int drv_seq_status(struct drv_seq *s, uint32_t counter, struct drv_seq_result *ret);

/* Name of a class ("first", "in-order", "gap", "duplicate", "late", "reboot"). */
const char *drv_seq_class_name(enum drv_seq_class c);

#endif
