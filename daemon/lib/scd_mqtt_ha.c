/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_mqtt_ha: Home Assistant MQTT discovery messages (scd_mqtt_ha.h). */
#include "daemon/lib/scd_mqtt_ha.h"

#include <errno.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drivers/drv_version.h"

struct entity {
    const char *component, *object, *name, *topic; /* topic: below <base> */
};
static const struct entity entities[SCD_MQTT_HA_N] = {
    {"binary_sensor", "status", "Status", "/status"},
    {"sensor", "class", "Latest class", "/window"},
    {"sensor", "alerts", "Active alerts", "/alerts"},
};

int scd_mqtt_ha_message(const char *prefix, const char *bridge_id, const char *base, unsigned i,
                        char **ret_topic, char **ret_json)
{
    if (!prefix || !*prefix || !bridge_id || !*bridge_id || !base || !*base || i >= SCD_MQTT_HA_N ||
        !ret_topic || !ret_json)
        return -EINVAL;
    const struct entity *e = &entities[i];
    char uid[128], topic[512], dev_id[96], dev_name[96], state[512], avail[512];
    snprintf(uid, sizeof(uid), "scourwatch_%s_%s", bridge_id, e->object);
    snprintf(dev_id, sizeof(dev_id), "scourwatch_%s", bridge_id);
    snprintf(dev_name, sizeof(dev_name), "Bridge %s", bridge_id);
    snprintf(topic, sizeof(topic), "%s/%s/%s/%s/config", prefix, e->component, bridge_id,
             e->object);
    snprintf(state, sizeof(state), "%s%s", base, e->topic);
    snprintf(avail, sizeof(avail), "%s/status", base);

    json_t *o = json_pack("{s:s, s:s, s:s, s:s, s:{s:[s], s:s, s:s, s:s, s:s}}", "name", e->name,
                          "unique_id", uid, "object_id", uid, "state_topic", state, "device",
                          "identifiers", dev_id, "name", dev_name, "manufacturer", "scourwatch",
                          "model", "scourd", "sw_version", SCOURWATCH_VERSION);
    if (!o)
        return -ENOMEM;
    int bad = 0;
    switch (i) {
    case 0: /* the Last Will makes it "offline" when scourd or its connection dies */
        bad |= json_object_set_new(o, "payload_on", json_string("online"));
        bad |= json_object_set_new(o, "payload_off", json_string("offline"));
        bad |= json_object_set_new(o, "device_class", json_string("connectivity"));
        break;
    case 1:
        bad |= json_object_set_new(o, "value_template", json_string("{{ value_json['class'] }}"));
        bad |= json_object_set_new(o, "icon", json_string("mdi:bridge"));
        break;
    default: /* the retained document: a late Home Assistant knows every active alert */
        bad |=
            json_object_set_new(o, "value_template", json_string("{{ value_json.max_severity }}"));
        bad |= json_object_set_new(o, "json_attributes_topic", json_string(state));
        bad |= json_object_set_new(o, "icon", json_string("mdi:alert"));
        break;
    }
    if (i != 0) {
        bad |= json_object_set_new(o, "availability_topic", json_string(avail));
        bad |= json_object_set_new(o, "payload_available", json_string("online"));
        bad |= json_object_set_new(o, "payload_not_available", json_string("offline"));
    }
    char *js = bad ? NULL : json_dumps(o, JSON_COMPACT | JSON_SORT_KEYS);
    json_decref(o);
    char *t = js ? strdup(topic) : NULL;
    if (!js || !t) {
        free(js);
        free(t);
        return -ENOMEM;
    }
    *ret_topic = t;
    *ret_json = js;
    return 0;
}
