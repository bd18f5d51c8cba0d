/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Tests of the MQTT publisher (daemon/lib/scd_mqtt.h) against a REAL mosquitto broker started by
 * this test on a free loopback port (listener 127.0.0.1 only, anonymous, persistence on), with
 * libmosquitto subscribers in this process and publishers killed with SIGKILL in forked children.
 *
 * Expectations are exact: message counts, order, the set of ids after de-duplication by
 * "msg_id", retained flags, topic and payload bytes. The only timing figures are deadlines
 * (seconds, generous: loopback delivery takes milliseconds); a deadline that passes is a
 * failure, never a pass.
 *
 * The broker restart uses persistence (saved on SIGTERM): the subscriber here has a persistent
 * session (clean_session = false), and the broker must remember it across its restart to queue
 * the messages that arrive before the subscriber has reconnected. For the PUBLISHER, persistence
 * changes nothing: its unacknowledged messages are re-sent by libmosquitto or, after a restart,
 * from the outbox. If mosquitto is not installed the tests are skipped (it is in DEB_PACKAGES).
 *
 * Other test runs may share the machine and its loopback (a second checkout's make check): a
 * broker counts as started only once ITS pid holds the listening socket (ss -ltnp), never because
 * something answers on the port, and a port meant to be dead is held bound here, unlistened. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <jansson.h>
#include <mosquitto.h>
#include <netinet/in.h>
#include <pthread.h>
#include <pwd.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "daemon/lib/scd_mqtt.h"
#include "daemon/lib/scd_mqtt_util.h"
#include "daemon/lib/scd_outbox.h"

/* ---- broker ------------------------------------------------------------------------------ */

static char top[256]; /* temporary directory of this run */
static char mosq_bin[256];
static int port;
static pid_t broker = -1;

static int rm_cb(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    (void)st;
    (void)flag;
    (void)ftw;
    return remove(path);
}

static uint64_t now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u;
}

static bool port_open(int p)
{
    struct sockaddr_in a = {.sin_family = AF_INET,
                            .sin_port = htons((uint16_t)p),
                            .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    bool ok = connect(fd, (struct sockaddr *)&a, sizeof(a)) == 0;
    close(fd);
    return ok;
}

/* A random port on 127.0.0.1 where nothing listens, below the kernel's ephemeral range: no
 * outgoing connection is ever given such a port, so a broker restarted on it finds it free. */
static int free_port(void)
{
    int lo = 10000, hi = 32768;
    FILE *f = fopen("/proc/sys/net/ipv4/ip_local_port_range", "r");
    if (f) {
        if (fscanf(f, "%d", &hi) != 1)
            hi = 32768;
        fclose(f);
    }
    if (hi < lo + 1000) {
        lo = 20000;
        hi = 50000;
    }
    for (int i = 0; i < 50; i++) {
        unsigned r = 0;
        if (getrandom(&r, sizeof(r), 0) != (ssize_t)sizeof(r))
            r = (unsigned)getpid() * 2654435761u + (unsigned)i;
        int p = lo + (int)(r % (unsigned)(hi - lo));
        if (!port_open(p))
            return p;
    }
    return -1;
}

/* A port where nothing can listen while *ret_fd stays open: bound here (no SO_REUSEADDR, never
 * listen()ed), so a connect is refused and no broker of any run can bind it. */
static int dead_port(int *ret_fd)
{
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
    socklen_t len = sizeof(a);
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0)
        return -1;
    if (bind(fd, (struct sockaddr *)&a, sizeof(a)) < 0 ||
        getsockname(fd, (struct sockaddr *)&a, &len) < 0) {
        close(fd);
        return -1;
    }
    *ret_fd = fd;
    return ntohs(a.sin_port);
}

/* Process pid holds the listening TCP socket on 127.0.0.1:p (ss, from iproute2). */
static bool pid_listens(pid_t pid, int p)
{
    char cmd[96], want[32], line[512];
    bool found = false;
    snprintf(cmd, sizeof(cmd), "ss -Hltnp 'sport = :%d' 2>/dev/null", p);
    snprintf(want, sizeof(want), "pid=%d,", (int)pid);
    FILE *f = popen(cmd, "r");
    if (!f)
        return false;
    while (fgets(line, sizeof(line), f))
        if (strstr(line, want))
            found = true;
    pclose(f);
    return found;
}

/* Waits up to 5 s until pid listens on p; false at once when pid has exited (then reaped). */
static bool wait_listening(pid_t pid, int p)
{
    for (uint64_t t0 = now_ms(); now_ms() - t0 < 5000; usleep(20000)) {
        if (pid_listens(pid, p))
            return true;
        if (waitpid(pid, NULL, WNOHANG) == pid)
            return false;
    }
    return false;
}

/* The last n lines of a log file as "# " lines of the TAP output (a failure's diagnosis). */
static void print_tail(const char *path, int n)
{
    char cmd[600];
    snprintf(cmd, sizeof(cmd), "tail -n %d '%s' 2>&1 | sed 's/^/# /'", n, path);
    fflush(stdout);
    if (system(cmd)) {
    }
}

static int broker_start(void)
{
    char conf[512];
    snprintf(conf, sizeof(conf), "%s/mosquitto.conf", top);
    FILE *f = fopen(conf, "w");
    struct passwd *pw = getpwuid(geteuid());
    if (!f)
        return -1;
    fprintf(f,
            "listener %d 127.0.0.1\n"
            "allow_anonymous true\n"
            "persistence true\n"
            "persistence_location %s/\n"
            "log_dest file %s/mosquitto.log\n"
            "log_type all\n"
            /* Started as root, mosquitto would switch to user "mosquitto", which may not write
             * the persistence file in our 0700 directory: stay who we are. */
            "user %s\n",
            port, top, top, pw && pw->pw_name ? pw->pw_name : "root");
    fclose(f);
    broker = fork();
    if (broker < 0)
        return -1;
    if (broker == 0) {
        int devnull = open("/dev/null", O_WRONLY);
        dup2(devnull, 1);
        dup2(devnull, 2);
        execl(mosq_bin, "mosquitto", "-c", conf, (char *)NULL);
        _exit(127);
    }
    if (wait_listening(broker, port))
        return 0;
    print_message("# mosquitto does not listen on 127.0.0.1:%d:\n", port);
    snprintf(conf, sizeof(conf), "%s/mosquitto.log", top);
    print_tail(conf, 5);
    kill(broker, SIGKILL);
    waitpid(broker, NULL, 0);
    broker = -1;
    return -1;
}

static void broker_stop(void)
{
    if (broker > 0) {
        kill(broker, SIGTERM); /* mosquitto saves its persistence file on SIGTERM */
        waitpid(broker, NULL, 0);
        broker = -1;
    }
}

static bool have_broker;

static int group_setup(void **state)
{
    (void)state;
    const char *cands[] = {"/usr/sbin/mosquitto", "/usr/bin/mosquitto",
                           "/usr/local/sbin/mosquitto"};
    for (size_t i = 0; i < sizeof(cands) / sizeof(cands[0]); i++)
        if (access(cands[i], X_OK) == 0) {
            snprintf(mosq_bin, sizeof(mosq_bin), "%s", cands[i]);
            break;
        }
    const char *tmp = getenv("TMPDIR");
    snprintf(top, sizeof(top), "%s/scd_mqtt_XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(top))
        return -1;
    mosquitto_lib_init();
    signal(SIGPIPE, SIG_IGN);
    if (!*mosq_bin)
        return 0; /* have_broker stays false: broker tests skip */
    /* up to 3 ports: another run may take the one chosen first */
    for (int i = 0; i < 3 && !have_broker; i++)
        have_broker = (port = free_port()) > 0 && broker_start() == 0;
    return have_broker ? 0 : -1;
}

static int group_teardown(void **state)
{
    (void)state;
    broker_stop();
    nftw(top, rm_cb, 16, FTW_DEPTH | FTW_PHYS);
    return 0;
}

#define NEED_BROKER()                                                                              \
    do {                                                                                           \
        if (!have_broker)                                                                          \
            skip();                                                                                \
    } while (0)

/* ---- subscriber (libmosquitto, own thread) ----------------------------------------------- */

#define SUB_MAX 512

struct msg {
    char topic[128];
    char payload[1024];
    int len;
    bool retain;
};

struct sub {
    struct mosquitto *mosq;
    pthread_mutex_t lock;
    const char *filter;
    bool subscribed;
    int n;
    struct msg m[SUB_MAX];
};

static void sub_on_connect(struct mosquitto *mosq, void *ud, int rc)
{
    struct sub *s = ud;
    if (rc == 0 && s->filter)
        mosquitto_subscribe(mosq, NULL, s->filter, 1);
}

static void sub_on_subscribe(struct mosquitto *mosq, void *ud, int mid, int n, const int *q)
{
    struct sub *s = ud;
    (void)mosq;
    (void)mid;
    (void)n;
    (void)q;
    pthread_mutex_lock(&s->lock);
    s->subscribed = true;
    pthread_mutex_unlock(&s->lock);
}

static void sub_on_message(struct mosquitto *mosq, void *ud, const struct mosquitto_message *msg)
{
    struct sub *s = ud;
    (void)mosq;
    pthread_mutex_lock(&s->lock);
    if (s->n < SUB_MAX) {
        struct msg *m = &s->m[s->n++];
        snprintf(m->topic, sizeof(m->topic), "%s", msg->topic);
        m->len = msg->payloadlen < (int)sizeof(m->payload) - 1 ? msg->payloadlen
                                                               : (int)sizeof(m->payload) - 1;
        if (m->len > 0)
            memcpy(m->payload, msg->payload, (size_t)m->len);
        m->payload[m->len] = '\0';
        m->retain = msg->retain;
    }
    pthread_mutex_unlock(&s->lock);
}

/* id NULL = random id, clean session; else persistent session with that id. filter NULL = no
 * subscription (a sender). Waits for the SUBACK. */
static struct sub *sub_start(const char *id, const char *filter)
{
    struct sub *s = calloc(1, sizeof(*s));
    assert_non_null(s);
    pthread_mutex_init(&s->lock, NULL);
    s->filter = filter;
    s->mosq = mosquitto_new(id, id == NULL, s);
    assert_non_null(s->mosq);
    mosquitto_connect_callback_set(s->mosq, sub_on_connect);
    mosquitto_subscribe_callback_set(s->mosq, sub_on_subscribe);
    mosquitto_message_callback_set(s->mosq, sub_on_message);
    mosquitto_reconnect_delay_set(s->mosq, 1, 1, false);
    assert_int_equal(mosquitto_connect(s->mosq, "127.0.0.1", port, 10), MOSQ_ERR_SUCCESS);
    assert_int_equal(mosquitto_loop_start(s->mosq), MOSQ_ERR_SUCCESS);
    for (uint64_t t0 = now_ms(); filter && now_ms() - t0 < 5000;) {
        pthread_mutex_lock(&s->lock);
        bool ok = s->subscribed;
        pthread_mutex_unlock(&s->lock);
        if (ok)
            break;
        usleep(5000);
    }
    assert_true(!filter || s->subscribed);
    return s;
}

static void sub_stop(struct sub *s)
{
    if (!s)
        return;
    mosquitto_disconnect(s->mosq);
    mosquitto_loop_stop(s->mosq, false);
    mosquitto_destroy(s->mosq);
    pthread_mutex_destroy(&s->lock);
    free(s);
}

/* Messages on topic so far (copied out under the lock). */
static int sub_get(struct sub *s, const char *topic, struct msg *out, int max)
{
    int k = 0;
    pthread_mutex_lock(&s->lock);
    for (int i = 0; i < s->n && k < max; i++)
        if (!topic || !strcmp(s->m[i].topic, topic))
            out[k++] = s->m[i];
    pthread_mutex_unlock(&s->lock);
    return k;
}

static int sub_count(struct sub *s, const char *topic)
{
    static struct msg tmp[SUB_MAX];
    return sub_get(s, topic, tmp, SUB_MAX);
}

/* Waits until topic has at least n messages; returns the count reached. */
static int sub_wait(struct sub *s, const char *topic, int n, int timeout_ms)
{
    uint64_t t0 = now_ms();
    int k;
    while ((k = sub_count(s, topic)) < n && now_ms() - t0 < (uint64_t)timeout_ms)
        usleep(5000);
    return k;
}

static long long json_int(const char *json, const char *key)
{
    json_t *j = json_loads(json, 0, NULL);
    long long v = j ? (long long)json_integer_value(json_object_get(j, key)) : -1;
    json_decref(j);
    return v;
}

/* ---- publisher under test ---------------------------------------------------------------- */

struct pub {
    struct scd_outbox *ob;
    struct scd_mqtt *m;
    char dir[300];
};

static void pub_open(struct pub *p, const char *name, int to_port, scd_mqtt_cmd_fn fn, void *ud)
{
    struct scd_outbox_params op;
    struct scd_mqtt_params mp;
    char base[64];

    memset(p, 0, sizeof(*p));
    snprintf(p->dir, sizeof(p->dir), "%s/%s", top, name);
    mkdir(p->dir, 0700);
    scd_outbox_params_default(&op);
    op.dir = p->dir;
    assert_int_equal(scd_outbox_new(&op, &p->ob), 0);
    scd_mqtt_params_default(&mp);
    snprintf(base, sizeof(base), "test/%s", name);
    mp.host = "127.0.0.1";
    mp.port = (unsigned)to_port;
    mp.bridge_id = name;
    mp.base_topic = base;
    mp.keepalive_s = 5;
    mp.reconnect_min_s = 1;
    mp.reconnect_max_s = 1; /* the outage test waits for reconnects: keep them quick */
    mp.connect_timeout_s = 5;
    mp.outbox = p->ob;
    mp.on_cmd = fn;
    mp.userdata = ud;
    assert_int_equal(scd_mqtt_new(&mp, &p->m), 0);
}

static void pub_close(struct pub *p)
{
    p->m = scd_mqtt_free(p->m);
    p->ob = scd_outbox_free(p->ob);
}

static bool connected(struct scd_mqtt *m)
{
    struct scd_mqtt_stats st;
    scd_mqtt_get_stats(m, &st);
    return st.connected;
}

static bool drained(struct scd_mqtt *m)
{
    struct scd_mqtt_stats st;
    scd_mqtt_get_stats(m, &st);
    return st.connected && st.queued == 0;
}

/* Drives the publisher's loop until cond(m) or timeout; returns cond(m). */
static bool run_until(struct scd_mqtt *m, bool (*cond)(struct scd_mqtt *), int timeout_ms)
{
    for (uint64_t t0 = now_ms(); !cond(m) && now_ms() - t0 < (uint64_t)timeout_ms;)
        assert_int_equal(scd_mqtt_run(m, 20), 0);
    return cond(m);
}

static void run_for(struct scd_mqtt *m, int ms)
{
    for (uint64_t t0 = now_ms(); now_ms() - t0 < (uint64_t)ms;)
        scd_mqtt_run(m, 20);
}

static void publish_windows(struct scd_mqtt *m, int first_seq, int n)
{
    char json[64];
    for (int i = 0; i < n; i++) {
        snprintf(json, sizeof(json), "{\"seq\":%d,\"class\":\"normal\"}", first_seq + i);
        assert_int_equal(scd_mqtt_publish_window(m, json, NULL), 0);
    }
}

/* De-duplicates msgs by msg_id (first occurrence kept) into ids[]; returns the count. */
static int dedupe(const struct msg *msgs, int n, long long *ids, int *ret_dups)
{
    int k = 0, dups = 0;
    for (int i = 0; i < n; i++) {
        long long id = json_int(msgs[i].payload, "msg_id");
        bool seen = false;
        for (int j = 0; j < k && !seen; j++)
            seen = ids[j] == id;
        if (seen)
            dups++;
        else
            ids[k++] = id;
    }
    if (ret_dups)
        *ret_dups = dups;
    return k;
}

/* ---- tests ------------------------------------------------------------------------------- */

static void test_backoff(void **state)
{
    (void)state;
    /* min(1 * 2^(k-1), 60) for k = 1..9; and with min 5, max 7: 5, 7, 7. */
    const unsigned want[] = {1, 2, 4, 8, 16, 32, 60, 60, 60};
    for (unsigned k = 1; k <= 9; k++)
        assert_int_equal(scd_mqtt_backoff_s(1, 60, k), want[k - 1]);
    assert_int_equal(scd_mqtt_backoff_s(5, 7, 1), 5);
    assert_int_equal(scd_mqtt_backoff_s(5, 7, 2), 7);
    assert_int_equal(scd_mqtt_backoff_s(5, 7, 40), 7);
}

/* The documented rewrite: "msg_id" first, a caller's "msg_id" replaced, other members in order,
 * compact. */
static void test_msg_id_rewrite(void **state)
{
    (void)state;
    char *out = NULL;
    assert_int_equal(scd_mqtt_with_msg_id("{\"a\": 1, \"msg_id\": 99, \"b\": [2, \"x\"]}", 7, &out),
                     0);
    assert_string_equal(out, "{\"msg_id\":7,\"a\":1,\"b\":[2,\"x\"]}");
    free(out);
    assert_int_equal(scd_mqtt_with_msg_id("[1]", 7, &out), -EINVAL);
    assert_int_equal(scd_mqtt_with_msg_id("{\"a\":1,\"a\":2}", 7, &out), -EINVAL); /* dup key */
    assert_true(scd_mqtt_cmd_name_ok("rebaseline"));
    assert_true(scd_mqtt_cmd_name_ok("config/reload"));
    assert_false(scd_mqtt_cmd_name_ok(""));
    assert_false(scd_mqtt_cmd_name_ok("bad name"));
    assert_false(scd_mqtt_cmd_name_ok("a+b"));
}

static void test_password_file(void **state)
{
    (void)state;
    char path[400], buf[SCD_MQTT_PASSWORD_MAX + 1], longpw[400];
    snprintf(path, sizeof(path), "%s/pw.txt", top);
    FILE *f = fopen(path, "w");
    fputs("s3cret\r\nsecond line\n", f);
    fclose(f);
    assert_int_equal(scd_mqtt_read_password(path, buf, sizeof(buf)), 0);
    assert_string_equal(buf, "s3cret"); /* first line, CR LF stripped */
    f = fopen(path, "w");
    fputs("\nx\n", f);
    fclose(f);
    assert_int_equal(scd_mqtt_read_password(path, buf, sizeof(buf)), -EINVAL); /* empty */
    memset(longpw, 'p', 300);
    longpw[300] = '\0';
    f = fopen(path, "w");
    fputs(longpw, f);
    fclose(f);
    assert_int_equal(scd_mqtt_read_password(path, buf, sizeof(buf)), -EINVAL); /* not cut */
    assert_int_equal(scd_mqtt_read_password("/nonexistent/pw", buf, sizeof(buf)), -ENOENT);
}

static void test_params_rejected(void **state)
{
    (void)state;
    struct scd_outbox_params op;
    struct scd_outbox *ob = NULL;
    struct scd_mqtt_params mp;
    struct scd_mqtt *m = NULL;

    scd_outbox_params_default(&op);
    op.dir = top;
    assert_int_equal(scd_outbox_new(&op, &ob), 0);
    scd_mqtt_params_default(&mp);
    mp.outbox = ob;
    mp.bridge_id = "bad id";
    assert_int_equal(scd_mqtt_new(&mp, &m), -EINVAL);
    mp.bridge_id = "b1";
    mp.base_topic = "a/+/b";
    assert_int_equal(scd_mqtt_new(&mp, &m), -EINVAL);
    mp.base_topic = NULL;
    mp.password_file = "/nonexistent";
    assert_int_equal(scd_mqtt_new(&mp, &m), -EINVAL); /* password without user */
    mp.username = "scourd";
    assert_int_equal(scd_mqtt_new(&mp, &m), -ENOENT);
    mp.username = NULL;
    mp.password_file = NULL;
    mp.tls = true;
    assert_int_equal(scd_mqtt_new(&mp, &m), -EINVAL); /* TLS without a CA */
    mp.tls_ca_file = "/nonexistent/ca.pem";
    assert_int_equal(scd_mqtt_new(&mp, &m), -EINVAL); /* unreadable CA */
    mp.tls = false;
    mp.reconnect_min_s = 10;
    mp.reconnect_max_s = 5;
    assert_int_equal(scd_mqtt_new(&mp, &m), -EINVAL);
    mp.reconnect_max_s = 60;
    assert_int_equal(scd_mqtt_new(&mp, &m), 0);
    assert_string_equal(scd_mqtt_base_topic(m), "scourwatch/b1");
    assert_int_equal(scd_mqtt_publish_window(m, "[1,2]", NULL), -EINVAL); /* not an object */
    assert_int_equal(scd_mqtt_publish_window(m, "{\"a\":1", NULL), -EINVAL);
    assert_int_equal(scd_outbox_pending(ob), 0);
    scd_mqtt_free(m);
    scd_outbox_free(ob);
}

/* Windows published before and after the first connect arrive once each, in order; status is
 * "online" (retained) while connected and "offline" (retained) after a clean shutdown. */
static void test_online_windows_in_order_offline(void **state)
{
    (void)state;
    NEED_BROKER();
    struct sub *live = sub_start(NULL, "test/w3/#");
    struct pub p;
    static struct msg got[SUB_MAX];

    pub_open(&p, "w3", port, NULL, NULL);
    publish_windows(p.m, 0, 5); /* before any connection: outbox only */
    assert_int_equal(scd_outbox_pending(p.ob), 5);
    assert_true(run_until(p.m, connected, 5000));
    publish_windows(p.m, 5, 15);
    assert_true(run_until(p.m, drained, 5000));
    assert_int_equal(sub_wait(live, "test/w3/window", 20, 5000), 20);
    int n = sub_get(live, "test/w3/window", got, SUB_MAX);
    assert_int_equal(n, 20);
    long long first = json_int(got[0].payload, "msg_id");
    for (int i = 0; i < n; i++) {
        assert_int_equal(json_int(got[i].payload, "seq"), i);            /* order */
        assert_int_equal(json_int(got[i].payload, "msg_id"), first + i); /* ids consecutive */
        assert_true(strncmp(got[i].payload, "{\"msg_id\":", 10) == 0);   /* id first */
    }
    struct scd_mqtt_stats st;
    scd_mqtt_get_stats(p.m, &st);
    assert_int_equal(st.published, 20);
    assert_int_equal(st.acked, 20);
    assert_int_equal(st.connects, 1);

    struct sub *late = sub_start(NULL, "test/w3/status");
    assert_int_equal(sub_wait(late, "test/w3/status", 1, 3000), 1);
    sub_get(late, "test/w3/status", got, 1);
    assert_string_equal(got[0].payload, "online");
    assert_true(got[0].retain);
    sub_stop(late);

    assert_int_equal(scd_mqtt_shutdown(p.m, 3000), 0);
    late = sub_start(NULL, "test/w3/status");
    assert_int_equal(sub_wait(late, "test/w3/status", 1, 3000), 1);
    sub_get(late, "test/w3/status", got, 1);
    assert_string_equal(got[0].payload, "offline");
    assert_true(got[0].retain);
    sub_stop(late);
    pub_close(&p);
    sub_stop(live);
}

/* A publisher killed with SIGKILL (its socket closed by the kernel, no DISCONNECT): the broker
 * publishes the Will, "offline", retained. */
static void test_last_will_on_sigkill(void **state)
{
    (void)state;
    NEED_BROKER();
    static struct msg got[SUB_MAX];
    struct sub *live = sub_start(NULL, "test/w4/status");
    int pfd[2];
    assert_int_equal(pipe(pfd), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        struct pub p;
        close(pfd[0]);
        pub_open(&p, "w4", port, NULL, NULL);
        bool told = false;
        for (;;) {
            scd_mqtt_run(p.m, 20);
            if (!told && connected(p.m)) {
                told = write(pfd[1], "c", 1) == 1;
            }
        }
    }
    close(pfd[1]);
    char c = 0;
    assert_int_equal(read(pfd[0], &c, 1), 1);
    close(pfd[0]);
    assert_int_equal(sub_wait(live, "test/w4/status", 1, 3000), 1);
    sub_get(live, "test/w4/status", got, 1);
    assert_string_equal(got[0].payload, "online");
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    /* The kernel closes the TCP connection of a killed process at once, so the broker sees it
     * within milliseconds; 5 s is generous (the keepalive, 5 s, is the bound otherwise). */
    assert_int_equal(sub_wait(live, "test/w4/status", 2, 5000), 2);
    sub_get(live, "test/w4/status", got, 2);
    assert_string_equal(got[1].payload, "offline");
    struct sub *late = sub_start(NULL, "test/w4/status");
    assert_int_equal(sub_wait(late, "test/w4/status", 1, 3000), 1);
    sub_get(late, "test/w4/status", got, 1);
    assert_string_equal(got[0].payload, "offline");
    assert_true(got[0].retain);
    sub_stop(late);
    sub_stop(live);
}

struct cmds {
    int n;
    char name[8][80];
    char body[8][200];
};

/* Records every command; refuses the one named "refuse" (as an unknown command is). */
static int on_cmd(void *ud, const char *name, const char *json, size_t len)
{
    struct cmds *c = ud;
    assert_int_equal(strlen(json), len);
    if (c->n < 8) {
        snprintf(c->name[c->n], sizeof(c->name[0]), "%s", name);
        snprintf(c->body[c->n], sizeof(c->body[0]), "%s", json);
        c->n++;
    }
    return strcmp(name, "refuse") == 0 ? -ENOENT : 0;
}

static bool cmds_seen_6(struct scd_mqtt *m)
{
    struct scd_mqtt_stats st;
    scd_mqtt_get_stats(m, &st);
    return st.cmd_accepted + st.cmd_rejected >= 6;
}

/* Only a non-retained JSON object on a well-formed name reaches the callback; one that the
 * callback refuses counts as rejected. */
static void test_commands_validated(void **state)
{
    (void)state;
    NEED_BROKER();
    struct cmds c = {0};
    struct pub p;
    struct sub *tx = sub_start(NULL, NULL);
    /* A retained command, published before the daemon subscribes: the broker hands it over at
     * the SUBSCRIBE with the retain flag set, as it would again at every later subscription;
     * it must be refused. (Live subscribers get retained messages with the flag cleared, so a
     * retained command is executed at most once, when it is published.) */
    int mid = 0;
    mosquitto_publish(tx->mosq, &mid, "test/w5/cmd/rebaseline", 2, "{}", 1, true);
    usleep(200000);
    pub_open(&p, "w5", port, on_cmd, &c);
    assert_true(run_until(p.m, connected, 5000));
    run_for(p.m, 300); /* the SUBSCRIBE goes out and is acknowledged */
    const char *ok = "{\"reason\":\"test\"}";
    mosquitto_publish(tx->mosq, NULL, "test/w5/cmd/rebaseline", (int)strlen(ok), ok, 1, false);
    mosquitto_publish(tx->mosq, NULL, "test/w5/cmd/rebaseline", 8, "not json", 1, false);
    mosquitto_publish(tx->mosq, NULL, "test/w5/cmd/rebaseline", 3, "[1]", 1, false);
    mosquitto_publish(tx->mosq, NULL, "test/w5/cmd/bad name", 2, "{}", 1, false);
    mosquitto_publish(tx->mosq, NULL, "test/w5/cmd/refuse", 2, "{}", 1, false);
    assert_true(run_until(p.m, cmds_seen_6, 5000));
    run_for(p.m, 200); /* nothing else may arrive */
    struct scd_mqtt_stats st;
    scd_mqtt_get_stats(p.m, &st);
    assert_int_equal(st.cmd_accepted, 1);
    assert_int_equal(st.cmd_rejected, 5);
    assert_int_equal(c.n, 2);
    assert_string_equal(c.name[0], "rebaseline");
    assert_string_equal(c.body[0], ok);
    assert_string_equal(c.name[1], "refuse");
    /* Remove the retained command from the broker. */
    mosquitto_publish(tx->mosq, NULL, "test/w5/cmd/rebaseline", 0, NULL, 1, true);
    sub_stop(tx);
    scd_mqtt_shutdown(p.m, 2000);
    pub_close(&p);
}

/* Alert events go out in order and are NOT retained; the alerts document is retained, the newer
 * replacing the older; scd_mqtt_clear_retained_alert removes an alert event that an older
 * version left retained; scd_mqtt_settle returns once the broker has acknowledged everything. */
static void test_alert_events_and_alerts_document(void **state)
{
    (void)state;
    NEED_BROKER();
    static struct msg got[SUB_MAX];
    static const char legacy[] = "{\"type\":\"alert\",\"alert_id\":7,\"event\":\"raised\"}";
    /* the leftover of an older version: a retained alert event */
    struct sub *older = sub_start(NULL, NULL);
    assert_int_equal(
        mosquitto_publish(older->mosq, NULL, "test/w6/alert", (int)strlen(legacy), legacy, 1, true),
        MOSQ_ERR_SUCCESS);
    struct sub *late = NULL;
    for (uint64_t t0 = now_ms(); now_ms() - t0 < 3000; usleep(50000)) {
        sub_stop(late);
        late = sub_start(NULL, "test/w6/alert");
        if (sub_wait(late, "test/w6/alert", 1, 200) == 1)
            break;
    }
    assert_int_equal(sub_count(late, "test/w6/alert"), 1); /* it is there, retained */
    sub_stop(late);
    sub_stop(older);

    struct sub *live = sub_start(NULL, "test/w6/#");
    struct pub p;
    pub_open(&p, "w6", port, NULL, NULL);
    assert_int_equal(scd_mqtt_settle(p.m, 1000), 0); /* nothing to acknowledge */
    assert_int_equal(scd_mqtt_clear_retained_alert(p.m), 0);
    assert_int_equal(scd_mqtt_settle(p.m, 1000), -ENOTCONN); /* not connected yet */
    assert_true(run_until(p.m, connected, 5000));
    assert_int_equal(scd_mqtt_publish_alert(p.m, "{\"alert_id\":1,\"event\":\"raised\"}", NULL), 0);
    assert_int_equal(
        scd_mqtt_publish_alerts(p.m, "{\"count\":1,\"active\":[{\"alert_id\":1}]}", NULL), 0);
    assert_int_equal(scd_mqtt_publish_alert(p.m, "{\"alert_id\":1,\"event\":\"cleared\"}", NULL),
                     0);
    assert_int_equal(scd_mqtt_publish_alerts(p.m, "{\"count\":0,\"active\":[]}", NULL), 0);
    assert_int_equal(scd_mqtt_settle(p.m, 5000), 0);
    assert_int_equal(scd_outbox_pending(p.ob), 0);

    /* live (subscribed after the leftover was retained, so it gets that first): the clear, the
     * events and both documents, in publication order */
    assert_int_equal(sub_wait(live, "test/w6/alert", 4, 3000), 4);
    assert_int_equal(sub_wait(live, "test/w6/alerts", 2, 3000), 2);
    sub_get(live, "test/w6/alert", got, 4);
    assert_string_equal(got[0].payload, legacy);
    assert_true(got[0].retain);
    assert_int_equal(got[1].len, 0); /* the clear */
    assert_non_null(strstr(got[2].payload, "\"event\":\"raised\""));
    assert_non_null(strstr(got[3].payload, "\"event\":\"cleared\""));
    assert_true(json_int(got[2].payload, "msg_id") < json_int(got[3].payload, "msg_id"));
    sub_get(live, "test/w6/alerts", got, 2);
    assert_int_equal(json_int(got[0].payload, "count"), 1);
    assert_int_equal(json_int(got[1].payload, "count"), 0);
    assert_true(json_int(got[1].payload, "msg_id") > json_int(got[0].payload, "msg_id"));

    /* late: no alert event retained (neither the leftover nor ours), the newest document is */
    late = sub_start(NULL, "test/w6/alert");
    usleep(500000); /* a retained message would arrive right after the SUBACK */
    assert_int_equal(sub_count(late, "test/w6/alert"), 0);
    sub_stop(late);
    late = sub_start(NULL, "test/w6/alerts");
    assert_int_equal(sub_wait(late, "test/w6/alerts", 1, 3000), 1);
    usleep(200000);
    assert_int_equal(sub_count(late, "test/w6/alerts"), 1);
    sub_get(late, "test/w6/alerts", got, 1);
    assert_true(got[0].retain);
    assert_int_equal(json_int(got[0].payload, "count"), 0);
    assert_true(json_int(got[0].payload, "msg_id") > 0);
    sub_stop(late);
    scd_mqtt_shutdown(p.m, 2000);
    pub_close(&p);
    sub_stop(live);
}

/* Health published while disconnected: only the newest is kept and sent on connect, retained. */
static void test_health_newest_on_connect(void **state)
{
    (void)state;
    NEED_BROKER();
    static struct msg got[SUB_MAX];
    struct sub *live = sub_start(NULL, "test/w7/health");
    struct pub p;
    pub_open(&p, "w7", port, NULL, NULL);
    assert_int_equal(scd_mqtt_publish_health(p.m, "{\"n\":1}"), 0);
    assert_int_equal(scd_mqtt_publish_health(p.m, "{\"n\":2}"), 0);
    assert_true(run_until(p.m, connected, 5000));
    run_for(p.m, 300);
    assert_int_equal(sub_wait(live, "test/w7/health", 1, 3000), 1);
    usleep(200000);
    assert_int_equal(sub_count(live, "test/w7/health"), 1);
    sub_get(live, "test/w7/health", got, 1);
    assert_string_equal(got[0].payload, "{\"n\":2}");
    struct sub *late = sub_start(NULL, "test/w7/health");
    assert_int_equal(sub_wait(late, "test/w7/health", 1, 3000), 1);
    sub_get(late, "test/w7/health", got, 1);
    assert_true(got[0].retain);
    sub_stop(late);
    scd_mqtt_shutdown(p.m, 2000);
    pub_close(&p);
    sub_stop(live);
}

static bool disconnected(struct scd_mqtt *m)
{
    return !connected(m);
}

/* Broker stopped while messages are in flight and while more are produced, then started again
 * on the same port: every window arrives, in order, no duplicate after de-duplication. */
static void test_broker_outage_no_loss(void **state)
{
    (void)state;
    NEED_BROKER();
    static struct msg got[SUB_MAX];
    static long long ids[SUB_MAX];
    struct sub *s = sub_start("w8-sub", "test/w8/window"); /* persistent session */
    struct pub p;
    pub_open(&p, "w8", port, NULL, NULL);
    assert_true(run_until(p.m, connected, 5000));
    publish_windows(p.m, 0, 5);
    assert_true(run_until(p.m, drained, 5000)); /* 0..4 acknowledged */
    publish_windows(p.m, 5, 5);                 /* 5..9 handed over, PUBACKs not read yet */
    broker_stop();
    assert_true(run_until(p.m, disconnected, 5000));
    for (int i = 0; i < 10; i++) { /* 10..19 produced during the outage */
        publish_windows(p.m, 10 + i, 1);
        run_for(p.m, 100);
    }
    struct scd_mqtt_stats st;
    scd_mqtt_get_stats(p.m, &st);
    assert_false(st.connected);
    assert_true(st.queued >= 10);
    assert_int_equal(broker_start(), 0);
    assert_true(run_until(p.m, drained, 15000));
    int n = sub_wait(s, "test/w8/window", 20, 10000);
    if (n < 20) {
        n = sub_get(s, "test/w8/window", got, SUB_MAX);
        for (int i = 0; i < n; i++)
            print_message("# got %s\n", got[i].payload);
        char log[400];
        snprintf(log, sizeof(log), "%s/mosquitto.log", top);
        print_tail(log, 40);
    }
    assert_true(n >= 20);
    usleep(300000); /* late duplicates, if any, are counted too */
    n = sub_get(s, "test/w8/window", got, SUB_MAX);
    int dups = 0;
    int k = dedupe(got, n, ids, &dups);
    assert_int_equal(k, 20);
    for (int i = 1; i < k; i++)
        assert_int_equal(ids[i], ids[0] + i); /* in order, no hole */
    scd_mqtt_get_stats(p.m, &st);
    print_message("# outage: %d messages received, %d unique, %d duplicates; publisher "
                  "connects %llu, disconnects %llu, failed attempts %llu\n",
                  n, k, dups, (unsigned long long)st.connects, (unsigned long long)st.disconnects,
                  (unsigned long long)st.connect_failures);
    assert_true(st.disconnects >= 1);
    assert_true(st.connects >= 2);
    scd_mqtt_shutdown(p.m, 2000);
    pub_close(&p);
    sub_stop(s);
}

/* The publisher is killed with SIGKILL while it publishes (connected to the broker); after a
 * restart on the same state directory the outbox delivers the rest: the subscriber sees every
 * id the child confirmed, in order, without a hole. */
static void sigkill_case(const char *name, bool child_online, int kill_after)
{
    static struct msg got[SUB_MAX];
    static long long ids[SUB_MAX];
    char topic[64];
    snprintf(topic, sizeof(topic), "test/%s/window", name);
    struct sub *s = sub_start(NULL, topic);
    int pfd[2], dead_fd = -1;
    /* Offline child: a port where nothing can listen (held here until the child is gone), so
     * everything must come from the outbox after the restart. */
    int dead = child_online ? port : dead_port(&dead_fd);
    assert_true(dead > 0);
    assert_int_equal(pipe(pfd), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        struct pub p;
        close(pfd[0]);
        pub_open(&p, name, dead, NULL, NULL);
        for (int seq = 0;; seq++) {
            uint64_t id;
            char json[64];
            run_for(p.m, 25); /* ~2 s in all: the outbox head is persisted once a second */
            snprintf(json, sizeof(json), "{\"seq\":%d}", seq);
            if (scd_mqtt_publish_window(p.m, json, &id) != 0)
                _exit(3);
            if (write(pfd[1], &id, sizeof(id)) != sizeof(id))
                _exit(4);
        }
    }
    close(pfd[1]);
    uint64_t id = 0, first = 0, last = 0;
    int confirmed = 0;
    while (confirmed < kill_after && read(pfd[0], &id, sizeof(id)) == sizeof(id)) {
        if (!first)
            first = id;
        last = id;
        confirmed++;
    }
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    if (dead_fd >= 0)
        close(dead_fd);
    while (read(pfd[0], &id, sizeof(id)) == sizeof(id))
        last = id;
    close(pfd[0]);

    struct pub p;
    pub_open(&p, name, port, NULL, NULL); /* same directory: the child's outbox */
    struct scd_outbox_stats os;
    scd_outbox_get_stats(p.ob, &os);
    /* The child's outbox: every confirmed id not yet acknowledged, and at most one record
     * beyond the last confirmed one (appended, killed before it could report). */
    struct scd_outbox_rec rec;
    uint64_t top_id = 0, after = 0;
    while (scd_outbox_next_after(p.ob, after, &rec) == 0)
        top_id = after = rec.id;
    assert_in_range(top_id, last, last + 1);
    assert_true(run_until(p.m, drained, 10000));
    int expect = (int)(top_id - first + 1);
    assert_true(sub_wait(s, topic, expect, 5000) >= expect);
    usleep(200000);
    int n = sub_get(s, topic, got, SUB_MAX);
    int dups = 0;
    int k = dedupe(got, n, ids, &dups);
    assert_int_equal(k, expect); /* every id from the first to the last: no loss */
    for (int i = 0; i < k; i++)
        assert_int_equal(ids[i], (long long)first + i); /* in order */
    print_message("# sigkill (%s child): %d confirmed by the child, %llu left in its outbox, %d "
                  "delivered after restart+before kill (unique), %d duplicates\n",
                  child_online ? "online" : "offline", confirmed, (unsigned long long)os.loaded, k,
                  dups);
    scd_mqtt_shutdown(p.m, 2000);
    pub_close(&p);
    sub_stop(s);
}

static void test_outbox_survives_sigkill_online(void **state)
{
    (void)state;
    NEED_BROKER();
    sigkill_case("w9", true, 60); /* 1.5 s: past one persisting of the head */
}

static void test_outbox_survives_sigkill_offline(void **state)
{
    (void)state;
    NEED_BROKER();
    sigkill_case("w10", false, 30);
}

/* ---- TLS and passwords (a second broker: TLS listener, no anonymous login) -------------- */

static bool have_tool(const char *name)
{
    char cmd[128];
    snprintf(cmd, sizeof(cmd), "command -v %s >/dev/null 2>&1", name);
    return system(cmd) == 0;
}

/* A test CA, a server certificate for 127.0.0.1 signed by it, a second unrelated CA, and a
 * mosquitto password file with user "scourd" / "s3cret". EC P-256 keys: fast to make. */
static int make_pki(const char *d)
{
    char cmd[2048];
    snprintf(
        cmd, sizeof(cmd),
        "set -e; cd '%s'; exec >pki.log 2>&1; "
        "k='-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes'; "
        "openssl req -x509 $k -keyout ca.key -out ca.crt -days 2 -subj /CN=scourwatch-test-ca; "
        "openssl req -x509 $k -keyout other.key -out other.crt -days 2 -subj /CN=other-ca; "
        "openssl req $k -keyout srv.key -out srv.csr -subj /CN=127.0.0.1; "
        "printf 'subjectAltName=IP:127.0.0.1\\n' >san.ext; "
        "openssl x509 -req -in srv.csr -CA ca.crt -CAkey ca.key -CAcreateserial "
        "  -out srv.crt -days 2 -extfile san.ext; "
        "mosquitto_passwd -b -c pw scourd s3cret; "
        "printf 's3cret\\n' >good.pass; printf 'wrong\\n' >bad.pass",
        d);
    return system(cmd) == 0 ? 0 : -1;
}

static pid_t tls_broker_start(const char *d, int p)
{
    char conf[512];
    struct passwd *pw = getpwuid(geteuid());
    snprintf(conf, sizeof(conf), "%s/tls.conf", d);
    FILE *f = fopen(conf, "w");
    if (!f)
        return -1;
    fprintf(f,
            "listener %d 127.0.0.1\n"
            "cafile %s/ca.crt\ncertfile %s/srv.crt\nkeyfile %s/srv.key\n"
            "allow_anonymous false\npassword_file %s/pw\n"
            "persistence false\nlog_dest file %s/tls.log\nuser %s\n",
            p, d, d, d, d, d, pw && pw->pw_name ? pw->pw_name : "root");
    fclose(f);
    pid_t pid = fork();
    if (pid == 0) {
        int devnull = open("/dev/null", O_WRONLY);
        dup2(devnull, 1);
        dup2(devnull, 2);
        execl(mosq_bin, "mosquitto", "-c", conf, (char *)NULL);
        _exit(127);
    }
    if (pid > 0 && wait_listening(pid, p))
        return pid;
    if (pid > 0) {
        kill(pid, SIGKILL);
        waitpid(pid, NULL, 0);
    }
    return -1;
}

struct tls_client {
    struct scd_outbox *ob;
    struct scd_mqtt *m;
};

static void tls_client_open(struct tls_client *c, const char *d, const char *name, int p,
                            const char *ca, const char *user, const char *pass)
{
    struct scd_outbox_params op;
    struct scd_mqtt_params mp;
    char dir[400], ca_path[400], pass_path[400];

    snprintf(dir, sizeof(dir), "%s/%s", d, name);
    mkdir(dir, 0700);
    scd_outbox_params_default(&op);
    op.dir = dir;
    assert_int_equal(scd_outbox_new(&op, &c->ob), 0);
    scd_mqtt_params_default(&mp);
    snprintf(ca_path, sizeof(ca_path), "%s/%s", d, ca);
    snprintf(pass_path, sizeof(pass_path), "%s/%s", d, pass ? pass : "");
    mp.host = "127.0.0.1";
    mp.port = (unsigned)p;
    mp.bridge_id = name;
    mp.keepalive_s = 5;
    mp.reconnect_min_s = 1;
    mp.reconnect_max_s = 1;
    mp.connect_timeout_s = 3;
    mp.tls = true;
    mp.tls_ca_file = ca_path;
    mp.username = user;
    mp.password_file = pass ? pass_path : NULL;
    mp.outbox = c->ob;
    assert_int_equal(scd_mqtt_new(&mp, &c->m), 0);
}

static void tls_client_close(struct tls_client *c)
{
    c->m = scd_mqtt_free(c->m);
    c->ob = scd_outbox_free(c->ob);
}

/* TLS with the right CA and the right password connects and delivers; a wrong password, no
 * login at all, and a server certificate from an unknown CA are all refused. */
static void test_tls_and_password(void **state)
{
    (void)state;
    NEED_BROKER();
    if (!have_tool("openssl") || !have_tool("mosquitto_passwd"))
        skip(); /* openssl: see the report; mosquitto_passwd comes with mosquitto */
    char d[300];
    snprintf(d, sizeof(d), "%s/tls", top);
    mkdir(d, 0700);
    assert_int_equal(make_pki(d), 0);
    int p = -1;
    pid_t b = -1;
    for (int i = 0; i < 3 && b <= 0; i++) /* another run may take the port first */
        b = (p = free_port()) > 0 ? tls_broker_start(d, p) : -1;
    assert_true(b > 0);

    struct tls_client good, badpw, anon, badca;
    tls_client_open(&good, d, "tgood", p, "ca.crt", "scourd", "good.pass");
    tls_client_open(&badpw, d, "tbadpw", p, "ca.crt", "scourd", "bad.pass");
    tls_client_open(&anon, d, "tanon", p, "ca.crt", NULL, NULL);
    tls_client_open(&badca, d, "tbadca", p, "other.crt", "scourd", "good.pass");
    publish_windows(good.m, 0, 3);
    /* Until the good client has delivered and every bad one has failed twice (backoff 1 s), at
     * most 5 s. */
    for (uint64_t t0 = now_ms(); now_ms() - t0 < 5000;) {
        struct scd_mqtt_stats a, b, c, e;
        scd_mqtt_run(good.m, 5);
        scd_mqtt_run(badpw.m, 5);
        scd_mqtt_run(anon.m, 5);
        scd_mqtt_run(badca.m, 5);
        scd_mqtt_get_stats(good.m, &a);
        scd_mqtt_get_stats(badpw.m, &b);
        scd_mqtt_get_stats(anon.m, &c);
        scd_mqtt_get_stats(badca.m, &e);
        if (a.acked == 3 && b.connect_failures >= 2 && c.connect_failures >= 2 &&
            e.connect_failures >= 2)
            break;
    }
    struct scd_mqtt_stats st;
    scd_mqtt_get_stats(good.m, &st);
    assert_true(st.connected);
    assert_int_equal(st.connects, 1);
    assert_int_equal(st.acked, 3); /* delivered over TLS */
    assert_int_equal(st.last_connack, 0);

    scd_mqtt_get_stats(badpw.m, &st);
    assert_int_equal(st.connects, 0);
    assert_true(st.connect_failures >= 2);
    /* MQTT 3.1.1 CONNACK: 4 = bad user name or password, 5 = not authorised. */
    assert_in_range(st.last_connack, 4, 5);
    print_message("# wrong password: CONNACK %d after %llu attempts\n", st.last_connack,
                  (unsigned long long)st.connect_failures);

    scd_mqtt_get_stats(anon.m, &st);
    print_message("# anonymous: CONNACK %d after %llu attempts, state %d, err %d\n",
                  st.last_connack, (unsigned long long)st.connect_failures, (int)st.state,
                  st.last_error);
    assert_int_equal(st.connects, 0);
    assert_true(st.connect_failures >= 2);
    assert_in_range(st.last_connack, 4, 5);

    scd_mqtt_get_stats(badca.m, &st);
    assert_int_equal(st.connects, 0);
    assert_true(st.connect_failures >= 2);
    assert_int_equal(st.last_connack, -1); /* the TLS handshake failed: no CONNACK ever */
    print_message("# unknown CA: %llu failed attempts, last error %d (%s)\n",
                  (unsigned long long)st.connect_failures, st.last_error, strerror(-st.last_error));

    assert_int_equal(scd_mqtt_shutdown(good.m, 2000), 0);
    tls_client_close(&good);
    tls_client_close(&badpw);
    tls_client_close(&anon);
    tls_client_close(&badca);
    kill(b, SIGTERM);
    waitpid(b, NULL, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_backoff),
        cmocka_unit_test(test_msg_id_rewrite),
        cmocka_unit_test(test_password_file),
        cmocka_unit_test(test_params_rejected),
        cmocka_unit_test(test_online_windows_in_order_offline),
        cmocka_unit_test(test_last_will_on_sigkill),
        cmocka_unit_test(test_commands_validated),
        cmocka_unit_test(test_alert_events_and_alerts_document),
        cmocka_unit_test(test_health_newest_on_connect),
        cmocka_unit_test(test_outbox_survives_sigkill_online),
        cmocka_unit_test(test_outbox_survives_sigkill_offline),
        cmocka_unit_test(test_broker_outage_no_loss),
        cmocka_unit_test(test_tls_and_password),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
