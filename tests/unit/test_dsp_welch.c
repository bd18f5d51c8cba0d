/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Welch cross-PSD, windows and decimation against independent expectations: a direct DFT
 * (second implementation), Parseval for a tone, the white-noise level, the phase of a delay,
 * block dropping, and the decimation filter's pass and stop bands. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <complex.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dsp/dsp_decim.h"
#include "dsp/dsp_welch.h"
#include "tests/unit/test_dsp_sim.h"

static struct dsp_welch *mk(double fs, size_t nch, size_t L, size_t ov, size_t nfft)
{
    struct dsp_welch_params p = {.fs = fs,
                                 .nch = nch,
                                 .nperseg = L,
                                 .noverlap = ov,
                                 .nfft = nfft,
                                 .window = DSP_WINDOW_HANN,
                                 .detrend_mean = 1};
    struct dsp_welch *w = NULL;
    assert_int_equal(dsp_welch_new(&p, &w), 0);
    return w;
}

/* Against a direct DFT of the mean-removed Hann-windowed blocks, written independently here:
 * relative 1e-10 (rounding of two FFT/DFT orders). */
static void test_direct_dft(void **state)
{
    (void)state;
    const size_t L = 256, ov = 128, nfft = 1024, n = 640, nch = 3;
    const double fs = 10.0;
    struct dsp_welch *w = mk(fs, nch, L, ov, nfft);
    double *x = malloc(sizeof(double) * n * nch);
    struct tsim_rng r;
    tsim_seed(&r, 3);
    for (size_t i = 0; i < n * nch; i++)
        x[i] = tsim_gauss(&r) + 0.3;
    size_t nf = dsp_welch_nf(w);
    double complex *G = malloc(sizeof(double complex) * nf * nch * nch);
    assert_int_equal(dsp_welch_execute(w, x, n, NULL, G), 4); /* (640-256)/128 + 1 blocks */
    const size_t lines[4] = {1, 37, 200, 511};
    double s2 = 0;
    for (size_t t = 0; t < L; t++) {
        double h = 0.5 - 0.5 * cos(2 * M_PI * t / L);
        s2 += h * h;
    }
    for (int li = 0; li < 4; li++) {
        size_t k = lines[li];
        double complex acc[9] = {0};
        for (size_t b = 0; b < 4; b++) {
            double complex X[3] = {0};
            for (size_t c = 0; c < nch; c++) {
                double mean = 0;
                for (size_t t = 0; t < L; t++)
                    mean += x[(b * 128 + t) * nch + c] / L;
                for (size_t t = 0; t < L; t++) {
                    double h = 0.5 - 0.5 * cos(2 * M_PI * t / L);
                    X[c] += (x[(b * 128 + t) * nch + c] - mean) * h *
                            cexp(-2 * M_PI * I * (double)(k * t) / nfft);
                }
            }
            for (size_t i = 0; i < nch; i++)
                for (size_t j = 0; j < nch; j++)
                    acc[i * 3 + j] += X[i] * conj(X[j]);
        }
        for (size_t i = 0; i < 9; i++) {
            double complex want = acc[i] * 2.0 / (fs * s2) / 4.0;
            assert_true(cabs(G[k * 9 + i] - want) <= 1e-10 * cabs(acc[0] * 2.0 / (fs * s2) / 4));
        }
    }
    free(x);
    free(G);
    dsp_welch_free(w);
}

/* Tone of amplitude A: sum of G over all lines times df = A^2/2 (Parseval with density
 * scaling); 1 % allows the window/phase residue of a 100-period block. White noise of variance
 * 1: mean density 2/fs; 2 % is 10 standard errors of the mean over ~4000 lines x 47 blocks. */
static void test_levels(void **state)
{
    (void)state;
    const double fs = 100.0, A = 0.7;
    const size_t n = 50000, L = 2048;
    struct dsp_welch *w = mk(fs, 2, L, L / 2, 4 * L);
    size_t nf = dsp_welch_nf(w);
    double df = dsp_welch_df(w);
    double *x = malloc(sizeof(double) * n * 2);
    struct tsim_rng r;
    tsim_seed(&r, 9);
    for (size_t i = 0; i < n; i++) {
        x[2 * i] = A * cos(2 * M_PI * 5.03 * i / fs + 0.4);
        x[2 * i + 1] = tsim_gauss(&r);
    }
    double complex *G = malloc(sizeof(double complex) * nf * 4);
    assert_true(dsp_welch_execute(w, x, n, NULL, G) > 0);
    double p0 = 0, m1 = 0;
    for (size_t k = 0; k < nf; k++)
        p0 += creal(G[k * 4]) * df;
    for (size_t k = 10; k < nf - 10; k++)
        m1 += creal(G[k * 4 + 3]) / (double)(nf - 20);
    print_message("tone power %.6f (A^2/2 = %.6f), noise density %.6f (2/fs = %.6f)\n", p0,
                  A * A / 2, m1, 2 / fs);
    assert_true(fabs(p0 / (A * A / 2) - 1) < 0.01);
    assert_true(fabs(m1 / (2 / fs) - 1) < 0.02);
    free(x);
    free(G);
    dsp_welch_free(w);
}

/* x1 = x0 delayed by d samples: G01 = E[X0 conj(X1)] has phase +2 pi f d / fs; at a tone of
 * 3 Hz and d = 5 samples at 100 Hz that is 0.942 rad (1e-3 rad: leakage of a pure tone). */
static void test_delay_phase(void **state)
{
    (void)state;
    const double fs = 100.0, f0 = 3.0;
    const size_t n = 8192, L = 2048, d = 5;
    struct dsp_welch *w = mk(fs, 2, L, L / 2, 4 * L);
    double *x = malloc(sizeof(double) * n * 2);
    for (size_t i = 0; i < n; i++) {
        x[2 * i] = cos(2 * M_PI * f0 * (double)i / fs);
        x[2 * i + 1] = cos(2 * M_PI * f0 * ((double)i - (double)d) / fs);
    }
    size_t nf = dsp_welch_nf(w);
    double complex *G = malloc(sizeof(double complex) * nf * 4);
    assert_true(dsp_welch_execute(w, x, n, NULL, G) > 0);
    size_t k = (size_t)lround(f0 / dsp_welch_df(w));
    double ph = carg(G[k * 4 + 1]);
    print_message("delay phase %.5f rad (expected %.5f)\n", ph, 2 * M_PI * f0 * d / fs);
    assert_true(fabs(ph - 2 * M_PI * f0 * d / fs) < 1e-3);
    assert_true(fabs(cimag(G[k * 4])) == 0.0); /* auto-spectra are real */
    free(x);
    free(G);
    dsp_welch_free(w);
}

/* A NaN, an Inf or a masked row drops exactly the blocks that contain it. */
static void test_block_dropping(void **state)
{
    (void)state;
    const size_t n = 1000, L = 200;
    struct dsp_welch *w = mk(10.0, 2, L, 100, 512);
    assert_int_equal(dsp_welch_nblocks(w, n), 9);
    double *x = malloc(sizeof(double) * n * 2);
    uint8_t valid[1000];
    for (size_t i = 0; i < n; i++) {
        x[2 * i] = sin(0.3 * i);
        x[2 * i + 1] = cos(0.7 * i);
        valid[i] = 1;
    }
    double complex *G = malloc(sizeof(double complex) * dsp_welch_nf(w) * 4);
    assert_int_equal(dsp_welch_execute(w, x, n, NULL, G), 9);
    x[2 * 450 + 1] = NAN; /* row 450 lies in blocks starting at 300 and 400 */
    assert_int_equal(dsp_welch_execute(w, x, n, NULL, G), 7);
    x[100] = INFINITY; /* row 50, channel 0: block 0 only */
    assert_int_equal(dsp_welch_execute(w, x, n, NULL, G), 6);
    valid[999] = 0; /* last block */
    assert_int_equal(dsp_welch_execute(w, x, n, valid, G), 5);
    for (size_t i = 0; i < n; i++)
        x[2 * i] = NAN;
    assert_int_equal(dsp_welch_execute(w, x, n, valid, G), 0);
    assert_int_equal(dsp_welch_execute(w, x, L - 1, NULL, G), -EINVAL); /* shorter than a block */
    free(x);
    free(G);
    dsp_welch_free(w);
}

/* Several line ranges in one pass (dsp_welch_execute_ranges): every line of each range is the
 * same number, to the bit, as a whole-spectrum run's (the same accumulation in the same order),
 * the lines outside are not written, the block count is the same; a bad, an overlapping or no
 * range is -EINVAL. */
static void test_ranges(void **state)
{
    (void)state;
    const size_t L = 256, ov = 128, nfft = 1024, n = 2000, nch = 3;
    struct dsp_welch *w = mk(10.0, nch, L, ov, nfft);
    double *x = malloc(sizeof(double) * n * nch);
    struct tsim_rng rng;
    tsim_seed(&rng, 9);
    for (size_t i = 0; i < n * nch; i++)
        x[i] = tsim_gauss(&rng);
    x[3 * 700 + 1] = NAN; /* a dropped block too */
    size_t nf = dsp_welch_nf(w), m = nf * nch * nch;
    double complex *G = malloc(sizeof(double complex) * m), *H = malloc(sizeof(double complex) * m);
    int used = dsp_welch_execute(w, x, n, NULL, G);
    assert_true(used > 0 && used < (int)dsp_welch_nblocks(w, n));
    for (size_t i = 0; i < m; i++)
        H[i] = 12345.0; /* a value no line has */
    /* unsorted, adjacent, the edges of the spectrum included */
    const struct dsp_welch_range r[4] = {{300, nf}, {40, 90}, {0, 3}, {90, 91}};
    assert_int_equal(dsp_welch_execute_ranges(w, x, n, NULL, r, 4, H), used);
    size_t written = 0;
    for (size_t k = 0; k < nf; k++) {
        int in = 0;
        for (int q = 0; q < 4; q++)
            in |= k >= r[q].lo && k < r[q].hi;
        const double complex *g = G + k * nch * nch, *h = H + k * nch * nch;
        for (size_t i = 0; i < nch * nch; i++) {
            if (in)
                assert_memory_equal(&g[i], &h[i], sizeof(double complex));
            else
                assert_true(h[i] == 12345.0);
        }
        written += (size_t)in;
    }
    assert_int_equal(written, (nf - 300) + 50 + 3 + 1);
    const struct dsp_welch_range overlap[2] = {{40, 90}, {89, 100}}, bad[2] = {{5, 5}, {0, nf + 1}};
    assert_int_equal(dsp_welch_execute_ranges(w, x, n, NULL, overlap, 2, H), -EINVAL);
    assert_int_equal(dsp_welch_execute_ranges(w, x, n, NULL, bad, 1, H), -EINVAL);
    assert_int_equal(dsp_welch_execute_ranges(w, x, n, NULL, bad + 1, 1, H), -EINVAL);
    assert_int_equal(dsp_welch_execute_ranges(w, x, n, NULL, r, 0, H), -EINVAL);
    assert_int_equal(dsp_welch_execute_ranges(w, x, n, NULL, NULL, 1, H), -EINVAL);
    free(x);
    free(G);
    free(H);
    dsp_welch_free(w);
}

static void test_bad_params(void **state)
{
    (void)state;
    struct dsp_welch_params p = {.fs = 100,
                                 .nch = 3,
                                 .nperseg = 256,
                                 .noverlap = 256,
                                 .nfft = 512,
                                 .window = DSP_WINDOW_HANN,
                                 .detrend_mean = 1};
    struct dsp_welch *w = NULL;
    assert_int_equal(dsp_welch_new(&p, &w), -EINVAL); /* overlap == nperseg */
    p.noverlap = 128, p.nfft = 128;                   /* nfft < nperseg */
    assert_int_equal(dsp_welch_new(&p, &w), -EINVAL);
    p.nfft = 512, p.fs = NAN;
    assert_int_equal(dsp_welch_new(&p, &w), -EINVAL);
    p.fs = 100, p.nch = 0;
    assert_int_equal(dsp_welch_new(&p, &w), -EINVAL);
    assert_null(w); /* untouched */
    assert_null(dsp_welch_free(NULL));
    enum dsp_window_kind k;
    assert_int_equal(dsp_window_parse("hann", &k), 0);
    assert_int_equal(k, DSP_WINDOW_HANN);
    assert_int_equal(dsp_window_parse("kaiser", &k), -EINVAL);
    double wv[4];
    assert_int_equal(dsp_window_fill(DSP_WINDOW_HANN, 4, wv), 0);
    /* periodic Hann of 4: 0, 0.5, 1, 0.5 (scipy.signal.get_window("hann", 4)) */
    assert_true(fabs(wv[0]) < 1e-15 && fabs(wv[1] - 0.5) < 1e-15 && fabs(wv[2] - 1) < 1e-15);
}

static double tone_gain(size_t q, double f, double fs)
{
    const size_t n = 8192;
    struct dsp_decim_params p = {.nch = 1, .n_in = n, .q = q};
    struct dsp_decim *d = NULL;
    assert_int_equal(dsp_decim_new(&p, &d), 0);
    double *x = malloc(sizeof(double) * n), *y = malloc(sizeof(double) * n);
    for (size_t i = 0; i < n; i++)
        x[i] = cos(2 * M_PI * f * i / fs);
    assert_int_equal(dsp_decim_execute(d, x, y), 0);
    size_t m = dsp_decim_n_out(d);
    /* least-squares amplitude at the known frequency over the middle half (away from the
     * mirrored ends): 2x2 normal equations in cos and sin */
    double cc = 0, ss = 0, cs = 0, yc = 0, ys = 0, fo = f * (double)q / fs;
    for (size_t i = m / 4; i < 3 * m / 4; i++) {
        double c = cos(2 * M_PI * fo * i), s = sin(2 * M_PI * fo * i);
        cc += c * c, ss += s * s, cs += c * s, yc += y[i] * c, ys += y[i] * s;
    }
    double det = cc * ss - cs * cs, a = (yc * ss - ys * cs) / det, b = (ys * cc - yc * cs) / det;
    free(x);
    free(y);
    dsp_decim_free(d);
    return hypot(a, b);
}

/* Decimation by 4 from 100 Hz (output Nyquist 12.5 Hz): 1.4 Hz passes within 0.01 %, 9 Hz
 * (0.72 of the output Nyquist) within 1 %; 20 Hz, which would alias to 5 Hz, is down by more
 * than 60 dB (Blackman side lobes are about -74 dB). */
static void test_decimation(void **state)
{
    (void)state;
    double g1 = tone_gain(4, 1.4, 100), g9 = tone_gain(4, 9.0, 100), g20 = tone_gain(4, 20, 100);
    print_message("decim x4 gain: 1.4 Hz %.5f, 9 Hz %.5f, 20 Hz %.2e\n", g1, g9, g20);
    assert_true(fabs(g1 - 1) < 1e-4);
    assert_true(fabs(g9 - 1) < 1e-2);
    assert_true(g20 < 1e-3);
    /* a NaN under the support makes outputs non-finite: invalid stays invalid */
    struct dsp_decim_params p = {.nch = 2, .n_in = 1000, .q = 2};
    struct dsp_decim *d = NULL;
    assert_int_equal(dsp_decim_new(&p, &d), 0);
    double x[2000] = {0}, y[1000];
    x[2 * 500 + 1] = NAN;
    assert_int_equal(dsp_decim_execute(d, x, y), 0);
    assert_true(isnan(y[501]) && y[500] == 0.0 && isfinite(y[201]));
    d = dsp_decim_free(d);
    p.q = 0;
    assert_int_equal(dsp_decim_new(&p, &d), -EINVAL);
    assert_null(d); /* untouched */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_direct_dft),  cmocka_unit_test(test_levels),
        cmocka_unit_test(test_delay_phase), cmocka_unit_test(test_block_dropping),
        cmocka_unit_test(test_bad_params),  cmocka_unit_test(test_decimation),
        cmocka_unit_test(test_ranges),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
