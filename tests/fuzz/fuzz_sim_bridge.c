/* libFuzzer target: the bridge file parser (sim/sim_bridge), on arbitrary bytes.
 * Properties checked beyond "no crash, no sanitizer report":
 * - the result is 0 or -EINVAL, and a failure's message names the file first;
 * - on failure ret is untouched;
 * - on success write -> parse -> write is the identity (same text). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
    char *t1 = test_print_string(print, &b);
    if (sim_bridge_parse_string(t1, "again.ini", &back, err, sizeof(err)) != 0)
        abort();
    char *t2 = test_print_string(print, &back);
    if (strcmp(t1, t2) != 0)
        abort();
    free(t1);
    free(t2);
    return 0;
}
