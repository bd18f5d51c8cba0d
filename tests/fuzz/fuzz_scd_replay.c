/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* libFuzzer target: the replay path, a candump log through the replay driver into the
 * monitoring pipeline (drivers/drv_replay -> daemon/lib/scd_pipeline -> scd_report), as
 * `scour-analyze --candump` and `scourd --replay` run it. Built with UBSan (make fuzz), so any
 * undefined behaviour on log input (a float-to-integer overflow of a time far in the future, a
 * shift, an index out of range) stops the run.
 * Input: the bytes of a log. The first byte picks the replay speed (0 = as fast as possible, else
 * paced on a fake clock that jumps to each frame's due time). The pipeline runs at 10 Hz with 4 s
 * segments (40 samples) and 2-segment windows, so a short input reaches the analysis and the
 * decision.
 * Properties checked beyond "no crash, no sanitizer report": the driver ends with -EPIPE, every
 * line is counted once (good frames + bad lines <= lines), windows come in increasing order, and
 * every window serialises to JSON. */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include <jansson.h>

#include "daemon/lib/scd_pipeline.h"
#include "daemon/lib/scd_report.h"
#include "drivers/drv_input.h"

static const char CONF[] = "[analysis]\n"
                           "sample_rate_hz = 10\n"
                           "segment_s = 4\n"
                           "segments_per_window = 2\n"
                           "welch_nperseg = 16\n"
                           "welch_nfft = 64\n"
                           "[decision]\n"
                           "baseline_windows = 1\n"
                           "current_windows = 1\n"
                           "raise_windows = 1\n"
                           "clear_windows = 1\n"
                           "min_window_segments = 2\n";

static uint64_t fake_now;
static uint64_t fake_clock(void)
{
    return fake_now;
}

struct seen {
    uint64_t last_seq;
    unsigned windows;
};

static void on_window(void *ctx, const struct scd_pipeline_window *w)
{
    struct seen *s = ctx;
    if (w->complete && w->seq <= s->last_seq)
        abort();
    if (w->complete)
        s->last_seq = w->seq;
    s->windows++;
    json_t *j = scd_report_window(w, 1);
    if (!j)
        abort();
    char *txt = json_dumps(j, JSON_COMPACT);
    if (!txt)
        abort();
    free(txt);
    json_decref(j);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static struct scd_config cfg;
    static int have_cfg;
    char err[256];
    if (!have_cfg) {
        if (scd_config_parse_string(CONF, "fuzz.conf", &cfg, err, sizeof(err)) < 0) {
            fprintf(stderr, "fuzz_scd_replay: config: %s\n", err);
            abort();
        }
        have_cfg = 1;
    }
    if (size < 1)
        return 0;
    static const double speeds[4] = {0.0, 1.0, 0.5, 1e-3};
    double speed = speeds[data[0] & 3];
    data++, size--;

    int fd = memfd_create("fuzz_scd_replay", MFD_CLOEXEC);
    if (fd < 0)
        abort();
    if (size && write(fd, data, size) != (ssize_t)size)
        abort();
    char path[64];
    snprintf(path, sizeof(path), "/proc/self/fd/%d", fd);

    struct seen seen = {0};
    struct scd_pipeline *p = NULL;
    if (scd_pipeline_new(&cfg, on_window, &seen, &p, err, sizeof(err)) < 0) {
        fprintf(stderr, "fuzz_scd_replay: pipeline: %s\n", err);
        abort();
    }
    struct drv_input_params ip = {
        .kind = DRV_INPUT_REPLAY, .path = path, .speed = speed, .now_ns = fake_clock};
    struct drv_input *in = NULL;
    if (drv_input_open(&ip, &in) < 0)
        abort();
    fake_now = 1000;
    struct drv_rx rx[16];
    uint64_t frames = 0;
    int r;
    for (;;) {
        r = drv_input_read(in, rx, 16);
        if (r == -EAGAIN) {
            uint64_t due = drv_input_next_due_ns(in);
            if (due <= fake_now)
                abort(); /* not due now, yet due already: the driver would spin */
            if (due == UINT64_MAX)
                break; /* never due: a paced replay of a log that spans centuries */
            fake_now = due;
            continue;
        }
        if (r <= 0)
            break;
        for (int i = 0; i < r; i++)
            scd_pipeline_frame(p, &rx[i]);
        frames += (uint64_t)r;
    }
    if (r != -EPIPE && r != -EAGAIN)
        abort();
    scd_pipeline_flush(p);
    struct drv_input_stats st;
    drv_input_get_stats(in, &st);
    if (st.frames != frames || st.frames + st.bad_lines > st.lines)
        abort();
    if (scd_pipeline_counters(p)->frames != frames)
        abort();
    drv_input_close(in);
    scd_pipeline_free(p);
    close(fd);
    return 0;
}
