/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Bridge description files (sim_bridge): the shipped paper files are the defaults (every field
 * of struct sim_model_params bit for bit, and the same eigen results), writing and reading
 * round-trips exactly (text and values, also for a fitted file), and bad files are refused
 * with file, line, section and key. Unequal spans and moved sensors build the model the file
 * says (node positions checked against the file's numbers). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim_bridge.h"
#include "sim/sim_eigen.h"
#include "sim/sim_model.h"
#include "tests/unit/test_print_string.h"

#ifndef SRCDIR
#define SRCDIR "."
#endif

/* Field-by-field equality of the model parameters with the sentinels resolved. */
static void assert_params_equal(const struct sim_model_params *a, const struct sim_model_params *b)
{
    struct sim_model_params x = *a, y = *b;
    x.span_right_m = sim_model_span_right(a);
    y.span_right_m = sim_model_span_right(b);
    x.s1_x_m = sim_model_sensor_x(a, SIM_S1);
    y.s1_x_m = sim_model_sensor_x(b, SIM_S1);
    x.s3_x_m = sim_model_sensor_x(a, SIM_S3);
    y.s3_x_m = sim_model_sensor_x(b, SIM_S3);
    assert_memory_equal(&x, &y, sizeof(x)); /* no padding holes: doubles and ints only */
}

static int bridge_write(FILE *f, const void *b)
{
    return sim_bridge_write(f, b);
}

static void test_paper_files_are_defaults(void **state)
{
    (void)state;
    static const double spans[] = {25, 20, 30};
    static const char *const files[] = {"paper-25m.ini", "paper-20m.ini", "paper-30m.ini"};
    for (int i = 0; i < 3; i++) {
        char path[256], err[512];
        snprintf(path, sizeof(path), "%s/sim/bridges/%s", SRCDIR, files[i]);
        struct sim_bridge b;
        assert_int_equal(sim_bridge_read(path, &b, err, sizeof(err)), 0);
        struct sim_model_params d;
        sim_model_params_default(&d);
        d.span_m = spans[i];
        assert_params_equal(&b.p, &d);
        assert_int_equal((int)b.nfit, 0);
        assert_int_equal(b.fitted, 0);
        /* the same model: eigen results identical (==, not within a tolerance) */
        struct sim_model *m1, *m2;
        struct sim_eigen *e;
        struct sim_modes r1, r2;
        assert_int_equal(sim_model_new(&d, &m1), 0);
        assert_int_equal(sim_model_new(&b.p, &m2), 0);
        assert_int_equal(sim_eigen_new(sim_model_n(m1), sim_model_kd(m1), 6, SIM_EIGEN_DEFAULT, &e),
                         0);
        assert_int_equal(sim_eigen_solve(e, m1, &r1), 0);
        e = sim_eigen_free(e);
        assert_int_equal(sim_eigen_new(sim_model_n(m2), sim_model_kd(m2), 6, SIM_EIGEN_DEFAULT, &e),
                         0);
        assert_int_equal(sim_eigen_solve(e, m2, &r2), 0);
        for (int k = 0; k < 6; k++)
            assert_true(r1.f_hz[k] == r2.f_hz[k]);
        assert_true(r1.msr == r2.msr && r1.msr_s3 == r2.msr_s3);
        sim_eigen_free(e);
        sim_model_free(m1);
        sim_model_free(m2);
    }
}

static void test_round_trip(void **state)
{
    (void)state;
    struct sim_bridge b, back;
    sim_bridge_default(&b);
    strcpy(b.name, "round trip");
    b.p.span_m = 22;
    b.p.span_right_m = 27.5;
    b.p.s1_x_m = 10;
    b.p.s3_x_m = 36;
    b.p.soil_k = 16.3e6 * 1.2345678901234567;
    b.p.member[SIM_MEMBER_DECK].ei = 0.1 + 1.0 / 3.0; /* not a short decimal */
    b.p.pile_tip = SIM_TIP_FIXED;
    b.p.damping_ref = SIM_DAMPING_CURRENT;
    b.p.abutment_piles_soil = 0;
    b.p.member[SIM_MEMBER_PIER].ea = 1.234e10;
    b.p.soil_model = SIM_SOIL_LAYERED;
    b.p.n_layers = 2;
    b.p.layer[0] = (struct sim_soil_layer){0, 4.5, 1e7 / 3, 2e7};
    b.p.layer[1] = (struct sim_soil_layer){4.5, 15, 5e7, 0};
    b.nfit = 2;
    b.fit[0] = (struct sim_bridge_fitparam){SIM_BRIDGE_SOIL_K, 1e6, 1e8};
    b.fit[1] = (struct sim_bridge_fitparam){SIM_BRIDGE_MEMBER_EI + SIM_MEMBER_DECK, 0.1, 1.0};
    b.fitted = 1;
    b.identified[0] = 1;
    b.identified[1] = 0;
    b.cov_log[0] = 1e-3 / 7;
    b.cov_log[1] = b.cov_log[2] = -1e-4 / 3;
    b.cov_log[3] = 0.25;
    b.chi2 = 0.123;
    b.n_observations = 4;
    char *text = test_print_string(bridge_write, &b);
    char err[512];
    assert_int_equal(sim_bridge_parse_string(text, "rt", &back, err, sizeof(err)), 0);
    assert_params_equal(&back.p, &b.p);
    assert_string_equal(back.name, b.name);
    assert_int_equal((int)back.nfit, 2);
    assert_memory_equal(back.fit, b.fit, sizeof(b.fit[0]) * 2);
    assert_int_equal(back.fitted, 1);
    assert_memory_equal(back.cov_log, b.cov_log, 4 * sizeof(double));
    assert_int_equal(back.identified[0], 1);
    assert_int_equal(back.identified[1], 0);
    assert_true(back.chi2 == b.chi2);
    char *text2 = test_print_string(bridge_write, &back);
    assert_string_equal(text, text2); /* text round trip */
    free(text);
    free(text2);
}

static void test_unequal_spans_geometry(void **state)
{
    (void)state;
    struct sim_bridge b;
    char err[512];
    const char *t = "[bridge]\nformat = 1\n[geometry]\nspan_left_m = 22\nspan_right_m = 27\n"
                    "[sensors]\ns1_x_m = 10\ns3_x_m = 35\n";
    assert_int_equal(sim_bridge_parse_string(t, "u", &b, err, sizeof(err)), 0);
    struct sim_model *m;
    assert_int_equal(sim_model_new(&b.p, &m), 0);
    const int *nodes;
    const double *x;
    int nd = sim_model_deck_nodes(m, &nodes, &x);
    assert_int_equal(nd, 22 * 2 + 27 * 2 + 1); /* 0.5 m elements */
    assert_true(fabs((x[nd - 1]) - (49.0)) <= 1e-12);
    /* S1 and S3 at the file's x: the sensor DOF is the v DOF of the deck node at that x */
    assert_int_equal(sim_model_sensor_dof(m, SIM_S1), sim_model_dof(m, 20, SIM_DOF_V));
    assert_int_equal(sim_model_sensor_dof(m, SIM_S3), sim_model_dof(m, 70, SIM_DOF_V));
    assert_int_equal(sim_model_sensor_dof(m, SIM_S2), sim_model_dof(m, 44, SIM_DOF_U));
    double px, py;
    assert_int_equal(sim_model_node_xy(m, sim_model_node_count(m) - 1, &px, &py), 0);
    assert_true(fabs((px) - (49.0)) <= 1e-12); /* RHS pile tip under the right abutment */
    assert_true(fabs((py) - (-21.0)) <= 1e-12);
    sim_model_free(m);
}

/* A layered profile of one layer per pile node with the API springs' own stiffness (all piles
 * of one diameter, since a profile is shared by the pile groups) builds the same model as the
 * API sand: identical frequencies and MSR (==), the same arithmetic per spring. */
static void test_layered_equals_api(void **state)
{
    (void)state;
    struct sim_model_params api, lay;
    sim_model_params_default(&api);
    for (int i = SIM_MEMBER_LHS_PILES; i <= SIM_MEMBER_RHS_PILES; i++)
        api.member[i].diameter_m = 0.6;
    lay = api;
    lay.soil_model = SIM_SOIL_LAYERED;
    lay.n_layers = 30;
    double h = api.elem_len_m;
    for (int i = 1; i <= 30; i++) {
        double z = i * h;
        double tmax = api.tz_K * api.gamma_sub * z * tan(api.tz_delta_deg * M_PI / 180.0);
        lay.layer[i - 1] =
            (struct sim_soil_layer){i == 1 ? 0.0 : z - 0.25, i == 30 ? z : z + 0.25, api.soil_k * z,
                                    tmax / api.z_peak_m * M_PI * 0.6};
    }
    assert_int_equal(sim_model_layers_check(&lay), 0);
    struct sim_model *m1, *m2;
    struct sim_eigen *e1, *e2;
    struct sim_modes r1, r2;
    assert_int_equal(sim_model_new(&api, &m1), 0);
    assert_int_equal(sim_model_new(&lay, &m2), 0);
    assert_int_equal(sim_eigen_new(sim_model_n(m1), sim_model_kd(m1), 6, SIM_EIGEN_DEFAULT, &e1),
                     0);
    assert_int_equal(sim_eigen_new(sim_model_n(m2), sim_model_kd(m2), 6, SIM_EIGEN_DEFAULT, &e2),
                     0);
    assert_int_equal(sim_eigen_solve(e1, m1, &r1), 0);
    assert_int_equal(sim_eigen_solve(e2, m2, &r2), 0);
    for (int k = 0; k < 6; k++)
        assert_true(r1.f_hz[k] == r2.f_hz[k]);
    assert_true(r1.msr == r2.msr);
    /* and a profile that stops above the pile tip is refused */
    lay.layer[29].z_bottom_m = 14.9;
    assert_int_equal(sim_model_layers_check(&lay), 30);
    struct sim_model *bad = NULL;
    assert_int_equal(sim_model_new(&lay, &bad), -EINVAL);
    sim_eigen_free(e1);
    sim_eigen_free(e2);
    sim_model_free(m1);
    sim_model_free(m2);
}

struct bad {
    const char *text;
    const char *msg; /* expected message, exactly */
};

static void test_refusals(void **state)
{
    (void)state;
    static const struct bad cases[] = {
        {"[bridge]\nformat = 2\n",
         "f:2: [bridge] format: '2': this bridge-sim reads format 1 only"},
        {"[geometry]\nspan_left_m = 25\n",
         "f:1: [bridge] format: missing: a bridge file starts with [bridge] format = 1"},
        {"[bridge]\nformat = 1\n[deck]\nei_nm2 = -1\n",
         "f:4: [deck] ei_nm2: -1 out of range (0 < x <= 1e+15)"},
        {"[bridge]\nformat = 1\n[deck]\nei_nm2 = 1,5\n", "f:4: [deck] ei_nm2: '1,5': not a number"},
        {"[bridge]\nformat = 1\n[deck]\nmass = 1\n", "f:4: [deck] mass: unknown key"},
        {"[bridge]\nformat = 1\n[decks]\n", "f:3: unknown section [decks]"},
        {"[bridge]\nformat = 1\n[soil]\nk_n_m3 = 1e7\nk_n_m3 = 2e7\n",
         "f:5: [soil] k_n_m3: given twice (first on line 4)"},
        {"[bridge]\nformat = 1\n[geometry]\nspan_left_m = 22.3\n",
         "f:4: [geometry] span_left_m: 22.3 m is not a multiple of element_m = 0.5 m"},
        {"[bridge]\nformat = 1\n[sensors]\ns1_x_m = 30\n",
         "f:4: [sensors] s1_x_m: 30 m: S1 must be on a deck node (a multiple of 0.5 m) inside the "
         "left span (0 .. 25 m)"},
        {"[bridge]\nformat = 1\n[soil]\npile_tip = glued\n",
         "f:4: [soil] pile_tip: 'glued': expected pinned, fixed or free"},
        {"[bridge]\nformat = 1\n[fit]\nparameter = soil_k, 2e7, 3e7\n",
         "f:4: [fit] parameter: soil_k: the bridge's value 1.63e+07 is outside the bounds 2e+07 .. "
         "3e+07"},
        {"[bridge]\nformat = 1\n[fit]\nparameter = rock_k, 1, 2\n",
         "f:4: [fit] parameter: 'rock_k, 1, 2': unknown parameter (soil_k, z_peak, "
         "spring_multiplier, <member>_ei, <member>_mass)"},
        {"[bridge]\nformat = 1\n[fit]\nparameter = soil_k, 3e7, 2e7\n",
         "f:4: [fit] parameter: bounds 3e+07, 2e+07: need 0 < LOW < HIGH"},
        {"[bridge]\nformat = 1\nthis is not ini\n",
         "f:3: not 'key = value', a [section] or a comment"},
        {"[bridge]\nformat = 1\n[fit]\nparameter = soil_k, 1e7, 3e7\n[fitted]\n"
         "covariance = soil_k, deck_ei, 1\n",
         "f:6: [fitted] covariance: deck_ei is not a [fit] parameter"},
        {"[bridge]\nformat = 1\n[soil]\nmodel = layered\nlayer = 0, 5, 1e7, 1e7\nlayer = 6, 15, "
         "1e7, "
         "1e7\n",
         "f:6: [soil] layer: top 6 m: the layers are contiguous from 0 (this one starts at 5 m)"},
        {"[bridge]\nformat = 1\n[soil]\nmodel = layered\nlayer = 0, 10, 1e7, 1e7\n",
         "f:5: [soil] layer: the profile ends at 10 m, above the deepest spring at 15 m"},
        {"[bridge]\nformat = 1\n[soil]\nmodel = layered\n",
         "f:4: [soil] model: layered: give the profile as layer = Z_TOP_M, Z_BOTTOM_M, K_LATERAL, "
         "K_VERTICAL lines"},
        {"[bridge]\nformat = 1\nname = a;b\n",
         "f:3: [bridge] name: 'a;b': ';', '#' and control characters are not allowed"},
        {"[bridge]\nformat = 1\n[damping]\nmode_a = 2\nmode_b = 2\n",
         "f:5: [damping] mode_b: 2: the two damping modes must differ"},
    };
    for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        struct sim_bridge b;
        memset(&b, 0x5a, sizeof(b));
        struct sim_bridge before = b;
        char err[512] = "";
        assert_int_equal(sim_bridge_parse_string(cases[i].text, "f", &b, err, sizeof(err)),
                         -EINVAL);
        if (strcmp(err, cases[i].msg) != 0)
            fail_msg("case %zu: got '%s', expected '%s'", i, err, cases[i].msg);
        assert_memory_equal(&b, &before, sizeof(b)); /* untouched on failure */
    }
    char err[512];
    struct sim_bridge b;
    assert_int_equal(sim_bridge_read("/nonexistent/x.ini", &b, err, sizeof(err)), -ENOENT);
    assert_string_equal(err, "/nonexistent/x.ini: No such file or directory");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_paper_files_are_defaults),
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_unequal_spans_geometry),
        cmocka_unit_test(test_layered_equals_api),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
