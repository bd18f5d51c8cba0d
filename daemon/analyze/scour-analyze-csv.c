/* scour-analyze: CSV input. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/analyze/scour-analyze.h"

#define MAX_REPORTED 20

void sa_record_free(struct sa_record *rec)
{
    free(rec->x);
    memset(rec, 0, sizeof(*rec));
}

/* Splits line (modified) at commas into at most max fields; returns the count, or max + 1 if
 * there were more. */
static size_t split(char *line, char **fields, size_t max)
{
    size_t n = 0;
    char *p = line;
    for (;;) {
        if (n == max)
            return max + 1;
        fields[n++] = p;
        char *c = strchr(p, ',');
        if (!c)
            break;
        *c = '\0';
        p = c + 1;
    }
    return n;
}

/* A whole field as a number (C locale, surrounding blanks allowed). */
static int parse_number(const char *s, double *ret)
{
    while (*s == ' ' || *s == '\t')
        s++;
    if (!*s)
        return -1;
    char *end;
    double v = strtod(s, &end); /* overflow gives +-inf: kept, counted as non-finite */
    if (end == s)
        return -1;
    while (*end == ' ' || *end == '\t')
        end++;
    if (*end)
        return -1;
    *ret = v;
    return 0;
}

static int push_row(struct sa_record *rec, const double *row)
{
    if (rec->nch == 0)
        return -EINVAL;
    if (rec->n == rec->cap) {
        size_t cap = rec->cap ? 2 * rec->cap : 4096;
        double *x = realloc(rec->x, cap * rec->nch * sizeof(double));
        if (!x)
            return -ENOMEM;
        rec->x = x;
        rec->cap = cap;
    }
    memcpy(rec->x + rec->n * rec->nch, row, rec->nch * sizeof(double));
    rec->n++;
    return 0;
}

static void report(FILE *diag, const char *name, size_t line, const char *why, size_t count)
{
    if (count <= MAX_REPORTED)
        fprintf(diag, "%s:%zu: malformed line (%s), counted and treated as a missing sample\n",
                name, line, why);
}

int sa_csv_read(FILE *f, const char *name, const int *cols, size_t ncols, struct sa_record *rec,
                FILE *diag)
{
    memset(rec, 0, sizeof(*rec));
    char *line = NULL;
    size_t lcap = 0;
    ssize_t len;
    size_t nfields = 0; /* columns of the file, from the header or the first data line */
    int sel[SA_MAX_COLS] = {0};
    char *fields[SA_MAX_COLS + 1];
    double row[SA_MAX_COLS] = {0}, vals[SA_MAX_COLS] = {0};
    int err = 0;
    while ((len = getline(&line, &lcap, f)) >= 0) {
        rec->n_lines++;
        while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r'))
            line[--len] = '\0';
        size_t nf = split(line, fields, SA_MAX_COLS);
        int numeric = nf <= SA_MAX_COLS;
        for (size_t i = 0; numeric && i < nf; i++)
            numeric = parse_number(fields[i], &vals[i]) == 0;
        if (rec->n_lines == 1 && !numeric && len > 0 && nf <= SA_MAX_COLS) {
            rec->has_header = 1;
            nfields = nf;
        } else if (numeric && nfields == 0) {
            nfields = nf;
        }
        if (nfields && rec->nch == 0) { /* resolve the selection once the width is known */
            rec->nch = cols ? ncols : nfields;
            if (rec->nch == 0 || rec->nch > SA_MAX_COLS) {
                fprintf(diag, "%s: %zu columns selected, 1..%d supported\n", name, rec->nch,
                        SA_MAX_COLS);
                err = -EINVAL;
                break;
            }
            for (size_t c = 0; c < rec->nch; c++) {
                sel[c] = cols ? cols[c] - 1 : (int)c;
                if (sel[c] < 0 || (size_t)sel[c] >= nfields) {
                    fprintf(diag, "%s: column %d requested, the file has %zu columns\n", name,
                            sel[c] + 1, nfields);
                    err = -EINVAL;
                    break;
                }
            }
            if (err)
                break;
        }
        if (rec->n_lines == 1 && rec->has_header)
            continue;
        const char *why = NULL;
        if (len == 0)
            why = "empty line";
        else if (nf > SA_MAX_COLS || (nfields && nf != nfields))
            why = "wrong number of fields";
        else if (!numeric)
            why = "a field is not a number";
        if (why) {
            rec->n_malformed++;
            report(diag, name, rec->n_lines, why, rec->n_malformed);
            if (rec->nch == 0)
                continue; /* nothing to keep time with yet */
            for (size_t c = 0; c < rec->nch; c++)
                row[c] = NAN;
        } else {
            for (size_t c = 0; c < rec->nch; c++) {
                row[c] = vals[sel[c]];
                if (!isfinite(row[c]))
                    rec->n_nonfinite++;
            }
        }
        err = push_row(rec, row);
        if (err)
            break;
    }
    if (!err && ferror(f))
        err = -EIO;
    free(line);
    if (rec->n_malformed > MAX_REPORTED)
        fprintf(diag, "%s: %zu malformed lines in all (first %d listed)\n", name, rec->n_malformed,
                MAX_REPORTED);
    if (!err && rec->n == 0) {
        fprintf(diag, "%s: no data rows\n", name);
        err = -EINVAL;
    }
    if (err)
        sa_record_free(rec);
    return err;
}
