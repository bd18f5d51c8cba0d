/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Eigen analysis benchmark: the full sweep of issue 3 (11 scour depths 0..5 m x 2 temperature
 * states T0, T_k; model state change + the lowest 6 modes each) with the default solver
 * (subspace iteration on the banded Cholesky factor), target under 1 s; and one solve of the
 * unscoured model with each of the three solvers (subspace, banded dsbgvx, dense dsygvd) in the
 * same run, with the ratios. Wall time by CLOCK_MONOTONIC, best of REPS. Exits 1 if the sweep
 * misses its target. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "sim/sim_eigen.h"
#include "sim/sim_model.h"

#define REPS   3
#define NMODES 6

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The sweep from nothing: model and solver creation included (what `bridge-sim sweep` does). */
static double sweep_once(double *ret_msr_sum)
{
    double t0 = now();
    struct sim_model_params p;
    sim_model_params_default(&p);
    struct sim_model *m = NULL;
    struct sim_eigen *e = NULL;
    if (sim_model_new(&p, &m) < 0 ||
        sim_eigen_new(sim_model_n(m), sim_model_kd(m), NMODES, SIM_EIGEN_DEFAULT, &e) < 0) {
        fprintf(stderr, "bench_sim_eigen: setup failed\n");
        exit(1);
    }
    double sum = 0.0;
    for (int t = 0; t < 2; t++)
        for (int i = 0; i <= 10; i++) {
            struct sim_state s;
            sim_state_default(&s);
            s.scour_m = 0.5 * i;
            if (t)
                sim_temps_tk(&s.temp);
            struct sim_modes md;
            if (sim_model_set_state(m, &s) < 0 || sim_eigen_solve(e, m, &md) < 0) {
                fprintf(stderr, "bench_sim_eigen: solve failed\n");
                exit(1);
            }
            sum += md.msr;
        }
    sim_eigen_free(e);
    sim_model_free(m);
    *ret_msr_sum = sum;
    return now() - t0;
}

/* One cold solve (fresh solver: workspace creation excluded, no warm start) per method. */
static double solve_once(const struct sim_model *m, enum sim_eigen_method meth, double *ret_f1)
{
    struct sim_eigen *e = NULL;
    if (sim_eigen_new(sim_model_n(m), sim_model_kd(m), NMODES, meth, &e) < 0)
        exit(1);
    struct sim_modes md;
    double t0 = now();
    int r = sim_eigen_solve(e, m, &md);
    double dt = now() - t0;
    if (r < 0)
        exit(1);
    *ret_f1 = md.f_hz[0];
    sim_eigen_free(e);
    return dt;
}

int main(void)
{
    double best = 1e9, msr_sum = 0.0;
    for (int r = 0; r < REPS; r++) {
        double dt = sweep_once(&msr_sum);
        best = dt < best ? dt : best;
    }
    printf("sweep 11 depths x 2 temperatures (default solver, model build included): %.4f s "
           "(best of %d; target < 1 s) [checksum sum(MSR) = %.6f]\n",
           best, REPS, msr_sum);

    struct sim_model_params p;
    sim_model_params_default(&p);
    struct sim_model *m = NULL;
    if (sim_model_new(&p, &m) < 0)
        return 1;
    const char *names[3] = {"subspace (dpbtrf + dsygv)", "banded dsbgvx", "dense dsygvd"};
    const enum sim_eigen_method meth[3] = {SIM_EIGEN_SUBSPACE, SIM_EIGEN_BANDED, SIM_EIGEN_DENSE};
    double t[3];
    for (int k = 0; k < 3; k++) {
        double f1 = 0.0;
        t[k] = 1e9;
        for (int r = 0; r < REPS; r++) {
            double dt = solve_once(m, meth[k], &f1);
            t[k] = dt < t[k] ? dt : t[k];
        }
        printf("one solve, n = %d, kd = %d, %d modes, %-26s %.5f s  f1 = %.6f Hz\n", sim_model_n(m),
               sim_model_kd(m), NMODES, names[k], t[k], f1);
    }
    printf("ratio dense dsygvd / banded dsbgvx = %.1f\n", t[2] / t[1]);
    printf("ratio banded dsbgvx / subspace     = %.1f\n", t[1] / t[0]);
    printf("ratio dense dsygvd / subspace      = %.1f\n", t[2] / t[0]);
    printf("projected sweep (22 cold solves) with dsbgvx: %.2f s, with dsygvd: %.2f s\n", 22 * t[1],
           22 * t[2]);
    sim_model_free(m);
    if (best >= 1.0) {
        printf("FAIL: sweep %.3f s >= 1 s target\n", best);
        return 1;
    }
    return 0;
}
