/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_mqtt_ha: the Home Assistant discovery messages against Home Assistant's MQTT discovery
 * schema as documented (topic <prefix>/<component>/<node_id>/<object_id>/config; keys
 * state_topic, unique_id, device.identifiers, value_template, availability_topic,
 * payload_on/off for a binary_sensor), for a bridge "b7" under the base "scourwatch/b7". */
#include <errno.h>
#include <jansson.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "daemon/lib/scd_mqtt_ha.h"
#include "drivers/drv_version.h"

static json_t *msg(unsigned i, char **ret_topic)
{
    char *js = NULL;
    assert_int_equal(scd_mqtt_ha_message("homeassistant", "b7", "scourwatch/b7", i, ret_topic, &js),
                     0);
    json_error_t err;
    json_t *o = json_loads(js, 0, &err);
    free(js);
    assert_non_null(o);
    return o;
}

static const char *str(json_t *o, const char *k)
{
    json_t *v = json_object_get(o, k);
    assert_true(json_is_string(v));
    return json_string_value(v);
}

static void test_status(void **state)
{
    (void)state;
    char *t;
    json_t *o = msg(0, &t);
    assert_string_equal(t, "homeassistant/binary_sensor/b7/status/config");
    assert_string_equal(str(o, "state_topic"), "scourwatch/b7/status");
    assert_string_equal(str(o, "payload_on"), "online");
    assert_string_equal(str(o, "payload_off"), "offline");
    assert_string_equal(str(o, "device_class"), "connectivity");
    assert_string_equal(str(o, "unique_id"), "scourwatch_b7_status");
    json_t *dev = json_object_get(o, "device");
    assert_string_equal(json_string_value(json_array_get(json_object_get(dev, "identifiers"), 0)),
                        "scourwatch_b7");
    assert_string_equal(str(dev, "sw_version"), SCOURWATCH_VERSION);
    free(t);
    json_decref(o);
}

static void test_class_and_alerts(void **state)
{
    (void)state;
    char *t;
    json_t *o = msg(1, &t);
    assert_string_equal(t, "homeassistant/sensor/b7/class/config");
    assert_string_equal(str(o, "state_topic"), "scourwatch/b7/window");
    assert_string_equal(str(o, "value_template"), "{{ value_json['class'] }}");
    assert_string_equal(str(o, "availability_topic"), "scourwatch/b7/status");
    assert_string_equal(str(o, "payload_available"), "online");
    free(t);
    json_decref(o);
    o = msg(2, &t);
    assert_string_equal(t, "homeassistant/sensor/b7/alerts/config");
    assert_string_equal(str(o, "state_topic"), "scourwatch/b7/alerts");
    assert_string_equal(str(o, "json_attributes_topic"), "scourwatch/b7/alerts");
    assert_string_equal(str(o, "value_template"), "{{ value_json.max_severity }}");
    /* one device for the three entities, three distinct unique ids */
    assert_string_equal(str(o, "unique_id"), "scourwatch_b7_alerts");
    free(t);
    json_decref(o);
}

static void test_bad_args(void **state)
{
    (void)state;
    char *t = NULL, *js = NULL;
    assert_int_equal(
        scd_mqtt_ha_message("homeassistant", "b7", "scourwatch/b7", SCD_MQTT_HA_N, &t, &js),
        -EINVAL);
    assert_int_equal(scd_mqtt_ha_message("", "b7", "scourwatch/b7", 0, &t, &js), -EINVAL);
    assert_int_equal(scd_mqtt_ha_message("homeassistant", NULL, "scourwatch/b7", 0, &t, &js),
                     -EINVAL);
    assert_null(t);
    assert_null(js);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_status),
        cmocka_unit_test(test_class_and_alerts),
        cmocka_unit_test(test_bad_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
