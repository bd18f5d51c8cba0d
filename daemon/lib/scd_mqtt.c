/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_mqtt: libmosquitto client driven from the owner's event loop, publishing through the outbox
 * (see scd_mqtt.h for topics, session, security and loop contract). */
#include "daemon/lib/scd_mqtt.h"

#include <errno.h>
#include <jansson.h>
#include <mosquitto.h>
#include <netdb.h>
#include <poll.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "daemon/lib/scd_mqtt_ha.h"
#include "daemon/lib/scd_mqtt_util.h"
#include "daemon/lib/scd_outbox.h"
#include "daemon/lib/scd_resolve.h"

/* Outbox records handed to libmosquitto and not yet acknowledged, at most. Bounds the copy that
 * libmosquitto keeps (the outbox itself may hold months of windows) and the mid table. */
#define HANDOVER_MAX   64
#define PASSWORD_MAX   SCD_MQTT_PASSWORD_MAX
#define FLUSH_EVERY_MS 1000
#define LOOKUP_POLL_MS 20 /* how often a running host-name lookup is asked for its answer */

struct inflight {
    int mid;
    uint64_t id;
};

struct scd_mqtt {
    struct mosquitto *mosq;
    struct scd_outbox *ob;
    char *host, *base, *client_id;
    char *t_status, *t_window, *t_alert, *t_alerts, *t_health, *t_cmd_sub;
    char *ha_topic[SCD_MQTT_HA_N], *ha_json[SCD_MQTT_HA_N]; /* NULL: no HA discovery */
    size_t cmd_prefix_len;                                  /* strlen("<base>/cmd/") */
    unsigned port, keepalive_s, reconnect_min_s, reconnect_max_s, connect_timeout_s;
    int qos;
    scd_mqtt_cmd_fn on_cmd;
    void *userdata;

    enum scd_mqtt_conn_state state;
    unsigned failures;        /* consecutive failed attempts or lost connections */
    uint64_t next_attempt_ms; /* CLOCK_MONOTONIC */
    uint64_t connect_deadline_ms;
    uint64_t last_flush_ms;
    uint64_t gen;
    bool shutting_down;
    bool post_connect; /* CONNACK seen, post_connect() not yet run */
    bool tls;
    bool kicked;                 /* this attempt's socket has had a writable event */
    struct scd_resolve *lookup;  /* the broker's name being looked up (state DISCONNECTED) */
    uint64_t lookup_deadline_ms; /* connect_timeout_s after the lookup began */

    struct inflight inflight[HANDOVER_MAX];
    size_t n_inflight;
    uint64_t last_handed_id;

    char *health; /* newest health JSON not yet handed to libmosquitto, or NULL */
    int offline_mid;
    bool offline_acked;

    struct scd_mqtt_stats st;
};

static pthread_once_t lib_once = PTHREAD_ONCE_INIT;
static int lib_rc;

static void lib_init(void)
{
    lib_rc = mosquitto_lib_init();
}

static uint64_t mono_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u;
}

void scd_mqtt_params_default(struct scd_mqtt_params *p)
{
    memset(p, 0, sizeof(*p));
    p->host = "localhost";
    p->port = 1883;
    p->bridge_id = "bridge1";
    p->keepalive_s = 60;
    p->qos = 1;
    p->reconnect_min_s = 1;
    p->reconnect_max_s = 60;
    p->connect_timeout_s = 30;
}

/* ---- handing outbox records to libmosquitto ---------------------------------------------- */

/* Did mosquitto_publish keep the message (and will it send it, now or after a reconnect)?
 * For QoS > 0 libmosquitto queues the message before trying to send it, so errors of the sending
 * itself (no connection, connection lost, errno) leave it queued; only argument errors and
 * memory failures come before the queueing. */
static bool publish_kept(int rc)
{
    switch (rc) {
    case MOSQ_ERR_SUCCESS:
    case MOSQ_ERR_NO_CONN:
    case MOSQ_ERR_CONN_LOST:
    case MOSQ_ERR_ERRNO:
        return true;
    default:
        return false;
    }
}

static void handover(struct scd_mqtt *m)
{
    struct scd_outbox_rec rec;

    while (m->state == SCD_MQTT_CONNECTED && m->n_inflight < HANDOVER_MAX &&
           scd_outbox_next_after(m->ob, m->last_handed_id, &rec) == 0) {
        int mid = 0, rc;
        rc = mosquitto_publish(m->mosq, &mid, rec.topic, (int)rec.len, rec.payload, rec.qos,
                               rec.retain);
        if (rc == MOSQ_ERR_NOMEM) {
            m->st.last_error = -ENOMEM;
            break; /* try again at the next tick */
        }
        m->last_handed_id = rec.id;
        if (!publish_kept(rc)) {
            /* Cannot be sent at all (e.g. larger than the broker accepts): holding it would
             * block every later message forever, so it is dropped and counted. */
            m->st.publish_errors++;
            m->st.last_error = scd_mqtt_errno(rc, errno);
            (void)scd_outbox_ack(m->ob, rec.id);
            continue;
        }
        m->inflight[m->n_inflight++] = (struct inflight){mid, rec.id};
        m->st.published++; /* QoS 0: on_publish fires once written, and that is the ack */
    }
    m->st.last_handed_id = m->last_handed_id;
}

static void publish_health(struct scd_mqtt *m)
{
    int rc;

    if (!m->health || m->state != SCD_MQTT_CONNECTED)
        return;
    rc = mosquitto_publish(m->mosq, NULL, m->t_health, (int)strlen(m->health), m->health, m->qos,
                           true);
    if (publish_kept(rc)) {
        m->st.health_published++;
        free(m->health);
        m->health = NULL;
    }
}

/* ---- libmosquitto callbacks (run inside mosquitto_loop_read/write/misc, our thread) ------- */

static void schedule_retry(struct scd_mqtt *m, int err)
{
    m->state = SCD_MQTT_DISCONNECTED;
    m->gen++;
    if (m->failures < 64)
        m->failures++;
    m->st.backoff_s = scd_mqtt_backoff_s(m->reconnect_min_s, m->reconnect_max_s, m->failures);
    m->next_attempt_ms = mono_ms() + (uint64_t)m->st.backoff_s * 1000u;
    if (err)
        m->st.last_error = err;
    m->st.last_lookup_error = 0; /* a failed lookup sets it after this */
}

static void on_connect(struct mosquitto *mosq, void *ud, int rc)
{
    struct scd_mqtt *m = ud;

    (void)mosq;
    m->st.last_connack = rc;
    if (rc != 0) /* refused: libmosquitto closes the socket and calls on_disconnect */
        return;
    m->state = SCD_MQTT_CONNECTED;
    m->failures = 0;
    m->st.backoff_s = 0;
    m->st.connects++;
    /* The rest waits until mosquitto_loop_read returns: libmosquitto re-sends the messages left
     * unacknowledged by the previous connection only after this callback (message__retry_check),
     * and they must go out before any newer record to keep the order. */
    m->post_connect = true;
}

/* After a CONNACK: the subscription (re-made even though the persistent session keeps it, in
 * case the broker lost the session), "online", the pending records, then health. */
static void post_connect(struct scd_mqtt *m)
{
    m->post_connect = false;
    (void)mosquitto_subscribe(m->mosq, NULL, m->t_cmd_sub, 1);
    (void)mosquitto_publish(m->mosq, NULL, m->t_status, 6, "online", 1, true);
    for (size_t i = 0; i < SCD_MQTT_HA_N && m->ha_topic[i]; i++) /* Home Assistant discovery */
        (void)mosquitto_publish(m->mosq, NULL, m->ha_topic[i], (int)strlen(m->ha_json[i]),
                                m->ha_json[i], 1, true);
    handover(m);
    publish_health(m);
}

static void on_disconnect(struct mosquitto *mosq, void *ud, int rc)
{
    struct scd_mqtt *m = ud;

    (void)mosq;
    if (m->shutting_down) {
        m->state = SCD_MQTT_DISCONNECTED;
        m->gen++;
        return;
    }
    if (m->state == SCD_MQTT_CONNECTED)
        m->st.disconnects++;
    else
        m->st.connect_failures++;
    schedule_retry(m, rc ? scd_mqtt_errno(rc, errno) : -ECONNRESET);
}

static void on_publish(struct mosquitto *mosq, void *ud, int mid)
{
    struct scd_mqtt *m = ud;

    (void)mosq;
    if (mid == m->offline_mid) {
        m->offline_acked = true;
        return;
    }
    for (size_t i = 0; i < m->n_inflight; i++) {
        if (m->inflight[i].mid != mid)
            continue;
        if (scd_outbox_ack(m->ob, m->inflight[i].id) == 0)
            m->st.acked++;
        m->inflight[i] = m->inflight[--m->n_inflight];
        handover(m); /* room for the next one */
        return;
    }
    /* status "online" or health: nothing to do */
}

static void on_message(struct mosquitto *mosq, void *ud, const struct mosquitto_message *msg)
{
    struct scd_mqtt *m = ud;
    json_error_t jerr;
    json_t *j;
    char *body;
    const char *name;

    (void)mosq;
    if (!msg->topic || strncmp(msg->topic, m->t_cmd_sub, m->cmd_prefix_len) != 0)
        goto reject;
    name = msg->topic + m->cmd_prefix_len;
    if (!scd_mqtt_cmd_name_ok(name) || msg->retain || msg->payloadlen <= 0 ||
        (size_t)msg->payloadlen > SCD_MQTT_CMD_MAX)
        goto reject;
    j = json_loadb(msg->payload, (size_t)msg->payloadlen, JSON_REJECT_DUPLICATES, &jerr);
    if (!j || !json_is_object(j)) {
        json_decref(j);
        goto reject;
    }
    json_decref(j);
    if (!m->on_cmd)
        goto reject;
    body = malloc((size_t)msg->payloadlen + 1);
    if (!body)
        goto reject;
    memcpy(body, msg->payload, (size_t)msg->payloadlen);
    body[msg->payloadlen] = '\0';
    int r = m->on_cmd(m->userdata, name, body, (size_t)msg->payloadlen);
    free(body);
    if (r < 0)
        goto reject;
    m->st.cmd_accepted++;
    return;
reject:
    m->st.cmd_rejected++;
}

/* ---- construction ------------------------------------------------------------------------ */

static int setup_client(struct scd_mqtt *m, const struct scd_mqtt_params *p)
{
    char password[PASSWORD_MAX + 1];
    int rc, r;

    m->mosq = mosquitto_new(m->client_id, false, m);
    if (!m->mosq)
        return errno == EINVAL ? -EINVAL : -ENOMEM;
    mosquitto_connect_callback_set(m->mosq, on_connect);
    mosquitto_disconnect_callback_set(m->mosq, on_disconnect);
    mosquitto_publish_callback_set(m->mosq, on_publish);
    mosquitto_message_callback_set(m->mosq, on_message);
    /* Only used by libmosquitto's own loops; this module applies the same rule itself. */
    mosquitto_reconnect_delay_set(m->mosq, m->reconnect_min_s, m->reconnect_max_s, true);
    rc = mosquitto_will_set(m->mosq, m->t_status, 7, "offline", 1, true);
    if (rc)
        return scd_mqtt_errno(rc, errno);
    if (p->username && *p->username) {
        password[0] = '\0';
        if (p->password_file && *p->password_file) {
            r = scd_mqtt_read_password(p->password_file, password, sizeof(password));
            if (r < 0)
                return r;
        }
        rc = mosquitto_username_pw_set(m->mosq, p->username,
                                       p->password_file && *p->password_file ? password : NULL);
        explicit_bzero(password, sizeof(password));
        if (rc)
            return scd_mqtt_errno(rc, errno);
    }
    if (p->tls) {
        rc = mosquitto_tls_set(m->mosq, p->tls_ca_file, p->tls_ca_path, p->tls_cert_file,
                               p->tls_key_file, NULL);
        if (rc)
            return rc == MOSQ_ERR_INVAL ? -EINVAL : scd_mqtt_errno(rc, errno);
        rc = mosquitto_tls_opts_set(m->mosq, 1 /* SSL_VERIFY_PEER */, NULL, NULL);
        if (rc == 0)
            rc = mosquitto_tls_insecure_set(m->mosq, false);
        if (rc)
            return scd_mqtt_errno(rc, errno);
    }
    return 0;
}

int scd_mqtt_new(const struct scd_mqtt_params *p, struct scd_mqtt **ret)
{
    struct scd_mqtt *m;
    int r;

    if (!p || !ret || !p->outbox || !p->host || !*p->host || p->port < 1 || p->port > 65535 ||
        !scd_mqtt_bridge_id_ok(p->bridge_id) || p->keepalive_s < 5 || p->keepalive_s > 3600 ||
        p->qos < 0 || p->qos > 2 || p->reconnect_min_s < 1 || p->reconnect_min_s > 3600 ||
        p->reconnect_max_s < p->reconnect_min_s || p->reconnect_max_s > 3600 ||
        p->connect_timeout_s < 1 || p->connect_timeout_s > 600)
        return -EINVAL;
    if (p->password_file && *p->password_file && !(p->username && *p->username))
        return -EINVAL;
    if (p->tls && !(p->tls_ca_file && *p->tls_ca_file) && !(p->tls_ca_path && *p->tls_ca_path))
        return -EINVAL;
    if (p->tls &&
        !(p->tls_cert_file && *p->tls_cert_file) != !(p->tls_key_file && *p->tls_key_file))
        return -EINVAL;
    pthread_once(&lib_once, lib_init);
    if (lib_rc != MOSQ_ERR_SUCCESS)
        return -EIO;
    m = calloc(1, sizeof(*m));
    if (!m)
        return -ENOMEM;
    m->ob = p->outbox;
    m->port = p->port;
    m->keepalive_s = p->keepalive_s;
    m->reconnect_min_s = p->reconnect_min_s;
    m->reconnect_max_s = p->reconnect_max_s;
    m->connect_timeout_s = p->connect_timeout_s;
    m->qos = p->qos;
    m->tls = p->tls;
    m->on_cmd = p->on_cmd;
    m->userdata = p->userdata;
    m->offline_mid = -1;
    m->st.last_connack = -1;
    m->host = strdup(p->host);
    char def_base[SCD_MQTT_BRIDGE_ID_MAX + sizeof(SCD_MQTT_TOPIC_PREFIX) + 1];
    char def_client[SCD_MQTT_ID_MAX + 1];
    scd_mqtt_default_base(p->bridge_id, def_base, sizeof(def_base));
    scd_mqtt_default_client_id(p->bridge_id, def_client, sizeof(def_client));
    m->base = strdup(p->base_topic && *p->base_topic ? p->base_topic : def_base);
    m->client_id = strdup(p->client_id && *p->client_id ? p->client_id : def_client);
    if (!m->host || !m->base || !m->client_id) {
        r = -ENOMEM;
        goto fail;
    }
    if (!scd_mqtt_base_ok(m->base) || !scd_mqtt_id_ok(m->client_id)) {
        r = -EINVAL;
        goto fail;
    }
    m->t_status = scd_mqtt_join(m->base, "/status");
    m->t_window = scd_mqtt_join(m->base, "/window");
    m->t_alert = scd_mqtt_join(m->base, "/alert");
    m->t_alerts = scd_mqtt_join(m->base, "/alerts");
    m->t_health = scd_mqtt_join(m->base, "/health");
    m->t_cmd_sub = scd_mqtt_join(m->base, "/cmd/#");
    if (!m->t_status || !m->t_window || !m->t_alert || !m->t_alerts || !m->t_health ||
        !m->t_cmd_sub) {
        r = -ENOMEM;
        goto fail;
    }
    m->cmd_prefix_len = strlen(m->t_cmd_sub) - 1; /* "<base>/cmd/" */
    if (p->ha_discovery_prefix && *p->ha_discovery_prefix) {
        if (!scd_mqtt_base_ok(p->ha_discovery_prefix)) {
            r = -EINVAL;
            goto fail;
        }
        for (unsigned i = 0; i < SCD_MQTT_HA_N; i++) {
            r = scd_mqtt_ha_message(p->ha_discovery_prefix, p->bridge_id, m->base, i,
                                    &m->ha_topic[i], &m->ha_json[i]);
            if (r < 0)
                goto fail;
        }
    }
    r = setup_client(m, p);
    if (r < 0)
        goto fail;
    m->state = SCD_MQTT_DISCONNECTED;
    m->next_attempt_ms = 0; /* the first tick connects */
    m->last_flush_ms = mono_ms();
    *ret = m;
    return 0;
fail:
    scd_mqtt_free(m);
    return r;
}

struct scd_mqtt *scd_mqtt_free(struct scd_mqtt *m)
{
    if (!m)
        return NULL;
    if (m->mosq)
        mosquitto_destroy(m->mosq); /* closes the socket without DISCONNECT: the Will fires */
    scd_resolve_abandon(m->lookup);
    free(m->host);
    free(m->base);
    free(m->client_id);
    free(m->t_status);
    free(m->t_window);
    free(m->t_alert);
    free(m->t_alerts);
    free(m->t_health);
    free(m->t_cmd_sub);
    for (size_t i = 0; i < SCD_MQTT_HA_N; i++) {
        free(m->ha_topic[i]);
        free(m->ha_json[i]);
    }
    free(m->health);
    free(m);
    return NULL;
}

/* ---- publishing -------------------------------------------------------------------------- */

/* id 0: the outbox's next id */
static int publish_record(struct scd_mqtt *m, const char *topic, const char *json, bool retain,
                          uint64_t id, uint64_t *ret_id)
{
    char *text = NULL;
    size_t len = 0;
    int r;

    if (id == 0)
        id = scd_outbox_next_id(m->ob);
    else if (id < scd_outbox_next_id(m->ob))
        return -EALREADY;
    if (json) {
        r = scd_mqtt_with_msg_id(json, id, &text);
        if (r < 0)
            return r;
        len = strlen(text);
    }
    r = scd_outbox_append(m->ob, id, topic, text, len, retain, m->qos);
    free(text);
    if (r < 0)
        return r;
    if (ret_id)
        *ret_id = id;
    handover(m);
    return r; /* records dropped for room, normally 0 */
}

int scd_mqtt_publish_window(struct scd_mqtt *m, const char *json, uint64_t *ret_id)
{
    if (!m || !json)
        return -EINVAL;
    return publish_record(m, m->t_window, json, false, 0, ret_id);
}

int scd_mqtt_publish_alert(struct scd_mqtt *m, const char *json, uint64_t *ret_id)
{
    if (!m || !json)
        return -EINVAL;
    return publish_record(m, m->t_alert, json, false, 0, ret_id);
}

int scd_mqtt_publish_alerts(struct scd_mqtt *m, const char *json, uint64_t *ret_id)
{
    if (!m || !json)
        return -EINVAL;
    return publish_record(m, m->t_alerts, json, true, 0, ret_id);
}

int scd_mqtt_clear_retained_alert(struct scd_mqtt *m)
{
    if (!m)
        return -EINVAL;
    return publish_record(m, m->t_alert, NULL, true, 0, NULL);
}

int scd_mqtt_publish_id(struct scd_mqtt *m, enum scd_mqtt_kind kind, const char *json, uint64_t id)
{
    if (!m || id == 0 || (!json && kind != SCD_MQTT_ALERT_CLEAR))
        return -EINVAL;
    switch (kind) {
    case SCD_MQTT_WINDOW:
        return publish_record(m, m->t_window, json, false, id, NULL);
    case SCD_MQTT_ALERT:
        return publish_record(m, m->t_alert, json, false, id, NULL);
    case SCD_MQTT_ALERTS:
        return publish_record(m, m->t_alerts, json, true, id, NULL);
    case SCD_MQTT_ALERT_CLEAR:
        return publish_record(m, m->t_alert, NULL, true, id, NULL);
    }
    return -EINVAL;
}

int scd_mqtt_publish_health(struct scd_mqtt *m, const char *json)
{
    json_error_t jerr;
    json_t *j;
    char *copy;

    if (!m || !json)
        return -EINVAL;
    if (strlen(json) > SCD_MQTT_JSON_MAX)
        return -EMSGSIZE;
    j = json_loads(json, JSON_REJECT_DUPLICATES, &jerr);
    if (!j || !json_is_object(j)) {
        json_decref(j);
        return -EINVAL;
    }
    json_decref(j);
    copy = strdup(json);
    if (!copy)
        return -ENOMEM;
    free(m->health);
    m->health = copy;
    publish_health(m);
    return 0;
}

/* ---- event loop -------------------------------------------------------------------------- */

void scd_mqtt_io(const struct scd_mqtt *m, int *ret_fd, short *ret_events, uint64_t *ret_gen)
{
    int fd = m->state == SCD_MQTT_DISCONNECTED ? -1 : mosquitto_socket(m->mosq);
    bool want_write = fd >= 0 && mosquitto_want_write(m->mosq);

    /* During a TLS handshake the CONNECT packet waits in the queue, so libmosquitto "wants to
     * write" all along although only the handshake can move: asking for POLLOUT would make the
     * owner's loop spin until the server answers. After the first writable event (TCP connected,
     * ClientHello sent) the handshake is driven by reads, and by the tick every 100 ms. */
    if (m->tls && m->state == SCD_MQTT_CONNECTING && m->kicked)
        want_write = false;
    if (ret_fd)
        *ret_fd = fd;
    if (ret_events)
        *ret_events = fd < 0 ? 0 : (short)(POLLIN | (want_write ? POLLOUT : 0));
    if (ret_gen)
        *ret_gen = m->gen;
}

/* A failure that libmosquitto reported only through a return code (a failed TLS handshake
 * closes the socket without on_disconnect): count it and schedule the next attempt. */
static void io_failed(struct scd_mqtt *m, int rc, int sys_errno)
{
    if (rc == MOSQ_ERR_SUCCESS || m->state == SCD_MQTT_DISCONNECTED)
        return; /* fine, or on_disconnect has done it */
    if (m->state == SCD_MQTT_CONNECTED)
        m->st.disconnects++;
    else
        m->st.connect_failures++;
    schedule_retry(m, scd_mqtt_errno(rc, sys_errno)); /* the next attempt closes the old socket */
}

int scd_mqtt_handle_io(struct scd_mqtt *m, short revents)
{
    int rc;

    if (!m)
        return -EINVAL;
    if (m->state == SCD_MQTT_DISCONNECTED || mosquitto_socket(m->mosq) < 0)
        return 0;
    /* While connecting, writability also goes to mosquitto_loop_read: that is where libmosquitto
     * advances a TLS handshake (as its own loop does on a writable socket). For a plain socket
     * it reads nothing (EAGAIN) and costs nothing. */
    if ((revents & (POLLIN | POLLERR | POLLHUP)) ||
        (m->state == SCD_MQTT_CONNECTING && (revents & POLLOUT))) {
        if (m->state == SCD_MQTT_CONNECTING && (revents & POLLOUT))
            m->kicked = true;
        errno = 0;
        rc = mosquitto_loop_read(m->mosq, 1);
        io_failed(m, rc, errno);
    }
    if (m->post_connect && m->state == SCD_MQTT_CONNECTED)
        post_connect(m);
    /* Writing is tried whenever there is something to write, not only on POLLOUT: callbacks
     * queue packets without writing them, and a non-blocking write costs nothing. */
    if (m->state != SCD_MQTT_DISCONNECTED && mosquitto_socket(m->mosq) >= 0 &&
        ((revents & POLLOUT) || mosquitto_want_write(m->mosq))) {
        errno = 0;
        rc = mosquitto_loop_write(m->mosq, 1);
        io_failed(m, rc, errno);
    }
    return 0;
}

static void connect_to(struct scd_mqtt *m, uint64_t now, const char *addr)
{
    int rc;

    errno = 0;
    rc = mosquitto_connect_async(m->mosq, addr, (int)m->port, (int)m->keepalive_s);
    if (rc != MOSQ_ERR_SUCCESS) {
        m->st.connect_failures++;
        schedule_retry(m, scd_mqtt_errno(rc, errno));
        return;
    }
    m->state = SCD_MQTT_CONNECTING;
    m->kicked = false;
    m->gen++;
    m->connect_deadline_ms = now + (uint64_t)m->connect_timeout_s * 1000u;
}

static void lookup_failed(struct scd_mqtt *m, int err, int gai)
{
    m->lookup = scd_resolve_abandon(m->lookup);
    m->st.connect_failures++;
    schedule_retry(m, err);
    m->st.last_lookup_error = gai;
}

/* The lookup begun by attempt(): still running (wait, up to connect_timeout_s), failed (retry
 * with backoff), or done: connect. A plain connection goes to the numeric address (libmosquitto
 * would look the name up again, blocking), a different one of the answer's addresses after each
 * failure; TLS needs the name itself (SNI, certificate check), so libmosquitto gets the name and
 * looks it up once more, with the resolver's answer fresh. */
static void lookup_step(struct scd_mqtt *m, uint64_t now)
{
    char addr[SCD_RESOLVE_ADDR_MAX];
    size_t n = 0;
    int gai = 0, rc = scd_resolve_poll(m->lookup, &n, &gai);

    if (rc == -EINPROGRESS) {
        if (now >= m->lookup_deadline_ms)
            lookup_failed(m, -ETIMEDOUT, EAI_AGAIN);
        return;
    }
    if (rc < 0) {
        lookup_failed(m, rc, gai);
        return;
    }
    snprintf(addr, sizeof(addr), "%s", scd_resolve_addr(m->lookup, m->failures % n));
    m->lookup = scd_resolve_abandon(m->lookup);
    connect_to(m, now, m->tls ? m->host : addr);
}

static void attempt(struct scd_mqtt *m, uint64_t now)
{
    int r;

    if (scd_resolve_is_numeric(m->host)) {
        connect_to(m, now, m->host);
        return;
    }
    r = scd_resolve_start(m->host, &m->lookup);
    if (r < 0) { /* m->lookup stays NULL */
        lookup_failed(m, r, 0);
        return;
    }
    m->lookup_deadline_ms = now + (uint64_t)m->connect_timeout_s * 1000u;
    lookup_step(m, now);
}

int scd_mqtt_tick(struct scd_mqtt *m)
{
    uint64_t now = mono_ms(), wait = FLUSH_EVERY_MS;

    if (!m)
        return -EINVAL;
    switch (m->state) {
    case SCD_MQTT_DISCONNECTED:
        if (m->lookup && m->shutting_down)
            m->lookup = scd_resolve_abandon(m->lookup);
        else if (m->lookup)
            lookup_step(m, now);
        else if (!m->shutting_down && now >= m->next_attempt_ms)
            attempt(m, now);
        break;
    case SCD_MQTT_CONNECTING:
        if (now >= m->connect_deadline_ms) {
            m->st.connect_failures++;
            schedule_retry(m, -ETIMEDOUT); /* the next attempt closes the old socket */
        } else {
            (void)scd_mqtt_handle_io(m, POLLOUT); /* moves a TLS handshake that waits to write */
        }
        break;
    case SCD_MQTT_CONNECTED:
        (void)mosquitto_loop_misc(m->mosq); /* keepalive; a dead peer -> on_disconnect */
        handover(m);                        /* after a NOMEM, or a record appended elsewhere */
        break;
    }
    if (now - m->last_flush_ms >= FLUSH_EVERY_MS) {
        m->last_flush_ms = now;
        (void)scd_outbox_flush(m->ob);
    }
    if (m->lookup) {
        wait = LOOKUP_POLL_MS;
    } else if (m->state == SCD_MQTT_DISCONNECTED && !m->shutting_down) {
        uint64_t until = m->next_attempt_ms > now ? m->next_attempt_ms - now : 1;
        if (until < wait)
            wait = until;
    } else if (m->state == SCD_MQTT_CONNECTING) {
        wait = 100; /* the handshake kick above; the deadline check */
        if (m->connect_deadline_ms > now && m->connect_deadline_ms - now < wait)
            wait = m->connect_deadline_ms - now;
    }
    return wait < 1 ? 1 : (int)wait;
}

int scd_mqtt_run(struct scd_mqtt *m, int timeout_ms)
{
    struct pollfd pfd = {.fd = -1};
    int n;

    if (!m)
        return -EINVAL;
    scd_mqtt_io(m, &pfd.fd, &pfd.events, NULL);
    n = poll(&pfd, pfd.fd >= 0 ? 1 : 0, timeout_ms);
    if (n < 0 && errno != EINTR)
        return -errno;
    if (n > 0)
        (void)scd_mqtt_handle_io(m, pfd.revents);
    (void)scd_mqtt_tick(m);
    return 0;
}

int scd_mqtt_settle(struct scd_mqtt *m, int timeout_ms)
{
    uint64_t deadline;

    if (!m)
        return -EINVAL;
    deadline = mono_ms() + (uint64_t)(timeout_ms > 0 ? timeout_ms : 0);
    while (scd_outbox_pending(m->ob) > 0) {
        uint64_t now = mono_ms();
        if (m->state != SCD_MQTT_CONNECTED)
            return -ENOTCONN;
        if (now >= deadline)
            return -ETIMEDOUT;
        scd_mqtt_run(m, (int)(deadline - now < 100 ? deadline - now : 100));
    }
    return 0;
}

int scd_mqtt_shutdown(struct scd_mqtt *m, int timeout_ms)
{
    uint64_t deadline;
    int rc, r = 0;

    if (!m)
        return -EINVAL;
    if (m->state != SCD_MQTT_CONNECTED) {
        m->shutting_down = true;
        m->lookup = scd_resolve_abandon(m->lookup);
        (void)scd_outbox_flush(m->ob);
        return -ENOTCONN;
    }
    deadline = mono_ms() + (uint64_t)(timeout_ms > 0 ? timeout_ms : 0);
    m->offline_acked = false;
    rc = mosquitto_publish(m->mosq, &m->offline_mid, m->t_status, 7, "offline", 1, true);
    if (rc == MOSQ_ERR_SUCCESS) {
        while (!m->offline_acked && m->state == SCD_MQTT_CONNECTED) {
            uint64_t now = mono_ms();
            if (now >= deadline)
                break;
            scd_mqtt_run(m, (int)(deadline - now < 100 ? deadline - now : 100));
        }
    }
    if (!m->offline_acked)
        r = -ETIMEDOUT;
    m->shutting_down = true;
    if (m->state == SCD_MQTT_CONNECTED) {
        (void)mosquitto_disconnect(m->mosq);
        /* Write the DISCONNECT out; libmosquitto closes the socket once it is sent. */
        for (int i = 0; i < 20 && mosquitto_socket(m->mosq) >= 0 && mosquitto_want_write(m->mosq);
             i++) {
            struct pollfd pfd = {.fd = mosquitto_socket(m->mosq), .events = POLLOUT};
            if (poll(&pfd, 1, 50) > 0)
                (void)mosquitto_loop_write(m->mosq, 1);
        }
        m->state = SCD_MQTT_DISCONNECTED;
        m->gen++;
    }
    (void)scd_outbox_flush(m->ob);
    return r;
}

void scd_mqtt_get_stats(const struct scd_mqtt *m, struct scd_mqtt_stats *ret)
{
    *ret = m->st;
    ret->state = m->state;
    ret->connected = m->state == SCD_MQTT_CONNECTED;
    ret->queued = scd_outbox_pending(m->ob);
    ret->last_handed_id = m->last_handed_id;
}

const char *scd_mqtt_base_topic(const struct scd_mqtt *m)
{
    return m->base;
}
