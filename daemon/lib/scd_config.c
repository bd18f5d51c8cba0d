/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_config: reading (inih), printing and validating the daemon configuration.
 *
 * Line numbers. inih reports a line number to the handler only when the LIBRARY was built with
 * INI_HANDLER_LINENO (Debian's is not, and a mismatch would read garbage), so this module counts
 * lines itself: inih is fed through ini_parse_stream() with our own reader, which hands inih
 * exactly one line of the text per call. The handler for a line always runs before the next
 * reader call, so the reader's count is the line of every handler call. inih's own return value
 * (the first line it found malformed) uses the same count.
 *
 * The reader also strips leading whitespace (so inih never sees a continuation line), refuses
 * overlong lines itself (inih would split them and count the pieces as lines), and checks
 * section headers (inih does not tell the handler about them, so an empty unknown section would
 * go unnoticed).
 */
#include "daemon/lib/scd_config.h"

#include <ctype.h>
#include <assert.h>
#include <errno.h>
#include <fcntl.h>
#include <ini.h>
#include <locale.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "daemon/lib/scd_config_keys.h"
#include "daemon/lib/scd_mqtt_util.h"
#include "drivers/drv_ini.h"
#include "drivers/drv_text.h"

#if INI_HANDLER_LINENO
#error "scd_config counts lines itself; build without INI_HANDLER_LINENO (see above)"
#endif

_Static_assert(sizeof(enum scd_cfg_window) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum scd_cfg_msr) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum scd_cfg_test) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum scd_cfg_log_level) == sizeof(int), "enums are stored as int");

#define NKEYS_MAX 128

struct parse_state {
    struct scd_config cfg;
    struct scd_config_msg msg;
    const char *pos;  /* next unread character of the text */
    unsigned lineno;  /* lines handed to inih so far */
    unsigned errline; /* line of the first error found by the reader or handler, 0 = none */
    unsigned key_lines[NKEYS_MAX];
    unsigned cal_lines[SCD_CONFIG_CAL_MAX];
};

/* ---- C locale for strtod/printf, whatever the program set ---------------------------------- */

struct c_locale {
    locale_t c, old;
};

static int c_locale_enter(struct c_locale *l)
{
    l->c = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    if (l->c == (locale_t)0)
        return -ENOMEM;
    l->old = uselocale(l->c);
    return 0;
}

static void c_locale_leave(struct c_locale *l)
{
    uselocale(l->old);
    freelocale(l->c);
}

/* ---- "did you mean" ----------------------------------------------------------------------------
 */

/* Optimal string alignment distance (insertions, deletions, substitutions, adjacent
 * transpositions): "cna" is one edit from "can". */
static unsigned edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    unsigned d[40][40];
    if (la >= 40 || lb >= 40)
        return 99;
    for (size_t i = 0; i <= la; i++)
        d[i][0] = (unsigned)i;
    for (size_t j = 0; j <= lb; j++)
        d[0][j] = (unsigned)j;
    for (size_t i = 1; i <= la; i++) {
        for (size_t j = 1; j <= lb; j++) {
            unsigned best = d[i - 1][j - 1] + (a[i - 1] != b[j - 1]);
            if (d[i - 1][j] + 1 < best)
                best = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < best)
                best = d[i][j - 1] + 1;
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
                d[i - 2][j - 2] + 1 < best)
                best = d[i - 2][j - 2] + 1;
            d[i][j] = best;
        }
    }
    return d[la][lb];
}

/* Close enough to suggest: at most 2 edits, and at most half the candidate's length. */
static bool similar(const char *typed, const char *cand)
{
    unsigned d = edit_distance(typed, cand);
    return d <= 2 && 2 * (size_t)d <= strlen(cand);
}

static int fail_unknown_key(struct parse_state *st, const char *section, const char *name)
{
    const char *best = NULL, *best_sec = NULL;
    unsigned bestd = 99;
    for (size_t i = 0; i < scd_config_nkeys; i++) {
        const struct scd_config_key *k = &scd_config_keys[i];
        unsigned d = edit_distance(name, k->name);
        bool same = strcmp(k->section, section) == 0;
        /* Same section: a near miss. Another section: only the exact name. */
        if ((same && similar(name, k->name) && d < bestd) || (!same && d == 0 && !best)) {
            best = k->name;
            best_sec = same ? NULL : k->section;
            bestd = same ? d : 98;
        }
    }
    if (best && best_sec)
        return scd_config_fail(&st->msg, st->lineno, section, name,
                               "unknown key (did you mean [%s] %s?)", best_sec, best);
    if (best)
        return scd_config_fail(&st->msg, st->lineno, section, name,
                               "unknown key (did you mean %s?)", best);
    return scd_config_fail(&st->msg, st->lineno, section, name, "unknown key");
}

static int fail_unknown_section(struct parse_state *st, const char *section)
{
    /* A padded "[ can ]" names section " can " for inih: suggest the trimmed name. */
    char t[64];
    size_t a = 0, b = strlen(section);
    while (a < b && isspace((unsigned char)section[a]))
        a++;
    while (b > a && isspace((unsigned char)section[b - 1]))
        b--;
    snprintf(t, sizeof(t), "%.*s", (int)(b - a), section + a);
    for (size_t i = 0; scd_config_sections[i].name; i++)
        if (strcmp(t, scd_config_sections[i].name) == 0 || similar(t, scd_config_sections[i].name))
            return scd_config_fail(&st->msg, st->lineno, section, NULL,
                                   "unknown section (did you mean [%s]?)",
                                   scd_config_sections[i].name);
    return scd_config_fail(&st->msg, st->lineno, section, NULL, "unknown section");
}

/* ---- inih callbacks ----------------------------------------------------------------------------
 */

static void set_error_line(struct parse_state *st)
{
    if (!st->errline)
        st->errline = st->lineno;
}

/* inih's own scan for a character or an inline comment (';' after whitespace). */
static const char *find_char_or_comment(const char *s, const char *end, char c)
{
    bool was_space = false;
    for (; s < end; s++) {
        if (*s == c || (was_space && *s == ';'))
            return s;
        was_space = isspace((unsigned char)*s);
    }
    return end;
}

static void check_section_line(struct parse_state *st, const char *s, size_t n)
{
    while (n > 0 && isspace((unsigned char)s[n - 1]))
        n--;
    if (n == 0 || s[0] != '[')
        return;
    const char *close = find_char_or_comment(s + 1, s + n, ']');
    if (close == s + n || *close != ']')
        return; /* inih reports it as malformed; classified after the parse */
    char name[SCD_CONFIG_LINE_MAX + 1];
    snprintf(name, sizeof(name), "%.*s", (int)(close - s - 1), s + 1);
    if (!scd_config_section_known(name)) {
        fail_unknown_section(st, name);
        set_error_line(st);
        return;
    }
    /* inih ignores whatever follows the ']': allow only a comment there. */
    const char *t = close + 1, *end = s + n;
    while (t < end && isspace((unsigned char)*t))
        t++;
    if (t < end && !((*t == ';' && isspace((unsigned char)t[-1])) || *t == '#')) {
        scd_config_fail(&st->msg, st->lineno, name, NULL, "text after ']'");
        set_error_line(st);
    }
}

static char *reader(char *str, int num, void *stream)
{
    struct parse_state *st = stream;
    size_t len; /* without the CR of a CRLF file; inih would strip it anyway */
    const char *s = num < 3 ? NULL : drv_ini_next_line(&st->pos, &st->lineno, &len);
    if (!s)
        return NULL;

    if (st->lineno == 1 && len >= 3 && (unsigned char)s[0] == 0xEF && (unsigned char)s[1] == 0xBB &&
        (unsigned char)s[2] == 0xBF) {
        s += 3; /* UTF-8 byte order mark */
        len -= 3;
    }
    size_t limit = SCD_CONFIG_LINE_MAX;
    if ((size_t)num - 2 < limit)
        limit = (size_t)num - 2;
    if (len > limit) {
        if (!st->errline) {
            scd_config_fail(&st->msg, st->lineno, NULL, NULL, "line longer than %zu characters",
                            limit);
            set_error_line(st);
        }
        strcpy(str, "\n");
        return str;
    }
    while (len > 0 && isspace((unsigned char)*s)) { /* also a stray CR: no continuation */
        s++;
        len--;
    }
    if (!st->errline)
        check_section_line(st, s, len);
    memcpy(str, s, len);
    str[len] = '\n';
    str[len + 1] = '\0';
    return str;
}

static int parse_cal_point(struct parse_state *st, const char *value)
{
    struct scd_config *cfg = &st->cfg;
    const char *s = "calibration", *k = "point";
    double v[5] = {0};

    if (cfg->calibration.n >= SCD_CONFIG_CAL_MAX)
        return scd_config_fail(&st->msg, st->lineno, s, k, "more than %d points",
                               SCD_CONFIG_CAL_MAX);
    int nv = drv_text_double_list(value, v, 5);
    if (nv != 3 && nv != 5)
        return scd_config_fail(&st->msg, st->lineno, s, k,
                               "expected 'depth_m, msr, f_hz[, sd_rel_msr, sd_rel_f]', got '%s'",
                               value);
    size_t i = cfg->calibration.n;
    if (i == 0)
        cfg->calibration.band = nv == 5;
    else if (cfg->calibration.band != (nv == 5))
        return scd_config_fail(&st->msg, st->lineno, s, k,
                               "%d values, the first point had %d: every point has the band "
                               "(5 values) or none does (3)",
                               nv, cfg->calibration.band ? 5 : 3);
    cfg->calibration.point[i].depth_m = v[0];
    cfg->calibration.point[i].msr = v[1];
    cfg->calibration.point[i].f_hz = v[2];
    cfg->calibration.point[i].sd_rel_msr = v[3];
    cfg->calibration.point[i].sd_rel_f = v[4];
    int r = scd_config_check_cal_point(cfg, i, &st->msg, st->lineno);
    if (r < 0)
        return r;
    cfg->calibration.n++;
    st->cal_lines[i] = st->lineno;
    return 0;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    struct parse_state *st = user;
    int r;
    if (st->errline)
        return 1; /* only the first error is reported */
    if (!*name) {
        r = scd_config_fail(&st->msg, st->lineno, NULL, NULL, "no key name before '='");
    } else if (!*section) {
        r = scd_config_fail(&st->msg, st->lineno, NULL, name, "key before any [section]");
    } else if (!scd_config_section_known(section)) {
        r = fail_unknown_section(st, section); /* not reached: the reader saw the header */
    } else if (strcmp(section, "mqtt") == 0 && strcmp(name, "password") == 0) {
        r = scd_config_fail(&st->msg, st->lineno, section, name,
                            "inline passwords are not accepted; put the password in a file "
                            "named by password_file");
    } else {
        int i = scd_config_key_find(section, name);
        if (i < 0) {
            r = fail_unknown_key(st, section, name);
        } else if (scd_config_keys[i].type == SCD_KT_CAL) {
            r = parse_cal_point(st, value);
        } else if (st->key_lines[i]) {
            r = scd_config_fail(&st->msg, st->lineno, section, name,
                                "duplicate key (first set at line %u)", st->key_lines[i]);
        } else {
            r = scd_config_parse_value(&scd_config_keys[i], value, &st->cfg, &st->msg, st->lineno);
            if (r == 0)
                st->key_lines[i] = st->lineno;
        }
    }
    if (r < 0) {
        set_error_line(st);
        return 0;
    }
    return 1;
}

/* inih found line n malformed: say how, from the text of that line. */
static int fail_syntax(struct parse_state *st, const char *text, unsigned n)
{
    const char *s = text;
    for (unsigned l = 1; l < n && s; l++) {
        s = strchr(s, '\n');
        if (s)
            s++;
    }
    while (s && (*s == ' ' || *s == '\t'))
        s++;
    if (s && *s == '[')
        return scd_config_fail(&st->msg, n, NULL, NULL, "section header without closing ']'");
    return scd_config_fail(&st->msg, n, NULL, NULL,
                           "expected 'key = value', '[section]' or a comment");
}

/* bridge_id is at most SCD_MQTT_BRIDGE_ID_MAX characters (the table's buffer size), so both
 * always fit. */
static void derive(struct scd_config *cfg)
{
    if (!cfg->mqtt.base_topic[0])
        scd_mqtt_default_base(cfg->mqtt.bridge_id, cfg->mqtt.base_topic,
                              sizeof(cfg->mqtt.base_topic));
    if (!cfg->mqtt.client_id[0])
        scd_mqtt_default_client_id(cfg->mqtt.bridge_id, cfg->mqtt.client_id,
                                   sizeof(cfg->mqtt.client_id));
}

void scd_config_defaults(struct scd_config *cfg)
{
    memset(cfg, 0, sizeof(*cfg));
    char err[256];
    struct scd_config_msg m = {.err = err, .errlen = sizeof(err)};
    for (size_t i = 0; i < scd_config_nkeys; i++) {
        const struct scd_config_key *k = &scd_config_keys[i];
        if (!k->def)
            continue;
        int r = scd_config_parse_value(k, k->def, cfg, &m, 0);
        assert(r == 0 && "a default of the key table does not parse"); /* our bug */
        (void)r;
    }
    derive(cfg);
}

static int parse_text(const char *text, const char *name, struct scd_config *ret_cfg, char *err,
                      size_t errlen)
{
    struct parse_state *st = calloc(1, sizeof(*st));
    if (!st) {
        if (err && errlen)
            snprintf(err, errlen, "%s: out of memory", name);
        return -ENOMEM;
    }
    _Static_assert(sizeof(st->key_lines) / sizeof(st->key_lines[0]) >= NKEYS_MAX, "");
    scd_config_defaults(&st->cfg);
    st->msg = (struct scd_config_msg){.file = name,
                                      .key_lines = st->key_lines,
                                      .cal_lines = st->cal_lines,
                                      .err = err,
                                      .errlen = errlen};
    st->pos = text;
    /* The base topic and client id follow bridge_id unless the file sets them: start empty. */
    st->cfg.mqtt.base_topic[0] = '\0';
    st->cfg.mqtt.client_id[0] = '\0';

    int r = ini_parse_stream(reader, st, handler, st);
    if (r < 0) {
        r = -ENOMEM; /* -2: inih could not allocate its line buffer */
        if (err && errlen)
            snprintf(err, errlen, "%s: out of memory", name);
    } else if (r > 0 && (!st->errline || (unsigned)r < st->errline)) {
        r = fail_syntax(st, text, (unsigned)r);
    } else if (st->errline) {
        r = -EINVAL;
    } else {
        derive(&st->cfg);
        r = scd_config_check_all(&st->cfg, &st->msg);
    }
    if (r == 0)
        *ret_cfg = st->cfg;
    free(st);
    return r;
}

int scd_config_parse_string(const char *text, const char *name, struct scd_config *ret_cfg,
                            char *err, size_t errlen)
{
    struct c_locale loc;
    if (!name)
        name = "<string>";
    if (scd_config_nkeys > NKEYS_MAX)
        return -EINVAL; /* our bug: the table outgrew the line array */
    int r = c_locale_enter(&loc);
    if (r < 0) {
        if (err && errlen)
            snprintf(err, errlen, "%s: out of memory", name);
        return r;
    }
    r = parse_text(text, name, ret_cfg, err, errlen);
    c_locale_leave(&loc);
    return r;
}

static int io_fail(const char *path, int e, char *err, size_t errlen)
{
    if (err && errlen)
        snprintf(err, errlen, "%s: %s", path, strerror(e));
    return -e;
}

int scd_config_load(const char *path, struct scd_config *ret_cfg, char *err, size_t errlen)
{
    /* O_NONBLOCK: opening a FIFO for reading blocks until a writer comes (--check-config would
     * hang, and a SIGHUP would freeze the event loop); anything but a regular file is refused
     * after the fstat. On a regular file O_NONBLOCK changes nothing. */
    int fd = open(path, O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
    if (fd < 0)
        return io_fail(path, errno, err, errlen);
    struct stat sb;
    if (fstat(fd, &sb) < 0) {
        int e = errno;
        close(fd);
        return io_fail(path, e, err, errlen);
    }
    if (S_ISDIR(sb.st_mode)) {
        close(fd);
        return io_fail(path, EISDIR, err, errlen);
    }
    if (!S_ISREG(sb.st_mode)) {
        close(fd);
        if (err && errlen)
            snprintf(err, errlen, "%s: not a regular file", path);
        return -EINVAL;
    }
    char *buf = malloc((size_t)SCD_CONFIG_FILE_MAX + 2);
    if (!buf) {
        close(fd);
        return io_fail(path, ENOMEM, err, errlen);
    }
    size_t n = 0;
    while (n <= SCD_CONFIG_FILE_MAX) {
        ssize_t k = read(fd, buf + n, (size_t)SCD_CONFIG_FILE_MAX + 1 - n);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0) {
            int e = errno;
            free(buf);
            close(fd);
            return io_fail(path, e, err, errlen);
        }
        if (k == 0)
            break;
        n += (size_t)k;
    }
    close(fd);
    if (n > SCD_CONFIG_FILE_MAX) {
        free(buf);
        if (err && errlen)
            snprintf(err, errlen, "%s: file larger than %d bytes", path, SCD_CONFIG_FILE_MAX);
        return -EFBIG;
    }
    buf[n] = '\0';
    const char *nul = memchr(buf, '\0', n);
    if (nul) {
        unsigned line = 1;
        for (const char *p = buf; p < nul; p++)
            line += *p == '\n';
        free(buf);
        if (err && errlen)
            snprintf(err, errlen, "%s:%u: NUL byte in line", path, line);
        return -EINVAL;
    }
    int r = scd_config_parse_string(buf, path, ret_cfg, err, errlen);
    free(buf);
    return r;
}

int scd_config_validate(const struct scd_config *cfg, char *err, size_t errlen)
{
    struct c_locale loc;
    struct scd_config_msg m = {.err = err, .errlen = errlen};
    int r = c_locale_enter(&loc);
    if (r < 0)
        return r;
    r = scd_config_check_all(cfg, &m);
    c_locale_leave(&loc);
    return r;
}

static int print_locked(const struct scd_config *cfg, FILE *f)
{
    const char *section = NULL;
    char v[SCD_CONFIG_PATH_MAX + 64], a[32], b[32], c[32];
    for (size_t i = 0; i < scd_config_nkeys; i++) {
        const struct scd_config_key *k = &scd_config_keys[i];
        if (!section || strcmp(section, k->section) != 0) {
            if (fprintf(f, "%s[%s]\n", section ? "\n" : "", k->section) < 0)
                return -EIO;
            section = k->section;
        }
        if (k->type == SCD_KT_CAL) {
            for (size_t j = 0; j < cfg->calibration.n && j < SCD_CONFIG_CAL_MAX; j++) {
                const struct scd_config_cal_point *p = &cfg->calibration.point[j];
                if (fprintf(f, "point = %s, %s, %s", scd_config_fmt_double(a, p->depth_m),
                            scd_config_fmt_double(b, p->msr),
                            scd_config_fmt_double(c, p->f_hz)) < 0)
                    return -EIO;
                if (cfg->calibration.band &&
                    fprintf(f, ", %s, %s", scd_config_fmt_double(a, p->sd_rel_msr),
                            scd_config_fmt_double(b, p->sd_rel_f)) < 0)
                    return -EIO;
                if (fputc('\n', f) == EOF)
                    return -EIO;
            }
            continue;
        }
        scd_config_fmt_value(k, cfg, v, sizeof(v));
        if (fprintf(f, "%s =%s%s\n", k->name, v[0] ? " " : "", v) < 0)
            return -EIO;
    }
    return ferror(f) ? -EIO : 0;
}

int scd_config_print(const struct scd_config *cfg, FILE *f)
{
    struct c_locale loc;
    int r = c_locale_enter(&loc);
    if (r < 0)
        return r;
    r = print_locked(cfg, f);
    c_locale_leave(&loc);
    return r;
}

unsigned scd_config_segment_samples(const struct scd_config *cfg)
{
    return (unsigned)lround(cfg->analysis.segment_s * cfg->analysis.sample_rate_hz);
}

unsigned scd_config_welch_noverlap(const struct scd_config *cfg)
{
    return (unsigned)floor(cfg->analysis.welch_overlap * cfg->analysis.welch_nperseg);
}

double scd_config_analysis_rate_hz(const struct scd_config *cfg)
{
    return cfg->analysis.sample_rate_hz / cfg->analysis.decimation;
}
