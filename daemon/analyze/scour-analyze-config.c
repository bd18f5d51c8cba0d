/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scour-analyze: the configuration of an analysis. It starts from scourd's defaults or from the
 * file given by -c, and the command-line options set keys of it (--segment is
 * [analysis] segment_s, ...). The options are not applied to the struct here: the effective
 * configuration is printed (scd_config_print), the keys the options set are replaced in that
 * text, and the text is parsed again (scd_config_parse_string). So an option's value goes
 * through the same key table, value parser, range checks and cross-field validation as a line
 * of scourd.conf, and scour-analyze cannot have defaults or limits of its own. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/analyze/scour-analyze.h"

int sa_override_set(struct sa_overrides *ov, const char *label, const char *section,
                    const char *key, const char *value)
{
    struct sa_override *o = NULL;
    for (size_t i = 0; i < ov->n; i++)
        if (strcmp(ov->o[i].key, key) == 0 && strcmp(ov->o[i].section, section) == 0)
            o = &ov->o[i];
    if (!o) {
        if (ov->n == SA_MAX_OVERRIDES)
            return -ENOSPC;
        o = &ov->o[ov->n++];
    }
    if (strlen(value) >= sizeof(o->value) || strchr(value, '\n'))
        return -EINVAL;
    o->label = label;
    o->section = section;
    o->key = key;
    snprintf(o->value, sizeof(o->value), "%s", value);
    return 0;
}

const struct sa_override *sa_override_get(const struct sa_overrides *ov, const char *key)
{
    for (size_t i = 0; i < ov->n; i++)
        if (strcmp(ov->o[i].key, key) == 0)
            return &ov->o[i];
    return NULL;
}

int sa_config_base(const char *path, struct scd_config *ret, FILE *diag)
{
    if (!path) {
        scd_config_defaults(ret);
        return 0;
    }
    char err[512];
    int r = scd_config_load(path, ret, err, sizeof(err));
    if (r < 0)
        fprintf(diag, "scour-analyze: %s\n", err);
    return r;
}

/* The line "key = value" of the printed config, if it is one of an override in section:
 * that override, else NULL. */
static const struct sa_override *line_override(const struct sa_overrides *ov, const char *section,
                                               const char *line, size_t len)
{
    for (size_t i = 0; i < ov->n; i++) {
        size_t k = strlen(ov->o[i].key);
        if (strcmp(ov->o[i].section, section) == 0 && len > k + 2 &&
            memcmp(line, ov->o[i].key, k) == 0 && memcmp(line + k, " =", 2) == 0)
            return &ov->o[i];
    }
    return NULL;
}

/* Rewrites text (the printed config) with the overrides in place of their keys' lines into f;
 * line_of[i] is the line override i ends up on. */
static void rewrite(const char *text, const struct sa_overrides *ov, FILE *f, unsigned *line_of)
{
    char section[64] = "";
    unsigned line = 0;
    for (const char *p = text; *p;) {
        const char *nl = strchr(p, '\n');
        size_t len = nl ? (size_t)(nl - p) : strlen(p);
        line++;
        const struct sa_override *o = NULL;
        if (len > 2 && p[0] == '[' && p[len - 1] == ']' && len - 2 < sizeof(section))
            snprintf(section, sizeof(section), "%.*s", (int)(len - 2), p + 1);
        else
            o = line_override(ov, section, p, len);
        if (o) {
            fprintf(f, "%s = %s\n", o->key, o->value);
            line_of[o - ov->o] = line;
        } else {
            fprintf(f, "%.*s\n", (int)len, p);
        }
        p += len + (nl != NULL);
    }
}

/* "scour-analyze options:LINE: [section] key: what" -> names the option of that line. */
static void report(const char *err, const struct sa_overrides *ov, const unsigned *line_of,
                   FILE *diag)
{
    static const char name[] = "scour-analyze options:";
    const char *msg = err;
    unsigned line = 0;
    if (strncmp(err, name, sizeof(name) - 1) == 0) {
        char *end;
        line = (unsigned)strtoul(err + sizeof(name) - 1, &end, 10);
        msg = *end == ':' ? end + 1 : err + sizeof(name) - 1;
        msg += *msg == ' ';
    }
    for (size_t i = 0; i < ov->n; i++)
        if (line && line_of[i] == line) {
            fprintf(diag, "scour-analyze: %s %s: %s\n", ov->o[i].label, ov->o[i].value, msg);
            return;
        }
    fprintf(diag, "scour-analyze: with the options given: %s\n", msg);
}

int sa_config_apply(const struct scd_config *base, const struct sa_overrides *ov,
                    struct scd_config *ret, FILE *diag)
{
    if (ov->n == 0) {
        *ret = *base;
        return 0;
    }
    char *text = NULL, *out = NULL;
    size_t tlen = 0, olen = 0;
    FILE *f = open_memstream(&text, &tlen);
    if (!f)
        return -ENOMEM;
    int r = scd_config_print(base, f);
    if (fclose(f) != 0 || r < 0) {
        free(text);
        return r < 0 ? r : -ENOMEM;
    }
    unsigned line_of[SA_MAX_OVERRIDES] = {0};
    f = open_memstream(&out, &olen);
    if (!f) {
        free(text);
        return -ENOMEM;
    }
    rewrite(text, ov, f, line_of);
    free(text);
    if (fclose(f) != 0) {
        free(out);
        return -ENOMEM;
    }
    for (size_t i = 0; i < ov->n; i++)
        if (!line_of[i]) { /* a key the config does not have (--set) */
            fprintf(diag, "scour-analyze: %s %s: scourd.conf has no key [%s] %s\n", ov->o[i].label,
                    ov->o[i].value, ov->o[i].section, ov->o[i].key);
            free(out);
            return -EINVAL;
        }
    char err[512];
    r = scd_config_parse_string(out, "scour-analyze options", ret, err, sizeof(err));
    free(out);
    if (r < 0)
        report(err, ov, line_of, diag);
    return r;
}
