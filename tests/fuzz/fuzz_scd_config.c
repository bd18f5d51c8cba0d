/* libFuzzer target: the config parser (daemon/lib/scd_config), on arbitrary bytes.
 * Properties checked beyond "no crash, no sanitizer report":
 * - the result is 0 or -EINVAL, and the message is a terminated string naming the file first;
 * - on failure ret_cfg is untouched;
 * - on success the config validates, and print -> parse -> print is the identity (the second
 *   parse succeeds, gives an equal struct and the same text). */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/lib/scd_config.h"

static char *print(const struct scd_config *cfg)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f || scd_config_print(cfg, f) != 0)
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
    text[size] = '\0'; /* an embedded NUL ends the text, as for any C string */

    static struct scd_config cfg, sentinel, back;
    char err[512];
    memset(&cfg, 0x5A, sizeof(cfg));
    memset(&sentinel, 0x5A, sizeof(sentinel));
    err[0] = '\0';
    int r = scd_config_parse_string(text, "fuzz.conf", &cfg, err, sizeof(err));
    free(text);
    if (r == -EINVAL) {
        if (strncmp(err, "fuzz.conf:", 10) != 0 || memchr(err, '\0', sizeof(err)) == NULL)
            abort();
        if (memcmp(&cfg, &sentinel, sizeof(cfg)) != 0)
            abort();
        return 0;
    }
    if (r != 0)
        abort();
    if (scd_config_validate(&cfg, err, sizeof(err)) != 0)
        abort();
    char *t1 = print(&cfg);
    if (scd_config_parse_string(t1, "printed", &back, err, sizeof(err)) != 0)
        abort();
    if (!scd_config_equal(&cfg, &back))
        abort();
    char *t2 = print(&back);
    if (strcmp(t1, t2) != 0)
        abort();
    free(t1);
    free(t2);
    return 0;
}
