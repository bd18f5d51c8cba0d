/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* dsp_segment: bad input (flat / zero channel, NaN and Inf, short record, band beyond Nyquist,
 * bad channel indices, NULL) gives a clear error or a counted invalid segment, never a number
 * from bad data; execute never allocates (malloc family interposed and counted); and the
 * constructors of dsp/ fail cleanly (-EINVAL, -ENOMEM by injected allocation failures). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <complex.h>
#include <errno.h>
#include <malloc.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/dsp_decim.h"
#include "dsp/dsp_efdd.h"
#include "dsp/dsp_segment.h"
#include "dsp/dsp_welch.h"
#include "tests/unit/test_dsp_sim.h"

#include "tests/unit/test_alloc_count.h"

#define FS 100.0
#define NS ((size_t)10000)

static double *make_record(uint64_t seed)
{
    /* 3-DOF chain, modes inside and outside the default 0.8-3 Hz band */
    double M[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, K[9] = {0}, C[9], f[3], phi[9];
    const double k = 200.0;
    K[0] = 2 * k, K[1] = -k, K[3] = -k, K[4] = 2 * k, K[5] = -k, K[7] = -k, K[8] = k;
    tsim_modes(3, M, K, f, phi);
    tsim_rayleigh(3, M, K, 0.02, f[0], f[2], C);
    double *x = malloc(sizeof(double) * NS * 3);
    tsim_run(3, M, C, K, FS, NS, 2000, seed, x);
    return x;
}

static struct dsp_segment *mk(void)
{
    struct dsp_segment_params p;
    dsp_segment_params_default(&p);
    struct dsp_segment *s = NULL;
    assert_int_equal(dsp_segment_new(&p, &s), 0);
    assert_non_null(s);
    return s;
}

static void test_good_record(void **state)
{
    (void)state;
    struct dsp_segment *s = mk();
    double *x = make_record(1);
    struct dsp_segment_result r;
    assert_int_equal(dsp_segment_execute(s, x, NULL, &r), 0);
    assert_true(r.valid);
    assert_int_equal(r.reason, DSP_SEG_OK);
    assert_true(r.valid_fraction == 1.0 && r.block_fraction == 1.0);
    assert_true(isfinite(r.f_hz) && isfinite(r.msr) && isfinite(r.msr_s3));
    free(x);
    dsp_segment_free(s);
}

/* A flat (constant) or all-zero channel: invalid segment, reason flat_channel, no numbers. */
static void test_flat_channel(void **state)
{
    (void)state;
    struct dsp_segment *s = mk();
    double *x = make_record(2);
    struct dsp_segment_result r;
    for (int val = 0; val < 2; val++) {
        for (size_t i = 0; i < NS; i++)
            x[i * 3 + 2] = val ? 0.25 : 0.0;
        assert_int_equal(dsp_segment_execute(s, x, NULL, &r), 0);
        assert_false(r.valid);
        assert_int_equal(r.reason, DSP_SEG_FLAT_CHANNEL);
        assert_true(isnan(r.f_hz) && isnan(r.msr));
    }
    free(x);
    dsp_segment_free(s);
}

/* A few NaN/Inf samples: the blocks holding them are dropped and counted (still valid);
 * NaN everywhere in one channel, or a mask dropping most rows: too_few_valid. */
static void test_nan_inf(void **state)
{
    (void)state;
    struct dsp_segment *s = mk();
    double *x = make_record(3);
    struct dsp_segment_result r;
    x[5000 * 3 + 1] = NAN;     /* in 2 of 8 blocks (starts 3072 .. 4096 step 1024: 2) */
    x[100 * 3 + 0] = INFINITY; /* block 0 only */
    assert_int_equal(dsp_segment_execute(s, x, NULL, &r), 0);
    assert_true(r.valid);
    assert_true(fabs(r.block_fraction - 5.0 / 8.0) < 1e-12); /* (10000-2048)/1024+1 = 8 */
    assert_true(fabs(r.valid_fraction - (1.0 - 2.0 / 30000.0)) < 1e-12);
    uint8_t *mask = malloc(NS);
    memset(mask, 1, NS);
    memset(mask + 1000, 0, 6000); /* leaves too few whole blocks */
    assert_int_equal(dsp_segment_execute(s, x, mask, &r), 0);
    assert_false(r.valid);
    assert_int_equal(r.reason, DSP_SEG_TOO_FEW_VALID);
    for (size_t i = 0; i < NS; i++)
        x[i * 3 + 1] = NAN;
    assert_int_equal(dsp_segment_execute(s, x, NULL, &r), 0);
    assert_false(r.valid);
    assert_true(r.reason == DSP_SEG_FLAT_CHANNEL || r.reason == DSP_SEG_TOO_FEW_VALID);
    assert_true(isnan(r.msr));
    free(mask);
    free(x);
    dsp_segment_free(s);
}

/* Samples near DBL_MAX are finite but their spectrum is not: an invalid segment (overflow), and
 * LAPACK never sees a non-finite matrix. */
static void test_overflow(void **state)
{
    (void)state;
    struct dsp_segment *s = mk();
    double *x = make_record(5);
    for (size_t i = 0; i < NS * 3; i++)
        x[i] *= 1e300;
    struct dsp_segment_result r;
    assert_int_equal(dsp_segment_execute(s, x, NULL, &r), 0);
    assert_false(r.valid);
    assert_int_equal(r.reason, DSP_SEG_OVERFLOW);
    assert_true(isnan(r.msr));
    free(x);
    dsp_segment_free(s);
}

/* What a constructor must leave in *ret when it fails: the caller's value. */
static char sentinel_obj;
#define SENTINEL(type) ((struct type *)(void *)&sentinel_obj)

/* Refused with -EINVAL, *ret untouched. */
static void expect_einval(const struct dsp_segment_params *p)
{
    struct dsp_segment *s = SENTINEL(dsp_segment);
    assert_int_equal(dsp_segment_new(p, &s), -EINVAL);
    assert_ptr_equal(s, SENTINEL(dsp_segment));
}

/* Parameters that cannot work are refused at creation with -EINVAL. */
static void test_bad_params(void **state)
{
    (void)state;
    struct dsp_segment_params p;
    dsp_segment_params_default(&p);
    p.n = 2047; /* record shorter than one Welch block */
    expect_einval(&p);
    dsp_segment_params_default(&p);
    p.band_hi = 50.1; /* beyond Nyquist */
    expect_einval(&p);
    p.band_hi = 3.0, p.decim = 5; /* 3 Hz is fine at 10 Hz Nyquist, but n/5 < 2048 */
    expect_einval(&p);
    dsp_segment_params_default(&p);
    p.decim = 2, p.band_hi = 26.0; /* beyond the decimated Nyquist of 25 Hz */
    expect_einval(&p);
    dsp_segment_params_default(&p);
    p.band_lo = 0.0;
    expect_einval(&p);
    dsp_segment_params_default(&p);
    p.band_lo = 3.0, p.band_hi = 2.0;
    expect_einval(&p);
    dsp_segment_params_default(&p);
    p.ch_s2 = 3; /* no such channel */
    expect_einval(&p);
    dsp_segment_params_default(&p);
    p.ch_s2 = p.ch_s1;
    expect_einval(&p);
    dsp_segment_params_default(&p);
    p.estimator = DSP_MSR_CROSSREF, p.ch_s3 = -1; /* no reference channel */
    expect_einval(&p);
    dsp_segment_params_default(&p);
    p.fs = INFINITY;
    expect_einval(&p);
    dsp_segment_params_default(&p);
    double ref[3] = {1, NAN, 0};
    p.ref_shape = ref;
    expect_einval(&p);
    expect_einval(NULL);
    dsp_segment_params_default(&p);
    assert_int_equal(dsp_segment_new(&p, NULL), -EINVAL);
    struct dsp_segment *s = mk();
    struct dsp_segment_result r;
    assert_int_equal(dsp_segment_execute(s, NULL, NULL, &r), -EINVAL);
    dsp_segment_free(s);
    assert_null(dsp_segment_free(NULL));
    enum dsp_msr_estimator e;
    assert_int_equal(dsp_msr_estimator_parse("crossref", &e), 0);
    assert_int_equal(e, DSP_MSR_CROSSREF);
    assert_int_equal(dsp_msr_estimator_parse("SVD!", &e), -EINVAL);
}

/* Extra line ranges (dsp_segment_set_lines) come from the execute's Welch pass: the band
 * results are the same to the bit as without them, and the extra lines the same as those
 * dsp_segment_spectra computes in a second pass after a plain execute (overlapping ranges,
 * and one overlapping the band, merged); asking for them then computes nothing (the lines are
 * flagged there). n = 0 removes them; bad ranges are -EINVAL. */
static void test_set_lines(void **state)
{
    (void)state;
    struct dsp_segment *a = mk(), *b = mk();
    size_t nf = dsp_segment_nf(a), m = 9;
    const size_t lo[3] = {540, 376, 50}, hi[3] = {738, 542, 120}; /* band ~65-248 */
    assert_int_equal(dsp_segment_set_lines(b, 3, lo, hi), 0);
    double *x = make_record(6);
    for (int rep = 0; rep < 2; rep++) {
        struct dsp_segment_result ra, rb;
        assert_int_equal(dsp_segment_execute(a, x, NULL, &ra), 0);
        assert_int_equal(dsp_segment_execute(b, x, NULL, &rb), 0);
        assert_true(ra.valid && rb.valid);
        assert_memory_equal(&ra, &rb, sizeof(ra));
        const double complex *ga = dsp_segment_G(a), *gb = dsp_segment_G(b);
        assert_int_equal(dsp_segment_spectra(a, 376, 738), 0); /* the second pass */
        assert_memory_equal(ga + 376 * m, gb + 376 * m, (738 - 376) * m * sizeof(*ga));
        assert_int_equal(dsp_segment_spectra(a, 50, 120), 0);
        assert_memory_equal(ga + 50 * m, gb + 50 * m, (120 - 50) * m * sizeof(*ga));
        /* already there: nothing computed (a sentinel written into a flagged line stays) */
        double complex keep = gb[400 * m];
        ((double complex *)gb)[400 * m] = 7.0;
        assert_int_equal(dsp_segment_spectra(b, 380, 700), 0);
        assert_true(gb[400 * m] == 7.0);
        ((double complex *)gb)[400 * m] = keep;
        /* a line beyond them is computed, the same number */
        assert_int_equal(dsp_segment_spectra(a, 800, 801), 0);
        assert_int_equal(dsp_segment_spectra(b, 800, 801), 0);
        assert_memory_equal(ga + 800 * m, gb + 800 * m, m * sizeof(*ga));
        x[0] += 1e-3; /* the second round on other data: no stale lines */
    }
    const size_t blo[5] = {1, 2, 3, 4, 5}, bhi[5] = {2, 3, 4, 5, 6};
    assert_int_equal(dsp_segment_set_lines(b, 5, blo, bhi), -EINVAL); /* > MAX_LINES */
    assert_int_equal(dsp_segment_set_lines(b, 1, bhi, blo), -EINVAL); /* lo >= hi */
    const size_t big = nf + 1;
    assert_int_equal(dsp_segment_set_lines(b, 1, blo, &big), -EINVAL);
    assert_int_equal(dsp_segment_set_lines(b, 1, NULL, bhi), -EINVAL);
    assert_int_equal(dsp_segment_set_lines(NULL, 0, NULL, NULL), -EINVAL);
    assert_int_equal(dsp_segment_set_lines(b, 0, NULL, NULL), 0); /* back to the band only */
    struct dsp_segment_result rb;
    assert_int_equal(dsp_segment_execute(b, x, NULL, &rb), 0);
    double complex sentinel = 3.0;
    ((double complex *)dsp_segment_G(b))[400 * m] = sentinel;
    assert_int_equal(dsp_segment_spectra(b, 400, 401), 0); /* no longer there: computed */
    assert_true(dsp_segment_G(b)[400 * m] != sentinel);
    free(x);
    dsp_segment_free(a);
    dsp_segment_free(b);
}

/* 200 executes after set-up allocate nothing: the interposed malloc family counts every call
 * from any library (FFTW, LAPACK, libc). mallinfo2's in-use bytes must not change either. */
static void test_no_allocation(void **state)
{
    (void)state;
    if (!COUNT_ALLOC) {
        print_message("SKIP: allocation counting is not possible under AddressSanitizer\n");
        skip();
    }
    struct dsp_segment_params p;
    dsp_segment_params_default(&p);
    p.estimator = DSP_MSR_CROSSREF;
    double ref[3] = {0.3, 0.6, 0.7};
    p.ref_shape = ref;
    p.decim = 1;
    struct dsp_segment *s = NULL, *s2 = NULL, *s3 = NULL;
    assert_int_equal(dsp_segment_new(&p, &s), 0);
    p.decim = 2, p.n = 2 * NS, p.solver = DSP_FDD_ZGESVD; /* the other code paths */
    assert_int_equal(dsp_segment_new(&p, &s2), 0);
    const size_t lo[2] = {100, 150}, hi[2] = {200, 400}; /* the extra lines' path (f2 / f3) */
    assert_int_equal(dsp_segment_set_lines(s2, 2, lo, hi), 0);
    double *x = make_record(4), *x2 = malloc(sizeof(double) * 2 * NS * 3);
    for (size_t i = 0; i < 2 * NS * 3; i++)
        x2[i] = x[i % (NS * 3)];
    struct dsp_segment_result r;
    assert_int_equal(dsp_segment_execute(s, x, NULL, &r), 0); /* warm-up */
    assert_int_equal(dsp_segment_execute(s2, x2, NULL, &r), 0);
    struct mallinfo2 m0 = mallinfo2();
    unsigned long a0 = n_alloc;
    for (int i = 0; i < 100; i++) {
        assert_int_equal(dsp_segment_execute(s, x, NULL, &r), 0);
        assert_int_equal(dsp_segment_execute(s2, x2, NULL, &r), 0);
    }
    unsigned long a1 = n_alloc;
    struct mallinfo2 m1 = mallinfo2();
    print_message("allocations in 200 executes: %lu (in-use bytes %zu -> %zu)\n", a1 - a0,
                  m0.uordblks, m1.uordblks);
    assert_true(r.valid);
    assert_int_equal(a1 - a0, 0);
    assert_true(m1.uordblks == m0.uordblks);
    /* and the counter is live: creating an object is counted */
    assert_int_equal(dsp_segment_new(&p, &s3), 0);
    assert_true(n_alloc > a1);
    dsp_segment_free(s3);
    free(x);
    free(x2);
    dsp_segment_free(s);
    dsp_segment_free(s2);
}

/* new(params, &o) fails with want and leaves o as it was. */
#define EXPECT_NEW_FAILS(type, newfn, params, want)                                                \
    do {                                                                                           \
        struct type *o_ = SENTINEL(type);                                                          \
        assert_int_equal(newfn(params, &o_), want);                                                \
        assert_ptr_equal(o_, SENTINEL(type));                                                      \
    } while (0)

/* Fails allocation k of newfn(params) for k = 0, 1, ...: each is -ENOMEM with *ret untouched and
 * nothing left allocated (mallinfo2's in-use bytes unchanged), up to kmax failures, or (kmax 0)
 * until newfn succeeds without a failure to handle. */
#define SWEEP_ENOMEM(type, newfn, freefn, params, kmax)                                            \
    do {                                                                                           \
        for (unsigned long k_ = 0;; k_++) {                                                        \
            struct type *o_ = SENTINEL(type);                                                      \
            size_t inuse_ = mallinfo2().uordblks;                                                  \
            alloc_fail_at = n_alloc + k_;                                                          \
            int r_ = newfn(params, &o_);                                                           \
            alloc_fail_at = ULONG_MAX;                                                             \
            if (r_ == 0 && (kmax) == 0) {                                                          \
                assert_true(k_ > 0);                                                               \
                freefn(o_);                                                                        \
                break;                                                                             \
            }                                                                                      \
            assert_int_equal(r_, -ENOMEM);                                                         \
            assert_ptr_equal(o_, SENTINEL(type));                                                  \
            assert_true(mallinfo2().uordblks == inuse_);                                           \
            if (k_ + 1 == (unsigned long)(kmax))                                                   \
                break;                                                                             \
        }                                                                                          \
    } while (0)

/* The constructors' failure paths (the project's convention, dsp/README.md): bad parameters and
 * a NULL ret are -EINVAL, an exhausted allocator -ENOMEM, and *ret is left untouched; the
 * destructors accept NULL and return NULL. Every allocation of the objects without FFTW plans
 * (dsp_fdd, dsp_decim) fails in turn; of the others, the allocations before the FFTW planner
 * (which aborts on an allocation failure of its own, inside FFTW). */
static void test_constructor_failures(void **state)
{
    (void)state;
    struct dsp_decim_params dp = {.nch = 3, .n_in = 1000, .q = 0};
    struct dsp_fdd_params fp = {.nch = 3, .nf = 2, .solver = DSP_FDD_ZHEEVD};
    struct dsp_welch_params wp = {.fs = 100,
                                  .nch = 3,
                                  .nperseg = 256,
                                  .noverlap = 256,
                                  .nfft = 512,
                                  .window = DSP_WINDOW_HANN};
    struct dsp_efdd_params ep = {.nch = 3,
                                 .nfft = 512,
                                 .fs = 100,
                                 .mac_threshold = 0.8,
                                 .max_halfwidth = 8,
                                 .r_hi = 0.9,
                                 .r_lo = 0.95};
    struct dsp_segment_params sp;
    dsp_segment_params_default(&sp);
    sp.nperseg = 20000; /* longer than the segment */
    EXPECT_NEW_FAILS(dsp_decim, dsp_decim_new, &dp, -EINVAL);
    EXPECT_NEW_FAILS(dsp_fdd, dsp_fdd_new, &fp, -EINVAL);
    EXPECT_NEW_FAILS(dsp_welch, dsp_welch_new, &wp, -EINVAL);
    EXPECT_NEW_FAILS(dsp_efdd, dsp_efdd_new, &ep, -EINVAL);
    EXPECT_NEW_FAILS(dsp_segment, dsp_segment_new, &sp, -EINVAL);
    EXPECT_NEW_FAILS(dsp_decim, dsp_decim_new, NULL, -EINVAL);
    EXPECT_NEW_FAILS(dsp_fdd, dsp_fdd_new, NULL, -EINVAL);
    EXPECT_NEW_FAILS(dsp_welch, dsp_welch_new, NULL, -EINVAL);
    EXPECT_NEW_FAILS(dsp_efdd, dsp_efdd_new, NULL, -EINVAL);
    dp.q = 2, fp.nf = 257, wp.noverlap = 128, ep.r_lo = 0.1;
    dsp_segment_params_default(&sp);
    assert_int_equal(dsp_decim_new(&dp, NULL), -EINVAL);
    assert_int_equal(dsp_fdd_new(&fp, NULL), -EINVAL);
    assert_int_equal(dsp_welch_new(&wp, NULL), -EINVAL);
    assert_int_equal(dsp_efdd_new(&ep, NULL), -EINVAL);
    assert_int_equal(dsp_segment_new(&sp, NULL), -EINVAL);
    assert_null(dsp_decim_free(NULL));
    assert_null(dsp_fdd_free(NULL));
    assert_null(dsp_welch_free(NULL));
    assert_null(dsp_efdd_free(NULL));
    assert_null(dsp_segment_free(NULL));
    if (!COUNT_ALLOC) {
        print_message("SKIP: -ENOMEM injection is not possible under AddressSanitizer\n");
        return;
    }
    SWEEP_ENOMEM(dsp_decim, dsp_decim_new, dsp_decim_free, &dp, 0);
    SWEEP_ENOMEM(dsp_fdd, dsp_fdd_new, dsp_fdd_free, &fp, 0);
    SWEEP_ENOMEM(dsp_welch, dsp_welch_new, dsp_welch_free, &wp, 4); /* object, window, 2 arrays */
    SWEEP_ENOMEM(dsp_efdd, dsp_efdd_new, dsp_efdd_free, &ep, 3);    /* object, 2 arrays */
    sp.decim = 2, sp.efdd = 0; /* object, 2 arrays, decimator (2), 1 array, Welch's 4 */
    SWEEP_ENOMEM(dsp_segment, dsp_segment_new, dsp_segment_free, &sp, 10);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_good_record),   cmocka_unit_test(test_flat_channel),
        cmocka_unit_test(test_nan_inf),       cmocka_unit_test(test_overflow),
        cmocka_unit_test(test_bad_params),    cmocka_unit_test(test_set_lines),
        cmocka_unit_test(test_no_allocation), cmocka_unit_test(test_constructor_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
