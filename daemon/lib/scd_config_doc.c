/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_config_doc: the documentation generated from the key table: the shipped config file
 * (etc/scourd.conf, `scourd --config-template`) and the key reference of scourd.conf(5). */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "daemon/lib/scd_config.h"
#include "daemon/lib/scd_config_keys.h"

#define WRAP 96 /* columns of the config file's comments */

static const char *const template_head =
    "# scourd.conf: configuration of the scour monitoring daemon scourd (and of scour-analyze).\n"
    "#\n"
    "# Installed as /etc/scourd/scourd.conf. Every key is listed below, set to its built-in\n"
    "# default, but for the [mqtt] keys of the gateway broker's scourd account (TLS to\n"
    "# 127.0.0.1:8883 with a password), whose comments name the built-in default. The file is\n"
    "# generated from the daemon's key table; `scourd --config-template` prints it again.\n"
    "# `scourd --check-config FILE` validates a file and prints the effective configuration.\n"
    "# scourd.conf(5) has the same reference.\n"
    "#\n"
    "# Syntax: [section] headers; \"key = value\" lines; comments on their own line start with "
    "'#'\n"
    "# or ';', and \" ;\" (whitespace, then ';') starts a comment after a value. Lines are at "
    "most\n"
    "# 190 characters. An unknown section or key, a key given twice, a value out of range or of\n"
    "# the wrong type is an error naming file, line and key; nothing is silently ignored. Values\n"
    "# are not unquoted: write host = localhost, not host = \"localhost\" (quotes are refused).\n"
    "# Numbers: decimal, C locale ('.' as the decimal point), e.g. 100, 0.8, 1e-05; no nan or\n"
    "# inf. CAN IDs may be written in hex (0x180). Booleans: true, false, yes, no, 1, 0.\n"
    "# Units are SI and named in the key where it helps (_hz, _s, _m, _bytes).\n"
    "# SIGHUP re-reads the file: keys marked \"live\" apply at once, the others at the next\n"
    "# restart (scourd logs each changed key and whether it was applied).\n"
    "# Defaults marked [study] were chosen by the detection study (DETECTION.md in the\n"
    "# documentation, /usr/share/doc/scourwatch or /usr/local/share/doc/scourwatch).\n";

/* ---- facts of a key, shared by both writers -------------------------------------------------- */

static void fmt_bound(const struct scd_config_key *k, double v, char buf[32])
{
    if (k->type == SCD_KT_HEX)
        snprintf(buf, 32, "0x%03X", (unsigned)v);
    else
        scd_config_fmt_double(buf, v);
}

/* "1..127", "0 < x <= 1", the table's own text, or "" (booleans, signs, strings, choices). */
static const char *range_doc(const struct scd_config_key *k, char *buf, size_t size)
{
    char lo[32], hi[32];
    buf[0] = '\0';
    if (k->range) {
        snprintf(buf, size, "%s", k->range);
        return buf;
    }
    switch (k->type) {
    case SCD_KT_UINT:
    case SCD_KT_U32:
    case SCD_KT_U64:
    case SCD_KT_HEX:
    case SCD_KT_DOUBLE:
        fmt_bound(k, k->min, lo);
        fmt_bound(k, k->max, hi);
        if (k->flags & (SCD_KF_MIN_EXCL | SCD_KF_MAX_EXCL))
            snprintf(buf, size, "%s %s x %s %s", lo, (k->flags & SCD_KF_MIN_EXCL) ? "<" : "<=",
                     (k->flags & SCD_KF_MAX_EXCL) ? "<" : "<=", hi);
        else
            snprintf(buf, size, "%s%s..%s", (k->flags & SCD_KF_EVEN) ? "even, " : "", lo, hi);
        break;
    default:
        break;
    }
    return buf;
}

/* The type, unit and range, as "integer; frames; 1..1024" (no default). */
static const char *type_doc(const struct scd_config_key *k, char *buf, size_t size)
{
    char r[96];
    range_doc(k, r, sizeof(r));
    const char *unit = k->unit ? k->unit : "";
    const char *sep = k->unit ? "; " : "";
    switch (k->type) {
    case SCD_KT_BOOL:
        snprintf(buf, size, "boolean");
        break;
    case SCD_KT_SIGN:
        snprintf(buf, size, "sign");
        break;
    case SCD_KT_UINT:
    case SCD_KT_U32:
    case SCD_KT_U64:
        snprintf(buf, size, "integer%s%s; %s", sep, unit, r);
        break;
    case SCD_KT_HEX:
        snprintf(buf, size, "CAN ID; %s; %s", unit, r);
        break;
    case SCD_KT_DOUBLE:
        snprintf(buf, size, "real%s%s; %s", sep, unit, r);
        break;
    case SCD_KT_STR: {
        int empty = (k->flags & (SCD_KF_EMPTY_OK | SCD_KF_DERIVED)) != 0;
        snprintf(buf, size, "string, %s%zu characters%s%s%s%s", empty ? "at most " : "1..",
                 k->size - 1, (k->flags & SCD_KF_IDENT) ? " of [A-Za-z0-9_-]" : "",
                 (k->flags & SCD_KF_NOSPACE) ? ", no whitespace" : "",
                 (k->flags & SCD_KF_TOPIC) ? ", no + or #, no leading or trailing /" : "",
                 empty ? "; empty allowed" : "");
        break;
    }
    case SCD_KT_ENUM:
        snprintf(buf, size, "choice");
        break;
    case SCD_KT_CAL:
        snprintf(buf, size,
                 "depth_m, msr, f_hz[, sd_rel_msr, sd_rel_f] (three or five reals); may be "
                 "given once per depth");
        break;
    }
    return buf;
}

static const char *reload_doc(const struct scd_config_key *k)
{
    return k->live ? "Applies on SIGHUP." : "Needs a restart.";
}

/* ---- the config file ------------------------------------------------------------------------- */

/* Writes "# " + text wrapped at WRAP columns. */
static void put_comment(FILE *f, const char *text)
{
    const char *p = text;
    while (*p) {
        size_t room = WRAP - 2, n = strlen(p);
        if (n > room) {
            n = room;
            while (n > 0 && p[n] != ' ')
                n--;
            if (n == 0) /* one word longer than a line */
                n = strcspn(p, " ");
        }
        fprintf(f, "# %.*s\n", (int)n, p);
        p += n;
        while (*p == ' ')
            p++;
    }
}

int scd_config_write_template(FILE *f)
{
    struct scd_config def;
    scd_config_defaults(&def);
    fputs(template_head, f);
    for (size_t s = 0; scd_config_sections[s].name; s++) {
        const char *sec = scd_config_sections[s].name;
        fprintf(f, "\n[%s]\n", sec);
        put_comment(f, scd_config_sections[s].doc);
        for (size_t i = 0; i < scd_config_nkeys; i++) {
            const struct scd_config_key *k = &scd_config_keys[i];
            if (strcmp(k->section, sec) != 0)
                continue;
            char t[160], text[1200], v[SCD_CONFIG_PATH_MAX + 8];
            type_doc(k, t, sizeof(t));
            if (k->type == SCD_KT_ENUM) {
                size_t len = (size_t)snprintf(t, sizeof(t), "one of");
                for (size_t j = 0; k->enum_names[j]; j++)
                    len += (size_t)snprintf(t + len, sizeof(t) - len, "%s %s", j ? "," : "",
                                            k->enum_names[j]);
            }
            const char *val = (k->flags & SCD_KF_DERIVED) ? "" : k->def;
            if (k->type != SCD_KT_STR && k->type != SCD_KT_CAL)
                val = scd_config_fmt_value(k, &def, v, sizeof(v));
            char dflt[SCD_CONFIG_PATH_MAX + 40] = "";
            if (k->shipped)
                snprintf(dflt, sizeof(dflt), "; built-in default: %s", *val ? val : "empty");
            snprintf(text, sizeof(text), "%s: %s (%s; %s%s)%s", k->name, k->doc, t,
                     k->live ? "live" : "restart", dflt, k->study ? " [study]" : "");
            fputc('\n', f);
            put_comment(f, text);
            if (k->shipped)
                val = k->shipped;
            if (k->type != SCD_KT_CAL)
                fprintf(f, "%s =%s%s\n", k->name, *val ? " " : "", val);
        }
    }
    return ferror(f) ? -EIO : 0;
}

/* ---- the man page's key reference -------------------------------------------------------------
 */

/* Text with roff's specials escaped: '-' as \-, '\' as \e; a line never starts with '.' or '\''
 * (the caller starts every text on a line of its own). */
static void put_roff(FILE *f, const char *s)
{
    if (*s == '.' || *s == '\'')
        fputs("\\&", f);
    for (; *s; s++) {
        if (*s == '-')
            fputs("\\-", f);
        else if (*s == '\\')
            fputs("\\e", f);
        else
            fputc(*s, f);
    }
}

static void put_man_key(FILE *f, const struct scd_config_key *k, const struct scd_config *def)
{
    char t[160], v[SCD_CONFIG_PATH_MAX + 8];
    fputs(".TP\n.B ", f);
    put_roff(f, k->name);
    fputc('\n', f);
    if (k->type == SCD_KT_ENUM) {
        fputs("choice:\n", f);
        for (size_t j = 0; k->enum_names[j]; j++)
            fprintf(f, ".BR %s %s\n", k->enum_names[j], k->enum_names[j + 1] ? "," : ";");
    } else {
        put_roff(f, type_doc(k, t, sizeof(t)));
    }
    if (k->type == SCD_KT_CAL) {
        fputs("; default: none.\n", f);
    } else if (k->type == SCD_KT_STR && (k->flags & SCD_KF_DERIVED || !*k->def)) {
        fputs("; default empty.\n", f);
    } else {
        fputs(k->type == SCD_KT_ENUM ? "default\n" : "; default\n", f);
        fputs(".BR ", f);
        put_roff(f, k->type == SCD_KT_STR ? k->def : scd_config_fmt_value(k, def, v, sizeof(v)));
        fputs(" .\n", f);
    }
    if (k->shipped) {
        fputs("The shipped file sets\n.BR ", f);
        put_roff(f, k->shipped);
        fputs(" .\n", f);
    }
    put_roff(f, k->doc);
    fputc('\n', f);
    put_roff(f, reload_doc(k));
    fputc('\n', f);
    if (k->study)
        fputs("[study]\n", f);
}

int scd_config_write_man_keys(FILE *f)
{
    struct scd_config def;
    scd_config_defaults(&def);
    for (size_t s = 0; scd_config_sections[s].name; s++) {
        const char *sec = scd_config_sections[s].name;
        fprintf(f, ".SS \"[%s]\"\n", sec);
        put_roff(f, scd_config_sections[s].doc);
        fputc('\n', f);
        for (size_t i = 0; i < scd_config_nkeys; i++)
            if (strcmp(scd_config_keys[i].section, sec) == 0)
                put_man_key(f, &scd_config_keys[i], &def);
    }
    return ferror(f) ? -EIO : 0;
}
