/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_report: the JSON documents of the pipeline's results (jansson), one builder per message
 * kind, used by scourd (MQTT payloads) and by scour-analyze (--json lines) alike, so that the two
 * print identical windows for one log. Field reference: daemon/README.md, "Messages".
 * Non-finite numbers are written as null (JSON has no NaN). Builders return a new reference
 * (json_decref it) or NULL on allocation failure. */
#ifndef SCD_REPORT_H
#define SCD_REPORT_H

#include <jansson.h>
#include <stddef.h>

#include "daemon/lib/scd_pipeline.h"

/* "window": statistics, references, changes, class, depth, quality, segments, counters.
 * with_segments: include the per-segment array. */
json_t *scd_report_window(const struct scd_pipeline_window *w, int with_segments);

/* "alert": one event of a window (raised / updated / cleared) with evidence and a sentence for
 * a human reader; "compensation" is the window's compensation status (scd_envcomp_status_name:
 * "compensated" when the changes are against the temperature model), null when it is off. */
json_t *scd_report_alert(const struct scd_decision_event *ev, const struct scd_pipeline_window *w);

/* "health": CAN input state, frame and error counters, per-node status. can_state is a short
 * word ("up", "down", "absent", "replay", "eof"); in may be NULL (no driver counters). */
json_t *scd_report_health(const struct scd_pipeline *p, const struct drv_input_stats *in,
                          const char *can_state, double now_s);

/* The alert sentence alone (for logs): writes at most size bytes, returns snprintf's count. */
int scd_report_alert_text(const struct scd_decision_event *ev, char *buf, size_t size);

/* ISO 8601 UTC with milliseconds, "2026-12-14T05:34:22.123Z"; "" for 0. buf >= 32 bytes. */
void scd_report_utc(uint64_t ns, char *buf, size_t size);

#endif
