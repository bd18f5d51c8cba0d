/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The monitoring pipeline without the network; see scd_pipeline.h. */
#include "daemon/lib/scd_pipeline.h"

#include <errno.h>
#include <linux/can/error.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NCH SCD_CONFIG_NSENSORS

struct scd_pipeline {
    struct scd_config cfg;
    struct drv_proto_ids ids;
    struct drv_seq seq[NCH];
    struct scd_pipeline_node node[NCH];
    double scale[NCH]; /* m/s^2 per LSB, orientation sign included */
    struct scd_align *align;
    struct dsp_segment *dsp;
    struct scd_decision *dec;
    scd_pipeline_window_fn on_window;
    void *ctx;

    unsigned nseg;
    uint64_t seg_len;
    double fs;
    bool have_window;
    uint64_t window;              /* number of the window being collected */
    struct scd_pipeline_seg *seg; /* [nseg] */
    double *f_valid, *msr_valid;  /* [nseg] */
    bool f23;                     /* search f2 and f3 (compensation on) */
    size_t f23_lo[2], f23_hi[2];  /* their bands, spectral lines [lo, hi) */

    /* sample index <-> receive time, from the latest accepted sample frame */
    uint64_t ts_ref_index, ts_ref_ns;
    uint64_t progress;
    struct scd_pipeline_counters c;
};

static enum dsp_window_kind map_window(enum scd_cfg_window w)
{
    switch (w) {
    case SCD_CFG_WINDOW_HAMMING:
        return DSP_WINDOW_HAMMING;
    case SCD_CFG_WINDOW_RECT:
        return DSP_WINDOW_RECT;
    case SCD_CFG_WINDOW_HANN:
    default:
        return DSP_WINDOW_HANN;
    }
}

void scd_pipeline_dsp_params(const struct scd_config *cfg, struct dsp_segment_params *ret)
{
    dsp_segment_params_default(ret);
    ret->fs = cfg->analysis.sample_rate_hz;
    ret->nch = NCH;
    ret->n = scd_config_segment_samples(cfg);
    ret->decim = cfg->analysis.decimation;
    ret->nperseg = cfg->analysis.welch_nperseg;
    ret->noverlap = scd_config_welch_noverlap(cfg);
    ret->nfft = cfg->analysis.welch_nfft;
    ret->window = map_window(cfg->analysis.window);
    ret->band_lo = cfg->analysis.band_low_hz;
    ret->band_hi = cfg->analysis.band_high_hz;
    ret->estimator = cfg->analysis.msr_estimator == SCD_CFG_MSR_CROSS      ? DSP_MSR_CROSS
                     : cfg->analysis.msr_estimator == SCD_CFG_MSR_CROSSREF ? DSP_MSR_CROSSREF
                                                                           : DSP_MSR_SVD;
    ret->detrend_mean = cfg->analysis.welch_detrend;
    ret->ch_s1 = 0;
    ret->ch_s2 = 1;
    ret->ch_s3 = 2;
    ret->ch_ref = -1;
    /* a node's full scale: +-(2^23 - 1) LSB times its scale; a sample there has clipped */
    for (unsigned i = 0; i < NCH; i++)
        ret->clip_level_ch[i] = DRV_PROTO_RAW_MAX * cfg->sensors[i].scale;
}

/* Whole windows of win_s s in h hours (rounded up), at least lo. */
static unsigned windows_of(double h, double win_s, unsigned lo)
{
    double n = ceil(h * 3600.0 / win_s - 1e-9);
    return n < lo ? lo : n > 1e9 ? 1000000000u : (unsigned)n;
}

void scd_pipeline_decision_params(const struct scd_config *cfg, struct scd_decision_params *ret)
{
    memset(ret, 0, sizeof(*ret));
    ret->baseline_windows = cfg->decision.baseline_windows;
    ret->test = cfg->decision.test == SCD_CFG_TEST_KSIGMA ? SCD_DECISION_TEST_KSIGMA
                                                          : SCD_DECISION_TEST_TTEST;
    ret->k = cfg->decision.k;
    ret->alpha = cfg->decision.alpha;
    ret->pool_windows = cfg->decision.current_windows;
    ret->min_rel_f = cfg->decision.min_rel_change_f;
    ret->min_rel_msr = cfg->decision.min_rel_change_msr;
    ret->raise_windows = cfg->decision.raise_windows;
    ret->raise_windows_warning = cfg->decision.raise_windows_warning;
    ret->clear_windows = cfg->decision.clear_windows;
    ret->min_valid_segments = cfg->decision.min_window_segments;
    if (cfg->compensation.mode != SCD_CFG_COMP_OFF) {
        struct scd_envcomp_params *c = &ret->comp;
        double win_s = cfg->analysis.segment_s * cfg->analysis.segments_per_window;
        c->mode = (enum scd_envcomp_mode)cfg->compensation.mode;
        c->n_nodes = NCH;
        c->n_tau = 3;
        c->tau_s[0] = cfg->compensation.tau_fast_h * 3600.0;
        c->tau_s[1] = cfg->compensation.tau_mid_h * 3600.0;
        c->tau_s[2] = cfg->compensation.tau_slow_h * 3600.0;
        c->dt_s = win_s;
        c->train_windows = windows_of(cfg->compensation.training_h, win_s, 2);
        if (c->train_windows > SCD_ENVCOMP_MAX_TRAIN)
            c->train_windows = SCD_ENVCOMP_MAX_TRAIN;
        c->min_per_param = cfg->compensation.min_windows_per_param;
        c->min_span_c = cfg->compensation.min_span_c;
        c->ridge = cfg->compensation.ridge;
        c->range_margin_c = cfg->compensation.range_margin_c;
        c->range_margin_rel = cfg->compensation.range_margin_rel;
        c->temp_min_c = cfg->compensation.temp_min_c;
        c->temp_max_c = cfg->compensation.temp_max_c;
        c->stuck_windows = cfg->compensation.stuck_windows;
        c->stuck_tol_c = cfg->compensation.stuck_tol_c;
        c->max_leverage_ratio = cfg->compensation.max_leverage_ratio;
        c->mean_windows = windows_of(cfg->compensation.daily_mean_h, win_s, 0);
        if (c->mean_windows > SCD_ENVCOMP_MAX_MEAN) /* short windows: the longest mean kept */
            c->mean_windows = SCD_ENVCOMP_MAX_MEAN;
        c->learn_windows = windows_of(cfg->compensation.learning_h, win_s, 0);
        c->learn_outside = cfg->compensation.learn_new_weather;
        c->refit_windows = windows_of(cfg->compensation.refit_h, win_s, 1);
    }
    ret->n_cal = cfg->calibration.n;
    for (size_t i = 0; i < cfg->calibration.n && i < SCD_DECISION_MAX_CAL; i++) {
        ret->cal_depth_m[i] = cfg->calibration.point[i].depth_m;
        ret->cal_msr[i] = cfg->calibration.point[i].msr;
        ret->cal_f_hz[i] = cfg->calibration.point[i].f_hz;
        ret->cal_sd_rel_msr[i] = cfg->calibration.point[i].sd_rel_msr;
        ret->cal_sd_rel_f[i] = cfg->calibration.point[i].sd_rel_f;
    }
    ret->cal_band = cfg->calibration.band;
}

static void set_node_layout(struct scd_pipeline *p)
{
    drv_proto_ids_default(&p->ids);
    p->ids.sample_base = (uint16_t)p->cfg.can.sample_base_id;
    p->ids.status_base = (uint16_t)p->cfg.can.status_base_id;
    p->ids.n_nodes = NCH;
    for (unsigned i = 0; i < NCH; i++) {
        p->ids.nodes[i] = (uint8_t)p->cfg.can.node[i];
        p->scale[i] = p->cfg.sensors[i].scale * (double)p->cfg.sensors[i].sign;
    }
}

int scd_pipeline_band_peak(struct dsp_segment *dsp, size_t lo, size_t hi, double *ret_hz)
{
    size_t nf = dsp_segment_nf(dsp);
    if (hi > nf)
        hi = nf;
    if (hi < lo + 3)
        return -EINVAL;
    /* the segment's analysis computed its band's lines only (and those of
     * dsp_segment_set_lines, as the pipeline's are): these first (a no-op when there) */
    int e = dsp_segment_spectra(dsp, lo, hi);
    if (e < 0)
        return e;
    const double complex *g = dsp_segment_G(dsp);
    size_t best = 0;
    double bv = -1.0, prev = -1.0, cur = -1.0;
    for (size_t l = lo; l < hi; l++) { /* interior local maxima of the trace */
        double t = 0.0;
        for (unsigned c = 0; c < NCH; c++)
            t += creal(g[(l * NCH + c) * NCH + c]);
        if (l >= lo + 2 && cur > prev && cur >= t && cur > bv) {
            bv = cur;
            best = l - 1;
        }
        prev = cur;
        cur = t;
    }
    if (bv < 0.0)
        return -ENOENT;
    size_t a = best >= lo + 3 ? best - 3 : lo, b = best + 4 <= hi ? best + 4 : hi;
    int err = 0;
    struct dsp_fdd *fdd = dsp_segment_decompose(dsp, a, b, &err);
    if (!fdd)
        return err < 0 ? err : -EIO;
    struct dsp_peak pk;
    int r = dsp_fdd_peak(fdd, a, b, dsp_segment_df(dsp), &pk);
    if (r < 0)
        return r;
    *ret_hz = pk.f_hz;
    return 0;
}

static void find_f23(struct scd_pipeline *p, struct scd_pipeline_seg *ps)
{
    double f;
    /* the execute computed both bands' lines (set_f23): the band peaks compute no spectra */
    if (scd_pipeline_band_peak(p->dsp, p->f23_lo[0], p->f23_hi[0], &f) == 0)
        ps->f2_hz = f;
    if (scd_pipeline_band_peak(p->dsp, p->f23_lo[1], p->f23_hi[1], &f) == 0)
        ps->f3_hz = f;
}

static void on_segment(void *ctx, const struct scd_segment *s);

static void window_reset(struct scd_pipeline *p, uint64_t w)
{
    p->have_window = true;
    p->window = w;
    memset(p->seg, 0, sizeof(p->seg[0]) * p->nseg);
    for (unsigned i = 0; i < p->nseg; i++)
        p->seg[i].f2_hz = p->seg[i].f3_hz = NAN;
}

bool scd_pipeline_f23_lines(const struct scd_config *cfg, const struct dsp_segment *dsp,
                            size_t ret_lo[2], size_t ret_hi[2])
{
    bool ok = cfg->compensation.mode != SCD_CFG_COMP_OFF;
    double df = dsp_segment_df(dsp);
    size_t nf = dsp_segment_nf(dsp);
    double nyq = df * (double)(nf - 1);
    const double lo[2] = {cfg->compensation.f2_band_low_hz, cfg->compensation.f3_band_low_hz};
    const double hi[2] = {cfg->compensation.f2_band_high_hz, cfg->compensation.f3_band_high_hz};
    for (int i = 0; i < 2; i++) {
        ret_lo[i] = (size_t)floor(lo[i] / df);
        ret_hi[i] = (size_t)ceil(hi[i] / df) + 1;
        if (ret_hi[i] > nf)
            ret_hi[i] = nf;
        if (ret_hi[i] < ret_lo[i] + 3 || !(hi[i] < nyq))
            ok = false; /* above Nyquist (a low-rate record): no f2 / f3 */
    }
    return ok;
}

static void set_f23(struct scd_pipeline *p, const struct scd_config *cfg)
{
    p->f23 = scd_pipeline_f23_lines(cfg, p->dsp, p->f23_lo, p->f23_hi);
    /* the f2 / f3 lines from the segment's own Welch pass (the FFTs shared): with the
     * compensation off, or no f2 / f3, the segment computes its band only. The lines are
     * valid ones, so this cannot fail (if it did, the band peaks would compute them). */
    (void)dsp_segment_set_lines(p->dsp, p->f23 ? 2 : 0, p->f23_lo, p->f23_hi);
}

int scd_pipeline_new(const struct scd_config *cfg, scd_pipeline_window_fn on_window, void *ctx,
                     struct scd_pipeline **ret, char *err, size_t errlen)
{
    if (!cfg || !on_window || !ret)
        return -EINVAL;
    int r = scd_config_validate(cfg, err, errlen);
    if (r < 0)
        return r;
    struct scd_pipeline *p = calloc(1, sizeof(*p));
    if (!p)
        return -ENOMEM;
    p->cfg = *cfg;
    p->on_window = on_window;
    p->ctx = ctx;
    p->nseg = cfg->analysis.segments_per_window;
    p->seg_len = scd_config_segment_samples(cfg);
    p->fs = cfg->analysis.sample_rate_hz;
    set_node_layout(p);
    r = drv_proto_ids_check(&p->ids);
    if (r < 0) {
        snprintf(err, errlen, "[can] node IDs do not form a valid protocol layout");
        goto fail;
    }
    struct drv_seq_params sp;
    drv_seq_params_default(&sp);
    sp.late_horizon = cfg->analysis.late_horizon_samples;
    for (unsigned i = 0; i < NCH; i++) {
        drv_seq_init(&p->seq[i], &sp);
        p->node[i].node = p->ids.nodes[i];
        p->node[i].temp_c = NAN;
    }
    p->seg = calloc(p->nseg, sizeof(*p->seg));
    p->f_valid = calloc(p->nseg, sizeof(double));
    p->msr_valid = calloc(p->nseg, sizeof(double));
    if (!p->seg || !p->f_valid || !p->msr_valid) {
        r = -ENOMEM;
        goto fail;
    }
    struct scd_align_params ap = {
        .nch = NCH,
        .seg_len = (uint32_t)p->seg_len,
        .seg_per_window = p->nseg,
        /* a node may lag the others by the node timeout before its segment is closed */
        .max_lag = (uint32_t)(cfg->can.node_timeout_s * p->fs),
        /* a frame placed late (drv_seq late_horizon) still finds its segment open */
        .hold = cfg->analysis.late_horizon_samples,
        .max_interp = cfg->analysis.max_gap_interp_samples,
        .min_valid_fraction = cfg->analysis.min_valid_fraction,
        .on_segment = on_segment,
        .ctx = p,
    };
    r = scd_align_new(&ap, &p->align);
    if (r < 0) {
        snprintf(err, errlen, "aligner: %s", strerror(-r));
        goto fail;
    }
    struct dsp_segment_params dp;
    scd_pipeline_dsp_params(cfg, &dp);
    r = dsp_segment_new(&dp, &p->dsp);
    if (r < 0) {
        snprintf(err, errlen, "[analysis]: the analysis rejects these parameters: %s",
                 dsp_strerror(r));
        goto fail;
    }
    set_f23(p, cfg);
    struct scd_decision_params decp;
    scd_pipeline_decision_params(cfg, &decp);
    r = scd_decision_new(&decp, &p->dec);
    if (r < 0) {
        snprintf(err, errlen, "[decision]: the decision engine rejects these parameters");
        goto fail;
    }
    *ret = p;
    return 0;
fail:
    scd_pipeline_free(p);
    return r < 0 ? r : -EINVAL;
}

struct scd_pipeline *scd_pipeline_free(struct scd_pipeline *p)
{
    if (!p)
        return NULL;
    scd_align_free(p->align);
    dsp_segment_free(p->dsp);
    scd_decision_free(p->dec);
    free(p->seg);
    free(p->f_valid);
    free(p->msr_valid);
    free(p);
    return NULL;
}

static uint64_t index_to_ns(const struct scd_pipeline *p, uint64_t idx)
{
    if (!p->ts_ref_ns)
        return 0;
    double dt = ((double)idx - (double)p->ts_ref_index) / p->fs * 1e9;
    double t = (double)p->ts_ref_ns + dt;
    /* beyond 2^64 ns (the year 2554) the time is not representable: unknown, as before 1970 */
    return t > 0 && t < 18446744073709551616.0 ? (uint64_t)t : 0;
}

static double mean_of(const double *x, size_t n)
{
    if (!n)
        return NAN;
    double s = 0;
    for (size_t i = 0; i < n; i++)
        s += x[i];
    return s / (double)n;
}

double scd_pipeline_msr_pair(double msr, double msr_s3)
{
    return copysign(sqrt(fabs(msr) * fabs(msr_s3)), msr);
}

static void finish_window(struct scd_pipeline *p, bool complete)
{
    struct scd_pipeline_window w;
    memset(&w, 0, sizeof(w));
    w.seq = p->window + 1;
    w.start_index = p->window * p->nseg * p->seg_len;
    w.end_index = w.start_index + p->nseg * p->seg_len;
    w.start_ns = index_to_ns(p, w.start_index);
    w.end_ns = index_to_ns(p, w.end_index);
    w.complete = complete;
    w.n_seg = p->nseg;
    w.seg = p->seg;
    size_t nv = 0;
    /* per analysed segment: SV ratio, prominence, |MSR phase|, zeta, MSR of S3, f2, f3 */
    double q[7][SCD_PIPELINE_MAX_SEG];
    size_t nq[7] = {0};
    bool pair = p->cfg.analysis.msr_nodes == SCD_CFG_MSR_NODES_S1S3;
    for (unsigned i = 0; i < p->nseg; i++) {
        const struct dsp_segment_result *r = &p->seg[i].r;
        if (!p->seg[i].analysed || !r->valid || p->seg[i].clipped ||
            (pair && !(isfinite(r->msr_s3) && r->msr_s3 != 0.0)))
            continue;
        p->f_valid[nv] = r->f_hz;
        p->msr_valid[nv] = pair ? scd_pipeline_msr_pair(r->msr, r->msr_s3) : r->msr;
        nv++;
        q[0][nq[0]++] = r->sv_ratio;
        q[1][nq[1]++] = r->prominence_db;
        q[2][nq[2]++] = fabs(r->msr_phase);
        if (isfinite(r->zeta))
            q[3][nq[3]++] = r->zeta;
        if (isfinite(r->msr_s3))
            q[4][nq[4]++] = r->msr_s3;
        if (isfinite(p->seg[i].f2_hz))
            q[5][nq[5]++] = p->seg[i].f2_hz;
        if (isfinite(p->seg[i].f3_hz))
            q[6][nq[6]++] = p->seg[i].f3_hz;
    }
    w.sv_ratio_mean = mean_of(q[0], nq[0]);
    w.prominence_db_mean = mean_of(q[1], nq[1]);
    w.msr_phase_abs_mean = mean_of(q[2], nq[2]);
    w.zeta_mean = mean_of(q[3], nq[3]);
    w.msr_s3_mean = mean_of(q[4], nq[4]);
    w.f2_hz_mean = mean_of(q[5], nq[5]);
    w.f3_hz_mean = mean_of(q[6], nq[6]);
    double ts = 0;
    unsigned nt = 0;
    for (unsigned i = 0; i < NCH; i++) {
        w.temp_c[i] = p->node[i].temp_c;
        if (isfinite(p->node[i].temp_c)) {
            ts += p->node[i].temp_c;
            nt++;
        }
    }
    w.temp_c_mean = nt ? ts / nt : NAN;
    double temps[NCH];
    for (unsigned i = 0; i < NCH; i++)
        temps[i] = p->node[i].temp_c;
    if (complete) {
        struct scd_decision_window dw = {
            .seq = w.seq,
            .f_hz = p->f_valid,
            .msr = p->msr_valid,
            .n_valid = nv,
            .n_invalid = p->nseg - nv,
            .temp_c = temps,
            .n_temp = NCH,
            .f2_hz = w.f2_hz_mean,
            .f3_hz = w.f3_hz_mean,
        };
        if (w.seq > scd_decision_last_seq(p->dec) && scd_decision_step(p->dec, &dw, &w.dec) == 0) {
            p->c.windows++;
            if (w.dec.cls != SCD_DECISION_INVALID && w.dec.cls != SCD_DECISION_BASELINE)
                p->c.verdicts++;
        } else {
            /* a window at or before one already decided (the timeline went back, e.g. all
             * nodes rebooted): reported, never decided twice */
            w.complete = false;
        }
    }
    struct scd_align_stats as;
    scd_align_get_stats(p->align, &as);
    p->c.late_samples = as.late;
    p->c.dup_samples = as.dup;
    w.counters = p->c;
    p->on_window(p->ctx, &w);
}

static void on_segment(void *ctx, const struct scd_segment *s)
{
    struct scd_pipeline *p = ctx;
    if (p->have_window && s->window != p->window)
        finish_window(p, true);
    if (!p->have_window || s->window != p->window)
        window_reset(p, s->window);
    struct scd_pipeline_seg *ps = &p->seg[s->pos];
    ps->present = true;
    double vf = 1.0;
    uint32_t ni = 0;
    for (unsigned ch = 0; ch < s->nch; ch++) {
        if (s->valid_fraction[ch] < vf)
            vf = s->valid_fraction[ch];
        ni += s->n_interp[ch];
    }
    ps->valid_fraction = vf;
    ps->n_interp = ni;
    p->c.segments++;
    if (s->valid) {
        ps->analysed = true;
        dsp_segment_execute(p->dsp, s->x, NULL, &ps->r);
        ps->clipped = ps->r.clip_fraction > 0;
        if (p->f23 && ps->r.valid && !ps->clipped)
            find_f23(p, ps);
        if (ps->r.valid && !ps->clipped)
            p->c.segments_valid++;
    }
    if (s->pos == p->nseg - 1) {
        finish_window(p, true);
        p->have_window = false;
    }
}

static void count_error_frame(struct scd_pipeline *p, canid_t id)
{
    p->c.error_frames++;
    if (id & CAN_ERR_BUSOFF)
        p->c.err_busoff++;
    if (id & CAN_ERR_CRTL)
        p->c.err_ctrl++;
    if (id & CAN_ERR_PROT)
        p->c.err_prot++;
    if (!(id & (CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_PROT)))
        p->c.err_other++;
}

static void on_samples(struct scd_pipeline *p, const struct drv_proto_samples *s, uint64_t ts)
{
    unsigned ch = s->channel;
    struct scd_pipeline_node *nd = &p->node[ch];
    struct drv_seq_result sr;
    if (drv_seq_sample(&p->seq[ch], s->index, s->fd ? 32 : 16, s->n, &sr) < 0)
        return;
    nd->seq = p->seq[ch].c;
    nd->seen = true;
    nd->last_ts_ns = ts;
    if (!sr.accept)
        return;
    double v[DRV_PROTO_FD_MAX_N];
    unsigned valid = drv_proto_to_ms2(s, p->scale[ch], v);
    nd->invalid_samples += s->n - valid;
    if (sr.index + s->n > nd->last_index || sr.cls != DRV_SEQ_LATE)
        nd->last_index = sr.index + s->n; /* a placed late frame does not move it back */
    if (nd->last_index > p->progress)
        p->progress = nd->last_index;
    if (ts && sr.cls != DRV_SEQ_LATE) { /* a late frame arrived after its time */
        p->ts_ref_index = sr.index;
        p->ts_ref_ns = ts;
    }
    scd_align_put(p->align, ch, sr.index, v, s->n);
}

static void on_status(struct scd_pipeline *p, const struct drv_proto_status *st)
{
    unsigned ch = st->channel;
    struct scd_pipeline_node *nd = &p->node[ch];
    struct drv_seq_result sr;
    drv_seq_status(&p->seq[ch], st->counter, &sr);
    nd->seq = p->seq[ch].c;
    if (sr.shift != 0) {
        /* the node's first status frame fixed the high bits of the indices its classic frames
         * had so far: those samples sit at the wrong place; start the timeline afresh */
        scd_align_reset(p->align);
        p->have_window = false;
    }
    nd->seen = true;
    nd->have_status = true;
    nd->temp_c = st->temp_centi == DRV_PROTO_TEMP_UNKNOWN ? NAN : st->temp_centi / 100.0;
    nd->flags = st->flags;
    nd->rate_hz = drv_proto_rate_hz(st->rate_code);
}

int scd_pipeline_frame(struct scd_pipeline *p, const struct drv_rx *rx)
{
    if (!p || !rx)
        return -EINVAL;
    p->c.frames++;
    if (rx->frame.can_id & CAN_ERR_FLAG) {
        count_error_frame(p, rx->frame.can_id);
        return 0;
    }
    struct drv_proto_msg m;
    int r = drv_proto_decode(&p->ids, &rx->frame, &m);
    if (r == -ENOMSG) {
        p->c.foreign++;
        return 0;
    }
    if (r < 0) {
        p->c.malformed++;
        return 0;
    }
    if (m.kind == DRV_PROTO_KIND_SAMPLES) {
        p->c.sample_frames++;
        on_samples(p, &m.u.samples, rx->ts_ns);
    } else {
        p->c.status_frames++;
        on_status(p, &m.u.status);
    }
    return 0;
}

/* Samples per scd_align_put call of scd_pipeline_samples: the channels are put one after the
 * other, so a chunk must stay within the aligner's lag limit, or the first channel would close
 * a segment before the others have delivered it. */
#define SAMPLES_CHUNK 256

int scd_pipeline_samples(struct scd_pipeline *p, uint64_t index, const double *x, size_t n)
{
    if (!p || (n && !x))
        return -EINVAL;
    uint64_t lag = scd_pipeline_lag_limit(p);
    size_t chunk = lag < 1 ? 1 : lag < SAMPLES_CHUNK ? (size_t)lag : SAMPLES_CHUNK;
    double v[SAMPLES_CHUNK];
    for (size_t i = 0; i < n;) {
        uint64_t j = index + i;
        size_t m = n - i < chunk ? n - i : chunk;
        uint64_t to_end = p->seg_len - j % p->seg_len; /* never across a segment's end */
        if (m > to_end)
            m = (size_t)to_end;
        for (unsigned ch = 0; ch < NCH; ch++) {
            unsigned bad = 0;
            for (size_t k = 0; k < m; k++) {
                v[k] = x[(i + k) * NCH + ch];
                bad += !isfinite(v[k]);
            }
            struct scd_pipeline_node *nd = &p->node[ch];
            nd->seen = true;
            nd->invalid_samples += bad;
            nd->last_index = j + m;
            scd_align_put(p->align, ch, j, v, (unsigned)m);
        }
        if (j + m > p->progress)
            p->progress = j + m;
        i += m;
    }
    return 0;
}

void scd_pipeline_flush(struct scd_pipeline *p)
{
    if (!p)
        return;
    scd_align_flush(p->align);
    if (p->have_window) {
        finish_window(p, false);
        p->have_window = false;
    }
}

int scd_pipeline_reconfigure(struct scd_pipeline *p, const struct scd_config *cfg, char *err,
                             size_t errlen)
{
    int r = scd_config_validate(cfg, err, errlen);
    if (r < 0)
        return r;
    if (scd_config_segment_samples(cfg) != p->seg_len ||
        cfg->analysis.segments_per_window != p->nseg || cfg->analysis.sample_rate_hz != p->fs ||
        memcmp(cfg->can.node, p->cfg.can.node, sizeof(cfg->can.node)) != 0 ||
        cfg->can.sample_base_id != p->cfg.can.sample_base_id ||
        cfg->can.status_base_id != p->cfg.can.status_base_id ||
        cfg->analysis.max_gap_interp_samples != p->cfg.analysis.max_gap_interp_samples ||
        cfg->analysis.min_valid_fraction != p->cfg.analysis.min_valid_fraction ||
        cfg->analysis.late_horizon_samples != p->cfg.analysis.late_horizon_samples) {
        snprintf(err, errlen, "segment, window, node or gap settings changed: restart needed");
        return -EBUSY;
    }
    struct dsp_segment_params dp;
    scd_pipeline_dsp_params(cfg, &dp);
    struct dsp_segment *nd = NULL;
    r = dsp_segment_new(&dp, &nd);
    if (r < 0) {
        snprintf(err, errlen, "[analysis]: the analysis rejects these parameters: %s",
                 dsp_strerror(r));
        return r;
    }
    struct scd_decision_params decp;
    scd_pipeline_decision_params(cfg, &decp);
    int fresh = scd_decision_set_params(p->dec, &decp);
    if (fresh < 0) {
        dsp_segment_free(nd);
        snprintf(err, errlen, "[decision]: the decision engine rejects these parameters");
        return fresh;
    }
    dsp_segment_free(p->dsp);
    p->dsp = nd;
    set_f23(p, cfg);
    p->cfg = *cfg;
    set_node_layout(p); /* scales and signs may change */
    return fresh;
}

struct scd_decision *scd_pipeline_decision(struct scd_pipeline *p)
{
    return p->dec;
}

const struct scd_pipeline_counters *scd_pipeline_counters(const struct scd_pipeline *p)
{
    return &p->c;
}

const struct scd_pipeline_node *scd_pipeline_nodes(const struct scd_pipeline *p, unsigned *ret_n)
{
    *ret_n = NCH;
    return p->node;
}

uint64_t scd_pipeline_progress(const struct scd_pipeline *p)
{
    return p->progress;
}

uint64_t scd_pipeline_lag_limit(const struct scd_pipeline *p)
{
    return (uint64_t)(p->cfg.can.node_timeout_s * p->fs);
}

/* The defaults are the config table's. They were chosen by the detection study
 * (tests/bench/DETECTION.md), which drives the simulator, dsp_segment and the decision engine:
 * measured segment scatter COV of f 0.94 %, of MSR 3.7 % (SVD) / 3.2 % (CROSS) at SNR 20;
 * 1.0 m of scour: f -2.2 %, MSR -4.7 %. With B = 5, P = 2 and the t-test at alpha = 0.01,
 * 1.0 m at SNR 20 gives a scour verdict within 2 windows in 98 % of 200 runs with the SVD MSR
 * (100 % with CROSS), with no scour alert in 10 000 healthy windows with or without daily
 * temperature cycles. alpha = 0.001 misses the goal (SVD 82 %, CROSS 94 %); a longer baseline
 * (B = 10) or pool (P = 3) changes little. The minimum sizes (f 0.5 %, MSR 1.5 %) cut nothing at
 * 1.0 m but keep a tight baseline from flagging trivial shifts. N = 2 raises the 1.0 m alert by
 * window 2 in 97 % (SVD) / 100 % (CROSS) of runs. */
void scd_pipeline_decision_defaults(struct scd_decision_params *ret)
{
    struct scd_config cfg;
    scd_config_defaults(&cfg);
    scd_pipeline_decision_params(&cfg, ret);
}

/* The power of two nearest to x (at the midpoint 1.5 k between k and 2 k: the larger). */
static unsigned pow2_near(double x)
{
    unsigned k = 1;
    while ((double)k * 1.5 <= x && k < (1u << 30))
        k *= 2;
    return k;
}

void scd_pipeline_welch_at_rate(const struct scd_config *cfg, double fs_hz, unsigned *ret_nperseg,
                                unsigned *ret_nfft)
{
    double ratio = fs_hz / cfg->analysis.sample_rate_hz;
    unsigned np = pow2_near((double)cfg->analysis.welch_nperseg * ratio);
    unsigned nf = pow2_near((double)cfg->analysis.welch_nfft * ratio);
    if (np < 16)
        np = 16;
    if (np > 1u << 20) /* the config's limits */
        np = 1u << 20;
    if (nf < np || nf > 1u << 20)
        nf = np;
    *ret_nperseg = np;
    *ret_nfft = nf;
}
