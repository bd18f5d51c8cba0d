/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* drv_ini: the line reader and the error layout of the INI-like file readers (see drv_ini.h). */
#include "drivers/drv_ini.h"

#include <stdio.h>
#include <string.h>

const char *drv_ini_next_line(const char **pos, unsigned *lineno, size_t *ret_len)
{
    const char *s = *pos;
    if (!*s)
        return NULL;
    const char *eol = strchr(s, '\n');
    size_t len = eol ? (size_t)(eol - s) : strlen(s);
    *pos = eol ? eol + 1 : s + len;
    (*lineno)++;
    if (len > 0 && s[len - 1] == '\r')
        len--;
    *ret_len = len;
    return s;
}

void drv_ini_format_error(char *err, size_t errlen, const char *file, unsigned line,
                          const char *section, const char *key, const char *what)
{
    if (!err || errlen == 0)
        return;
    char where[32] = "";
    if (file && line)
        snprintf(where, sizeof(where), ":%u: ", line);
    else if (file)
        snprintf(where, sizeof(where), ": ");
    const char *f = file ? file : "";
    if (section && key)
        snprintf(err, errlen, "%s%s[%s] %s: %s", f, where, section, key, what);
    else if (section)
        snprintf(err, errlen, "%s%s[%s]: %s", f, where, section, what);
    else if (key)
        snprintf(err, errlen, "%s%s%s: %s", f, where, key, what);
    else
        snprintf(err, errlen, "%s%s%s", f, where, what);
}
