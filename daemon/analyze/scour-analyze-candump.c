/* scour-analyze --candump FILE [-c scourd.conf]: scourd's pipeline offline. The log is read by
 * the replay driver and every frame goes through scd_pipeline, the code scourd runs, so the
 * windows printed here are the windows scourd publishes for the same log (the JSON lines are
 * scd_report_window's, the same builder as the MQTT payloads, without the outbox's msg_id). */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "daemon/lib/scd_pipeline.h"
#include "daemon/lib/scd_report.h"
#include "daemon/analyze/scour-analyze.h"
#include "drivers/drv_candump.h"

struct run {
    FILE *out;
    int json;
    unsigned windows, alerts;
};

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

static void on_window(void *ctx, const struct scd_pipeline_window *w)
{
    struct run *r = ctx;
    if (w->complete)
        r->windows++;
    if (r->json) {
        put_json(r->out, scd_report_window(w, 1));
        for (size_t i = 0; i < w->dec.n_events; i++)
            put_json(r->out, scd_report_alert(&w->dec.events[i], w));
        return;
    }
    const struct scd_decision_result *d = &w->dec;
    char end[40];
    scd_report_utc(w->end_ns, end, sizeof(end));
    if (!w->complete) {
        fprintf(r->out, "%-5llu %-24s incomplete window at the end of the log: no verdict\n",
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
        r->alerts++;
    }
}

int sa_candump_run(const char *path, const struct scd_config *cfg, int json, FILE *out, FILE *diag)
{
    struct run r = {.out = out, .json = json};
    struct scd_pipeline *pl = NULL;
    char err[512];
    int rc = scd_pipeline_new(cfg, on_window, &r, &pl, err, sizeof(err));
    if (rc < 0) {
        fprintf(diag, "scour-analyze: %s\n", err);
        return rc;
    }
    struct drv_input_params ip = {.kind = DRV_INPUT_REPLAY, .path = path, .speed = 0};
    struct drv_input *in = NULL;
    rc = drv_input_open(&ip, &in);
    if (rc < 0) {
        fprintf(diag, "scour-analyze: %s: %s\n", path, strerror(-rc));
        scd_pipeline_free(pl);
        return rc;
    }
    if (!json)
        fprintf(out, "%-5s %-24s %9s %9s %9s %9s  %5s  %s\n", "win", "end (UTC)", "f (Hz)", "df",
                "MSR", "dMSR", "segs", "class");
    static struct drv_rx rx[1024];
    for (;;) {
        int n = drv_input_read(in, rx, 1024);
        if (n == -EAGAIN)
            continue; /* a pipe that is empty now: wait for more (poll would be nicer) */
        if (n < 0) {
            if (n != -EPIPE) {
                fprintf(diag, "scour-analyze: %s: %s\n", path, strerror(-n));
                rc = n;
            }
            break;
        }
        for (int i = 0; i < n; i++)
            scd_pipeline_frame(pl, &rx[i]);
    }
    scd_pipeline_flush(pl);
    struct drv_input_stats st;
    drv_input_get_stats(in, &st);
    const struct scd_pipeline_counters *c = scd_pipeline_counters(pl);
    fprintf(diag,
            "scour-analyze: %s: %llu lines, %llu frames (%llu not ours, %llu malformed, %llu "
            "error frames), %llu bad lines skipped, %u complete windows\n",
            path, (unsigned long long)st.lines, (unsigned long long)st.frames,
            (unsigned long long)c->foreign, (unsigned long long)c->malformed,
            (unsigned long long)c->error_frames, (unsigned long long)st.bad_lines, r.windows);
    if (st.bad_lines)
        fprintf(diag, "scour-analyze: %s:%llu: last bad line: %s\n", path,
                (unsigned long long)st.last_bad_line, drv_candump_strerror(st.last_bad_err));
    drv_input_close(in);
    scd_pipeline_free(pl);
    return rc;
}
