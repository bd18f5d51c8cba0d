/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_mqtt_util: pure helpers of the MQTT publisher (see scd_mqtt_util.h). */
#include "daemon/lib/scd_mqtt_util.h"

#include <errno.h>
#include <fcntl.h>
#include <jansson.h>
#include <mosquitto.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "daemon/lib/scd_mqtt.h"

#define PASSWORD_MAX SCD_MQTT_PASSWORD_MAX

/* libmosquitto error -> -errno. For MOSQ_ERR_ERRNO, sys_errno is errno right after the call. */
int scd_mqtt_errno(int rc, int sys_errno)
{
    switch (rc) {
    case MOSQ_ERR_SUCCESS:
        return 0;
    case MOSQ_ERR_NOMEM:
        return -ENOMEM;
    case MOSQ_ERR_INVAL:
    case MOSQ_ERR_MALFORMED_UTF8:
        return -EINVAL;
    case MOSQ_ERR_NO_CONN:
        return -ENOTCONN;
    case MOSQ_ERR_CONN_LOST:
        return -ECONNRESET;
    case MOSQ_ERR_CONN_REFUSED:
        return -ECONNREFUSED;
    case MOSQ_ERR_PAYLOAD_SIZE:
    case MOSQ_ERR_OVERSIZE_PACKET:
        return -EMSGSIZE;
    case MOSQ_ERR_EAI:
        return -EHOSTUNREACH;
    case MOSQ_ERR_TLS:
    case MOSQ_ERR_PROTOCOL:
        return -EPROTO;
    case MOSQ_ERR_KEEPALIVE:
        return -ETIMEDOUT;
    case MOSQ_ERR_AUTH:
        return -EACCES;
    case MOSQ_ERR_NOT_SUPPORTED:
        return -EOPNOTSUPP;
    case MOSQ_ERR_ERRNO:
        return sys_errno > 0 ? -sys_errno : -EIO;
    default:
        return -EIO;
    }
}

unsigned scd_mqtt_backoff_s(unsigned min_s, unsigned max_s, unsigned failures)
{
    uint64_t d = min_s;

    for (unsigned k = 1; k < failures && d < max_s; k++)
        d *= 2;
    return d > max_s ? max_s : (unsigned)d;
}

static int put_name(char *buf, size_t size, const char *a, const char *b)
{
    int n = snprintf(buf, size, "%s%s", a, b);
    if (n < 0 || (size_t)n >= size) {
        if (size)
            buf[0] = '\0';
        return -ENAMETOOLONG;
    }
    return 0;
}

int scd_mqtt_default_base(const char *bridge_id, char *buf, size_t size)
{
    return put_name(buf, size, SCD_MQTT_TOPIC_PREFIX "/", bridge_id);
}

int scd_mqtt_default_client_id(const char *bridge_id, char *buf, size_t size)
{
    return put_name(buf, size, SCD_MQTT_CLIENT_PREFIX, bridge_id);
}

static bool ident_ok(const char *s, size_t max)
{
    size_t n = s ? strlen(s) : 0;
    if (n < 1 || n > max)
        return false;
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '_' || c == '-'))
            return false;
    }
    return true;
}

bool scd_mqtt_id_ok(const char *s)
{
    return ident_ok(s, SCD_MQTT_ID_MAX);
}

bool scd_mqtt_bridge_id_ok(const char *s)
{
    return ident_ok(s, SCD_MQTT_BRIDGE_ID_MAX);
}

bool scd_mqtt_base_ok(const char *s)
{
    size_t n = strlen(s);
    if (n < 1 || n > 200 || s[0] == '/' || s[n - 1] == '/')
        return false;
    for (size_t i = 0; i < n; i++)
        if (s[i] == '+' || s[i] == '#' || (unsigned char)s[i] < 0x20)
            return false;
    return true;
}

bool scd_mqtt_cmd_name_ok(const char *s)
{
    size_t n = strlen(s);
    if (n < 1 || n > SCD_MQTT_CMD_NAME_MAX)
        return false;
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '_' || c == '-' || c == '/'))
            return false;
    }
    return true;
}

int scd_mqtt_read_password(const char *path, char *buf, size_t size)
{
    char text[PASSWORD_MAX + 2];
    ssize_t got;
    size_t n;
    int fd;

    struct stat st;

    /* non-blocking, and only a regular file: a FIFO would block the caller's loop */
    fd = open(path, O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
    if (fd < 0)
        return -errno;
    if (fstat(fd, &st) < 0 || !S_ISREG(st.st_mode)) {
        int e = fstat(fd, &st) < 0 ? errno : EINVAL;
        close(fd);
        return -e;
    }
    do {
        got = read(fd, text, sizeof(text) - 1);
    } while (got < 0 && errno == EINTR);
    close(fd);
    if (got < 0)
        return -errno;
    text[got] = '\0';
    n = strcspn(text, "\r\n"); /* the first line; a longer one is refused, never cut */
    if (n == 0 || n >= size || (n == (size_t)got && (size_t)got == sizeof(text) - 1)) {
        explicit_bzero(text, sizeof(text));
        return -EINVAL;
    }
    memcpy(buf, text, n);
    buf[n] = '\0';
    explicit_bzero(text, sizeof(text));
    return 0;
}

char *scd_mqtt_join(const char *a, const char *b)
{
    char *s;
    if (asprintf(&s, "%s%s", a, b) < 0)
        return NULL;
    return s;
}

/* Parses json (an object), puts "msg_id": id first, returns the compact text (malloc'ed). */
int scd_mqtt_with_msg_id(const char *json, uint64_t id, char **ret)
{
    json_error_t jerr;
    json_t *in, *out;
    const char *key;
    json_t *val;
    char *text;

    if (!json || strlen(json) > SCD_MQTT_JSON_MAX)
        return json ? -EMSGSIZE : -EINVAL;
    in = json_loads(json, JSON_REJECT_DUPLICATES, &jerr);
    if (!in || !json_is_object(in)) {
        json_decref(in);
        return -EINVAL;
    }
    out = json_object();
    if (!out || json_object_set_new(out, "msg_id", json_integer((json_int_t)id)) < 0) {
        json_decref(in);
        json_decref(out);
        return -ENOMEM;
    }
    json_object_foreach(in, key, val)
    {
        if (strcmp(key, "msg_id") != 0 && json_object_set(out, key, val) < 0) {
            json_decref(in);
            json_decref(out);
            return -ENOMEM;
        }
    }
    text = json_dumps(out, JSON_COMPACT | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(15));
    json_decref(in);
    json_decref(out);
    if (!text)
        return -ENOMEM;
    *ret = text;
    return 0;
}
