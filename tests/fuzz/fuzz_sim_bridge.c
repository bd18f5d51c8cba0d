/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* libFuzzer target: the bridge file parser (sim/sim_bridge), on arbitrary bytes.
 * Properties checked beyond "no crash, no sanitizer report":
 * - the result is 0 or -EINVAL, and a failure's message names the file first;
 * - on failure ret is untouched;
 * - on success write -> parse -> write is the identity (same text). */
#include <stdint.h>
#include <stdio.h>

#include "sim/sim_bridge.h"
#include "tests/fuzz/fuzz_parse.h"

static int parse(const char *text, const char *name, void *ret, char *err, size_t errlen)
{
    return sim_bridge_parse_string(text, name, ret, err, errlen);
}

static int print(FILE *f, const void *b)
{
    return sim_bridge_write(f, b);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static struct sim_bridge b, back;
    char err[512];
    if (fuzz_parse(parse, data, size, "fuzz.ini", &b, sizeof(b), err, sizeof(err)) != 0)
        return 0;
    fuzz_roundtrip(parse, print, &b, &back, "again.ini", NULL);
    return 0;
}
