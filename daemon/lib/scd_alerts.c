/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The retained document of the active alerts; see scd_alerts.h. */
#include "daemon/lib/scd_alerts.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "daemon/lib/scd_report.h"

/* Types a member of an entry may have (bit per json_type); anything else, e.g. in a damaged
 * saved document, is replaced by the member's default. */
#define T(x)     (1u << (x))
#define T_NUMBER (T(JSON_INTEGER) | T(JSON_REAL))
#define T_BOOL   (T(JSON_TRUE) | T(JSON_FALSE))

struct member {
    const char *key;
    unsigned types;
};

/* The evidence members, in document order (after the slot members). */
static const struct member evidence[] = {
    {"seq", T(JSON_INTEGER) | T(JSON_NULL)},
    {"against", T(JSON_STRING) | T(JSON_NULL)},
    {"compensation", T(JSON_STRING) | T(JSON_NULL)},
    {"f_change", T(JSON_OBJECT) | T(JSON_NULL)},
    {"msr_change", T(JSON_OBJECT) | T(JSON_NULL)},
    {"f_vs_baseline", T(JSON_OBJECT) | T(JSON_NULL)},
    {"msr_vs_baseline", T(JSON_OBJECT) | T(JSON_NULL)},
    {"depth_m", T_NUMBER | T(JSON_NULL)},
    {"depth_source", T(JSON_STRING)},
    {"depth_beyond", T_BOOL},
    {"depth_lo_m", T_NUMBER | T(JSON_NULL)},
    {"depth_hi_m", T_NUMBER | T(JSON_NULL)},
    {"depth_hi_beyond", T_BOOL},
    {"depth_seq", T(JSON_INTEGER) | T(JSON_NULL)},
    {"message", T(JSON_STRING)},
    {"window_start_utc", T(JSON_STRING) | T(JSON_NULL)},
    {"window_end_utc", T(JSON_STRING) | T(JSON_NULL)},
};
#define N_EVIDENCE (sizeof(evidence) / sizeof(evidence[0]))

static const char *const depth_keys[] = {"depth_m",    "depth_source", "depth_beyond",
                                         "depth_lo_m", "depth_hi_m",   "depth_hi_beyond",
                                         "depth_seq"};

static bool type_ok(const json_t *v, unsigned types)
{
    return v && (types & T(json_typeof(v)));
}

static bool alertable(enum scd_decision_class c)
{
    return c == SCD_DECISION_SCOUR || c == SCD_DECISION_WARMING || c == SCD_DECISION_REFILLING ||
           c == SCD_DECISION_COOLING || c == SCD_DECISION_INDETERMINATE;
}

int scd_alerts_slots_get(const struct scd_decision *d, struct scd_alerts_slot *ret)
{
    static const enum scd_decision_class order[SCD_ALERTS_N] = {
        SCD_DECISION_SCOUR, SCD_DECISION_WARMING, SCD_DECISION_REFILLING, SCD_DECISION_COOLING,
        SCD_DECISION_INDETERMINATE};
    if (!d || !ret)
        return -EINVAL;
    for (size_t i = 0; i < SCD_ALERTS_N; i++) {
        struct scd_alerts_slot s = {.cls = order[i]};
        int r = scd_decision_alert_get(d, order[i], &s.a);
        if (r < 0)
            return r;
        ret[i] = s;
    }
    return 0;
}

/* prev's entry for this alert (same id and class), or NULL. */
static const json_t *prev_entry(const json_t *prev, const struct scd_alerts_slot *s)
{
    const json_t *arr = json_is_object(prev) ? json_object_get(prev, "active") : NULL;
    size_t i;
    const json_t *e;
    const char *cls = scd_decision_class_name(s->cls);

    if (!json_is_array(arr))
        return NULL;
    json_array_foreach(arr, i, e)
    {
        const json_t *id = json_object_get(e, "alert_id"), *c = json_object_get(e, "class");
        if (json_is_object(e) && json_is_integer(id) &&
            json_integer_value(id) == (json_int_t)s->a.alert_id && json_is_string(c) &&
            strcmp(json_string_value(c), cls) == 0)
            return e;
    }
    return NULL;
}

/* This window's raised/updated event of the alert, or NULL. */
static const struct scd_decision_event *fresh_event(const struct scd_pipeline_window *w,
                                                    const struct scd_alerts_slot *s)
{
    for (size_t i = 0; w && i < w->dec.n_events && i < SCD_DECISION_MAX_EVENTS; i++) {
        const struct scd_decision_event *ev = &w->dec.events[i];
        if (ev->alert_id == s->a.alert_id && ev->cls == s->cls &&
            ev->type != SCD_DECISION_EV_CLEARED)
            return ev;
    }
    return NULL;
}

/* Default of an evidence member when no source has it. */
static json_t *evidence_default(const char *key, const struct scd_alerts_slot *s)
{
    if (strcmp(key, "depth_source") == 0)
        return json_string(scd_decision_depth_source_name(SCD_DECISION_DEPTH_NONE));
    if (strcmp(key, "depth_beyond") == 0 || strcmp(key, "depth_hi_beyond") == 0)
        return json_false();
    if (strcmp(key, "message") == 0) {
        char text[200];
        snprintf(text, sizeof(text),
                 "Active %s alert %llu (%s) raised at window %llu, %u window%s; its latest "
                 "evidence is not available.",
                 scd_decision_class_name(s->cls), (unsigned long long)s->a.alert_id,
                 scd_decision_severity_name(s->a.severity), (unsigned long long)s->a.raised_seq,
                 s->a.windows, s->a.windows == 1 ? "" : "s");
        return json_string(text);
    }
    return json_null();
}

/* One entry: the slot's members, then the evidence from src (the fresh event's JSON or prev's
 * entry; NULL = none), the depth members from depth_src. */
static json_t *entry(const struct scd_alerts_slot *s, const json_t *src, const json_t *depth_src)
{
    json_t *o = json_pack("{s:I, s:s, s:s, s:I, s:I}", "alert_id", (json_int_t)s->a.alert_id,
                          "class", scd_decision_class_name(s->cls), "severity",
                          scd_decision_severity_name(s->a.severity), "raised_seq",
                          (json_int_t)s->a.raised_seq, "windows", (json_int_t)s->a.windows);
    for (size_t i = 0; o && i < N_EVIDENCE; i++) {
        const char *key = evidence[i].key;
        const json_t *from = src;
        for (size_t k = 0; k < sizeof(depth_keys) / sizeof(depth_keys[0]); k++)
            if (strcmp(key, depth_keys[k]) == 0)
                from = depth_src;
        json_t *v = from ? json_object_get(from, key) : NULL;
        v = type_ok(v, evidence[i].types) ? json_deep_copy(v) : evidence_default(key, s);
        if (!v || json_object_set_new(o, key, v) < 0) {
            json_decref(o);
            return NULL;
        }
    }
    return o;
}

/* The entry of an active alert (see the policy in scd_alerts.h). */
static json_t *entry_of(const json_t *prev, const struct scd_alerts_slot *s,
                        const struct scd_pipeline_window *w)
{
    const json_t *pe = prev_entry(prev, s);
    const struct scd_decision_event *ev = fresh_event(w, s);
    if (!ev)
        return entry(s, pe, pe);
    json_t *src = scd_report_alert(ev, w);
    if (!src)
        return NULL;
    bool has_depth = ev->depth_source != SCD_DECISION_DEPTH_NONE;
    if (json_object_set_new(src, "depth_seq",
                            has_depth ? json_integer((json_int_t)ev->seq) : json_null()) < 0) {
        json_decref(src);
        return NULL;
    }
    json_t *o = entry(s, src, has_depth || !pe ? src : pe);
    json_decref(src);
    return o;
}

json_t *scd_alerts_document(const json_t *prev, const struct scd_alerts_slot *slots,
                            const struct scd_pipeline_window *w)
{
    const struct scd_alerts_slot *act[SCD_ALERTS_N];
    size_t n = 0;

    if (!slots)
        return NULL;
    for (size_t i = 0; i < SCD_ALERTS_N; i++)
        if (slots[i].a.active && alertable(slots[i].cls))
            act[n++] = &slots[i];
    /* severity descending, then alert_id ascending (insertion sort of at most 5) */
    for (size_t i = 1; i < n; i++)
        for (size_t j = i; j > 0; j--) {
            const struct scd_alerts_slot *a = act[j - 1], *b = act[j];
            bool swap = a->a.severity < b->a.severity ||
                        (a->a.severity == b->a.severity && a->a.alert_id > b->a.alert_id);
            if (!swap)
                break;
            act[j - 1] = b;
            act[j] = a;
        }
    json_t *list = json_array();
    if (!list)
        return NULL;
    for (size_t i = 0; i < n; i++)
        if (json_array_append_new(list, entry_of(prev, act[i], w)) < 0) {
            json_decref(list);
            return NULL;
        }
    const char *max = n ? scd_decision_severity_name(act[0]->a.severity) : "none";
    return json_pack("{s:s, s:I, s:s, s:o}", "type", "alerts", "count", (json_int_t)n,
                     "max_severity", max, "active", list);
}
