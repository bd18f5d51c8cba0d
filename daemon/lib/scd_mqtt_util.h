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

/* bridge_id: [A-Za-z0-9_-], 1..63 characters. */
bool scd_mqtt_id_ok(const char *s);
/* base topic: 1..200 bytes, no '+', '#' or control characters, no leading or trailing '/'. */
bool scd_mqtt_base_ok(const char *s);
/* command name: [A-Za-z0-9_-/], 1..SCD_MQTT_CMD_NAME_MAX characters. */
bool scd_mqtt_cmd_name_ok(const char *s);

/* First line of the file at path into buf (size bytes, NUL-terminated). -EINVAL if that line is
 * empty or does not fit (never cut short); -errno of open/read. */
int scd_mqtt_read_password(const char *path, char *buf, size_t size);

/* malloc'ed a + b, or NULL. */
char *scd_mqtt_join(const char *a, const char *b);

/* json must be a JSON object (<= SCD_MQTT_JSON_MAX bytes): *ret = malloc'ed compact text with
 * "msg_id": id as its first member (a "msg_id" given is replaced), the other members in their
 * order. -EINVAL, -EMSGSIZE, -ENOMEM. */
int scd_mqtt_with_msg_id(const char *json, uint64_t id, char **ret);

#endif
