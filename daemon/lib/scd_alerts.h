/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_alerts: the retained document of every active alert, published on <base>/alerts (see
 * scd_mqtt.h), and the policy that builds it. A subscriber that connects at any time reads the
 * whole alert state from this one retained message; the <base>/alert topic is the event stream
 * (raised / updated / cleared, not retained).
 *
 * The policy is a pure function, scd_alerts_document(prev, slots, w):
 *   - which alerts are listed comes from the decision engine's alert slots alone (slots: after
 *     the window, or after a state load): exactly the active ones, never a cleared one;
 *   - each entry's evidence is that of the alert's latest raised/updated event: from w's events
 *     when the window has one for that alert, else carried over from prev's entry with the same
 *     alert_id and class (null fields when prev has none, e.g. after a lost alerts.json);
 *   - the depth estimate (depth_m, depth_source, depth_beyond, depth_seq) is the alert's latest
 *     one: an event without an estimate (a scour alert updated in a window classed warming
 *     against the scoured state) keeps the previous estimate of the same alert;
 *   - entries are sorted by severity (critical, warning, info), then by alert_id (oldest first);
 *   - no active alert gives {"type":"alerts","count":0,"max_severity":"none","active":[]}: the
 *     document is never empty, so JSON consumers (Telegraf's json parser, Home Assistant
 *     templates) always get an object.
 * Because the document depends only on (prev, slots, w), the daemon keeps the last document in
 * the state directory (SCD_ALERTS_STATE) and after a restart computes
 * scd_alerts_document(saved, slots of the loaded engine, NULL), which is the same document.
 *
 * Document (members in this order):
 *   {"type":"alerts","count":N,"max_severity":"critical"|"warning"|"info"|"none",
 *    "active":[{"alert_id":1,"class":"scour","severity":"critical","raised_seq":9,"windows":8,
 *               "seq":16,"against":"baseline","compensation":"compensated",
 *               "f_change":{..},"msr_change":{..},"f_vs_baseline":{..},"msr_vs_baseline":{..},
 *               "depth_m":2.09,"depth_source":"msr",
 *               "depth_beyond":false,"depth_seq":12,"message":"...",
 *               "window_start_utc":"...","window_end_utc":"..."}, ...]}
 * alert_id, class, severity, raised_seq, windows: from the slot. seq .. window_end_utc: the
 * evidence as in the alert event of window seq (scd_report_alert), depth_* as above.
 *
 * No I/O, no logging; jansson values in and out. */
#ifndef SCD_ALERTS_H
#define SCD_ALERTS_H

#include <jansson.h>

#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_pipeline.h"

#define SCD_ALERTS_N     5             /* alertable classes: one slot each */
#define SCD_ALERTS_STATE "alerts.json" /* state-directory document: the last document */

/* One alert slot of the engine: its class and what scd_decision_alert_get reports. */
struct scd_alerts_slot {
    enum scd_decision_class cls;
    struct scd_decision_alert a;
};

/* The engine's slots in class order (scour, warming, refilling, cooling, indeterminate).
 * ret: [SCD_ALERTS_N]. 0, or -EINVAL for NULL arguments. */
int scd_alerts_slots_get(const struct scd_decision *d, struct scd_alerts_slot *ret);

/* The document after a window (see above). prev: the previous document (NULL, or anything that
 * is not such a document: no evidence carried); slots: [SCD_ALERTS_N] (any order; inactive
 * slots and slots of a non-alertable class are ignored); w: the window just decided (its
 * dec.events supply fresh evidence; NULL: none, e.g. at start). A new reference, or NULL on
 * allocation failure or NULL slots. */
json_t *scd_alerts_document(const json_t *prev, const struct scd_alerts_slot *slots,
                            const struct scd_pipeline_window *w);

#endif
