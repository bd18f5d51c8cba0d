/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Allocation counter for tests and benchmarks that prove "no allocation after set-up": the
 * executable's malloc family overrides libc's for every library (FFTW, LAPACK included) and
 * forwards to glibc's internal entry points, counting each call in n_alloc. Not under ASan,
 * which owns the allocator itself (COUNT_ALLOC is then 0 and n_alloc stays 0: callers skip).
 * Failure injection for the -ENOMEM paths: the call whose count (n_alloc before it) equals
 * alloc_fail_at fails as an exhausted allocator would (NULL, or ENOMEM), once; ULONG_MAX = never.
 * Include from exactly one file of a test or benchmark program. */
#ifndef TEST_ALLOC_COUNT_H
#define TEST_ALLOC_COUNT_H

#include <errno.h>
#include <limits.h>
#include <stddef.h>

#if defined(__SANITIZE_ADDRESS__)
#define COUNT_ALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define COUNT_ALLOC 0
#endif
#endif
#ifndef COUNT_ALLOC
#define COUNT_ALLOC 1
#endif

static volatile unsigned long n_alloc;
static volatile unsigned long alloc_fail_at __attribute__((unused)) = ULONG_MAX;
#if COUNT_ALLOC
extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void *__libc_memalign(size_t, size_t);
/* Counts the call; 1 if it is the one to fail. */
static int alloc_counted_fails(void)
{
    return n_alloc++ == alloc_fail_at;
}
void *malloc(size_t n)
{
    return alloc_counted_fails() ? NULL : __libc_malloc(n);
}
void *calloc(size_t a, size_t b)
{
    return alloc_counted_fails() ? NULL : __libc_calloc(a, b);
}
void *realloc(void *p, size_t n)
{
    return alloc_counted_fails() ? NULL : __libc_realloc(p, n);
}
int posix_memalign(void **p, size_t al, size_t n)
{
    if (alloc_counted_fails())
        return ENOMEM;
    *p = __libc_memalign(al, n);
    return *p ? 0 : ENOMEM;
}
void *aligned_alloc(size_t al, size_t n)
{
    return alloc_counted_fails() ? NULL : __libc_memalign(al, n);
}
void *memalign(size_t al, size_t n)
{
    return alloc_counted_fails() ? NULL : __libc_memalign(al, n);
}
#endif

#endif
