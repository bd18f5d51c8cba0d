/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Model updating (sim_fit) with known answers: observations computed by the model itself at
 * perturbed parameters (a 22 m bridge, soil +20 %, deck EI -20 %) are fitted from the nominal
 * file and give back the perturbed values to the solver's tolerance; a parameter whose effect
 * on the observations is far below their standard errors is reported unidentified, kept at the
 * file's value with the prior's uncertainty; a value the model cannot reach is -EDOM with the
 * output untouched. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <string.h>

#include "sim/sim_bridge.h"
#include "sim/sim_fit.h"

#define DECK_EI (SIM_BRIDGE_MEMBER_EI + SIM_MEMBER_DECK)

static void nominal(struct sim_bridge *b)
{
    sim_bridge_default(b);
    b->p.span_m = 22;
    b->nfit = 2;
    b->fit[0] = (struct sim_bridge_fitparam){SIM_BRIDGE_SOIL_K, 8e6, 32e6};
    b->fit[1] = (struct sim_bridge_fitparam){DECK_EI, 6e10, 1.6e11};
}

/* The model's own outputs at soil x1.2, deck EI x0.8. */
static size_t truth_obs(const int *kinds, size_t n, struct sim_fit_obs *obs)
{
    struct sim_bridge t;
    nominal(&t);
    t.p.soil_k *= 1.2;
    t.p.member[SIM_MEMBER_DECK].ei *= 0.8;
    struct sim_state s;
    sim_state_default(&s);
    double v[SIM_FIT_NKINDS];
    assert_int_equal(sim_fit_model_values(&t.p, &s, v), 0);
    for (size_t i = 0; i < n; i++)
        obs[i] = (struct sim_fit_obs){kinds[i], v[kinds[i]], fabs(v[kinds[i]]) * 1e-3};
    return n;
}

static void test_recovers_known_answer(void **state)
{
    (void)state;
    struct sim_bridge b, out;
    nominal(&b);
    static const int kinds[] = {SIM_FIT_F1, SIM_FIT_MSR, SIM_FIT_F2, SIM_FIT_F3};
    struct sim_fit_obs obs[4];
    truth_obs(kinds, 4, obs);
    struct sim_state s;
    sim_state_default(&s);
    struct sim_fit_report rep;
    assert_int_equal(sim_fit_run(&b, &s, obs, 4, &out, &rep), 0);
    /* solver tolerance: residuals below 1e-5 se, i.e. 1e-8 relative in the observations;
       parameters within 1e-5 relative (the Jacobian's condition amplifies by < 1e3) */
    assert_true(rep.chi2 < 1e-10);
    assert_true(fabs(out.p.soil_k / (16.3e6 * 1.2) - 1) < 1e-5);
    assert_true(fabs(out.p.member[SIM_MEMBER_DECK].ei / (1.032e11 * 0.8) - 1) < 1e-5);
    assert_int_equal(rep.identified[0], 1);
    assert_int_equal(rep.identified[1], 1);
    assert_int_equal(out.fitted, 1);
    /* reported uncertainty: positive, and far below the prior's (the data are 0.1 %) */
    for (int j = 0; j < 2; j++)
        assert_true(rep.rel_se[j] > 0 && rep.rel_se[j] < 0.1);
    /* everything else unchanged */
    assert_true(out.p.span_m == 22 && out.p.member[SIM_MEMBER_PIER].ei == b.p.member[2].ei);
}

static void test_unidentified_parameter(void **state)
{
    (void)state;
    struct sim_bridge b, out;
    nominal(&b);
    /* z_peak of the t-z springs (vertical soil stiffness ~ 1 / z_peak) moves f1 and MSR of the
       sway mode by far less than their 0.1 % standard errors over 1.27 .. 5.08 mm (checked) */
    b.fit[2] = (struct sim_bridge_fitparam){SIM_BRIDGE_Z_PEAK, 1.27e-3, 5.08e-3};
    b.nfit = 3;
    static const int kinds[] = {SIM_FIT_F1, SIM_FIT_MSR};
    struct sim_fit_obs obs[2];
    truth_obs(kinds, 2, obs);
    struct sim_state s;
    sim_state_default(&s);
    /* independent check of the premise: its effect over the bounds, in standard errors */
    struct sim_model_params lo = b.p, hi = b.p;
    lo.z_peak_m = 1.27e-3;
    hi.z_peak_m = 5.08e-3;
    double vl[SIM_FIT_NKINDS], vh[SIM_FIT_NKINDS];
    assert_int_equal(sim_fit_model_values(&lo, &s, vl), 0);
    assert_int_equal(sim_fit_model_values(&hi, &s, vh), 0);
    assert_true(fabs(vh[SIM_FIT_F1] - vl[SIM_FIT_F1]) < 0.5 * obs[0].se);
    assert_true(fabs(vh[SIM_FIT_MSR] - vl[SIM_FIT_MSR]) < 0.5 * obs[1].se);
    struct sim_fit_report rep;
    assert_int_equal(sim_fit_run(&b, &s, obs, 2, &out, &rep), 0);
    assert_int_equal(rep.identified[2], 0);
    assert_int_equal(out.identified[2], 0);
    assert_true(out.p.z_peak_m == 2.54e-3);                     /* not invented */
    if (!(fabs(rep.rel_se[2] - log(4.0) / sqrt(12.0)) < 1e-12)) /* the prior's sd */
        fail_msg("rel_se %.17g", rep.rel_se[2]);
    /* with it fixed at its (true) value the two others are recovered */
    assert_int_equal(rep.identified[0], 1);
    assert_int_equal(rep.identified[1], 1);
    assert_true(fabs(out.p.soil_k / (16.3e6 * 1.2) - 1) < 1e-4);
    assert_true(fabs(out.p.member[SIM_MEMBER_DECK].ei / (1.032e11 * 0.8) - 1) < 1e-4);
}

static void test_unreachable(void **state)
{
    (void)state;
    struct sim_bridge b, out;
    nominal(&b);
    memset(&out, 0x5a, sizeof(out));
    struct sim_bridge before = out;
    /* f1 = 3 Hz: twice the nominal; within the bounds the model reaches about 1.7 Hz */
    struct sim_fit_obs obs[2] = {{SIM_FIT_F1, 3.0, 0.002}, {SIM_FIT_MSR, 0.094, 0.0005}};
    struct sim_state s;
    sim_state_default(&s);
    struct sim_fit_report rep;
    assert_int_equal(sim_fit_run(&b, &s, obs, 2, &out, &rep), -EDOM);
    assert_int_equal(rep.worst_obs, 0);
    assert_true(rep.model[0] < 2.0);
    assert_memory_equal(&out, &before, sizeof(out));
    /* bad input */
    obs[0].se = 0;
    assert_int_equal(sim_fit_run(&b, &s, obs, 2, &out, &rep), -EINVAL);
    b.nfit = 0;
    obs[0].se = 0.002;
    assert_int_equal(sim_fit_run(&b, &s, obs, 2, &out, &rep), -EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_recovers_known_answer),
        cmocka_unit_test(test_unidentified_parameter),
        cmocka_unit_test(test_unreachable),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
