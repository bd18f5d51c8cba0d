/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_config_keys: the table of every config key (internal to scd_config*.c).
 *
 * One row per key (scd_config_table.c): section, name, type, where it lives in struct
 * scd_config, its range, default, unit, documentation, the library parameter it sets and
 * whether a SIGHUP applies it. The parser, the printer, the validator, the defaults,
 * scd_config_equal(), the reload merge and the generated documentation (etc/scourd.conf, the key
 * reference of scourd.conf(5)) all walk this one table, so a key cannot be parsed but not
 * printed, documented but not checked, or given two defaults.
 */
#ifndef SCD_CONFIG_KEYS_H
#define SCD_CONFIG_KEYS_H

#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>

#include "daemon/lib/scd_config.h"

enum scd_config_ktype {
    SCD_KT_BOOL,   /* bool */
    SCD_KT_UINT,   /* unsigned */
    SCD_KT_U32,    /* uint32_t, decimal */
    SCD_KT_HEX,    /* uint32_t, printed 0x%03X, read decimal or 0x... */
    SCD_KT_U64,    /* uint64_t */
    SCD_KT_SIGN,   /* int, -1 or +1 */
    SCD_KT_DOUBLE, /* double, finite */
    SCD_KT_STR,    /* char[size] */
    SCD_KT_ENUM,   /* int-sized enum, names in enum_names, values in enum_vals */
    SCD_KT_CAL,    /* [calibration] point, repeated */
};

/* flags */
#define SCD_KF_MIN_EXCL 0x01u /* x > min (not >=) */
#define SCD_KF_MAX_EXCL 0x02u /* x < max (not <=) */
#define SCD_KF_EMPTY_OK 0x04u /* string may be empty */
#define SCD_KF_IDENT    0x08u /* string of [A-Za-z0-9_-] only */
#define SCD_KF_TOPIC    0x10u /* MQTT topic: no '+', '#', no leading/trailing '/' */
#define SCD_KF_NOSPACE  0x20u /* no whitespace inside (interface, host) */
#define SCD_KF_EVEN     0x40u /* integer must be even */
#define SCD_KF_DERIVED  0x80u /* empty in the file = derived (from bridge_id); never empty after */

struct scd_config_key {
    const char *section;
    const char *name;
    enum scd_config_ktype type;
    size_t off;  /* offsetof(struct scd_config, ...) */
    size_t size; /* SCD_KT_STR: buffer size */
    double min, max;
    unsigned flags;
    const char *const *enum_names; /* SCD_KT_ENUM: NULL-terminated */
    const int *enum_vals;          /* SCD_KT_ENUM: value of each name */
    const char *def;     /* the default, as a file would write it (read by the file's parser);
                            NULL only for [calibration] point (no points by default) */
    const char *shipped; /* the value etc/scourd.conf sets when it is not the default: the
                            [mqtt] keys of the gateway broker's scourd account (etc/mosquitto);
                            NULL = the file sets the default */
    const char *unit;    /* for the documentation, NULL = none */
    const char *range;   /* range text for the documentation when it depends on other keys;
                            NULL = made from min, max and flags */
    const char *doc;     /* plain sentences */
    const char *sets;    /* the library parameter it sets (documentation), NULL = the program's */
    bool live;           /* a SIGHUP applies it at once (else: at the next restart) */
    bool study;          /* default chosen by the detection study */
};

struct scd_config_section {
    const char *name;
    const char *doc;
};

extern const struct scd_config_key scd_config_keys[];
extern const size_t scd_config_nkeys;
extern const struct scd_config_section scd_config_sections[]; /* {NULL} ends; print order */

/* Index of section/name in scd_config_keys, or -1. */
int scd_config_key_find(const char *section, const char *name);
bool scd_config_section_known(const char *section);

/* Where an error is reported: file name (NULL for scd_config_validate), the line of each key
 * (NULL or 0 = not from a file) and of each calibration point. */
struct scd_config_msg {
    const char *file;
    const unsigned *key_lines; /* [scd_config_nkeys] */
    const unsigned *cal_lines; /* [SCD_CONFIG_CAL_MAX] */
    char *err;
    size_t errlen;
};

/* Writes "<file>:<line>: [<section>] <key>: <message>" (parts left out when file is NULL,
 * line is 0, section or key is NULL) and returns -EINVAL. */
int scd_config_fail(const struct scd_config_msg *m, unsigned line, const char *section,
                    const char *key, const char *fmt, ...) __attribute__((format(printf, 5, 6)));

/* Shortest text that strtod reads back to x (C locale assumed), into buf[32]. */
const char *scd_config_fmt_double(char buf[32], double x);

/* Text of a key's value into buf (size bytes). Returns buf. SCD_KT_CAL not handled. */
const char *scd_config_fmt_value(const struct scd_config_key *k, const struct scd_config *cfg,
                                 char *buf, size_t size);

/* Parses text as the value of key k into cfg (range checked). On error writes the message for
 * line and returns -EINVAL. SCD_KT_CAL not handled. */
int scd_config_parse_value(const struct scd_config_key *k, const char *text, struct scd_config *cfg,
                           const struct scd_config_msg *m, unsigned line);

/* Range and content check of key k's current value in cfg. */
int scd_config_check_value(const struct scd_config_key *k, const struct scd_config *cfg,
                           const struct scd_config_msg *m, unsigned line);

/* Checks calibration point i against the points before it (depth 0 first, increasing,
 * monotone MSR and f, ranges). */
int scd_config_check_cal_point(const struct scd_config *cfg, size_t i,
                               const struct scd_config_msg *m, unsigned line);

/* Full check: every key, the calibration curve, the cross-field constraints. */
int scd_config_check_all(const struct scd_config *cfg, const struct scd_config_msg *m);

#endif
