/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_file: small, crash-safe file primitives for the state directory (daemon/lib/README.md, "MQTT
 * publisher, outbox and state directory" runtime": written atomically, a corrupt file is set aside,
 * never silently trusted).
 *
 * Every function works relative to an open directory descriptor (dirfd, from
 * open(dir, O_DIRECTORY)), so a file and its temporary sibling always live in the same directory
 * and therefore on the same file system (rename is atomic only there). Names are plain file names
 * (no '/'). Functions return 0 (or a count) or a negative errno; they never log.
 */
#ifndef SCD_FILE_H
#define SCD_FILE_H

#include <stddef.h>
#include <sys/types.h>
#include <time.h>

#define SCD_FILE_NAME_MAX 256 /* bytes, with the NUL: buffer size for names made here */

/* Replaces dirfd/name with exactly data[0..len) (len may be 0) so that after a crash at any
 * point the file is either the old content or the new one, never a mix:
 *   1. write "<name>.tmp-<pid>" (O_EXCL; a stale one from a crash is replaced), 2. fsync it,
 *   3. renameat over name, 4. fsync the directory (makes the rename itself durable).
 * mode: permissions of the new file (e.g. 0600). On failure the temporary file is removed and
 * the old file is untouched. -EINVAL bad name, -errno of the failing call otherwise. */
int scd_file_write_atomic(int dirfd, const char *name, const void *data, size_t len, mode_t mode);

/* Reads the whole of dirfd/name into a malloc'ed buffer with a NUL appended (not counted in
 * *ret_len). Files larger than max_len bytes are refused with -EFBIG (the file is left alone).
 * -ENOENT when missing. *ret_data and *ret_len are untouched on failure; free(*ret_data). */
int scd_file_read_all(int dirfd, const char *name, size_t max_len, char **ret_data,
                      size_t *ret_len);

/* Sets a bad file aside: renames dirfd/name to "<name>.<tag>-<UTC YYYYmmddTHHMMSSZ>" (tag is
 * e.g. "corrupt" or "torn"), adding "-1", "-2", ... if that name exists (never overwrites an
 * earlier one), then fsyncs the directory. now is the wall-clock time used in the name.
 * ret_newname (may be NULL) receives the new name, truncated to ret_size bytes. */
int scd_file_set_aside(int dirfd, const char *name, const char *tag, time_t now, char *ret_newname,
                       size_t ret_size);

/* Writes data[0..len) to a NEW file "<name>.<tag>-<UTC time>[-k]" (O_EXCL, fsync'ed, directory
 * fsync'ed): used to keep bytes cut from a file (a torn tail) for an operator to look at. */
int scd_file_save_aside(int dirfd, const char *name, const char *tag, time_t now, const void *data,
                        size_t len, char *ret_newname, size_t ret_size);

/* fsync of the directory itself (makes renames, creations and unlinks in it durable). */
int scd_file_sync_dir(int dirfd);

/* write() all of buf, retrying on EINTR and short writes. 0 or -errno. */
int scd_file_write_full(int fd, const void *buf, size_t len);

#endif
