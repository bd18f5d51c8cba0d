/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The Table 2 truck and the ISO 8608 road profile against closed forms. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <math.h>

#include "sim/sim_road.h"
#include "sim/sim_truck.h"

/* Static axle loads by moments about the centre of mass: front = m1 g + mb g S2/S =
 * 700 * 9.81 + 13300 * 9.81 * 1.84 / 5.5 = 50516.15 N, rear = 1100 * 9.81 + 13300 * 9.81 *
 * 3.66 / 5.5 = 97614.85 N (sum = total weight 15100 * 9.81). Tolerance 0.01 N (the figures are
 * rounded to 0.01 N). */
static void test_static_loads(void **state)
{
    (void)state;
    struct sim_truck_params p;
    sim_truck_params_default(&p);
    struct sim_truck *t = NULL;
    assert_int_equal(sim_truck_new(&p, 0.01, 1.4, &t), 0);
    double P[2];
    sim_truck_static_loads(t, P);
    assert_true(fabs(P[0] - 50516.15) < 0.01);
    assert_true(fabs(P[1] - 97614.85) < 0.01);
    assert_true(fabs(P[0] + P[1] - 15100 * 9.81) < 1e-6);
    double x[2];
    sim_truck_axles_at(t, 12.0, x); /* 100 m approach at 30 km/h: front at -100 + 100 = 0 m */
    assert_true(fabs(x[0] - 0.0) < 1e-9 && fabs(x[1] + 5.5) < 1e-9);
    sim_truck_free(t);
}

/* Both contact points raised by 1 cm and held: the new equilibrium is the whole truck 1 cm
 * higher, with no pitch, and axle forces back at the static loads (tyres and springs carry the
 * same deflections). After 40 s (the slowest-decaying mode, body pitch, is down to ~1e-11 of the
 * initial transient by then) within 1e-6 m / 1e-3 N. */
static void test_step_equilibrium(void **state)
{
    (void)state;
    struct sim_truck_params p;
    sim_truck_params_default(&p);
    struct sim_truck *t = NULL;
    assert_int_equal(sim_truck_new(&p, 0.01, 1.4, &t), 0);
    double w[2] = {0.01, 0.01}, f[2], P[2];
    sim_truck_static_loads(t, P);
    double fmax = 0;
    for (int k = 0; k < 4000; k++) {
        sim_truck_trial(t, w, f);
        sim_truck_commit(t);
        fmax = fmax > f[1] - P[1] ? fmax : f[1] - P[1];
    }
    const double *q = sim_truck_q(t);
    assert_true(fabs(q[0] - 0.01) < 1e-6 && fabs(q[1]) < 1e-6);
    assert_true(fabs(q[2] - 0.01) < 1e-6 && fabs(q[3] - 0.01) < 1e-6);
    assert_true(fabs(f[0] - P[0]) < 1e-3 && fabs(f[1] - P[1]) < 1e-3);
    assert_true(fmax > 1000); /* the step did load the tyres dynamically */
    sim_truck_free(t);
    struct sim_truck_params bad = p;
    bad.s1_m = 3.0; /* S1 + S2 != S */
    assert_int_equal(sim_truck_new(&bad, 0.01, 1.4, &t), -EINVAL);
    assert_null(sim_truck_free(NULL));
}

/* ISO 8608 class A: the profile's spatial variance over 20 km (every 0.4 m) against the integral of
 * the PSD, G_d(n0) n0^2 (1/n_min - 1/n_max) = 16e-6 * 0.01 * (100 - 0.1) = 1.5984e-5 m^2. The
 * cosine sum carries sum G_d(n_i) dn_i, which differs from the integral by the in-band sampling of
 * n_i (a few % for 400 log bands; the first band alone holds 1.7 % of the variance); the spatial
 * average over 20 km of the slowest component (100 m wavelength) converges to within
 * 1/(4 pi n L) ~ 0.04 %; measured 0.8 % off. Tolerance 3 %. Classes step by 4x; same seed, same
 * profile. */
static void test_road_profile(void **state)
{
    (void)state;
    struct sim_road_params p;
    sim_road_params_default(&p);
    struct sim_road *r = NULL, *r2 = NULL, *r3 = NULL;
    assert_int_equal(sim_road_new(&p, 7, &r), 0);
    assert_int_equal(sim_road_new(&p, 7, &r2), 0);
    assert_int_equal(sim_road_new(&p, 8, &r3), 0);
    double s = 0, m = 0;
    const int N = 50000;
    int same = 1, differ = 0;
    for (int i = 0; i < N; i++) {
        double x = i * 0.4, h = sim_road_height(r, x);
        s += h * h, m += h;
        if (i < 1000) {
            same &= h == sim_road_height(r2, x);
            differ += h != sim_road_height(r3, x);
        }
    }
    double var = s / N - (m / N) * (m / N), expect = 16e-6 * 0.01 * (100 - 0.1);
    print_message("# road variance %.4e m^2, PSD integral %.4e, components %.4e\n", var, expect,
                  sim_road_variance(r));
    assert_true(fabs(var / expect - 1) < 0.03);
    assert_true(same);
    assert_true(differ > 990);
    double gd;
    assert_int_equal(sim_road_class_gd('C', &gd), 0);
    assert_true(fabs(gd - 256e-6) < 1e-12);
    assert_int_equal(sim_road_class_gd('Z', &gd), -EINVAL);
    sim_road_free(r), sim_road_free(r2), sim_road_free(r3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_static_loads),
        cmocka_unit_test(test_step_equilibrium),
        cmocka_unit_test(test_road_profile),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
