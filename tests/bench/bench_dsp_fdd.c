/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Benchmark: one 1000 s window, 3 channels at 100 Hz, 10 segments of 100 s through dsp_segment
 * (Welch Hann 2048 / overlap 1024 / nfft 8192, FDD over 0.8-3 Hz, MSR, EFDD), as DESIGN.md's
 * prototype. Prints the time per window (median of repeats) for both LAPACK solvers, the
 * allocations per segment after set-up (malloc family interposed and counted) and per-segment
 * f / MSR so tests/bench/bench_dsp_fdd.sh can check scipy's numbers against them.
 * Usage: bench_dsp_fdd [RAW_OUT]   (RAW_OUT: the record as little-endian doubles [n x 3]) */
#include <complex.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dsp/dsp_fdd.h"
#include "dsp/dsp_segment.h"
#include "tests/unit/test_dsp_sim.h"

#include "tests/unit/test_alloc_count.h"

#define NSEG 10
#define NS   10000
#define NREP 15

/* Process CPU time: the machine is shared (2 cores, several jobs), so wall time measures the
 * neighbours; the analysis is single-threaded, so CPU time is its cost. Wall time is printed
 * too. */
static double now_clock(clockid_t id)
{
    struct timespec t;
    clock_gettime(id, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* median CPU seconds per window; ret_wall: median wall seconds */
static double time_window(struct dsp_segment *s, const double *x, struct dsp_segment_result *r,
                          double *ret_wall)
{
    double t[NREP], w[NREP];
    for (int rep = 0; rep < NREP; rep++) {
        double t0 = now_clock(CLOCK_PROCESS_CPUTIME_ID), w0 = now_clock(CLOCK_MONOTONIC);
        for (int g = 0; g < NSEG; g++)
            dsp_segment_execute(s, x + (size_t)g * NS * 3, NULL, &r[g]);
        t[rep] = now_clock(CLOCK_PROCESS_CPUTIME_ID) - t0;
        w[rep] = now_clock(CLOCK_MONOTONIC) - w0;
    }
    qsort(t, NREP, sizeof(double), cmp);
    qsort(w, NREP, sizeof(double), cmp);
    *ret_wall = w[NREP / 2];
    return t[NREP / 2];
}

int main(int argc, char **argv)
{
    /* bridge-like 3-DOF system: mode 1 at 1.42 Hz with S1/S2 = 0.1 (as tests/unit/test_dsp_msr) */
    const double phi[9] = {0.1, 1.0, 1.0, 1.0, 0.3, -0.2, -0.1, 1.0, -1.0}, f[3] = {1.42, 5.6, 7.7};
    double inv[9], M[9], K[9], C[9], fm[3], sh[9];
    memcpy(inv, phi, sizeof(inv));
    lapack_int ipiv[3];
    LAPACKE_dgetrf(LAPACK_ROW_MAJOR, 3, 3, inv, 3, ipiv);
    LAPACKE_dgetri(LAPACK_ROW_MAJOR, 3, inv, 3, ipiv);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            M[i * 3 + j] = K[i * 3 + j] = 0;
            for (int l = 0; l < 3; l++) {
                M[i * 3 + j] += inv[l * 3 + i] * inv[l * 3 + j];
                K[i * 3 + j] += inv[l * 3 + i] * pow(2 * M_PI * f[l], 2) * inv[l * 3 + j];
            }
        }
    tsim_modes(3, M, K, fm, sh);
    tsim_rayleigh(3, M, K, 0.02, fm[0], fm[1], C);
    size_t n = (size_t)NSEG * NS;
    double *x = malloc(sizeof(double) * n * 3);
    tsim_run(3, M, C, K, 100.0, n, 2000, 77, x);
    tsim_add_noise(x, n, 3, 0.05, 77);
    if (argc > 1) {
        FILE *fo = fopen(argv[1], "wb");
        if (!fo || fwrite(x, sizeof(double), n * 3, fo) != n * 3 || fclose(fo) != 0) {
            fprintf(stderr, "bench_dsp_fdd: cannot write %s\n", argv[1]);
            return 1;
        }
    }
    struct dsp_segment_result r[NSEG];
    double tw[2], wall[2];
    unsigned long allocs = 0;
    for (int solver = 0; solver < 2; solver++) {
        struct dsp_segment_params p;
        dsp_segment_params_default(&p);
        p.solver = solver ? DSP_FDD_ZGESVD : DSP_FDD_ZHEEVD;
        struct dsp_segment *s = NULL;
        int err = dsp_segment_new(&p, &s);
        if (err < 0) {
            fprintf(stderr, "bench_dsp_fdd: %s\n", dsp_strerror(err));
            return 1;
        }
        dsp_segment_execute(s, x, NULL, &r[0]); /* warm-up */
        unsigned long a0 = n_alloc;
        tw[solver] = time_window(s, x, r, &wall[solver]);
        allocs = n_alloc - a0;
        dsp_segment_free(s);
    }
    /* the decomposition alone, per line, for both solvers (nch = 3) */
    {
        struct dsp_segment_params p;
        dsp_segment_params_default(&p);
        struct dsp_segment *s = NULL;
        if (dsp_segment_new(&p, &s) < 0)
            return 1;
        dsp_segment_execute(s, x, NULL, &r[0]);
        size_t nf = dsp_segment_nf(s);
        int err;
        if (!dsp_segment_decompose(s, 1, nf, &err)) /* G of every line */
            return 1;
        const double complex *G = dsp_segment_G(s);
        double us[2];
        for (int solver = 0; solver < 2; solver++) {
            struct dsp_fdd_params fp = {.nch = 3, .nf = nf, .solver = solver};
            struct dsp_fdd *d = NULL;
            if (dsp_fdd_new(&fp, &d) < 0)
                return 1;
            double t0 = now_clock(CLOCK_PROCESS_CPUTIME_ID);
            for (int rep = 0; rep < 20; rep++)
                dsp_fdd_execute(d, G, 1, nf);
            us[solver] = 1e6 * (now_clock(CLOCK_PROCESS_CPUTIME_ID) - t0) / (20.0 * (nf - 1));
            dsp_fdd_free(d);
        }
        printf("per_line_us zheevd %.3f zgesvd %.3f (nch 3)\n", us[0], us[1]);
        dsp_segment_free(s);
    }
    for (int g = 0; g < NSEG; g++)
        printf("segment %d f_hz %.9f msr %.9f valid %d\n", g, r[g].f_hz, r[g].msr_svd, r[g].valid);
    printf("c_window_ms_zheevd %.3f (cpu; wall %.3f)\n", 1e3 * tw[0], 1e3 * wall[0]);
    printf("c_window_ms_zgesvd %.3f (cpu; wall %.3f)\n", 1e3 * tw[1], 1e3 * wall[1]);
    printf("solver_ratio_zgesvd_over_zheevd %.2f\n", tw[1] / tw[0]);
    if (COUNT_ALLOC)
        printf("allocations_per_segment %.3f (%lu in %d segments)\n",
               (double)allocs / (NREP * NSEG), allocs, NREP * NSEG);
    else
        printf("allocations_per_segment not counted (sanitizer build)\n");
    free(x);
    int ok = tw[0] <= 0.020 && (!COUNT_ALLOC || allocs == 0);
    printf("budget 20 ms (cpu) per window: %s\n", ok ? "met" : "MISSED");
    return ok ? 0 : 1;
}
