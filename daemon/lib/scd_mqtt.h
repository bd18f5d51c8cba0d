/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_mqtt: the MQTT publisher (README.md, "MQTT topics and payloads"), over libmosquitto, with the
 * on-disk outbox.
 *
 * Topics, under base = params.base_topic (default "scourwatch/<bridge_id>"):
 *   <base>/status  retained, QoS 1: "online" published on every accepted CONNACK; the Last Will
 *                  is "offline" (retained, QoS 1), so the broker publishes it when the connection
 *                  dies without a DISCONNECT; scd_mqtt_shutdown() publishes "offline" itself,
 *                  waits for its PUBACK and then disconnects cleanly (which cancels the Will).
 *   <base>/window  QoS params.qos (1), not retained: one JSON object per window, through the
 *                  outbox (no loss, in order).
 *   <base>/alert   QoS params.qos, through the outbox, NOT retained: the event stream, one JSON
 *                  object per raised / updated / cleared event (scd_mqtt_publish_alert). It is
 *                  not retained because the newest event is not the alert state: with two
 *                  alerts active, a retained event shows only one of them (a warming "info"
 *                  event hid an active critical scour alert).
 *   <base>/alerts  QoS params.qos, RETAINED, through the outbox (in order with the window and
 *                  the events it follows, never lost): one JSON object listing every active
 *                  alert (scd_alerts.h: the document and the policy that builds it;
 *                  scd_mqtt_publish_alerts). Never an empty payload: no active alert is
 *                  {"active":[],...}, so JSON consumers always get an object. A late
 *                  subscriber reads the whole alert state from it.
 *                  Versions before this topic retained alert events on <base>/alert; the owner
 *                  removes such a leftover once, with scd_mqtt_clear_retained_alert (an empty
 *                  retained message: live subscribers of alert see one empty payload then).
 *   <base>/health  retained, QoS params.qos, NOT through the outbox: a snapshot where only the
 *                  newest matters. While disconnected only the newest one is kept (in memory) and
 *                  published on the next connect.
 *   <base>/cmd/#   subscribed (QoS 1). A command is delivered to params.on_cmd only when its name
 *                  (the topic after "<base>/cmd/") is 1..SCD_MQTT_CMD_NAME_MAX characters of
 *                  [A-Za-z0-9_-/], the message is not retained (a retained command would be
 *                  replayed at every reconnect), and the body is a JSON object (jansson, duplicate
 *                  keys rejected) of at most SCD_MQTT_CMD_MAX bytes. Everything else is counted in
 *                  stats.cmd_rejected and dropped, and so is a command that on_cmd refuses
 *                  (unknown, over a rate limit: it returns < 0). Access control is the
 *                  broker's: MQTT 3.1.1 does not say who published a message, so whether only
 *                  an operator can write <base>/cmd/# is for the broker's login and ACL to
 *                  ensure (etc/mosquitto/README.md); the owner decides whether to trust them.
 *
 * Payload ids: window, alert and alerts payloads must be JSON objects; the publisher adds a
 * first member "msg_id": <outbox record id> (strictly increasing; see scd_outbox.h) before
 * storing them, so the stored and the published bytes are the same and consumers can
 * de-duplicate after an at-least-once redelivery. A "msg_id" member given by the caller is
 * replaced.
 *
 * Session: fixed client id (default "scourd-<bridge_id>"), clean_session = false, so the broker
 * keeps the subscription and queues QoS 1 commands while the daemon is away, and the library
 * re-sends unacknowledged messages after a reconnect. Each outbox record is handed to libmosquitto
 * once per process (libmosquitto keeps QoS>0 messages across its reconnects); after a restart the
 * outbox hands every pending record again, oldest first. A record leaves the outbox when
 * on_publish reports its mid (PUBACK).
 *
 * Security (room for issue 6): username + password (first line of params.password_file, read at
 * scd_mqtt_new, so it can be a systemd credential, $CREDENTIALS_DIRECTORY/...), TLS with a CA
 * file or directory, optional client certificate and key; the broker's certificate is always
 * verified (no insecure mode).
 *
 * Event loop: no thread of libmosquitto's. The owner drives libmosquitto from its own loop
 * (sd-event in scourd, poll() in tests via scd_mqtt_run): after every call into this module, ask
 * scd_mqtt_io() for the socket and events to wait for (the socket changes at each reconnect:
 * ret_gen tells an epoll user to re-add it even if the number is reused), call scd_mqtt_handle_io()
 * when it is ready, and scd_mqtt_tick() no later than the number of ms it returned (keepalive
 * pings, reconnect timer, lazy outbox flush). All callbacks (on_cmd) run inside these calls, in the
 * owner's thread, so nothing here needs locks. Connection setup never blocks: a host name is looked
 * up in a thread of its own first (scd_resolve; at most connect_timeout_s, then a failure with
 * backoff), then mosquitto_connect_async gets the numeric address (plain) or, for TLS, which
 * needs the name for SNI and the certificate check, the name again (libmosquitto looks it up
 * once more, synchronously, just after the resolver answered).
 *
 * Reconnect: after a failed attempt, a refused CONNACK, a lost connection or a CONNACK not seen
 * within connect_timeout_s, the next attempt waits backoff = min(reconnect_min_s * 2^(k-1),
 * reconnect_max_s) seconds for the k-th consecutive failure (the exponential backoff of
 * mosquitto_reconnect_delay_set, applied by this module's own timer); a CONNACK resets k.
 *
 * Never logs (libmosquitto's log callback is not installed): events are reported through return
 * codes (0 or -errno; libmosquitto errors are mapped to errno values) and scd_mqtt_stats.
 */
#ifndef SCD_MQTT_H
#define SCD_MQTT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

struct scd_outbox;
struct scd_mqtt;

#define SCD_MQTT_CMD_MAX      4096u   /* bytes: longest command body accepted */
#define SCD_MQTT_CMD_NAME_MAX 64u     /* characters of a command name */
#define SCD_MQTT_JSON_MAX     262144u /* bytes (256 KiB): longest window/alert(s)/health JSON */

/* name: NUL-terminated command name ("rebaseline"); json: the NUL-terminated body (len bytes,
 * a valid JSON object). Returns 0 when the command was accepted (counted in cmd_accepted), < 0
 * (-errno) when it was refused (cmd_rejected). Called inside scd_mqtt_handle_io/run/tick; it
 * may call scd_mqtt_publish_*, not scd_mqtt_free or scd_mqtt_shutdown. */
typedef int (*scd_mqtt_cmd_fn)(void *userdata, const char *name, const char *json, size_t len);

struct scd_mqtt_params {
    const char *host;           /* broker address or name; default "localhost" */
    unsigned port;              /* 1..65535; default 1883 */
    const char *bridge_id;      /* [A-Za-z0-9_-], 1..63; default "bridge1" */
    const char *base_topic;     /* NULL or "" = "scourwatch/<bridge_id>"; no '+' '#', no
                                   leading or trailing '/' */
    const char *client_id;      /* NULL or "" = "scourd-<bridge_id>" */
    unsigned keepalive_s;       /* 5..3600; default 60 */
    int qos;                    /* window, alert(s), health; 0..2; default 1 (0 gives up no-loss:
                                   the record leaves the outbox once written to the socket) */
    const char *username;       /* NULL = anonymous */
    const char *password_file;  /* NULL = no password; needs username */
    bool tls;                   /* default false */
    const char *tls_ca_file;    /* CA certificate(s) (PEM); tls needs this or tls_ca_path */
    const char *tls_ca_path;    /* directory of hashed CA certificates; NULL = none */
    const char *tls_cert_file;  /* client certificate; with tls_key_file */
    const char *tls_key_file;   /* client key (unencrypted PEM) */
    unsigned reconnect_min_s;   /* 1..3600; default 1 */
    unsigned reconnect_max_s;   /* reconnect_min_s..3600; default 60 */
    unsigned connect_timeout_s; /* deadline of the name lookup, then of the CONNACK, 1..600; 30 */
    const char *ha_discovery_prefix; /* NULL or "" = none; else Home Assistant discovery under
                                        it, retained after each "online" (scd_mqtt_ha.h) */
    struct scd_outbox *outbox;       /* required; borrowed (outlives the scd_mqtt) */
    scd_mqtt_cmd_fn on_cmd;          /* NULL = commands are counted and dropped */
    void *userdata;                  /* for on_cmd */
};

enum scd_mqtt_conn_state {
    SCD_MQTT_DISCONNECTED, /* waiting for the reconnect timer, or for the broker's host-name
                              lookup (scd_resolve: in a thread, never blocking the loop) */
    SCD_MQTT_CONNECTING,   /* socket open, CONNACK not yet seen */
    SCD_MQTT_CONNECTED,    /* CONNACK accepted */
};

struct scd_mqtt_stats {
    enum scd_mqtt_conn_state state;
    bool connected;            /* state == SCD_MQTT_CONNECTED */
    uint64_t connects;         /* accepted CONNACKs */
    uint64_t connect_failures; /* attempts that failed, were refused or timed out */
    uint64_t disconnects;      /* established connections lost */
    int last_error;            /* -errno of the latest failure, 0 if none */
    int last_lookup_error;     /* getaddrinfo code (EAI_*, for gai_strerror) when the latest
                                  failure was the broker's host-name lookup, else 0 */
    int last_connack;          /* the broker's latest CONNACK code (0 = accepted, 5 = not
                                  authorised, ...), -1 before the first */
    unsigned backoff_s;        /* delay before the next attempt while disconnected */
    uint64_t published;        /* outbox records handed to libmosquitto */
    uint64_t acked;            /* outbox records acknowledged by the broker */
    uint64_t publish_errors;   /* records libmosquitto refused outright (too large, say):
                                  dropped from the outbox, or they would block the rest */
    uint64_t queued;           /* outbox records pending now */
    uint64_t last_handed_id;   /* highest outbox id handed to libmosquitto this process */
    uint64_t health_published; /* health messages handed to libmosquitto */
    uint64_t cmd_accepted;     /* commands on_cmd accepted (returned 0) */
    uint64_t cmd_rejected;     /* commands dropped (bad name, retained, bad body, too long) or
                                  refused by on_cmd (returned < 0) */
};

void scd_mqtt_params_default(struct scd_mqtt_params *p);

/* Validates params, reads the password file, creates the libmosquitto client (mosquitto_lib_init
 * once per process), sets the Will, TLS and credentials. Does not connect: the first
 * scd_mqtt_tick() does. 0; -EINVAL bad params; -errno of reading the password file; -ENOMEM. */
int scd_mqtt_new(const struct scd_mqtt_params *p, struct scd_mqtt **ret);

/* Destroys the client WITHOUT a DISCONNECT (the broker then publishes the Will): call
 * scd_mqtt_shutdown() first for a clean stop. Accepts NULL; returns NULL. Does not free the
 * outbox. */
struct scd_mqtt *scd_mqtt_free(struct scd_mqtt *m);

/* Window message: json must be a JSON object (<= SCD_MQTT_JSON_MAX bytes). It is stored in the
 * outbox with its "msg_id" (durable when this returns, unless the disk refused it: then it waits
 * in the outbox's memory, see scd_outbox.h, and is handed out once written) and handed to
 * libmosquitto now if connected, otherwise at the next connect. *ret_id (may be NULL) = its
 * msg_id. 0 or a positive count of old outbox records dropped for room (see scd_outbox.h);
 * -EINVAL not a JSON object; -EMSGSIZE; -errno of the outbox. */
int scd_mqtt_publish_window(struct scd_mqtt *m, const char *json, uint64_t *ret_id);

/* Alert event (raised / updated / cleared) on <base>/alert, not retained. Same returns as
 * scd_mqtt_publish_window. */
int scd_mqtt_publish_alert(struct scd_mqtt *m, const char *json, uint64_t *ret_id);

/* The active-alerts document (scd_alerts_document) on <base>/alerts, retained, through the
 * outbox. Same returns as scd_mqtt_publish_window. */
int scd_mqtt_publish_alerts(struct scd_mqtt *m, const char *json, uint64_t *ret_id);

/* Empty retained message on <base>/alert, through the outbox (ordered after the records before
 * it): removes a retained alert event left by an older version. */
int scd_mqtt_clear_retained_alert(struct scd_mqtt *m);

enum scd_mqtt_kind {
    SCD_MQTT_WINDOW,      /* as scd_mqtt_publish_window */
    SCD_MQTT_ALERT,       /* as scd_mqtt_publish_alert */
    SCD_MQTT_ALERTS,      /* as scd_mqtt_publish_alerts */
    SCD_MQTT_ALERT_CLEAR, /* as scd_mqtt_clear_retained_alert (json NULL) */
};

/* The same, with the msg_id chosen by the caller (scd_outbox_slot_id: a window decided again
 * after a crash gets the msg_id it had): id >= scd_outbox_next_id(). -EALREADY when id is below
 * it: that record (or a later one) is stored already, nothing is done. */
int scd_mqtt_publish_id(struct scd_mqtt *m, enum scd_mqtt_kind kind, const char *json, uint64_t id);

/* Health snapshot (a JSON object, sent as given, no msg_id): published now if connected, else
 * kept (replacing an older one) until the next connect. 0, -EINVAL, -EMSGSIZE, -ENOMEM. */
int scd_mqtt_publish_health(struct scd_mqtt *m, const char *json);

/* Event-loop interface (see above). ret_events: POLLIN, | POLLOUT when libmosquitto has bytes
 * to write. ret_fd = -1 (and ret_events 0) while there is no socket. */
void scd_mqtt_io(const struct scd_mqtt *m, int *ret_fd, short *ret_events, uint64_t *ret_gen);
/* revents: what poll/epoll reported for the socket (POLLIN, POLLOUT, POLLERR, POLLHUP). A lost
 * connection is not an error of this call: it schedules a reconnect and returns 0. */
int scd_mqtt_handle_io(struct scd_mqtt *m, short revents);
/* Timers: connects when the reconnect time has come, checks the CONNACK deadline, sends
 * keepalive pings (mosquitto_loop_misc), flushes the outbox about once a second, and while
 * connecting gives a TLS handshake a chance to write (scd_mqtt_io does not ask for POLLOUT then,
 * to spare the loop a spin). Returns the ms until it wants to be called again (1..1000; 100
 * while connecting). */
int scd_mqtt_tick(struct scd_mqtt *m);
/* Convenience loop for tests and simple programs: poll()s the socket for up to timeout_ms (0 =
 * do not wait), then handle_io and tick. 0 or -errno of poll. */
int scd_mqtt_run(struct scd_mqtt *m, int timeout_ms);

/* Runs the loop (scd_mqtt_run) until every outbox record is acknowledged, for at most
 * timeout_ms: for a clean stop that reports the truth (a health message with outbox_pending 0)
 * before scd_mqtt_shutdown. 0 when nothing is pending; -ENOTCONN when not connected (nothing can
 * be acknowledged; returns at once); -ETIMEDOUT. */
int scd_mqtt_settle(struct scd_mqtt *m, int timeout_ms);

/* Clean stop: if connected, publishes "offline" (retained) on status, runs the loop until its
 * PUBACK or timeout_ms, then DISCONNECTs and flushes the outbox. Pending outbox records stay on
 * disk for the next start. 0; -ENOTCONN if it was not connected (nothing published: the Will,
 * if a connection existed, has said "offline"); -ETIMEDOUT if the PUBACK did not come (the
 * DISCONNECT is still sent). */
int scd_mqtt_shutdown(struct scd_mqtt *m, int timeout_ms);

void scd_mqtt_get_stats(const struct scd_mqtt *m, struct scd_mqtt_stats *ret);
const char *scd_mqtt_base_topic(const struct scd_mqtt *m);

/* Backoff before the next attempt after `failures` (>= 1) consecutive failures:
 * min(min_s * 2^(failures-1), max_s), s. */
unsigned scd_mqtt_backoff_s(unsigned min_s, unsigned max_s, unsigned failures);

#endif
