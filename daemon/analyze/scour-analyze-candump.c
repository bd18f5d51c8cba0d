/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scour-analyze --candump FILE [-c scourd.conf]: scourd's pipeline offline. The log is read by
 * the replay driver and every frame goes through scd_pipeline, the code scourd runs, so the
 * windows printed here are the windows scourd publishes for the same log. */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "daemon/analyze/scour-analyze.h"
#include "drivers/drv_candump.h"

/* Drains the input into the pipeline. 0 or -errno of the input. */
static int feed(struct drv_input *in, struct scd_pipeline *pl)
{
    static struct drv_rx rx[1024];
    for (;;) {
        int n = drv_input_read(in, rx, 1024);
        if (n == -EAGAIN)
            continue; /* a pipe that is empty now: wait for more (poll would be nicer) */
        if (n < 0)
            return n == -EPIPE ? 0 : n;
        for (int i = 0; i < n; i++)
            scd_pipeline_frame(pl, &rx[i]);
    }
}

int sa_candump_run(const char *path, const struct scd_config *cfg, int json, FILE *out, FILE *diag)
{
    struct sa_report r = {.out = out, .json = json, .fs = cfg->analysis.sample_rate_hz};
    struct scd_pipeline *pl = NULL;
    char err[512];
    int rc = scd_pipeline_new(cfg, sa_report_window, &r, &pl, err, sizeof(err));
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
    sa_report_begin(&r);
    rc = feed(in, pl);
    if (rc < 0)
        fprintf(diag, "scour-analyze: %s: %s\n", path, strerror(-rc));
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
    if (rc == 0 && st.frames == 0) {
        fprintf(diag, "scour-analyze: %s: no line is a candump frame: not a candump log\n", path);
        rc = -EBADMSG;
    }
    drv_input_close(in);
    scd_pipeline_free(pl);
    return rc;
}
