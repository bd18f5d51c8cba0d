/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The bridge in time (sim_dyn over sim_model): direct Wilson-theta against modal superposition,
 * reproducibility, continuity across a state change, the truck at crawl speed against a static
 * solve, free vibration after the truck at the first frequency, and the exact modal map against
 * the closed-form SDOF solution. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <complex.h>
#include <errno.h>
#include <fftw3.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim_dyn.h"
#include "sim/sim_eigen.h"
#include "sim/sim_modal.h"

static struct sim_model *new_model(void)
{
    struct sim_model_params mp;
    sim_model_params_default(&mp);
    struct sim_model *m = NULL;
    assert_int_equal(sim_model_new(&mp, &m), 0);
    return m;
}

/* Relative RMS difference of channel s of a and b ([N x 3]) inside [flo, fhi] Hz (FFT). */
static double band_rel_diff(const double *a, const double *b, long N, int s, double fs, double flo,
                            double fhi)
{
    double *x = fftw_malloc(sizeof(double) * N);
    fftw_complex *X = fftw_malloc(sizeof(fftw_complex) * (N / 2 + 1));
    fftw_complex *Y = fftw_malloc(sizeof(fftw_complex) * (N / 2 + 1));
    fftw_plan p = fftw_plan_dft_r2c_1d((int)N, x, X, FFTW_ESTIMATE);
    for (long k = 0; k < N; k++)
        x[k] = a[3 * k + s];
    fftw_execute(p);
    memcpy(Y, X, sizeof(fftw_complex) * (N / 2 + 1));
    for (long k = 0; k < N; k++)
        x[k] = b[3 * k + s];
    fftw_execute(p);
    double ea = 0, ed = 0;
    for (long k = 0; k <= N / 2; k++) {
        double f = k * fs / N;
        if (f < flo || f > fhi)
            continue;
        ea += creal(Y[k] * conj(Y[k]));
        ed += creal((Y[k] - X[k]) * conj(Y[k] - X[k]));
    }
    fftw_destroy_plan(p);
    fftw_free(x), fftw_free(X), fftw_free(Y);
    return sqrt(ed / ea);
}

/* Exact per-mode map against the closed form: free vibration from x0 = 1 (underdamped) after
 * 1000 steps, and the static limit x -> g / w^2 under a constant load. Tolerance 1e-9: the map
 * comes from a 4x4 matrix exponential accurate to ~1e-15 per step. */
static void test_modal_exact_map(void **state)
{
    (void)state;
    const double w = 2 * M_PI * 1.43, z = 0.02, dt = 0.01;
    double t[15];
    assert_int_equal(sim_modal_exact_map(w, z, dt, t), 0);
    double x = 1, v = 0, a = -w * w, g = 0;
    for (int s = 0; s < 1000; s++) {
        double nx = t[0] * x + t[1] * v + t[2] * a + t[3] * g + t[4] * g;
        double nv = t[5] * x + t[6] * v + t[7] * a + t[8] * g + t[9] * g;
        double na = t[10] * x + t[11] * v + t[12] * a + t[13] * g + t[14] * g;
        x = nx, v = nv, a = na;
    }
    double T = 1000 * dt, wd = w * sqrt(1 - z * z);
    double expect = exp(-z * w * T) * (cos(wd * T) + z * w / wd * sin(wd * T));
    assert_true(fabs(x - expect) < 1e-9);
    x = v = a = 0, g = 5.0;
    for (int s = 0; s < 40000; s++) { /* 400 s = 57 decay time constants */
        double nx = t[0] * x + t[1] * v + t[2] * a + t[3] * g + t[4] * g;
        double nv = t[5] * x + t[6] * v + t[7] * a + t[8] * g + t[9] * g;
        x = nx, v = nv;
    }
    assert_true(fabs(x / (g / (w * w)) - 1) < 1e-9);
}

static double *run_ambient(struct sim_model *m, const struct sim_dyn_params *p, long N)
{
    struct sim_dyn *d = NULL;
    assert_int_equal(sim_dyn_new(m, p, &d), 0);
    assert_int_equal(sim_dyn_set_load(d, SIM_LOAD_AMBIENT), 0);
    double *a = malloc(sizeof(double) * 3 * N);
    assert_int_equal(sim_dyn_advance(d, N, a), 0);
    sim_dyn_free(d);
    return a;
}

/* Direct Wilson-theta against modal superposition with the same Wilson-theta per mode, 32 modes
 * (to about 100 Hz), 8192 samples of the same ambient load. They differ only by the modes left
 * out, whose response is above ~100 Hz and quasi-static below: inside 0.5-20 Hz (the analysis
 * band and its neighbours) the sensor signals must agree within 2 % RMS (measured 0.4-0.9 %),
 * inside the mode-1 band 0.8-3 Hz within 1 % (measured under 0.25 %). Over the whole band
 * (to Nyquist) the truncation shows: under 20 % (measured 6.5 % at S1, 13 % at S2).
 * The exact per-mode recurrence differs from Wilson-theta at dt = 0.01 s by Wilson's period
 * error (0.15 % at mode 1, several % at 5-20 Hz); with 4 sub-steps direct Wilson agrees with the
 * exact modal solution within 3 % in the mode-1 band (measured 0.3-1.4 %). */
static void test_wilson_vs_modal(void **state)
{
    (void)state;
    const long N = 8192;
    struct sim_model *m1 = new_model(), *m2 = new_model();
    struct sim_dyn_params p;
    sim_dyn_params_default(&p);
    p.seed = 77;
    double *aw = run_ambient(m1, &p, N);
    p.method = SIM_METHOD_MODAL;
    p.modal_scheme = SIM_MODAL_WILSON;
    double *am = run_ambient(m2, &p, N);
    for (int s = 0; s < 3; s++) {
        double d1 = band_rel_diff(aw, am, N, s, 100, 0.5, 20);
        double d2 = band_rel_diff(aw, am, N, s, 100, 0.8, 3);
        double d3 = band_rel_diff(aw, am, N, s, 100, 0, 50);
        print_message(
            "# S%d direct vs modal(wilson, 32): 0.5-20 Hz %.4f, 0.8-3 Hz %.4f, all %.4f\n", s + 1,
            d1, d2, d3);
        assert_true(d1 < 0.02);
        assert_true(d2 < 0.01);
        assert_true(d3 < 0.20);
    }
    p.modal_scheme = SIM_MODAL_EXACT;
    double *ae = run_ambient(m2, &p, N);
    p.method = SIM_METHOD_WILSON;
    p.substeps = 4;
    double *a4 = run_ambient(m1, &p, N);
    for (int s = 0; s < 3; s++) {
        double d = band_rel_diff(a4, ae, N, s, 100, 0.8, 3);
        print_message("# S%d direct (4 sub-steps) vs modal(exact): 0.8-3 Hz %.4f\n", s + 1, d);
        assert_true(d < 0.03);
    }
    free(aw), free(am), free(ae), free(a4);
    sim_model_free(m1), sim_model_free(m2);
}

/* Same seed: bit-identical output (both methods); another seed: different output. */
static void test_reproducible(void **state)
{
    (void)state;
    const long N = 600;
    struct sim_model *m = new_model();
    struct sim_dyn_params p;
    sim_dyn_params_default(&p);
    for (int meth = 0; meth < 2; meth++) {
        p.method = meth ? SIM_METHOD_MODAL : SIM_METHOD_WILSON;
        p.seed = 5;
        double *a = run_ambient(m, &p, N), *b = run_ambient(m, &p, N);
        p.seed = 6;
        double *c = run_ambient(m, &p, N);
        assert_memory_equal(a, b, sizeof(double) * 3 * N);
        int differ = 0;
        for (long k = 0; k < 3 * N; k++)
            differ += a[k] != c[k];
        assert_true(differ > 3 * N - 10);
        free(a), free(b), free(c);
    }
    sim_model_free(m);
}

/* Scour 0 -> 2 m in the middle of an ambient record: two engines with the same seed, one of
 * which changes state at sample 2500. Over the switching sample the displacements at S1 and
 * S2 of the two may differ only by what the changed stiffness does within one step (of order
 * (dw^2 dt^2) u, ~1e-3 u): the test allows 2 % of the largest displacement in the 500 samples
 * before. A restart from rest or a re-initialised state would differ by ~100 %. After the
 * switch the two diverge, as they must (the scoured bridge is softer). Both methods. */
static void test_continuity_state_change(void **state)
{
    (void)state;
    struct sim_model *m[2] = {new_model(), new_model()};
    struct sim_dyn_params p;
    sim_dyn_params_default(&p);
    for (int meth = 0; meth < 2; meth++) {
        p.method = meth ? SIM_METHOD_MODAL : SIM_METHOD_WILSON;
        struct sim_dyn *d[2] = {NULL, NULL};
        for (int e = 0; e < 2; e++) {
            assert_int_equal(sim_dyn_new(m[e], &p, &d[e]), 0);
            sim_dyn_set_load(d[e], SIM_LOAD_AMBIENT);
        }
        double acc[3];
        int dofs[2] = {sim_model_sensor_dof(m[0], SIM_S1), sim_model_sensor_dof(m[0], SIM_S2)};
        double umax[2] = {0, 0}, dlast[2] = {0, 0};
        for (int k = 0; k < 3500; k++) {
            if (k == 2500) {
                struct sim_state st;
                sim_state_default(&st);
                st.scour_m = 2.0;
                assert_int_equal(sim_dyn_set_state(d[1], &st), 0);
            }
            sim_dyn_advance(d[0], 1, acc);
            sim_dyn_advance(d[1], 1, acc);
            for (int i = 0; i < 2; i++) {
                double u0 = sim_dyn_disp(d[0], dofs[i]), u1 = sim_dyn_disp(d[1], dofs[i]);
                if (k >= 2000 && k < 2500)
                    umax[i] = fmax(umax[i], fabs(u0));
                if (k == 2500) {
                    print_message("# method %d sensor S%d: after the switch %.3e, largest "
                                  "displacement before %.3e\n",
                                  meth, i + 1, fabs(u1 - u0), umax[i]);
                    assert_true(fabs(u1 - u0) <= 0.02 * umax[i]);
                }
                if (k == 3499)
                    dlast[i] = fabs(u1 - u0);
            }
        }
        assert_true(dlast[1] > 0.02 * umax[1]); /* they did diverge */
        struct sim_state st;
        sim_state_default(&st);
        st.scour_m = 0.3; /* off the 0.5 m mesh */
        assert_int_equal(sim_dyn_set_state(d[1], &st), -EINVAL);
        for (int e = 0; e < 2; e++) {
            sim_dyn_free(d[e]);
            struct sim_state s0;
            sim_state_default(&s0);
            sim_model_set_state(m[e], &s0);
        }
    }
    sim_model_free(m[0]), sim_model_free(m[1]);
}

/* The truck at crawl speed (0.5 m/s) on a smooth road reproduces the static deflection under
 * its axle loads: when the front axle is at 15.5 m (rear at 10 m), the vertical displacement at
 * S1 (12.5 m) against K u = F of the two static axle loads placed with the same shape functions.
 * Tolerance 2 %: at 0.5 m/s the load's time scale (a span in 50 s) is 70 times the first
 * period, so the dynamic part is of the order (f_load/f1)^2 ~ 1e-4, and the free vibration left by
 * the axles' entry is damped at 2 %; measured below 0.5 %. */
static void test_truck_crawl_static(void **state)
{
    (void)state;
    struct sim_model *m = new_model();
    struct sim_dyn_params p;
    sim_dyn_params_default(&p);
    p.truck.speed_mps = 0.5;
    p.truck.approach_m = 0.5;
    p.road.gd_n0 = 0.0;
    struct sim_dyn *d = NULL;
    assert_int_equal(sim_dyn_new(m, &p, &d), 0);
    assert_int_equal(sim_dyn_set_load(d, SIM_LOAD_TRUCK), 0);
    const double xf = 15.5;
    long N = (long)lround((xf + p.truck.approach_m) / p.truck.speed_mps * p.fs);
    double *a = malloc(sizeof(double) * 3 * N);
    assert_int_equal(sim_dyn_advance(d, N, a), 0);
    assert_int_equal(sim_dyn_truck_phase(d), 2);
    int s1 = sim_model_sensor_dof(m, SIM_S1);
    double u_dyn = sim_dyn_disp(d, s1);
    /* static solve */
    int n = sim_model_n(m), kd = sim_model_kd(m);
    double *kb = malloc(sizeof(double) * (kd + 1) * n), *f = calloc(n, sizeof(double));
    memcpy(kb, sim_model_k_band(m), sizeof(double) * (kd + 1) * n);
    double P[2];
    struct sim_truck *t = NULL;
    assert_int_equal(sim_truck_new(&p.truck, 0.01, 1.4, &t), 0);
    sim_truck_static_loads(t, P);
    sim_model_deck_point_load(m, xf, -P[0], f);
    sim_model_deck_point_load(m, xf - p.truck.wheelbase_m, -P[1], f);
    assert_int_equal(LAPACKE_dpbsv(LAPACK_COL_MAJOR, 'U', n, kd, 1, kb, kd + 1, f, n), 0);
    print_message("# crawl: S1 displacement %.6e m, static %.6e m (P = %.0f, %.0f N)\n", u_dyn,
                  f[s1], P[0], P[1]);
    assert_true(f[s1] < 0);
    assert_true(fabs(u_dyn / f[s1] - 1) < 0.02);
    int maxit;
    long unconv;
    sim_dyn_vbi_stats(d, &maxit, &unconv);
    assert_int_equal(unconv, 0);
    sim_truck_free(t);
    free(kb), free(f), free(a);
    sim_dyn_free(d);
    sim_model_free(m);
}

/* Frequency of the largest peak of x[N] (stride 3) in [flo, fhi]: Hann window, 16x zero padding,
 * parabolic interpolation of the log magnitude. */
static double peak_hz(const double *x, long N, double fs, double flo, double fhi)
{
    long L = 16 * N;
    double *b = fftw_malloc(sizeof(double) * L);
    fftw_complex *X = fftw_malloc(sizeof(fftw_complex) * (L / 2 + 1));
    fftw_plan p = fftw_plan_dft_r2c_1d((int)L, b, X, FFTW_ESTIMATE);
    for (long k = 0; k < L; k++)
        b[k] = k < N ? x[3 * k] * (0.5 - 0.5 * cos(2 * M_PI * k / (N - 1))) : 0.0;
    fftw_execute(p);
    long best = -1;
    double bm = -1;
    for (long k = 1; k < L / 2; k++) {
        double f = k * fs / L, mag = cabs(X[k]);
        if (f >= flo && f <= fhi && mag > bm)
            bm = mag, best = k;
    }
    double y0 = log(cabs(X[best - 1])), y1 = log(cabs(X[best])), y2 = log(cabs(X[best + 1]));
    double delta = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2);
    fftw_destroy_plan(p);
    fftw_free(b), fftw_free(X);
    return (best + delta) * fs / L;
}

/* After the Table 2 truck (30 km/h, 100 m approach, class A road) has left, S2 rings at the
 * first natural frequency: the spectral peak of 40 s of S2 in 0.8-3 Hz within 1 % of the eigen
 * solver's f1 (the resolution with 16x padding and interpolation is ~0.05 %; Wilson-theta's
 * period elongation at dt/T1 = 0.014 lowers it by ~0.15 %). */
static void test_truck_free_vibration(void **state)
{
    (void)state;
    struct sim_model *m = new_model();
    struct sim_dyn_params p;
    sim_dyn_params_default(&p);
    struct sim_dyn *d = NULL;
    assert_int_equal(sim_dyn_new(m, &p, &d), 0);
    assert_int_equal(sim_dyn_set_load(d, SIM_LOAD_TRUCK), 0);
    double acc[3];
    long k = 0;
    while (sim_dyn_truck_phase(d) != 3 && k < 5000) {
        sim_dyn_advance(d, 1, acc);
        k++;
    }
    assert_int_equal(sim_dyn_truck_phase(d), 3);
    /* 100 m + 50 m + 5.5 m at 8.333 m/s: 18.7 s */
    assert_true(fabs(sim_dyn_truck_left_s(d) - 155.5 / (30 / 3.6)) < 0.05);
    const long N = 4000;
    double *a = malloc(sizeof(double) * 3 * N);
    sim_dyn_advance(d, N, a);
    struct sim_eigen *e = NULL;
    struct sim_modes md;
    assert_int_equal(sim_eigen_new(sim_model_n(m), sim_model_kd(m), 4, SIM_EIGEN_BANDED, &e), 0);
    assert_int_equal(sim_eigen_solve(e, m, &md), 0);
    double f = peak_hz(a + 1, N, p.fs, 0.8, 3.0);
    int maxit;
    long unconv;
    sim_dyn_vbi_stats(d, &maxit, &unconv);
    print_message("# free vibration after the truck: S2 peak %.4f Hz, eigen f1 %.4f Hz (VBI "
                  "iterations max %d)\n",
                  f, md.f_hz[0], maxit);
    assert_true(fabs(f / md.f_hz[0] - 1) < 0.01);
    assert_int_equal(unconv, 0);
    sim_eigen_free(e);
    free(a);
    sim_dyn_free(d);
    sim_model_free(m);
}

/* The equivalent modal load (modal forces drawn with covariance sigma^2 Phi_L' Phi_L) against
 * the projected per-DOF load: the same response variance per channel, 1000 s each. Expected
 * scatter, measured over 4 seeds per mode: the variance estimate over 1000 s has a relative std
 * of about 1.5 % at S1 and S3 (broadband, 5-20 Hz modes), 4 % for the S2 acceleration and 8 %
 * for the S2 displacement (both carried by the narrow-band mode 1: 1/sqrt(zeta w T) = 7.5 %).
 * Tolerances on the ratio of two independent estimates, about 4 sigma: 8 %, 25 %, 45 %. A wrong
 * scale (sigma for sigma^2, a missing coupling between modes) moves S1/S3 by far more. */
static void test_modal_equivalent_load(void **state)
{
    (void)state;
    const long N = 100000;
    struct sim_model *m = new_model();
    struct sim_dyn_params p;
    sim_dyn_params_default(&p);
    p.method = SIM_METHOD_MODAL;
    double var[2][3] = {{0}}, dvar[2] = {0};
    int s2 = sim_model_sensor_dof(m, SIM_S2);
    for (int e = 0; e < 2; e++) {
        p.modal_equivalent = e;
        p.seed = 100 + e;
        struct sim_dyn *d = NULL;
        assert_int_equal(sim_dyn_new(m, &p, &d), 0);
        sim_dyn_set_load(d, SIM_LOAD_AMBIENT);
        double acc[3 * 250];
        for (long k = 0; k < N; k += 250) {
            sim_dyn_advance(d, 250, acc);
            for (int i = 0; i < 250; i++)
                for (int s = 0; s < 3; s++)
                    var[e][s] += acc[3 * i + s] * acc[3 * i + s] / N;
            double u = sim_dyn_disp(d, s2);
            dvar[e] += u * u / (N / 250.0);
        }
        sim_dyn_free(d);
    }
    for (int s = 0; s < 3; s++) {
        print_message("# S%d acceleration variance: equivalent / projected = %.4f\n", s + 1,
                      var[1][s] / var[0][s]);
        assert_true(fabs(var[1][s] / var[0][s] - 1) < (s == 1 ? 0.25 : 0.08));
    }
    print_message("# S2 displacement variance: equivalent / projected = %.4f\n", dvar[1] / dvar[0]);
    assert_true(fabs(dvar[1] / dvar[0] - 1) < 0.45);
    sim_model_free(m);
}

/* A weather's small steps (sim_dyn_set_state_small: modes to 1e-9 instead of 1e-13): 30 steps
 * of 0.1 deg C on deck and pier, one every 2 s, on twin modal engines, one with the full
 * tolerance: the records agree to 1e-6 of their RMS (the modes' error is ~1e-9 in the
 * eigenvalues, ~1e-5 at most in the shapes: far below the per-segment scatter of f and MSR),
 * and f1 after the last step to 1e-9. */
static void test_small_state_steps(void **state)
{
    (void)state;
    struct sim_model *ma = new_model(), *mb = new_model();
    struct sim_dyn_params p;
    sim_dyn_params_default(&p);
    p.method = SIM_METHOD_MODAL;
    p.seed = 3;
    struct sim_dyn *a = NULL, *b = NULL;
    assert_int_equal(sim_dyn_new(ma, &p, &a), 0);
    assert_int_equal(sim_dyn_new(mb, &p, &b), 0);
    assert_int_equal(sim_dyn_set_load(a, SIM_LOAD_AMBIENT), 0);
    assert_int_equal(sim_dyn_set_load(b, SIM_LOAD_AMBIENT), 0);
    long n = 200, steps = 30;
    double *xa = malloc(sizeof(double) * 3 * n * steps),
           *xb = malloc(sizeof(double) * 3 * n * steps);
    struct sim_state st;
    sim_state_default(&st);
    for (long k = 0; k < steps; k++) {
        st.temp.deck_c += 0.1;
        st.temp.pier_c += 0.1;
        assert_int_equal(sim_dyn_set_state(a, &st), 0);
        assert_int_equal(sim_dyn_set_state_small(b, &st), 0);
        assert_int_equal(sim_dyn_advance(a, n, xa + 3 * n * k), 0);
        assert_int_equal(sim_dyn_advance(b, n, xb + 3 * n * k), 0);
    }
    double d2 = 0, r2 = 0;
    for (long i = 0; i < 3 * n * steps; i++) {
        d2 += (xa[i] - xb[i]) * (xa[i] - xb[i]);
        r2 += xa[i] * xa[i];
    }
    double fa = sim_dyn_f1_hz(a), fb = sim_dyn_f1_hz(b);
    print_message("# small steps: relative RMS difference %.3g, f1 %.9f vs %.9f Hz\n",
                  sqrt(d2 / r2), fa, fb);
    assert_true(sqrt(d2 / r2) < 1e-6);
    assert_true(fabs(fa - fb) < 1e-9 * fa);
    free(xa);
    free(xb);
    sim_dyn_free(a), sim_dyn_free(b);
    sim_model_free(ma), sim_model_free(mb);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_modal_exact_map),
        cmocka_unit_test(test_wilson_vs_modal),
        cmocka_unit_test(test_reproducible),
        cmocka_unit_test(test_continuity_state_change),
        cmocka_unit_test(test_truck_crawl_static),
        cmocka_unit_test(test_truck_free_vibration),
        cmocka_unit_test(test_modal_equivalent_load),
        cmocka_unit_test(test_small_state_steps),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
