/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Sensor noise at an SNR and quantisation to the CAN scale. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdlib.h>

#include "sim/sim_noise.h"

/* SNR 20 on a 1.43 Hz sine of RMS 2e-3 m/s^2 (channel 0) and a constant-free zero channel:
 * noise RMS / clean RMS must be 1/20 = 5 % (sim/bridge-model.md) within 3 % of itself (the std
 * error of a sample RMS from N = 50 000 samples is 1/sqrt(2N) = 0.32 %; 3 % leaves room for the
 * signal-noise cross term, std 0.45 % of the noise power here). Channel 1 gets no noise because
 * its clean RMS is zero. Same seed: same noise; another seed: another. */
static void test_snr(void **state)
{
    (void)state;
    const int N = 50000;
    struct sim_noise *a = NULL, *b = NULL, *c = NULL;
    assert_int_equal(sim_noise_new(2, 20.0, 9, &a), 0);
    assert_int_equal(sim_noise_new(2, 20.0, 9, &b), 0);
    assert_int_equal(sim_noise_new(2, 20.0, 10, &c), 0);
    double amp = 2e-3 * sqrt(2.0);
    double rms[2] = {2e-3, 0.0};
    assert_int_equal(sim_noise_set_rms(a, rms), 0);
    assert_int_equal(sim_noise_set_rms(b, rms), 0);
    assert_int_equal(sim_noise_set_rms(c, rms), 0);
    assert_true(fabs(sim_noise_sigma(a, 0) - 1e-4) < 1e-15);
    double se = 0, sc = 0;
    int same = 1, differ = 0;
    for (int i = 0; i < N; i++) {
        double clean = amp * sin(2 * M_PI * 1.43 * i * 0.01);
        double x[2] = {clean, 0}, y[2] = {clean, 0}, z[2] = {clean, 0};
        sim_noise_apply(a, x);
        sim_noise_apply(b, y);
        sim_noise_apply(c, z);
        same &= x[0] == y[0];
        differ += x[0] != z[0];
        se += (x[0] - clean) * (x[0] - clean);
        sc += clean * clean;
        assert_true(x[1] == 0.0);
    }
    double ratio = sqrt(se / sc);
    print_message("# noise RMS / clean RMS = %.5f (expected 0.05)\n", ratio);
    assert_true(fabs(ratio / 0.05 - 1) < 0.03);
    assert_true(same);
    assert_true(differ > N - 10);
    double bad[2] = {NAN, 0};
    assert_int_equal(sim_noise_set_rms(a, bad), -EINVAL);
    assert_int_equal(sim_noise_new(2, -1, 0, &c), -EINVAL);
    sim_noise_free(a), sim_noise_free(b), sim_noise_free(c);
}

/* Quantisation at 1e-5 m/s^2 per LSB: error at most half an LSB (rounding), exact values for
 * hand-checked inputs, and saturation counted at +-(2^23 - 1) LSB. */
static void test_quantize(void **state)
{
    (void)state;
    double x[4] = {1.234567e-3, -2.5e-5, 1000.0, -0.00000499};
    int32_t raw[4];
    double q[4];
    assert_int_equal(sim_quantize(x, 4, 1e-5, raw, q), 1); /* 1000 m/s^2 clips */
    assert_int_equal(raw[0], 123);
    assert_int_equal(raw[1], -3); /* -2.5 LSB: ties away from zero */
    assert_int_equal(raw[2], 8388607);
    assert_int_equal(raw[3], 0);
    for (int i = 0; i < 4; i++)
        if (i != 2)
            assert_true(fabs(q[i] - x[i]) <= 0.5e-5 + 1e-18);
    assert_int_equal(sim_quantize(x, 4, 0.0, raw, q), -EINVAL);
    double nan1[1] = {NAN};
    assert_int_equal(sim_quantize(nan1, 1, 1e-5, raw, NULL), -EDOM);
}

/* Calibration over a window [4 x 2] written by hand: channel 0 = 3, -3, 3, -3 (RMS 3), channel
 * 1 = 0, 0, 4, 0 (RMS sqrt(16/4) = 2); at SNR 10 the noise std is 0.3 and 0.2. */
static void test_calibrate(void **state)
{
    (void)state;
    const double x[8] = {3, 0, -3, 0, 3, 4, -3, 0};
    double rms[2] = {-1, -1};
    assert_int_equal(sim_noise_measure(x, 4, 2, rms), 0);
    assert_true(rms[0] == 3.0 && rms[1] == 2.0);
    struct sim_noise *n = NULL;
    assert_int_equal(sim_noise_new(2, 10.0, 1, &n), 0);
    assert_int_equal(sim_noise_calibrate(n, x, 4), 0);
    assert_true(fabs(sim_noise_sigma(n, 0) - 0.3) < 1e-15);
    assert_true(fabs(sim_noise_sigma(n, 1) - 0.2) < 1e-15);
    assert_int_equal(sim_noise_calibrate(n, x, 0), 0); /* an empty window: no noise */
    assert_true(sim_noise_sigma(n, 0) == 0.0);
    assert_int_equal(sim_noise_measure(NULL, 4, 2, rms), -EINVAL);
    assert_int_equal(sim_noise_measure(x, 4, 0, rms), -EINVAL);
    assert_int_equal(sim_noise_calibrate(NULL, x, 4), -EINVAL);
    sim_noise_free(n);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_snr),
        cmocka_unit_test(test_quantize),
        cmocka_unit_test(test_calibrate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
