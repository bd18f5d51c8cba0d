/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* candump log lines: reader and writer (pure functions over strings; drv_candump_write puts a
 * line on a stdio stream).
 *
 * Format (can-utils `candump -l` / `candump -L`, read by canplayer, log2asc, log2long):
 *   (SSSSSSSSSS.uuuuuu) IFACE ID#DATA        classic data frame, 0..8 bytes
 *   (SSSSSSSSSS.uuuuuu) IFACE ID##FDATA      CAN FD frame, F = flags nibble (BRS 1, ESI 2),
 *                                            DATA 0..64 bytes of a valid FD length
 *   (SSSSSSSSSS.uuuuuu) IFACE ID#R[L]        remote frame, optional length digit 0..8
 * ID is 3 hex digits (standard 11-bit) or 8 hex digits (extended 29-bit; or, with the 0x20000000
 * bit set, an error frame: CAN_ERR_FLAG | error class). DATA is 2 hex digits per byte. Timestamp:
 * seconds (1..18 digits; the writer pads to 10) '.' exactly 6 digits of microseconds.
 * The reader accepts upper and lower case hex, spaces or tabs between fields, trailing
 * whitespace and a trailing "\n" or "\r\n". The writer emits upper case and single spaces.
 *
 * Reader results: 1 = a frame was parsed; 0 = blank line or comment (first non-blank char '#'),
 * nothing parsed; negative errno:
 *   -EMSGSIZE      overlong line (more than DRV_CANDUMP_LINE_MAX bytes before the newline)
 *   -EINVAL        bad timestamp (not "(digits.dddddd)")
 *   -EILSEQ        bad hex: a non-hex character in ID, flags or data, an odd number of data
 *                  digits, an ID of neither 3 nor 8 digits, a 3-digit ID above 0x7FF, garbage
 *                  after the frame, or a NUL byte
 *   -EBADMSG       wrong length: classic data > 8 bytes, remote length > 8, FD data > 64 bytes or
 *                  not one of 0..8, 12, 16, 20, 24, 32, 48, 64
 *   -ENODATA       missing fields: no interface or no frame after the timestamp, no '#'
 *   -ENAMETOOLONG  interface name longer than DRV_CANDUMP_IFACE_MAX - 1 characters
 */
#ifndef DRV_CANDUMP_H
#define DRV_CANDUMP_H

#include <linux/can.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define DRV_CANDUMP_LINE_MAX  256 /* longest accepted line, bytes, excluding the newline */
#define DRV_CANDUMP_IFACE_MAX 16  /* IFNAMSIZ: interface name buffer including its NUL */
#define DRV_CANDUMP_BUF_SIZE  (DRV_CANDUMP_LINE_MAX + 2) /* enough for any line the writer makes */

/* One log line. frame.can_id carries CAN_EFF_FLAG / CAN_RTR_FLAG / CAN_ERR_FLAG exactly as in
 * <linux/can.h>; FD frames have CANFD_FDF in frame.flags (plus the nibble from the line).
 * Remote frames: len = requested length, no data. */
struct drv_candump_rec {
    uint64_t sec;                      /* timestamp seconds */
    uint32_t usec;                     /* 0..999999 */
    char iface[DRV_CANDUMP_IFACE_MAX]; /* NUL-terminated */
    struct canfd_frame frame;
};

/* Parse one line of len bytes (need not be NUL-terminated; a trailing "\n" or "\r\n" is allowed).
 * Returns 1, 0 or -errno as above; *ret is written only when 1 is returned. */
int drv_candump_parse(const char *line, size_t len, struct drv_candump_rec *ret);

/* Format one record as a log line ending in "\n", NUL-terminated, into buf[size].
 * Returns the number of characters (excluding the NUL); -ENOBUFS if size is too small
 * (DRV_CANDUMP_BUF_SIZE always suffices); -EINVAL for a record that cannot be written
 * (usec > 999999, empty/long/space-containing iface, len > 8 classic or RTR, FD len not valid).
 * An FD frame is written with "##" and the flags nibble (frame.flags & 0x0F, without FDF). */
int drv_candump_format(const struct drv_candump_rec *r, char *buf, size_t size);

/* The log writer: one frame as one line on f, at time_s (s since the Unix epoch, 0 <= time_s <
 * 1e12, rounded to the microsecond) on interface iface. 0, -EINVAL (time, iface or frame that
 * cannot be written, as drv_candump_format), -EIO (write error). The one stdio function of this
 * module. */
int drv_candump_write(FILE *f, double time_s, const char *iface, const struct canfd_frame *fr);

/* A short English description of a reader/writer error code ("bad timestamp", ...). */
const char *drv_candump_strerror(int err);

/* The valid CAN FD payload lengths: 0..8, 12, 16, 20, 24, 32, 48, 64. */
int drv_candump_fd_len_valid(unsigned len);

#endif
