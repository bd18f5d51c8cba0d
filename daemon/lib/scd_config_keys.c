/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_config_keys: the key table, defaults, value parsing and formatting. */
#include "daemon/lib/scd_config_keys.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "drivers/drv_ini.h"
#include "drivers/drv_text.h"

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
    for (size_t i = 0; scd_config_sections[i].name; i++)
        if (strcmp(scd_config_sections[i].name, section) == 0)
            return true;
    return false;
}

int scd_config_fail(const struct scd_config_msg *m, unsigned line, const char *section,
                    const char *key, const char *fmt, ...)
{
    if (!m->err || m->errlen == 0)
        return -EINVAL;
    char text[1024];
    va_list ap;
    va_start(ap, fmt);
    /* clang-analyzer 14 reports ap as uninitialised on some paths when analysing several
     * files in one run: a false positive (va_start is right above). */
    vsnprintf(text, sizeof(text), fmt, ap); // NOLINT(clang-analyzer-valist.Uninitialized)
    va_end(ap);
    drv_ini_format_error(m->err, m->errlen, m->file, line, section, key, text);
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
    size_t tlen = strlen(text);
    if (tlen >= 2 && (text[0] == '"' || text[0] == '\'') && text[tlen - 1] == text[0])
        return scd_config_fail(m, line, k->section, k->name,
                               "quoted value (quotes are not removed): write %s = %.*s", k->name,
                               (int)(tlen - 2), text + 1);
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
        /* drivers/drv_text's rules; the range is checked below, with the key's message */
        r = drv_text_int_opt(text, k->type == SCD_KT_HEX ? DRV_TEXT_HEX : 0, LLONG_MIN, LLONG_MAX,
                             &ll);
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
        r = drv_text_double(text, &d);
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

static bool key_equal(const struct scd_config_key *k, const struct scd_config *a,
                      const struct scd_config *b)
{
    switch (k->type) {
    case SCD_KT_BOOL:
        return *KCPTR(k, a, bool) == *KCPTR(k, b, bool);
    case SCD_KT_UINT:
        return *KCPTR(k, a, unsigned) == *KCPTR(k, b, unsigned);
    case SCD_KT_U32:
    case SCD_KT_HEX:
        return *KCPTR(k, a, uint32_t) == *KCPTR(k, b, uint32_t);
    case SCD_KT_U64:
        return *KCPTR(k, a, uint64_t) == *KCPTR(k, b, uint64_t);
    case SCD_KT_SIGN:
    case SCD_KT_ENUM:
        return *KCPTR(k, a, int) == *KCPTR(k, b, int);
    case SCD_KT_DOUBLE:
        return *KCPTR(k, a, double) == *KCPTR(k, b, double);
    case SCD_KT_STR:
        return strncmp(KCPTR(k, a, char), KCPTR(k, b, char), k->size) == 0;
    case SCD_KT_CAL:
        if (a->calibration.n != b->calibration.n)
            return false;
        for (size_t j = 0; j < a->calibration.n && j < SCD_CONFIG_CAL_MAX; j++) {
            const struct scd_config_cal_point *p = &a->calibration.point[j];
            const struct scd_config_cal_point *q = &b->calibration.point[j];
            if (p->depth_m != q->depth_m || p->msr != q->msr || p->f_hz != q->f_hz)
                return false;
        }
        return true;
    }
    return true;
}

/* Bytes the key occupies in struct scd_config at k->off. */
static size_t key_size(const struct scd_config_key *k)
{
    switch (k->type) {
    case SCD_KT_BOOL:
        return sizeof(bool);
    case SCD_KT_UINT:
        return sizeof(unsigned);
    case SCD_KT_U32:
    case SCD_KT_HEX:
        return sizeof(uint32_t);
    case SCD_KT_U64:
        return sizeof(uint64_t);
    case SCD_KT_SIGN:
    case SCD_KT_ENUM:
        return sizeof(int);
    case SCD_KT_DOUBLE:
        return sizeof(double);
    case SCD_KT_STR:
        return k->size;
    case SCD_KT_CAL:
        return sizeof(((struct scd_config *)0)->calibration);
    }
    return 0;
}

bool scd_config_equal(const struct scd_config *a, const struct scd_config *b)
{
    for (size_t i = 0; i < scd_config_nkeys; i++)
        if (!key_equal(&scd_config_keys[i], a, b))
            return false;
    return true;
}

/* Text of a value for the reload log; calibration curves as "N points". */
static const char *change_text(const struct scd_config_key *k, const struct scd_config *cfg,
                               char *buf, size_t size)
{
    if (k->type == SCD_KT_CAL) {
        snprintf(buf, size, "%zu points", cfg->calibration.n);
        return buf;
    }
    return scd_config_fmt_value(k, cfg, buf, size);
}

int scd_config_reload_merge(const struct scd_config *old_file, const struct scd_config *new_file,
                            const struct scd_config *running, struct scd_config *ret,
                            scd_config_change_fn on_change, void *ctx)
{
    if (ret != running)
        *ret = *running;
    int n = 0;
    for (size_t i = 0; i < scd_config_nkeys; i++) {
        const struct scd_config_key *k = &scd_config_keys[i];
        if (key_equal(k, old_file, new_file))
            continue;
        n++;
        char a[SCD_CONFIG_PATH_MAX + 8], b[SCD_CONFIG_PATH_MAX + 8];
        if (on_change)
            on_change(ctx, k->section, k->name, change_text(k, old_file, a, sizeof(a)),
                      change_text(k, new_file, b, sizeof(b)), k->live);
        if (k->live)
            memcpy((char *)ret + k->off, (const char *)new_file + k->off, key_size(k));
    }
    return n;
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

const char *scd_config_commands_name(enum scd_cfg_commands c)
{
    return enum_name(&scd_config_keys[scd_config_key_find("mqtt", "commands")], (int)c);
}
