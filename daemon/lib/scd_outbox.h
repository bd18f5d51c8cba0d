/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_outbox: the on-disk MQTT outbox (README.md, "MQTT topics and payloads": no loss across broker
 * outages and daemon restarts).
 *
 * Every window and alert message is appended here, durably (write + fdatasync), BEFORE it is
 * handed to the MQTT library; it leaves the outbox only when the broker has acknowledged it
 * (PUBACK for QoS 1, seen through mosquitto's on_publish callback). On restart every
 * unacknowledged record is loaded and published again, in order. Delivery is therefore
 * at-least-once: a crash between PUBACK and the persisting of the acknowledgement, or a resend
 * after a lost PUBACK, delivers a message twice; every payload carries its record id ("msg_id")
 * so that consumers drop the duplicates.
 *
 * Files, in the state directory:
 *   <name>.log    records, appended; each one (integers little-endian):
 *                   u32 magic 0x31424f53 ("SOB1")
 *                   u32 crc   CRC-32 (IEEE 802.3, as zlib's crc32) of every byte after this field
 *                   u64 id    record id, strictly increasing through the file
 *                   u16 topic_len, u8 flags (bit 0: retain), u8 qos (0..2)
 *                   u32 payload_len
 *                   topic_len bytes of topic (no NUL), payload_len bytes of payload
 *                 (24-byte header; at most SCD_OUTBOX_TOPIC_MAX / SCD_OUTBOX_PAYLOAD_MAX).
 *   <name>.meta   {"format":"scourd-outbox","version":1,"acked":A,"next":N,"base":B},
 *                 replaced atomically: every record with id <= A has been acknowledged (or
 *                 dropped, see below); N is above every id used; B is the id base of
 *                 scd_outbox_slot_id (absent in files of older versions: then the next id).
 *
 * Ids: strictly increasing, chosen by the caller at or above scd_outbox_next_id() (gaps are
 * allowed). A fresh outbox (no meta, empty log) starts at params.id_seed, by default the
 * wall-clock time in microseconds, so that ids stay unique for a consumer even if the state
 * directory is wiped (as long as the clock is roughly right); afterwards
 * next id = max(A, N, last id in the log) + 1. The meta is always written before records are
 * removed from the log, so an id is never reused.
 *
 * Slot ids (scd_outbox_slot_id): id = B + seq * SCD_OUTBOX_SLOT + j, a fixed id for the j-th
 * message about window seq. A window decided again after a crash (its records were stored, the
 * decision state was not) gets the ids it had, which are then below next id: the append says
 * -EALREADY and stores nothing, and the consumer, de-duplicating by msg_id, sees the window
 * once. B is set when the outbox is created (or first opened by this version) and kept in the
 * meta; since a window lasts far longer than SCD_OUTBOX_SLOT microseconds, a state directory
 * wiped and created again (B from the clock) still gets ids above the old ones.
 *
 * Crash safety. A record is appended with one write() and fdatasync'ed. At open, the log is read
 * record by record; the first record that is incomplete, has a bad magic or CRC, or an id not
 * above its predecessor ends the trusted part: from there to the end the bytes are saved aside to
 * "<name>.log.torn-<UTC>" (never trusted, kept for an operator), the log is truncated to the
 * trusted part and stats.torn_bytes counts them. A meta file that does not parse or has another
 * version is set aside as "<name>.meta.corrupt-<UTC>" and taken as A = 0: every record in the log
 * is then sent again (duplicates, never loss).
 *
 * Acknowledgements may come in any order; the persisted A is the head: the highest id with all
 * ids up to it acknowledged. A is persisted lazily by scd_outbox_flush() (call it about once a
 * second and at exit): losing it in a crash only causes duplicates. Compaction (a rewrite of the
 * log without the acknowledged records: temp file, fsync, rename, directory fsync) happens in
 * flush when all records are acknowledged or acknowledged bytes are at least half of the file,
 * and in append when needed for space.
 *
 * Full: the log may not exceed max_bytes. An append that does not fit even after compaction
 * DROPS THE OLDEST unacknowledged records until it fits, and counts them (stats.dropped_full;
 * append returns how many). Rationale: the newest state of the bridge matters most to the
 * operator, every window is also in the state directory's history.jsonl, and an alert's newest
 * message supersedes its older ones. Sizing: a window message is about 1 KiB, 86 a day; the default
 * 16 MiB cap lasts more than 6 months of broker outage. A single record larger than max_bytes is
 * refused (-EMSGSIZE) and nothing is dropped.
 *
 * A disk that refuses a write (full: ENOSPC, EDQUOT; unwritable: EACCES, EROFS, or the
 * compaction's temporary file cannot be made) loses nothing: an appended record is first kept in
 * memory and then written; if the write fails it stays there ("unstored"), in order, and is
 * written by the next append (which first writes those before it), by scd_outbox_retry() or by
 * scd_outbox_flush(). Records in memory are NOT handed out by scd_outbox_next_after() until
 * they are in the log: the log is what delivery trusts, and an id handed to a consumer from
 * memory could, after a crash, be given to another message. A crash loses the records in
 * memory (the daemon's decision state is not saved past them, see scourd-loop.c). They are
 * bounded by params.mem_max_bytes (default 1 MiB, about 700 windows or a month at one window
 * per 1000 s); past it THE OLDEST waiting records are dropped and counted
 * (stats.dropped_unstored), for the same reason as for a full outbox. stats.error says what the
 * disk said (0 once everything is written again).
 *
 * In memory: every pending record (topic and payload), so memory is bounded by max_bytes +
 * mem_max_bytes. Not thread-safe; one owner (the daemon's event loop). No logging; 0 or -errno.
 */
#ifndef SCD_OUTBOX_H
#define SCD_OUTBOX_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "daemon/lib/scd_file.h"

struct scd_outbox;

#define SCD_OUTBOX_MAGIC       0x31424f53u
#define SCD_OUTBOX_HEADER      24u      /* bytes of record header */
#define SCD_OUTBOX_TOPIC_MAX   1024u    /* bytes */
#define SCD_OUTBOX_PAYLOAD_MAX 1048576u /* bytes (1 MiB) */
#define SCD_OUTBOX_VERSION     1
#define SCD_OUTBOX_SLOT        64u               /* ids per window seq (scd_outbox_slot_id) */
#define SCD_OUTBOX_ID_MAX      9007199254740991u /* 2^53 - 1: slot ids stay exact in a double */

struct scd_outbox_params {
    const char *dir;        /* directory (the state directory); must exist */
    const char *name;       /* file stem; default "outbox" -> outbox.log, outbox.meta */
    uint64_t max_bytes;     /* cap on the log file, bytes; >= 4096; default 16777216 */
    uint64_t mem_max_bytes; /* cap on the records waiting in memory for the disk, bytes (log
                               format); >= 4096; default 1048576 */
    uint64_t id_seed;       /* first id of a fresh outbox; 0 (default) = CLOCK_REALTIME in us */
};

/* One pending record; the pointers stay valid until the next append, ack, flush or free. */
struct scd_outbox_rec {
    uint64_t id;
    const char *topic; /* NUL-terminated */
    const void *payload;
    size_t len; /* payload bytes */
    bool retain;
    int qos;
};

struct scd_outbox_stats {
    uint64_t pending;          /* records not yet acknowledged (in the log or in memory) */
    uint64_t pending_bytes;    /* size of those in the log, log format, bytes */
    uint64_t unstored;         /* records waiting in memory for the disk */
    uint64_t unstored_bytes;   /* their size in the log format, bytes */
    uint64_t dropped_unstored; /* records dropped from memory over mem_max_bytes */
    uint64_t store_failures;   /* failed attempts to write records waiting in memory */
    int error; /* -errno of the disk while it fails the outbox (records waiting in memory, or the
                  latest meta or compaction write failed), 0 when everything is written */
    uint64_t file_bytes; /* size of the log now, bytes */
    uint64_t acked_id;   /* head A (in memory; persisted by flush) */
    uint64_t next_id;
    uint64_t loaded;       /* pending records found at open (replayed) */
    uint64_t appended;     /* since open */
    uint64_t acked;        /* acknowledgements accepted since open */
    uint64_t dropped_full; /* unacknowledged records dropped because the outbox was full */
    uint64_t torn_bytes;   /* bytes cut from the log at open */
    uint64_t meta_corrupt; /* meta files set aside at open (0 or 1) */
    uint64_t compactions;  /* log rewrites since open */
    char last_aside[SCD_FILE_NAME_MAX]; /* newest file set aside, "" if none */
};

void scd_outbox_params_default(struct scd_outbox_params *p);

/* Opens or creates the outbox, repairs a torn tail and loads the pending records. If those
 * exceed max_bytes (written under a larger cap), the oldest are dropped as for a full outbox
 * (stats.dropped_full). 0; -EINVAL bad params; -errno of the I/O otherwise. */
int scd_outbox_new(const struct scd_outbox_params *p, struct scd_outbox **ret);
/* Flushes (persists the head) and frees; accepts NULL; returns NULL. */
struct scd_outbox *scd_outbox_free(struct scd_outbox *o);

/* The id the next append must use (so that the caller can put it into the payload first). */
uint64_t scd_outbox_next_id(const struct scd_outbox *o);

/* Appends a record: first the records still waiting in memory are written, then this one
 * (write + fdatasync). id: >= scd_outbox_next_id() (-EALREADY below it: that id, or a later one,
 * is taken; nothing is done), > 0. topic: 1..SCD_OUTBOX_TOPIC_MAX bytes, no NUL; payload:
 * 0..SCD_OUTBOX_PAYLOAD_MAX bytes; qos 0..2. When the disk refuses the write the record is kept
 * in memory (see above; stats.unstored, stats.error) and the call still succeeds: the record is
 * accepted, the id used. Returns the number of old records dropped (full outbox, or the memory
 * bound; normally 0), -EINVAL, -EALREADY, -EMSGSIZE if the record alone exceeds max_bytes,
 * -ENOMEM. */
int scd_outbox_append(struct scd_outbox *o, uint64_t id, const char *topic, const void *payload,
                      size_t len, bool retain, int qos);

/* Writes the records waiting in memory (oldest first, as far as the disk allows). 0 when none is
 * left waiting, else -errno of the disk (ENOSPC, EACCES, ...). Also done by append and flush. */
int scd_outbox_retry(struct scd_outbox *o);

/* The id of the j-th message about window seq: base + seq * SCD_OUTBOX_SLOT + j (see "Slot
 * ids"); 0 if j >= SCD_OUTBOX_SLOT or the id would exceed SCD_OUTBOX_ID_MAX. */
uint64_t scd_outbox_slot_id(const struct scd_outbox *o, uint64_t seq, unsigned j);

/* The oldest pending (unacknowledged) record with id > after_id: 0 and *ret filled, or -ENOENT.
 * after_id = 0 gives the oldest. O(log n). */
int scd_outbox_next_after(const struct scd_outbox *o, uint64_t after_id,
                          struct scd_outbox_rec *ret);

/* Marks record id acknowledged. 0; -ENOENT if it is not pending (unknown, dropped, or already
 * acknowledged: a duplicate PUBACK is harmless). */
int scd_outbox_ack(struct scd_outbox *o, uint64_t id);

/* Writes the records waiting in memory, persists the head if it moved and compacts when
 * worthwhile (see above). 0 or -errno (of the first that failed). */
int scd_outbox_flush(struct scd_outbox *o);

size_t scd_outbox_pending(const struct scd_outbox *o);
void scd_outbox_get_stats(const struct scd_outbox *o, struct scd_outbox_stats *ret);

/* CRC-32 (IEEE, reflected, init and final xor 0xffffffff): crc = scd_outbox_crc32(0, buf, n),
 * chainable. Exposed for tests and tools. */
uint32_t scd_outbox_crc32(uint32_t crc, const void *buf, size_t len);

#endif
