/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scour-analyze: the windows of the pipeline as scourd reports them, for both inputs. JSON lines
 * are scd_report_window's and scd_report_alert's (the MQTT payloads' builders, without the
 * outbox's msg_id); the table has one line per window and one per raised or cleared alert. */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "daemon/analyze/scour-analyze.h"
#include "daemon/lib/scd_report.h"

static void put_json(FILE *out, json_t *j)
{
    if (!j)
        return;
    char *s = json_dumps(j, JSON_COMPACT | JSON_REAL_PRECISION(10));
    if (s)
        fprintf(out, "%s\n", s);
    free(s);
    json_decref(j);
}

void sa_report_begin(struct sa_report *r)
{
    if (r->json)
        return;
    if (r->segments)
        sa_print_segment_header(r);
    fprintf(r->out, "%-5s %-24s %9s %9s %9s %9s  %5s  %s\n", "win", "end (UTC)", "f (Hz)", "df",
            "MSR", "dMSR", "segs", "class");
}

static void segments(struct sa_report *r, const struct scd_pipeline_window *w)
{
    for (unsigned i = 0; i < w->n_seg; i++) {
        const struct scd_pipeline_seg *s = &w->seg[i];
        uint64_t idx = (w->seq - 1) * w->n_seg + i;
        if (!w->complete && !s->present)
            continue; /* beyond the end of the record */
        double mac = NAN;
        if (r->ref_shape && s->analysed && s->r.valid)
            mac = dsp_mac_real(s->r.shape, r->ref_shape, SA_NCH);
        sa_print_segment(r, idx, s, mac);
        r->segs++;
        r->invalid_segs += !(s->analysed && s->r.valid);
    }
}

static void table_line(struct sa_report *r, const struct scd_pipeline_window *w)
{
    const struct scd_decision_result *d = &w->dec;
    char end[40];
    if (w->end_ns)
        scd_report_utc(w->end_ns, end, sizeof(end));
    else
        snprintf(end, sizeof(end), "%.1f s", (double)w->end_index / r->fs);
    if (!w->complete) {
        fprintf(r->out, "%-5llu %-24s incomplete window at the end of the input: no verdict\n",
                (unsigned long long)w->seq, end);
        return;
    }
    fprintf(r->out, "%-5llu %-24s %9.5f %+8.2f%% %9.6f %+8.2f%%  %2zu/%u  %s%s\n",
            (unsigned long long)w->seq, end, d->f.mean,
            d->f_vs_baseline.valid ? 100 * d->f_vs_baseline.rel : 0.0, d->msr.mean,
            d->msr_vs_baseline.valid ? 100 * d->msr_vs_baseline.rel : 0.0, d->f.n, w->n_seg,
            scd_decision_class_name(d->cls), d->masking ? " (masking)" : "");
    for (size_t i = 0; i < d->n_events; i++) {
        if (d->events[i].type == SCD_DECISION_EV_UPDATED)
            continue; /* the table shows raises and clears; --json has every event */
        char text[400];
        scd_report_alert_text(&d->events[i], text, sizeof(text));
        fprintf(r->out, "      alert %llu %s [%s]: %s\n", (unsigned long long)d->events[i].alert_id,
                scd_decision_event_name(d->events[i].type),
                scd_decision_severity_name(d->events[i].severity), text);
    }
}

void sa_report_window(void *ctx, const struct scd_pipeline_window *w)
{
    struct sa_report *r = ctx;
    if (w->complete)
        r->windows++;
    for (size_t i = 0; w->complete && i < w->dec.n_events; i++)
        r->alerts += w->dec.events[i].type != SCD_DECISION_EV_UPDATED;
    if (r->segments)
        segments(r, w);
    if (!r->json) {
        table_line(r, w);
        return;
    }
    put_json(r->out, scd_report_window(w, 1));
    for (size_t i = 0; w->complete && i < w->dec.n_events; i++)
        put_json(r->out, scd_report_alert(&w->dec.events[i], w));
}
