/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Test-only helpers for the dsp unit tests: a seeded Gaussian generator and an exact
 * discretisation of an n-DOF linear system  M x'' + C x' + K x = f(t)  under white noise.
 *
 * The force is zero-order-hold white noise (independent per DOF, unit variance per sample).
 * With s = [x; v], A = [[0, I], [-M^-1 K, -M^-1 C]], B = [0; M^-1], the ZOH step is exact:
 * expm([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]] (matrix exponential by scaling and squaring with
 * a degree-18 Taylor series, in physical coordinates: the simulation does not use the modal
 * decomposition that the tests use as their expectation). Output: accelerations
 * a = M^-1 (f - C v - K x) at every sample.
 */
#ifndef TEST_DSP_SIM_H
#define TEST_DSP_SIM_H

#include <lapacke.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define TSIM_MAXN 8

struct tsim_rng {
    uint64_t s;
    int have;
    double spare;
};

static inline uint64_t tsim_next(struct tsim_rng *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull); /* splitmix64 */
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static inline double tsim_uniform(struct tsim_rng *r)
{
    return ((double)(tsim_next(r) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

static inline double tsim_gauss(struct tsim_rng *r)
{
    if (r->have) {
        r->have = 0;
        return r->spare;
    }
    double u = tsim_uniform(r), v = tsim_uniform(r);
    double m = sqrt(-2.0 * log(u));
    r->spare = m * sin(2.0 * M_PI * v);
    r->have = 1;
    return m * cos(2.0 * M_PI * v);
}

static inline void tsim_seed(struct tsim_rng *r, uint64_t seed)
{
    r->s = seed * 0x2545F4914F6CDD1Dull + 1;
    r->have = 0;
}

/* c = a * b, square n x n row-major */
static inline void tsim_matmul(const double *a, const double *b, double *c, int n)
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += a[i * n + k] * b[k * n + j];
            c[i * n + j] = s;
        }
}

/* e = expm(a), n x n (n <= 3 * TSIM_MAXN) */
static inline void tsim_expm(const double *a, double *e, int n)
{
    double nrm = 0.0;
    for (int i = 0; i < n * n; i++)
        nrm = fmax(nrm, fabs(a[i]));
    nrm *= n;
    int sq = 0;
    while (nrm > 0.1) {
        nrm /= 2.0;
        sq++;
    }
    double scale = ldexp(1.0, -sq);
    double *x = malloc(sizeof(double) * n * n), *term = malloc(sizeof(double) * n * n),
           *tmp = malloc(sizeof(double) * n * n);
    for (int i = 0; i < n * n; i++)
        x[i] = a[i] * scale;
    for (int i = 0; i < n * n; i++)
        e[i] = term[i] = (i % (n + 1) == 0) ? 1.0 : 0.0;
    for (int k = 1; k <= 18; k++) {
        tsim_matmul(term, x, tmp, n);
        for (int i = 0; i < n * n; i++) {
            term[i] = tmp[i] / k;
            e[i] += term[i];
        }
    }
    for (int s = 0; s < sq; s++) {
        tsim_matmul(e, e, tmp, n);
        memcpy(e, tmp, sizeof(double) * n * n);
    }
    free(x);
    free(term);
    free(tmp);
}

/* Simulates nsamp samples at fs after discarding `burn` samples. M, C, K: [n x n] row-major.
 * ret_acc: [nsamp x n] row-major accelerations. */
static inline void tsim_run(int n, const double *M, const double *C, const double *K, double fs,
                            size_t nsamp, size_t burn, uint64_t seed, double *ret_acc)
{
    int ns = 2 * n, na = 3 * n;
    double Minv[TSIM_MAXN * TSIM_MAXN], MK[TSIM_MAXN * TSIM_MAXN], MC[TSIM_MAXN * TSIM_MAXN];
    lapack_int ipiv[TSIM_MAXN];
    memcpy(Minv, M, sizeof(double) * n * n);
    LAPACKE_dgetrf(LAPACK_ROW_MAJOR, n, n, Minv, n, ipiv);
    LAPACKE_dgetri(LAPACK_ROW_MAJOR, n, Minv, n, ipiv);
    tsim_matmul(Minv, K, MK, n);
    tsim_matmul(Minv, C, MC, n);
    double *aug = calloc((size_t)na * na, sizeof(double)), *ex = calloc((size_t)na * na, 8);
    double dt = 1.0 / fs;
    for (int i = 0; i < n; i++) {
        aug[i * na + n + i] = dt;
        for (int j = 0; j < n; j++) {
            aug[(n + i) * na + j] = -MK[i * n + j] * dt;
            aug[(n + i) * na + n + j] = -MC[i * n + j] * dt;
            aug[(n + i) * na + ns + j] = Minv[i * n + j] * dt;
        }
    }
    tsim_expm(aug, ex, na);
    struct tsim_rng rng;
    tsim_seed(&rng, seed);
    double s[2 * TSIM_MAXN] = {0}, s2[2 * TSIM_MAXN], u[TSIM_MAXN];
    for (size_t t = 0; t < burn + nsamp; t++) {
        for (int i = 0; i < n; i++)
            u[i] = tsim_gauss(&rng);
        if (t >= burn) {
            double *a = ret_acc + (t - burn) * n;
            for (int i = 0; i < n; i++) {
                double f = 0.0;
                for (int j = 0; j < n; j++)
                    f += -MK[i * n + j] * s[j] - MC[i * n + j] * s[n + j] + Minv[i * n + j] * u[j];
                a[i] = f;
            }
        }
        for (int i = 0; i < ns; i++) {
            double v = 0.0;
            for (int j = 0; j < ns; j++)
                v += ex[i * na + j] * s[j];
            for (int j = 0; j < n; j++)
                v += ex[i * na + ns + j] * u[j];
            s2[i] = v;
        }
        memcpy(s, s2, sizeof(double) * ns);
    }
    free(aug);
    free(ex);
}

/* Undamped eigenproblem K phi = w^2 M phi (LAPACKE dsygv): ret_f [n] Hz ascending,
 * ret_phi [n x n] row-major, column j = mode j. The independent expectation of the tests. */
static inline int tsim_modes(int n, const double *M, const double *K, double *ret_f,
                             double *ret_phi)
{
    double a[TSIM_MAXN * TSIM_MAXN], b[TSIM_MAXN * TSIM_MAXN], w[TSIM_MAXN];
    memcpy(a, K, sizeof(double) * n * n);
    memcpy(b, M, sizeof(double) * n * n);
    int info = LAPACKE_dsygv(LAPACK_ROW_MAJOR, 1, 'V', 'U', n, a, n, b, n, w);
    for (int i = 0; i < n; i++)
        ret_f[i] = sqrt(w[i]) / (2.0 * M_PI);
    memcpy(ret_phi, a, sizeof(double) * n * n);
    return info;
}

/* Rayleigh damping C = alpha M + beta K with ratio zeta at f_a and f_b (Hz). */
static inline void tsim_rayleigh(int n, const double *M, const double *K, double zeta, double fa,
                                 double fb, double *ret_C)
{
    double wa = 2.0 * M_PI * fa, wb = 2.0 * M_PI * fb;
    double alpha = 2.0 * zeta * wa * wb / (wa + wb), beta = 2.0 * zeta / (wa + wb);
    for (int i = 0; i < n * n; i++)
        ret_C[i] = alpha * M[i] + beta * K[i];
}

/* Adds white Gaussian noise of RMS frac * (channel RMS) to each of the n columns of x. */
static inline void tsim_add_noise(double *x, size_t nsamp, int n, double frac, uint64_t seed)
{
    struct tsim_rng rng;
    tsim_seed(&rng, seed ^ 0xA5A5A5A5ull);
    for (int c = 0; c < n; c++) {
        double ss = 0.0, m = 0.0;
        for (size_t t = 0; t < nsamp; t++)
            m += x[t * n + c];
        m /= (double)nsamp;
        for (size_t t = 0; t < nsamp; t++)
            ss += (x[t * n + c] - m) * (x[t * n + c] - m);
        double sd = frac * sqrt(ss / (double)nsamp);
        for (size_t t = 0; t < nsamp; t++)
            x[t * n + c] += sd * tsim_gauss(&rng);
    }
}

#endif
