/* scd_config_keys: the key table, defaults, value parsing and formatting. */
#include "daemon/lib/scd_config_keys.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define OFF(f)   offsetof(struct scd_config, f)
#define FSIZE(f) sizeof(((struct scd_config *)0)->f)

static const char *const window_names[] = {"hann", "hamming", "rect", NULL};
static const int window_vals[] = {SCD_CFG_WINDOW_HANN, SCD_CFG_WINDOW_HAMMING, SCD_CFG_WINDOW_RECT};
static const char *const msr_names[] = {"svd", "cross", NULL};
static const int msr_vals[] = {SCD_CFG_MSR_SVD, SCD_CFG_MSR_CROSS};
static const char *const test_names[] = {"ksigma", "ttest", NULL};
static const int test_vals[] = {SCD_CFG_TEST_KSIGMA, SCD_CFG_TEST_TTEST};
static const char *const log_names[] = {"err", "warning", "notice", "info", "debug", NULL};
static const int log_vals[] = {SCD_CFG_LOG_ERR, SCD_CFG_LOG_WARNING, SCD_CFG_LOG_NOTICE,
                               SCD_CFG_LOG_INFO, SCD_CFG_LOG_DEBUG};

/* bridge_id is at most 56 characters so that "scourd-<bridge_id>" fits client_id. */
#define BRIDGE_ID_SIZE (SCD_CONFIG_ID_MAX - 7)

#define K_BOOL(s, n, f)                                                                            \
    {                                                                                              \
        s, n, SCD_KT_BOOL, OFF(f), 0, 0, 0, 0, NULL, NULL                                          \
    }
#define K_NUM(s, n, t, f, lo, hi, fl)                                                              \
    {                                                                                              \
        s, n, t, OFF(f), 0, lo, hi, fl, NULL, NULL                                                 \
    }
#define K_STR(s, n, f, fl)                                                                         \
    {                                                                                              \
        s, n, SCD_KT_STR, OFF(f), FSIZE(f), 0, 0, fl, NULL, NULL                                   \
    }
#define K_STRN(s, n, f, size, fl)                                                                  \
    {                                                                                              \
        s, n, SCD_KT_STR, OFF(f), size, 0, 0, fl, NULL, NULL                                       \
    }
#define K_ENUM(s, n, f, names, vals)                                                               \
    {                                                                                              \
        s, n, SCD_KT_ENUM, OFF(f), 0, 0, 0, 0, names, vals                                         \
    }
#define K_SENSOR(i, pfx)                                                                           \
    K_STR("sensors", pfx "_name", sensors[i].name, 0),                                             \
        K_NUM("sensors", pfx "_scale", SCD_KT_DOUBLE, sensors[i].scale, 1e-12, 1, 0),              \
        K_NUM("sensors", pfx "_sign", SCD_KT_SIGN, sensors[i].sign, -1, 1, 0)

const char *const scd_config_sections[] = {"can",  "sensors", "analysis", "decision", "calibration",
                                           "mqtt", "state",   "log",      NULL};

const struct scd_config_key scd_config_keys[] = {
    K_STR("can", "interface", can.interface, SCD_KF_NOSPACE),
    K_BOOL("can", "fd", can.fd),
    K_NUM("can", "node_s1", SCD_KT_UINT, can.node[0], 1, 127, 0),
    K_NUM("can", "node_s2", SCD_KT_UINT, can.node[1], 1, 127, 0),
    K_NUM("can", "node_s3", SCD_KT_UINT, can.node[2], 1, 127, 0),
    K_NUM("can", "sample_base_id", SCD_KT_HEX, can.sample_base_id, 0, 0x7FF, 0),
    K_NUM("can", "status_base_id", SCD_KT_HEX, can.status_base_id, 0, 0x7FF, 0),
    K_NUM("can", "rcvbuf_bytes", SCD_KT_U32, can.rcvbuf_bytes, 4096, 268435456, 0),
    K_NUM("can", "rx_batch", SCD_KT_UINT, can.rx_batch, 1, 1024, 0),
    K_NUM("can", "node_timeout_s", SCD_KT_DOUBLE, can.node_timeout_s, 0.1, 3600, 0),
    K_NUM("can", "stall_timeout_s", SCD_KT_DOUBLE, can.stall_timeout_s, 1, 86400, 0),
    K_NUM("can", "reopen_s", SCD_KT_DOUBLE, can.reopen_s, 0.1, 3600, 0),

    K_SENSOR(0, "s1"),
    K_SENSOR(1, "s2"),
    K_SENSOR(2, "s3"),

    K_NUM("analysis", "sample_rate_hz", SCD_KT_DOUBLE, analysis.sample_rate_hz, 1, 100000, 0),
    K_NUM("analysis", "segment_s", SCD_KT_DOUBLE, analysis.segment_s, 1, 86400, 0),
    K_NUM("analysis", "segments_per_window", SCD_KT_UINT, analysis.segments_per_window, 1, 1000, 0),
    K_NUM("analysis", "band_low_hz", SCD_KT_DOUBLE, analysis.band_low_hz, 0, 50000,
          SCD_KF_MIN_EXCL),
    K_NUM("analysis", "band_high_hz", SCD_KT_DOUBLE, analysis.band_high_hz, 0, 50000,
          SCD_KF_MIN_EXCL),
    K_NUM("analysis", "welch_nperseg", SCD_KT_UINT, analysis.welch_nperseg, 16, 1048576, 0),
    K_NUM("analysis", "welch_overlap", SCD_KT_DOUBLE, analysis.welch_overlap, 0, 0.95, 0),
    K_NUM("analysis", "welch_nfft", SCD_KT_UINT, analysis.welch_nfft, 16, 1048576, SCD_KF_EVEN),
    K_ENUM("analysis", "welch_window", analysis.window, window_names, window_vals),
    K_BOOL("analysis", "welch_detrend", analysis.welch_detrend),
    K_NUM("analysis", "decimation", SCD_KT_UINT, analysis.decimation, 1, 64, 0),
    K_ENUM("analysis", "msr_estimator", analysis.msr_estimator, msr_names, msr_vals),
    K_NUM("analysis", "max_gap_interp_samples", SCD_KT_UINT, analysis.max_gap_interp_samples, 0,
          1000, 0),
    K_NUM("analysis", "min_valid_fraction", SCD_KT_DOUBLE, analysis.min_valid_fraction, 0, 1,
          SCD_KF_MIN_EXCL),

    K_NUM("decision", "baseline_windows", SCD_KT_UINT, decision.baseline_windows, 1, 1000, 0),
    K_NUM("decision", "current_windows", SCD_KT_UINT, decision.current_windows, 1, 16, 0),
    K_ENUM("decision", "test", decision.test, test_names, test_vals),
    K_NUM("decision", "k", SCD_KT_DOUBLE, decision.k, 0, 100, SCD_KF_MIN_EXCL),
    K_NUM("decision", "alpha", SCD_KT_DOUBLE, decision.alpha, 0, 0.5, SCD_KF_MIN_EXCL),
    K_NUM("decision", "min_rel_change_f", SCD_KT_DOUBLE, decision.min_rel_change_f, 0, 1,
          SCD_KF_MAX_EXCL),
    K_NUM("decision", "min_rel_change_msr", SCD_KT_DOUBLE, decision.min_rel_change_msr, 0, 1,
          SCD_KF_MAX_EXCL),
    K_NUM("decision", "raise_windows", SCD_KT_UINT, decision.raise_windows, 1, 1000, 0),
    K_NUM("decision", "clear_windows", SCD_KT_UINT, decision.clear_windows, 1, 1000, 0),
    K_NUM("decision", "min_window_segments", SCD_KT_UINT, decision.min_window_segments, 2, 1000, 0),

    {"calibration", "point", SCD_KT_CAL, OFF(calibration), 0, 0, 0, 0, NULL, NULL},

    K_STR("mqtt", "host", mqtt.host, SCD_KF_NOSPACE),
    K_NUM("mqtt", "port", SCD_KT_UINT, mqtt.port, 1, 65535, 0),
    K_STRN("mqtt", "bridge_id", mqtt.bridge_id, BRIDGE_ID_SIZE, SCD_KF_IDENT),
    K_STR("mqtt", "base_topic", mqtt.base_topic, SCD_KF_TOPIC | SCD_KF_DERIVED),
    K_STR("mqtt", "client_id", mqtt.client_id, SCD_KF_IDENT | SCD_KF_DERIVED),
    K_NUM("mqtt", "keepalive_s", SCD_KT_UINT, mqtt.keepalive_s, 5, 3600, 0),
    K_NUM("mqtt", "qos", SCD_KT_UINT, mqtt.qos, 0, 2, 0),
    K_STR("mqtt", "username", mqtt.username, SCD_KF_EMPTY_OK),
    K_STR("mqtt", "password_file", mqtt.password_file, SCD_KF_EMPTY_OK),
    K_BOOL("mqtt", "tls", mqtt.tls),
    K_STR("mqtt", "tls_ca_file", mqtt.tls_ca_file, SCD_KF_EMPTY_OK),
    K_STR("mqtt", "tls_cert_file", mqtt.tls_cert_file, SCD_KF_EMPTY_OK),
    K_STR("mqtt", "tls_key_file", mqtt.tls_key_file, SCD_KF_EMPTY_OK),
    K_NUM("mqtt", "reconnect_min_s", SCD_KT_UINT, mqtt.reconnect_min_s, 1, 3600, 0),
    K_NUM("mqtt", "reconnect_max_s", SCD_KT_UINT, mqtt.reconnect_max_s, 1, 3600, 0),
    K_NUM("mqtt", "health_interval_s", SCD_KT_UINT, mqtt.health_interval_s, 1, 86400, 0),

    K_STR("state", "directory", state.directory, 0),
    K_NUM("state", "history_max", SCD_KT_UINT, state.history_max, 1, 10000000, 0),
    K_NUM("state", "outbox_max_bytes", SCD_KT_U64, state.outbox_max_bytes, 4096, 1073741824, 0),

    K_ENUM("log", "level", log.level, log_names, log_vals),
};

const size_t scd_config_nkeys = sizeof(scd_config_keys) / sizeof(scd_config_keys[0]);

void scd_config_defaults(struct scd_config *cfg)
{
    memset(cfg, 0, sizeof(*cfg));
    strcpy(cfg->can.interface, "can0");
    cfg->can.fd = false;
    for (unsigned i = 0; i < SCD_CONFIG_NSENSORS; i++) {
        cfg->can.node[i] = i + 1;
        snprintf(cfg->sensors[i].name, sizeof(cfg->sensors[i].name), "S%u", i + 1);
        cfg->sensors[i].scale = 1e-5;
        cfg->sensors[i].sign = 1;
    }
    cfg->can.sample_base_id = 0x180;
    cfg->can.status_base_id = 0x280;
    cfg->can.rcvbuf_bytes = 2097152;
    cfg->can.rx_batch = 64;
    cfg->can.node_timeout_s = 5;
    cfg->can.stall_timeout_s = 60;
    cfg->can.reopen_s = 1;

    cfg->analysis.sample_rate_hz = 100;
    cfg->analysis.segment_s = 100;
    cfg->analysis.segments_per_window = 10;
    cfg->analysis.band_low_hz = 0.8;
    cfg->analysis.band_high_hz = 3.0;
    cfg->analysis.welch_nperseg = 2048;
    cfg->analysis.welch_overlap = 0.5;
    cfg->analysis.welch_nfft = 8192;
    cfg->analysis.window = SCD_CFG_WINDOW_HANN;
    cfg->analysis.welch_detrend = true;
    cfg->analysis.decimation = 1;
    cfg->analysis.msr_estimator = SCD_CFG_MSR_CROSS;
    cfg->analysis.max_gap_interp_samples = 0;
    cfg->analysis.min_valid_fraction = 1.0;

    cfg->decision.baseline_windows = 5;
    cfg->decision.current_windows = 2;
    cfg->decision.test = SCD_CFG_TEST_TTEST;
    cfg->decision.k = 2.576; /* two-sided normal quantile of 0.01 */
    cfg->decision.alpha = 0.01;
    cfg->decision.min_rel_change_f = 0.005;
    cfg->decision.min_rel_change_msr = 0.015;
    cfg->decision.raise_windows = 2;
    cfg->decision.clear_windows = 3;
    cfg->decision.min_window_segments = 6;

    cfg->calibration.n = 0;

    strcpy(cfg->mqtt.host, "localhost");
    cfg->mqtt.port = 1883;
    strcpy(cfg->mqtt.bridge_id, "bridge1");
    strcpy(cfg->mqtt.base_topic, "scourwatch/bridge1");
    strcpy(cfg->mqtt.client_id, "scourd-bridge1");
    cfg->mqtt.keepalive_s = 60;
    cfg->mqtt.qos = 1;
    cfg->mqtt.tls = false;
    cfg->mqtt.reconnect_min_s = 1;
    cfg->mqtt.reconnect_max_s = 60;
    cfg->mqtt.health_interval_s = 60;

    strcpy(cfg->state.directory, "/var/lib/scourd");
    cfg->state.history_max = 100000;
    cfg->state.outbox_max_bytes = 16777216;

    cfg->log.level = SCD_CFG_LOG_INFO;
}

int scd_config_key_find(const char *section, const char *name)
{
    for (size_t i = 0; i < scd_config_nkeys; i++)
        if (strcmp(scd_config_keys[i].section, section) == 0 &&
            strcmp(scd_config_keys[i].name, name) == 0)
            return (int)i;
    return -1;
}

bool scd_config_section_known(const char *section)
{
    for (size_t i = 0; scd_config_sections[i]; i++)
        if (strcmp(scd_config_sections[i], section) == 0)
            return true;
    return false;
}

int scd_config_fail(const struct scd_config_msg *m, unsigned line, const char *section,
                    const char *key, const char *fmt, ...)
{
    if (!m->err || m->errlen == 0)
        return -EINVAL;
    char where[64], what[2 * SCD_CONFIG_LINE_MAX + 64], text[1024];
    where[0] = '\0';
    if (m->file && line)
        snprintf(where, sizeof(where), ":%u: ", line);
    else if (m->file)
        snprintf(where, sizeof(where), ": ");
    if (section && key)
        snprintf(what, sizeof(what), "[%s] %s: ", section, key);
    else if (section)
        snprintf(what, sizeof(what), "[%s]: ", section);
    else if (key)
        snprintf(what, sizeof(what), "%s: ", key);
    else
        what[0] = '\0';
    va_list ap;
    va_start(ap, fmt);
    /* clang-analyzer 14 reports ap as uninitialised on some paths when analysing several
     * files in one run: a false positive (va_start is right above). */
    vsnprintf(text, sizeof(text), fmt, ap); // NOLINT(clang-analyzer-valist.Uninitialized)
    va_end(ap);
    snprintf(m->err, m->errlen, "%s%s%s%s", m->file ? m->file : "", where, what, text);
    return -EINVAL;
}

const char *scd_config_fmt_double(char buf[32], double x)
{
    /* Fewest significant digits that read back; then, for |x| < 1e15, enough precision that
     * %g does not switch to an exponent for whole numbers (60, not 6e+01). */
    int prec = 1;
    for (; prec < 17; prec++) {
        snprintf(buf, 32, "%.*g", prec, x);
        if (strtod(buf, NULL) == x)
            break;
    }
    if (isfinite(x) && fabs(x) >= 1 && fabs(x) < 1e15) {
        int exp10 = (int)floor(log10(fabs(x)));
        if (exp10 + 1 > prec)
            prec = exp10 + 1;
    }
    snprintf(buf, 32, "%.*g", prec, x);
    return buf;
}

#define KPTR(k, cfg, type)  ((type *)(void *)((char *)(cfg) + (k)->off))
#define KCPTR(k, cfg, type) ((const type *)(const void *)((const char *)(cfg) + (k)->off))

static const char *enum_name(const struct scd_config_key *k, int v)
{
    for (size_t i = 0; k->enum_names[i]; i++)
        if (k->enum_vals[i] == v)
            return k->enum_names[i];
    return NULL;
}

const char *scd_config_fmt_value(const struct scd_config_key *k, const struct scd_config *cfg,
                                 char *buf, size_t size)
{
    char d[32];
    const char *s;
    switch (k->type) {
    case SCD_KT_BOOL:
        snprintf(buf, size, "%s", *KCPTR(k, cfg, bool) ? "true" : "false");
        break;
    case SCD_KT_UINT:
        snprintf(buf, size, "%u", *KCPTR(k, cfg, unsigned));
        break;
    case SCD_KT_U32:
        snprintf(buf, size, "%" PRIu32, *KCPTR(k, cfg, uint32_t));
        break;
    case SCD_KT_HEX:
        snprintf(buf, size, "0x%03" PRIX32, *KCPTR(k, cfg, uint32_t));
        break;
    case SCD_KT_U64:
        snprintf(buf, size, "%" PRIu64, *KCPTR(k, cfg, uint64_t));
        break;
    case SCD_KT_SIGN:
        snprintf(buf, size, "%+d", *KCPTR(k, cfg, int));
        break;
    case SCD_KT_DOUBLE:
        snprintf(buf, size, "%s", scd_config_fmt_double(d, *KCPTR(k, cfg, double)));
        break;
    case SCD_KT_STR:
        snprintf(buf, size, "%.*s", (int)k->size, KCPTR(k, cfg, char));
        break;
    case SCD_KT_ENUM:
        s = enum_name(k, *KCPTR(k, cfg, int));
        if (s)
            snprintf(buf, size, "%s", s);
        else
            snprintf(buf, size, "%d", *KCPTR(k, cfg, int));
        break;
    case SCD_KT_CAL:
        snprintf(buf, size, "?");
        break;
    }
    return buf;
}

/* Range text of key k for messages: "1 <= x <= 65535", "0 < x <= 1", "-1 or +1". */
static const char *range_text(const struct scd_config_key *k, char *buf, size_t size)
{
    char lo[32], hi[32];
    if (k->type == SCD_KT_SIGN) {
        snprintf(buf, size, "-1 or +1");
        return buf;
    }
    if (k->type == SCD_KT_HEX) {
        snprintf(lo, sizeof(lo), "0x%03X", (unsigned)k->min);
        snprintf(hi, sizeof(hi), "0x%03X", (unsigned)k->max);
    } else {
        scd_config_fmt_double(lo, k->min);
        scd_config_fmt_double(hi, k->max);
    }
    snprintf(buf, size, "%s %s x %s %s", lo, (k->flags & SCD_KF_MIN_EXCL) ? "<" : "<=",
             (k->flags & SCD_KF_MAX_EXCL) ? "<" : "<=", hi);
    return buf;
}

static bool in_range(const struct scd_config_key *k, double v)
{
    if (k->type == SCD_KT_SIGN)
        return v == 1 || v == -1;
    if ((k->flags & SCD_KF_MIN_EXCL) ? !(v > k->min) : !(v >= k->min))
        return false;
    if ((k->flags & SCD_KF_MAX_EXCL) ? !(v < k->max) : !(v <= k->max))
        return false;
    return true;
}

/* valtext: how the value is shown in the message. */
static int check_num(const struct scd_config_key *k, double v, const char *valtext,
                     const struct scd_config_msg *m, unsigned line)
{
    char r[96];
    if (!in_range(k, v))
        return scd_config_fail(m, line, k->section, k->name, "value %s out of range (%s)", valtext,
                               range_text(k, r, sizeof(r)));
    if ((k->flags & SCD_KF_EVEN) && fmod(v, 2) != 0)
        return scd_config_fail(m, line, k->section, k->name, "value %s is not even", valtext);
    return 0;
}

static int check_str(const struct scd_config_key *k, const char *s, const struct scd_config_msg *m,
                     unsigned line)
{
    size_t len = strnlen(s, k->size);
    if (len >= k->size)
        return scd_config_fail(m, line, k->section, k->name,
                               "value too long (at most %zu characters)", k->size - 1);
    if (len == 0) {
        if (k->flags & SCD_KF_EMPTY_OK)
            return 0;
        return scd_config_fail(m, line, k->section, k->name, "empty value");
    }
    for (size_t i = 0; i < len; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c < 0x20 || c == 0x7f)
            return scd_config_fail(m, line, k->section, k->name,
                                   "control character 0x%02X in value", c);
        if ((k->flags & SCD_KF_IDENT) && !isalnum(c) && c != '-' && c != '_')
            return scd_config_fail(m, line, k->section, k->name,
                                   "invalid character '%c' (letters, digits, '-' and '_' only)", c);
        if ((k->flags & SCD_KF_NOSPACE) && isspace(c))
            return scd_config_fail(m, line, k->section, k->name, "whitespace in value");
        if ((k->flags & SCD_KF_TOPIC) && (c == '+' || c == '#'))
            return scd_config_fail(m, line, k->section, k->name, "'%c' is not allowed in a topic",
                                   c);
        /* What the file syntax cannot express (so print -> parse would differ). */
        if (c == ';' && i > 0 && isspace((unsigned char)s[i - 1]))
            return scd_config_fail(m, line, k->section, k->name,
                                   "' ;' in value (it would start a comment)");
    }
    if (s[0] == ';') /* printed as "key = ;...", which reads as an empty value and a comment */
        return scd_config_fail(m, line, k->section, k->name,
                               "value starting with ';' (it would read as a comment)");
    if (isspace((unsigned char)s[0]) || isspace((unsigned char)s[len - 1]))
        return scd_config_fail(m, line, k->section, k->name, "leading or trailing whitespace");
    if ((k->flags & SCD_KF_TOPIC) && (s[0] == '/' || s[len - 1] == '/'))
        return scd_config_fail(m, line, k->section, k->name, "leading or trailing '/' in topic");
    return 0;
}

int scd_config_check_value(const struct scd_config_key *k, const struct scd_config *cfg,
                           const struct scd_config_msg *m, unsigned line)
{
    char v[64];
    switch (k->type) {
    case SCD_KT_BOOL:
    case SCD_KT_CAL:
        return 0;
    case SCD_KT_UINT:
        return check_num(k, *KCPTR(k, cfg, unsigned), scd_config_fmt_value(k, cfg, v, sizeof(v)), m,
                         line);
    case SCD_KT_U32:
    case SCD_KT_HEX:
        return check_num(k, *KCPTR(k, cfg, uint32_t), scd_config_fmt_value(k, cfg, v, sizeof(v)), m,
                         line);
    case SCD_KT_U64:
        return check_num(k, (double)*KCPTR(k, cfg, uint64_t),
                         scd_config_fmt_value(k, cfg, v, sizeof(v)), m, line);
    case SCD_KT_SIGN:
        return check_num(k, *KCPTR(k, cfg, int), scd_config_fmt_value(k, cfg, v, sizeof(v)), m,
                         line);
    case SCD_KT_DOUBLE: {
        double d = *KCPTR(k, cfg, double);
        if (!isfinite(d))
            return scd_config_fail(m, line, k->section, k->name, "value is not a finite number");
        return check_num(k, d, scd_config_fmt_value(k, cfg, v, sizeof(v)), m, line);
    }
    case SCD_KT_STR:
        return check_str(k, KCPTR(k, cfg, char), m, line);
    case SCD_KT_ENUM:
        if (!enum_name(k, *KCPTR(k, cfg, int)))
            return scd_config_fail(m, line, k->section, k->name, "invalid value %d",
                                   *KCPTR(k, cfg, int));
        return 0;
    }
    return 0;
}

/* Strict decimal (or, if hex_ok, 0x...) integer: optional sign, digits, nothing else.
 * 0, -EINVAL (not an integer), -ERANGE (does not fit long long). */
static int parse_ll(const char *s, bool hex_ok, long long *ret)
{
    const char *p = s;
    int base = 10;
    if (*p == '+' || *p == '-')
        p++;
    if (hex_ok && p == s && p[0] == '0' && (p[1] == 'x' || p[1] == 'X')) {
        base = 16;
        p += 2;
    }
    if (!*p)
        return -EINVAL;
    for (const char *q = p; *q; q++)
        if (base == 16 ? !isxdigit((unsigned char)*q) : !isdigit((unsigned char)*q))
            return -EINVAL;
    errno = 0;
    char *end;
    long long v = strtoll(base == 16 ? p : s, &end, base);
    if (errno == ERANGE)
        return -ERANGE;
    if (*end)
        return -EINVAL;
    *ret = v;
    return 0;
}

/* Strict finite decimal number. 0, -EINVAL, -EDOM (nan/inf), -ERANGE (overflow). */
static int parse_double(const char *s, double *ret)
{
    bool digit = false;
    if (strcasestr(s, "nan") || strcasestr(s, "inf"))
        return -EDOM;
    for (const char *q = s; *q; q++) {
        if (isdigit((unsigned char)*q))
            digit = true;
        else if (!strchr("+-.eE", *q))
            return -EINVAL;
    }
    if (!digit)
        return -EINVAL;
    errno = 0;
    char *end;
    double v = strtod(s, &end);
    if (end == s || *end)
        return -EINVAL;
    if (errno == ERANGE && fabs(v) == HUGE_VAL)
        return -ERANGE;
    if (!isfinite(v))
        return -EDOM;
    *ret = v;
    return 0;
}

static int parse_number_failed(const struct scd_config_key *k, int r, const char *text,
                               const char *what, const struct scd_config_msg *m, unsigned line)
{
    char rt[96];
    if (r == -ERANGE)
        return scd_config_fail(m, line, k->section, k->name, "value %s out of range (%s)", text,
                               range_text(k, rt, sizeof(rt)));
    if (r == -EDOM)
        return scd_config_fail(m, line, k->section, k->name, "'%s' is not a finite number", text);
    return scd_config_fail(m, line, k->section, k->name, "invalid %s '%s'", what, text);
}

static int parse_enum(const struct scd_config_key *k, const char *text, int *ret,
                      const struct scd_config_msg *m, unsigned line)
{
    size_t n = 0;
    char list[128] = "";
    for (size_t i = 0; k->enum_names[i]; i++) {
        if (strcasecmp(text, k->enum_names[i]) == 0) {
            *ret = k->enum_vals[i];
            return 0;
        }
        n++;
    }
    size_t len = 0;
    for (size_t i = 0; i < n; i++)
        len += (size_t)snprintf(list + len, sizeof(list) - len, "%s%s",
                                i == 0 ? "" : (i + 1 == n ? " or " : ", "), k->enum_names[i]);
    return scd_config_fail(m, line, k->section, k->name, "invalid value '%s' (expected %s)", text,
                           list);
}

int scd_config_parse_value(const struct scd_config_key *k, const char *text, struct scd_config *cfg,
                           const struct scd_config_msg *m, unsigned line)
{
    long long ll = 0;
    double d = 0;
    int r, e;

    if (!*text && k->type != SCD_KT_STR)
        return scd_config_fail(m, line, k->section, k->name, "empty value");
    switch (k->type) {
    case SCD_KT_BOOL: {
        static const char *const yes[] = {"true", "yes", "1"}, *const no[] = {"false", "no", "0"};
        for (size_t i = 0; i < 3; i++) {
            if (strcasecmp(text, yes[i]) == 0 || strcasecmp(text, no[i]) == 0) {
                *KPTR(k, cfg, bool) = strcasecmp(text, yes[i]) == 0;
                return 0;
            }
        }
        return scd_config_fail(m, line, k->section, k->name,
                               "invalid boolean '%s' (expected true, false, yes, no, 1 or 0)",
                               text);
    }
    case SCD_KT_UINT:
    case SCD_KT_U32:
    case SCD_KT_HEX:
    case SCD_KT_U64:
    case SCD_KT_SIGN:
        r = parse_ll(text, k->type == SCD_KT_HEX, &ll);
        if (r < 0)
            return parse_number_failed(k, r, text, "integer", m, line);
        /* Range first, so that the store below never truncates. Every bound is < 2^53. */
        if (!in_range(k, (double)ll)) {
            char rt[96];
            return scd_config_fail(m, line, k->section, k->name, "value %s out of range (%s)", text,
                                   range_text(k, rt, sizeof(rt)));
        }
        if (k->type == SCD_KT_UINT)
            *KPTR(k, cfg, unsigned) = (unsigned)ll;
        else if (k->type == SCD_KT_U32 || k->type == SCD_KT_HEX)
            *KPTR(k, cfg, uint32_t) = (uint32_t)ll;
        else if (k->type == SCD_KT_U64)
            *KPTR(k, cfg, uint64_t) = (uint64_t)ll;
        else
            *KPTR(k, cfg, int) = (int)ll;
        return scd_config_check_value(k, cfg, m, line);
    case SCD_KT_DOUBLE:
        r = parse_double(text, &d);
        if (r < 0)
            return parse_number_failed(k, r, text, "number", m, line);
        if (!in_range(k, d)) {
            char rt[96];
            return scd_config_fail(m, line, k->section, k->name, "value %s out of range (%s)", text,
                                   range_text(k, rt, sizeof(rt)));
        }
        *KPTR(k, cfg, double) = d;
        return 0;
    case SCD_KT_STR: {
        char *dst = KPTR(k, cfg, char);
        size_t len = strlen(text);
        if (len == 0 && (k->flags & SCD_KF_DERIVED)) {
            memset(dst, 0, k->size);
            return 0;
        }
        if (len >= k->size)
            return scd_config_fail(m, line, k->section, k->name,
                                   "value too long (at most %zu characters)", k->size - 1);
        e = check_str(k, text, m, line);
        if (e < 0)
            return e;
        memset(dst, 0, k->size);
        memcpy(dst, text, len + 1);
        return 0;
    }
    case SCD_KT_ENUM:
        return parse_enum(k, text, KPTR(k, cfg, int), m, line);
    case SCD_KT_CAL:
        break;
    }
    return -EINVAL;
}

bool scd_config_equal(const struct scd_config *a, const struct scd_config *b)
{
    for (size_t i = 0; i < scd_config_nkeys; i++) {
        const struct scd_config_key *k = &scd_config_keys[i];
        switch (k->type) {
        case SCD_KT_BOOL:
            if (*KCPTR(k, a, bool) != *KCPTR(k, b, bool))
                return false;
            break;
        case SCD_KT_UINT:
            if (*KCPTR(k, a, unsigned) != *KCPTR(k, b, unsigned))
                return false;
            break;
        case SCD_KT_U32:
        case SCD_KT_HEX:
            if (*KCPTR(k, a, uint32_t) != *KCPTR(k, b, uint32_t))
                return false;
            break;
        case SCD_KT_U64:
            if (*KCPTR(k, a, uint64_t) != *KCPTR(k, b, uint64_t))
                return false;
            break;
        case SCD_KT_SIGN:
        case SCD_KT_ENUM:
            if (*KCPTR(k, a, int) != *KCPTR(k, b, int))
                return false;
            break;
        case SCD_KT_DOUBLE:
            if (*KCPTR(k, a, double) != *KCPTR(k, b, double))
                return false;
            break;
        case SCD_KT_STR:
            if (strncmp(KCPTR(k, a, char), KCPTR(k, b, char), k->size) != 0)
                return false;
            break;
        case SCD_KT_CAL:
            if (a->calibration.n != b->calibration.n)
                return false;
            for (size_t j = 0; j < a->calibration.n && j < SCD_CONFIG_CAL_MAX; j++) {
                const struct scd_config_cal_point *p = &a->calibration.point[j];
                const struct scd_config_cal_point *q = &b->calibration.point[j];
                if (p->depth_m != q->depth_m || p->msr != q->msr || p->f_hz != q->f_hz)
                    return false;
            }
            break;
        }
    }
    return true;
}

const char *scd_config_window_name(enum scd_cfg_window w)
{
    return enum_name(&scd_config_keys[scd_config_key_find("analysis", "welch_window")], (int)w);
}

const char *scd_config_msr_name(enum scd_cfg_msr e)
{
    return enum_name(&scd_config_keys[scd_config_key_find("analysis", "msr_estimator")], (int)e);
}

const char *scd_config_test_name(enum scd_cfg_test t)
{
    return enum_name(&scd_config_keys[scd_config_key_find("decision", "test")], (int)t);
}

const char *scd_config_log_level_name(enum scd_cfg_log_level l)
{
    return enum_name(&scd_config_keys[scd_config_key_find("log", "level")], (int)l);
}
