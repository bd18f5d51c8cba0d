/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* JSON documents of the pipeline's results; see scd_report.h. */
#include "daemon/lib/scd_report.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static json_t *num(double x)
{
    return isfinite(x) ? json_real(x) : json_null();
}

void scd_report_utc(uint64_t ns, char *buf, size_t size)
{
    if (!ns) {
        snprintf(buf, size, "%s", "");
        return;
    }
    time_t s = (time_t)(ns / 1000000000u);
    unsigned ms = (unsigned)((ns / 1000000u) % 1000u);
    struct tm tm;
    gmtime_r(&s, &tm);
    char tmp[32];
    strftime(tmp, sizeof(tmp), "%Y-%m-%dT%H:%M:%S", &tm);
    snprintf(buf, size, "%s.%03uZ", tmp, ms);
}

static json_t *utc(uint64_t ns)
{
    if (!ns)
        return json_null();
    char b[40];
    scd_report_utc(ns, b, sizeof(b));
    return json_string(b);
}

static json_t *stats(const struct scd_decision_stats *f, const struct scd_decision_stats *m,
                     unsigned windows)
{
    return json_pack("{s:I, s:o, s:o, s:o, s:o, s:I}", "windows", (json_int_t)windows, "f_mean",
                     num(f->n ? f->mean : NAN), "f_std", num(f->n > 1 ? f->std : NAN), "msr_mean",
                     num(m->n ? m->mean : NAN), "msr_std", num(m->n > 1 ? m->std : NAN),
                     "n_segments", (json_int_t)f->n);
}

static json_t *change(const struct scd_decision_change *c)
{
    if (!c->valid)
        return json_null();
    return json_pack("{s:o, s:o, s:o, s:o, s:o, s:b, s:b, s:i}", "rel", num(c->rel), "delta",
                     num(c->delta), "stat", num(c->stat), "df", num(c->df), "p", num(c->p),
                     "passes_test", c->passes_test, "big_enough", c->big_enough, "direction",
                     c->direction);
}

static json_t *segments(const struct scd_pipeline_window *w)
{
    json_t *a = json_array();
    for (unsigned i = 0; a && i < w->n_seg; i++) {
        const struct scd_pipeline_seg *s = &w->seg[i];
        const char *reason = !s->present    ? "no_data"
                             : !s->analysed ? "missing_samples"
                             : s->clipped   ? "clipped"
                             : !s->r.valid  ? dsp_reason_name(s->r.reason)
                                            : "ok";
        bool ok = s->analysed && s->r.valid && !s->clipped;
        json_array_append_new(
            a, json_pack("{s:i, s:b, s:s, s:o, s:o, s:o, s:o, s:o, s:o}", "pos", (int)i, "valid",
                         ok, "reason", reason, "f_hz", num(ok ? s->r.f_hz : NAN), "msr",
                         num(ok ? s->r.msr : NAN), "msr_s3", num(ok ? s->r.msr_s3 : NAN),
                         "sv_ratio", num(ok ? s->r.sv_ratio : NAN), "valid_fraction",
                         num(s->present ? s->valid_fraction : 0.0), "clip_fraction",
                         num(s->analysed ? s->r.clip_fraction : 0.0)));
    }
    return a;
}

static json_t *counters(const struct scd_pipeline_counters *c)
{
    return json_pack("{s:I, s:I, s:I, s:I, s:I, s:I, s:I, s:I, s:I, s:I}", "frames",
                     (json_int_t)c->frames, "sample_frames", (json_int_t)c->sample_frames,
                     "status_frames", (json_int_t)c->status_frames, "foreign",
                     (json_int_t)c->foreign, "malformed", (json_int_t)c->malformed, "error_frames",
                     (json_int_t)c->error_frames, "segments", (json_int_t)c->segments,
                     "segments_valid", (json_int_t)c->segments_valid, "late_samples",
                     (json_int_t)c->late_samples, "dup_samples", (json_int_t)c->dup_samples);
}

/* depth_lo_m, depth_hi_m (null without a calibration band) and depth_hi_beyond. */
static void add_interval(json_t *o, bool have, double lo, double hi, bool hi_beyond)
{
    json_object_set_new(o, "depth_lo_m", num(have ? lo : NAN));
    json_object_set_new(o, "depth_hi_m", num(have ? hi : NAN));
    json_object_set_new(o, "depth_hi_beyond", json_boolean(have && hi_beyond));
}

/* {"s1":..,"s2":..,"s3":..} (degC, null for a node without one), or null when no node has
 * reported a temperature. */
static json_t *node_temps(const struct scd_pipeline_window *w)
{
    bool any = false;
    for (unsigned i = 0; i < SCD_CONFIG_NSENSORS; i++)
        any = any || isfinite(w->temp_c[i]);
    if (!any)
        return json_null();
    json_t *o = json_object();
    for (unsigned i = 0; i < SCD_CONFIG_NSENSORS; i++) {
        char k[8];
        snprintf(k, sizeof(k), "s%u", i + 1);
        json_object_set_new(o, k, num(w->temp_c[i]));
    }
    return o;
}

json_t *scd_report_window(const struct scd_pipeline_window *w, int with_segments)
{
    const struct scd_decision_result *d = &w->dec;
    size_t nv = 0;
    for (unsigned i = 0; i < w->n_seg; i++)
        nv += (w->seg[i].analysed && w->seg[i].r.valid) ? 1 : 0;
    const char *cls = w->complete ? scd_decision_class_name(d->cls) : "incomplete";
    json_t *o = json_pack(
        "{s:s, s:I, s:I, s:I, s:o, s:o, s:b, s:o, s:o, s:o, s:o, s:I, s:I, s:s, s:b}", "type",
        "window", "seq", (json_int_t)w->seq, "start", (json_int_t)w->start_index, "end",
        (json_int_t)w->end_index, "start_utc", utc(w->start_ns), "end_utc", utc(w->end_ns),
        "complete", w->complete, "f_mean", num(w->complete ? d->f.mean : NAN), "f_std",
        num(w->complete && d->f.n > 1 ? d->f.std : NAN), "msr_mean",
        num(w->complete ? d->msr.mean : NAN), "msr_std",
        num(w->complete && d->msr.n > 1 ? d->msr.std : NAN), "n_segments", (json_int_t)nv,
        "n_invalid", (json_int_t)(w->n_seg - nv), "class", cls, "masking",
        w->complete && d->masking);
    if (!o)
        return NULL;
    if (w->complete) {
        json_object_set_new(
            o, "baseline",
            json_pack("{s:b, s:o}", "ready", d->baseline_ready, "stats",
                      stats(&d->f_baseline, &d->msr_baseline, d->baseline_windows)));
        json_object_set_new(o, "current",
                            stats(&d->f_current, &d->msr_current, d->current_windows));
        json_object_set_new(o, "class_against", json_string(scd_decision_class_reference(d)));
        json_object_set_new(o, "class_vs_baseline",
                            json_string(scd_decision_class_name(d->cls_baseline)));
        json_object_set_new(o, "scour_episode", json_boolean(d->episode));
        json_object_set_new(
            o, "change",
            json_pack("{s:o, s:o, s:o, s:o, s:o, s:o}", "f_vs_baseline", change(&d->f_vs_baseline),
                      "msr_vs_baseline", change(&d->msr_vs_baseline), "f_vs_previous",
                      change(&d->f_vs_previous), "msr_vs_previous", change(&d->msr_vs_previous),
                      "f_vs_episode", change(&d->f_vs_episode), "msr_vs_episode",
                      change(&d->msr_vs_episode)));
        bool has_depth = d->depth_source != SCD_DECISION_DEPTH_NONE;
        json_object_set_new(o, "depth_m", num(has_depth ? d->depth_m : NAN));
        json_object_set_new(o, "depth_source",
                            json_string(scd_decision_depth_source_name(d->depth_source)));
        json_object_set_new(o, "depth_beyond", json_boolean(d->depth_beyond));
        add_interval(o, has_depth && d->depth_interval, d->depth_lo_m, d->depth_hi_m,
                     d->depth_hi_beyond);
    }
    json_object_set_new(o, "quality",
                        json_pack("{s:o, s:o, s:o, s:o, s:o}", "sv_ratio", num(w->sv_ratio_mean),
                                  "prominence_db", num(w->prominence_db_mean), "msr_phase_rad",
                                  num(w->msr_phase_abs_mean), "zeta", num(w->zeta_mean), "msr_s3",
                                  num(w->msr_s3_mean)));
    json_object_set_new(o, "temperature_c", num(w->temp_c_mean));
    json_object_set_new(o, "temp_c", node_temps(w));
    if (w->complete && w->dec.comp.status != SCD_ENVCOMP_ST_OFF) {
        const struct scd_decision_comp *c = &w->dec.comp;
        bool on = c->status == SCD_ENVCOMP_ST_COMPENSATED;
        json_object_set_new(o, "f2_hz", num(w->f2_hz_mean));
        json_object_set_new(o, "f3_hz", num(w->f3_hz_mean));
        json_object_set_new(
            o, "compensation",
            json_pack("{s:s, s:s, s:I, s:I, s:o, s:o, s:o, s:o, s:o, s:o, s:o, s:o}", "status",
                      scd_envcomp_status_name(c->status), "mode", scd_envcomp_mode_name(c->mode),
                      "training_windows", (json_int_t)c->training_windows, "training_needed",
                      (json_int_t)c->training_needed, "f_comp_rel",
                      num(on ? w->dec.f_vs_baseline.rel : NAN), "msr_comp_rel",
                      num(on ? w->dec.msr_vs_baseline.rel : NAN), "f_temp_rel",
                      num(on ? c->f_temp_rel : NAN), "msr_temp_rel",
                      num(on ? c->msr_temp_rel : NAN), "f_raw_rel", num(on ? c->f_raw_rel : NAN),
                      "msr_raw_rel", num(on ? c->msr_raw_rel : NAN), "f_resid_sd",
                      num(on ? c->f_resid_sd : NAN), "msr_resid_sd",
                      num(on ? c->msr_resid_sd : NAN)));
        json_t *co = json_object_get(o, "compensation");
        json_object_set_new(co, "model_windows", json_integer((json_int_t)c->model_windows));
        json_object_set_new(co, "learned", json_boolean(c->learned));
        json_object_set_new(co, "refitted", json_boolean(c->refitted));
        json_object_set_new(co, "outside", c->outside[0] ? json_string(c->outside) : json_null());
    }
    if (with_segments)
        json_object_set_new(o, "segments", segments(w));
    json_object_set_new(o, "counters", counters(&w->counters));
    return o;
}

static const char *class_phrase(enum scd_decision_class c)
{
    switch (c) {
    case SCD_DECISION_SCOUR:
        return "Scour suspected at the pier (frequency and mode shape ratio both down)";
    case SCD_DECISION_WARMING:
        return "Temperature rise (frequency down, mode shape ratio up)";
    case SCD_DECISION_REFILLING:
        return "Scour hole refilling (frequency and mode shape ratio both up)";
    case SCD_DECISION_COOLING:
        return "Temperature fall (frequency up, mode shape ratio down)";
    case SCD_DECISION_INDETERMINATE:
        return "Indeterminate change (only one of frequency and mode shape ratio moved)";
    default:
        return "Change";
    }
}

int scd_report_alert_text(const struct scd_decision_event *ev, char *buf, size_t size)
{
    const char *what = class_phrase(ev->cls);
    if (ev->type == SCD_DECISION_EV_CLEARED)
        return snprintf(buf, size, "Cleared: %s, alert %llu raised at window %llu.", what,
                        (unsigned long long)ev->alert_id, (unsigned long long)ev->raised_seq);
    char depth[96] = "";
    if (ev->depth_source != SCD_DECISION_DEPTH_NONE && ev->depth_interval) {
        /* the 95 % interval, rounded outwards to 0.1 m: what is known, not more */
        double lo = floor(ev->depth_lo_m * 10.0 + 1e-9) / 10.0;
        double hi = ceil(ev->depth_hi_m * 10.0 - 1e-9) / 10.0;
        snprintf(depth, sizeof(depth), "; estimated scour depth %.1f%s%.1f m", lo,
                 ev->depth_hi_beyond ? " m to beyond " : "-", hi);
    } else if (ev->depth_source != SCD_DECISION_DEPTH_NONE) {
        snprintf(depth, sizeof(depth), "; estimated scour depth %s%.1f m",
                 ev->depth_beyond ? "beyond " : "", ev->depth_m);
    }
    return snprintf(buf, size, "%s%s: frequency %+.2f %%, MSR %+.2f %% against %s, %u window%s%s.",
                    ev->type == SCD_DECISION_EV_RAISED ? "" : "Continuing: ", what,
                    ev->f_change.valid ? 100.0 * ev->f_change.rel : NAN,
                    ev->msr_change.valid ? 100.0 * ev->msr_change.rel : NAN,
                    ev->against_episode ? "the scoured state"
                    : ev->comp_status == SCD_ENVCOMP_ST_COMPENSATED
                        ? "the baseline, compensated for temperature"
                        : "the baseline",
                    ev->windows, ev->windows == 1 ? "" : "s", depth);
}

json_t *scd_report_alert(const struct scd_decision_event *ev, const struct scd_pipeline_window *w)
{
    char text[400];
    scd_report_alert_text(ev, text, sizeof(text));
    bool has_depth = ev->depth_source != SCD_DECISION_DEPTH_NONE;
    /* what the changes were judged against: the temperature model or not (null: off) */
    json_t *comp = ev->comp_status == SCD_ENVCOMP_ST_OFF
                       ? json_null()
                       : json_string(scd_envcomp_status_name(ev->comp_status));
    json_t *o = json_pack(
        "{s:s, s:I, s:s, s:s, s:s, s:b, s:I, s:I, s:i, s:o, s:o, s:s, s:o, s:o, s:o, s:o, s:s, "
        "s:b, s:s, s:o, s:o}",
        "type", "alert", "alert_id", (json_int_t)ev->alert_id, "event",
        scd_decision_event_name(ev->type), "class", scd_decision_class_name(ev->cls), "severity",
        scd_decision_severity_name(ev->severity), "active", ev->type != SCD_DECISION_EV_CLEARED,
        "raised_seq", (json_int_t)ev->raised_seq, "seq", (json_int_t)ev->seq, "windows",
        (int)ev->windows, "f_vs_baseline", change(&ev->f_vs_baseline), "msr_vs_baseline",
        change(&ev->msr_vs_baseline), "against", ev->against_episode ? "scoured_state" : "baseline",
        "compensation", comp, "f_change", change(&ev->f_change), "msr_change",
        change(&ev->msr_change), "depth_m", num(has_depth ? ev->depth_m : NAN), "depth_source",
        scd_decision_depth_source_name(ev->depth_source), "depth_beyond", ev->depth_beyond,
        "message", text, "window_start_utc", utc(w ? w->start_ns : 0), "window_end_utc",
        utc(w ? w->end_ns : 0));
    if (o)
        add_interval(o, has_depth && ev->depth_interval, ev->depth_lo_m, ev->depth_hi_m,
                     ev->depth_hi_beyond);
    return o;
}

json_t *scd_report_health(const struct scd_pipeline *p, const struct drv_input_stats *in,
                          const char *can_state, double now_s)
{
    const struct scd_pipeline_counters *c = scd_pipeline_counters(p);
    unsigned n;
    const struct scd_pipeline_node *nd = scd_pipeline_nodes(p, &n);
    json_t *nodes = json_array();
    uint64_t progress = scd_pipeline_progress(p);
    uint64_t lag_limit = scd_pipeline_lag_limit(p);
    for (unsigned i = 0; nodes && i < n; i++) {
        const struct scd_pipeline_node *x = &nd[i];
        uint64_t lag = progress > x->last_index ? progress - x->last_index : 0;
        const char *state = !x->seen                          ? "never_seen"
                            : lag > lag_limit                 ? "silent"
                            : (x->flags & DRV_PROTO_ST_FAULT) ? "fault"
                                                              : "ok";
        json_array_append_new(
            nodes,
            json_pack("{s:i, s:s, s:I, s:o, s:i, s:o, s:I, s:I, s:I, s:I, s:I, s:I, s:I}", "node",
                      x->node, "state", state, "last_index", (json_int_t)x->last_index,
                      "temperature_c", num(x->temp_c), "flags", x->flags, "rate_hz",
                      num(x->rate_hz > 0 ? x->rate_hz : NAN), "frames", (json_int_t)x->seq.frames,
                      "gaps", (json_int_t)x->seq.cls[DRV_SEQ_GAP], "gap_samples",
                      (json_int_t)x->seq.gap_samples, "duplicates",
                      (json_int_t)x->seq.cls[DRV_SEQ_DUPLICATE], "late",
                      (json_int_t)x->seq.cls[DRV_SEQ_LATE], "reboots", (json_int_t)x->seq.reboots,
                      "invalid_samples", (json_int_t)x->invalid_samples));
    }
    json_t *o =
        json_pack("{s:s, s:s, s:f, s:I, s:o, s:{s:I, s:I, s:I, s:I}, s:o}", "type", "health",
                  "can_state", can_state ? can_state : "unknown", "time", now_s, "progress_index",
                  (json_int_t)progress, "counters", counters(c), "can_errors", "busoff",
                  (json_int_t)c->err_busoff, "controller", (json_int_t)c->err_ctrl, "protocol",
                  (json_int_t)c->err_prot, "other", (json_int_t)c->err_other, "nodes", nodes);
    const struct scd_envcomp *ec =
        scd_decision_envcomp(scd_pipeline_decision((struct scd_pipeline *)p));
    char *ecj = o && ec ? scd_envcomp_health_json(ec) : NULL;
    if (ecj)
        json_object_set_new(o, "compensation", json_loads(ecj, 0, NULL));
    free(ecj);
    if (o && in)
        json_object_set_new(o, "input",
                            json_pack("{s:I, s:I, s:I, s:I, s:I, s:I, s:I}", "frames",
                                      (json_int_t)in->frames, "drops", (json_int_t)in->drops,
                                      "error_frames", (json_int_t)in->error_frames, "bad_lines",
                                      (json_int_t)in->bad_lines, "lines", (json_int_t)in->lines,
                                      "link_losses", (json_int_t)in->link_losses, "reopens",
                                      (json_int_t)in->reopens));
    return o;
}
