/* libFuzzer target: the bridge file parser (sim/sim_bridge), on arbitrary bytes.
 * Properties checked beyond "no crash, no sanitizer report":
 * - the result is 0 or -EINVAL, and a failure's message names the file first;
 * - on failure ret is untouched;
 * - on success write -> parse -> write is the identity (same text). */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim_bridge.h"

static char *print(const struct sim_bridge *b)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f || sim_bridge_write(f, b) != 0)
        abort();
    fclose(f);
    return buf;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    static struct sim_bridge b, sentinel, back;
    char err[512];
    memset(&b, 0x5A, sizeof(b));
    memset(&sentinel, 0x5A, sizeof(sentinel));
    err[0] = '\0';
    int r = sim_bridge_parse_string(text, "fuzz.ini", &b, err, sizeof(err));
    free(text);
    if (r != 0 && r != -EINVAL)
        abort();
    if (r != 0) {
        if (memcmp(&b, &sentinel, sizeof(b)) != 0 || strncmp(err, "fuzz.ini:", 9) != 0)
            abort();
        return 0;
    }
    char *t1 = print(&b);
    if (sim_bridge_parse_string(t1, "again.ini", &back, err, sizeof(err)) != 0)
        abort();
    char *t2 = print(&back);
    if (strcmp(t1, t2) != 0)
        abort();
    free(t1);
    free(t2);
    return 0;
}
