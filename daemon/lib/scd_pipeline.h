/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_pipeline: the monitoring pipeline without the network, shared by scourd and
 * scour-analyze --candump so that the two can never disagree:
 *
 *   CAN frame -> drv_proto decode -> drv_seq (per node: unwrap, gaps, duplicates, reboots)
 *     -> samples in m/s^2 (scale, orientation) -> scd_align (segments on sample-index time)
 *     -> dsp_segment (FDD: f, MSR, quality) per segment -> window of segments_per_window
 *     -> scd_decision (statistics, significance, Table 8 class, alerts) -> on_window callback
 *
 * Window k covers sample indices [k * W, (k + 1) * W), W = segment samples * segments per
 * window; its sequence number is k + 1. A window is finished when its last segment closes or a
 * segment of a later window arrives (the missing ones count as invalid). The partial window at
 * the end of input (scd_pipeline_flush) is reported with complete = false and is not given to
 * the decision engine: a verdict needs the whole window.
 *
 * No allocation per frame or per segment; analysis runs when a segment closes (about one
 * 10000 x 3 FDD per 100 s of data), so the caller's event loop is blocked for one segment's
 * analysis at most.
 */
#ifndef SCD_PIPELINE_H
#define SCD_PIPELINE_H

#include <stdbool.h>
#include <stdint.h>

#include "daemon/lib/scd_align.h"
#include "daemon/lib/scd_config.h"
#include "daemon/lib/scd_decision.h"
#include "drivers/drv_input.h"
#include "drivers/drv_seq.h"
#include "dsp/dsp_segment.h"

#define SCD_PIPELINE_MAX_SEG 1000 /* segments per window (scd_config's limit) */

/* One segment's outcome inside a window. */
struct scd_pipeline_seg {
    bool present;                /* the segment was closed by the aligner (else: no data at all) */
    bool analysed;               /* enough valid samples to run the FDD */
    struct dsp_segment_result r; /* when analysed; r.valid says whether it gave an estimate */
    bool clipped; /* analysed, with samples at a node's full scale (r.clip_fraction > 0): the
                     estimate is not used (a saturated sensor is not a linear one) */
    double valid_fraction; /* minimum over channels, after interpolation */
    double f2_hz, f3_hz;   /* Hz, peaks in the [compensation] f2 / f3 bands (NaN: compensation
                              off, not analysed, or no peak) */
    uint32_t n_interp;     /* samples interpolated, all channels */
};

struct scd_pipeline_node {
    uint8_t node;        /* node number */
    bool seen;           /* any frame since start */
    uint64_t last_index; /* index after the node's last accepted sample */
    uint64_t last_ts_ns; /* receive time of its last frame (0 = unknown) */
    bool have_status;
    double temp_c;               /* last status temperature, degC (NaN = unknown) */
    uint8_t flags;               /* last status flags (DRV_PROTO_ST_*) */
    double rate_hz;              /* from the last status rate code (0 = unknown) */
    struct drv_seq_counters seq; /* frames per class, gap samples, reboots */
    uint64_t invalid_samples;    /* samples marked invalid on the wire */
};

struct scd_pipeline_counters {
    uint64_t frames;         /* frames given to scd_pipeline_frame */
    uint64_t sample_frames;  /* decoded sample frames */
    uint64_t status_frames;  /* decoded status frames */
    uint64_t foreign;        /* not ours (other IDs, remote frames): ignored */
    uint64_t malformed;      /* our IDs with a bad length: counted and skipped */
    uint64_t error_frames;   /* CAN error frames */
    uint64_t err_busoff;     /* of which CAN_ERR_BUSOFF */
    uint64_t err_ctrl;       /* CAN_ERR_CRTL (controller problems) */
    uint64_t err_prot;       /* CAN_ERR_PROT (protocol violations) */
    uint64_t err_other;      /* any other class */
    uint64_t segments;       /* segments closed */
    uint64_t segments_valid; /* of which gave an estimate */
    uint64_t windows;        /* windows finished (complete) */
    uint64_t verdicts;       /* windows with a class other than invalid/baseline */
    uint64_t late_samples;   /* aligner: older than the oldest open segment */
    uint64_t dup_samples;    /* aligner: already present */
};

/* One finished window. */
struct scd_pipeline_window {
    uint64_t seq;         /* window number + 1 */
    uint64_t start_index; /* first sample index */
    uint64_t end_index;   /* index after the last sample */
    uint64_t start_ns;    /* UTC ns since the epoch, estimated from frame receive times; 0 if
                             unknown */
    uint64_t end_ns;
    bool complete;  /* false: the partial window at the end of input (no decision) */
    unsigned n_seg; /* segments per window */
    const struct scd_pipeline_seg *seg; /* [n_seg] */
    struct scd_decision_result dec;     /* when complete */
    /* Means over the valid segments of quality figures (NaN when none). */
    double sv_ratio_mean, prominence_db_mean, msr_phase_abs_mean, zeta_mean, msr_s3_mean;
    double temp_c_mean;                    /* mean of the nodes' last temperatures (NaN: none) */
    double temp_c[SCD_CONFIG_NSENSORS];    /* degC, each node's (S1..S3) last status frame at
                                              the window's end, what compensation reads (NaN:
                                              none) */
    double f2_hz_mean, f3_hz_mean;         /* Hz, means over the valid segments (NaN: none) */
    struct scd_pipeline_counters counters; /* cumulative at the end of the window */
};

typedef void (*scd_pipeline_window_fn)(void *ctx, const struct scd_pipeline_window *w);

struct scd_pipeline;

/* Maps the config onto the aligner, dsp and decision parameters and creates them. On failure
 * err says what (e.g. a dsp parameter the config validator let through). -EINVAL, -ENOMEM. */
int scd_pipeline_new(const struct scd_config *cfg, scd_pipeline_window_fn on_window, void *ctx,
                     struct scd_pipeline **ret, char *err, size_t errlen);
struct scd_pipeline *scd_pipeline_free(struct scd_pipeline *p);

/* Feed one received frame. 0, or -EINVAL for NULL. Bad frames are counted, never errors. */
int scd_pipeline_frame(struct scd_pipeline *p, const struct drv_rx *rx);

/* Feed samples that are already in m/s^2, all nodes at once: x [n x 3] row-major (S1, S2, S3
 * of one sample index per row; NaN = missing), the first row at sample index `index`. They go
 * straight to scd_align, so a record read from a file shares everything after the frame
 * decoding with the CAN path (segments, windows, dsp, decision, reports). No frame counter
 * moves; the windows have no UTC times (start_ns = end_ns = 0). 0, or -EINVAL for NULL. */
int scd_pipeline_samples(struct scd_pipeline *p, uint64_t index, const double *x, size_t n);

/* End of input: closes the open segments and reports the partial window (complete = false). */
void scd_pipeline_flush(struct scd_pipeline *p);

/* Apply a reloaded config. Analysis and decision parameters take effect at once (the decision
 * state is kept); a change of the segment/window geometry or of the node layout is refused with
 * -EBUSY (restart the daemon for it). 0, 1 when the compensation model starts training afresh
 * (turned on, or its training restarted: scd_decision_set_params), or -errno. */
int scd_pipeline_reconfigure(struct scd_pipeline *p, const struct scd_config *cfg, char *err,
                             size_t errlen);

struct scd_decision *scd_pipeline_decision(struct scd_pipeline *p);
const struct scd_pipeline_counters *scd_pipeline_counters(const struct scd_pipeline *p);
/* Node table, [n] with n = SCD_CONFIG_NSENSORS, in S1, S2, S3 order. */
const struct scd_pipeline_node *scd_pipeline_nodes(const struct scd_pipeline *p, unsigned *ret_n);
/* Highest sample index seen over all nodes (progress measure for the watchdog). */
uint64_t scd_pipeline_progress(const struct scd_pipeline *p);

/* Samples a node may trail the most advanced node before it counts as silent
 * ([can] node_timeout_s * sample rate). */
uint64_t scd_pipeline_lag_limit(const struct scd_pipeline *p);

/* The decision parameters the config gives (one mapping, used by the pipeline and the tools). */
void scd_pipeline_decision_params(const struct scd_config *cfg, struct scd_decision_params *ret);
/* The decision parameters of the default config (the shipped operating point). */
void scd_pipeline_decision_defaults(struct scd_decision_params *ret);
/* The dsp segment parameters the config gives. */
void scd_pipeline_dsp_params(const struct scd_config *cfg, struct dsp_segment_params *ret);

/* f2 / f3 of the last dsp_segment_execute of dsp: the highest interior local maximum of the
 * trace of the spectral density matrix in lines [lo, hi), refined as the FDD peak (first
 * singular value, dsp_fdd_peak) of the 7 lines around it: a mode frequency for the
 * compensation without decomposing the whole band (a tenth of the cost). The execute computes
 * the cross-spectra of its search band only: lines [lo, hi) are computed first when missing
 * (dsp_segment_spectra, a second Welch pass), unless dsp_segment_set_lines had the execute
 * compute them (the pipeline sets the f2 / f3 lines so). 0, -ENOENT (no interior peak),
 * -EINVAL. */
int scd_pipeline_band_peak(struct dsp_segment *dsp, size_t lo, size_t hi, double *ret_hz);

/* The MSR of both mid-spans ([analysis] msr_nodes = s1s3): sign(msr) sqrt(|msr| |msr_s3|), msr =
 * S1/S2 and msr_s3 = S3/S2 of one segment (dimensionless). In ln units the mean of the two. */
double scd_pipeline_msr_pair(double msr, double msr_s3);

/* The f2 / f3 bands of cfg's [compensation] as spectral lines [lo, hi) of dsp (the segment
 * analysis made from cfg), for scd_pipeline_band_peak: index 0 f2, 1 f3. Returns true when the
 * pipeline searches them (compensation on and both bands below Nyquist with >= 3 lines). */
bool scd_pipeline_f23_lines(const struct scd_config *cfg, const struct dsp_segment *dsp,
                            size_t ret_lo[2], size_t ret_hi[2]);

/* The Welch lengths of cfg's analysis carried over to the sample rate fs_hz: welch_nperseg and
 * welch_nfft keep their duration (scaled by fs_hz / sample_rate_hz), each rounded to the
 * nearest power of two (ties up), nperseg at least 16 and nfft at least nperseg. The defaults,
 * 2048 / 8192 at 100 Hz (20.48 s blocks, 81.92 s FFT), become 1024 / 4096 at 50 Hz and
 * 256 / 1024 at 10 or 12 Hz. The rule for a record whose rate is not the configured one
 * (scour-analyze); the config's own keys are never changed by it: an explicit key wins. */
void scd_pipeline_welch_at_rate(const struct scd_config *cfg, double fs_hz, unsigned *ret_nperseg,
                                unsigned *ret_nfft);

#endif
