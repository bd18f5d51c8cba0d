/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_outbox: append-only, CRC-checked record log with a persisted acknowledgement head
 * (see scd_outbox.h for the format and the rules). */
#include "daemon/lib/scd_outbox.h"

#include <errno.h>
#include <fcntl.h>
#include <jansson.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#include "drivers/drv_le.h"

#define META_FORMAT   "scourd-outbox"
#define META_MAX      4096
#define COMPACT_MIN   65536 /* bytes of acknowledged records worth a rewrite on their own */
#define NAME_STEM_MAX 64

struct entry {
    uint64_t id;
    char *topic;
    void *payload;
    size_t len;
    uint32_t rec_bytes; /* size in the log format */
    uint8_t qos;
    bool retain;
    bool acked;
    bool stored; /* in the log (false: waiting in memory for the disk) */
};

struct scd_outbox {
    int dirfd;
    int log_fd;
    char log_name[NAME_STEM_MAX + 8];
    char meta_name[NAME_STEM_MAX + 8];
    uint64_t max_bytes;
    uint64_t mem_max_bytes;
    /* e[first..n): records still in the log, id order, then the last n_unstored ones: records
     * not yet written (the disk refused them), in the order they came */
    struct entry *e;
    size_t first, n, cap, n_unstored;
    uint64_t head;           /* A: all ids <= head acknowledged (or dropped) */
    uint64_t persisted_head; /* the A in the meta file */
    uint64_t persisted_next; /* the "next" in the meta file */
    uint64_t base;           /* id base of scd_outbox_slot_id (in the meta file) */
    bool base_persisted;
    uint64_t next_id;
    uint64_t file_bytes, pending_bytes, pending; /* pending: stored, not acknowledged */
    uint64_t unstored_bytes;
    int store_error, flush_error; /* latest outcome of storing / of the meta and compaction */
    struct scd_outbox_stats st;
};

/* ---- CRC-32 ------------------------------------------------------------------------------ */

static uint32_t crc_table[256];
static pthread_once_t crc_once = PTHREAD_ONCE_INIT;

static void crc_init(void)
{
    for (uint32_t i = 0; i < 256; i++) {
        uint32_t c = i;
        for (int k = 0; k < 8; k++)
            c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
        crc_table[i] = c;
    }
}

uint32_t scd_outbox_crc32(uint32_t crc, const void *buf, size_t len)
{
    const unsigned char *p = buf;

    pthread_once(&crc_once, crc_init);
    crc = ~crc;
    while (len--)
        crc = crc_table[(crc ^ *p++) & 0xffu] ^ (crc >> 8);
    return ~crc;
}

/* ---- record encoding --------------------------------------------------------------------- */

/* Header for a record; the CRC covers header bytes 8..23, then topic, then payload. */
static void encode_header(unsigned char h[SCD_OUTBOX_HEADER], const struct entry *en)
{
    size_t tlen = strlen(en->topic);
    uint32_t crc;

    drv_le_put32(h, SCD_OUTBOX_MAGIC);
    drv_le_put64(h + 8, en->id);
    drv_le_put16(h + 16, (uint16_t)tlen);
    h[18] = en->retain ? 1 : 0;
    h[19] = en->qos;
    drv_le_put32(h + 20, (uint32_t)en->len);
    crc = scd_outbox_crc32(0, h + 8, SCD_OUTBOX_HEADER - 8);
    crc = scd_outbox_crc32(crc, en->topic, tlen);
    crc = scd_outbox_crc32(crc, en->payload, en->len);
    drv_le_put32(h + 4, crc);
}

/* One record with one writev (so a crash leaves at most one torn record at the end). A short
 * write (the disk filled up during it) is continued, so that the error returned is the real one
 * (ENOSPC, EDQUOT), not a made-up EIO; the caller cuts the partial record off. */
static int write_record(int fd, const struct entry *en)
{
    unsigned char h[SCD_OUTBOX_HEADER];
    struct iovec iov[3], *v = iov;
    int nv = 3;

    encode_header(h, en);
    iov[0] = (struct iovec){h, SCD_OUTBOX_HEADER};
    iov[1] = (struct iovec){en->topic, strlen(en->topic)};
    iov[2] = (struct iovec){en->payload, en->len};
    while (nv > 0) {
        ssize_t w = writev(fd, v, nv);
        if (w < 0 && errno == EINTR)
            continue;
        if (w < 0)
            return -errno;
        if (w == 0)
            return -EIO;
        size_t done = (size_t)w;
        while (nv > 0 && done >= v->iov_len) {
            done -= v->iov_len;
            v++;
            nv--;
        }
        if (nv > 0) {
            v->iov_base = (char *)v->iov_base + done;
            v->iov_len -= done;
        }
    }
    return 0;
}

static void entry_clear(struct entry *en)
{
    free(en->topic);
    free(en->payload);
    en->topic = NULL;
    en->payload = NULL;
}

static int entries_push(struct scd_outbox *o, const struct entry *en)
{
    if (o->n == o->cap) {
        if (o->first > 0) { /* reuse the freed front */
            memmove(o->e, o->e + o->first, (o->n - o->first) * sizeof(*o->e));
            o->n -= o->first;
            o->first = 0;
        } else {
            size_t cap = o->cap ? o->cap * 2 : 64;
            struct entry *ne = realloc(o->e, cap * sizeof(*ne));
            if (!ne)
                return -ENOMEM;
            o->e = ne;
            o->cap = cap;
        }
    }
    o->e[o->n++] = *en;
    return 0;
}

/* Frees the acknowledged records at the front and moves the head past them. */
static void advance_head(struct scd_outbox *o)
{
    while (o->first < o->n && o->e[o->first].acked) {
        o->head = o->e[o->first].id;
        entry_clear(&o->e[o->first]);
        o->first++;
    }
    if (o->first == o->n)
        o->first = o->n = 0;
}

/* ---- meta -------------------------------------------------------------------------------- */

static int meta_write(struct scd_outbox *o)
{
    char buf[160];
    int len, r;

    len = snprintf(buf, sizeof(buf),
                   "{\"format\":\"" META_FORMAT
                   "\",\"version\":%d,\"acked\":%llu,\"next\":%llu,\"base\":%llu}\n",
                   SCD_OUTBOX_VERSION, (unsigned long long)o->head, (unsigned long long)o->next_id,
                   (unsigned long long)o->base);
    r = scd_file_write_atomic(o->dirfd, o->meta_name, buf, (size_t)len, 0600);
    if (r == 0) {
        o->persisted_head = o->head;
        o->persisted_next = o->next_id;
        o->base_persisted = true;
    }
    return r;
}

/* 0 and the values (*ret_base 0 when the file has none: written by an older version), -ENOENT,
 * or -EBADMSG after setting a bad file aside. */
static int meta_read(struct scd_outbox *o, uint64_t *ret_acked, uint64_t *ret_next,
                     uint64_t *ret_base)
{
    json_error_t jerr;
    json_t *j = NULL, *v;
    char *text;
    size_t len;
    int r;

    r = scd_file_read_all(o->dirfd, o->meta_name, META_MAX, &text, &len);
    if (r == -ENOENT)
        return r;
    if (r == 0) {
        j = json_loadb(text, len, JSON_REJECT_DUPLICATES, &jerr);
        free(text);
    } else if (r != -EFBIG) {
        return r;
    }
    if (!j || !json_is_object(j))
        goto bad;
    v = json_object_get(j, "format");
    if (!json_is_string(v) || strcmp(json_string_value(v), META_FORMAT) != 0)
        goto bad;
    v = json_object_get(j, "version");
    if (!json_is_integer(v) || json_integer_value(v) != SCD_OUTBOX_VERSION)
        goto bad;
    v = json_object_get(j, "acked");
    if (!json_is_integer(v) || json_integer_value(v) < 0)
        goto bad;
    *ret_acked = (uint64_t)json_integer_value(v);
    v = json_object_get(j, "next");
    if (!json_is_integer(v) || json_integer_value(v) < 0)
        goto bad;
    *ret_next = (uint64_t)json_integer_value(v);
    v = json_object_get(j, "base");
    if (v && (!json_is_integer(v) || json_integer_value(v) < 0))
        goto bad;
    *ret_base = v ? (uint64_t)json_integer_value(v) : 0;
    json_decref(j);
    return 0;
bad:
    json_decref(j);
    r = scd_file_set_aside(o->dirfd, o->meta_name, "corrupt", time(NULL), o->st.last_aside,
                           sizeof(o->st.last_aside));
    if (r < 0)
        return r;
    o->st.meta_corrupt++;
    return -EBADMSG;
}

/* ---- compaction -------------------------------------------------------------------------- */

/* Rewrites the log with the pending records only, less the oldest `drop` of them (the full
 * policy, make_room): those are dropped, and counted, only once the rewrite has succeeded, so a
 * failure (no space or no permission for the temporary file) changes nothing. The meta goes
 * first, so that the head and the id high-water mark survive the removal of the records that
 * proved them. Records waiting in memory stay there. */
static int compact(struct scd_outbox *o, size_t drop)
{
    char tmp[NAME_STEM_MAX + 32];
    uint64_t bytes = 0;
    size_t skip = drop;
    int fd, r;

    r = meta_write(o);
    if (r < 0)
        return r;
    snprintf(tmp, sizeof(tmp), "%s.tmp-%ld", o->log_name, (long)getpid());
    (void)unlinkat(o->dirfd, tmp, 0);
    fd = openat(o->dirfd, tmp, O_WRONLY | O_CREAT | O_EXCL | O_APPEND | O_CLOEXEC, 0600);
    if (fd < 0)
        return -errno;
    for (size_t i = o->first; i < o->n - o->n_unstored && r == 0; i++) {
        if (o->e[i].acked)
            continue;
        if (skip > 0) {
            skip--;
            continue;
        }
        r = write_record(fd, &o->e[i]);
        bytes += o->e[i].rec_bytes;
    }
    if (r == 0 && fsync(fd) < 0)
        r = -errno;
    if (r == 0 && renameat(o->dirfd, tmp, o->dirfd, o->log_name) < 0)
        r = -errno;
    if (r < 0) {
        close(fd);
        (void)unlinkat(o->dirfd, tmp, 0);
        return r;
    }
    close(o->log_fd);
    o->log_fd = fd; /* the new file, opened O_APPEND: further appends go to it */
    r = scd_file_sync_dir(o->dirfd);
    /* Drop the acknowledged and the dropped entries from memory too. */
    size_t k = 0;
    skip = drop;
    for (size_t i = o->first; i < o->n; i++) {
        struct entry *en = &o->e[i];
        if (en->stored && !en->acked && skip > 0) {
            skip--;
            o->pending--;
            o->pending_bytes -= en->rec_bytes;
            o->st.dropped_full++;
            entry_clear(en);
        } else if (en->acked) {
            entry_clear(en);
        } else {
            o->e[k++] = *en;
        }
    }
    o->first = 0;
    o->n = k;
    /* every id below the oldest record left was acknowledged, dropped or never used */
    uint64_t head = k > 0 ? o->e[0].id - 1 : o->next_id - 1;
    if (head > o->head)
        o->head = head;
    o->file_bytes = bytes;
    o->st.compactions++;
    return r;
}

/* ---- open: load and repair --------------------------------------------------------------- */

static int cut_torn_tail(struct scd_outbox *o, uint64_t off, uint64_t size)
{
    uint64_t torn = size - off;
    char *buf = malloc(torn ? torn : 1);
    int r;

    if (!buf)
        return -ENOMEM;
    if (pread(o->log_fd, buf, torn, (off_t)off) != (ssize_t)torn) {
        free(buf);
        return -EIO;
    }
    r = scd_file_save_aside(o->dirfd, o->log_name, "torn", time(NULL), buf, torn, o->st.last_aside,
                            sizeof(o->st.last_aside));
    free(buf);
    if (r < 0)
        return r;
    if (ftruncate(o->log_fd, (off_t)off) < 0 || fsync(o->log_fd) < 0)
        return -errno;
    o->st.torn_bytes = torn;
    return 0;
}

/* Reads the record at off; 0 and *en (owning topic and payload) if it is sound, 1 if not. */
static int read_record(struct scd_outbox *o, uint64_t off, uint64_t size, uint64_t prev_id,
                       struct entry *en)
{
    unsigned char h[SCD_OUTBOX_HEADER];
    uint16_t tlen;
    uint32_t plen, crc;
    uint64_t total;

    if (size - off < SCD_OUTBOX_HEADER ||
        pread(o->log_fd, h, sizeof(h), (off_t)off) != (ssize_t)sizeof(h))
        return 1;
    tlen = drv_le_get16(h + 16);
    plen = drv_le_get32(h + 20);
    if (drv_le_get32(h) != SCD_OUTBOX_MAGIC || tlen == 0 || tlen > SCD_OUTBOX_TOPIC_MAX ||
        plen > SCD_OUTBOX_PAYLOAD_MAX || h[18] > 1 || h[19] > 2)
        return 1;
    total = SCD_OUTBOX_HEADER + (uint64_t)tlen + plen;
    if (size - off < total)
        return 1;
    memset(en, 0, sizeof(*en));
    en->id = drv_le_get64(h + 8);
    en->topic = malloc((size_t)tlen + 1);
    en->payload = malloc(plen ? plen : 1);
    if (!en->topic || !en->payload)
        goto bad;
    if (pread(o->log_fd, en->topic, tlen, (off_t)(off + SCD_OUTBOX_HEADER)) != tlen ||
        pread(o->log_fd, en->payload, plen, (off_t)(off + SCD_OUTBOX_HEADER + tlen)) !=
            (ssize_t)plen)
        goto bad;
    en->topic[tlen] = '\0';
    crc = scd_outbox_crc32(0, h + 8, SCD_OUTBOX_HEADER - 8);
    crc = scd_outbox_crc32(crc, en->topic, tlen);
    crc = scd_outbox_crc32(crc, en->payload, plen);
    if (crc != drv_le_get32(h + 4) || memchr(en->topic, '\0', tlen) || en->id <= prev_id)
        goto bad;
    en->len = plen;
    en->rec_bytes = (uint32_t)total;
    en->retain = h[18] != 0;
    en->qos = h[19];
    en->stored = true;
    return 0;
bad:
    entry_clear(en);
    return 1;
}

static int load_log(struct scd_outbox *o, uint64_t acked, uint64_t *ret_last_id)
{
    struct stat st;
    uint64_t off = 0, size, last = 0;
    int r;

    if (fstat(o->log_fd, &st) < 0)
        return -errno;
    size = (uint64_t)st.st_size;
    while (off < size) {
        struct entry en;
        if (read_record(o, off, size, last, &en) != 0) {
            r = cut_torn_tail(o, off, size);
            if (r < 0)
                return r;
            break;
        }
        off += en.rec_bytes;
        last = en.id;
        if (en.id <= acked) {
            entry_clear(&en); /* acknowledged before the crash: stays until compaction */
            continue;
        }
        r = entries_push(o, &en);
        if (r < 0) {
            entry_clear(&en);
            return r;
        }
        o->pending++;
        o->pending_bytes += en.rec_bytes;
    }
    o->file_bytes = off;
    *ret_last_id = last;
    return 0;
}

void scd_outbox_params_default(struct scd_outbox_params *p)
{
    memset(p, 0, sizeof(*p));
    p->name = "outbox";
    p->max_bytes = 16777216u;    /* 16 MiB */
    p->mem_max_bytes = 1048576u; /* 1 MiB */
}

static uint64_t realtime_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

static int make_room(struct scd_outbox *o, uint64_t need);

int scd_outbox_new(const struct scd_outbox_params *p, struct scd_outbox **ret)
{
    struct scd_outbox *o;
    uint64_t acked = 0, next = 0, last = 0, base = 0;
    bool meta_ok;
    int r;

    if (!p || !ret || !p->dir || !p->name || !*p->name || strlen(p->name) > NAME_STEM_MAX ||
        strchr(p->name, '/') || p->max_bytes < 4096 || p->mem_max_bytes < 4096)
        return -EINVAL;
    o = calloc(1, sizeof(*o));
    if (!o)
        return -ENOMEM;
    o->dirfd = o->log_fd = -1;
    o->max_bytes = p->max_bytes;
    o->mem_max_bytes = p->mem_max_bytes;
    snprintf(o->log_name, sizeof(o->log_name), "%s.log", p->name);
    snprintf(o->meta_name, sizeof(o->meta_name), "%s.meta", p->name);
    o->dirfd = open(p->dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (o->dirfd < 0) {
        r = -errno;
        goto fail;
    }
    r = meta_read(o, &acked, &next, &base);
    if (r < 0 && r != -ENOENT && r != -EBADMSG)
        goto fail;
    meta_ok = r == 0;
    o->log_fd = openat(o->dirfd, o->log_name, O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
    if (o->log_fd < 0) {
        r = -errno;
        goto fail;
    }
    r = load_log(o, acked, &last);
    if (r < 0)
        goto fail;
    o->head = o->persisted_head = acked;
    o->persisted_next = next;
    o->next_id = last + 1;
    if (acked + 1 > o->next_id)
        o->next_id = acked + 1;
    if (next > o->next_id)
        o->next_id = next;
    if (!meta_ok) { /* no proof of the ids used before: start above them by the clock */
        uint64_t seed = p->id_seed ? p->id_seed : realtime_us();
        if (seed > o->next_id)
            o->next_id = seed;
    }
    /* no base yet (a fresh outbox, or one of an older version): from here on, so that every
     * slot id is above the ids used so far; persisted now (a failure is retried by flush) */
    o->base = meta_ok && base > 0 ? base : o->next_id;
    o->base_persisted = meta_ok && base > 0;
    if (!o->base_persisted)
        o->flush_error = meta_write(o);
    o->st.loaded = o->pending;
    if (o->pending_bytes > o->max_bytes) { /* written under a larger cap */
        r = make_room(o, 0);
        if (r < 0)
            goto fail;
    }
    *ret = o;
    return 0;
fail:
    scd_outbox_free(o);
    return r;
}

struct scd_outbox *scd_outbox_free(struct scd_outbox *o)
{
    if (!o)
        return NULL;
    if (o->log_fd >= 0 && o->dirfd >= 0)
        (void)scd_outbox_flush(o);
    for (size_t i = o->first; i < o->n; i++)
        entry_clear(&o->e[i]);
    free(o->e);
    if (o->log_fd >= 0)
        close(o->log_fd);
    if (o->dirfd >= 0)
        close(o->dirfd);
    free(o);
    return NULL;
}

uint64_t scd_outbox_next_id(const struct scd_outbox *o)
{
    return o->next_id;
}

size_t scd_outbox_pending(const struct scd_outbox *o)
{
    return (size_t)o->pending + o->n_unstored;
}

/* Makes the log hold at most max_bytes - need: compaction, then dropping the oldest pending
 * records (compact(): only once the rewrite without them has succeeded). Returns the number
 * dropped, or -errno of the compaction (nothing dropped then). */
static int make_room(struct scd_outbox *o, uint64_t need)
{
    uint64_t keep = o->pending_bytes;
    size_t drop = 0;
    int r;

    if (o->file_bytes + need <= o->max_bytes)
        return 0;
    for (size_t i = o->first; i < o->n - o->n_unstored && keep + need > o->max_bytes; i++) {
        if (o->e[i].acked)
            continue;
        keep -= o->e[i].rec_bytes;
        drop++;
    }
    r = compact(o, drop);
    return r < 0 ? r : (int)drop;
}

/* Writes the records waiting in memory, oldest first, each durably (write + fdatasync), making
 * room as a full outbox does. Stops at the first failure: the log is cut back to its last whole
 * record and the rest stay in memory, in order. 0 when nothing is left waiting, else -errno. */
static int store_unstored(struct scd_outbox *o)
{
    while (o->n_unstored > 0) {
        struct entry *en;
        int r = make_room(o, o->e[o->n - o->n_unstored].rec_bytes);
        if (r >= 0) {
            en = &o->e[o->n - o->n_unstored]; /* compaction moves the entries */
            r = write_record(o->log_fd, en);
            if (r == 0 && fdatasync(o->log_fd) < 0)
                r = -errno;
            if (r < 0 && ftruncate(o->log_fd, (off_t)o->file_bytes) == 0)
                (void)fdatasync(o->log_fd);
        }
        if (r < 0) {
            o->store_error = r;
            o->st.store_failures++;
            return r;
        }
        en = &o->e[o->n - o->n_unstored];
        en->stored = true;
        o->n_unstored--;
        o->unstored_bytes -= en->rec_bytes;
        o->file_bytes += en->rec_bytes;
        o->pending++;
        o->pending_bytes += en->rec_bytes;
        o->st.appended++;
    }
    o->store_error = 0;
    return 0;
}

/* Over the memory bound: the oldest records waiting in memory are dropped (never the newest). */
static void bound_unstored(struct scd_outbox *o)
{
    while (o->n_unstored > 1 && o->unstored_bytes > o->mem_max_bytes) {
        size_t i = o->n - o->n_unstored;
        o->unstored_bytes -= o->e[i].rec_bytes;
        entry_clear(&o->e[i]);
        memmove(o->e + i, o->e + i + 1, (o->n - i - 1) * sizeof(*o->e));
        o->n--;
        o->n_unstored--;
        o->st.dropped_unstored++;
    }
}

int scd_outbox_append(struct scd_outbox *o, uint64_t id, const char *topic, const void *payload,
                      size_t len, bool retain, int qos)
{
    struct entry en = {0};
    size_t tlen;
    uint64_t total, dropped0;
    int r;

    if (!o || !topic || (len > 0 && !payload) || qos < 0 || qos > 2 || id == 0)
        return -EINVAL;
    tlen = strlen(topic);
    if (tlen == 0 || tlen > SCD_OUTBOX_TOPIC_MAX || len > SCD_OUTBOX_PAYLOAD_MAX)
        return -EINVAL;
    if (id < o->next_id)
        return -EALREADY;
    total = SCD_OUTBOX_HEADER + tlen + len;
    if (total > o->max_bytes)
        return -EMSGSIZE;
    en.id = id;
    en.topic = strdup(topic);
    en.payload = malloc(len ? len : 1);
    if (!en.topic || !en.payload) {
        entry_clear(&en);
        return -ENOMEM;
    }
    if (len)
        memcpy(en.payload, payload, len);
    en.len = len;
    en.rec_bytes = (uint32_t)total;
    en.retain = retain;
    en.qos = (uint8_t)qos;
    r = entries_push(o, &en);
    if (r < 0) {
        entry_clear(&en);
        return r;
    }
    /* accepted: in memory, in order behind any record still waiting for the disk */
    o->next_id = id + 1;
    o->n_unstored++;
    o->unstored_bytes += total;
    dropped0 = o->st.dropped_full + o->st.dropped_unstored;
    if (store_unstored(o) < 0)
        bound_unstored(o);
    return (int)(o->st.dropped_full + o->st.dropped_unstored - dropped0);
}

int scd_outbox_retry(struct scd_outbox *o)
{
    int r = store_unstored(o);
    if (r < 0)
        bound_unstored(o);
    return r;
}

uint64_t scd_outbox_slot_id(const struct scd_outbox *o, uint64_t seq, unsigned j)
{
    if (j >= SCD_OUTBOX_SLOT || o->base > SCD_OUTBOX_ID_MAX ||
        seq > (SCD_OUTBOX_ID_MAX - o->base) / SCD_OUTBOX_SLOT - 1)
        return 0;
    return o->base + seq * SCD_OUTBOX_SLOT + j;
}

/* First index in e[first..n) with id > after (binary search). */
static size_t lower_index(const struct scd_outbox *o, uint64_t after)
{
    size_t lo = o->first, hi = o->n;

    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (o->e[mid].id <= after)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

int scd_outbox_next_after(const struct scd_outbox *o, uint64_t after_id, struct scd_outbox_rec *ret)
{
    /* records waiting in memory are not handed out: the outbox is what delivery trusts */
    for (size_t i = lower_index(o, after_id); i < o->n - o->n_unstored; i++) {
        const struct entry *en = &o->e[i];
        if (en->acked)
            continue;
        ret->id = en->id;
        ret->topic = en->topic;
        ret->payload = en->payload;
        ret->len = en->len;
        ret->retain = en->retain;
        ret->qos = en->qos;
        return 0;
    }
    return -ENOENT;
}

int scd_outbox_ack(struct scd_outbox *o, uint64_t id)
{
    size_t i = lower_index(o, id - 1);

    if (id == 0 || i >= o->n - o->n_unstored || o->e[i].id != id || o->e[i].acked)
        return -ENOENT;
    o->e[i].acked = true;
    o->pending--;
    o->pending_bytes -= o->e[i].rec_bytes;
    o->st.acked++;
    advance_head(o);
    return 0;
}

int scd_outbox_flush(struct scd_outbox *o)
{
    int stored = o->n_unstored > 0 ? scd_outbox_retry(o) : 0;
    uint64_t acked_bytes = o->file_bytes - o->pending_bytes;
    int r = 0;

    if ((o->pending == 0 && o->file_bytes > 0) ||
        (acked_bytes >= COMPACT_MIN && 2 * acked_bytes >= o->file_bytes))
        r = o->flush_error = compact(o, 0); /* writes the meta first */
    else if (o->head != o->persisted_head || !o->base_persisted)
        r = o->flush_error = meta_write(o);
    return stored < 0 ? stored : r;
}

void scd_outbox_get_stats(const struct scd_outbox *o, struct scd_outbox_stats *ret)
{
    *ret = o->st;
    ret->pending = o->pending + o->n_unstored;
    ret->pending_bytes = o->pending_bytes;
    ret->unstored = o->n_unstored;
    ret->unstored_bytes = o->unstored_bytes;
    ret->error = o->store_error ? o->store_error : o->flush_error;
    ret->file_bytes = o->file_bytes;
    ret->acked_id = o->head;
    ret->next_id = o->next_id;
}
