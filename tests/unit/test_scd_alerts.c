/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Tests of the retained alerts document (daemon/lib/scd_alerts.h): which alerts it lists, in
 * which order, with which evidence, and that a restart (engine state and last document read
 * back from JSON) gives the same document.
 *
 * The alert slots come from the real decision engine fed noise-free windows (every segment the
 * same value, P = 1): with zero scatter every nonzero change is significant, so the classes
 * follow from the signs alone and the expectations below are hand-derived from the inputs, as
 * in test_scd_decision.c's test_scour_episode. Every class raises after N = 2 here (the
 * warning alerts too: raise_windows_warning = 2, not the default 3), so that the refilling
 * alert is listed beside the scour alert for a window (test_clears):
 *   windows 1-5  healthy (F0, MSR0): the baseline
 *   6-7          scour (f -5 %, MSR -14 %): scour alert 1 raised at 7 (N = 2)
 *   8-9          warm spell on the scoured bridge (f -9 %, MSR -8 % against the baseline; against
 *                the scoured state f 0.91/0.95 - 1, MSR 0.92/0.86 - 1): warming alert 2 raised
 *                at 9, scour updated (still scour against the baseline)
 *   10-12        back to the scoured state: warming cleared at 12 (M = 3), scour still active
 *   13-15        healthy again: refilling against the scoured state (alert 3 raised at 14),
 *                scour cleared at 15 (3 windows not scour against the baseline)
 *   16-18        healthy, episode over: normal; refilling cleared at 18
 * Depth: the hand-computed curve of test_scd_decision.c (MSR {1.0, 0.95, 0.88, 0.70} at {0, 1,
 * 2, 4} m): MSR -14 % -> 2 + (14 - 12) / (30 - 12) * 2 = 2.2222 m. Tolerances: 1e-9 on
 * relative changes and depths computed from noise-free means (rounding ~1e-16).
 * Compensation: the config table's default, mode auto with 48 h of training (173 windows), so
 * that all 18 windows are training windows and every alert says "compensation": "training";
 * test_comp_training runs the scenario with mode off too: the same alerts (until the model is
 * fitted the engine works as without it), each with "compensation": null. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/lib/scd_alerts.h"
#include "daemon/lib/scd_report.h"

#define F0   1.80 /* Hz, healthy first natural frequency */
#define MSR0 1.25 /* healthy MSR */
#define NSEG 10
#define TOL  1e-9

static const double DEPTH_SCOUR = 2.0 + 2.0 / 18.0 * 2.0; /* m, MSR -14 % on the curve */
static const char EMPTY[] =
    "{\"type\":\"alerts\",\"count\":0,\"max_severity\":\"none\",\"active\":[]}";

struct scen {
    struct scd_decision *d;
    uint64_t seq;                 /* of the last window fed */
    struct scd_pipeline_window w; /* the last window */
    json_t *doc;                  /* the document after it */
};

/* One window of the scenario above (seq from 1). */
static void scen_window(uint64_t seq, double *rf, double *rm)
{
    *rf = 1.0;
    *rm = 1.0;
    if ((seq >= 6 && seq <= 7) || (seq >= 10 && seq <= 12)) { /* scoured */
        *rf = 0.95;
        *rm = 0.86;
    } else if (seq >= 8 && seq <= 9) { /* warm spell on the scoured bridge */
        *rf = 0.91;
        *rm = 0.92;
    }
}

/* comp_off: [compensation] mode off instead of the default. */
static void scen_init_with(struct scen *s, bool comp_off)
{
    struct scd_decision_params p;
    static const double dep[] = {0, 1, 2, 4}, msr[] = {1.0, 0.95, 0.88, 0.70},
                        f[] = {2.0, 1.96, 1.90, 1.80};
    scd_pipeline_decision_defaults(&p);
    assert_int_equal(p.comp.mode, SCD_ENVCOMP_AUTO);
    assert_int_equal(p.comp.train_windows, 173); /* 48 h of 1000 s windows > 18 */
    if (comp_off)
        p.comp.mode = SCD_ENVCOMP_OFF;
    p.pool_windows = 1;
    p.raise_windows_warning = 2; /* see the scenario above */
    p.n_cal = 4;
    for (int i = 0; i < 4; i++) {
        p.cal_depth_m[i] = dep[i];
        p.cal_msr[i] = msr[i];
        p.cal_f_hz[i] = f[i];
    }
    memset(s, 0, sizeof(*s));
    assert_int_equal(scd_decision_new(&p, &s->d), 0);
}

static void scen_init(struct scen *s)
{
    scen_init_with(s, false);
}

static void scen_free(struct scen *s)
{
    s->d = scd_decision_free(s->d);
    json_decref(s->doc);
    s->doc = NULL;
}

static json_t *doc_of(const json_t *prev, const struct scd_decision *d,
                      const struct scd_pipeline_window *w)
{
    struct scd_alerts_slot slots[SCD_ALERTS_N];
    assert_int_equal(scd_alerts_slots_get(d, slots), 0);
    json_t *doc = scd_alerts_document(prev, slots, w);
    assert_non_null(doc);
    return doc;
}

/* Feeds windows up to seq `to`, updating the document after each as the daemon does. */
static void scen_run(struct scen *s, uint64_t to)
{
    while (s->seq < to) {
        double f[NSEG], m[NSEG], rf, rm;
        s->seq++;
        scen_window(s->seq, &rf, &rm);
        for (int i = 0; i < NSEG; i++) {
            f[i] = F0 * rf;
            m[i] = MSR0 * rm;
        }
        struct scd_decision_window in = {.seq = s->seq, .f_hz = f, .msr = m, .n_valid = NSEG};
        memset(&s->w, 0, sizeof(s->w));
        s->w.seq = s->seq;
        s->w.complete = true;
        s->w.start_ns = 1767225600000000000ull + (s->seq - 1) * 1000000000000ull;
        s->w.end_ns = s->w.start_ns + 1000000000000ull;
        assert_int_equal(scd_decision_step(s->d, &in, &s->w.dec), 0);
        json_t *doc = doc_of(s->doc, s->d, &s->w);
        json_decref(s->doc);
        s->doc = doc;
    }
}

static bool has_event(const struct scen *s, enum scd_decision_event_type t,
                      enum scd_decision_class c)
{
    for (size_t i = 0; i < s->w.dec.n_events; i++)
        if (s->w.dec.events[i].type == t && s->w.dec.events[i].cls == c)
            return true;
    return false;
}

/* "compensation" of every alert message (scd_report_alert) of the last window and of every
 * entry of the document: the string want, or JSON null when want is NULL. Returns the number
 * of messages and entries checked. */
static int assert_comp(const struct scen *s, const char *want)
{
    int n = 0;
    for (size_t i = 0; i < s->w.dec.n_events; i++, n++) {
        json_t *a = scd_report_alert(&s->w.dec.events[i], &s->w);
        assert_non_null(a);
        const json_t *v = json_object_get(a, "compensation");
        if (want)
            assert_string_equal(json_string_value(v), want);
        else
            assert_true(json_is_null(v));
        json_decref(a);
    }
    size_t i;
    json_t *e;
    json_array_foreach(json_object_get(s->doc, "active"), i, e)
    {
        const json_t *v = json_object_get(e, "compensation");
        if (want)
            assert_string_equal(json_string_value(v), want);
        else
            assert_true(json_is_null(v));
        n++;
    }
    return n;
}

static char *dumps(const json_t *j)
{
    char *t = json_dumps(j, JSON_COMPACT);
    assert_non_null(t);
    return t;
}

static void assert_doc_text(const json_t *doc, const char *want)
{
    char *t = dumps(doc);
    assert_string_equal(t, want);
    free(t);
}

/* "id:class:severity,..." of the active list, in document order. */
static void assert_listed(const json_t *doc, const char *want)
{
    char got[256] = "";
    size_t i;
    json_t *e;
    json_array_foreach(json_object_get(doc, "active"), i, e)
    {
        size_t n = strlen(got);
        snprintf(got + n, sizeof(got) - n, "%s%lld:%s:%s", i ? "," : "",
                 (long long)json_integer_value(json_object_get(e, "alert_id")),
                 json_string_value(json_object_get(e, "class")),
                 json_string_value(json_object_get(e, "severity")));
    }
    assert_string_equal(got, want);
    assert_int_equal(json_integer_value(json_object_get(doc, "count")),
                     json_array_size(json_object_get(doc, "active")));
}

static const json_t *entry_at(const json_t *doc, size_t i)
{
    const json_t *e = json_array_get(json_object_get(doc, "active"), i);
    assert_non_null(e);
    return e;
}

static long long int_of(const json_t *e, const char *key)
{
    const json_t *v = json_object_get(e, key);
    assert_true(json_is_integer(v));
    return (long long)json_integer_value(v);
}

static double rel_of(const json_t *e, const char *change)
{
    const json_t *v = json_object_get(json_object_get(e, change), "rel");
    assert_true(json_is_number(v));
    return json_number_value(v);
}

static const char *str_of(const json_t *e, const char *key)
{
    const json_t *v = json_object_get(e, key);
    assert_true(json_is_string(v));
    return json_string_value(v);
}

/* ---- tests ------------------------------------------------------------------------------- */

/* Nothing active (a fresh engine, the baseline, a healthy window): the empty list, as text. */
static void test_none_active(void **state)
{
    (void)state;
    struct scen s;
    scen_init(&s);
    json_t *doc = doc_of(NULL, s.d, NULL);
    assert_doc_text(doc, EMPTY);
    json_decref(doc);
    scen_run(&s, 6); /* baseline, then the first scour window: nothing raised yet */
    assert_int_equal(s.w.dec.cls, SCD_DECISION_SCOUR);
    assert_doc_text(s.doc, EMPTY);
    scen_free(&s);
}

/* Scour raised, then warming raised beside it: both listed, scour (critical) first, each with
 * its own evidence; the scour depth of its last scour-class window is kept while the warm
 * windows update the alert without an estimate. */
static void test_scour_and_warming(void **state)
{
    (void)state;
    struct scen s;
    scen_init(&s);
    scen_run(&s, 7);
    assert_true(has_event(&s, SCD_DECISION_EV_RAISED, SCD_DECISION_SCOUR));
    assert_listed(s.doc, "1:scour:critical");
    assert_string_equal(str_of(s.doc, "max_severity"), "critical");
    const json_t *e = entry_at(s.doc, 0);
    assert_int_equal(int_of(e, "raised_seq"), 7);
    assert_int_equal(int_of(e, "seq"), 7);
    assert_int_equal(int_of(e, "windows"), 2);
    assert_string_equal(str_of(e, "against"), "baseline");
    assert_true(fabs(rel_of(e, "f_change") - (0.95 - 1)) < TOL);
    assert_true(fabs(rel_of(e, "msr_change") - (0.86 - 1)) < TOL);
    assert_true(fabs(json_number_value(json_object_get(e, "depth_m")) - DEPTH_SCOUR) < TOL);
    assert_string_equal(str_of(e, "depth_source"), "msr");
    assert_int_equal(int_of(e, "depth_seq"), 7);
    assert_string_equal(str_of(e, "window_end_utc"), "2026-01-01T01:56:40.000Z"); /* 7000 s */
    assert_string_equal(str_of(e, "compensation"), "training");

    scen_run(&s, 8); /* warm: scour updated (against the baseline), no depth estimate */
    assert_int_equal(s.w.dec.cls, SCD_DECISION_WARMING);
    assert_int_equal(s.w.dec.depth_source, SCD_DECISION_DEPTH_NONE);
    assert_listed(s.doc, "1:scour:critical");
    e = entry_at(s.doc, 0);
    assert_int_equal(int_of(e, "seq"), 8);
    assert_true(fabs(rel_of(e, "msr_change") - (0.92 - 1)) < TOL);
    assert_true(fabs(json_number_value(json_object_get(e, "depth_m")) - DEPTH_SCOUR) < TOL);
    assert_int_equal(int_of(e, "depth_seq"), 7);

    scen_run(&s, 9);
    assert_true(has_event(&s, SCD_DECISION_EV_RAISED, SCD_DECISION_WARMING));
    assert_listed(s.doc, "1:scour:critical,2:warming:info");
    assert_string_equal(str_of(s.doc, "max_severity"), "critical");
    e = entry_at(s.doc, 0);
    assert_int_equal(int_of(e, "seq"), 9);
    assert_int_equal(int_of(e, "windows"), 4);
    assert_true(fabs(rel_of(e, "f_vs_baseline") - (0.91 - 1)) < TOL);
    e = entry_at(s.doc, 1);
    assert_int_equal(int_of(e, "raised_seq"), 9);
    assert_string_equal(str_of(e, "against"), "scoured_state");
    assert_true(fabs(rel_of(e, "f_change") - (0.91 / 0.95 - 1)) < TOL);
    assert_true(fabs(rel_of(e, "msr_change") - (0.92 / 0.86 - 1)) < TOL);
    assert_string_equal(str_of(e, "depth_source"), "none");
    assert_true(json_is_null(json_object_get(e, "depth_seq")));
    assert_non_null(strstr(str_of(e, "message"), "Temperature rise"));
    scen_free(&s);
}

/* Warming cleared while scour is active: scour still listed (with fresh evidence), warming not;
 * then refilling raised beside scour (warning after critical), scour cleared, and in the end
 * nothing: the empty list. */
static void test_clears(void **state)
{
    (void)state;
    struct scen s;
    scen_init(&s);
    scen_run(&s, 11);
    assert_listed(s.doc, "1:scour:critical,2:warming:info");
    scen_run(&s, 12);
    assert_true(has_event(&s, SCD_DECISION_EV_CLEARED, SCD_DECISION_WARMING));
    assert_listed(s.doc, "1:scour:critical");
    assert_int_equal(int_of(entry_at(s.doc, 0), "seq"), 12);
    assert_int_equal(int_of(entry_at(s.doc, 0), "depth_seq"), 12);
    scen_run(&s, 14);
    assert_true(has_event(&s, SCD_DECISION_EV_RAISED, SCD_DECISION_REFILLING));
    assert_listed(s.doc, "1:scour:critical,3:refilling:warning");
    /* scour had no event in 13 and 14 (refilling windows): its evidence is still that of 12 */
    assert_int_equal(int_of(entry_at(s.doc, 0), "seq"), 12);
    scen_run(&s, 15);
    assert_true(has_event(&s, SCD_DECISION_EV_CLEARED, SCD_DECISION_SCOUR));
    assert_listed(s.doc, "3:refilling:warning");
    assert_string_equal(str_of(s.doc, "max_severity"), "warning");
    scen_run(&s, 18);
    assert_true(has_event(&s, SCD_DECISION_EV_CLEARED, SCD_DECISION_REFILLING));
    assert_doc_text(s.doc, EMPTY);
    scen_free(&s);
}

/* A restart: the engine state and the last document go through JSON text (as the daemon saves
 * them) into a new engine; the document of the restored state with no window is the same. Without
 * the saved document the same alerts are listed (the set comes from the engine alone), without
 * evidence. */
static void test_restart_same_document(void **state)
{
    (void)state;
    struct scen s;
    scen_init(&s);
    scen_run(&s, 10);
    assert_listed(s.doc, "1:scour:critical,2:warming:info");
    char *engine = scd_decision_state_to_json(s.d);
    assert_non_null(engine);
    char *saved = dumps(s.doc);

    struct scen r;
    scen_init(&r);
    assert_int_equal(scd_decision_state_from_json(r.d, engine), 0);
    json_t *prev = json_loads(saved, 0, NULL);
    assert_non_null(prev);
    json_t *again = doc_of(prev, r.d, NULL);
    assert_true(json_equal(again, s.doc));
    char *t = dumps(again);
    assert_string_equal(t, saved);
    free(t);
    json_decref(again);

    json_t *bare = doc_of(NULL, r.d, NULL);
    assert_listed(bare, "1:scour:critical,2:warming:info");
    const json_t *e = entry_at(bare, 0);
    assert_int_equal(int_of(e, "raised_seq"), 7);
    assert_int_equal(int_of(e, "windows"), int_of(entry_at(s.doc, 0), "windows"));
    assert_true(json_is_null(json_object_get(e, "seq")));
    assert_true(json_is_null(json_object_get(e, "f_change")));
    assert_non_null(strstr(str_of(e, "message"), "scour alert 1 (critical) raised at window 7"));
    json_decref(bare);

    /* the restored engine goes on like the original one */
    scen_run(&s, 12);
    json_decref(r.doc);
    r.doc = prev;
    r.seq = 10;
    scen_run(&r, 12);
    assert_true(json_equal(r.doc, s.doc));
    free(engine);
    free(saved);
    scen_free(&s);
    scen_free(&r);
}

/* The compensation status in the alert messages and the document (see the top): "training"
 * with the default (auto, not yet fitted), null with mode off, in the same alerts; also when an
 * entry's evidence is carried over from the previous document. */
static void test_comp_training(void **state)
{
    (void)state;
    struct scen s, off;
    scen_init(&s);
    scen_init_with(&off, true);
    int n = 0;
    for (uint64_t k = 1; k <= 18; k++) {
        scen_run(&s, k);
        scen_run(&off, k);
        assert_int_equal(s.w.dec.comp.status, SCD_ENVCOMP_ST_TRAINING);
        assert_int_equal(s.w.dec.comp.training_needed, 173);
        assert_int_equal(off.w.dec.comp.status, SCD_ENVCOMP_ST_OFF);
        assert_int_equal(s.w.dec.n_events, off.w.dec.n_events);
        for (size_t i = 0; i < s.w.dec.n_events; i++)
            assert_int_equal(s.w.dec.events[i].type, off.w.dec.events[i].type);
        assert_int_equal(json_array_size(json_object_get(s.doc, "active")),
                         json_array_size(json_object_get(off.doc, "active")));
        n += assert_comp(&s, "training");
        assert_comp(&off, NULL);
        if (k == 14) { /* scour's evidence carried from window 12 (no event in 13, 14) */
            assert_listed(off.doc, "1:scour:critical,3:refilling:warning");
            assert_int_equal(int_of(entry_at(off.doc, 0), "seq"), 12);
        }
    }
    assert_true(n >= 20); /* events and entries of 3 alerts over 12 windows were checked */
    scen_free(&s);
    scen_free(&off);
}

/* Order: severity (critical, warning, info), then alert_id; inactive slots and slots of a class
 * that has no alert are left out. */
static void test_order(void **state)
{
    (void)state;
    struct scd_alerts_slot sl[SCD_ALERTS_N] = {
        {SCD_DECISION_WARMING, {.active = true, .severity = SCD_DECISION_SEV_INFO, .alert_id = 1}},
        {SCD_DECISION_INDETERMINATE,
         {.active = true, .severity = SCD_DECISION_SEV_WARNING, .alert_id = 3}},
        {SCD_DECISION_SCOUR,
         {.active = true, .severity = SCD_DECISION_SEV_CRITICAL, .alert_id = 5}},
        {SCD_DECISION_REFILLING,
         {.active = true, .severity = SCD_DECISION_SEV_WARNING, .alert_id = 2}},
        {SCD_DECISION_COOLING, {.active = false, .severity = SCD_DECISION_SEV_INFO, .alert_id = 4}},
    };
    json_t *doc = scd_alerts_document(NULL, sl, NULL);
    assert_non_null(doc);
    assert_listed(doc,
                  "5:scour:critical,2:refilling:warning,3:indeterminate:warning,1:warming:info");
    json_decref(doc);
    sl[2].cls = SCD_DECISION_NORMAL; /* not alertable */
    doc = scd_alerts_document(NULL, sl, NULL);
    assert_listed(doc, "2:refilling:warning,3:indeterminate:warning,1:warming:info");
    assert_string_equal(str_of(doc, "max_severity"), "warning");
    json_decref(doc);
    assert_null(scd_alerts_document(NULL, NULL, NULL));
    assert_int_equal(scd_alerts_slots_get(NULL, sl), -EINVAL);
}

/* A previous document is only a source of evidence, and an untrusted one: an entry of another
 * alert (other id, or same id but other class) is not used, members of the wrong type fall back
 * to their defaults, and a document of the wrong shape is ignored. */
static void test_prev_untrusted(void **state)
{
    (void)state;
    struct scd_alerts_slot sl[SCD_ALERTS_N] = {
        {SCD_DECISION_SCOUR,
         {.active = true, .severity = SCD_DECISION_SEV_CRITICAL, .alert_id = 4, .raised_seq = 9}},
    };
    static const char *const bad[] = {
        "[1,2]",
        "{\"active\":{}}",
        "{\"active\":[1,\"x\",null]}",
        "{\"active\":[{\"alert_id\":3,\"class\":\"scour\",\"seq\":20}]}",
        "{\"active\":[{\"alert_id\":4,\"class\":\"warming\",\"seq\":20}]}",
        "{\"active\":[{\"alert_id\":\"4\",\"class\":\"scour\",\"seq\":20}]}",
    };
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
        json_t *prev = json_loads(bad[i], 0, NULL);
        assert_non_null(prev);
        json_t *doc = scd_alerts_document(prev, sl, NULL);
        assert_listed(doc, "4:scour:critical");
        assert_true(json_is_null(json_object_get(entry_at(doc, 0), "seq")));
        json_decref(doc);
        json_decref(prev);
    }
    json_t *prev = json_loads("{\"active\":[{\"alert_id\":4,\"class\":\"scour\",\"seq\":\"x\","
                              "\"message\":5,\"depth_m\":\"deep\",\"depth_beyond\":1,"
                              "\"against\":\"baseline\",\"depth_seq\":12}]}",
                              0, NULL);
    json_t *doc = scd_alerts_document(prev, sl, NULL);
    const json_t *e = entry_at(doc, 0);
    assert_true(json_is_null(json_object_get(e, "seq")));
    assert_true(json_is_null(json_object_get(e, "depth_m")));
    assert_true(json_is_false(json_object_get(e, "depth_beyond")));
    assert_string_equal(str_of(e, "against"), "baseline"); /* right type: carried */
    assert_int_equal(int_of(e, "depth_seq"), 12);
    assert_non_null(strstr(str_of(e, "message"), "scour alert 4"));
    assert_int_equal(int_of(e, "raised_seq"), 9); /* from the slot */
    json_decref(doc);
    json_decref(prev);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_none_active),   cmocka_unit_test(test_scour_and_warming),
        cmocka_unit_test(test_clears),        cmocka_unit_test(test_restart_same_document),
        cmocka_unit_test(test_order),         cmocka_unit_test(test_prev_untrusted),
        cmocka_unit_test(test_comp_training),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
