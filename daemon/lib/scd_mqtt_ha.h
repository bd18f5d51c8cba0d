/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_mqtt_ha: Home Assistant MQTT discovery ([mqtt] ha_discovery_prefix). The messages that
 * make Home Assistant create, for one bridge, a device with three entities read from scourd's
 * own topics (nothing is published twice):
 *   0 binary_sensor "Status": <base>/status, online/offline (connectivity)
 *   1 sensor "Latest class": <base>/window, value_json['class'] (the window's Table 8 class)
 *   2 sensor "Active alerts": <base>/alerts, value_json.max_severity, the document's fields as
 *     attributes (count, active[])
 * Topics <prefix>/<component>/<bridge_id>/<object>/config, retained; the entities are
 * available while <base>/status is "online". */
#ifndef SCD_MQTT_HA_H
#define SCD_MQTT_HA_H

#define SCD_MQTT_HA_N 3 /* discovery messages per bridge */

/* Discovery message i (0..SCD_MQTT_HA_N-1) for the bridge bridge_id publishing under base:
 * *ret_topic and *ret_json, malloc'ed, the caller frees. 0, -EINVAL (bad argument or i),
 * -ENOMEM. */
int scd_mqtt_ha_message(const char *prefix, const char *bridge_id, const char *base, unsigned i,
                        char **ret_topic, char **ret_json);

#endif
