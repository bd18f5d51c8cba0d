/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_mqtt_util: the pure helpers of the MQTT publisher (internal to daemon/lib/scd_mqtt.c and its
 * tests): error mapping, name and topic checks, the password file, the "msg_id" rewrite. */
#ifndef SCD_MQTT_UTIL_H
#define SCD_MQTT_UTIL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define SCD_MQTT_PASSWORD_MAX 256 /* bytes of password, without the newline */

/* libmosquitto error (MOSQ_ERR_*) -> -errno; for MOSQ_ERR_ERRNO, sys_errno is errno right
 * after the call. */
int scd_mqtt_errno(int rc, int sys_errno);

/* The names a bridge gets by default, one definition for the config and the publisher:
 * base topic SCD_MQTT_TOPIC_PREFIX "/" bridge_id, client id SCD_MQTT_CLIENT_PREFIX bridge_id.
 * A client id has at most SCD_MQTT_ID_MAX characters, so a bridge_id at most
 * SCD_MQTT_BRIDGE_ID_MAX (56): its default client id always fits. */
#define SCD_MQTT_TOPIC_PREFIX  "scourwatch"
#define SCD_MQTT_CLIENT_PREFIX "scourd-"
#define SCD_MQTT_ID_MAX        63
#define SCD_MQTT_BRIDGE_ID_MAX (SCD_MQTT_ID_MAX - (sizeof(SCD_MQTT_CLIENT_PREFIX) - 1))

/* The default base topic and client id of bridge_id into buf (size bytes). 0, or -ENAMETOOLONG
 * when they do not fit (buf then holds an empty string). */
int scd_mqtt_default_base(const char *bridge_id, char *buf, size_t size);
int scd_mqtt_default_client_id(const char *bridge_id, char *buf, size_t size);

/* client id: [A-Za-z0-9_-], 1..SCD_MQTT_ID_MAX characters. */
bool scd_mqtt_id_ok(const char *s);
/* bridge_id: [A-Za-z0-9_-], 1..SCD_MQTT_BRIDGE_ID_MAX characters. */
bool scd_mqtt_bridge_id_ok(const char *s);
/* base topic: 1..200 bytes, no '+', '#' or control characters, no leading or trailing '/'. */
bool scd_mqtt_base_ok(const char *s);
/* command name: [A-Za-z0-9_-/], 1..SCD_MQTT_CMD_NAME_MAX characters. */
bool scd_mqtt_cmd_name_ok(const char *s);

/* First line of the file at path into buf (size bytes, NUL-terminated). -EINVAL if that line is
 * empty or does not fit (never cut short), or the file is not a regular file (opened without
 * blocking: a FIFO is refused, not waited on); -errno of open/read. */
int scd_mqtt_read_password(const char *path, char *buf, size_t size);

/* malloc'ed a + b, or NULL. */
char *scd_mqtt_join(const char *a, const char *b);

/* json must be a JSON object (<= SCD_MQTT_JSON_MAX bytes): *ret = malloc'ed compact text with
 * "msg_id": id as its first member (a "msg_id" given is replaced), the other members in their
 * order. -EINVAL, -EMSGSIZE, -ENOMEM. */
int scd_mqtt_with_msg_id(const char *json, uint64_t id, char **ret);

#endif
