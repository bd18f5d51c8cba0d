/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_resolve: getaddrinfo in a detached thread, polled by its owner (see scd_resolve.h). */
#include "daemon/lib/scd_resolve.h"

#include <arpa/inet.h>
#include <errno.h>
#include <netdb.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>

#define HOST_MAX 253 /* the longest DNS name in text */

struct scd_resolve {
    atomic_int refs;  /* owner + thread */
    atomic_int state; /* -EINPROGRESS, then 0 or -ENOENT: written by the thread last */
    int gai;          /* EAI_* of a failed lookup */
    size_t n;         /* addresses found */
    char host[HOST_MAX + 1];
    char addr[SCD_RESOLVE_MAX_ADDRS][SCD_RESOLVE_ADDR_MAX];
};

int scd_resolve_is_numeric(const char *host)
{
    unsigned char buf[sizeof(struct in6_addr)];
    return host && (inet_pton(AF_INET, host, buf) == 1 || inet_pton(AF_INET6, host, buf) == 1);
}

static void unref(struct scd_resolve *r)
{
    if (atomic_fetch_sub(&r->refs, 1) == 1)
        free(r);
}

static void *lookup(void *arg)
{
    struct scd_resolve *r = arg;
    /* as libmosquitto asks (no AI_ADDRCONFIG: it drops "localhost" on a host with loopback only) */
    struct addrinfo hints = {.ai_family = AF_UNSPEC, .ai_socktype = SOCK_STREAM};
    struct addrinfo *res = NULL, *a;
    int rc = getaddrinfo(r->host, NULL, &hints, &res);

    if (rc == 0) {
        for (a = res; a && r->n < SCD_RESOLVE_MAX_ADDRS; a = a->ai_next)
            if (getnameinfo(a->ai_addr, a->ai_addrlen, r->addr[r->n], SCD_RESOLVE_ADDR_MAX, NULL, 0,
                            NI_NUMERICHOST) == 0)
                r->n++;
        freeaddrinfo(res);
        if (r->n == 0)
            rc = EAI_NODATA;
    }
    r->gai = rc;
    atomic_store(&r->state, rc == 0 ? 0 : -ENOENT); /* publishes n, addr and gai */
    unref(r);
    return NULL;
}

int scd_resolve_start(const char *host, struct scd_resolve **ret)
{
    struct scd_resolve *r;
    pthread_attr_t attr;
    pthread_t th;
    sigset_t all, old;
    int e;

    if (!host || !*host || strlen(host) > HOST_MAX || !ret)
        return -EINVAL;
    r = calloc(1, sizeof(*r));
    if (!r)
        return -ENOMEM;
    strcpy(r->host, host);
    atomic_init(&r->refs, 2);
    atomic_init(&r->state, -EINPROGRESS);
    if ((e = pthread_attr_init(&attr)) != 0) {
        free(r);
        return -e;
    }
    (void)pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
    /* glibc's resolver keeps answer buffers of up to 64 KiB on the stack: 1 MiB is ample */
    (void)pthread_attr_setstacksize(&attr, (size_t)1024 * 1024);
    /* The thread takes no signals: the owner's loop handles them (sd-event's signalfd needs
     * them blocked in every thread). */
    sigfillset(&all);
    pthread_sigmask(SIG_SETMASK, &all, &old);
    e = pthread_create(&th, &attr, lookup, r);
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    pthread_attr_destroy(&attr);
    if (e != 0) {
        free(r);
        return -e;
    }
    *ret = r;
    return 0;
}

int scd_resolve_poll(struct scd_resolve *r, size_t *ret_n, int *ret_gai)
{
    int st;

    if (!r)
        return -EINVAL;
    st = atomic_load(&r->state);
    if (st == -EINPROGRESS)
        return st;
    if (ret_n)
        *ret_n = st == 0 ? r->n : 0;
    if (ret_gai)
        *ret_gai = st == 0 ? 0 : r->gai;
    return st;
}

const char *scd_resolve_addr(struct scd_resolve *r, size_t i)
{
    size_t n;
    if (scd_resolve_poll(r, &n, NULL) != 0 || i >= n)
        return NULL;
    return r->addr[i];
}

struct scd_resolve *scd_resolve_abandon(struct scd_resolve *r)
{
    if (r)
        unref(r);
    return NULL;
}
