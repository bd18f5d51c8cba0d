/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scourd's event loop (sd-event): one thread, no blocking calls except the analysis of one
 * closed segment at a time.
 *
 * Sources: the input (an io source on the CAN socket or a pipe; a defer source for a regular
 * file; a timer for a paced replay's next frame), the MQTT socket and its tick timer, SIGTERM /
 * SIGINT (clean stop), SIGHUP (reload), the health timer, the loop tick (the watchdog and the
 * silent-bus state, see on_tick), the CAN re-open timer after the interface went down or away,
 * and the drain timer at the end of a replay.
 *
 * Each finished window is, in this order: stored in the on-disk outbox for publication (window,
 * then its alert events, then the retained document of the active alerts when it changed, also
 * saved as alerts.json), appended to the history (fsync), its decision state saved atomically,
 * and logged; STATUS= says what the latest window was.
 *
 * A disk that refuses the writes (full, unwritable) loses nothing within [state]
 * pending_max_bytes: the outbox and the history keep what they could not write in memory and
 * write it later (every DISK_RETRY_USEC, and before each new result), and the decision state is
 * saved only once everything before it is on disk: a crash then re-decides those windows (from
 * a replay) rather than skipping them. The state of the disk is one journal warning when it
 * starts failing, one notice when it is back, and health.disk (disk_check). */
#include "daemon/scourd/scourd.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <netdb.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/stat.h>
#include <sysexits.h>
#include <systemd/sd-daemon.h>
#include <systemd/sd-event.h>
#include <time.h>
#include <unistd.h>

#include "daemon/lib/scd_alerts.h"
#include "daemon/lib/scd_cmd.h"
#include "daemon/lib/scd_mqtt.h"
#include "daemon/lib/scd_mqtt_util.h"
#include "daemon/lib/scd_outbox.h"
#include "daemon/lib/scd_pipeline.h"
#include "daemon/lib/scd_report.h"
#include "daemon/lib/scd_state.h"
#include "drivers/drv_input.h"

#define RX_BATCH_MAX     1024
#define BATCHES_PER_TURN 16 /* input batches per dispatch before other sources get a turn */

#define TICK_USEC       1000000u /* loop tick period, us (shorter with a short watchdog) */
#define DISK_RETRY_USEC 5000000u /* results waiting for the disk are written again this often */

/* msg_ids of a window's messages (scd_outbox_slot_id): the window, its events, the document */
#define SLOT_WINDOW 0u
#define SLOT_EVENT  1u /* + the event's index */
#define SLOT_ALERTS (SLOT_EVENT + SCD_DECISION_MAX_EVENTS)
#define SLOT_START  (SCD_OUTBOX_SLOT / 2) /* start records, in the slot of the last window */

struct loop {
    const struct scourd_opts *o;
    struct scd_config *cfg;
    struct scd_config file_cfg; /* the file as last (re)loaded, before the overrides */
    sd_event *e;
    struct drv_input *in;
    struct scd_pipeline *pl;
    struct scd_state *st;
    struct scd_outbox *ob;
    struct scd_mqtt *mq;

    sd_event_source *in_io, *in_defer, *in_time, *reopen_timer;
    sd_event_source *mq_io, *mq_timer;
    uint64_t mq_gen;
    int mq_fd;
    sd_event_source *health_timer, *tick_timer, *drain_timer;
    struct scourd_statedir sd;

    struct drv_rx rx[RX_BATCH_MAX];
    const char *can_state;
    bool input_eof, ready_sent, stopping;
    uint64_t eof_usec;
    uint64_t wd_usec, tick_usec;
    uint64_t max_dispatch_usec, tick_max_dispatch_usec; /* overall; since the previous tick */
    /* the bus: samples seen, when the last new one arrived (monotonic; the start if none yet;
     * wall clock, 0 if none), and whether it counts as silent (stall_timeout_s without one) */
    uint64_t samples, last_sample_usec;
    time_t last_sample_wall;
    bool bus_silent;
    char status[160]; /* the latest STATUS= text, sent again when the bus is back */
    uint64_t windows, alerts;
    int exit_code;
    json_t *alerts_doc;     /* the last document published on <base>/alerts (scd_alerts.h) */
    uint64_t mq_connects;   /* CONNACKs seen by health_on_connect */
    char *state_json;       /* decision state not saved yet: the outbox or the history wait */
    const char *disk_state; /* "ok", "full", "unwritable", "error" (disk_check) */
    int disk_error;
    uint64_t disk_retry_usec;
    struct scd_cmd_limit cmd_limit;
    uint64_t cmd_limited;        /* commands over the rate limit since the last line about them */
    uint64_t cmd_limited_log_ms; /* monotonic ms of that line (0: none yet) */
};

static uint64_t now_mono(struct loop *l)
{
    uint64_t u = 0;
    sd_event_now(l->e, CLOCK_MONOTONIC, &u);
    return u;
}

static uint64_t mono_usec(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

/* STATUS= says what the daemon is doing; the text is kept so that it can be sent again once a
 * silent bus is back (check_bus replaces it meanwhile). */
static void set_status(struct loop *l, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void set_status(struct loop *l, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(l->status, sizeof(l->status), fmt,
              ap); // NOLINT(clang-analyzer-valist.Uninitialized): false positive
    va_end(ap);
    if (!l->bus_silent)
        sd_notifyf(0, "STATUS=%s", l->status);
}

/* ---- MQTT: keep the io source in step with libmosquitto's socket ------------------------- */

static int on_mq_io(sd_event_source *s, int fd, uint32_t revents, void *ud);
static int on_mq_timer(sd_event_source *s, uint64_t usec, void *ud);
static void publish_health(struct loop *l);

static void mq_sync(struct loop *l)
{
    int fd;
    short ev;
    uint64_t gen;
    scd_mqtt_io(l->mq, &fd, &ev, &gen);
    if (l->mq_io && (fd != l->mq_fd || gen != l->mq_gen)) {
        l->mq_io = sd_event_source_disable_unref(l->mq_io);
    }
    l->mq_fd = fd;
    l->mq_gen = gen;
    if (fd < 0)
        return;
    uint32_t events = EPOLLIN | ((ev & EPOLLOUT) ? EPOLLOUT : 0);
    if (!l->mq_io) {
        if (sd_event_add_io(l->e, &l->mq_io, fd, events, on_mq_io, l) < 0)
            scourd_log(LOG_ERR, "mqtt: cannot watch the broker socket");
    } else {
        sd_event_source_set_io_events(l->mq_io, events);
    }
}

static void mq_arm(struct loop *l, int ms)
{
    sd_event_source_set_time(l->mq_timer, now_mono(l) + (uint64_t)ms * 1000u);
    sd_event_source_set_enabled(l->mq_timer, SD_EVENT_ONESHOT);
}

static void mq_log_state(struct loop *l)
{
    static enum scd_mqtt_conn_state last = SCD_MQTT_DISCONNECTED;
    static uint64_t last_fail;
    struct scd_mqtt_stats ms;
    scd_mqtt_get_stats(l->mq, &ms);
    if (ms.state == SCD_MQTT_CONNECTED && last != SCD_MQTT_CONNECTED)
        scourd_log(LOG_NOTICE, "mqtt: connected to %s:%u, %llu message(s) queued in the outbox",
                   l->cfg->mqtt.host, l->cfg->mqtt.port, (unsigned long long)ms.queued);
    if (ms.state != SCD_MQTT_CONNECTED && last == SCD_MQTT_CONNECTED)
        scourd_log(LOG_WARNING, "mqtt: connection to the broker lost; results are kept in the "
                                "outbox until it is back");
    if (ms.connect_failures != last_fail && ms.state != SCD_MQTT_CONNECTED) {
        /* MQTT 3.1.1 CONNACK codes 1..5 */
        static const char *const connack[] = {"",
                                              "protocol version refused",
                                              "client id refused",
                                              "broker unavailable",
                                              "bad user name or password",
                                              "not authorised"};
        char why[160];
        if (ms.last_connack > 0 && ms.last_connack <= 5)
            snprintf(why, sizeof(why), "the broker refused the login: %s (CONNACK %d)",
                     connack[ms.last_connack], ms.last_connack);
        else if (ms.last_lookup_error && ms.last_error == -ETIMEDOUT)
            snprintf(why, sizeof(why), "host name lookup: no answer from the resolver in time");
        else if (ms.last_lookup_error)
            snprintf(why, sizeof(why), "host name lookup failed: %s",
                     gai_strerror(ms.last_lookup_error));
        else if (l->cfg->mqtt.tls && ms.last_error == -EPROTO)
            snprintf(why, sizeof(why),
                     "TLS handshake failed: check tls_ca_file and the "
                     "broker's certificate");
        else
            snprintf(why, sizeof(why), "%s",
                     ms.last_error ? strerror(-ms.last_error) : "no answer");
        scourd_log(LOG_WARNING, "mqtt: cannot connect to %s:%u (%s), retrying in %u s",
                   l->cfg->mqtt.host, l->cfg->mqtt.port, why, ms.backoff_s);
    }
    last = ms.state;
    last_fail = ms.connect_failures;
}

/* A health message made while disconnected (the one at the end of a fast replay, say) says
 * "connected": false and waits for the connection: after each CONNACK a fresh one follows, so
 * the retained health tells the truth. */
static void health_on_connect(struct loop *l)
{
    struct scd_mqtt_stats ms;
    scd_mqtt_get_stats(l->mq, &ms);
    if (ms.connects == l->mq_connects)
        return;
    l->mq_connects = ms.connects;
    publish_health(l);
}

static int on_mq_io(sd_event_source *s, int fd, uint32_t revents, void *ud)
{
    (void)s;
    (void)fd;
    struct loop *l = ud;
    scd_mqtt_handle_io(l->mq, (short)revents);
    mq_log_state(l);
    mq_sync(l);
    health_on_connect(l);
    return 0;
}

static int on_mq_timer(sd_event_source *s, uint64_t usec, void *ud)
{
    (void)s;
    (void)usec;
    struct loop *l = ud;
    int ms = scd_mqtt_tick(l->mq);
    mq_log_state(l);
    mq_sync(l);
    health_on_connect(l);
    mq_arm(l, ms);
    return 0;
}

/* ---- results ------------------------------------------------------------------------------- */

static char *dump(json_t *j)
{
    if (!j)
        return NULL;
    char *s = json_dumps(j, JSON_COMPACT | JSON_REAL_PRECISION(10));
    json_decref(j);
    return s;
}

/* ---- the disk: results waiting in memory, the state of the disk ---------------------------- */

struct disk_stats {
    int error;                /* the outbox's, else the state directory's; 0 = all written */
    uint64_t waiting;         /* outbox records + history lines + documents in memory */
    uint64_t waiting_bytes;   /* their bytes */
    uint64_t dropped;         /* outbox records dropped from memory over pending_max_bytes */
    uint64_t history_dropped; /* history lines dropped from memory so */
    uint64_t outbox_waiting, history_waiting;
};

static void disk_get(struct loop *l, struct disk_stats *d)
{
    struct scd_outbox_stats os;
    struct scd_state_stats ss;
    scd_outbox_get_stats(l->ob, &os);
    scd_state_get_stats(l->st, &ss);
    d->error = os.error ? os.error : ss.error;
    d->outbox_waiting = os.unstored;
    d->history_waiting = ss.history_waiting;
    d->waiting = os.unstored + ss.history_waiting + ss.docs_waiting;
    d->waiting_bytes = os.unstored_bytes + ss.history_waiting_bytes + ss.docs_waiting_bytes;
    d->dropped = os.dropped_unstored;
    d->history_dropped = ss.history_dropped;
}

static const char *disk_state_name(int err)
{
    switch (err) {
    case 0:
        return "ok";
    case -ENOSPC:
    case -EDQUOT:
    case -EFBIG:
        return "full";
    case -EACCES:
    case -EPERM:
    case -EROFS:
        return "unwritable";
    default:
        return "error";
    }
}

/* The decision state goes to disk only after the results of its windows: saved (or kept by
 * scd_state for a retry) when the outbox and the history hold nothing in memory, else kept
 * here, the latest only, until they do. */
static void save_state(struct loop *l, char *state)
{
    struct disk_stats d;
    if (state) {
        free(l->state_json);
        l->state_json = state;
    }
    disk_get(l, &d);
    if (!l->state_json || d.outbox_waiting || d.history_waiting)
        return;
    int r = scd_state_save_json(l->st, SCD_STATE_BASELINE, l->state_json, time(NULL));
    if (r < 0) /* not the disk's refusal (that is kept and retried: disk_check says it) */
        scourd_log(LOG_ERR, "state: saving the baseline failed: %s", strerror(-r));
    free(l->state_json);
    l->state_json = NULL;
}

static void publish_health(struct loop *l);

/* One warning when the disk starts refusing writes (or fails otherwise), one notice when all is
 * written again; health says it in between. */
static void disk_check(struct loop *l)
{
    struct disk_stats d;
    disk_get(l, &d);
    const char *state = disk_state_name(d.error);
    if (!l->disk_state)
        l->disk_state = "ok";
    if (strcmp(state, l->disk_state) == 0)
        return;
    if (d.error)
        scourd_log(LOG_WARNING,
                   "disk: cannot write to the state directory %s: %s; %llu result(s) wait in "
                   "memory (up to %llu bytes each for the outbox and the history), retried "
                   "every %u s",
                   l->cfg->state.directory, strerror(-d.error), (unsigned long long)d.waiting,
                   (unsigned long long)l->cfg->state.pending_max_bytes, DISK_RETRY_USEC / 1000000u);
    else
        scourd_log(LOG_NOTICE,
                   "disk: the state directory %s is written again; everything that waited is "
                   "stored (since the start, %llu message(s) and %llu history line(s) dropped "
                   "over the memory bound)",
                   l->cfg->state.directory, (unsigned long long)d.dropped,
                   (unsigned long long)d.history_dropped);
    l->disk_state = state;
    l->disk_error = d.error;
    publish_health(l);
}

/* Writes what waits in memory: outbox first, then history and documents, then the decision
 * state (save_state). */
static void disk_retry(struct loop *l)
{
    (void)scd_outbox_retry(l->ob);
    (void)scd_state_retry(l->st);
    save_state(l, NULL);
    disk_check(l);
    mq_sync(l);
}

/* ---- msg_ids ------------------------------------------------------------------------------- */

/* Stores the j-th message of window seq with its slot id (scd_outbox.h, "Slot ids"), so that a
 * window decided again after a crash keeps its msg_ids and what was stored is not stored again.
 * id 0 (from start_id: none free) is not published. Returns as scd_mqtt_publish_id: -EALREADY
 * when it was stored already. */
static int publish_as(struct loop *l, enum scd_mqtt_kind kind, const char *js, uint64_t id)
{
    if (!id)
        return -EALREADY;
    return scd_mqtt_publish_id(l->mq, kind, js, id);
}

static uint64_t window_id(struct loop *l, uint64_t seq, unsigned j)
{
    uint64_t id = scd_outbox_slot_id(l->ob, seq, j);
    uint64_t next = scd_outbox_next_id(l->ob);
    return id ? id : next; /* beyond the slot ids: the next id */
}

/* A start record's id (the alerts document, the removal of an old retained alert): the first
 * free id of the upper half of the last decided window's slot, so that the next window's ids are
 * above it. 0 when there is none: the outbox holds newer records (from windows stored before a
 * crash whose decision state was not saved, which will be decided again), or 32 starts have
 * published the same document since that window. */
static uint64_t start_id(struct loop *l)
{
    uint64_t seq = scd_decision_last_seq(scd_pipeline_decision(l->pl));
    uint64_t lo = scd_outbox_slot_id(l->ob, seq, SLOT_START);
    uint64_t hi = scd_outbox_slot_id(l->ob, seq, SCD_OUTBOX_SLOT - 1);
    uint64_t next = scd_outbox_next_id(l->ob);
    if (!lo || !hi)
        return next;
    if (next > hi)
        return 0;
    return next > lo ? next : lo;
}

/* An alert event on <base>/alert: the event stream, not retained (the alert state is the
 * retained <base>/alerts document, publish_alerts). */
static void publish_alert_event(struct loop *l, const struct scd_decision_event *ev,
                                const struct scd_pipeline_window *w, unsigned i)
{
    char *js = dump(scd_report_alert(ev, w));
    if (!js)
        return;
    int r = publish_as(l, SCD_MQTT_ALERT, js, window_id(l, w->seq, SLOT_EVENT + i));
    if (r < 0 && r != -EALREADY)
        scourd_log(LOG_ERR, "mqtt: alert %llu not stored: %s", (unsigned long long)ev->alert_id,
                   strerror(-r));
    free(js);
}

/* The retained document of every active alert (scd_alerts.h) after window w, or at start (w =
 * NULL: always published, so that the broker's retained copy matches the restored state).
 * Published through the outbox after the window's events when it differs from the last one,
 * and saved as alerts.json: the next start carries the alerts' evidence over from it (which
 * alerts are active comes from the decision state alone). */
static void publish_alerts(struct loop *l, const struct scd_pipeline_window *w)
{
    struct scd_alerts_slot slots[SCD_ALERTS_N];
    if (scd_alerts_slots_get(scd_pipeline_decision(l->pl), slots) < 0)
        return;
    json_t *doc = scd_alerts_document(l->alerts_doc, slots, w);
    if (doc && w && l->alerts_doc && json_equal(doc, l->alerts_doc)) {
        json_decref(doc);
        return;
    }
    char *js = dump(doc); /* the text saved and published; kept re-read, as a restart reads it */
    json_t *kept = js ? json_loads(js, 0, NULL) : NULL;
    if (!kept) {
        scourd_log(LOG_ERR, "mqtt: alerts document not built: out of memory");
        free(js);
        return;
    }
    int r = publish_as(l, SCD_MQTT_ALERTS, js, w ? window_id(l, w->seq, SLOT_ALERTS) : start_id(l));
    if (r < 0 && r != -EALREADY)
        scourd_log(LOG_ERR, "mqtt: alerts document not stored: %s", strerror(-r));
    r = scd_state_save_json(l->st, SCD_ALERTS_STATE, js, time(NULL));
    if (r < 0)
        scourd_log(LOG_ERR, "state: saving %s failed: %s", SCD_ALERTS_STATE, strerror(-r));
    free(js);
    json_decref(l->alerts_doc);
    l->alerts_doc = kept;
}

/* At start, after the decision state is loaded: the last alerts document (for the evidence),
 * then the document of the restored state. Without alerts.json this version runs for the first
 * time on this state directory: if an older version used it (its baseline or history is there),
 * that one retained alert events on <base>/alert, and such a leftover would still read as "the
 * active alert", so it is removed (once). A new state directory (a new installation, a replay)
 * has no such past: no empty message, which JSON consumers of <base>/alert would reject. */
static bool used_before(struct loop *l)
{
    int dfd = scd_state_dirfd(l->st);
    struct stat st; /* the history is opened (created) at start: a line in it counts */
    return dfd >= 0 && (faccessat(dfd, SCD_STATE_BASELINE, F_OK, 0) == 0 ||
                        (fstatat(dfd, SCD_STATE_HISTORY, &st, 0) == 0 && st.st_size > 0) ||
                        faccessat(dfd, SCD_STATE_HISTORY_PREV, F_OK, 0) == 0);
}

static void alerts_start(struct loop *l)
{
    char *js = NULL;
    int r = scd_state_load_json(l->st, SCD_ALERTS_STATE, time(NULL), &js);
    if (r == 0) {
        l->alerts_doc = json_loads(js, 0, NULL);
        free(js);
    } else if (r == -ENOENT) {
        r = used_before(l) ? publish_as(l, SCD_MQTT_ALERT_CLEAR, NULL, start_id(l)) : 0;
        if (r < 0 && r != -EALREADY)
            scourd_log(LOG_ERR, "mqtt: clearing the retained alert failed: %s", strerror(-r));
    } else {
        scourd_log(LOG_WARNING,
                   "state: %s/%s unreadable (%s); active alerts are listed without their "
                   "latest evidence until their next window",
                   l->cfg->state.directory, SCD_ALERTS_STATE, strerror(-r));
    }
    publish_alerts(l, NULL);
}

/* The window's log line: info, with its numbers as journal fields (F_REL, MSR_REL: relative
 * changes against the baseline, fractions, as "rel" in the window message). */
static void log_window(const struct scd_pipeline_window *w)
{
    const struct scd_decision_result *d = &w->dec;
    struct scourd_fields f = {0};
    scourd_fields_add(&f, "WINDOW_SEQ=%llu", (unsigned long long)w->seq);
    scourd_fields_add(&f, "CLASS=%s", scd_decision_class_name(d->cls));
    scourd_fields_add(&f, "CLASS_AGAINST=%s", scd_decision_class_reference(d));
    if (isfinite(d->f.mean))
        scourd_fields_add(&f, "F_HZ=%.6f", d->f.mean);
    if (isfinite(d->msr.mean))
        scourd_fields_add(&f, "MSR=%.6g", d->msr.mean);
    if (d->f_vs_baseline.valid)
        scourd_fields_add(&f, "F_REL=%.6g", d->f_vs_baseline.rel);
    if (d->msr_vs_baseline.valid)
        scourd_fields_add(&f, "MSR_REL=%.6g", d->msr_vs_baseline.rel);
    if (d->masking)
        scourd_fields_add(&f, "MASKING=1");
    if (d->depth_source != SCD_DECISION_DEPTH_NONE)
        scourd_fields_add(&f, "DEPTH_M=%.3f", d->depth_m);
    scourd_fields_add(&f, "SEGMENTS_VALID=%zu", d->f.n);
    /* the class names its reference when it is not the baseline the changes are against */
    char against[64] = "";
    if (strcmp(scd_decision_class_reference(d), "scoured_state") == 0)
        snprintf(against, sizeof(against), " against the scoured state (%s against the baseline)",
                 scd_decision_class_name(d->cls_baseline));
    scourd_logf(LOG_INFO, f.v,
                "window %llu: class %s%s%s, f %.4f Hz (%+.2f %% vs baseline), MSR %.5f (%+.2f %% "
                "vs baseline), %zu/%u segments",
                (unsigned long long)w->seq, scd_decision_class_name(d->cls),
                d->masking ? " (masking)" : "", against, d->f.mean,
                d->f_vs_baseline.valid ? 100 * d->f_vs_baseline.rel : 0.0, d->msr.mean,
                d->msr_vs_baseline.valid ? 100 * d->msr_vs_baseline.rel : 0.0, d->f.n, w->n_seg);
}

/* An alert event's log line: raised and cleared at the alert's severity (critical: crit,
 * warning: warning, info: notice), updated (once per window while active) at info. F_REL and
 * MSR_REL are the evidence of the event: against the baseline, or against the scoured state
 * when ALERT_AGAINST=scoured_state (fractions, as "rel" of f_change / msr_change). */
static void log_alert_event(const struct scd_decision_event *ev)
{
    int prio = ev->severity == SCD_DECISION_SEV_CRITICAL  ? LOG_CRIT
               : ev->severity == SCD_DECISION_SEV_WARNING ? LOG_WARNING
                                                          : LOG_NOTICE;
    if (ev->type == SCD_DECISION_EV_UPDATED)
        prio = LOG_INFO;
    struct scourd_fields f = {0};
    scourd_fields_add(&f, "ALERT_ID=%llu", (unsigned long long)ev->alert_id);
    scourd_fields_add(&f, "ALERT_EVENT=%s", scd_decision_event_name(ev->type));
    scourd_fields_add(&f, "ALERT_CLASS=%s", scd_decision_class_name(ev->cls));
    scourd_fields_add(&f, "SEVERITY=%s", scd_decision_severity_name(ev->severity));
    scourd_fields_add(&f, "WINDOW_SEQ=%llu", (unsigned long long)ev->seq);
    scourd_fields_add(&f, "RAISED_SEQ=%llu", (unsigned long long)ev->raised_seq);
    scourd_fields_add(&f, "ALERT_WINDOWS=%u", ev->windows);
    scourd_fields_add(&f, "ALERT_AGAINST=%s", ev->against_episode ? "scoured_state" : "baseline");
    if (ev->f_change.valid)
        scourd_fields_add(&f, "F_REL=%.6g", ev->f_change.rel);
    if (ev->msr_change.valid)
        scourd_fields_add(&f, "MSR_REL=%.6g", ev->msr_change.rel);
    if (ev->depth_source != SCD_DECISION_DEPTH_NONE)
        scourd_fields_add(&f, "DEPTH_M=%.3f", ev->depth_m);
    if (ev->depth_source != SCD_DECISION_DEPTH_NONE && ev->depth_interval) {
        scourd_fields_add(&f, "DEPTH_LO_M=%.3f", ev->depth_lo_m);
        scourd_fields_add(&f, "DEPTH_HI_M=%.3f", ev->depth_hi_m);
    }
    char text[400];
    scd_report_alert_text(ev, text, sizeof(text));
    scourd_logf(prio, f.v, "alert %llu %s: %s", (unsigned long long)ev->alert_id,
                scd_decision_event_name(ev->type), text);
}

static void on_window(void *ctx, const struct scd_pipeline_window *w)
{
    struct loop *l = ctx;
    if (!w->complete) {
        scourd_log(LOG_INFO, "window %llu: incomplete at the end of input, no verdict",
                   (unsigned long long)w->seq);
        return;
    }
    l->windows++;
    char *line = dump(scd_report_window(w, 1));
    /* outbox first (at least once: a crash before the state save re-decides this window from a
     * replay, and its messages keep their msg_ids: the outbox says they are stored already),
     * then the history, then the decision state (save_state: after everything before it) */
    if (line) {
        uint64_t id = window_id(l, w->seq, SLOT_WINDOW);
        int r = publish_as(l, SCD_MQTT_WINDOW, line, id);
        if (r == -EALREADY)
            scourd_log(LOG_INFO, "window %llu: stored before a restart, not stored again",
                       (unsigned long long)w->seq);
        else if (r < 0)
            scourd_log(LOG_ERR, "mqtt: window %llu not stored in the outbox: %s",
                       (unsigned long long)w->seq, strerror(-r));
        else if (r > 0)
            scourd_log(LOG_WARNING, "outbox: %d oldest undelivered message(s) dropped", r);
        /* the history line carries the window's msg_id too: a window decided again after a
         * crash that came after its history append is not appended twice */
        char *hline = NULL;
        r = scd_mqtt_with_msg_id(line, id, &hline);
        if (r == 0)
            r = scd_state_history_append(l->st, hline);
        free(hline);
        if (r == 2)
            scourd_log(LOG_INFO, "window %llu: in the history before a restart, not appended again",
                       (unsigned long long)w->seq);
        else if (r < 0)
            scourd_log(LOG_ERR, "state: history append failed: %s", strerror(-r));
    }
    for (size_t i = 0; i < w->dec.n_events; i++)
        publish_alert_event(l, &w->dec.events[i], w, (unsigned)i);
    publish_alerts(l, w);
    save_state(l, scd_decision_state_to_json(scd_pipeline_decision(l->pl)));
    disk_check(l);
    free(line);
    const struct scd_decision_result *d = &w->dec;
    log_window(w);
    for (size_t i = 0; i < d->n_events; i++) {
        log_alert_event(&d->events[i]);
        l->alerts++;
    }
    set_status(l, "window %llu: %s, f %.4f Hz, MSR %.5f", (unsigned long long)w->seq,
               scd_decision_class_name(d->cls), d->f.mean, d->msr.mean);
    mq_sync(l);
}

/* ---- input ----------------------------------------------------------------------------------- */

static void begin_drain(struct loop *l);

static void input_wait(struct loop *l, bool io, bool defer, uint64_t due_usec)
{
    if (l->in_io)
        sd_event_source_set_enabled(l->in_io, io ? SD_EVENT_ON : SD_EVENT_OFF);
    if (l->in_defer)
        sd_event_source_set_enabled(l->in_defer, defer ? SD_EVENT_ON : SD_EVENT_OFF);
    if (due_usec) {
        sd_event_source_set_time(l->in_time, due_usec);
        sd_event_source_set_enabled(l->in_time, SD_EVENT_ONESHOT);
    } else {
        sd_event_source_set_enabled(l->in_time, SD_EVENT_OFF);
    }
}

/* ENETDOWN: the interface went down. The socket stays bound and the kernel queues frames on it
 * again once the link is up, so keep polling it (re-opening would throw that queue away, and a
 * bind to a down interface succeeds anyway). */
static void link_down(struct loop *l)
{
    if (strcmp(l->can_state, "down") != 0)
        scourd_log(LOG_WARNING, "can: interface %s is down; waiting for it to come up",
                   l->cfg->can.interface);
    l->can_state = "down";
    input_wait(l, true, false, 0);
}

/* ENODEV and other errors: the interface is gone (the socket is unbound): re-open it by name
 * every reopen_s until it exists again. */
static void link_lost(struct loop *l, int err)
{
    l->can_state = err == -ENETDOWN ? "down" : "absent";
    scourd_log(LOG_WARNING, "can: interface %s is %s; retrying every %.1f s", l->cfg->can.interface,
               err == -ENETDOWN ? "down" : "gone", l->cfg->can.reopen_s);
    input_wait(l, false, false, 0);
    sd_event_source_set_time(l->reopen_timer, now_mono(l) + (uint64_t)(l->cfg->can.reopen_s * 1e6));
    sd_event_source_set_enabled(l->reopen_timer, SD_EVENT_ONESHOT);
}

static void publish_health(struct loop *l);

/* After input was read: a new sample ends a silence (one notice, the STATUS= of before and a
 * health message). */
static void note_samples(struct loop *l)
{
    uint64_t n = scd_pipeline_counters(l->pl)->sample_frames;
    if (n == l->samples)
        return;
    uint64_t now = mono_usec();
    l->samples = n;
    if (l->bus_silent) {
        l->bus_silent = false;
        scourd_log(LOG_NOTICE, "can: samples again after %.0f s of silence",
                   (double)(now - l->last_sample_usec) / 1e6);
        sd_notifyf(0, "STATUS=%s", l->status);
        publish_health(l);
    }
    l->last_sample_usec = now;
    l->last_sample_wall = time(NULL);
}

static void pump(struct loop *l)
{
    unsigned max = l->cfg->can.rx_batch;
    if (max > RX_BATCH_MAX)
        max = RX_BATCH_MAX;
    if (l->o->replay)
        max = RX_BATCH_MAX;
    int r = 0;
    bool got = false;
    for (unsigned b = 0; b < BATCHES_PER_TURN; b++) {
        r = drv_input_read(l->in, l->rx, max);
        if (r <= 0)
            break;
        got = true;
        for (int i = 0; i < r; i++)
            scd_pipeline_frame(l->pl, &l->rx[i]);
    }
    if (got && strcmp(l->can_state, "down") == 0) {
        scourd_log(LOG_NOTICE, "can: interface %s is up again", l->cfg->can.interface);
        l->can_state = "up";
    }
    if (got)
        note_samples(l);
    bool pollable = drv_input_fd(l->in) >= 0;
    if (r > 0) {
        /* more may be waiting: yield to the other sources, then continue */
        input_wait(l, false, true, 0);
    } else if (r == -EAGAIN) {
        uint64_t due = drv_input_next_due_ns(l->in) / 1000u;
        input_wait(l, pollable && !due, !pollable && !due, due);
    } else if (r == -EPIPE) {
        l->can_state = "eof";
        input_wait(l, false, false, 0);
        l->input_eof = true;
        scd_pipeline_flush(l->pl);
        struct drv_input_stats is;
        drv_input_get_stats(l->in, &is);
        scourd_log(LOG_NOTICE,
                   "replay: end of input after %llu lines, %llu frames, %llu bad lines skipped",
                   (unsigned long long)is.lines, (unsigned long long)is.frames,
                   (unsigned long long)is.bad_lines);
        if (l->o->exit_on_eof)
            begin_drain(l);
    } else if (r == -ENETDOWN) {
        link_down(l);
    } else if (r == -ENODEV) {
        link_lost(l, r);
    } else {
        scourd_log(LOG_ERR, "input: read failed: %s", strerror(-r));
        link_lost(l, -ENODEV);
    }
}

static int on_in_io(sd_event_source *s, int fd, uint32_t revents, void *ud)
{
    (void)s;
    (void)fd;
    (void)revents;
    pump(ud);
    return 0;
}

static int on_in_defer(sd_event_source *s, void *ud)
{
    (void)s;
    pump(ud);
    return 0;
}

static int on_in_time(sd_event_source *s, uint64_t usec, void *ud)
{
    (void)s;
    (void)usec;
    pump(ud);
    return 0;
}

static int add_input_sources(struct loop *l)
{
    l->in_io = sd_event_source_disable_unref(l->in_io);
    int fd = drv_input_fd(l->in);
    int r = 0;
    if (fd >= 0)
        r = sd_event_add_io(l->e, &l->in_io, fd, EPOLLIN, on_in_io, l);
    if (r >= 0 && !l->in_defer) {
        r = sd_event_add_defer(l->e, &l->in_defer, on_in_defer, l);
        if (r >= 0)
            sd_event_source_set_enabled(l->in_defer, SD_EVENT_OFF);
    }
    if (r >= 0 && !l->in_time) {
        r = sd_event_add_time(l->e, &l->in_time, CLOCK_MONOTONIC, 0, 1000, on_in_time, l);
        if (r >= 0)
            sd_event_source_set_enabled(l->in_time, SD_EVENT_OFF);
    }
    if (r < 0)
        return r;
    input_wait(l, fd >= 0, fd < 0, 0);
    return 0;
}

static void send_ready(struct loop *l)
{
    if (l->ready_sent)
        return;
    l->ready_sent = true;
    snprintf(l->status, sizeof(l->status), "reading %s, waiting for the first window",
             l->o->replay ? "the replay" : l->cfg->can.interface);
    sd_notifyf(0, "READY=1\nSTATUS=%s", l->status);
}

static int open_input(struct loop *l)
{
    struct drv_input_params p = {0};
    if (l->o->replay) {
        p.kind = DRV_INPUT_REPLAY;
        p.path = l->o->replay;
        p.speed = l->o->speed;
    } else {
        p.kind = DRV_INPUT_SOCKETCAN;
        p.iface = l->cfg->can.interface;
        p.fd = l->cfg->can.fd;
        p.rcvbuf = (int)l->cfg->can.rcvbuf_bytes;
        drv_proto_ids_default(&p.ids);
        p.ids.sample_base = (uint16_t)l->cfg->can.sample_base_id;
        p.ids.status_base = (uint16_t)l->cfg->can.status_base_id;
        for (unsigned i = 0; i < SCD_CONFIG_NSENSORS; i++)
            p.ids.nodes[i] = (uint8_t)l->cfg->can.node[i];
    }
    return drv_input_open(&p, &l->in);
}

static int on_reopen(sd_event_source *s, uint64_t usec, void *ud)
{
    (void)s;
    (void)usec;
    struct loop *l = ud;
    int r = l->in ? drv_input_reopen(l->in) : open_input(l);
    if (r < 0) {
        l->can_state = r == -ENETDOWN ? "down" : "absent";
        sd_event_source_set_time(l->reopen_timer,
                                 now_mono(l) + (uint64_t)(l->cfg->can.reopen_s * 1e6));
        sd_event_source_set_enabled(l->reopen_timer, SD_EVENT_ONESHOT);
        return 0;
    }
    scourd_log(LOG_NOTICE, "can: listening on %s again (filters re-applied)",
               l->cfg->can.interface);
    l->can_state = "up";
    if (add_input_sources(l) < 0)
        scourd_log(LOG_ERR, "can: cannot watch the socket");
    send_ready(l);
    return 0;
}

/* ---- timers: health, watchdog, drain ------------------------------------------------------- */

static void utc_text(time_t t, char *buf, size_t len);

/* health: "bus" waiting (no sample yet), receiving, silent (check_bus) or eof (replay ended),
 * "bus_silent_s" seconds since the last sample (or the start), "last_sample_utc" or null */
static void bus_health(struct loop *l, json_t *h)
{
    const char *bus = l->input_eof    ? "eof"
                      : l->bus_silent ? "silent"
                      : l->samples    ? "receiving"
                                      : "waiting";
    char last[32];
    utc_text(l->last_sample_wall, last, sizeof(last));
    json_object_set_new(h, "bus", json_string(bus));
    json_object_set_new(h, "bus_silent_s",
                        json_real(round((double)(mono_usec() - l->last_sample_usec) / 1e5) / 10));
    json_object_set_new(h, "last_sample_utc",
                        l->last_sample_wall ? json_string(last) : json_null());
}

static void publish_health(struct loop *l)
{
    struct drv_input_stats is = {0};
    if (l->in)
        drv_input_get_stats(l->in, &is);
    json_t *h = scd_report_health(l->pl, l->in ? &is : NULL, l->can_state, (double)time(NULL));
    if (h) {
        json_object_set_new(h, "loop_max_dispatch_ms", json_real(l->max_dispatch_usec / 1000.0));
        bus_health(l, h);
        json_object_set_new(h, "windows", json_integer((json_int_t)l->windows));
        struct scd_outbox_stats os;
        scd_outbox_get_stats(l->ob, &os);
        json_object_set_new(h, "outbox_pending",
                            json_integer((json_int_t)scd_outbox_pending(l->ob)));
        json_object_set_new(h, "outbox_dropped", json_integer((json_int_t)os.dropped_full));
        struct disk_stats d;
        disk_get(l, &d);
        json_object_set_new(
            h, "disk",
            json_pack("{s:s, s:s?, s:I, s:I, s:I, s:I}", "state", disk_state_name(d.error), "error",
                      d.error ? strerror(-d.error) : NULL, "pending", (json_int_t)d.waiting,
                      "pending_bytes", (json_int_t)d.waiting_bytes, "dropped",
                      (json_int_t)d.dropped, "history_dropped", (json_int_t)d.history_dropped));
        struct scd_mqtt_stats ms;
        scd_mqtt_get_stats(l->mq, &ms);
        json_object_set_new(
            h, "mqtt",
            json_pack("{s:b, s:I, s:I, s:I, s:I, s:I, s:I, s:I}", "connected", ms.connected,
                      "connects", (json_int_t)ms.connects, "connect_failures",
                      (json_int_t)ms.connect_failures, "disconnects", (json_int_t)ms.disconnects,
                      "publish_errors", (json_int_t)ms.publish_errors, "queued",
                      (json_int_t)ms.queued, "cmd_accepted", (json_int_t)ms.cmd_accepted,
                      "cmd_rejected", (json_int_t)ms.cmd_rejected));
    }
    char *js = dump(h);
    if (js)
        scd_mqtt_publish_health(l->mq, js);
    free(js);
    mq_sync(l);
}

static int on_health(sd_event_source *s, uint64_t usec, void *ud)
{
    struct loop *l = ud;
    publish_health(l);
    sd_event_source_set_time(s, usec + (uint64_t)l->cfg->mqtt.health_interval_s * 1000000u);
    sd_event_source_set_enabled(s, SD_EVENT_ONESHOT);
    return 0;
}

static void utc_text(time_t t, char *buf, size_t len)
{
    struct tm tm;
    if (!t || !gmtime_r(&t, &tm) || !strftime(buf, len, "%Y-%m-%dT%H:%M:%SZ", &tm))
        snprintf(buf, len, "%s", t ? "?" : "none yet");
}

/* The bus is silent when no sample has arrived for stall_timeout_s (a node, the bus or the
 * interface down; or the replay pipe quiet): a state, reported by one warning when it starts,
 * STATUS= while it lasts and the health message, and ended by the next sample (note_samples). */
static void check_bus(struct loop *l, uint64_t now)
{
    static unsigned long status_s;
    if (l->input_eof) {
        l->bus_silent = false;
        return;
    }
    double quiet = (double)(now - l->last_sample_usec) / 1e6;
    if (quiet < l->cfg->can.stall_timeout_s)
        return;
    char last[32], link[64] = "";
    utc_text(l->last_sample_wall, last, sizeof(last));
    if (strcmp(l->can_state, "down") == 0 || strcmp(l->can_state, "absent") == 0)
        snprintf(link, sizeof(link), "; interface %s is %s", l->cfg->can.interface, l->can_state);
    if (!l->bus_silent) {
        l->bus_silent = true;
        status_s = 0;
        scourd_log(LOG_WARNING, "can: no samples for %.0f s (last sample %s%s): the bus is silent",
                   quiet, last, link);
        publish_health(l);
    }
    if ((unsigned long)quiet != status_s) {
        status_s = (unsigned long)quiet;
        sd_notifyf(0, "STATUS=bus silent for %lu s (last sample %s)%s", status_s, last, link);
    }
}

/* The loop tick. WATCHDOG=1 comes from here, so it proves that the loop dispatches: only when
 * this timer fired less than half the watchdog period late and no callback since the previous
 * tick held the loop that long. Whether samples arrive does not matter: a silent bus is a state
 * (check_bus), not a hang, and restarting would not bring the samples back. */
static int on_tick(sd_event_source *s, uint64_t usec, void *ud)
{
    struct loop *l = ud;
    uint64_t now = mono_usec();
    check_bus(l, now);
    if (now - l->disk_retry_usec >= DISK_RETRY_USEC) {
        l->disk_retry_usec = now;
        disk_retry(l);
    }
    if (l->wd_usec) {
        uint64_t late = now > usec ? now - usec : 0;
        uint64_t held = late > l->tick_max_dispatch_usec ? late : l->tick_max_dispatch_usec;
        if (held < l->wd_usec / 2)
            sd_notify(0, "WATCHDOG=1");
        else
            scourd_log(LOG_WARNING,
                       "watchdog: the event loop was held up for %.1f s (limit %.1f s): no "
                       "WATCHDOG=1 this time",
                       (double)held / 1e6, (double)l->wd_usec / 2e6);
    }
    l->tick_max_dispatch_usec = 0;
    sd_event_source_set_time(s, now + l->tick_usec);
    sd_event_source_set_enabled(s, SD_EVENT_ONESHOT);
    return 0;
}

static int on_drain(sd_event_source *s, uint64_t usec, void *ud)
{
    struct loop *l = ud;
    size_t pending = scd_outbox_pending(l->ob);
    if (pending == 0 || usec - l->eof_usec > (uint64_t)(l->o->drain_timeout_s * 1e6)) {
        if (pending)
            scourd_log(LOG_WARNING, "drain: %zu message(s) still in the outbox for next time",
                       pending);
        sd_event_exit(l->e, 0);
        return 0;
    }
    sd_event_source_set_time(s, usec + 100000);
    sd_event_source_set_enabled(s, SD_EVENT_ONESHOT);
    return 0;
}

static void begin_drain(struct loop *l)
{
    l->eof_usec = now_mono(l);
    publish_health(l);
    sd_event_add_time(l->e, &l->drain_timer, CLOCK_MONOTONIC, l->eof_usec, 0, on_drain, l);
}

/* ---- signals and commands ---------------------------------------------------------------- */

static int on_term(sd_event_source *s, const struct signalfd_siginfo *si, void *ud)
{
    (void)s;
    struct loop *l = ud;
    scourd_log(LOG_NOTICE, "signal %u: stopping", si->ssi_signo);
    sd_notify(0, "STOPPING=1");
    sd_event_exit(l->e, 0);
    return 0;
}

static void on_reload_change(void *ctx, const char *section, const char *key, const char *old_value,
                             const char *new_value, bool applied)
{
    (void)ctx;
    if (applied)
        scourd_log(LOG_NOTICE, "reload: [%s] %s: %s -> %s", section, key, old_value, new_value);
    else
        scourd_log(LOG_WARNING, "reload: [%s] %s: %s -> %s needs a restart; still running with %s",
                   section, key, old_value, new_value, old_value);
}

/* After a reload: what a change of [compensation] did to the model, which the key lines alone
 * do not say. fresh: scd_pipeline_reconfigure's 1 (a model starts training: made, or its
 * training restarted by mode, training_h or a time constant); was_on: compensation was on. */
static void log_comp_reload(struct loop *l, const struct scd_config *c, bool was_on, bool fresh)
{
    const struct scd_envcomp *ec = scd_decision_envcomp(scd_pipeline_decision(l->pl));
    if (!ec && was_on) {
        scourd_log(LOG_WARNING, "reload: compensation off: the model is dropped, the verdicts "
                                "are uncompensated from the next window");
        return;
    }
    if (!ec || !fresh)
        return;
    struct scd_decision_params dp;
    scd_pipeline_decision_params(c, &dp);
    unsigned n = scd_envcomp_train_needed(ec);
    scourd_log(LOG_WARNING,
               "reload: compensation (%s): the model's training %s: %u windows (%.4g h) from the "
               "next one; until then the verdicts are uncompensated (as with mode off), and the "
               "model's reference is the bridge as it is while it trains",
               scd_envcomp_mode_name(dp.comp.mode), was_on ? "restarts" : "starts", n,
               n * dp.comp.dt_s / 3600.0);
}

/* SIGHUP: every key the file changed is logged; live keys apply at once, the others keep their
 * running value until a restart (the key table says which is which). */
static int on_hup(sd_event_source *s, const struct signalfd_siginfo *si, void *ud)
{
    (void)s;
    (void)si;
    struct loop *l = ud;
    sd_notify(0, "RELOADING=1");
    static struct scd_config nc, merged;
    char err[512];
    int r = scd_config_load(l->o->config_path, &nc, err, sizeof(err));
    if (r < 0) {
        scourd_log(LOG_ERR, "reload: %s; keeping the running configuration", err);
    } else {
        int n = scd_config_reload_merge(&l->file_cfg, &nc, l->cfg, &merged, on_reload_change, l);
        bool comp_was_on = scd_decision_envcomp(scd_pipeline_decision(l->pl)) != NULL;
        r = scd_pipeline_reconfigure(l->pl, &merged, err, sizeof(err));
        if (r < 0) {
            scourd_log(LOG_ERR, "reload: %s; keeping the running configuration", err);
        } else {
            log_comp_reload(l, &merged, comp_was_on, r == 1);
            l->file_cfg = nc;
            *l->cfg = merged;
            scourd_set_log_level((int)merged.log.level);
            scourd_log(LOG_NOTICE, "reload: %s: %d key(s) changed", l->o->config_path, n);
        }
    }
    sd_notify(0, "READY=1");
    return 0;
}

/* Does [mqtt] commands let scourd act on commands over the connection it has? */
static bool commands_on(const struct scd_config *c)
{
    switch (c->mqtt.commands) {
    case SCD_CFG_COMMANDS_ALWAYS:
        return true;
    case SCD_CFG_COMMANDS_NEVER:
        return false;
    default:
        return c->mqtt.username[0] && c->mqtt.password_file[0] && c->mqtt.tls;
    }
}

/* A command over the rate limit: one line a minute at most, with the count since the last. */
static void cmd_limited(struct loop *l, const char *name, uint64_t now_ms)
{
    l->cmd_limited++;
    if (l->cmd_limited_log_ms && now_ms - l->cmd_limited_log_ms < 60000u)
        return;
    scourd_log(LOG_WARNING,
               "command '%s' rejected: over the rate limit of %u commands a minute (bursts of %u); "
               "%llu rejected by it since its previous line (one a minute at most)",
               name, SCD_CMD_PER_MINUTE, SCD_CMD_BURST, (unsigned long long)l->cmd_limited);
    l->cmd_limited = 0;
    l->cmd_limited_log_ms = now_ms ? now_ms : 1;
}

/* Every command is logged on one line with a bounded, escaped summary of its body (scd_cmd.h);
 * what is refused returns < 0 and counts as rejected (scd_mqtt.h). */
static int on_cmd(void *ud, const char *name, const char *json, size_t len)
{
    struct loop *l = ud;
    uint64_t now_ms = mono_usec() / 1000u;
    char sum[SCD_CMD_SUMMARY_SIZE];
    if (scd_cmd_limit_take(&l->cmd_limit, now_ms) < 0) {
        cmd_limited(l, name, now_ms);
        return -EBUSY;
    }
    scd_cmd_summary(json, len, sum, sizeof(sum));
    if (!commands_on(l->cfg)) {
        scourd_log(LOG_WARNING, "command '%s' %s rejected: [mqtt] commands = %s%s", name, sum,
                   scd_config_commands_name(l->cfg->mqtt.commands),
                   l->cfg->mqtt.commands == SCD_CFG_COMMANDS_NEVER
                       ? ""
                       : " and the connection has no password login over TLS (the broker "
                         "cannot vouch for the sender)");
        return -EPERM;
    }
    if (strcmp(name, "rebaseline") == 0) {
        if (scd_cmd_limit_rebaseline(&l->cmd_limit, now_ms) < 0) {
            scourd_log(LOG_WARNING, "command rebaseline %s rejected: at most one every %u s", sum,
                       SCD_CMD_REBASELINE_S);
            return -EAGAIN;
        }
        scd_decision_rebaseline(scd_pipeline_decision(l->pl));
        scourd_log(LOG_NOTICE,
                   "command rebaseline %s: the next %u valid windows become the baseline", sum,
                   l->cfg->decision.baseline_windows);
        return 0;
    }
    if (strcmp(name, "health") == 0) {
        scourd_log(LOG_INFO, "command health %s: health published", sum);
        publish_health(l);
        return 0;
    }
    scourd_log(LOG_WARNING, "command '%s' unknown: rejected (%s)", name, sum);
    return -ENOENT;
}

/* ---- set-up and tear-down ---------------------------------------------------------------------
 */

static int open_state(struct loop *l)
{
    struct scd_state_params sp;
    scd_state_params_default(&sp);
    sp.dir = l->cfg->state.directory;
    sp.history_max = l->cfg->state.history_max;
    sp.mem_max_bytes = l->cfg->state.pending_max_bytes;
    int r = scd_state_new(&sp, &l->st);
    if (r < 0) {
        scourd_log(LOG_ERR, "state: cannot open %s: %s", sp.dir, strerror(-r));
        return r;
    }
    struct scd_outbox_params op;
    scd_outbox_params_default(&op);
    op.dir = l->cfg->state.directory;
    op.max_bytes = l->cfg->state.outbox_max_bytes;
    op.mem_max_bytes = l->cfg->state.pending_max_bytes;
    r = scd_outbox_new(&op, &l->ob);
    if (r < 0) {
        scourd_log(LOG_ERR, "state: cannot open the outbox in %s: %s", op.dir, strerror(-r));
        return r;
    }
    struct scd_outbox_stats os;
    scd_outbox_get_stats(l->ob, &os);
    if (os.torn_bytes || os.meta_corrupt)
        scourd_log(LOG_WARNING, "outbox: repaired after a crash (%llu torn bytes set aside%s)",
                   (unsigned long long)os.torn_bytes,
                   os.meta_corrupt ? ", corrupt meta file set aside" : "");
    if (scd_outbox_pending(l->ob))
        scourd_log(LOG_NOTICE, "outbox: %zu undelivered message(s) from before the restart",
                   scd_outbox_pending(l->ob));
    char *js = NULL;
    r = scd_state_load_json(l->st, SCD_STATE_BASELINE, time(NULL), &js);
    if (r == 0) {
        r = scd_decision_state_from_json(scd_pipeline_decision(l->pl), js);
        free(js);
        if (r < 0) {
            scourd_log(LOG_ERR,
                       "state: %s/%s does not fit this configuration; commissioning "
                       "starts again",
                       sp.dir, SCD_STATE_BASELINE);
        } else {
            struct scd_decision *d = scd_pipeline_decision(l->pl);
            scourd_log(LOG_NOTICE, "state: restored (last window %llu, baseline %s)",
                       (unsigned long long)scd_decision_last_seq(d),
                       scd_decision_baseline_ready(d) ? "complete" : "being collected");
        }
    } else if (r == -ENOENT) {
        scourd_log(LOG_NOTICE, "state: no baseline yet: the first %u valid windows commission it",
                   l->cfg->decision.baseline_windows);
    } else if (r == -EBADMSG || r == -EFBIG) {
        struct scd_state_stats ss;
        scd_state_get_stats(l->st, &ss);
        scourd_log(LOG_ERR,
                   "state: %s/%s is corrupt and was set aside as %s; commissioning "
                   "starts again",
                   sp.dir, SCD_STATE_BASELINE, ss.last_aside);
    } else {
        scourd_log(LOG_ERR, "state: cannot read the baseline: %s", strerror(-r));
        return r;
    }
    return 0;
}

/* [mqtt] password_file as a file name: an absolute path as it is; a credential name (no '/',
 * checked by the config) in $CREDENTIALS_DIRECTORY, where systemd puts what the unit's
 * LoadCredential= names. 0 or -errno, said in the log. */
static int password_path(const char *pf, char *buf, size_t size)
{
    if (pf[0] == '/') {
        snprintf(buf, size, "%s", pf);
        return 0;
    }
    const char *dir = getenv("CREDENTIALS_DIRECTORY");
    if (!dir || !*dir) {
        scourd_log(LOG_ERR,
                   "mqtt: password_file = %s is a credential name, but $CREDENTIALS_DIRECTORY is "
                   "not set: run scourd from its unit (LoadCredential=%s:FILE) or give an "
                   "absolute path",
                   pf, pf);
        return -ENOENT;
    }
    if (snprintf(buf, size, "%s/%s", dir, pf) >= (int)size) {
        scourd_log(LOG_ERR, "mqtt: credential path %s/%s is too long", dir, pf);
        return -ENAMETOOLONG;
    }
    return 0;
}

/* The file's kind, mode and owner, as ssh checks a private key: a regular file, owned by the
 * user scourd runs as or by root, and neither readable nor writable by anyone else. For a
 * systemd credential (credential true) only "others" count: systemd lets a unit's user read its
 * credentials through an ACL entry, which shows in the group bits of the mode. A file that is
 * empty is left to the read, which says so. 0 or -errno, said in the log. */
static int password_file_access(const char *path, bool credential)
{
    struct stat st;
    if (stat(path, &st) < 0) {
        int e = errno;
        scourd_log(LOG_ERR, "mqtt: the password file %s: %s", path, strerror(e));
        return -e;
    }
    if (!S_ISREG(st.st_mode)) {
        scourd_log(LOG_ERR, "mqtt: the password file %s is not a regular file", path);
        return -EINVAL;
    }
    if (st.st_size <= 1)
        return 0;
    mode_t others = credential ? 0007 : 0077;
    if (st.st_mode & others) {
        scourd_log(LOG_ERR,
                   "mqtt: the password file %s is accessible by %s (mode %04o): chmod %s it", path,
                   credential ? "others" : "group or others", (unsigned)(st.st_mode & 07777),
                   credential ? "o-rwx" : "600");
        return -EPERM;
    }
    if (st.st_uid != geteuid() && st.st_uid != 0) {
        scourd_log(LOG_ERR,
                   "mqtt: the password file %s belongs to uid %u, neither scourd's user (uid %u) "
                   "nor root",
                   path, (unsigned)st.st_uid, (unsigned)geteuid());
        return -EPERM;
    }
    return 0;
}

/* The password file is read by scd_mqtt_new(); check and read it here first to say what is
 * wrong with it (the library only returns an errno). */
static int check_password_file(const char *path, bool credential)
{
    int r = password_file_access(path, credential);
    if (r < 0)
        return r;
    char pw[SCD_MQTT_PASSWORD_MAX + 1];
    r = scd_mqtt_read_password(path, pw, sizeof(pw));
    explicit_bzero(pw, sizeof(pw));
    struct stat st;
    if (r == -EINVAL && stat(path, &st) == 0 && st.st_size <= 1) /* "" or "\n" */
        scourd_log(LOG_ERR,
                   "mqtt: the password file %s is empty (a credential whose LoadCredential= "
                   "source file is missing is empty: see systemd/README.md)",
                   path);
    else if (r == -EINVAL)
        scourd_log(LOG_ERR,
                   "mqtt: the first line of the password file %s is not a password (empty, or "
                   "longer than %d bytes)",
                   path, SCD_MQTT_PASSWORD_MAX);
    else if (r < 0)
        scourd_log(LOG_ERR, "mqtt: cannot read the password file %s: %s", path, strerror(-r));
    return r;
}

int scourd_check_password_file(const char *pf, bool check_only)
{
    char path[PATH_MAX];
    if (check_only && pf[0] != '/' && !getenv("CREDENTIALS_DIRECTORY"))
        return 0; /* the unit's LoadCredential= provides it; nothing to look at here */
    int r = password_path(pf, path, sizeof(path));
    return r < 0 ? r : check_password_file(path, pf[0] != '/');
}

static int open_mqtt(struct loop *l)
{
    struct scd_mqtt_params mp;
    scd_mqtt_params_default(&mp);
    const struct scd_config *c = l->cfg;
    mp.host = c->mqtt.host;
    mp.port = c->mqtt.port;
    mp.bridge_id = c->mqtt.bridge_id;
    mp.base_topic = c->mqtt.base_topic;
    mp.client_id = c->mqtt.client_id;
    mp.keepalive_s = c->mqtt.keepalive_s;
    mp.qos = (int)c->mqtt.qos;
    mp.username = c->mqtt.username[0] ? c->mqtt.username : NULL;
    char pw_path[PATH_MAX];
    mp.password_file = NULL;
    if (c->mqtt.password_file[0]) {
        int r = password_path(c->mqtt.password_file, pw_path, sizeof(pw_path));
        if (r < 0 || (r = check_password_file(pw_path, c->mqtt.password_file[0] != '/')) < 0)
            return r;
        mp.password_file = pw_path;
    }
    mp.tls = c->mqtt.tls;
    mp.tls_ca_file = c->mqtt.tls_ca_file[0] ? c->mqtt.tls_ca_file : NULL;
    mp.tls_cert_file = c->mqtt.tls_cert_file[0] ? c->mqtt.tls_cert_file : NULL;
    mp.tls_key_file = c->mqtt.tls_key_file[0] ? c->mqtt.tls_key_file : NULL;
    mp.reconnect_min_s = c->mqtt.reconnect_min_s;
    mp.reconnect_max_s = c->mqtt.reconnect_max_s;
    mp.ha_discovery_prefix = c->mqtt.ha_discovery_prefix;
    mp.outbox = l->ob;
    mp.on_cmd = on_cmd;
    mp.userdata = l;
    scd_cmd_limit_init(&l->cmd_limit, mono_usec() / 1000u);
    int r = scd_mqtt_new(&mp, &l->mq);
    if (r < 0) {
        scourd_log(LOG_ERR, "mqtt: cannot set up the client: %s", strerror(-r));
        return r;
    }
    l->mq_fd = -1;
    r = sd_event_add_time(l->e, &l->mq_timer, CLOCK_MONOTONIC, 0, 0, on_mq_timer, l);
    if (r < 0)
        return r;
    scourd_log(LOG_INFO, "mqtt: publishing to %s:%u under %s", c->mqtt.host, c->mqtt.port,
               scd_mqtt_base_topic(l->mq));
    if (!commands_on(c))
        scourd_log(LOG_NOTICE, "mqtt: commands on %s/cmd/# will be refused: [mqtt] commands = %s%s",
                   scd_mqtt_base_topic(l->mq), scd_config_commands_name(c->mqtt.commands),
                   c->mqtt.commands == SCD_CFG_COMMANDS_NEVER
                       ? ""
                       : " and there is no password login over TLS (username, password_file, tls)");
    return 0;
}

static int add_timers_and_signals(struct loop *l)
{
    sigset_t ss;
    sigemptyset(&ss);
    sigaddset(&ss, SIGTERM);
    sigaddset(&ss, SIGINT);
    sigaddset(&ss, SIGHUP);
    sigprocmask(SIG_BLOCK, &ss, NULL);
    signal(SIGPIPE, SIG_IGN);
    int r;
    if ((r = sd_event_add_signal(l->e, NULL, SIGTERM, on_term, l)) < 0 ||
        (r = sd_event_add_signal(l->e, NULL, SIGINT, on_term, l)) < 0 ||
        (r = sd_event_add_signal(l->e, NULL, SIGHUP, on_hup, l)) < 0)
        return r;
    uint64_t now = now_mono(l);
    r = sd_event_add_time(l->e, &l->health_timer, CLOCK_MONOTONIC,
                          now + (uint64_t)l->cfg->mqtt.health_interval_s * 1000000u, 0, on_health,
                          l);
    if (r < 0)
        return r;
    /* 1 ms accuracy: sd-event's default (250 ms) would add up to that to every retry */
    r = sd_event_add_time(l->e, &l->reopen_timer, CLOCK_MONOTONIC, 0, 1000, on_reopen, l);
    if (r < 0)
        return r;
    sd_event_source_set_enabled(l->reopen_timer, SD_EVENT_OFF);
    l->tick_usec = TICK_USEC;
    if (sd_watchdog_enabled(0, &l->wd_usec) <= 0)
        l->wd_usec = 0;
    if (l->wd_usec && l->wd_usec / 4 < l->tick_usec)
        l->tick_usec = l->wd_usec / 4;
    l->last_sample_usec = mono_usec();
    /* 1 ms accuracy: the tick's lateness is what it measures */
    r = sd_event_add_time(l->e, &l->tick_timer, CLOCK_MONOTONIC, now, 1000, on_tick, l);
    if (r < 0)
        return r;
    if (l->wd_usec)
        scourd_log(LOG_INFO,
                   "watchdog: %.1f s, fed every %.2f s by the event loop while it dispatches; "
                   "the bus counts as silent after %.0f s without samples",
                   (double)l->wd_usec / 1e6, (double)l->tick_usec / 1e6,
                   l->cfg->can.stall_timeout_s);
    return 0;
}

static void teardown(struct loop *l)
{
    if (l->mq && l->pl && l->ob) {
        /* the last health, before "offline": what the broker has acknowledged (all of it, if
         * it answers within 2 s) and whether it is connected */
        if (scd_mqtt_settle(l->mq, 2000) == -ETIMEDOUT)
            scourd_log(LOG_WARNING,
                       "mqtt: %zu message(s) unacknowledged at the stop stay in "
                       "the outbox",
                       scd_outbox_pending(l->ob));
        publish_health(l);
    }
    if (l->mq) {
        int r = scd_mqtt_shutdown(l->mq, 3000);
        if (r == -ETIMEDOUT)
            scourd_log(LOG_WARNING, "mqtt: no acknowledgement of 'offline' from the broker");
    }
    l->mq = scd_mqtt_free(l->mq);
    if (l->ob)
        scd_outbox_flush(l->ob);
    sd_event_source_disable_unref(l->in_io);
    sd_event_source_disable_unref(l->in_defer);
    sd_event_source_disable_unref(l->in_time);
    sd_event_source_disable_unref(l->reopen_timer);
    sd_event_source_disable_unref(l->mq_io);
    sd_event_source_disable_unref(l->mq_timer);
    sd_event_source_disable_unref(l->health_timer);
    sd_event_source_disable_unref(l->tick_timer);
    sd_event_source_disable_unref(l->drain_timer);
    l->in = drv_input_close(l->in);
    l->pl = scd_pipeline_free(l->pl);
    l->ob = scd_outbox_free(l->ob);
    l->st = scd_state_free(l->st);
    scourd_statedir_done(&l->sd);
    l->e = sd_event_unref(l->e);
    json_decref(l->alerts_doc);
    l->alerts_doc = NULL;
}

/* sd_event_loop, with every dispatch timed: the longest since the previous tick decides
 * whether the tick may feed the watchdog (on_tick). */
static int run_loop(struct loop *l)
{
    while (sd_event_get_state(l->e) != SD_EVENT_FINISHED) {
        int r = sd_event_prepare(l->e);
        if (r == 0)
            r = sd_event_wait(l->e, UINT64_MAX);
        if (r < 0)
            return r;
        if (r == 0)
            continue;
        uint64_t t0 = mono_usec();
        r = sd_event_dispatch(l->e);
        uint64_t dt = mono_usec() - t0;
        if (dt > l->max_dispatch_usec)
            l->max_dispatch_usec = dt;
        if (dt > l->tick_max_dispatch_usec)
            l->tick_max_dispatch_usec = dt;
        if (r < 0)
            return r;
    }
    int code = 0;
    int r = sd_event_get_exit_code(l->e, &code);
    return r < 0 ? r : code;
}

int scourd_run(const struct scourd_opts *o, struct scd_config *cfg)
{
    static struct loop l;
    memset(&l, 0, sizeof(l));
    l.o = o;
    l.cfg = cfg;
    l.file_cfg = o->file_cfg ? *o->file_cfg : *cfg;
    l.can_state = o->replay ? "replay" : "up";
    scourd_log_set_bridge_id(cfg->mqtt.bridge_id);
    char err[512];
    int r = scd_pipeline_new(cfg, on_window, &l, &l.pl, err, sizeof(err));
    if (r < 0) {
        scourd_log(LOG_ERR, "%s", err);
        return r == -EINVAL ? EX_CONFIG : 1;
    }
    if ((r = sd_event_default(&l.e)) < 0) {
        scourd_log(LOG_ERR, "event loop: %s", strerror(-r));
        teardown(&l);
        return 1;
    }
    r = scourd_statedir_pick(o, cfg, &l.sd);
    if (r < 0) {
        teardown(&l);
        return r == -ENOENT || r == -ENAMETOOLONG ? EX_CONFIG : 1;
    }
    snprintf(cfg->state.directory, sizeof(cfg->state.directory), "%s", l.sd.path);
    scourd_log(LOG_INFO, "state: %s (%s)", l.sd.path, l.sd.source);
    if (open_state(&l) < 0 || open_mqtt(&l) < 0 || add_timers_and_signals(&l) < 0) {
        teardown(&l);
        return 1;
    }
    alerts_start(&l);
    r = open_input(&l);
    if (r == -EAFNOSUPPORT) {
        scourd_log(LOG_ERR, "can: this kernel has no SocketCAN support (AF_CAN): load the can "
                            "and can-raw modules, or use --replay");
        teardown(&l);
        return 1;
    }
    if (r < 0 && !o->replay && (r == -ENODEV || r == -ENETDOWN)) {
        l.in = NULL;
        link_lost(&l, r);
    } else if (r < 0) {
        scourd_log(LOG_ERR, "input: cannot open %s: %s", o->replay ? o->replay : cfg->can.interface,
                   strerror(-r));
        teardown(&l);
        return 1;
    } else {
        scourd_log(LOG_NOTICE, "scourd %s: reading %s%s", SCOURD_VERSION,
                   o->replay ? "the candump log " : "CAN interface ",
                   o->replay ? o->replay : cfg->can.interface);
        if ((r = add_input_sources(&l)) < 0) {
            scourd_log(LOG_ERR, "input: cannot watch %s: %s",
                       o->replay ? o->replay : cfg->can.interface, strerror(-r));
            teardown(&l);
            return 1;
        }
        send_ready(&l);
    }
    r = run_loop(&l);
    if (r < 0)
        scourd_log(LOG_ERR, "event loop: %s", strerror(-r));
    /* the last chance for what waits in memory; the decision state is saved only past
     * windows whose results are on disk (a replay decides the others again) */
    save_state(&l, scd_decision_state_to_json(scd_pipeline_decision(l.pl)));
    (void)scd_outbox_retry(l.ob);
    (void)scd_state_retry(l.st);
    save_state(&l, NULL);
    struct disk_stats d;
    disk_get(&l, &d);
    if (d.waiting)
        scourd_log(LOG_ERR,
                   "disk: %llu result(s) still wait for the disk at the stop and are lost (%s)%s",
                   (unsigned long long)d.waiting, strerror(-d.error),
                   l.state_json ? "; the decision state is not saved past them" : "");
    free(l.state_json);
    l.state_json = NULL;
    scourd_log(LOG_NOTICE, "stopped after %llu window(s), %llu alert event(s)",
               (unsigned long long)l.windows, (unsigned long long)l.alerts);
    teardown(&l);
    return r < 0 ? 1 : 0;
}
