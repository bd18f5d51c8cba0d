/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scourd: the program's own parts (not in libscd.a): command line, logging and the event loop.
 * scourd.c holds main and options; scourd-log.c the logging; scourd-loop.c the sd-event loop
 * that ties the input driver, the pipeline, the MQTT publisher and the state directory
 * together. */
#ifndef SCOURD_H
#define SCOURD_H

#include <stdbool.h>
#include <syslog.h>

#include "daemon/lib/scd_config.h"
#include "drivers/drv_version.h"

/* one version for every program: drivers/drv_version.h */
#define SCOURD_VERSION SCOURWATCH_VERSION

struct scourd_opts {
    const char *config_path;           /* -c FILE */
    const char *interface;             /* --interface IF: overrides [can] interface */
    const char *replay;                /* --replay FILE|-: candump log instead of SocketCAN */
    double speed;                      /* --speed X: replay pacing, 0 = as fast as possible */
    const char *state_dir;             /* --state-dir DIR: overrides [state] directory (and
                                          $STATE_DIRECTORY from systemd) */
    bool exit_on_eof;                  /* --exit-on-eof: at the end of a replay, deliver and stop */
    double drain_timeout_s;            /* --drain-timeout S: how long to wait for the broker then */
    const struct scd_config *file_cfg; /* the config as the file said at start, before the
                                          command line's overrides (what SIGHUP compares) */
};

/* Logging (scourd-log.c): every message of the program goes through scourd_logf(). prio is a
 * syslog priority (LOG_ERR ... LOG_DEBUG); messages above the configured level are dropped.
 * fields: NULL, or a NULL-terminated array of "KEY=value" journal fields (KEY upper case,
 * [A-Z0-9_], not starting with '_'), built by the caller (struct scourd_fields below).
 *
 * Where a message goes is decided once, at the first message, from stderr:
 *  - stderr is the journal stream systemd connected ($JOURNAL_STREAM = "DEV:INODE" equals
 *    stderr's st_dev:st_ino): sent natively (sd_journal_sendv) with MESSAGE=, PRIORITY=,
 *    SYSLOG_IDENTIFIER=scourd, BRIDGE_ID= (once set) and the fields, so that
 *    `journalctl ALERT_CLASS=scour` works; if the journal socket refuses a message, it goes to
 *    stderr as "<N>message", which the same stream still reads with its priority;
 *  - a terminal or a regular file: "scourd: LEVEL: message" (LEVEL = err, warning, notice, ...);
 *  - anything else (a pipe or a socket: systemd-cat, a syslog-style collector): "<N>message",
 *    the sd-daemon(3) priority prefix such readers parse.
 * The fields are for the journal only; the other forms print the message. */
void scourd_logf(int prio, const char *const *fields, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
#define scourd_log(prio, ...) scourd_logf(prio, NULL, __VA_ARGS__)
void scourd_set_log_level(int prio);
/* BRIDGE_ID= of every later journal message ([mqtt] bridge_id). */
void scourd_log_set_bridge_id(const char *bridge_id);

/* A field list for scourd_logf() on the caller's stack: struct scourd_fields f = {0}; then
 * scourd_fields_add(&f, "WINDOW_SEQ=%llu", seq) ...; scourd_logf(prio, f.v, ...). A field that
 * does not fit (more than SCOURD_FIELDS_MAX, or buf full) is left out, never cut. */
#define SCOURD_FIELDS_MAX 16
struct scourd_fields {
    const char *v[SCOURD_FIELDS_MAX + 1]; /* NULL-terminated */
    size_t n, used;
    char buf[768];
};
void scourd_fields_add(struct scourd_fields *f, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* The state directory, chosen once at start (scourd-state.c; scourd(8) "STATE DIRECTORY"):
 *   --state-dir DIR     created (mode 0700, parent must exist) if missing: asked for explicitly;
 *   $STATE_DIRECTORY    systemd's StateDirectory= (the first of its ':'-separated paths);
 *   [state] directory   only if it exists; a replay does not use the service's (the default
 *                       /var/lib/scourd or below it);
 *   otherwise a replay keeps its state in a private temporary directory, removed by
 *   scourd_statedir_done, and live input is refused with -ENOENT (exit EX_CONFIG).
 * Logs why on failure; returns 0 or a negative errno. */
struct scourd_statedir {
    char path[SCD_CONFIG_PATH_MAX];
    const char *source; /* "--state-dir", "$STATE_DIRECTORY", "[state] directory", "temporary" */
    bool temporary;     /* made by scourd_statedir_pick: removed with its files at exit */
};
int scourd_statedir_pick(const struct scourd_opts *o, const struct scd_config *cfg,
                         struct scourd_statedir *ret);
void scourd_statedir_done(struct scourd_statedir *sd);

/* Runs the daemon until SIGTERM/SIGINT (or the end of a replay with exit_on_eof). Returns the
 * process exit status. */
int scourd_run(const struct scourd_opts *o, struct scd_config *cfg);

/* [mqtt] password_file = pf (an absolute path, or a credential name in $CREDENTIALS_DIRECTORY):
 * it exists, is a regular file, is not accessible by others (by group either, for a path), is
 * owned by the running user or root, and its first line is a password; each failure is logged
 * naming the file. check_only (--check-config): a credential name without
 * $CREDENTIALS_DIRECTORY is not checked (the unit provides it). 0 or -errno. */
int scourd_check_password_file(const char *pf, bool check_only);

#endif
