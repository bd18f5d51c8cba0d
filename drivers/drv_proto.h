/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* CAN wire protocol v1: encode/decode of sample and status frames (pure functions, no I/O).
 *
 * The byte-level tables are in drivers/README.md; this header is the API contract shared by the
 * simulator (encoder, quantiser) and the daemon (decoder).
 *
 * Frames are struct canfd_frame from <linux/can.h> for both classic CAN and CAN FD: a classic
 * frame has len <= 8 and no CANFD_FDF in flags; an FD frame has CANFD_FDF set (the encoder sets
 * it; a reader of a CAN_RAW socket sets it when read() returned CANFD_MTU bytes, since kernels
 * before 6.0 do not). The decoder chooses the payload layout by the payload length alone (8 bytes:
 * classic layout, 12..64: FD layout), so a classic-layout frame sent as FD decodes the same. A
 * struct can_frame converts by copying can_id, len and data[0..7] (flags = 0).
 *
 * Errors: -ENOMSG the frame is not a protocol v1 frame of a configured node (unknown ID, extended,
 * remote or error frame); -EBADMSG known ID but a payload length this protocol never sends;
 * -EINVAL bad parameters from the caller; -ERANGE a raw sample outside +-(2^23-1);
 * -EDOM a non-finite (NaN) value to quantise.
 */
#ifndef DRV_PROTO_H
#define DRV_PROTO_H

#include <linux/can.h>
#include <stdbool.h>
#include <stdint.h>

#define DRV_PROTO_SAMPLE_BASE_DEFAULT 0x180u /* 11-bit ID of node N's sample frames: base + N */
#define DRV_PROTO_STATUS_BASE_DEFAULT 0x280u /* 11-bit ID of node N's status frames: base + N */
#define DRV_PROTO_MAX_NODES           16     /* nodes one drv_proto_ids can describe */

#define DRV_PROTO_RAW_MAX       8388607 /* 2^23 - 1: largest valid raw sample (and -it the least) */
#define DRV_PROTO_INVALID_WIRE  0x800000u /* 24-bit wire value marking an invalid sample */
#define DRV_PROTO_CLASSIC_LEN   8         /* payload bytes of a classic sample frame */
#define DRV_PROTO_CLASSIC_N     2         /* samples in a classic sample frame */
#define DRV_PROTO_FD_MAX_N      20        /* samples in a 64-byte FD sample frame */
#define DRV_PROTO_STATUS_LEN    8         /* payload bytes of a status frame */
#define DRV_PROTO_SCALE_DEFAULT 1e-5      /* m/s^2 per LSB (config default, [sensors] s1_scale) */
#define DRV_PROTO_TEMP_UNKNOWN  INT16_MIN /* status temp_centi: node has no temperature */

/* Status flags (u8 at byte 6 of a status frame). Other bits: 0 when sent, ignored on receipt. */
#define DRV_PROTO_ST_FAULT  0x01u /* node reports a sensor or hardware fault */
#define DRV_PROTO_ST_CLIP   0x02u /* at least one sample clipped since the last status frame */
#define DRV_PROTO_ST_UNSYNC 0x04u /* node clock not synchronised to the bus sample clock */
#define DRV_PROTO_ST_KNOWN  0x07u /* all flags defined by v1 */

/* Rate codes (u8 at byte 7 of a status frame), code -> Hz: 0 unknown/not reported, 1 10 Hz,
 * 2 20 Hz, 3 25 Hz, 4 50 Hz, 5 100 Hz, 6 200 Hz, 7 250 Hz, 8 500 Hz, 9 1000 Hz; 10..255 reserved.
 */
#define DRV_PROTO_RATE_CODES 10

/* Which CAN IDs are ours. IDs are 11-bit: base + node <= 0x7FF for every node, and no ID may be
 * both a sample and a status ID. The position of a node in nodes[] is its "channel". */
struct drv_proto_ids {
    uint16_t sample_base;               /* default 0x180 */
    uint16_t status_base;               /* default 0x280 */
    unsigned n_nodes;                   /* 1..DRV_PROTO_MAX_NODES */
    uint8_t nodes[DRV_PROTO_MAX_NODES]; /* node numbers, distinct (default 1, 2, 3 = S1, S2, S3) */
};

/* Samples of one sample frame, for encoding and as decoded. */
struct drv_proto_samples {
    uint8_t node;    /* node number */
    uint8_t channel; /* decode: index of node in ids->nodes[]; ignored by the encoder */
    bool fd;         /* layout: false = classic (u16 seq, 2 samples), true = FD (u32 index) */
    uint32_t index;  /* global sample index of raw[0]: mod 2^16 (classic) or mod 2^32 (FD).
                      * The encoder truncates; the decoder returns the wire value. */
    unsigned n;      /* samples: 2 (classic) or one of 2,4,5,6,9,14,20 (FD, see drv_proto_fd_len) */
    uint32_t invalid; /* bit i set: sample i is invalid (wire 0x800000); raw[i] is 0 and
                       * must not be used as a number */
    int32_t raw[DRV_PROTO_FD_MAX_N]; /* LSB, in -(2^23-1)..(2^23-1); [n] used */
};

/* Contents of one status frame. */
struct drv_proto_status {
    uint8_t node;       /* node number */
    uint8_t channel;    /* decode: index of node in ids->nodes[]; ignored by the encoder */
    uint32_t counter;   /* full sample counter mod 2^32: index of the next sample the node takes */
    int16_t temp_centi; /* node temperature, 0.01 degC; DRV_PROTO_TEMP_UNKNOWN if none */
    uint8_t flags;      /* DRV_PROTO_ST_* */
    uint8_t rate_code;  /* see the rate table above */
};

enum drv_proto_kind {
    DRV_PROTO_KIND_SAMPLES = 1,
    DRV_PROTO_KIND_STATUS = 2,
};

struct drv_proto_msg {
    enum drv_proto_kind kind;
    union {
        struct drv_proto_samples samples; /* kind == DRV_PROTO_KIND_SAMPLES */
        struct drv_proto_status status;   /* kind == DRV_PROTO_KIND_STATUS */
    } u;
};

/* Defaults: bases 0x180/0x280, nodes 1, 2, 3. */
void drv_proto_ids_default(struct drv_proto_ids *ret);

/* 0 if ids is usable, -EINVAL otherwise (see struct drv_proto_ids). */
int drv_proto_ids_check(const struct drv_proto_ids *ids);

/* Payload length of an FD sample frame holding n samples (12, 16, 20, 24, 32, 48 or 64 for
 * n = 2, 4, 5, 6, 9, 14, 20), or -EINVAL for any other n: the decoder takes n from the length as
 * floor((len - 4) / 3), so only n that fill their length are allowed. */
int drv_proto_fd_len(unsigned n);

/* Largest allowed FD sample count not above n (n >= 2), e.g. 7 -> 6, 25 -> 20; 0 if n < 2. */
unsigned drv_proto_fd_fit(unsigned n);

/* Encode a sample frame into *ret (whole struct written: data beyond len zeroed).
 * Classic: id = sample_base + node, len 8, flags 0; FD: len = drv_proto_fd_len(n),
 * flags = CANFD_FDF. -EINVAL: node not in ids, bad n; -ERANGE: a valid raw[i] out of range. */
int drv_proto_encode_samples(const struct drv_proto_ids *ids, const struct drv_proto_samples *s,
                             struct canfd_frame *ret);

/* Encode a status frame (classic, len 8). -EINVAL: node not in ids. */
int drv_proto_encode_status(const struct drv_proto_ids *ids, const struct drv_proto_status *st,
                            struct canfd_frame *ret);

/* Decode any frame. 0 on success (ret->kind says which); -ENOMSG not ours; -EBADMSG bad length
 * for a known ID (samples: len 8 or a valid FD length 12..64; status: len 8). FD padding bytes are
 * ignored; reserved status flag bits are passed through. *ret is untouched on error. */
int drv_proto_decode(const struct drv_proto_ids *ids, const struct canfd_frame *f,
                     struct drv_proto_msg *ret);

/* Quantise an acceleration (m/s^2) with scale (m/s^2 per LSB, > 0, finite): round to nearest
 * (ties away from zero), saturate at +-(2^23-1). Returns 0, or 1 if the value was clipped
 * (saturated; +-inf clips too); -EINVAL bad scale; -EDOM value is NaN (*ret_raw untouched). */
int drv_proto_quantize(double value, double scale, int32_t *ret_raw);

/* Convert decoded samples to m/s^2: ret[i] = raw[i] * scale, NAN for invalid samples.
 * ret has s->n elements. Returns the number of valid samples. */
unsigned drv_proto_to_ms2(const struct drv_proto_samples *s, double scale, double *ret);

/* Rate code -> Hz (0.0 for code 0 and reserved codes); Hz -> code (-EINVAL if not in table). */
double drv_proto_rate_hz(uint8_t code);
int drv_proto_rate_code(double hz);

/* true if f is an FD frame (flags & CANFD_FDF). */
static inline bool drv_frame_is_fd(const struct canfd_frame *f)
{
    return (f->flags & CANFD_FDF) != 0;
}

#endif
