/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scour-analyze: CSV records. The file is read in large blocks and every field is converted
 * by sa_parse_number in place (no line copies, no splitting); most of a CSV analysis used to be
 * strtod and getline. The time column, when there is one, fixes the rate and the row of each
 * sample index. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "daemon/analyze/scour-analyze.h"

#define MAX_REPORTED 20
#define BLOCK        (1u << 16)  /* bytes read at once: small, so its pages stay in cache */
#define MAX_GAP_ROWS 100000000ul /* a time column that skips more is not believed */
#define BATCH        2048u       /* rows parsed before they are delivered */

/* Eight ASCII digits at p as a number (Lemire's SWAR conversion), or -1 if they are not all
 * digits. Reads p[0..7]: the callers' buffers are padded. */
static int64_t eight_digits(const char *p)
{
    uint64_t x;
    memcpy(&x, p, 8);
    if (((x & 0xF0F0F0F0F0F0F0F0u) | (((x + 0x0606060606060606u) & 0xF0F0F0F0F0F0F0F0u) >> 4)) !=
        0x3333333333333333u)
        return -1;
    x -= 0x3030303030303030u;
    x = x * 10 + (x >> 8);
    x = (((x & 0x000000FF000000FFu) * (100 + (1000000ull << 32))) +
         (((x >> 16) & 0x000000FF000000FFu) * (1 + (10000ull << 32)))) >>
        32;
    return (int64_t)x;
}

const char *sa_parse_number(const char *s, double *ret)
{
    static const double p10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                 1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    while (*s == ' ' || *s == '\t')
        s++;
    const char *p = s + (*s == '-' || *s == '+');
    uint64_t m = 0;
    const char *d0 = p;
    for (; (unsigned)(*p - '0') < 10; p++)
        m = m * 10 + (uint64_t)(*p - '0');
    int nd = (int)(p - d0), frac = 0;
    if (*p == '.') {
        const char *f0 = ++p;
        for (int64_t v8; m < 100000000000u && (v8 = eight_digits(p)) >= 0; p += 8)
            m = m * 100000000u + (uint64_t)v8;
        for (; (unsigned)(*p - '0') < 10; p++)
            m = m * 10 + (uint64_t)(*p - '0');
        frac = (int)(p - f0);
        nd += frac;
    }
    /* nd counts leading zeros too: a number of more than 19 digits may have wrapped m */
    int e = 0, fast = nd > 0 && nd <= 19 && m <= (1ull << 53);
    if (nd > 0 && (*p == 'e' || *p == 'E')) {
        const char *q = p + 1;
        int eneg = *q == '-';
        q += *q == '-' || *q == '+';
        const char *e0 = q;
        for (; (unsigned)(*q - '0') < 10 && q - e0 < 4; q++)
            e = e * 10 + (*q - '0');
        fast &= q > e0 && (unsigned)(*q - '0') >= 10;
        e = eneg ? -e : e;
        p = q;
    }
    e -= frac;
    if (fast && e >= -22 && e <= 22) {
        double v = e >= 0 ? (double)m * p10[e] : (double)m / p10[-e];
        *ret = *s == '-' ? -v : v;
        return p;
    }
    char *end;
    double v = strtod(s, &end); /* the rest: long mantissas, big exponents, inf, nan */
    if (end == s)
        return NULL;
    *ret = v;
    return end;
}

/* ---- the header -------------------------------------------------------------------------- */

/* Column name in lower case, blanks and quotes around it removed. */
static void column_name(const char *s, size_t len, char *buf, size_t size)
{
    while (len && (*s == ' ' || *s == '\t' || *s == '"')) {
        s++;
        len--;
    }
    while (len && (s[len - 1] == ' ' || s[len - 1] == '\t' || s[len - 1] == '"'))
        len--;
    size_t n = len < size - 1 ? len : size - 1;
    for (size_t i = 0; i < n; i++)
        buf[i] = (char)tolower((unsigned char)s[i]);
    buf[n] = '\0';
}

static int is_time_name(const char *n)
{
    return strcmp(n, "t") == 0 || strncmp(n, "t_", 2) == 0 || strncmp(n, "time", 4) == 0;
}

/* Why a column of this name cannot be an acceleration, or NULL. Accelerations are named
 * anything else: s1_ms2, a1, ch3, x ... */
static const char *not_acceleration(const char *n)
{
    static const char *const index_names[] = {"index", "idx", "i", "n", "seq", "sample", "row"};
    static const char *const units[] = {"s",   "ms", "us", "hz",   "m",   "mm",  "cm",
                                        "km",  "c",  "k",  "degc", "deg", "rad", "pa",
                                        "kpa", "n",  "kn", "v",    "mv",  "pct"};
    if (is_time_name(n))
        return "a time column";
    for (size_t i = 0; i < sizeof(index_names) / sizeof(index_names[0]); i++)
        if (strcmp(n, index_names[i]) == 0)
            return "a sample index";
    const char *u = strrchr(n, '_');
    for (size_t i = 0; u && i < sizeof(units) / sizeof(units[0]); i++)
        if (strcmp(u + 1, units[i]) == 0)
            return "its unit is not m/s^2";
    return NULL;
}

/* ---- rows -------------------------------------------------------------------------------- */

struct reader {
    const char *name;
    FILE *diag;
    const int *cols;
    size_t ncols;
    struct sa_record *rec;
    const struct sa_csv_sink *sink;
    size_t nfields;
    int sel[SA_MAX_COLS];
    int started;  /* sink->start called */
    double *px;   /* [BATCH x nch] rows not yet delivered */
    double *pt;   /* [BATCH] their times (time column) */
    size_t np;    /* rows pending */
    double t0;    /* time of the first row */
    int64_t last; /* sample index of the last row delivered (-1: none) */
};

/* Fields of a NUL-terminated line into vals[SA_MAX_COLS + 1]: the count, or -1 if a field is
 * not a number (SA_MAX_COLS + 1: too many). */
static int parse_row(const char *line, double *vals)
{
    int n = 0;
    for (const char *p = line;; p++) {
        if (n > SA_MAX_COLS)
            return n;
        p = sa_parse_number(p, &vals[n]);
        if (!p)
            return -1;
        while (*p == ' ' || *p == '\t')
            p++;
        n++;
        if (*p == '\0')
            return n;
        if (*p != ',')
            return -1;
    }
}

/* The selection, once the width of the file is known. */
static int select_columns(struct reader *r, size_t nfields)
{
    struct sa_record *rec = r->rec;
    r->nfields = nfields;
    size_t k = 0;
    for (size_t c = 0; c < (r->cols ? r->ncols : nfields); c++) {
        int col = r->cols ? r->cols[c] : (int)c + 1;
        if (col == rec->time_col && !r->cols)
            continue;
        if ((size_t)col > nfields) {
            fprintf(r->diag, "%s: column %d requested, the file has %zu columns\n", r->name, col,
                    nfields);
            return -EINVAL;
        }
        if (col == rec->time_col) {
            fprintf(r->diag, "%s: column %d is the time column, not an acceleration\n", r->name,
                    col);
            return -EINVAL;
        }
        r->sel[k++] = col - 1;
    }
    rec->nch = k;
    return 0;
}

static int header(struct reader *r, const char *line)
{
    struct sa_record *rec = r->rec;
    char names[SA_MAX_COLS][48];
    size_t n = 0;
    for (const char *p = line;; n++) {
        const char *c = strchr(p, ',');
        size_t len = c ? (size_t)(c - p) : strlen(p);
        if (n == SA_MAX_COLS) {
            fprintf(r->diag, "%s:1: more than %d columns\n", r->name, SA_MAX_COLS);
            return -EINVAL;
        }
        column_name(p, len, names[n], sizeof(names[n]));
        if (!rec->time_col && is_time_name(names[n]))
            rec->time_col = (int)n + 1;
        if (!c)
            break;
        p = c + 1;
    }
    rec->has_header = 1;
    int err = select_columns(r, n + 1);
    for (size_t k = 0; !err && k < rec->nch; k++) {
        const char *why = not_acceleration(names[r->sel[k]]);
        if (why) {
            fprintf(r->diag, "%s:1: column %d '%s' is not an acceleration (%s)\n", r->name,
                    r->sel[k] + 1, names[r->sel[k]], why);
            err = -EINVAL;
        }
    }
    return err;
}

static void malformed(struct reader *r, const char *why)
{
    struct sa_record *rec = r->rec;
    if (++rec->n_malformed <= MAX_REPORTED)
        fprintf(r->diag, "%s:%zu: malformed line (%s), counted and treated as a missing sample\n",
                r->name, rec->n_lines, why);
}

/* ---- delivery ---------------------------------------------------------------------------- */

static int emit(struct reader *r, const double *x, size_t n)
{
    int err = r->sink->rows(r->sink->ctx, (uint64_t)(r->last + 1), x, n);
    r->last += (int64_t)n;
    r->rec->n += n;
    return err;
}

/* n NaN rows: samples the time column says are missing. */
static int emit_gap(struct reader *r, uint64_t n)
{
    static const double nan_rows[4096] = {[0 ... 4095] = NAN};
    size_t per = sizeof(nan_rows) / sizeof(nan_rows[0]) / r->rec->nch;
    r->rec->n_gap += n;
    int err = 0;
    for (uint64_t k = 0; !err && k < n; k += per)
        err = emit(r, nan_rows, n - k < per ? (size_t)(n - k) : per);
    return err;
}

/* The rate from the times t[n] (rows in file order): a first estimate from two rows, refined
 * over rows 10, 100, ... and the last (each step's sample count is exact while the estimate is
 * good to half a sample), then the decimal with the fewest digits within 1e-6 (the times are
 * printed to some digits). NaN when the times do not increase. */
static double rate_of(const double *t, size_t n)
{
    if (n < 2 || !(t[1] > t[0]))
        return NAN;
    double fs = 1.0 / (t[1] - t[0]);
    for (size_t c = 10;; c *= 10) {
        size_t i = c < n - 1 ? c : n - 1;
        double k = round((t[i] - t[0]) * fs);
        if (k > 0 && t[i] > t[0])
            fs = k / (t[i] - t[0]);
        if (i == n - 1)
            break;
    }
    for (int d = 0; d <= 6; d++) {
        double sc = pow(10, d), v = round(fs * sc) / sc;
        if (fabs(v - fs) <= 1e-6 * fs)
            return v;
    }
    return fs;
}

/* The sample index of a row at time t after a row at index prev; -1 with a message when it
 * is not on the grid. */
static int64_t index_of(const struct reader *r, double t, int64_t prev)
{
    double fs = r->rec->fs_time, pos = (t - r->t0) * fs;
    int64_t k = llround(pos);
    const char *why = k <= prev                              ? "not after the row before"
                      : fabs(pos - (double)k) > 0.25         ? "off the 1/fs grid of the rows"
                      : k - prev - 1 > (int64_t)MAX_GAP_ROWS ? "too far after the row before"
                                                             : NULL;
    if (why) {
        fprintf(r->diag, "%s: time %.9g s is %s (%.9g Hz from the time column)\n", r->name, t, why,
                fs);
        return -1;
    }
    return k;
}

/* The first rows fix the rate (time column) and start the sink. */
static int start(struct reader *r)
{
    struct sa_record *rec = r->rec;
    r->started = 1;
    if (rec->time_col) {
        rec->fs_time = rate_of(r->pt, r->np);
        if (!isfinite(rec->fs_time) || !(rec->fs_time > 0)) {
            fprintf(r->diag,
                    "%s: the time column gives no sample rate (fewer than two rows, or "
                    "times that do not increase)\n",
                    r->name);
            return -EINVAL;
        }
        r->t0 = r->pt[0];
    }
    return r->sink->start(r->sink->ctx, rec) ? -ECANCELED : 0;
}

/* Delivers the pending rows: in order, after the NaN rows of any gap the times show. */
static int flush(struct reader *r)
{
    if (!r->started) {
        int err = start(r);
        if (err)
            return err;
    }
    size_t nch = r->rec->nch, from = 0;
    int err = 0;
    for (size_t i = 0; r->rec->time_col && !err && i < r->np; i++) {
        int64_t prev = r->last + (int64_t)(i - from); /* index of row i - 1 */
        int64_t k = index_of(r, r->pt[i], prev);
        if (k < 0)
            return -EINVAL;
        if (k == prev + 1)
            continue;
        err = emit(r, r->px + from * nch, i - from);
        from = i;
        if (!err)
            err = emit_gap(r, (uint64_t)(k - r->last - 1));
    }
    if (!err)
        err = emit(r, r->px + from * nch, r->np - from);
    r->np = 0;
    return err;
}

/* One line, NUL-terminated, without its newline. */
static int line(struct reader *r, char *s, size_t len)
{
    struct sa_record *rec = r->rec;
    rec->n_lines++;
    if (len && s[len - 1] == '\r')
        s[--len] = '\0';
    double vals[SA_MAX_COLS + 1];
    int nf = len ? parse_row(s, vals) : -1;
    if (rec->n_lines == 1 && nf < 0 && len)
        return header(r, s);
    if (nf > 0 && !r->nfields) {
        int err = select_columns(r, (size_t)nf);
        if (err)
            return err;
    }
    const char *why = !len                       ? "empty line"
                      : nf < 0                   ? "a field is not a number"
                      : (size_t)nf != r->nfields ? "wrong number of fields"
                      : rec->time_col && !isfinite(vals[rec->time_col - 1]) ? "no time"
                                                                            : NULL;
    if (why) {
        malformed(r, why);
        if (!r->nfields || rec->time_col)
            return 0; /* no row: nothing to keep time with yet, or the times place the rows */
    }
    if (!r->px) {
        r->px = malloc(BATCH * rec->nch * sizeof(double));
        r->pt = malloc(BATCH * sizeof(double));
        if (!r->px || !r->pt)
            return -ENOMEM;
    }
    double *row = r->px + r->np * rec->nch;
    for (size_t c = 0; c < rec->nch; c++) {
        row[c] = why ? NAN : vals[r->sel[c]];
        rec->n_nonfinite += !why && !isfinite(row[c]);
    }
    if (rec->time_col)
        r->pt[r->np] = vals[rec->time_col - 1];
    rec->n_good += !why;
    return ++r->np == BATCH ? flush(r) : 0;
}

/* Reads f block by block and hands each whole line to line(). */
static int read_lines(struct reader *r, FILE *f)
{
    char *buf = calloc(1, BLOCK + 16); /* padded for eight_digits() */
    if (!buf)
        return -ENOMEM;
    size_t have = 0;
    int err = 0;
    for (int eof = 0; !err && !eof;) {
        size_t got = fread(buf + have, 1, BLOCK - have, f);
        have += got;
        eof = got == 0;
        char *p = buf, *end = buf + have;
        for (char *nl; !err && (nl = memchr(p, '\n', (size_t)(end - p))); p = nl + 1) {
            *nl = '\0';
            err = line(r, p, (size_t)(nl - p));
        }
        if (!err && eof && p < end) { /* a last line without its newline */
            *end = '\0';
            err = line(r, p, (size_t)(end - p));
            p = end;
        }
        have = (size_t)(end - p);
        if (!err && have == BLOCK) {
            fprintf(r->diag, "%s:%zu: line longer than %u bytes\n", r->name, r->rec->n_lines + 1,
                    BLOCK);
            err = -EINVAL;
        }
        memmove(buf, p, have);
    }
    if (!err && ferror(f))
        err = -EIO;
    free(buf);
    return err;
}

int sa_csv_read(FILE *f, const char *name, const int *cols, size_t ncols, struct sa_record *rec,
                const struct sa_csv_sink *sink, FILE *diag)
{
    memset(rec, 0, sizeof(*rec));
    rec->fs_time = NAN;
    struct reader r = {.name = name, .diag = diag, .rec = rec, .sink = sink, .last = -1};
    r.cols = cols; /* NULL: every column but the time */
    r.ncols = ncols;
    int err = read_lines(&r, f);
    if (rec->n_malformed > MAX_REPORTED)
        fprintf(diag, "%s: %zu malformed lines in all (first %d listed)\n", name, rec->n_malformed,
                MAX_REPORTED);
    if (!err && rec->n_good == 0) {
        fprintf(diag, "%s: no line is a row of numbers: not a CSV record of accelerations\n", name);
        err = -EINVAL;
    }
    if (!err)
        err = flush(&r);
    free(r.px);
    free(r.pt);
    return err;
}
