/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Frequency Domain Decomposition: singular values and first singular vector per frequency line
 * of a cross-PSD matrix, peak search with sub-line refinement, Modal Assurance Criterion.
 *
 * G is Hermitian positive semi-definite, so its SVD equals its eigen-decomposition; the solver
 * (LAPACK zheevd on the Hermitian matrix, or zgesvd) is a parameter, workspace from an
 * lwork = -1 query in _new. Only the lines asked for are decomposed (the search band), which is
 * what makes a segment cheap: a 3x3 decomposition costs microseconds, 4097 lines would not fit.
 *
 * Peak refinement: parabola through log(s1) at the peak line and its two neighbours; the vertex
 * gives f = (k + delta) * df, |delta| <= 0.5. With a Hann window and 4x zero padding, the
 * refinement error on a clean line is below 1 % of df (tests/unit/test_dsp_fdd.c measures it).
 */
#ifndef DSP_FDD_H
#define DSP_FDD_H

#include <complex.h>
#include <stddef.h>

enum dsp_fdd_solver {
    DSP_FDD_ZHEEVD = 0, /* Hermitian eigen solver (default: faster, see dsp/README.md) */
    DSP_FDD_ZGESVD,     /* general complex SVD */
};

struct dsp_fdd;

struct dsp_fdd_params {
    size_t nch; /* channels, 1..DSP_MAX_CH */
    size_t nf;  /* frequency lines of the G matrices given to execute */
    enum dsp_fdd_solver solver;
};

/* One spectral peak of the first singular value. */
struct dsp_peak {
    size_t line;          /* index of the peak line (local maximum of s1) */
    double delta;         /* refinement offset in lines, [-0.5, 0.5] */
    double f_hz;          /* (line + delta) * df */
    double s1;            /* first singular value at the peak line (units^2/Hz) */
    double sv_ratio;      /* s1 / s2 at the peak line (inf when s2 == 0; nch == 1: NaN) */
    double prominence_db; /* 10 log10(s1_peak / max(left minimum, right minimum)), the minima
                           * searched from the peak to the range limits (scipy-style) */
};

/* Allocates the result arrays and the LAPACK workspace into *ret. 0, -EINVAL or -ENOMEM;
 * *ret untouched on failure. */
int dsp_fdd_new(const struct dsp_fdd_params *p, struct dsp_fdd **ret);
struct dsp_fdd *dsp_fdd_free(struct dsp_fdd *d); /* accepts NULL; returns NULL */

/* Decomposes lines [lo, hi) of G [nf x nch x nch] (row-major, Hermitian). Results stay in the
 * object until the next execute. Returns 0, -EINVAL, or DSP_ESVD (some line did not converge;
 * the other lines are still filled). Never allocates. */
int dsp_fdd_execute(struct dsp_fdd *d, const double complex *G, size_t lo, size_t hi);

/* [nf x nch] singular values, descending per line; lines outside the last [lo, hi) are 0. */
const double *dsp_fdd_sv(const struct dsp_fdd *d);
/* [nf x nch] first singular vector per line, unit 2-norm, phase fixed so that its largest
 * component is real and positive. */
const double complex *dsp_fdd_u1(const struct dsp_fdd *d);

/* Highest interior local maximum of s1 in [lo, hi) (lines lo and hi-1 cannot be peaks; must lie
 * inside the last execute's range). df: Hz per line. Returns 0, -ENOENT (s1 monotonic in the
 * range: no interior peak) or -EINVAL. */
int dsp_fdd_peak(const struct dsp_fdd *d, size_t lo, size_t hi, double df, struct dsp_peak *ret);

/* Up to kmax interior local maxima of s1 in [lo, hi), strongest prominence first, at least
 * min_sep lines apart (the weaker of two closer peaks is dropped). ret_peaks: [kmax].
 * Returns the count found (0..kmax) or -EINVAL. Never allocates. */
int dsp_fdd_peaks(struct dsp_fdd *d, size_t lo, size_t hi, double df, size_t min_sep, size_t kmax,
                  struct dsp_peak *ret_peaks);

/* Modal Assurance Criterion |a^H b|^2 / ((a^H a)(b^H b)) in [0, 1]; NaN if either is zero. */
double dsp_mac(const double complex *a, const double complex *b, size_t n);
/* Same with a real reference shape b [n]. */
double dsp_mac_real(const double complex *a, const double *b, size_t n);

/* Ratio r = a / b of two complex shape components as a signed real: |r| * sign(Re r); the
 * angle between r and the real axis, in (-pi/2, pi/2], goes to ret_phase (0 = real ratio).
 * Returns NaN (and phase NaN) when b == 0. */
double dsp_signed_ratio(double complex a, double complex b, double *ret_phase);

#endif
