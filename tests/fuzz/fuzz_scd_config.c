/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* libFuzzer target: the config parser (daemon/lib/scd_config), on arbitrary bytes.
 * Properties checked beyond "no crash, no sanitizer report":
 * - the result is 0 or -EINVAL, and the message is a terminated string naming the file first;
 * - on failure ret_cfg is untouched;
 * - on success the config validates, and print -> parse -> print is the identity (the second
 *   parse succeeds, gives an equal struct and the same text). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "daemon/lib/scd_config.h"
#include "tests/fuzz/fuzz_parse.h"

static int parse(const char *text, const char *name, void *ret, char *err, size_t errlen)
{
    return scd_config_parse_string(text, name, ret, err, errlen);
}

static int print(FILE *f, const void *cfg)
{
    return scd_config_print(cfg, f);
}

static int equal(const void *a, const void *b)
{
    return scd_config_equal(a, b);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static struct scd_config cfg, back;
    char err[512];
    if (fuzz_parse(parse, data, size, "fuzz.conf", &cfg, sizeof(cfg), err, sizeof(err)) != 0)
        return 0;
    if (scd_config_validate(&cfg, err, sizeof(err)) != 0)
        abort();
    fuzz_roundtrip(parse, print, &cfg, &back, "printed", equal);
    return 0;
}
