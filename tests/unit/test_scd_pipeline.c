/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The pipeline end to end on synthetic CAN frames made with the protocol encoder: three
 * channels carry a sinusoid of known frequency with known amplitude ratios (S1/S2 = MSR,
 * S3/S2) plus independent white noise, quantised at the default 1e-5 m/s^2 per LSB.
 * Independent expectations: the frequency and the ratios put into the signal. Tolerances: f
 * within 0.2 % (a pure tone's peak, refined between lines of a 8192-point spectrum at
 * 100 Hz: line spacing 0.0122 Hz, so 0.2 % of 1.4 Hz is a quarter line); MSR within 1 % (noise
 * is 40 dB below the tone on S2 and the estimate averages 9 Welch blocks).
 * Then a step in f and MSR after the baseline must give the Table 8 class of its directions;
 * bad frames must be counted and never stop the pipeline. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <errno.h>
#include <linux/can/error.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/lib/scd_pipeline.h"
#include "daemon/lib/scd_report.h"

#define FS 100.0

struct collect {
    unsigned n;
    struct scd_pipeline_window w[16];
    struct scd_pipeline_seg seg[16][3];
    char cls[16][32];
    unsigned n_events;
    char first_event[400];
};

static void on_window(void *ctx, const struct scd_pipeline_window *w)
{
    struct collect *c = ctx;
    assert_true(c->n < 16);
    c->w[c->n] = *w;
    memcpy(c->seg[c->n], w->seg, sizeof(c->seg[0][0]) * w->n_seg);
    c->w[c->n].seg = c->seg[c->n];
    json_t *j = scd_report_window(w, 1);
    assert_non_null(j);
    snprintf(c->cls[c->n], sizeof(c->cls[0]), "%s", json_string_value(json_object_get(j, "class")));
    json_decref(j);
    for (size_t i = 0; i < w->dec.n_events; i++) {
        json_t *a = scd_report_alert(&w->dec.events[i], w);
        assert_non_null(a);
        if (c->n_events++ == 0)
            snprintf(c->first_event, sizeof(c->first_event), "%s",
                     json_string_value(json_object_get(a, "message")));
        json_decref(a);
    }
    c->n++;
}

static const char *CONF = "[analysis]\n"
                          "segments_per_window = 3\n"
                          "[decision]\n"
                          "baseline_windows = 2\n"
                          "current_windows = 1\n"
                          "raise_windows = 1\n"
                          "clear_windows = 1\n"
                          "min_window_segments = 2\n";

static struct scd_pipeline *mk_conf(struct collect *c, const char *conf)
{
    struct scd_config cfg;
    char err[256];
    int r = scd_config_parse_string(conf, "test.conf", &cfg, err, sizeof(err));
    if (r < 0)
        fail_msg("config: %s", err);
    struct scd_pipeline *p = NULL;
    r = scd_pipeline_new(&cfg, on_window, c, &p, err, sizeof(err));
    if (r < 0)
        fail_msg("pipeline: %s", err);
    return p;
}

static struct scd_pipeline *mk(struct collect *c)
{
    return mk_conf(c, CONF);
}

static uint64_t rng = 88172645463325252ull;
static double gauss(void)
{
    /* xorshift64 + Box-Muller: independent of the code under test */
    double u[2];
    for (int i = 0; i < 2; i++) {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        u[i] = ((double)(rng >> 11) + 0.5) / 9007199254740992.0;
    }
    return sqrt(-2 * log(u[0])) * cos(2 * M_PI * u[1]);
}

/* Send samples [from, to) of a tone of frequency f with amplitudes amp[3] as classic frames,
 * node by node interleaved per frame. skip_node: node index (0..2) whose frames in
 * [skip_from, skip_to) are not sent, or -1. */
static void send(struct scd_pipeline *p, uint64_t from, uint64_t to, double f, const double amp[3],
                 int skip_node, uint64_t skip_from, uint64_t skip_to)
{
    struct drv_proto_ids ids;
    drv_proto_ids_default(&ids);
    const double noise = 2e-4; /* m/s^2 RMS; 1e-2 tone on S2: 40 dB */
    for (uint64_t j = from; j < to; j += 2) {
        for (unsigned ch = 0; ch < 3; ch++) {
            struct drv_proto_samples s = {.node = ids.nodes[ch], .index = (uint32_t)j, .n = 2};
            for (unsigned k = 0; k < 2; k++) {
                double t = (double)(j + k) / FS;
                double v = amp[ch] * sin(2 * M_PI * f * t) + noise * gauss();
                assert_true(drv_proto_quantize(v, 1e-5, &s.raw[k]) >= 0);
            }
            if ((int)ch == skip_node && j >= skip_from && j < skip_to)
                continue;
            struct drv_rx rx = {.ts_ns = 1700000000000000000ull + j * 10000000ull};
            assert_int_equal(drv_proto_encode_samples(&ids, &s, &rx.frame), 0);
            assert_int_equal(scd_pipeline_frame(p, &rx), 0);
        }
    }
}

static void test_tone_and_classes(void **state)
{
    (void)state;
    static struct collect c;
    memset(&c, 0, sizeof(c));
    struct scd_pipeline *p = mk(&c);
    const double amp0[3] = {1e-3, 1e-2, -0.95e-3}; /* MSR 0.1, S3/S2 -0.095 */
    const uint64_t W = 30000;                      /* 3 segments of 10000 samples */
    send(p, 0, 2 * W, 1.40, amp0, -1, 0, 0);       /* baseline windows 1, 2 */
    assert_int_equal(c.n, 2);
    for (unsigned i = 0; i < 2; i++) {
        assert_true(c.w[i].complete);
        assert_string_equal(c.cls[i], "baseline");
        assert_int_equal(c.w[i].dec.f.n, 3);
        assert_true(fabs(c.w[i].dec.f.mean / 1.40 - 1) < 2e-3);
        assert_true(fabs(c.w[i].dec.msr.mean / 0.1 - 1) < 1e-2);
        assert_true(fabs(c.w[i].msr_s3_mean / -0.095 - 1) < 1e-2);
    }
    assert_int_equal(c.w[1].seq, 2);
    assert_int_equal(c.w[1].start_index, W);
    /* UTC from the frame times: window 2 starts 300 s after 1700000000 */
    assert_int_equal(c.w[1].start_ns / 1000000000ull, 1700000300ull);

    /* scour: f -3 %, MSR -10 % */
    const double amp1[3] = {0.9e-3, 1e-2, -0.95e-3};
    send(p, 2 * W, 3 * W, 1.40 * 0.97, amp1, -1, 0, 0);
    assert_int_equal(c.n, 3);
    assert_string_equal(c.cls[2], "scour");
    assert_int_equal(c.w[2].dec.n_events, 1);
    assert_int_equal(c.w[2].dec.events[0].type, SCD_DECISION_EV_RAISED);
    assert_non_null(strstr(c.first_event, "Scour suspected"));
    /* warming: f -3 %, MSR +10 % */
    const double amp2[3] = {1.1e-3, 1e-2, -0.95e-3};
    send(p, 3 * W, 4 * W, 1.40 * 0.97, amp2, -1, 0, 0);
    assert_string_equal(c.cls[3], "warming");
    /* refilling: f +3 %, MSR +10 % */
    send(p, 4 * W, 5 * W, 1.40 * 1.03, amp2, -1, 0, 0);
    assert_string_equal(c.cls[4], "refilling");
    /* cooling: f +3 %, MSR -10 % */
    send(p, 5 * W, 6 * W, 1.40 * 1.03, amp1, -1, 0, 0);
    assert_string_equal(c.cls[5], "cooling");
    p = scd_pipeline_free(p);
}

static void test_gap_and_bad_frames(void **state)
{
    (void)state;
    static struct collect c;
    memset(&c, 0, sizeof(c));
    struct scd_pipeline *p = mk(&c);
    const double amp[3] = {1e-3, 1e-2, -1e-3};
    /* node S2 silent for 2 s inside segment 2 (samples 5000..5199 of it): too long to
     * interpolate; the Welch blocks of 2048 starting at 3072, 4096 and 5120 touch the gap and
     * are left out, 5 of 8 remain (>= half): the segment still gives an estimate */
    send(p, 0, 30000, 1.4, amp, 1, 15000, 15200);
    assert_int_equal(c.n, 1);
    for (unsigned g = 0; g < 3; g++) {
        assert_true(c.seg[0][g].analysed);
        assert_true(c.seg[0][g].r.valid);
        assert_true(c.seg[0][g].r.block_fraction == (g == 1 ? 5.0 / 8.0 : 1.0));
    }
    assert_true(c.seg[0][1].valid_fraction == 0.98);
    assert_int_equal(c.seg[0][1].n_interp, 0);
    assert_int_equal(c.w[0].dec.f.n, 3);
    unsigned nn;
    const struct scd_pipeline_node *nd = scd_pipeline_nodes(p, &nn);
    assert_int_equal(nd[1].seq.cls[DRV_SEQ_GAP], 1);
    assert_int_equal(nd[1].seq.gap_samples, 200);

    /* bad frames: counted, skipped */
    struct drv_rx rx = {0};
    rx.frame.can_id = 0x123; /* foreign */
    rx.frame.len = 8;
    scd_pipeline_frame(p, &rx);
    rx.frame.can_id = 0x181; /* ours, wrong length */
    rx.frame.len = 5;
    scd_pipeline_frame(p, &rx);
    rx.frame.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
    rx.frame.len = 8;
    scd_pipeline_frame(p, &rx);
    const struct scd_pipeline_counters *k = scd_pipeline_counters(p);
    assert_int_equal(k->foreign, 1);
    assert_int_equal(k->malformed, 1);
    assert_int_equal(k->error_frames, 1);
    assert_int_equal(k->err_busoff, 1);
    json_t *h = scd_report_health(p, NULL, "up", 0);
    assert_non_null(h);
    assert_int_equal(
        json_integer_value(json_object_get(json_object_get(h, "can_errors"), "busoff")), 1);
    json_decref(h);

    /* a partial window at the end is reported, not decided */
    send(p, 30000, 45000, 1.4, amp, -1, 0, 0);
    scd_pipeline_flush(p);
    assert_int_equal(c.n, 2);
    assert_false(c.w[1].complete);
    assert_string_equal(c.cls[1], "incomplete");
    scd_pipeline_free(p);
}

static void test_node_silent_window_invalid(void **state)
{
    (void)state;
    static struct collect c;
    memset(&c, 0, sizeof(c));
    struct scd_pipeline *p = mk(&c);
    const double amp[3] = {1e-3, 1e-2, -1e-3};
    send(p, 0, 60000, 1.4, amp, -1, 0, 0);
    assert_int_equal(c.n, 2);
    /* node S1 stops: its window has no valid segment and no verdict */
    send(p, 60000, 90000 + 600, 1.4, amp, 0, 60000, 200000);
    assert_int_equal(c.n, 3);
    assert_string_equal(c.cls[2], "invalid");
    json_t *h = scd_report_health(p, NULL, "up", 0);
    json_t *n0 = json_array_get(json_object_get(h, "nodes"), 0);
    assert_string_equal(json_string_value(json_object_get(n0, "state")), "silent");
    /* the compensation (shipped default auto): training; no status frame here, so every
     * node's temperature is missing, flagged and unused */
    json_t *comp = json_object_get(h, "compensation");
    assert_string_equal(json_string_value(json_object_get(comp, "mode_requested")), "auto");
    assert_string_equal(json_string_value(json_object_get(comp, "status")), "training");
    assert_int_equal(json_integer_value(json_object_get(comp, "training_windows")), 2);
    json_t *cn = json_object_get(comp, "nodes");
    assert_int_equal(json_array_size(cn), 3);
    for (size_t i = 0; i < 3; i++) {
        json_t *fl = json_object_get(json_array_get(cn, i), "flags");
        assert_string_equal(json_string_value(json_array_get(fl, 0)), "missing");
        assert_false(json_is_true(json_object_get(json_array_get(cn, i), "used")));
    }
    assert_true(json_is_null(json_object_get(comp, "f")));
    json_decref(h);
    scd_pipeline_free(p);
}

/* How frames are lost or reordered on the way (the audit of issue 14): each sample frame is
 * lost with probability rate (i.i.d.), or the bus loses every frame of all nodes for burst
 * frames at a time (bursts start at random so that the frame loss rate is rate), or every
 * late_every-th frame arrives late_by frames later than sent. */
struct mangle {
    double rate;
    unsigned burst;
    unsigned late_every, late_by;
    const double *scale; /* [3] m/s^2 per LSB of each node; NULL = 1e-5 */
    uint64_t rng;
    unsigned in_burst;
    uint64_t sent, lost, late;
    struct drv_rx held[4];
    uint64_t held_until[4];
    unsigned n_held;
};

static double uniform(struct mangle *m)
{
    m->rng ^= m->rng << 13;
    m->rng ^= m->rng >> 7;
    m->rng ^= m->rng << 17;
    return ((double)(m->rng >> 11) + 0.5) / 9007199254740992.0;
}

static void deliver(struct scd_pipeline *p, struct mangle *m, const struct drv_rx *rx)
{
    m->sent++;
    for (unsigned i = 0; i < m->n_held; i++)
        if (m->held_until[i] == m->sent) {
            assert_int_equal(scd_pipeline_frame(p, &m->held[i]), 0);
            m->held[i] = m->held[--m->n_held];
            m->held_until[i] = m->held_until[m->n_held];
            i--;
        }
    if (m->burst) {
        /* a burst (3 b frames) starts with probability q per frame: it takes q 3b / (1 + q 3b) */
        if (!m->in_burst && uniform(m) < m->rate / (3 * m->burst * (1 - m->rate)))
            m->in_burst = 3 * m->burst; /* all three nodes' frames */
        if (m->in_burst) {
            m->in_burst--;
            m->lost++;
            return;
        }
    } else if (m->rate > 0 && uniform(m) < m->rate) {
        m->lost++;
        return;
    }
    if (m->late_every && m->sent % m->late_every == 0 && m->n_held < 4) {
        m->held[m->n_held] = *rx;
        m->held_until[m->n_held++] = m->sent + m->late_by;
        m->late++;
        return;
    }
    assert_int_equal(scd_pipeline_frame(p, rx), 0);
}

/* send() through a mangle */
static void send_mangled(struct scd_pipeline *p, uint64_t from, uint64_t to, double f,
                         const double amp[3], struct mangle *m)
{
    struct drv_proto_ids ids;
    drv_proto_ids_default(&ids);
    for (uint64_t j = from; j < to; j += 2)
        for (unsigned ch = 0; ch < 3; ch++) {
            struct drv_proto_samples s = {.node = ids.nodes[ch], .index = (uint32_t)j, .n = 2};
            for (unsigned k = 0; k < 2; k++) {
                double t = (double)(j + k) / FS;
                double v = amp[ch] * sin(2 * M_PI * f * t) + 2e-4 * gauss();
                assert_true(drv_proto_quantize(v, m->scale ? m->scale[ch] : 1e-5, &s.raw[k]) >= 0);
            }
            struct drv_rx rx = {.ts_ns = 1700000000000000000ull + j * 10000000ull};
            assert_int_equal(drv_proto_encode_samples(&ids, &s, &rx.frame), 0);
            deliver(p, m, &rx);
        }
}

/* Loss-rate ladder: with the shipped defaults every window keeps a verdict and the put-in tone
 * (f 1.40 Hz, MSR 0.1) within the tolerances of test_tone_and_classes, from 1 lost frame in
 * 10 000 to 1 in 100, lost one by one or in bus-wide bursts of 10 frames per node, and with every
 * 77th frame 40 frames late. (The defaults before issue 14, min_valid_fraction 1 and no gap
 * interpolation, left most windows invalid from 1e-4 on: a segment of 15 000 frames then loses
 * 1.5 on average.) */
static void test_loss_ladder(void **state)
{
    (void)state;
    static const struct {
        double rate;
        unsigned burst, late_every, late_by;
    } rung[] = {
        {0, 0, 77, 40}, {1e-4, 0, 0, 0}, {1e-3, 0, 0, 0}, {1e-2, 0, 0, 0}, {1e-3, 10, 0, 0},
    };
    const double amp[3] = {1e-3, 1e-2, -0.95e-3};
    for (size_t i = 0; i < sizeof(rung) / sizeof(rung[0]); i++) {
        static struct collect c;
        memset(&c, 0, sizeof(c));
        struct scd_pipeline *p = mk(&c); /* the shipped gap and late-frame settings */
        struct mangle m = {.rate = rung[i].rate,
                           .burst = rung[i].burst,
                           .late_every = rung[i].late_every,
                           .late_by = rung[i].late_by,
                           .rng = 0x9E3779B97F4A7C15ull + i};
        send_mangled(p, 0, 3 * 30000, 1.40, amp, &m);
        for (unsigned k = 0; k < m.n_held; k++) /* the frames still on their way */
            assert_int_equal(scd_pipeline_frame(p, &m.held[k]), 0);
        scd_pipeline_flush(p); /* the end of input closes the last segment */
        print_message("rate %g burst %u late %u/%u: %llu of %llu frames lost, %llu late\n",
                      rung[i].rate, rung[i].burst, rung[i].late_every, rung[i].late_by,
                      (unsigned long long)m.lost, (unsigned long long)m.sent,
                      (unsigned long long)m.late);
        assert_int_equal(c.n, 3);
        for (unsigned w = 0; w < 3; w++) {
            assert_string_equal(c.cls[w], w < 2 ? "baseline" : "normal");
            assert_int_equal(c.w[w].dec.f.n, 3); /* every segment gave an estimate */
            assert_true(fabs(c.w[w].dec.f.mean / 1.40 - 1) < 2e-3);
            assert_true(fabs(c.w[w].dec.msr.mean / 0.1 - 1) < 1e-2);
        }
        unsigned nn;
        const struct scd_pipeline_node *nd = scd_pipeline_nodes(p, &nn);
        uint64_t late = 0;
        for (unsigned k = 0; k < nn; k++)
            late += nd[k].seq.cls[DRV_SEQ_LATE];
        if (rung[i].late_every) {
            /* every late frame was placed: no sample is missing */
            assert_int_equal(late, m.late);
            for (unsigned w = 0; w < 3; w++)
                for (unsigned g = 0; g < 3; g++)
                    assert_true(c.seg[w][g].valid_fraction == 1.0 && c.seg[w][g].n_interp == 0);
        }
        scd_pipeline_free(p);
    }
}

/* Clipping: a segment in which a node's samples reach its full scale, +-(2^23 - 1) LSB times its
 * scale, is flagged "clipped" in the window JSON and its estimate is not used. Per node: S1 at
 * 2e-5 m/s^2 per LSB (full scale 167.8 m/s^2) carries 120 m/s^2 unclipped, while S2 at 1e-5
 * (83.9 m/s^2) clips at 100 m/s^2. */
static void test_clipping_flagged(void **state)
{
    (void)state;
    static struct collect c;
    memset(&c, 0, sizeof(c));
    char conf[1024];
    snprintf(conf, sizeof(conf), "%s[sensors]\ns1_scale = 2e-05\n", CONF);
    struct scd_config cfg;
    char err[256];
    if (scd_config_parse_string(conf, "test.conf", &cfg, err, sizeof(err)) < 0)
        fail_msg("config: %s", err);
    struct scd_pipeline *p = NULL;
    if (scd_pipeline_new(&cfg, on_window, &c, &p, err, sizeof(err)) < 0)
        fail_msg("pipeline: %s", err);
    const double scale[3] = {2e-5, 1e-5, 1e-5};
    const double big_s1[3] = {120, 10, -9.5}, big_s2[3] = {12, 100, -9.5};
    struct mangle m = {.scale = scale, .rng = 1};
    send_mangled(p, 0, 30000, 1.40, big_s1, &m);
    send_mangled(p, 30000, 60000, 1.40, big_s2, &m);
    assert_int_equal(c.n, 2);
    assert_string_equal(c.cls[0], "baseline");
    assert_string_equal(c.cls[1], "invalid");
    for (unsigned w = 0; w < 2; w++) {
        json_t *j = scd_report_window(&c.w[w], 1);
        json_t *segs = json_object_get(j, "segments");
        assert_int_equal(json_array_size(segs), 3);
        for (unsigned g = 0; g < 3; g++) {
            json_t *sg = json_array_get(segs, g);
            double cf = json_real_value(json_object_get(sg, "clip_fraction"));
            assert_string_equal(json_string_value(json_object_get(sg, "reason")),
                                w == 0 ? "ok" : "clipped");
            assert_int_equal(json_is_true(json_object_get(sg, "valid")), w == 0);
            /* S2 above 83.9 of 100 m/s^2: |sin| > 0.839 for 36.6 % of a cycle, 1/3 of samples */
            if (w == 0)
                assert_true(cf == 0.0);
            else
                assert_true(fabs(cf - 0.366 / 3) < 0.01);
        }
        json_decref(j);
    }
    scd_pipeline_free(p);
}

/* The same quantised samples as classic frames into one pipeline and as m/s^2 rows
 * (scd_pipeline_samples, fed in pieces of 777 rows that do not line up with anything) into
 * another: every segment's f and MSR must be the same to the bit (the rows hold what the frame
 * decoder makes of the frames: raw * 1e-5), and the classes the same. A NaN in a row is a
 * missing sample: a gap, bridged like one on the bus. */
static void test_samples_entry_equals_frames(void **state)
{
    (void)state;
    static struct collect a, b;
    memset(&a, 0, sizeof(a));
    memset(&b, 0, sizeof(b));
    struct scd_pipeline *pa = mk(&a), *pb = mk(&b);
    const uint64_t N = 90000; /* 3 windows of 3 segments */
    double *x = malloc(N * 3 * sizeof(double));
    assert_non_null(x);
    struct drv_proto_ids ids;
    drv_proto_ids_default(&ids);
    const double amp[3] = {1e-3, 1e-2, -1e-3};
    for (uint64_t j = 0; j < N; j += 2) {
        for (unsigned ch = 0; ch < 3; ch++) {
            struct drv_proto_samples s = {.node = ids.nodes[ch], .index = (uint32_t)j, .n = 2};
            for (unsigned k = 0; k < 2; k++) {
                double t = (double)(j + k) / FS;
                double v = amp[ch] * sin(2 * M_PI * 1.4 * t) + 2e-4 * gauss();
                assert_true(drv_proto_quantize(v, 1e-5, &s.raw[k]) >= 0);
                x[(j + k) * 3 + ch] = (double)s.raw[k] * 1e-5;
            }
            struct drv_rx rx = {.ts_ns = 0};
            assert_int_equal(drv_proto_encode_samples(&ids, &s, &rx.frame), 0);
            assert_int_equal(scd_pipeline_frame(pa, &rx), 0);
        }
    }
    x[(2 * 30000 + 12345) * 3 + 1] = NAN; /* window 3, segment 1, S2 */
    for (uint64_t j = 0; j < N; j += 777)
        assert_int_equal(scd_pipeline_samples(pb, j, x + 3 * j, N - j < 777 ? N - j : 777), 0);
    assert_int_equal(scd_pipeline_samples(NULL, 0, x, 1), -EINVAL);
    free(x);
    assert_int_equal(a.n, 3);
    assert_int_equal(b.n, 3);
    for (unsigned w = 0; w < 2; w++) {
        assert_string_equal(a.cls[w], b.cls[w]);
        for (unsigned g = 0; g < 3; g++) {
            assert_true(a.seg[w][g].analysed && b.seg[w][g].analysed);
            assert_memory_equal(&a.seg[w][g].r.f_hz, &b.seg[w][g].r.f_hz, sizeof(double));
            assert_memory_equal(&a.seg[w][g].r.msr, &b.seg[w][g].r.msr, sizeof(double));
        }
    }
    /* the missing sample is a one-sample gap: bridged by the default interpolation
     * (max_gap_interp_samples = 4), so its segment is still analysed, with one sample
     * interpolated */
    assert_true(b.seg[2][0].analysed && b.seg[2][1].analysed && b.seg[2][2].analysed);
    assert_int_equal(b.seg[2][1].n_interp, 1);
    assert_int_equal(a.seg[2][1].n_interp, 0);
    unsigned nn;
    assert_int_equal(scd_pipeline_nodes(pb, &nn)[1].invalid_samples, 1);
    assert_int_equal(scd_pipeline_counters(pb)->frames, 0);
    assert_int_equal(scd_pipeline_progress(pb), N);
    scd_pipeline_free(pa);
    scd_pipeline_free(pb);
}

/* The Welch lengths at another rate: the expectations are worked by hand from the rule
 * (durations kept, nearest power of two): 2048 * 0.1 = 204.8 -> 256, 8192 * 0.1 = 819.2 ->
 * 1024; at 12 Hz 245.8 -> 256 and 983 -> 1024; at 50 Hz exactly 1024 and 4096; at 1 Hz 20.5
 * -> 16 and 81.9 -> 64; 100 Hz -> unchanged; 3000 at 100 Hz -> 200 Hz: 6000 -> 4096. */
static void test_welch_at_rate(void **state)
{
    (void)state;
    struct scd_config cfg;
    scd_config_defaults(&cfg);
    static const struct {
        double fs;
        unsigned np, nf;
    } t[] = {{10, 256, 1024},
             {12, 256, 1024},
             {50, 1024, 4096},
             {100, 2048, 8192},
             {1, 16, 64},
             {400, 8192, 32768},
             {100000, 1u << 20, 1u << 20}};
    for (size_t i = 0; i < sizeof(t) / sizeof(t[0]); i++) {
        unsigned np = 0, nf = 0;
        scd_pipeline_welch_at_rate(&cfg, t[i].fs, &np, &nf);
        assert_int_equal(np, t[i].np);
        assert_int_equal(nf, t[i].nf);
    }
    cfg.analysis.welch_nperseg = 3000;
    unsigned np = 0, nf = 0;
    scd_pipeline_welch_at_rate(&cfg, 200, &np, &nf);
    assert_int_equal(np, 4096);
    assert_int_equal(nf, 16384);
}

/* f2 / f3 of a segment (scd_pipeline_band_peak on the [compensation] bands) right after the
 * execute, which computes its search band's cross-spectra only: the peaks of three tones at
 * 1.43, 5.6 and 7.7 Hz in noise, the same as after a decomposition of the whole spectrum, and
 * not a peak of the previous segment's spectrum (a second segment with the tones moved); and
 * with the f2 / f3 lines computed in the execute's own Welch pass (dsp_segment_set_lines, as
 * the pipeline does) the segment result and f2 / f3 are the same to the bit. */
static void test_band_peak_after_execute(void **state)
{
    (void)state;
    struct scd_config cfg;
    scd_config_defaults(&cfg);
    struct dsp_segment_params dp;
    scd_pipeline_dsp_params(&cfg, &dp);
    struct dsp_segment *dsp = NULL;
    assert_int_equal(dsp_segment_new(&dp, &dsp), 0);
    size_t lo[2], hi[2];
    assert_true(scd_pipeline_f23_lines(&cfg, dsp, lo, hi));
    struct dsp_segment *one = NULL; /* the pipeline's: the f2 / f3 lines in the execute's pass */
    assert_int_equal(dsp_segment_new(&dp, &one), 0);
    assert_int_equal(dsp_segment_set_lines(one, 2, lo, hi), 0);
    size_t n = dp.n;
    double *x = malloc(sizeof(double) * 3 * n);
    assert_non_null(x);
    const double shift[2] = {0.0, 0.15}; /* Hz: the second segment's modes moved */
    uint64_t r = 12345;
    for (int seg = 0; seg < 2; seg++) {
        const double f[3] = {1.43, 5.6 + shift[seg], 7.7 + shift[seg]};
        for (size_t i = 0; i < n; i++) {
            double t = (double)i / dp.fs;
            for (int c = 0; c < 3; c++) {
                r = r * 6364136223846793005ull + 1442695040888963407ull;
                double u = (double)(r >> 11) / 9007199254740992.0 - 0.5;
                x[3 * i + c] = (c == 1 ? 1.0 : 0.1) * sin(2 * M_PI * f[0] * t) +
                               0.5 * sin(2 * M_PI * f[1] * t + c) +
                               0.5 * sin(2 * M_PI * f[2] * t + 2 * c) + 0.05 * u;
            }
        }
        struct dsp_segment_result res;
        assert_int_equal(dsp_segment_execute(dsp, x, NULL, &res), 0);
        double f2 = 0, f3 = 0, g2 = 0, g3 = 0;
        assert_int_equal(scd_pipeline_band_peak(dsp, lo[0], hi[0], &f2), 0);
        assert_int_equal(scd_pipeline_band_peak(dsp, lo[1], hi[1], &f3), 0);
        /* tolerance: a tenth of a spectral line (0.0122 Hz) */
        assert_true(fabs(f2 - f[1]) < 0.0013);
        assert_true(fabs(f3 - f[2]) < 0.0013);
        int err = 0;
        assert_non_null(dsp_segment_decompose(dsp, 1, dsp_segment_nf(dsp), &err));
        assert_int_equal(scd_pipeline_band_peak(dsp, lo[0], hi[0], &g2), 0);
        assert_int_equal(scd_pipeline_band_peak(dsp, lo[1], hi[1], &g3), 0);
        assert_true(f2 == g2 && f3 == g3);
        struct dsp_segment_result r1;
        double h2 = 0, h3 = 0;
        assert_int_equal(dsp_segment_execute(one, x, NULL, &r1), 0);
        assert_memory_equal(&r1, &res, sizeof(res));
        assert_int_equal(scd_pipeline_band_peak(one, lo[0], hi[0], &h2), 0);
        assert_int_equal(scd_pipeline_band_peak(one, lo[1], hi[1], &h3), 0);
        assert_true(f2 == h2 && f3 == h3); /* the same numbers, to the bit */
    }
    free(x);
    dsp_segment_free(one);
    dsp_segment_free(dsp);
}

/* [analysis] msr_nodes = s1s3: the decision's MSR of each segment is sign(S1/S2) sqrt(|S1/S2|
 * |S3/S2|), recomputed here from the same segments' msr and msr_s3 (to 1e-12), and near the
 * tone's sqrt(0.1 x 0.09) = 0.09487 (1 %, the noise's share at 40 dB as above). */
static void test_msr_pair(void **state)
{
    (void)state;
    static struct collect c;
    memset(&c, 0, sizeof(c));
    char conf[512];
    snprintf(conf, sizeof(conf), "%s", CONF);
    char *a = strstr(conf, "[decision]");
    assert_non_null(a);
    memmove(a + strlen("msr_nodes = s1s3\n"), a, strlen(a) + 1);
    memcpy(a, "msr_nodes = s1s3\n", strlen("msr_nodes = s1s3\n"));
    struct scd_pipeline *p = mk_conf(&c, conf);
    const double amp[3] = {1e-3, 1e-2, -0.9e-3};
    send(p, 0, 30000, 1.40, amp, -1, 0, 0);
    assert_int_equal(c.n, 1);
    assert_int_equal(c.w[0].dec.msr.n, 3);
    double sum = 0;
    for (unsigned i = 0; i < 3; i++) {
        const struct dsp_segment_result *r = &c.seg[0][i].r;
        sum += copysign(sqrt(fabs(r->msr) * fabs(r->msr_s3)), r->msr);
    }
    assert_true(fabs(c.w[0].dec.msr.mean - sum / 3) < 1e-12);
    assert_true(fabs(c.w[0].dec.msr.mean / sqrt(0.1 * 0.09) - 1) < 1e-2);
    assert_true(fabs(scd_pipeline_msr_pair(-0.1, 0.4) + 0.2) < 1e-15);
    p = scd_pipeline_free(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tone_and_classes),
        cmocka_unit_test(test_msr_pair),
        cmocka_unit_test(test_gap_and_bad_frames),
        cmocka_unit_test(test_node_silent_window_invalid),
        cmocka_unit_test(test_loss_ladder),
        cmocka_unit_test(test_clipping_flagged),
        cmocka_unit_test(test_samples_entry_equals_frames),
        cmocka_unit_test(test_welch_at_rate),
        cmocka_unit_test(test_band_peak_after_execute),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
