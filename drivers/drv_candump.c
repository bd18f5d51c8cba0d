/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* candump log line reader and writer; the format and error codes are in drv_candump.h. */
#include "drivers/drv_candump.h"

#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#define SEC_DIGITS_MAX 18 /* keeps sec below 10^18 < 2^63 */

int drv_candump_fd_len_valid(unsigned len)
{
    return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 ||
           len == 64;
}

static bool is_blank(char c)
{
    return c == ' ' || c == '\t';
}

static bool is_digit(char c)
{
    return c >= '0' && c <= '9';
}

static int hexval(char c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    return -1;
}

/* Parse "(digits.dddddd)" at p[0..n); returns characters used or -EINVAL. */
static int parse_time(const char *p, size_t n, uint64_t *sec, uint32_t *usec)
{
    size_t i = 0, nd = 0;
    uint64_t s = 0;
    uint32_t u = 0;

    if (n == 0 || p[0] != '(')
        return -EINVAL;
    for (i = 1; i < n && is_digit(p[i]); i++, nd++) {
        if (nd >= SEC_DIGITS_MAX)
            return -EINVAL;
        s = s * 10 + (uint64_t)(p[i] - '0');
    }
    if (nd == 0 || i >= n || p[i] != '.')
        return -EINVAL;
    i++;
    for (nd = 0; i < n && is_digit(p[i]); i++, nd++) {
        if (nd >= 6)
            return -EINVAL;
        u = u * 10 + (uint32_t)(p[i] - '0');
    }
    if (nd != 6 || i >= n || p[i] != ')')
        return -EINVAL;
    *sec = s;
    *usec = u;
    return (int)(i + 1);
}

/* Parse hex bytes from p[0..n) into data (at most max bytes kept; more is counted in ret_len).
 * -EILSEQ on a non-hex character or an odd digit count. */
static int parse_data(const char *p, size_t n, uint8_t *data, size_t max, size_t *ret_len)
{
    if (n % 2)
        return -EILSEQ;
    for (size_t i = 0; i < n; i += 2) {
        int hi = hexval(p[i]), lo = hexval(p[i + 1]);
        if (hi < 0 || lo < 0)
            return -EILSEQ;
        if (i / 2 < max)
            data[i / 2] = (uint8_t)(hi << 4 | lo);
    }
    *ret_len = n / 2;
    return 0;
}

/* Parse the frame token "ID#..." (p[0..n), no blanks) into f. */
static int parse_frame(const char *p, size_t n, struct canfd_frame *f)
{
    const char *hash = memchr(p, '#', n);
    if (!hash)
        return -ENODATA;
    size_t idn = (size_t)(hash - p);
    uint32_t id = 0;

    if (idn != 3 && idn != 8)
        return -EILSEQ;
    for (size_t i = 0; i < idn; i++) {
        int v = hexval(p[i]);
        if (v < 0)
            return -EILSEQ;
        id = id << 4 | (uint32_t)v;
    }
    if (idn == 3) {
        if (id > CAN_SFF_MASK)
            return -EILSEQ;
    } else if (id & CAN_ERR_FLAG) {
        if (id & ~(CAN_ERR_FLAG | CAN_ERR_MASK))
            return -EILSEQ; /* EFF or RTR bit in an error frame's ID */
    } else {
        if (id & ~CAN_EFF_MASK)
            return -EILSEQ;
        id |= CAN_EFF_FLAG;
    }
    f->can_id = id;

    const char *q = hash + 1;
    size_t rest = n - idn - 1;
    if (rest > 0 && (q[0] == 'R' || q[0] == 'r')) {
        if (id & CAN_ERR_FLAG)
            return -EILSEQ;
        f->can_id |= CAN_RTR_FLAG;
        f->len = 0;
        if (rest == 1)
            return 0;
        if (rest > 2 || !is_digit(q[1]))
            return -EILSEQ;
        if (q[1] > '8')
            return -EBADMSG;
        f->len = (uint8_t)(q[1] - '0');
        return 0;
    }
    size_t len = 0;
    int r;
    if (rest > 0 && q[0] == '#') {
        if (id & CAN_ERR_FLAG)
            return -EILSEQ;
        if (rest < 2)
            return -EILSEQ; /* "##" without the flags nibble */
        int fl = hexval(q[1]);
        if (fl < 0)
            return -EILSEQ;
        r = parse_data(q + 2, rest - 2, f->data, CANFD_MAX_DLEN, &len);
        if (r < 0)
            return r;
        if (len > CANFD_MAX_DLEN || !drv_candump_fd_len_valid((unsigned)len))
            return -EBADMSG;
        f->flags = (uint8_t)fl | CANFD_FDF;
    } else {
        r = parse_data(q, rest, f->data, CAN_MAX_DLEN, &len);
        if (r < 0)
            return r;
        if (len > CAN_MAX_DLEN)
            return -EBADMSG;
    }
    f->len = (uint8_t)len;
    return 0;
}

int drv_candump_parse(const char *line, size_t len, struct drv_candump_rec *ret)
{
    if (len > 0 && line[len - 1] == '\n')
        len--;
    if (len > 0 && line[len - 1] == '\r')
        len--;
    if (len > DRV_CANDUMP_LINE_MAX)
        return -EMSGSIZE;
    if (memchr(line, '\0', len))
        return -EILSEQ;

    size_t i = 0;
    while (i < len && is_blank(line[i]))
        i++;
    if (i == len || line[i] == '#')
        return 0;

    struct drv_candump_rec r;
    memset(&r, 0, sizeof(r));
    int k = parse_time(line + i, len - i, &r.sec, &r.usec);
    if (k < 0)
        return k;
    i += (size_t)k;

    /* interface */
    size_t b = i;
    while (i < len && is_blank(line[i]))
        i++;
    if (i == b || i == len)
        return i == b && i < len ? -EINVAL : -ENODATA;
    size_t s = i;
    while (i < len && !is_blank(line[i]))
        i++;
    if (i - s >= DRV_CANDUMP_IFACE_MAX)
        return -ENAMETOOLONG;
    memcpy(r.iface, line + s, i - s);

    /* frame */
    while (i < len && is_blank(line[i]))
        i++;
    if (i == len)
        return -ENODATA;
    s = i;
    while (i < len && !is_blank(line[i]))
        i++;
    size_t e = i;
    while (i < len && is_blank(line[i]))
        i++;
    if (i != len)
        return -EILSEQ; /* a further field after the frame */
    k = parse_frame(line + s, e - s, &r.frame);
    if (k < 0)
        return k;
    *ret = r;
    return 1;
}

static bool iface_ok(const char *s)
{
    size_t n = strnlen(s, DRV_CANDUMP_IFACE_MAX);
    if (n == 0 || n >= DRV_CANDUMP_IFACE_MAX)
        return false;
    for (size_t i = 0; i < n; i++)
        if ((unsigned char)s[i] <= ' ' || (unsigned char)s[i] >= 0x7F)
            return false;
    return true;
}

int drv_candump_format(const struct drv_candump_rec *r, char *buf, size_t size)
{
    static const char hex[] = "0123456789ABCDEF";
    const struct canfd_frame *f = &r->frame;
    bool fd = (f->flags & CANFD_FDF) != 0;
    char tmp[DRV_CANDUMP_BUF_SIZE];
    int n;

    if (r->usec > 999999 || !iface_ok(r->iface) || r->sec >= 1000000000000000000ull)
        return -EINVAL;
    if (fd ? (f->len > CANFD_MAX_DLEN || !drv_candump_fd_len_valid(f->len) ||
              (f->can_id & (CAN_RTR_FLAG | CAN_ERR_FLAG)))
           : f->len > CAN_MAX_DLEN)
        return -EINVAL;

    n = snprintf(tmp, sizeof(tmp), "(%010llu.%06u) %s ", (unsigned long long)r->sec,
                 (unsigned)r->usec, r->iface);
    if (f->can_id & CAN_ERR_FLAG)
        n += snprintf(tmp + n, sizeof(tmp) - (size_t)n, "%08X#",
                      (unsigned)(f->can_id & (CAN_ERR_MASK | CAN_ERR_FLAG)));
    else if (f->can_id & CAN_EFF_FLAG)
        n += snprintf(tmp + n, sizeof(tmp) - (size_t)n, "%08X#",
                      (unsigned)(f->can_id & CAN_EFF_MASK));
    else if ((f->can_id & ~CAN_RTR_FLAG) > CAN_SFF_MASK)
        return -EINVAL;
    else
        n += snprintf(tmp + n, sizeof(tmp) - (size_t)n, "%03X#",
                      (unsigned)(f->can_id & CAN_SFF_MASK));

    if ((f->can_id & CAN_RTR_FLAG) && !(f->can_id & CAN_ERR_FLAG)) {
        tmp[n++] = 'R';
        if (f->len)
            tmp[n++] = (char)('0' + f->len);
    } else {
        if (fd) {
            tmp[n++] = '#';
            tmp[n++] = hex[f->flags & 0x0F & ~CANFD_FDF];
        }
        for (unsigned i = 0; i < f->len; i++) {
            tmp[n++] = hex[f->data[i] >> 4];
            tmp[n++] = hex[f->data[i] & 0x0F];
        }
    }
    tmp[n++] = '\n';
    tmp[n] = '\0';
    if ((size_t)n + 1 > size)
        return -ENOBUFS;
    memcpy(buf, tmp, (size_t)n + 1);
    return n;
}

const char *drv_candump_strerror(int err)
{
    switch (err) {
    case -EMSGSIZE:
        return "overlong line";
    case -EINVAL:
        return "bad timestamp";
    case -EILSEQ:
        return "bad hex";
    case -EBADMSG:
        return "wrong length";
    case -ENODATA:
        return "missing fields";
    case -ENAMETOOLONG:
        return "interface name too long";
    case -ENOBUFS:
        return "buffer too small";
    default:
        return err < 0 ? "unknown error" : "ok";
    }
}

int drv_candump_write(FILE *f, double time_s, const char *iface, const struct canfd_frame *fr)
{
    if (!f || !iface || !fr || !(time_s >= 0) || !(time_s < 1e12))
        return -EINVAL;
    struct drv_candump_rec r;
    memset(&r, 0, sizeof(r));
    uint64_t us = (uint64_t)llround(time_s * 1e6);
    r.sec = us / 1000000u;
    r.usec = (uint32_t)(us % 1000000u);
    size_t il = strlen(iface);
    if (il == 0 || il >= sizeof(r.iface))
        return -EINVAL;
    memcpy(r.iface, iface, il + 1);
    r.frame = *fr;
    char buf[DRV_CANDUMP_BUF_SIZE];
    int n = drv_candump_format(&r, buf, sizeof(buf));
    if (n < 0)
        return n;
    return fwrite(buf, 1, (size_t)n, f) == (size_t)n ? 0 : -EIO;
}
