/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The bridge model (sim_model + sim_eigen) against the published numbers of sim/bridge-model.md:
 * f1, f2, the DOF count, Table 3, the temperature effect, the span variants, the sign convention;
 * and the API contracts the dynamics code relies on (state changes keep the numbering, shape
 * functions, ambient DOFs, Rayleigh fit, bad input). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim_eigen.h"
#include "sim/sim_model.h"

#define BAND(ab, kd, i, j) ((ab)[((kd) + (i) - (j)) + (size_t)(j) * ((kd) + 1)])

struct fixture {
    struct sim_model *m;
    struct sim_eigen *e;
};

static int setup(void **state)
{
    struct fixture *f = calloc(1, sizeof(*f));
    struct sim_model_params p;
    sim_model_params_default(&p);
    if (!f || sim_model_new(&p, &f->m) < 0 ||
        sim_eigen_new(sim_model_n(f->m), sim_model_kd(f->m), 6, SIM_EIGEN_DEFAULT, &f->e) < 0)
        return -1;
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    struct fixture *f = *state;
    sim_eigen_free(f->e);
    sim_model_free(f->m);
    free(f);
    return 0;
}

static void solve_at(struct fixture *f, double scour, const struct sim_temps *t,
                     struct sim_modes *md)
{
    struct sim_state s;
    sim_state_default(&s);
    s.scour_m = scour;
    if (t)
        s.temp = *t;
    assert_int_equal(sim_model_set_state(f->m, &s), 0);
    assert_int_equal(sim_eigen_solve(f->e, f->m, md), 0);
}

/* sim/bridge-model.md: 227 nodes, 681 nodal DOFs, 861 with the 180 spring ground DOFs (the
 * published n); each scour step removes two springs. 675 free DOFs (6 pinned at the tips), kd = 8
 * from the interleaved numbering. Exact integers. */
static void test_dof_count(void **state)
{
    struct fixture *f = *state;
    struct sim_modes md;
    solve_at(f, 0.0, NULL, &md);
    assert_int_equal(sim_model_node_count(f->m), 227);
    assert_int_equal(sim_model_nodal_dofs(f->m), 681);
    assert_int_equal(sim_model_spring_count(f->m), 180);
    assert_int_equal(sim_model_ndof(f->m), 861);
    assert_int_equal(sim_model_n(f->m), 675);
    assert_int_equal(sim_model_kd(f->m), 8);
    solve_at(f, 5.0, NULL, &md);
    assert_int_equal(sim_model_ndof(f->m), 861 - 20);
}

/* Published eigen analysis (unscoured, T0): f1 = 1.43 Hz, f2 = 5.61 Hz, each within 1 %; the
 * independent prototype's f1..f4 = 1.425, 5.604, 7.697, 12.038 Hz (3-4 digits: 0.1 %). */
static void test_published_frequencies(void **state)
{
    struct fixture *f = *state;
    struct sim_modes md;
    solve_at(f, 0.0, NULL, &md);
    assert_true(fabs(md.f_hz[0] / 1.43 - 1.0) < 0.01);
    assert_true(fabs(md.f_hz[1] / 5.61 - 1.0) < 0.01);
    const double proto[4] = {1.425, 5.604, 7.697, 12.038};
    for (int k = 0; k < 4; k++)
        assert_true(fabs(md.f_hz[k] / proto[k] - 1.0) < 1e-3);
    assert_int_equal(md.sway, 0);
    for (int k = 1; k < md.nmodes; k++)
        assert_true(md.f_hz[k] > md.f_hz[k - 1]);
}

/* Table 3: MSR vs pier scour depth, every value within 3 %; the relative change at 5 m within
 * 1.5 percentage points of -49.1 %. Sign convention (sim/bridge-model.md): MSR > 0, S3/S2 < 0. */
static void test_table3(void **state)
{
    struct fixture *f = *state;
    const double msr[11] = {0.095, 0.094, 0.091, 0.086,  0.082, 0.076,
                            0.071, 0.065, 0.059, 0.0537, 0.0484};
    struct sim_modes md;
    double msr0 = 0.0, f_prev = 1e9, msr_prev = 1e9;
    for (int i = 0; i <= 10; i++) {
        solve_at(f, 0.5 * i, NULL, &md);
        if (i == 0)
            msr0 = md.msr;
        assert_true(md.msr > 0.0);
        assert_true(md.msr_s3 < 0.0);
        assert_true(fabs(md.msr / msr[i] - 1.0) < 0.03);
        /* scour deepens: both fall (the Table 8 'scour' signature) */
        assert_true(md.msr < msr_prev);
        assert_true(md.f_sway_hz < f_prev);
        msr_prev = md.msr;
        f_prev = md.f_sway_hz;
    }
    double change = 100.0 * (md.msr / msr0 - 1.0);
    assert_true(fabs(change - (-49.1)) < 1.5);
    /* S3/S2 about -0.093 unscoured (sim/bridge-model.md, 2 digits: 3 %) */
    solve_at(f, 0.0, NULL, &md);
    assert_true(fabs(md.msr_s3 / -0.093 - 1.0) < 0.03);
}

/* Temperature (Eq. 6, Table 5's T_k): frequency falls and MSR rises from T0 to T_k. And an exact
 * check of Eq. 6: with every member at 30 degC every structural stiffness is scaled by
 * c = 1 + beta 20 (the soil is not), so K equals c times the K of a T0 model whose springs are
 * divided by c: every frequency scales by sqrt(c) and the MSR is the same (1e-9 and 1e-7:
 * round-off of the iterative solver). */
static void test_temperature(void **state)
{
    struct fixture *f = *state;
    struct sim_modes m0, mk, mu;
    solve_at(f, 0.0, NULL, &m0);
    struct sim_temps tk;
    sim_temps_tk(&tk);
    solve_at(f, 0.0, &tk, &mk);
    assert_true(mk.f_sway_hz < m0.f_sway_hz);
    assert_true(mk.msr > m0.msr);
    struct sim_temps tu = {30.0, 30.0, 30.0, 30.0};
    solve_at(f, 0.0, &tu, &mu);
    double c = 1.0 - 0.0118 * 20.0;
    struct sim_model_params p;
    sim_model_params_default(&p);
    p.spring_multiplier = 1.0 / c;
    struct sim_model *m = NULL;
    struct sim_eigen *e = NULL;
    struct sim_modes mb;
    assert_int_equal(sim_model_new(&p, &m), 0);
    assert_int_equal(sim_eigen_new(sim_model_n(m), sim_model_kd(m), 6, SIM_EIGEN_DEFAULT, &e), 0);
    assert_int_equal(sim_eigen_solve(e, m, &mb), 0);
    for (int k = 0; k < 6; k++)
        assert_true(fabs(mu.f_hz[k] / (mb.f_hz[k] * sqrt(c)) - 1.0) < 1e-9);
    assert_true(fabs(mu.msr / mb.msr - 1.0) < 1e-7);
    sim_eigen_free(e);
    sim_model_free(m);
}

/* Span variants 20 m and 30 m (same sections): they build, and f1 is ordered 30 < 25 < 20 m
 * (a longer, heavier deck on the same supports sways slower). */
static void test_spans(void **state)
{
    (void)state;
    double f1[3];
    const double spans[3] = {20.0, 25.0, 30.0};
    for (int i = 0; i < 3; i++) {
        struct sim_model_params p;
        sim_model_params_default(&p);
        p.span_m = spans[i];
        struct sim_model *m = NULL;
        struct sim_eigen *e = NULL;
        struct sim_modes md;
        assert_int_equal(sim_model_new(&p, &m), 0);
        assert_int_equal(sim_model_nodal_dofs(m), 3 * (4 * (int)spans[i] + 1 + 126));
        assert_int_equal(sim_eigen_new(sim_model_n(m), sim_model_kd(m), 6, SIM_EIGEN_DEFAULT, &e),
                         0);
        assert_int_equal(sim_eigen_solve(e, m, &md), 0);
        f1[i] = md.f_sway_hz;
        assert_true(md.msr > 0.0 && md.msr_s3 < 0.0);
        sim_eigen_free(e);
        sim_model_free(m);
    }
    assert_true(f1[2] < f1[1] && f1[1] < f1[0]);
}

/* The sway mode is chosen by pier-top participation, not rank. On a bridge whose supports are
 * 1000x stiffer the sway mode is no longer the first; the solver's pick must be the mode with
 * the largest horizontal effective mass (phi' M r_x)^2, an independent criterion computed here. */
static void test_sway_not_rank(void **state)
{
    (void)state;
    struct sim_model_params p;
    sim_model_params_default(&p);
    for (int i = SIM_MEMBER_LHS_COLUMNS; i < SIM_MEMBER_COUNT; i++)
        p.member[i].ei *= 1000.0;
    p.spring_multiplier = 1000.0;
    struct sim_model *m = NULL;
    struct sim_eigen *e = NULL;
    struct sim_modes md;
    assert_int_equal(sim_model_new(&p, &m), 0);
    int n = sim_model_n(m), kd = sim_model_kd(m);
    assert_int_equal(sim_eigen_new(n, kd, 6, SIM_EIGEN_DEFAULT, &e), 0);
    assert_int_equal(sim_eigen_solve(e, m, &md), 0);
    assert_true(md.sway > 0);
    double *rx = calloc((size_t)n, sizeof(double)), *mr = calloc((size_t)n, sizeof(double));
    for (int node = 0; node < sim_model_node_count(m); node++) {
        int d = sim_model_dof(m, node, SIM_DOF_U);
        if (d >= 0)
            rx[d] = 1.0;
    }
    const double *mb = sim_model_m_band(m);
    for (int j = 0; j < n; j++)
        for (int i = j - kd < 0 ? 0 : j - kd; i <= j; i++) {
            mr[i] += BAND(mb, kd, i, j) * rx[j];
            if (i != j)
                mr[j] += BAND(mb, kd, i, j) * rx[i];
        }
    int best = -1;
    double best_g = 0.0;
    for (int k = 0; k < md.nmodes; k++) {
        double g = 0.0;
        for (int i = 0; i < n; i++)
            g += md.phi[(size_t)k * n + i] * mr[i];
        if (g * g > best_g) {
            best_g = g * g;
            best = k;
        }
    }
    assert_int_equal(md.sway, best);
    free(rx);
    free(mr);
    sim_eigen_free(e);
    sim_model_free(m);
}

/* A state change re-assembles K only: M is bit-identical, the numbering (every node's DOF
 * indices, the sensors, the ambient list) is unchanged, and returning to the first state gives
 * K back bit for bit. */
static void test_state_keeps_numbering(void **state)
{
    struct fixture *f = *state;
    struct sim_state s;
    sim_state_default(&s);
    assert_int_equal(sim_model_set_state(f->m, &s), 0);
    int n = sim_model_n(f->m), kd = sim_model_kd(f->m), nn = sim_model_node_count(f->m);
    size_t band = (size_t)(kd + 1) * n;
    double *k0 = malloc(band * sizeof(double)), *m0 = malloc(band * sizeof(double));
    int *map0 = malloc((size_t)nn * 3 * sizeof(int));
    memcpy(k0, sim_model_k_band(f->m), band * sizeof(double));
    memcpy(m0, sim_model_m_band(f->m), band * sizeof(double));
    for (int i = 0; i < nn * 3; i++)
        map0[i] = sim_model_dof(f->m, i / 3, (enum sim_dof)(i % 3));
    int s2 = sim_model_sensor_dof(f->m, SIM_S2);
    s.scour_m = 3.0;
    sim_temps_tk(&s.temp);
    assert_int_equal(sim_model_set_state(f->m, &s), 0);
    assert_int_equal(sim_model_n(f->m), n);
    assert_int_equal(sim_model_kd(f->m), kd);
    assert_memory_equal(m0, sim_model_m_band(f->m), band * sizeof(double));
    assert_memory_not_equal(k0, sim_model_k_band(f->m), band * sizeof(double));
    for (int i = 0; i < nn * 3; i++)
        assert_int_equal(map0[i], sim_model_dof(f->m, i / 3, (enum sim_dof)(i % 3)));
    assert_int_equal(s2, sim_model_sensor_dof(f->m, SIM_S2));
    sim_state_default(&s);
    assert_int_equal(sim_model_set_state(f->m, &s), 0);
    assert_memory_equal(k0, sim_model_k_band(f->m), band * sizeof(double));
    free(k0);
    free(m0);
    free(map0);
}

/* Sensors sit where sim/bridge-model.md puts them: S1 v at x = 12.5 m, S2 u at the pier top (x =
 * 25, y = 0), S3 v at x = 37.5 m (exact coordinates). */
static void test_sensors(void **state)
{
    struct fixture *f = *state;
    const int *nodes;
    const double *xs;
    int nd = sim_model_deck_nodes(f->m, &nodes, &xs);
    assert_int_equal(nd, 101);
    const double want_x[3] = {12.5, 25.0, 37.5};
    const enum sim_dof want_c[3] = {SIM_DOF_V, SIM_DOF_U, SIM_DOF_V};
    for (int s = 0; s < SIM_SENSOR_COUNT; s++) {
        int d = sim_model_sensor_dof(f->m, (enum sim_sensor)s), found = 0;
        for (int node = 0; node < sim_model_node_count(f->m); node++) {
            double x, y;
            assert_int_equal(sim_model_node_xy(f->m, node, &x, &y), 0);
            if (sim_model_dof(f->m, node, want_c[s]) == d) {
                assert_true(x == want_x[s] && y == 0.0);
                found = 1;
            }
        }
        assert_true(found);
    }
    assert_int_equal(sim_model_sensor_dof(f->m, SIM_SENSOR_COUNT), -EINVAL);
}

/* Ambient DOFs: every deck u and v (2 x 101) and the 12 pier column u DOFs below the joint:
 * 214, ascending, all free, none on an abutment column or a pile (x = 0 or 50 below the deck,
 * or y < -6). */
static void test_ambient_dofs(void **state)
{
    struct fixture *f = *state;
    const int *a;
    int na = sim_model_ambient_dofs(f->m, &a);
    assert_int_equal(na, 2 * 101 + 12);
    for (int i = 1; i < na; i++)
        assert_true(a[i] > a[i - 1]);
    for (int node = 0; node < sim_model_node_count(f->m); node++) {
        double x, y;
        sim_model_node_xy(f->m, node, &x, &y);
        for (int c = 0; c < 3; c++) {
            int d = sim_model_dof(f->m, node, (enum sim_dof)c), in = 0;
            for (int i = 0; i < na; i++)
                in |= a[i] == d;
            int want = (y == 0.0 && c != SIM_DOF_THETA) ||
                       (x == 25.0 && y < 0.0 && y >= -6.0 && c == SIM_DOF_U);
            assert_int_equal(in, want);
        }
    }
}

/* Hermitian point load: the consistent nodal loads of F at x are statically equivalent to F
 * (sum of forces = F, moment about the element's left node = F (x - x_a)), the deck
 * displacement at a node is that node's v, and the load/displacement pair is reciprocal:
 * sum f u = F v(x) for any u (1e-12 relative: round-off). */
static void test_deck_shape(void **state)
{
    struct fixture *f = *state;
    int n = sim_model_n(f->m);
    double *fv = calloc((size_t)n, sizeof(double)), *u = calloc((size_t)n, sizeof(double));
    for (int i = 0; i < n; i++)
        u[i] = sin(0.37 * i) * 1e-3;
    const double xs[4] = {0.0, 12.3, 25.0, 49.99};
    for (int t = 0; t < 4; t++) {
        int idx[4];
        double w[4];
        double x = xs[t], F = -5e4;
        assert_int_equal(sim_model_deck_shape(f->m, x, idx, w), 4);
        double xa = floor(x / 0.5) * 0.5;
        if (xa > 49.5)
            xa = 49.5;
        assert_true(fabs(w[0] + w[2] - 1.0) < 1e-12);
        assert_true(fabs(w[1] + w[3] + 0.5 * w[2] - (x - xa)) < 1e-12);
        memset(fv, 0, (size_t)n * sizeof(double));
        assert_int_equal(sim_model_deck_point_load(f->m, x, F, fv), 0);
        double work = 0.0;
        for (int i = 0; i < n; i++)
            work += fv[i] * u[i];
        double v = sim_model_deck_v_at(f->m, x, u);
        assert_true(fabs(work - F * v) <= 1e-12 * fabs(F) * 1e-3);
    }
    /* at a node, v is that node's DOF */
    const int *nodes;
    sim_model_deck_nodes(f->m, &nodes, NULL);
    assert_true(sim_model_deck_v_at(f->m, 12.5, u) == u[sim_model_dof(f->m, nodes[25], SIM_DOF_V)]);
    /* off the deck: nothing */
    int idx[4];
    double w[4];
    assert_int_equal(sim_model_deck_shape(f->m, -0.1, idx, w), 0);
    assert_int_equal(sim_model_deck_shape(f->m, 50.1, idx, w), 0);
    assert_int_equal(sim_model_deck_shape(f->m, NAN, idx, w), -EINVAL);
    free(fv);
    free(u);
}

/* Rayleigh damping: zeta(omega) = a0 / (2 omega) + a1 omega / 2 equals 2 % at the two lowest
 * modes of the unscoured T0 state (1e-9), and stays fixed by default when the state changes;
 * with SIM_DAMPING_CURRENT it is refitted to the new state. */
static void test_rayleigh(void **state)
{
    struct fixture *f = *state;
    struct sim_modes md;
    solve_at(f, 0.0, NULL, &md);
    double a0, a1;
    sim_model_rayleigh(f->m, &a0, &a1);
    for (int k = 0; k < 2; k++) {
        double w = md.omega[k];
        assert_true(fabs(a0 / (2 * w) + a1 * w / 2 - 0.02) < 1e-9);
    }
    solve_at(f, 4.0, NULL, &md);
    double b0, b1;
    sim_model_rayleigh(f->m, &b0, &b1);
    assert_true(b0 == a0 && b1 == a1);

    struct sim_model_params p;
    sim_model_params_default(&p);
    p.damping_ref = SIM_DAMPING_CURRENT;
    struct sim_model *m = NULL;
    assert_int_equal(sim_model_new(&p, &m), 0);
    struct sim_state s;
    sim_state_default(&s);
    s.scour_m = 4.0;
    assert_int_equal(sim_model_set_state(m, &s), 0);
    sim_model_rayleigh(m, &b0, &b1);
    for (int k = 0; k < 2; k++) {
        double w = md.omega[k];
        assert_true(fabs(b0 / (2 * w) + b1 * w / 2 - 0.02) < 1e-9);
    }
    assert_true(b0 < a0);
    sim_model_free(m);
}

/* Bad input is rejected and leaves the model unchanged. */
static void test_bad_input(void **state)
{
    struct fixture *f = *state;
    struct sim_state s;
    sim_state_default(&s);
    assert_int_equal(sim_model_set_state(f->m, &s), 0);
    const double bad_scour[] = {-0.5, 0.25, 1.3, 15.5, NAN, INFINITY};
    for (size_t i = 0; i < sizeof(bad_scour) / sizeof(bad_scour[0]); i++) {
        s.scour_m = bad_scour[i];
        assert_int_equal(sim_model_set_state(f->m, &s), -EINVAL);
    }
    sim_state_default(&s);
    s.temp.deck_c = 150.0;
    assert_int_equal(sim_model_set_state(f->m, &s), -EINVAL);
    struct sim_state now;
    sim_model_state(f->m, &now);
    assert_true(now.scour_m == 0.0 && now.temp.deck_c == 10.0);
    assert_int_equal(sim_model_spring_count(f->m), 180);

    struct sim_temps t;
    assert_int_equal(sim_temps_parse("Tk", NULL, &t), 0);
    assert_true(t.deck_c == 26.5 && t.pier_c == 26.5 && t.abutment_c == 19.25 && t.pile_c == 10);
    assert_int_equal(sim_temps_parse("deck=20.5,piles=4", NULL, &t), 0);
    assert_true(t.deck_c == 20.5 && t.pile_c == 4.0 && t.pier_c == 10.0);
    const char *bad_t[] = {"", "T1", "deck", "deck=", "deck=abc", "deck=5x", "sky=5", "deck=5,",
                           "deck=200", "deck=nan", ",deck=5",
                           /* the one number rule (drivers/drv_text.h): no hex, no blanks */
                           "deck=0x1A", "deck= 5", "deck=5 "};
    for (size_t i = 0; i < sizeof(bad_t) / sizeof(bad_t[0]); i++)
        assert_int_equal(sim_temps_parse(bad_t[i], NULL, &t), -EINVAL);

    struct sim_model_params p;
    struct sim_model *m = NULL;
    sim_model_params_default(&p);
    p.span_m = 25.3; /* off the mesh */
    assert_int_equal(sim_model_new(&p, &m), -EINVAL);
    sim_model_params_default(&p);
    p.elem_len_m = 0.0;
    assert_int_equal(sim_model_new(&p, &m), -EINVAL);
    sim_model_params_default(&p);
    p.member[SIM_MEMBER_PIER].ei = -1.0;
    assert_int_equal(sim_model_new(&p, &m), -EINVAL);
    assert_null(m);
    assert_int_equal(sim_model_dof(f->m, -1, SIM_DOF_U), -EINVAL);
    assert_int_equal(sim_model_dof(f->m, 0, (enum sim_dof)3), -EINVAL);
    /* the last node, the RHS pile tip, is pinned: u, v constrained, theta free */
    int tip = sim_model_node_count(f->m) - 1;
    assert_int_equal(sim_model_dof(f->m, tip, SIM_DOF_U), -ENOENT);
    assert_true(sim_model_dof(f->m, tip, SIM_DOF_THETA) >= 0);
    assert_null(sim_model_free(NULL));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dof_count),
        cmocka_unit_test(test_published_frequencies),
        cmocka_unit_test(test_table3),
        cmocka_unit_test(test_temperature),
        cmocka_unit_test(test_spans),
        cmocka_unit_test(test_sway_not_rank),
        cmocka_unit_test(test_state_keeps_numbering),
        cmocka_unit_test(test_sensors),
        cmocka_unit_test(test_ambient_dofs),
        cmocka_unit_test(test_deck_shape),
        cmocka_unit_test(test_rayleigh),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
