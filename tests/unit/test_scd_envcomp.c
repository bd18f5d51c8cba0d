/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Tests of the environmental compensation model (daemon/lib/scd_envcomp.h) against known
 * answers: a synthetic linear temperature law with normal noise whose coefficients are known,
 * so that the fitted coefficients must lie within their standard errors at the stated rate
 * (normal theory: |b - b_true| < 2 SE in 95.4 % of fits); a scour step (f1 -2 %, MSR -5 %) must
 * stand out of the prediction, a temperature swing inside the training range must not; a
 * temperature outside the training range, stuck and absurd temperatures, the output-only mode
 * and the state round trip; the joint range check (hidden extrapolation) against a dense
 * computation of the leverage. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "daemon/lib/scd_envcomp.h"
#include "daemon/lib/scd_envcomp_state.h" /* the training rows, for the dense leverage */
#include "tests/unit/test_alloc_count.h"
#include "tests/unit/test_scd_decision_rng.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DAY 86400.0
#define DT  1000.0

/* the law: ln f1 = ln 1.4247 + BF1 * T1 + BF2 * T2, ln MSR = ln 0.0949 + BM1 T1 + BM2 T2 (per
 * degC; from bridge-sim modes: deck +8 degC f1 -0.60 %, MSR +8.07 %; pier +8 degC f1 -1.10 %,
 * MSR -4.65 %) */
#define BF1 (log(1.0 - 0.0060) / 8.0)
#define BF2 (log(1.0 - 0.0110) / 8.0)
#define BM1 (log(1.0 + 0.0807) / 8.0)
#define BM2 (log(1.0 - 0.0465) / 8.0)
#define SF  0.003 /* window-mean noise of ln f1 */
#define SM  0.012 /* of ln MSR */

static void params_default(struct scd_envcomp_params *p, unsigned n_nodes)
{
    memset(p, 0, sizeof(*p));
    p->mode = SCD_ENVCOMP_COVARIATES;
    p->n_nodes = n_nodes;
    p->n_tau = 1;
    p->tau_s[0] = 0.0;
    p->dt_s = DT;
    p->train_windows = 87;
    p->min_per_param = 5;
    p->min_span_c = 3.0;
    p->ridge = 0.0;
    p->range_margin_c = 1.0;
    p->range_margin_rel = 0.005;
    p->temp_min_c = -50.0;
    p->temp_max_c = 80.0;
    p->stuck_windows = 12;
    p->stuck_tol_c = 0.005;
    p->refit_windows = 1; /* no daily mean, no learning after the fit: the first model */
}

/* Deck and pier air temperature at window k: the deck swings 6 degC a day, the pier 3 degC
 * three hours later, plus a little independent scatter (the sensors). */
static double shift_c; /* degC added to the daily mean (test_daily_mean_and_learning) */

static void temps_at(struct trng *g, uint64_t k, double *t)
{
    double ph = 2.0 * M_PI * (double)k * DT / DAY;
    t[0] = 10.0 + shift_c + 6.0 * sin(ph) + 0.3 * trng_normal(g);
    t[1] = 10.0 + shift_c + 3.0 * sin(ph - 2.0 * M_PI * 3.0 / 24.0) + 0.3 * trng_normal(g);
    t[2] = t[0] + 0.2 * trng_normal(g);
}

static void window_in(struct trng *g, uint64_t k, double *t, double df, double dm, bool train,
                      struct scd_envcomp_input *in)
{
    temps_at(g, k, t);
    memset(in, 0, sizeof(*in));
    in->seq = k + 1;
    in->temp_c = t;
    in->train = train;
    in->y[0] = log(1.4247) + BF1 * t[0] + BF2 * t[1] + SF * trng_normal(g) + log1p(df);
    in->y[1] = log(0.0949) + BM1 * t[0] + BM2 * t[1] + SM * trng_normal(g) + log1p(dm);
}

/* A new model of p (a failed test if refused), and g seeded with seed. */
static struct scd_envcomp *model_new(const struct scd_envcomp_params *p, struct trng *g,
                                     uint64_t seed)
{
    struct scd_envcomp *e;
    assert_int_equal(scd_envcomp_new(p, &e), 0);
    trng_seed(g, seed);
    return e;
}

static void train(struct scd_envcomp *e, struct trng *g, uint64_t *k)
{
    struct scd_envcomp_output o;
    double t[3];
    struct scd_envcomp_input in;
    for (unsigned i = 0; i < 87; i++, (*k)++) {
        window_in(g, *k, t, 0, 0, true, &in);
        assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
        assert_int_equal(o.fitted_now, i == 86);
        assert_int_equal(o.status, i == 86 ? SCD_ENVCOMP_ST_COMPENSATED : SCD_ENVCOMP_ST_TRAINING);
    }
    assert_true(scd_envcomp_trained(e));
}

/* z of a window: (measured - predicted) / sqrt(sigma^2 + se^2), per quantity. */
static void z_of(const struct scd_envcomp *e, const struct scd_envcomp_input *in,
                 const struct scd_envcomp_output *o, double *z)
{
    for (int q = 0; q < 2; q++) {
        const struct scd_envcomp_fit *f = scd_envcomp_get_fit(e, q);
        double s = sqrt(f->sigma * f->sigma + o->pred_se[q] * o->pred_se[q]);
        z[q] = (in->y[q] - f->ybar - o->pred[q]) / s;
    }
}

static void test_coefficients_within_se(void **state)
{
    (void)state;
    struct scd_envcomp_params p;
    params_default(&p, 2);
    int within = 0, total = 0;
    double r2_min = 1.0;
    for (uint64_t seed = 1; seed <= 200; seed++) {
        struct trng g;
        struct scd_envcomp *e = model_new(&p, &g, seed);
        uint64_t k = 0;
        train(e, &g, &k);
        const double truth[2][2] = {{BF1, BF2}, {BM1, BM2}};
        for (int q = 0; q < 2; q++) {
            const struct scd_envcomp_fit *f = scd_envcomp_get_fit(e, q);
            assert_int_equal(f->p, 2);
            assert_int_equal(f->df, 87 - 3);
            for (unsigned j = 0; j < 2; j++) {
                total++;
                within += fabs(f->b[j] - truth[q][f->feat[j]]) < 2.0 * f->b_se[j];
            }
            /* the residual scatter estimates the noise: chi-square with 84 df, 5 sigma */
            double s = q == 0 ? SF : SM;
            assert_true(fabs(f->sigma / s - 1.0) < 5.0 * sqrt(0.5 / 84));
            if (q == 0 && f->r2 < r2_min)
                r2_min = f->r2;
        }
        scd_envcomp_free(e);
    }
    double frac = (double)within / total;
    print_message("coefficients within 2 SE: %d / %d = %.3f; R^2(f1) >= %.3f\n", within, total,
                  frac, r2_min);
    /* 800 coefficients (correlated in pairs): 95.4 % expected; [0.92, 0.985] is > 4 binomial
     * standard errors wide each side */
    assert_true(frac > 0.92 && frac < 0.985);
    assert_true(r2_min > 0.5);
}

static void test_scour_detected_swing_not(void **state)
{
    (void)state;
    struct scd_envcomp_params p;
    params_default(&p, 3);
    p.n_tau = 3;
    p.tau_s[1] = 3 * 3600.0;
    p.tau_s[2] = 12 * 3600.0;
    p.ridge = 0.01;
    struct trng g;
    struct scd_envcomp *e = model_new(&p, &g, 7);
    uint64_t k = 0;
    train(e, &g, &k);
    const struct scd_envcomp_fit *f = scd_envcomp_get_fit(e, 0);
    assert_int_equal(f->p, 9);
    struct scd_envcomp_input in;
    struct scd_envcomp_output o;
    double t[3], z[2], zmax = 0.0;
    /* a second day of temperature swings: nothing beyond 4 sigma (one-sided tail 3e-5 per
     * window and quantity) */
    for (unsigned i = 0; i < 87; i++, k++) {
        window_in(&g, k, t, 0, 0, false, &in);
        assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
        if (o.status != SCD_ENVCOMP_ST_COMPENSATED)
            continue; /* a sensor scatter outside the 1 degC margin */
        z_of(e, &in, &o, z);
        zmax = fmax(zmax, fmax(fabs(z[0]), fabs(z[1])));
    }
    assert_true(zmax < 4.0);
    /* scour: f1 -2 %, MSR -5 % in the same weather: f 6.7 sigma, MSR 4.2 sigma down */
    int caught_f = 0, caught_m = 0, n = 0;
    for (unsigned i = 0; i < 40; i++, k++) {
        window_in(&g, k, t, -0.02, -0.05, false, &in);
        assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
        if (o.status != SCD_ENVCOMP_ST_COMPENSATED)
            continue;
        z_of(e, &in, &o, z);
        n++;
        caught_f += z[0] < -3.0;
        caught_m += z[1] < -2.0;
    }
    print_message("second day |z| max %.2f; scour windows f z < -3: %d / %d, MSR z < -2: %d\n",
                  zmax, caught_f, n, caught_m);
    assert_true(n >= 30);
    assert_true(caught_f >= n - 1);
    assert_true(caught_m >= n * 3 / 4);
    scd_envcomp_free(e);
}

static void test_outside_range(void **state)
{
    (void)state;
    struct scd_envcomp_params p;
    params_default(&p, 2);
    struct trng g;
    struct scd_envcomp *e = model_new(&p, &g, 3);
    uint64_t k = 0;
    train(e, &g, &k);
    const struct scd_envcomp_fit *f = scd_envcomp_get_fit(e, 0);
    double t[3] = {f->xmax[0] + 2.0, 10.0, 0};
    struct scd_envcomp_input in = {.seq = ++k, .temp_c = t};
    struct scd_envcomp_output o;
    assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
    assert_int_equal(o.status, SCD_ENVCOMP_ST_OUTSIDE_RANGE);
    assert_int_equal(o.outside_feature, f->feat[0]);
    /* within the margin: a prediction */
    t[0] = f->xmax[0] + 0.5;
    in.seq = ++k;
    assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
    assert_int_equal(o.status, SCD_ENVCOMP_ST_COMPENSATED);
    scd_envcomp_free(e);
}

/* The leverage z^T (Z^T Z + lambda I)^-1 z by a second implementation: the training rows'
 * features of the fit centred and scaled here, the normal matrix formed densely and solved by
 * Gaussian elimination with partial pivoting. */
static double dense_leverage(const struct scd_envcomp *e, const double *x)
{
    const struct scd_envcomp_fit *f = scd_envcomp_get_fit(e, 0);
    unsigned p = f->p, n = e->n_rows;
    double m[SCD_ENVCOMP_MAX_X][SCD_ENVCOMP_MAX_X + 1] = {{0}};
    double mean[SCD_ENVCOMP_MAX_X], sd[SCD_ENVCOMP_MAX_X], z[SCD_ENVCOMP_MAX_X];
    for (unsigned j = 0; j < p; j++) {
        double s = 0.0, ss = 0.0;
        for (unsigned r = 0; r < n; r++)
            s += e->rows[r].x[f->feat[j]];
        mean[j] = s / n;
        for (unsigned r = 0; r < n; r++)
            ss += pow(e->rows[r].x[f->feat[j]] - mean[j], 2);
        sd[j] = sqrt(ss / (n - 1));
        z[j] = (x[f->feat[j]] - mean[j]) / sd[j];
    }
    for (unsigned i = 0; i < p; i++) {
        for (unsigned j = 0; j < p; j++) {
            double s = 0.0;
            for (unsigned r = 0; r < n; r++)
                s += (e->rows[r].x[f->feat[i]] - mean[i]) / sd[i] *
                     ((e->rows[r].x[f->feat[j]] - mean[j]) / sd[j]);
            m[i][j] = s + (i == j ? e->p.ridge * n : 0.0);
        }
        m[i][p] = z[i];
    }
    for (unsigned c = 0; c < p; c++) {
        unsigned piv = c;
        for (unsigned r = c + 1; r < p; r++)
            if (fabs(m[r][c]) > fabs(m[piv][c]))
                piv = r;
        for (unsigned k = 0; k <= p; k++) {
            double t = m[c][k];
            m[c][k] = m[piv][k];
            m[piv][k] = t;
        }
        for (unsigned r = c + 1; r < p; r++) {
            double a = m[r][c] / m[c][c];
            for (unsigned k = c; k <= p; k++)
                m[r][k] -= a * m[c][k];
        }
    }
    double u[SCD_ENVCOMP_MAX_X], h = 0.0;
    for (unsigned c = p; c-- > 0;) {
        double s = m[c][p];
        for (unsigned k = c + 1; k < p; k++)
            s -= m[c][k] * u[k];
        u[c] = s / m[c][c];
        h += z[c] * u[c];
    }
    return h;
}

/* One node, filters of 0, 3, 12 h, 48 h of training on a pure daily sinusoid (10 +- A degC,
 * filters in steady state): the three features are collinear in training (an ellipse in a
 * plane). A later change of the daily mean by A (the temperature held at 10 + A until the
 * filters settle) puts every feature within its training range (the margin is A: the raw one
 * at its maximum, the 3 h and 12 h ones, whose cycles are A / 1.18 and A / 3.30, within the
 * margin) but the combination (all three equal) off the plane: flagged by the joint check
 * only. The continued sinusoid, and its mean, are inside the training cloud: not flagged. */
static void test_joint_range(void **state)
{
    (void)state;
    const double A = 5.0;
    const unsigned NTR = 173; /* 48 h of 1000 s */
    struct scd_envcomp_params p;
    params_default(&p, 1);
    p.n_tau = 3;
    p.tau_s[1] = 3 * 3600.0;
    p.tau_s[2] = 12 * 3600.0;
    p.train_windows = NTR;
    p.ridge = 0.01;
    p.range_margin_c = A;
    p.stuck_tol_c = 0.0;
    p.max_leverage_ratio = 30.0;
    struct scd_envcomp *e;
    assert_int_equal(scd_envcomp_new(&p, &e), 0);
    struct trng g;
    trng_seed(&g, 21);
    struct scd_envcomp_input in;
    struct scd_envcomp_output o;
    double t[1];
    uint64_t k = 0;
    for (; k < 5 * 87 + NTR; k++) { /* 5 days to settle the filters, then the training */
        t[0] = 10.0 + A * sin(2.0 * M_PI * (double)k * DT / DAY);
        memset(&in, 0, sizeof(in));
        in.seq = k + 1;
        in.temp_c = t;
        in.train = k >= 5 * 87;
        in.y[0] = log(1.4247) + BF1 * t[0] + SF * trng_normal(&g);
        in.y[1] = log(0.0949) + BM1 * t[0] + SM * trng_normal(&g);
        assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
    }
    assert_true(scd_envcomp_trained(e));
    const struct scd_envcomp_fit *f = scd_envcomp_get_fit(e, 0);
    assert_int_equal(f->p, 3);
    /* the largest training leverage against the dense computation; about 2 / N (a centred
     * ellipse: the leverages of a ring of N points in a plane sum to 2) */
    double hmax = 0.0;
    for (unsigned r = 0; r < e->n_rows; r++)
        hmax = fmax(hmax, dense_leverage(e, e->rows[r].x));
    assert_true(fabs(f->lev_max - hmax) <= 1e-9 * hmax);
    assert_true(hmax > 1.0 / NTR && hmax < 4.0 / NTR);
    /* the next day of the same cycle: inside the cloud */
    double hday = 0.0;
    for (unsigned i = 0; i < 87; i++, k++) {
        t[0] = 10.0 + A * sin(2.0 * M_PI * (double)k * DT / DAY);
        memset(&in, 0, sizeof(in));
        in.seq = k + 1;
        in.temp_c = t;
        assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
        assert_int_equal(o.status, SCD_ENVCOMP_ST_COMPENSATED);
        assert_true(o.leverage_max == f->lev_max);
        double hd = dense_leverage(e, e->filt[0]);
        assert_true(fabs(o.leverage - hd) <= 1e-9 * fmax(hd, 1e-3));
        hday = fmax(hday, o.leverage);
    }
    assert_true(hday <= 1.1 * hmax);
    /* the daily mean moves by A: each feature within its range, the combination not */
    for (unsigned i = 0; i < 5 * 87; i++, k++) {
        t[0] = 10.0 + A + ((k & 1) ? 0.001 : -0.001);
        memset(&in, 0, sizeof(in));
        in.seq = k + 1;
        in.temp_c = t;
        assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
    }
    for (unsigned j = 0; j < 3; j++) {
        assert_true(e->filt[0][j] > f->xmin[j] - A && e->filt[0][j] < f->xmax[j] + A);
        assert_true(fabs(e->filt[0][j] - (10.0 + A)) < 0.01);
    }
    assert_true(e->filt[0][2] > f->xmax[2] + 0.5 * A); /* the 12 h one: far off its cycle */
    assert_int_equal(o.status, SCD_ENVCOMP_ST_OUTSIDE_RANGE);
    assert_int_equal(o.outside_feature, SCD_ENVCOMP_FEATURE_JOINT);
    double hd = dense_leverage(e, e->filt[0]);
    assert_true(fabs(o.leverage - hd) <= 1e-9 * hd);
    assert_true(o.leverage > 30.0 * hmax);
    print_message("joint range: training leverage max %.4f (2 / N = %.4f), next day %.4f, mean "
                  "shifted by %g degC %.3f (x %.0f)\n",
                  hmax, 2.0 / NTR, hday, A, o.leverage, o.leverage / hmax);
    /* without the joint check the per-feature check lets it through (the hidden
     * extrapolation), and the same with the mean of the cycle, which is inside */
    p.max_leverage_ratio = 0.0;
    assert_int_equal(scd_envcomp_set_params(e, &p), 0);
    in.seq = ++k;
    assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
    assert_int_equal(o.status, SCD_ENVCOMP_ST_COMPENSATED);
    p.max_leverage_ratio = 30.0;
    assert_int_equal(scd_envcomp_set_params(e, &p), 0);
    assert_true(scd_envcomp_trained(e));
    for (unsigned i = 0; i < 5 * 87; i++, k++) {
        t[0] = 10.0 + ((k & 1) ? 0.001 : -0.001);
        in.seq = k + 1;
        assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
    }
    assert_int_equal(o.status, SCD_ENVCOMP_ST_COMPENSATED);
    assert_true(o.leverage < 0.01 * hmax);
    scd_envcomp_free(e);
}

static void test_stuck_and_absurd(void **state)
{
    (void)state;
    struct scd_envcomp_params p;
    params_default(&p, 3);
    struct trng g;
    struct scd_envcomp *e = model_new(&p, &g, 11);
    struct scd_envcomp_input in;
    struct scd_envcomp_output o;
    double t[3];
    /* S3 stuck at 12.34 degC all through training: flagged, never used */
    for (uint64_t k = 0; k < 87; k++) {
        window_in(&g, k, t, 0, 0, true, &in);
        t[2] = 12.34;
        assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
        assert_int_equal(scd_envcomp_node_flags(e, 2),
                         k + 1 >= p.stuck_windows ? SCD_ENVCOMP_NODE_STUCK : 0u);
    }
    assert_true(scd_envcomp_trained(e));
    assert_true(scd_envcomp_node_used(e, 0));
    assert_true(scd_envcomp_node_used(e, 1));
    assert_false(scd_envcomp_node_used(e, 2));
    assert_int_equal(scd_envcomp_get_fit(e, 0)->p, 2);
    /* S1 reads 200 degC: absurd, dropped, the model refitted on S2 alone */
    window_in(&g, 87, t, 0, 0, false, &in);
    t[0] = 200.0;
    t[2] = 12.34;
    assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
    assert_int_equal(scd_envcomp_node_flags(e, 0), SCD_ENVCOMP_NODE_ABSURD);
    assert_false(scd_envcomp_node_used(e, 0));
    assert_true(scd_envcomp_node_used(e, 1));
    assert_true(o.fitted_now);
    assert_int_equal(o.status, SCD_ENVCOMP_ST_COMPENSATED);
    char *h = scd_envcomp_health_json(e);
    assert_non_null(h);
    assert_non_null(strstr(h, "{\"node\":\"s1\",\"flags\":[\"absurd\"],\"used\":false}"));
    assert_non_null(strstr(h, "{\"node\":\"s3\",\"flags\":[\"stuck\"],\"used\":false}"));
    free(h);
    /* S2 missing too: no input left */
    t[1] = NAN;
    in.seq = 89;
    assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
    assert_int_equal(o.status, SCD_ENVCOMP_ST_NO_INPUT);
    /* S1 back: the full model again (S1 and S2) */
    window_in(&g, 89, t, 0, 0, false, &in);
    t[2] = 12.34;
    assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
    assert_int_equal(o.status, SCD_ENVCOMP_ST_COMPENSATED);
    assert_true(scd_envcomp_node_used(e, 0));
    scd_envcomp_free(e);
}

static void test_no_span_no_model(void **state)
{
    (void)state;
    /* still air: every node constant (hence stuck), covariates never train; auto without
     * f2/f3 neither */
    struct scd_envcomp_params p;
    params_default(&p, 3);
    p.mode = SCD_ENVCOMP_AUTO;
    struct scd_envcomp *e;
    assert_int_equal(scd_envcomp_new(&p, &e), 0);
    double t[3] = {10, 10, 10};
    struct scd_envcomp_output o;
    for (uint64_t k = 0; k < 200; k++) {
        struct scd_envcomp_input in = {.seq = k + 1, .temp_c = t, .train = true, .y = {0.3, -2.3}};
        assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
        assert_int_equal(o.status, SCD_ENVCOMP_ST_TRAINING);
    }
    assert_false(scd_envcomp_trained(e));
    assert_int_equal(scd_envcomp_node_flags(e, 1), SCD_ENVCOMP_NODE_STUCK);
    /* bounded: the newest max(train_windows, min_per_param * (3 features + 1)) windows */
    assert_int_equal(scd_envcomp_n_train(e), 87);
    scd_envcomp_free(e);
}

static void test_output_only(void **state)
{
    (void)state;
    /* f2, f3 follow the deck (bridge-sim modes: deck +8 degC: f2 -3.99 %, f3 -4.01 %), f1 and
     * MSR follow the deck too (pier held at 10 degC): the model must learn f1 and MSR from f2,
     * f3 alone */
    struct scd_envcomp_params p;
    params_default(&p, 0);
    p.mode = SCD_ENVCOMP_AUTO;
    p.ridge = 0.01;
    struct trng g;
    struct scd_envcomp *e = model_new(&p, &g, 5);
    struct scd_envcomp_output o;
    double zmax = 0.0;
    int caught = 0;
    for (uint64_t k = 0; k < 87 + 87 + 20; k++) {
        double td = 6.0 * sin(2.0 * M_PI * (double)k * DT / DAY);
        bool scour = k >= 174;
        struct scd_envcomp_input in = {.seq = k + 1, .train = k < 87};
        in.f2_hz = 5.6043 * exp(log(1 - 0.0399) / 8 * td + 0.001 * trng_normal(&g));
        in.f3_hz = 7.6969 * exp(log(1 - 0.0401) / 8 * td + 0.001 * trng_normal(&g));
        in.y[0] = log(1.4247) + BF1 * td + SF * trng_normal(&g) + (scour ? log(0.98) : 0);
        in.y[1] = log(0.0949) + BM1 * td + SM * trng_normal(&g) + (scour ? log(0.95) : 0);
        assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
        if (k < 86) {
            assert_int_equal(o.status, SCD_ENVCOMP_ST_TRAINING);
            continue;
        }
        assert_int_equal(o.mode, SCD_ENVCOMP_OUTPUT_ONLY);
        if (o.status != SCD_ENVCOMP_ST_COMPENSATED)
            continue;
        double z[2];
        z_of(e, &in, &o, z);
        if (!scour)
            zmax = fmax(zmax, fmax(fabs(z[0]), fabs(z[1])));
        else
            caught += z[0] < -3.0 && z[1] < -2.0;
    }
    const struct scd_envcomp_fit *f = scd_envcomp_get_fit(e, 1);
    print_message("output-only: MSR R^2 %.3f, healthy |z| max %.2f, scour caught %d / 20\n", f->r2,
                  zmax, caught);
    assert_true(f->r2 > 0.9);
    assert_true(zmax < 4.0);
    assert_true(caught >= 14);
    scd_envcomp_free(e);
}

static void test_state_round_trip(void **state)
{
    (void)state;
    struct scd_envcomp_params p;
    params_default(&p, 3);
    p.n_tau = 2;
    p.tau_s[1] = 3 * 3600.0;
    p.ridge = 0.01;
    struct scd_envcomp *a, *b;
    assert_int_equal(scd_envcomp_new(&p, &a), 0);
    assert_int_equal(scd_envcomp_new(&p, &b), 0);
    struct trng g;
    trng_seed(&g, 9);
    struct scd_envcomp_input in;
    struct scd_envcomp_output oa, ob;
    double t[3];
    for (int phase = 0; phase < 2; phase++) { /* half-way through training, then trained */
        for (uint64_t k = (uint64_t)phase * 50; k < (uint64_t)(phase ? 120 : 50); k++) {
            window_in(&g, k, t, 0, 0, true, &in);
            assert_int_equal(scd_envcomp_execute(a, &in, &oa), 0);
        }
        char *ja = scd_envcomp_to_json(a);
        assert_non_null(ja);
        assert_int_equal(scd_envcomp_from_json(b, ja), 0);
        char *jb = scd_envcomp_to_json(b);
        assert_string_equal(ja, jb);
        free(jb);
        /* corrupt documents leave b as it was */
        char *bad = strdup(ja);
        char *v = strstr(bad, "\"version\":2");
        assert_non_null(v);
        v[10] = '3';
        assert_int_equal(scd_envcomp_from_json(b, bad), -EINVAL);
        assert_int_equal(scd_envcomp_from_json(b, "{}"), -EINVAL);
        assert_int_equal(scd_envcomp_from_json(b, "[1,2"), -EINVAL);
        jb = scd_envcomp_to_json(b);
        assert_string_equal(ja, jb);
        free(jb);
        free(bad);
        free(ja);
    }
    assert_true(scd_envcomp_trained(b));
    window_in(&g, 120, t, 0, 0, false, &in);
    assert_int_equal(scd_envcomp_execute(a, &in, &oa), 0);
    assert_int_equal(scd_envcomp_execute(b, &in, &ob), 0);
    assert_int_equal(oa.status, SCD_ENVCOMP_ST_COMPENSATED);
    assert_memory_equal(oa.pred, ob.pred, sizeof(oa.pred));
    assert_memory_equal(oa.pred_se, ob.pred_se, sizeof(oa.pred_se));
    /* the joint check's numbers are refitted from the rows */
    assert_true(scd_envcomp_get_fit(a, 0)->lev_max > 0.0);
    assert_true(scd_envcomp_get_fit(a, 0)->lev_max == scd_envcomp_get_fit(b, 0)->lev_max);
    assert_true(oa.leverage == ob.leverage);
    /* a rebaseline retrains */
    scd_envcomp_reset(b);
    assert_false(scd_envcomp_trained(b));
    assert_int_equal(scd_envcomp_n_train(b), 0);
    scd_envcomp_free(a);
    scd_envcomp_free(b);
}

/* scd_envcomp_execute never allocates: training, the fit, predictions, the refit after a node
 * went bad (the LAPACK workspace is sized in _new). */
static void test_no_allocation(void **state)
{
    (void)state;
    if (!COUNT_ALLOC)
        skip();
    struct scd_envcomp_params p;
    params_default(&p, 3);
    p.n_tau = 3;
    p.tau_s[1] = 3 * 3600.0;
    p.tau_s[2] = 12 * 3600.0;
    p.ridge = 0.01;
    struct trng g;
    struct scd_envcomp *e = model_new(&p, &g, 13);
    struct scd_envcomp_input in;
    struct scd_envcomp_output o;
    double t[3];
    /* one fit before counting: a BLAS may set up its buffers once per process */
    struct scd_envcomp *warm;
    assert_int_equal(scd_envcomp_new(&p, &warm), 0);
    for (uint64_t k = 0; k < 87; k++) {
        window_in(&g, k, t, 0, 0, true, &in);
        assert_int_equal(scd_envcomp_execute(warm, &in, &o), 0);
    }
    scd_envcomp_free(warm);
    unsigned long n0 = n_alloc;
    for (uint64_t k = 0; k < 120; k++) {
        window_in(&g, k, t, 0, 0, k < 87, &in);
        if (k >= 100)
            t[0] = 500.0; /* absurd: the refit without S1 */
        assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
    }
    unsigned long n1 = n_alloc;
    assert_true(scd_envcomp_trained(e));
    assert_false(scd_envcomp_node_used(e, 0));
    assert_int_equal(o.status, SCD_ENVCOMP_ST_COMPENSATED);
    assert_int_equal(n1 - n0, 0);
    scd_envcomp_free(e);
}

static void test_params_check(void **state)
{
    (void)state;
    struct scd_envcomp_params p;
    params_default(&p, 3);
    assert_int_equal(scd_envcomp_params_check(&p), 0);
    struct scd_envcomp_params q = p;
    q.n_tau = 0;
    assert_int_equal(scd_envcomp_params_check(&q), -EINVAL);
    q = p;
    q.temp_min_c = q.temp_max_c;
    assert_int_equal(scd_envcomp_params_check(&q), -EINVAL);
    q = p;
    q.train_windows = SCD_ENVCOMP_MAX_TRAIN + 1;
    assert_int_equal(scd_envcomp_params_check(&q), -EINVAL);
    q = p;
    q.max_leverage_ratio = -1;
    assert_int_equal(scd_envcomp_params_check(&q), -EINVAL);
    q.max_leverage_ratio = INFINITY;
    assert_int_equal(scd_envcomp_params_check(&q), -EINVAL);
    q = p;
    q.tau_s[0] = -1;
    assert_int_equal(scd_envcomp_params_check(&q), -EINVAL);
    struct scd_envcomp *e = NULL;
    assert_int_equal(scd_envcomp_new(&q, &e), -EINVAL);
    assert_null(e);
}

/* Daily-mean range check and learning after the first fit. The law is linear in the
 * temperatures (the response to the daily mean is the cycle's), trained on one day at a mean
 * of 10 degC; then the daily mean steps to 15 degC for three days.
 * - A: daily mean checked, no learning: once a day at the new mean has been seen, every
 *   window is outside the range, by the daily mean where its own temperatures are inside;
 * - B: the same data with no daily-mean check: those windows are compensated (the check is
 *   what refuses them);
 * - C: learning of the windows outside the range, healthy: after a refit (one a day) the
 *   windows are compensated again, and the law being linear the prediction holds (|z| < 4.5,
 *   the largest of ~170 normal deviates stays below 4.5 with probability 0.999);
 * - D: the same but the caller says "not healthy": nothing is learnt;
 * - C's state round-trips with rows waiting for the refit. */
static void test_daily_mean_and_learning(void **state)
{
    (void)state;
    struct scd_envcomp_params p;
    params_default(&p, 2);
    p.mean_windows = 87;
    p.refit_windows = 87;
    struct scd_envcomp_params pb = p, pc = p;
    pb.mean_windows = 0;
    pc.learn_outside = true;
    struct trng ga, gb, gc, gd;
    struct scd_envcomp *a = model_new(&p, &ga, 5), *b = model_new(&pb, &gb, 5);
    struct scd_envcomp *c = model_new(&pc, &gc, 5), *d = model_new(&pc, &gd, 5);
    uint64_t ka = 0, kb = 0, kc = 0, kd = 0;
    shift_c = 0.0;
    train(a, &ga, &ka);
    train(b, &gb, &kb);
    train(c, &gc, &kc);
    train(d, &gd, &kd);
    const struct scd_envcomp_fit *fa = scd_envcomp_get_fit(a, 0);
    assert_true(isfinite(fa->mmin[0]) && fa->mmin[0] > 9.0 && fa->mmax[0] < 11.0);
    assert_true(isnan(fa->mmin[SCD_ENVCOMP_SIG_F2]));
    assert_true(isnan(scd_envcomp_get_fit(b, 0)->mmin[0]));
    unsigned mean_out = 0, b_comp = 0, refits = 0, c_late_comp = 0, late = 0;
    bool rt_done = false;
    double zmax = 0.0;
    shift_c = 5.0;
    for (unsigned i = 0; i < 3 * 87; i++) {
        struct scd_envcomp_input in[4];
        struct scd_envcomp_output o[4];
        double t[4][3];
        window_in(&ga, ka++, t[0], 0, 0, true, &in[0]);
        window_in(&gb, kb++, t[1], 0, 0, true, &in[1]);
        window_in(&gc, kc++, t[2], 0, 0, true, &in[2]);
        window_in(&gd, kd++, t[3], 0, 0, true, &in[3]);
        assert_int_equal(scd_envcomp_execute(a, &in[0], &o[0]), 0);
        assert_int_equal(scd_envcomp_execute(b, &in[1], &o[1]), 0);
        assert_int_equal(scd_envcomp_execute(c, &in[2], &o[2]), 0);
        assert_int_equal(scd_envcomp_execute(d, &in[3], &o[3]), 0);
        assert_int_equal(scd_envcomp_learn(a, true), 0); /* learn_outside off, no period */
        int lc = scd_envcomp_learn(c, true);
        assert_int_equal(scd_envcomp_learn(d, false), 0);
        refits += lc == 2;
        if (i >= 87) { /* a day at the new mean seen */
            assert_int_equal(o[0].status, SCD_ENVCOMP_ST_OUTSIDE_RANGE);
            if (o[0].outside_feature <= SCD_ENVCOMP_FEATURE_MEAN(0)) {
                mean_out++;
                b_comp += o[1].status == SCD_ENVCOMP_ST_COMPENSATED;
            }
            assert_int_equal(o[3].status, SCD_ENVCOMP_ST_OUTSIDE_RANGE);
        }
        if (i >= 2 * 87) {
            late++;
            if (o[2].status == SCD_ENVCOMP_ST_COMPENSATED) {
                c_late_comp++;
                double z[2];
                z_of(c, &in[2], &o[2], z);
                zmax = fmax(zmax, fmax(fabs(z[0]), fabs(z[1])));
            }
        }
        if (!rt_done && i >= 40 && scd_envcomp_n_fit(c) < scd_envcomp_n_train(c)) {
            /* C's state, rows waiting for the refit, round-trips */
            rt_done = true;
            char *j1 = scd_envcomp_to_json(c);
            struct scd_envcomp *c2;
            assert_int_equal(scd_envcomp_new(&pc, &c2), 0);
            assert_int_equal(scd_envcomp_from_json(c2, j1), 0);
            char *j2 = scd_envcomp_to_json(c2);
            assert_string_equal(j1, j2);
            assert_int_equal(scd_envcomp_n_fit(c2), scd_envcomp_n_fit(c));
            free(j1);
            free(j2);
            scd_envcomp_free(c2);
        }
    }
    char name[32];
    scd_envcomp_feature_name(a, SCD_ENVCOMP_FEATURE_MEAN(1), name, sizeof(name));
    print_message("daily mean: %u of %u windows refused by it (name %s), all compensated "
                  "without the check: %u; learning: %u refits, last day %u / %u compensated, "
                  "|z| max %.2f; rows %u (model %u), not learnt %u\n",
                  mean_out, 2 * 87, name, b_comp, refits, c_late_comp, late, zmax,
                  scd_envcomp_n_train(c), scd_envcomp_n_fit(c), scd_envcomp_n_train(d));
    assert_string_equal(name, "s2_mean24.2h");
    assert_true(rt_done);
    assert_true(mean_out >= 40);
    assert_int_equal(b_comp, mean_out);
    assert_true(refits >= 1);
    assert_int_equal(c_late_comp, late);
    assert_true(zmax < 4.5);
    assert_int_equal(scd_envcomp_n_train(d), 87);
    assert_true(scd_envcomp_n_train(c) > 87);
    shift_c = 0.0;
    scd_envcomp_free(a);
    scd_envcomp_free(b);
    scd_envcomp_free(c);
    scd_envcomp_free(d);
}

/* The learning period: windows inside the range are learnt while it lasts, not after. */
static void test_learning_period(void **state)
{
    (void)state;
    struct scd_envcomp_params p;
    params_default(&p, 2);
    p.learn_windows = 87 + 40;
    p.refit_windows = 20;
    struct trng g;
    struct scd_envcomp *e = model_new(&p, &g, 8);
    uint64_t k = 0;
    train(e, &g, &k);
    unsigned added = 0, refits = 0;
    for (unsigned i = 0; i < 87; i++) {
        struct scd_envcomp_input in;
        struct scd_envcomp_output o;
        double t[3];
        window_in(&g, k++, t, 0, 0, true, &in);
        assert_int_equal(scd_envcomp_execute(e, &in, &o), 0);
        int r = scd_envcomp_learn(e, true);
        assert_int_equal(scd_envcomp_learn(e, true), 0); /* once per execute */
        added += r >= 1;
        refits += r == 2;
        assert_int_equal(r >= 1, in.seq - 1 < 87 + 40);
    }
    assert_int_equal(added, 40);
    assert_int_equal(refits, 2);
    assert_int_equal(scd_envcomp_n_train(e), 127);
    assert_int_equal(scd_envcomp_n_fit(e), 87 + 40);
    scd_envcomp_free(e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_coefficients_within_se),
        cmocka_unit_test(test_scour_detected_swing_not),
        cmocka_unit_test(test_outside_range),
        cmocka_unit_test(test_joint_range),
        cmocka_unit_test(test_stuck_and_absurd),
        cmocka_unit_test(test_no_span_no_model),
        cmocka_unit_test(test_output_only),
        cmocka_unit_test(test_state_round_trip),
        cmocka_unit_test(test_daily_mean_and_learning),
        cmocka_unit_test(test_learning_period),
        cmocka_unit_test(test_params_check),
        cmocka_unit_test(test_no_allocation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
