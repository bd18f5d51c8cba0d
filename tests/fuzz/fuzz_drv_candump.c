/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* libFuzzer target: the candump log line reader (drivers/drv_candump).
 * Input: one line of bytes. Properties checked beyond "no crash, no sanitizer report":
 * the result is 1, 0 or one of the documented error codes; a parsed record that the writer
 * accepts formats to a line that parses back to the same record (reader/writer round trip). */
#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "drivers/drv_candump.h"

static void same(const struct drv_candump_rec *a, const struct drv_candump_rec *b)
{
    if (a->sec != b->sec || a->usec != b->usec || strcmp(a->iface, b->iface) != 0 ||
        a->frame.can_id != b->frame.can_id || a->frame.len != b->frame.len ||
        a->frame.flags != b->frame.flags)
        abort();
    if (!(a->frame.can_id & CAN_RTR_FLAG) && memcmp(a->frame.data, b->frame.data, a->frame.len))
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct drv_candump_rec r, back;
    int k = drv_candump_parse((const char *)data, size, &r);
    switch (k) {
    case 1:
    case 0:
    case -EMSGSIZE:
    case -EINVAL:
    case -EILSEQ:
    case -EBADMSG:
    case -ENODATA:
    case -ENAMETOOLONG:
        break;
    default:
        abort();
    }
    if (k != 1)
        return 0;
    if (r.usec > 999999 || r.frame.len > CANFD_MAX_DLEN || r.iface[0] == '\0')
        abort();
    char buf[DRV_CANDUMP_BUF_SIZE];
    int n = drv_candump_format(&r, buf, sizeof(buf));
    if (n == -EINVAL)
        return 0; /* e.g. an interface name with bytes the writer refuses */
    if (n <= 0 || (size_t)n != strlen(buf) || buf[n - 1] != '\n')
        abort();
    if (drv_candump_parse(buf, (size_t)n, &back) != 1)
        abort();
    same(&r, &back);
    return 0;
}
