/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Tests of daemon/lib/scd_decision_stats: incomplete beta, Student-t, Welch test, summaries.
 * Expectations: printed t tables (3 decimals), closed forms of I_x(a,b) and of the t CDF for
 * df = 1, 2, and scipy 1.10 (stats.t, stats.beta, stats.ttest_ind) as a second implementation. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "daemon/lib/scd_decision_stats.h"

#include <errno.h>
#include <float.h>
#include <math.h>

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol))
        fail_msg("got %.17g want %.17g (tol %g)", got, want, tol);
}

/* Quantiles against a printed t table (e.g. NIST/SEMATECH e-Handbook 1.3.6.7.2). Tolerance
 * 1e-3: the table is rounded to 3 decimals (error <= 5e-4) and the bisection adds ~1e-12. */
static void test_t_quantile_table(void **state)
{
    (void)state;
    static const struct {
        double p, df, t;
    } tab[] = {
        {0.995, 10, 3.169}, {0.975, 5, 2.571},  {0.995, 30, 2.750}, {0.975, 1, 12.706},
        {0.95, 2, 2.920},   {0.975, 20, 2.086}, {0.99, 15, 2.602},  {0.9995, 10, 4.587},
        {0.995, 60, 2.660}, {0.90, 4, 1.533},   {0.999, 8, 4.501},
    };
    for (size_t i = 0; i < sizeof(tab) / sizeof(tab[0]); i++) {
        assert_close(scd_decision_t_quantile(tab[i].p, tab[i].df), tab[i].t, 1e-3);
        /* symmetry: the lower quantile is the negative */
        assert_close(scd_decision_t_quantile(1.0 - tab[i].p, tab[i].df), -tab[i].t, 1e-3);
    }
    assert_true(isnan(scd_decision_t_quantile(0.0, 5)));
    assert_true(isnan(scd_decision_t_quantile(0.5, -1)));
}

/* Same quantiles against scipy.stats.t.ppf. Tolerance 1e-7: scipy's ppf is itself only good
 * to ~1e-8 here (its own t.sf at its 0.995 quantile for df 10 is 0.00500000005, i.e. t is
 * off by 5e-9), while our quantile inverts our CDF to 1e-13, checked directly below. */
static void test_t_quantile_scipy(void **state)
{
    (void)state;
    assert_close(scd_decision_t_quantile(0.995, 10), 3.169272667175838, 1e-7);
    assert_close(scd_decision_t_quantile(0.975, 5), 2.5705818366147395, 1e-7);
    assert_close(scd_decision_t_quantile(0.995, 30), 2.7499956535670305, 1e-7);
    assert_close(scd_decision_t_quantile(0.975, 1), 12.706204736432095, 1e-6);
    assert_close(scd_decision_t_quantile(0.9995, 10), 4.586893858703131, 1e-7);
    /* inversion: cdf(quantile(p)) = p to 1e-13 */
    const double ps[] = {0.001, 0.2, 0.6, 0.975, 0.9999};
    for (size_t i = 0; i < 5; i++)
        assert_close(scd_decision_t_cdf(scd_decision_t_quantile(ps[i], 7.5), 7.5), ps[i], 1e-13);
}

/* CDF and two-sided p for non-integer df, against scipy (t.cdf, 2*t.sf). Tolerance 1e-12
 * absolute, relative 1e-9 for the tiny tail (continued fraction converges to 1e-15). */
static void test_t_cdf_scipy(void **state)
{
    (void)state;
    assert_close(scd_decision_t_cdf(1.5, 7.3), 0.912218453598457, 1e-12);
    assert_close(scd_decision_t_cdf(-0.3, 3.5), 0.39056670491994483, 1e-12);
    assert_close(scd_decision_t_cdf(4.0, 12.0), 0.9991191518778024, 1e-12);
    assert_close(scd_decision_t_cdf(0.01, 100.0), 0.5039793948827858, 1e-12);
    assert_close(scd_decision_t_two_sided_p(4.0, 12.0), 0.0017616962443950251, 1e-14);
    double p = scd_decision_t_two_sided_p(10.0, 40.0);
    assert_close(p / 1.931311700411556e-12, 1.0, 1e-9);
    assert_close(scd_decision_t_two_sided_p(-1.5, 7.3), 0.17556309280308602, 1e-12);
}

/* Closed forms: df = 1 is Cauchy, F = 1/2 + atan(t)/pi; df = 2: F = 1/2 + t/(2 sqrt(2+t^2)).
 * Tolerance 1e-13 (double rounding over a few operations). */
static void test_t_cdf_closed_forms(void **state)
{
    (void)state;
    for (int i = 0; i <= 108; i++) {
        double t = -20.0 + 0.37 * i;
        assert_close(scd_decision_t_cdf(t, 1.0), 0.5 + atan(t) / M_PI, 1e-13);
        assert_close(scd_decision_t_cdf(t, 2.0), 0.5 + t / (2.0 * sqrt(2.0 + t * t)), 1e-13);
    }
    assert_close(scd_decision_t_cdf(0.0, 7.0), 0.5, 1e-15);
}

/* I_x(a,b) closed forms: I_x(1,1) = x, I_x(a,1) = x^a, I_x(1,b) = 1-(1-x)^b,
 * I_x(1/2,1/2) = (2/pi) asin(sqrt x); and scipy.stats.beta.cdf for general a, b.
 * Tolerance 1e-13 (closed forms), 1e-12 (scipy). */
static void test_incbeta(void **state)
{
    (void)state;
    for (int i = 0; i <= 16; i++) {
        double x = 0.0625 * i;
        assert_close(scd_decision_incbeta(1, 1, x), x, 1e-13);
        assert_close(scd_decision_incbeta(3.5, 1, x), pow(x, 3.5), 1e-13);
        assert_close(scd_decision_incbeta(1, 4.2, x), 1.0 - pow(1.0 - x, 4.2), 1e-13);
        assert_close(scd_decision_incbeta(0.5, 0.5, x), 2.0 / M_PI * asin(sqrt(x)), 1e-13);
    }
    assert_close(scd_decision_incbeta(2.5, 4.5, 0.3), 0.40653901668245934, 1e-12);
    assert_close(scd_decision_incbeta(30, 0.5, 0.9), 0.012282448499852763, 1e-12);
    assert_close(scd_decision_incbeta(0.7, 12, 0.05), 0.6146636584999626, 1e-12);
    assert_true(isnan(scd_decision_incbeta(0, 1, 0.5)));
    assert_true(isnan(scd_decision_incbeta(1, 1, 1.5)));
}

/* Welch test against scipy.stats.ttest_ind(b, a, equal_var=False): t 2.351398218033129,
 * p 0.05577116284026998, df 6.173013928538429 (Welch-Satterthwaite). Tolerance 1e-12. */
static void test_welch_scipy(void **state)
{
    (void)state;
    const double a[] = {1.0, 2.0, 3.5, 2.2, 1.9};
    const double b[] = {2.5, 3.1, 2.9, 4.0, 3.3, 3.8, 2.7};
    struct scd_decision_summary sa, sb;
    scd_decision_summary_of(a, 5, &sa);
    scd_decision_summary_of(b, 7, &sb);
    double t, df, p;
    assert_int_equal(scd_decision_welch(&sa, &sb, &t, &df, &p), 0);
    assert_close(t, 2.351398218033129, 1e-12);
    assert_close(df, 6.173013928538429, 1e-12);
    assert_close(p, 0.05577116284026998, 1e-12);
    /* degenerate: zero scatter both sides */
    const double c1[] = {1.0, 1.0, 1.0}, c2[] = {2.0, 2.0};
    struct scd_decision_summary s1, s2;
    scd_decision_summary_of(c1, 3, &s1);
    scd_decision_summary_of(c2, 2, &s2);
    assert_int_equal(scd_decision_welch(&s1, &s2, &t, &df, &p), 0);
    assert_true(t == DBL_MAX && p == 0.0 && df == 3.0);
    assert_int_equal(scd_decision_welch(&s1, &s1, &t, &df, &p), 0);
    assert_true(t == 0.0 && p == 1.0);
    /* tiny scale (1e-100): v^2 underflows; t is scale-free so it must equal the unscaled t
     * (1e-12 relative), df falls back to n_a + n_b - 2 and p stays a probability */
    double as[5], bs[7], t1, df1, p1;
    for (int i = 0; i < 5; i++)
        as[i] = a[i] * 1e-100;
    for (int i = 0; i < 7; i++)
        bs[i] = b[i] * 1e-100;
    scd_decision_summary_of(as, 5, &sa);
    scd_decision_summary_of(bs, 7, &sb);
    assert_int_equal(scd_decision_welch(&sa, &sb, &t1, &df1, &p1), 0);
    assert_close(t1 / 2.351398218033129, 1.0, 1e-12);
    assert_true(df1 == 10.0 && p1 > 0.0 && p1 < 1.0);
    struct scd_decision_summary one = {1, 1.0, 0.0};
    assert_int_equal(scd_decision_welch(&one, &s1, &t, &df, &p), -EINVAL);
}

/* Pooling two summaries equals the two-pass summary of the concatenation (second
 * implementation). Tolerance 1e-12 relative: both are O(n eps) accurate. */
static void test_summary_pool(void **state)
{
    (void)state;
    double x[23];
    for (int i = 0; i < 23; i++)
        x[i] = 1.7 + 0.01 * sin(1.3 * i) + 1e-3 * i;
    struct scd_decision_summary all, a, b, empty = {0, 0, 0};
    scd_decision_summary_of(x, 23, &all);
    scd_decision_summary_of(x, 9, &a);
    scd_decision_summary_of(x + 9, 14, &b);
    scd_decision_summary_pool(&a, &b);
    scd_decision_summary_pool(&a, &empty);
    assert_int_equal(a.n, 23);
    assert_close(a.mean / all.mean, 1.0, 1e-12);
    assert_close(a.m2 / all.m2, 1.0, 1e-12);
    scd_decision_summary_pool(&empty, &all);
    assert_true(empty.n == 23 && empty.mean == all.mean && empty.m2 == all.m2);
    /* variance of {1,2,3,4}: 5/3 */
    const double y[] = {1, 2, 3, 4};
    struct scd_decision_summary sy;
    scd_decision_summary_of(y, 4, &sy);
    assert_close(scd_decision_summary_var(&sy), 5.0 / 3.0, 1e-15);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_t_quantile_table), cmocka_unit_test(test_t_quantile_scipy),
        cmocka_unit_test(test_t_cdf_scipy),      cmocka_unit_test(test_t_cdf_closed_forms),
        cmocka_unit_test(test_incbeta),          cmocka_unit_test(test_welch_scipy),
        cmocka_unit_test(test_summary_pool),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
