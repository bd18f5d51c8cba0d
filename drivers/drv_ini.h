/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* drv_ini: what the project's INI-like file readers share (the daemon's scourd.conf in
 * daemon/lib/scd_config, the simulator's bridge files in sim/sim_bridge), both of which feed
 * inih's ini_parse_stream from a string: taking the next line of the text, and the one layout
 * of their error messages. Pure functions over caller-owned memory: no I/O, no allocation. */
#ifndef DRV_INI_H
#define DRV_INI_H

#include <stddef.h>

/* The next line of the NUL-terminated text at *pos: returns its start and puts its length in
 * *ret_len, without the '\n' and without a '\r' before it (CRLF files); moves *pos past the
 * line and counts it in *lineno. At the end of the text (**pos is '\0'): NULL, nothing
 * changed. The line is not NUL-terminated. */
const char *drv_ini_next_line(const char **pos, unsigned *lineno, size_t *ret_len);

/* The error message "<file>:<line>: [<section>] <key>: <what>" into err[0 .. errlen) (cut to
 * fit, always terminated when errlen > 0). Parts that are not given are left out with their
 * punctuation: no file, no "<file>:<line>: " (the line is only shown with a file); line 0,
 * "<file>: "; no key, "[<section>]: "; no section, "<key>: "; neither, "<what>" alone. */
void drv_ini_format_error(char *err, size_t errlen, const char *file, unsigned line,
                          const char *section, const char *key, const char *what);

#endif
