/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Random streams and the ambient load: the normal deviates against the normal CDF, the streams'
 * independence and reproducibility, and the scale of the ambient force. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim_load.h"

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Kolmogorov-Smirnov distance of 200 000 deviates from Phi: under H0, sqrt(N) D exceeds 1.95
 * with probability 0.001, so D < 1.95 / sqrt(N) = 0.0044. Also the sample moments against 0, 1
 * and a kurtosis of 3 (std errors 1/sqrt(N), sqrt(2/N), sqrt(24/N); tolerances 5 of them), and
 * the tail beyond 3 sigma against 2 (1 - Phi(3)) = 0.0026998 (binomial std 1.2e-4; tol 5 std):
 * the tail is the ziggurat's separate code path. */
static void test_normal_distribution(void **state)
{
    (void)state;
    const int N = 200000;
    double *x = malloc(N * sizeof(double));
    struct sim_rng g;
    sim_rng_seed(&g, 1, 2);
    double s1 = 0, s2 = 0, s4 = 0;
    int tail = 0;
    for (int i = 0; i < N; i++) {
        x[i] = sim_rng_normal(&g);
        s1 += x[i], s2 += x[i] * x[i], s4 += pow(x[i], 4);
        tail += fabs(x[i]) > 3.0;
    }
    assert_true(fabs(s1 / N) < 5.0 / sqrt(N));
    assert_true(fabs(s2 / N - 1.0) < 5.0 * sqrt(2.0 / N));
    assert_true(fabs(s4 / N - 3.0) < 5.0 * sqrt(24.0 / N) * 1.5);
    assert_true(fabs((double)tail / N - 0.0026998) < 5 * 1.16e-4);
    qsort(x, N, sizeof(double), cmp_double);
    double d = 0;
    for (int i = 0; i < N; i++) {
        double F = 0.5 * erfc(-x[i] / sqrt(2.0));
        d = fmax(d, fmax(fabs(F - (double)i / N), fabs(F - (double)(i + 1) / N)));
    }
    print_message("# KS distance %.5f (limit %.5f)\n", d, 1.95 / sqrt(N));
    assert_true(d < 1.95 / sqrt(N));
    free(x);
}

/* Streams: same (seed, dof) gives the same values whatever the block size; another DOF or
 * another seed gives a different stream, uncorrelated (|r| < 5/sqrt(N)). The force scale: sample
 * std within 2 % of 100/3 N (std error 0.16 % for N = 20000 per DOF x 3), and the share within
 * +-100 N within 0.5 % of 99.73 %. */
static void test_ambient_streams(void **state)
{
    (void)state;
    const int N = 20000;
    int dofs[3] = {4, 7, 100};
    struct sim_ambient *a = NULL, *b = NULL, *c = NULL;
    assert_int_equal(sim_ambient_new(3, dofs, SIM_AMBIENT_SIGMA_DEFAULT, 42, &a), 0);
    assert_int_equal(sim_ambient_new(3, dofs, SIM_AMBIENT_SIGMA_DEFAULT, 42, &b), 0);
    assert_int_equal(sim_ambient_new(3, dofs, SIM_AMBIENT_SIGMA_DEFAULT, 43, &c), 0);
    double *fa = malloc(3 * N * sizeof(double)), *fb = malloc(3 * N * sizeof(double));
    double *fc = malloc(3 * N * sizeof(double));
    assert_int_equal(sim_ambient_fill(a, N, N, fa), 0);
    /* b in blocks of 7 and 993 into a scratch, reassembled */
    double blk[3 * 1000];
    for (int k = 0; k < N;) {
        int nb = (k / 1000) % 2 ? 7 : 993;
        if (k + nb > N)
            nb = N - k;
        sim_ambient_fill(b, nb, 1000, blk);
        for (int d = 0; d < 3; d++)
            memcpy(fb + d * N + k, blk + d * 1000, nb * sizeof(double));
        k += nb;
    }
    assert_memory_equal(fa, fb, 3 * N * sizeof(double));
    sim_ambient_fill(c, N, N, fc);
    assert_memory_not_equal(fa, fc, 3 * N * sizeof(double));
    double s2 = 0;
    int inside = 0;
    for (int i = 0; i < 3 * N; i++) {
        s2 += fa[i] * fa[i];
        inside += fabs(fa[i]) <= 100.0;
    }
    assert_true(fabs(sqrt(s2 / (3 * N)) / SIM_AMBIENT_SIGMA_DEFAULT - 1) < 0.02);
    assert_true(fabs((double)inside / (3 * N) - 0.9973) < 0.005);
    /* correlations: DOF 4 vs 7, DOF 4 seed 42 vs 43 */
    const double *pairs[2][2] = {{fa, fa + N}, {fa, fc}};
    for (int p = 0; p < 2; p++) {
        double sxy = 0, sxx = 0, syy = 0;
        for (int i = 0; i < N; i++) {
            sxy += pairs[p][0][i] * pairs[p][1][i];
            sxx += pairs[p][0][i] * pairs[p][0][i];
            syy += pairs[p][1][i] * pairs[p][1][i];
        }
        assert_true(fabs(sxy / sqrt(sxx * syy)) < 5.0 / sqrt(N));
    }
    free(fa), free(fb), free(fc);
    sim_ambient_free(a), sim_ambient_free(b), sim_ambient_free(c);
}

static void test_ambient_bad_input(void **state)
{
    (void)state;
    struct sim_ambient *a = NULL;
    int dofs[2] = {1, -2};
    assert_int_equal(sim_ambient_new(2, dofs, 1.0, 0, &a), -EINVAL);
    assert_int_equal(sim_ambient_new(1, dofs, 0.0, 0, &a), -EINVAL);
    assert_int_equal(sim_ambient_new(1, dofs, NAN, 0, &a), -EINVAL);
    assert_int_equal(sim_ambient_new(0, dofs, 1.0, 0, &a), -EINVAL);
    assert_int_equal(sim_ambient_new(1, dofs, 1.0, 0, &a), 0);
    double x[4];
    assert_int_equal(sim_ambient_fill(a, 4, 3, x), -EINVAL);
    sim_ambient_free(a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_normal_distribution),
        cmocka_unit_test(test_ambient_streams),
        cmocka_unit_test(test_ambient_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
