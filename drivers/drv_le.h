/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* drv_le: little-endian byte order, the one copy for the CAN protocol (drv_proto) and any other
 * binary format of the project (the daemon's outbox records). Byte i holds bits 8i .. 8i+7.
 * p points to at least 2, 3, 4 or 8 bytes; no alignment needed. */
#ifndef DRV_LE_H
#define DRV_LE_H

#include <stdint.h>

static inline void drv_le_put(uint8_t *p, uint64_t v, unsigned nbytes)
{
    for (unsigned i = 0; i < nbytes; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}

static inline uint64_t drv_le_get(const uint8_t *p, unsigned nbytes)
{
    uint64_t v = 0;
    for (unsigned i = nbytes; i-- > 0;)
        v = v << 8 | p[i];
    return v;
}

static inline void drv_le_put16(uint8_t *p, uint16_t v)
{
    drv_le_put(p, v, 2);
}

static inline void drv_le_put24(uint8_t *p, uint32_t v) /* bits 0-23 of v */
{
    drv_le_put(p, v, 3);
}

static inline void drv_le_put32(uint8_t *p, uint32_t v)
{
    drv_le_put(p, v, 4);
}

static inline void drv_le_put64(uint8_t *p, uint64_t v)
{
    drv_le_put(p, v, 8);
}

static inline uint16_t drv_le_get16(const uint8_t *p)
{
    return (uint16_t)drv_le_get(p, 2);
}

static inline uint32_t drv_le_get24(const uint8_t *p)
{
    return (uint32_t)drv_le_get(p, 3);
}

static inline uint32_t drv_le_get32(const uint8_t *p)
{
    return (uint32_t)drv_le_get(p, 4);
}

static inline uint64_t drv_le_get64(const uint8_t *p)
{
    return drv_le_get(p, 8);
}

#endif
