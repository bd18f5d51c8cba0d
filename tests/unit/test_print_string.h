/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The text a printer writes for one object, as a malloc'd NUL-terminated string (free() it):
 * for the print -> parse -> print round trips of the text formats (scourd.conf, bridge files),
 * in unit tests and fuzz targets alike. A stream that cannot be opened or closed, or a printer
 * that does not return 0, is a failure: a cmocka assertion where cmocka is included first, an
 * abort() elsewhere (a fuzz target's crash). */
#ifndef TEST_PRINT_STRING_H
#define TEST_PRINT_STRING_H

#include <stdio.h>
#include <stdlib.h>

#ifdef cmocka_unit_test
#define TEST_PRINT_CHECK(x) assert_true(x)
#else
#define TEST_PRINT_CHECK(x)                                                                        \
    do {                                                                                           \
        if (!(x))                                                                                  \
            abort();                                                                               \
    } while (0)
#endif

/* print(f, obj) writes obj's text on f; 0 on success. */
typedef int (*test_print_fn)(FILE *f, const void *obj);

static char *test_print_string(test_print_fn print, const void *obj)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    TEST_PRINT_CHECK(f != NULL);
    TEST_PRINT_CHECK(print(f, obj) == 0);
    TEST_PRINT_CHECK(fclose(f) == 0);
    return buf;
}

#endif
