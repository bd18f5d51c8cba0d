/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* --windows FILE --export OUT.csv: the window history as a table, one row per window, for
 * spreadsheets and pandas (pd.read_csv(OUT, parse_dates=["start_utc", "end_utc"])).
 * Input: window messages, one per line, as scourd publishes them, scour-analyze --json prints
 * them, or mosquitto_sub -v prints them ("TOPIC {...}": the text from the first '{'); lines
 * that are no window message (alerts, health, status) are skipped, and a window delivered again
 * (same seq: at-least-once delivery) is written once, the first time. Columns: see COLS; an
 * absent or null value is an empty field; numbers with 10 significant digits. */
#include <errno.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/analyze/scour-analyze.h"

/* column name, and the path in the window message ("a.b.c") */
static const char *const COLS[][2] = {
    {"seq", "seq"},
    {"start_utc", "start_utc"},
    {"end_utc", "end_utc"},
    {"complete", "complete"},
    {"class", "class"},
    {"class_against", "class_against"},
    {"class_vs_baseline", "class_vs_baseline"},
    {"masking", "masking"},
    {"scour_episode", "scour_episode"},
    {"f_mean", "f_mean"},
    {"f_std", "f_std"},
    {"msr_mean", "msr_mean"},
    {"msr_std", "msr_std"},
    {"n_segments", "n_segments"},
    {"n_invalid", "n_invalid"},
    {"f_rel_baseline", "change.f_vs_baseline.rel"},
    {"f_p_baseline", "change.f_vs_baseline.p"},
    {"msr_rel_baseline", "change.msr_vs_baseline.rel"},
    {"msr_p_baseline", "change.msr_vs_baseline.p"},
    {"depth_m", "depth_m"},
    {"temperature_c", "temperature_c"},
    {"temp_s1_c", "temp_c.s1"}, /* degC, each node's (temp_c null or a node's null: empty) */
    {"temp_s2_c", "temp_c.s2"},
    {"temp_s3_c", "temp_c.s3"},
    {"msg_id", "msg_id"},
};
#define NCOLS (sizeof(COLS) / sizeof(COLS[0]))

static json_t *path_get(json_t *o, const char *path)
{
    char key[64];
    while (o && *path) {
        size_t n = strcspn(path, ".");
        if (n >= sizeof(key))
            return NULL;
        memcpy(key, path, n);
        key[n] = '\0';
        o = json_is_object(o) ? json_object_get(o, key) : NULL;
        path += n + (path[n] == '.');
    }
    return o;
}

static void field(FILE *f, json_t *v)
{
    if (json_is_integer(v))
        fprintf(f, "%lld", (long long)json_integer_value(v));
    else if (json_is_real(v))
        fprintf(f, "%.10g", json_real_value(v));
    else if (json_is_true(v))
        fputs("true", f);
    else if (json_is_false(v))
        fputs("false", f);
    else if (json_is_string(v)) { /* classes and UTC times: no comma or quote, but be safe */
        const char *s = json_string_value(v);
        if (strpbrk(s, ",\"\n")) {
            fputc('"', f);
            for (; *s; s++) {
                if (*s == '"')
                    fputc('"', f);
                fputc(*s, f);
            }
            fputc('"', f);
        } else {
            fputs(s, f);
        }
    }
}

int sa_windows_export(const char *in, const char *out, FILE *diag)
{
    FILE *f = strcmp(in, "-") == 0 ? stdin : fopen(in, "r");
    if (!f) {
        fprintf(diag, "scour-analyze: %s: %s\n", in, strerror(errno));
        return -errno;
    }
    FILE *o = strcmp(out, "-") == 0 ? stdout : fopen(out, "w");
    if (!o) {
        int e = errno;
        fprintf(diag, "scour-analyze: %s: %s\n", out, strerror(e));
        if (f != stdin)
            fclose(f);
        return -e;
    }
    for (size_t c = 0; c < NCOLS; c++)
        fprintf(o, "%s%s", c ? "," : "", COLS[c][0]);
    fputc('\n', o);
    char *line = NULL;
    size_t cap = 0, rows = 0, lines = 0;
    long long last_seq = 0;
    unsigned char *seen = NULL; /* seen[seq]: written */
    size_t seen_cap = 0;
    int r = 0;
    while (getline(&line, &cap, f) >= 0) {
        lines++;
        const char *js = strchr(line, '{');
        json_t *w = js ? json_loads(js, JSON_DISABLE_EOF_CHECK, NULL) : NULL;
        json_t *type = json_object_get(w, "type"), *seq = json_object_get(w, "seq");
        if (!json_is_string(type) || strcmp(json_string_value(type), "window") != 0 ||
            !json_is_integer(seq) || json_integer_value(seq) < 1 ||
            json_integer_value(seq) > 100000000) {
            json_decref(w);
            continue;
        }
        size_t s = (size_t)json_integer_value(seq);
        if (s >= seen_cap) {
            size_t nc = s * 2 + 64;
            unsigned char *ns = realloc(seen, nc);
            if (!ns) {
                json_decref(w);
                r = -ENOMEM;
                break;
            }
            memset(ns + seen_cap, 0, nc - seen_cap);
            seen = ns;
            seen_cap = nc;
        }
        if (!seen[s]) {
            seen[s] = 1;
            for (size_t c = 0; c < NCOLS; c++) {
                if (c)
                    fputc(',', o);
                field(o, path_get(w, COLS[c][1]));
            }
            fputc('\n', o);
            rows++;
            last_seq = (long long)s;
        }
        json_decref(w);
    }
    free(line);
    free(seen);
    if (f != stdin)
        fclose(f);
    if ((o == stdout ? fflush(o) : fclose(o)) != 0 && r == 0) {
        r = -EIO;
        fprintf(diag, "scour-analyze: %s: write error\n", out);
    }
    if (r == 0)
        fprintf(diag, "scour-analyze: %s: %zu lines, %zu windows (last seq %lld) -> %s\n", in,
                lines, rows, last_seq, out);
    return r;
}
