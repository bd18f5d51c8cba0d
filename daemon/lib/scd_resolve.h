/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_resolve: a host-name lookup that never blocks the caller. getaddrinfo(3) runs in a
 * detached thread of its own; the owner polls for the answer from its event loop (the MQTT tick)
 * and may walk away from a lookup that hangs (a DNS server that does not answer costs
 * timeout x attempts of resolv.conf, 10 s by default, per lookup), without waiting for it.
 *
 * Why: libmosquitto resolves the broker's name inside mosquitto_connect_async(), synchronously.
 * scd_mqtt looks the name up here first and connects only once it resolves, to the numeric
 * address when the connection is plain (no second lookup at all).
 *
 * Memory: one heap job per lookup, shared by the owner and the thread; whichever lets go last
 * frees it (the thread, after scd_resolve_abandon of a lookup still running).
 * Thread safety: one owner thread per object. */
#ifndef SCD_RESOLVE_H
#define SCD_RESOLVE_H

#include <stddef.h>

#define SCD_RESOLVE_MAX_ADDRS 8  /* addresses kept from one answer, in getaddrinfo's order */
#define SCD_RESOLVE_ADDR_MAX  46 /* INET6_ADDRSTRLEN: one numeric address and its NUL */

struct scd_resolve;

/* Is host a numeric IPv4 or IPv6 address (nothing to look up)? */
int scd_resolve_is_numeric(const char *host);

/* Starts looking up host (TCP, any family, as libmosquitto does). 0; -EINVAL empty or too long a
 * name (> 253); -ENOMEM; -errno of pthread_create. */
int scd_resolve_start(const char *host, struct scd_resolve **ret);

/* The answer, without waiting. -EINPROGRESS while the lookup runs; 0 done, with *ret_n >= 1
 * numeric addresses readable through scd_resolve_addr; -ENOENT the lookup failed, its
 * getaddrinfo code (EAI_*) in *ret_gai (for gai_strerror). ret_n and ret_gai may be NULL. */
int scd_resolve_poll(struct scd_resolve *r, size_t *ret_n, int *ret_gai);

/* Address i (0 <= i < n of a successful poll) as a numeric string; NULL otherwise. */
const char *scd_resolve_addr(struct scd_resolve *r, size_t i);

/* Lets go of the lookup, done or not: returns at once; a running thread frees the job when its
 * getaddrinfo returns. Accepts NULL; returns NULL. */
struct scd_resolve *scd_resolve_abandon(struct scd_resolve *r);

#endif
