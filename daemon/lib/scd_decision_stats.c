/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_decision_stats: summaries, incomplete beta, Student-t, Welch test (see the header). */
#include "daemon/lib/scd_decision_stats.h"

#include <errno.h>
#include <float.h>
#include <math.h>

void scd_decision_summary_of(const double *x, size_t n, struct scd_decision_summary *ret)
{
    double sum = 0.0, m2 = 0.0;
    for (size_t i = 0; i < n; i++)
        sum += x[i];
    double mean = n > 0 ? sum / (double)n : 0.0;
    for (size_t i = 0; i < n; i++)
        m2 += (x[i] - mean) * (x[i] - mean);
    ret->n = n;
    ret->mean = mean;
    ret->m2 = m2;
}

void scd_decision_summary_pool(struct scd_decision_summary *acc,
                               const struct scd_decision_summary *add)
{
    if (add->n == 0)
        return;
    if (acc->n == 0) {
        *acc = *add;
        return;
    }
    double na = (double)acc->n, nb = (double)add->n, n = na + nb;
    double delta = add->mean - acc->mean;
    acc->mean += delta * nb / n;
    acc->m2 += add->m2 + delta * delta * na * nb / n;
    acc->n += add->n;
}

double scd_decision_summary_var(const struct scd_decision_summary *s)
{
    return s->n >= 2 ? s->m2 / (double)(s->n - 1) : 0.0;
}

#define LENTZ_TINY 1e-300

/* One coefficient aa of a continued fraction by the modified Lentz method: d = 1 / (1 + aa d),
 * c = 1 + aa / c, each kept off zero; returns the factor d c of the value. */
static double lentz_step(double aa, double *c, double *d)
{
    *d = 1.0 + aa * *d;
    if (fabs(*d) < LENTZ_TINY)
        *d = LENTZ_TINY;
    *c = 1.0 + aa / *c;
    if (fabs(*c) < LENTZ_TINY)
        *c = LENTZ_TINY;
    *d = 1.0 / *d;
    return *d * *c;
}

/* Continued fraction for I_x(a,b) (converges fast for x < (a+1)/(a+b+2)); the even and odd
 * coefficients of the expansion, evaluated by the modified Lentz method. */
static double betacf(double a, double b, double x)
{
    const double tiny = LENTZ_TINY, eps = 1e-15;
    double qab = a + b, qap = a + 1.0, qam = a - 1.0;
    double c = 1.0, d = 1.0 - qab * x / qap;
    if (fabs(d) < tiny)
        d = tiny;
    d = 1.0 / d;
    double h = d;
    for (int m = 1; m <= 1000; m++) {
        double m2 = 2.0 * m;
        double aa = m * (b - m) * x / ((qam + m2) * (a + m2)); /* d_{2m} */
        h *= lentz_step(aa, &c, &d);
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)); /* d_{2m+1} */
        double del = lentz_step(aa, &c, &d);
        h *= del;
        if (fabs(del - 1.0) < eps)
            break;
    }
    return h;
}

/* I_x(a,b) with y = 1 - x given separately (so that callers keep precision near x = 1). */
static double incbeta_xy(double a, double b, double x, double y)
{
    if (x <= 0.0)
        return 0.0;
    if (y <= 0.0)
        return 1.0;
    /* x^a y^b / (a B(a,b)), in logs */
    double lfront = lgamma(a + b) - lgamma(a) - lgamma(b) + a * log(x) + b * log(y);
    if (x < (a + 1.0) / (a + b + 2.0))
        return exp(lfront) * betacf(a, b, x) / a;
    return 1.0 - exp(lfront) * betacf(b, a, y) / b;
}

double scd_decision_incbeta(double a, double b, double x)
{
    if (!(a > 0.0) || !(b > 0.0) || !(x >= 0.0) || !(x <= 1.0) || !isfinite(a) || !isfinite(b))
        return NAN;
    return incbeta_xy(a, b, x, 1.0 - x);
}

double scd_decision_t_two_sided_p(double t, double df)
{
    if (!(df > 0.0) || isnan(t))
        return NAN;
    if (isinf(t))
        return 0.0;
    double t2 = t * t;
    /* x = df/(df+t^2), 1 - x = t^2/(df+t^2), both computed without cancellation */
    return incbeta_xy(0.5 * df, 0.5, df / (df + t2), t2 / (df + t2));
}

double scd_decision_t_cdf(double t, double df)
{
    double tail = 0.5 * scd_decision_t_two_sided_p(t, df);
    if (isnan(tail))
        return NAN;
    return t > 0.0 ? 1.0 - tail : tail;
}

double scd_decision_t_quantile(double p, double df)
{
    if (!(p > 0.0) || !(p < 1.0) || !(df > 0.0))
        return NAN;
    if (p == 0.5)
        return 0.0;
    /* Solve in the upper half (symmetry); bracket [0, hi] by doubling, then bisect. */
    double q = p > 0.5 ? p : 1.0 - p;
    double lo = 0.0, hi = 1.0;
    while (scd_decision_t_cdf(hi, df) < q && hi < 1e300)
        hi *= 2.0;
    for (int i = 0; i < 200 && hi - lo > 1e-13 * hi; i++) {
        double mid = 0.5 * (lo + hi);
        if (scd_decision_t_cdf(mid, df) < q)
            lo = mid;
        else
            hi = mid;
    }
    double t = 0.5 * (lo + hi);
    return p > 0.5 ? t : -t;
}

int scd_decision_welch(const struct scd_decision_summary *a, const struct scd_decision_summary *b,
                       double *ret_t, double *ret_df, double *ret_p)
{
    if (a->n < 2 || b->n < 2)
        return -EINVAL;
    double na = (double)a->n, nb = (double)b->n;
    double ua = scd_decision_summary_var(a) / na, ub = scd_decision_summary_var(b) / nb;
    double d = b->mean - a->mean;
    double se2 = ua + ub;
    if (!(se2 > 0.0)) {
        *ret_df = na + nb - 2.0;
        if (d == 0.0) {
            *ret_t = 0.0;
            *ret_p = 1.0;
        } else {
            *ret_t = copysign(DBL_MAX, d);
            *ret_p = 0.0;
        }
        return 0;
    }
    double t = d / sqrt(se2);
    double df = se2 * se2 / (ua * ua / (na - 1.0) + ub * ub / (nb - 1.0));
    if (!isfinite(df) || !(df > 0.0))
        df = na + nb - 2.0; /* squares underflowed (variances < ~1e-154): pooled df */
    *ret_t = t;
    *ret_df = df;
    *ret_p = scd_decision_t_two_sided_p(t, df);
    return 0;
}
