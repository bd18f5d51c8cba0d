/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The harness shared by the fuzz targets of the config-like text parsers (scourd.conf, bridge
 * files): the fuzzer's bytes as the text of a file, parsed, with the properties every such
 * parser promises on failure checked; and the round trip print -> parse -> print of what was
 * parsed. A broken property is an abort() (the fuzzer's crash). */
#ifndef FUZZ_PARSE_H
#define FUZZ_PARSE_H

#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "tests/unit/test_print_string.h"

/* A parser of a NUL-terminated text: name is the file name for messages; the result into
 * ret, the message into err[0 .. errlen). 0 or -EINVAL. */
typedef int (*fuzz_parse_fn)(const char *text, const char *name, void *ret, char *err,
                             size_t errlen);

/* Parses data[0 .. size) (an embedded NUL ends the text, as for any C string) as the file
 * name, into ret[0 .. ret_size). Returns 0 (parsed), -EINVAL (refused: the message is a
 * terminated string starting with "<name>:", and ret is untouched) or -ENOMEM (no copy of
 * the input could be made: nothing parsed); aborts on any other result. */
static int fuzz_parse(fuzz_parse_fn parse, const uint8_t *data, size_t size, const char *name,
                      void *ret, size_t ret_size, char *err, size_t errlen)
{
    char *text = malloc(size + 1);
    if (!text)
        return -ENOMEM;
    memcpy(text, data, size);
    text[size] = '\0';
    memset(ret, 0x5A, ret_size);
    err[0] = '\0';
    int r = parse(text, name, ret, err, errlen);
    free(text);
    if (r == 0)
        return 0;
    if (r != -EINVAL)
        abort();
    size_t n = strlen(name);
    if (memchr(err, '\0', errlen) == NULL || strncmp(err, name, n) != 0 || err[n] != ':')
        abort();
    for (size_t i = 0; i < ret_size; i++)
        if (((const unsigned char *)ret)[i] != 0x5A)
            abort();
    return -EINVAL;
}

/* print -> parse -> print is the identity: obj's text parses (as the file name) into back,
 * back equals obj by equal (when not NULL; nonzero: equal), and back prints the same text. */
static void fuzz_roundtrip(fuzz_parse_fn parse, test_print_fn print, const void *obj, void *back,
                           const char *name, int (*equal)(const void *a, const void *b))
{
    char err[512];
    char *t1 = test_print_string(print, obj);
    if (parse(t1, name, back, err, sizeof(err)) != 0)
        abort();
    if (equal && !equal(obj, back))
        abort();
    char *t2 = test_print_string(print, back);
    if (strcmp(t1, t2) != 0)
        abort();
    free(t1);
    free(t2);
}

#endif
