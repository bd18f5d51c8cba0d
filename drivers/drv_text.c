/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* drv_text: numbers and durations from text, one set of rules (see drv_text.h). */
#include "drivers/drv_text.h"

#include <errno.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define NUM_MAX 128 /* longest number text converted, including its NUL */

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

static size_t scan_digits(const char *s, size_t i, size_t len)
{
    while (i < len && is_digit(s[i]))
        i++;
    return i;
}

/* Length of the longest prefix of s[0 .. len) that is a decimal number (drv_text.h), 0 if none. */
static size_t scan_number(const char *s, size_t len)
{
    size_t i = 0;
    if (i < len && (s[i] == '+' || s[i] == '-'))
        i++;
    size_t d0 = i;
    i = scan_digits(s, i, len);
    size_t ndig = i - d0;
    if (i < len && s[i] == '.') {
        size_t f0 = ++i;
        i = scan_digits(s, i, len);
        ndig += i - f0;
    }
    if (ndig == 0)
        return 0;
    if (i < len && (s[i] == 'e' || s[i] == 'E')) {
        size_t j = i + 1;
        if (j < len && (s[j] == '+' || s[j] == '-'))
            j++;
        size_t e0 = j;
        j = scan_digits(s, j, len);
        if (j > e0)
            i = j; /* "1e" is the number 1 followed by "e" */
    }
    return i;
}

/* s[0 .. len) is known to be a number: convert it in the C locale. */
static int convert(const char *s, size_t len, double *ret)
{
    char buf[NUM_MAX];
    if (len >= sizeof(buf))
        return -EINVAL;
    memcpy(buf, s, len);
    buf[len] = '\0';
    locale_t c = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    if (c == (locale_t)0)
        return -ENOMEM;
    errno = 0;
    double v = strtod_l(buf, NULL, c);
    int e = errno;
    freelocale(c);
    if (e == ERANGE || !isfinite(v))
        return -ERANGE;
    *ret = v;
    return 0;
}

/* Is text[0 .. len) the name of a non-finite value: [+-](nan|inf|infinity), any case? */
static int nonfinite_name(const char *text, size_t len)
{
    static const char *const names[] = {"nan", "inf", "infinity"};
    if (len > 0 && (text[0] == '+' || text[0] == '-'))
        text++, len--;
    for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); i++)
        if (len == strlen(names[i]) && strncasecmp(text, names[i], len) == 0)
            return 1;
    return 0;
}

int drv_text_double_n(const char *text, size_t len, double *ret)
{
    if (!text || !ret || len == 0)
        return -EINVAL;
    if (scan_number(text, len) != len)
        return nonfinite_name(text, len) ? -EDOM : -EINVAL;
    return convert(text, len, ret);
}

int drv_text_double(const char *s, double *ret)
{
    return s ? drv_text_double_n(s, strlen(s), ret) : -EINVAL;
}

static int is_blank(char c)
{
    return c == ' ' || c == '\t';
}

/* The items of a list, each into vals[i] when vals is not NULL. The count or -errno. */
static int scan_list(const char *s, double *vals, size_t max)
{
    size_t n = 0;
    for (;;) {
        const char *comma = strchr(s, ','), *e = comma ? comma : s + strlen(s);
        while (s < e && is_blank(*s))
            s++;
        while (e > s && is_blank(e[-1]))
            e--;
        double v;
        int rc = n < max ? drv_text_double_n(s, (size_t)(e - s), &v) : -EINVAL;
        if (rc < 0)
            return rc;
        if (vals)
            vals[n] = v;
        n++;
        if (!comma)
            return n <= INT_MAX ? (int)n : -EINVAL;
        s = comma + 1;
    }
}

int drv_text_double_list(const char *s, double *vals, size_t max)
{
    if (!s || !vals || max == 0)
        return -EINVAL;
    int rc = scan_list(s, NULL, max); /* first check it all: vals only on success */
    return rc < 0 ? rc : scan_list(s, vals, max);
}

/* Digits only after an optional sign (allowed: the signs in `signs`). */
static int integer_text(const char *s, const char *signs)
{
    size_t i = 0;
    if (s[0] && strchr(signs, s[0]))
        i++;
    size_t end = scan_digits(s, i, strlen(s));
    return end > i && s[end] == '\0';
}

int drv_text_int_opt(const char *s, unsigned flags, long long min, long long max, long long *ret)
{
    if (!s || !ret)
        return -EINVAL;
    long long v;
    if ((flags & DRV_TEXT_HEX) && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
        const char *h = s + 2;
        size_t n = strspn(h, "0123456789abcdefABCDEF");
        if (n == 0 || h[n] != '\0')
            return -EINVAL;
        errno = 0;
        unsigned long long u = strtoull(h, NULL, 16);
        if (errno == ERANGE || u > (unsigned long long)LLONG_MAX)
            return -ERANGE;
        v = (long long)u;
    } else {
        if (!integer_text(s, min < 0 ? "+-" : "+"))
            return -EINVAL;
        errno = 0;
        v = strtoll(s, NULL, 10);
        if (errno == ERANGE)
            return -ERANGE;
    }
    if (v < min || v > max)
        return -ERANGE;
    *ret = v;
    return 0;
}

int drv_text_int(const char *s, long long min, long long max, long long *ret)
{
    return drv_text_int_opt(s, 0, min, max, ret);
}

int drv_text_u64(const char *s, uint64_t max, uint64_t *ret)
{
    if (!s || !ret || !integer_text(s, ""))
        return -EINVAL;
    errno = 0;
    unsigned long long v = strtoull(s, NULL, 10);
    if (errno == ERANGE || v > max)
        return -ERANGE;
    *ret = v;
    return 0;
}

int drv_text_duration_unit(const char *s, double *ret_s)
{
    static const struct {
        const char *name;
        double s;
    } units[] = {{"s", 1}, {"sec", 1}, {"min", 60}, {"h", 3600}, {"d", 86400}};
    if (!s || !ret_s)
        return -EINVAL;
    for (size_t i = 0; i < sizeof(units) / sizeof(units[0]); i++)
        if (!strcmp(s, units[i].name)) {
            *ret_s = units[i].s;
            return 0;
        }
    return -EINVAL;
}

int drv_text_duration(const char *s, double *ret_s)
{
    if (!s || !ret_s)
        return -EINVAL;
    size_t len = strlen(s), n = scan_number(s, len);
    if (n == 0)
        return -EINVAL;
    double v, f = 1;
    int rc = convert(s, n, &v);
    if (rc < 0)
        return rc;
    const char *u = s + n;
    while (*u == ' ' || *u == '\t')
        u++;
    if (*u == '\0' ? u != s + n : drv_text_duration_unit(u, &f) < 0)
        return -EINVAL; /* trailing blanks without a unit, or not a unit */
    if (v < 0)
        return -EINVAL;
    if (!isfinite(v * f))
        return -ERANGE;
    *ret_s = v * f + 0.0; /* -0 -> 0 */
    return 0;
}
