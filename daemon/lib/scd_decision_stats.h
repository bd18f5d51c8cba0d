/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_decision_stats: the statistics under the decision engine (scd_decision.h).
 *
 * Sample summaries that pool exactly, the regularised incomplete beta function, the Student-t
 * distribution (CDF and quantile) and the two-sample Welch t-test. Pure functions, no
 * allocation; written here (not taken from dsp/) so that the decision engine depends on nothing
 * of ours.
 */
#ifndef SCD_DECISION_STATS_H
#define SCD_DECISION_STATS_H

#include <stddef.h>

/* Summary of a sample: n values, their mean and M2 = sum of squared deviations from the mean.
 * Sample variance = M2 / (n - 1). */
struct scd_decision_summary {
    size_t n;
    double mean;
    double m2;
};

/* Summary of x[0..n-1] (two passes). n = 0 gives {0, 0, 0}. */
void scd_decision_summary_of(const double *x, size_t n, struct scd_decision_summary *ret);

/* acc <- summary of the union of the samples acc and add (Chan, Golub & LeVeque pairwise
 * update: exact in exact arithmetic). */
void scd_decision_summary_pool(struct scd_decision_summary *acc,
                               const struct scd_decision_summary *add);

/* Sample variance M2/(n-1); 0 when n < 2. */
double scd_decision_summary_var(const struct scd_decision_summary *s);

/* Regularised incomplete beta function I_x(a, b) for a, b > 0, 0 <= x <= 1, by the continued
 * fraction (modified Lentz), using the symmetry I_x(a,b) = 1 - I_{1-x}(b,a) where it converges
 * faster. Relative accuracy ~1e-14. NAN on bad arguments. */
double scd_decision_incbeta(double a, double b, double x);

/* Student-t CDF P(T <= t) with df > 0 degrees of freedom (df need not be an integer). */
double scd_decision_t_cdf(double t, double df);

/* Two-sided tail P(|T| >= |t|) = I_{df/(df+t^2)}(df/2, 1/2), accurate for tiny p. */
double scd_decision_t_two_sided_p(double t, double df);

/* Quantile: the t with t_cdf(t, df) = p, 0 < p < 1 (bisection to ~1e-12 relative). NAN on bad
 * arguments. */
double scd_decision_t_quantile(double p, double df);

/* Welch's two-sample t-test of mean(b) - mean(a). Requires a->n >= 2 and b->n >= 2 (else
 * -EINVAL). t = (m_b - m_a) / sqrt(v_a/n_a + v_b/n_b); df by Welch-Satterthwaite; p two-sided.
 * When both variances are zero: t = 0, p = 1 for equal means, else t = +-DBL_MAX, p = 0, and df
 * = n_a + n_b - 2. */
int scd_decision_welch(const struct scd_decision_summary *a, const struct scd_decision_summary *b,
                       double *ret_t, double *ret_df, double *ret_p);

#endif
