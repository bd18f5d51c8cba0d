/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_state: the daemon's state directory (daemon/lib/README.md).
 *
 * Layout of the directory (systemd's StateDirectory=, default /var/lib/scourd):
 *   baseline.json          the decision engine's state (baseline, references, alert ids) in an
 *                          envelope {"format":"scourd-state","version":1,"name":"baseline.json",
 *                          "saved_utc":"2026-01-02T03:04:05Z","data":<the engine's JSON>};
 *                          replaced atomically (scd_file_write_atomic) on every save.
 *   history.jsonl          window history, one compact JSON object per line, appended and
 *                          fsync'ed per window; holds at most history_max lines: the append that
 *                          would exceed it first renames it to history.jsonl.1 (replacing the
 *                          previous one), so the newest history_max..2*history_max-1 windows are
 *                          always on disk and the total stays bounded.
 *   history.jsonl.1        the previous history file.
 *   outbox.log, outbox.meta   the MQTT outbox (scd_outbox.h).
 *   <name>.corrupt-<UTC>   a file that failed validation, set aside (never read again).
 *   <name>.torn-<UTC>      bytes cut from the end of an append-only file after a crash mid-write.
 *   <name>.tmp-<pid>       a replacement being written; left only by a crash before its rename,
 *                          and then removed by the next scd_state_new (one writer per directory:
 *                          the daemon owns it).
 *
 * Never trusted: a JSON document that does not parse (jansson), has the wrong format, version or
 * name, or no "data", is renamed to <name>.corrupt-<UTC> and reported with -EBADMSG; the
 * caller then starts as if there were none (for the baseline: commissioning starts again, and the
 * daemon says so in its log). A history line that is not a JSON object is skipped and counted;
 * an unterminated last line (crash mid-append) is cut off when the state is opened, saved aside
 * as history.jsonl.torn-<UTC> and counted.
 *
 * A disk that refuses a write (full: ENOSPC, EDQUOT; unwritable: EACCES, EROFS) loses nothing
 * that fits in memory: a history line that cannot be appended waits in memory, in order, and
 * the lines after it queue behind it (the history stays in window order); a document that
 * cannot be saved is kept (only its latest version: a newer save of the same name replaces it);
 * both are written by scd_state_retry() (call it every few seconds while stats.error is set)
 * and by the next append. Waiting history lines are bounded by params.mem_max_bytes (default
 * 1 MiB, about 700 windows); past it THE OLDEST are dropped and counted
 * (stats.history_dropped): the newest windows matter most. A crash loses what waits in memory.
 * Short writes are continued, so errors are the disk's own (ENOSPC rather than EIO).
 *
 * Not thread-safe; one owner (the daemon's event loop). Functions return 0 (or a count) or a
 * negative errno and never log: the daemon logs from the return codes and scd_state_stats.
 */
#ifndef SCD_STATE_H
#define SCD_STATE_H

#include <stddef.h>
#include <stdint.h>
#include <time.h>

#include "daemon/lib/scd_file.h"

struct scd_state;

#define SCD_STATE_VERSION      1
#define SCD_STATE_BASELINE     "baseline.json"
#define SCD_STATE_HISTORY      "history.jsonl"
#define SCD_STATE_HISTORY_PREV "history.jsonl.1"
#define SCD_STATE_DOC_MAX      16777216u /* bytes (16 MiB): larger documents are refused */
#define SCD_STATE_LINE_MAX     65536u    /* bytes (64 KiB): longest history line accepted */

struct scd_state_params {
    const char *dir;        /* state directory; must exist (it is not created: systemd's
                               StateDirectory= or the caller makes it); default "/var/lib/scourd" */
    unsigned history_max;   /* lines per history file, 1..10000000; default 100000 */
    uint64_t mem_max_bytes; /* history lines waiting in memory for the disk, bytes; >= 4096;
                               default 1048576 */
};

struct scd_state_stats {
    uint64_t set_aside;          /* files renamed or saved aside since open */
    uint64_t history_lines;      /* lines in history.jsonl now */
    uint64_t history_rotations;  /* renames history.jsonl -> history.jsonl.1 since open */
    uint64_t history_bad_lines;  /* lines skipped by scd_state_history_load (not JSON objects) */
    uint64_t history_duplicates; /* appends refused as already in the history (by msg_id) */
    uint64_t history_torn_bytes; /* bytes cut from an unterminated last line at open */
    uint64_t stale_tmp_removed;  /* "<name>.tmp-<pid>" files of a crashed writer removed at open */
    char last_aside[SCD_FILE_NAME_MAX]; /* name of the latest file set aside, "" if none */
    uint64_t history_waiting;           /* history lines waiting in memory for the disk */
    uint64_t history_waiting_bytes;     /* their bytes, with the newlines */
    uint64_t history_dropped;           /* waiting lines dropped over mem_max_bytes */
    uint64_t docs_waiting;              /* documents waiting in memory for the disk */
    uint64_t docs_waiting_bytes;
    uint64_t store_failures; /* writes the disk refused (each attempt of each line/document) */
    int error;               /* -errno of the disk while something waits in memory, else 0 */
};

void scd_state_params_default(struct scd_state_params *p);

/* Opens the existing directory, repairs a torn history tail (see above) and counts the history
 * lines. 0, -EINVAL (bad params), -ENOENT if the directory does not exist (nothing is created),
 * -errno of open/read otherwise. */
int scd_state_new(const struct scd_state_params *p, struct scd_state **ret);
struct scd_state *scd_state_free(struct scd_state *s);

int scd_state_dirfd(const struct scd_state *s);       /* for scd_file_* on other files */
const char *scd_state_dir(const struct scd_state *s); /* the path given */

/* Saves data_json (a JSON value: checked with jansson, -EINVAL if it does not parse) under name
 * (e.g. SCD_STATE_BASELINE) in the versioned envelope, atomically. now: wall-clock time for
 * "saved_utc". 0 saved; 1 the disk refused it (stats.error): kept in memory and saved by
 * scd_state_retry (a later save of the same name replaces it); -errno otherwise. */
int scd_state_save_json(struct scd_state *s, const char *name, const char *data_json, time_t now);

/* Loads name: *ret_data_json = malloc'ed compact JSON text of the envelope's "data" (free it).
 * 0; -ENOENT if there is none; -EBADMSG if it is corrupt or of another version: then it has been
 * set aside (stats.last_aside names the new file) and *ret_data_json is untouched; -EFBIG if larger
 * than SCD_STATE_DOC_MAX (also set aside); -errno of the I/O otherwise. now: for the aside name. */
int scd_state_load_json(struct scd_state *s, const char *name, time_t now, char **ret_data_json);

/* Appends one window record (a JSON object on one line, no '\n' inside; checked with jansson,
 * -EINVAL otherwise; at most SCD_STATE_LINE_MAX bytes) to history.jsonl and fdatasyncs it,
 * rotating first when the file already holds history_max lines; lines still waiting in memory
 * are written first. A record with an integer "msg_id" at or below the highest msg_id already
 * in the history (its last line at open, or appended since) is a window decided again after a
 * crash: not appended, counted (stats.history_duplicates), returns 2. 0 written; 1 the disk
 * refused it (stats.error): it waits in memory, in order; -EINVAL, -ENOMEM. */
int scd_state_history_append(struct scd_state *s, const char *json_line);

/* Writes what waits in memory: history lines (oldest first, as far as the disk allows), then
 * the documents. 0 when nothing is left waiting, else -errno of the disk. */
int scd_state_retry(struct scd_state *s);

/* Calls fn for each of the newest max_lines valid history lines (history.jsonl.1 then
 * history.jsonl), oldest first; line is NUL-terminated, without the '\n'. fn returning non-zero
 * stops the walk and that value is returned. Otherwise returns the number of lines passed. Bad
 * lines are skipped and counted in stats.history_bad_lines. Reads whole files: meant for startup.
 */
int scd_state_history_load(struct scd_state *s, size_t max_lines,
                           int (*fn)(void *userdata, const char *line, size_t len), void *userdata);

void scd_state_get_stats(const struct scd_state *s, struct scd_state_stats *ret);

#endif
