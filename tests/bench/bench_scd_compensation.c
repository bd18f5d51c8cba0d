/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* bench_scd_compensation: the study of the temperature compensation's operating point (issue 11,
 * part 2), on synthetic windows through the real decision engine (scd_decision with
 * scd_pipeline_decision_params of the default config, [compensation] mode set per column).
 *
 * The bridge (the bridge-sim modes table, changes vs the healthy bridge at 10 degC, taken as
 * linear in the member temperatures): deck +8 degC: f1 -0.60 %, f2 -3.99 %, f3 -4.01 %, MSR
 * +8.07 %; pier +8 degC: f1 -1.10 %, f2 -0.24 %, f3 -0.10 %, MSR -4.65 %; abutments +8 degC: f1
 * -0.58 %, MSR +1.38 %; scour 1.0 m: f1 -2.23 %, f2 -0.20 %, MSR -4.83 % (f3 taken as -0.10 %).
 * The weather: air 10 degC + a daily cycle whose amplitude is drawn per day from [3, 7] degC,
 * with a daily mean that wanders (a random walk of 1 degC per day) and 0.3 degC of weather
 * noise per window; the members follow the air through first-order lags: deck 2 h, abutments
 * 6 h, pier 8 h (the pier's thermal mass). The nodes report the air temperature (0.1 degC
 * sensor scatter, 0.01 degC steps): the compensation must find the lags itself. Segments: f1
 * and MSR with the simulator's segment scatter at SNR 20 (COV 0.96 % and 3.8 %, independent,
 * 10 per window); f2 and f3 window means with 0.23 % scatter (measured: scour-analyze --candump
 * on bridge-sim output of the healthy bridge at SNR 20, std of 8 window means).
 *
 * Per mode (off, covariates, output-only) and parameter set: RUNS runs, each a commissioning
 * (the mode's training, 5 windows for off), HEALTHY monitoring windows (false scour verdicts,
 * false scour alerts, windows without a verdict because outside the training range), then 1.0 m
 * of scour at a random time of day for a day (P(scour verdict within 2 windows), P(scour alert
 * by window 3), runs in which the alert cleared while the scour was there).
 *
 *   make BUILD=build build/bench/bench_scd_compensation && build/bench/bench_scd_compensation
 *   (about 20 s; --runs N, --healthy N)
 */
#include "daemon/lib/scd_config.h"
#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_pipeline.h"
#include "tests/unit/test_scd_decision_rng.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NSEG  10
#define WIN_S 1000.0
#define DAY_W 86.4

struct weather {
    struct trng g;
    double amp, mean; /* today's */
    long day;
    double air, deck, pier, abut; /* degC */
};

static void weather_init(struct weather *w, uint64_t seed)
{
    trng_seed(&w->g, seed);
    w->day = -1;
    w->amp = 0.0;
    w->mean = 10.0;
    w->air = w->deck = w->pier = w->abut = 10.0;
}

static void weather_step(struct weather *w, long k, double phase)
{
    long day = (long)floor(k / DAY_W);
    if (day != w->day) {
        w->day = day;
        w->amp = 3.0 + 4.0 * trng_uniform(&w->g);
        w->mean += trng_normal(&w->g);
    }
    w->air = w->mean + w->amp * sin(2.0 * M_PI * k / DAY_W + phase) + 0.3 * trng_normal(&w->g);
    w->deck += -expm1(-WIN_S / (2 * 3600.0)) * (w->air - w->deck);
    w->abut += -expm1(-WIN_S / (6 * 3600.0)) * (w->air - w->abut);
    w->pier += -expm1(-WIN_S / (8 * 3600.0)) * (w->air - w->pier);
}

/* One window of the bridge in weather w with scour s (0 or 1 m) into the engine. */
static bool no_temps; /* the nodes report no temperature (the auto rows marked so) */

static void window(struct scd_decision *d, struct weather *w, uint64_t seq, double s,
                   struct scd_decision_result *r)
{
    double dd = w->deck - 10.0, dp = w->pier - 10.0, da = w->abut - 10.0;
    double rf = (-0.0060 * dd - 0.0110 * dp - 0.0058 * da) / 8.0 - 0.0223 * s;
    double rm = (0.0807 * dd - 0.0465 * dp + 0.0138 * da) / 8.0 - 0.0483 * s;
    double r2 = (-0.0399 * dd - 0.0024 * dp) / 8.0 - 0.0020 * s;
    double r3 = (-0.0401 * dd - 0.0010 * dp) / 8.0 - 0.0010 * s;
    double f[NSEG], m[NSEG], t[3];
    for (int i = 0; i < NSEG; i++) {
        f[i] = 1.4247 * (1 + rf) * (1 + 0.0096 * trng_normal(&w->g));
        m[i] = 0.09488 * (1 + rm) * (1 + 0.038 * trng_normal(&w->g));
    }
    for (int i = 0; i < 3; i++)
        t[i] = no_temps ? NAN : round(100.0 * (w->air + 0.1 * trng_normal(&w->g))) / 100.0;
    struct scd_decision_window win = {
        .seq = seq,
        .f_hz = f,
        .msr = m,
        .n_valid = NSEG,
        .temp_c = t,
        .n_temp = 3,
        .f2_hz = 5.6043 * (1 + r2) * (1 + 0.0023 * trng_normal(&w->g)),
        .f3_hz = 7.6969 * (1 + r3) * (1 + 0.0023 * trng_normal(&w->g)),
    };
    if (scd_decision_step(d, &win, r) < 0)
        abort();
}

static bool scour_event(const struct scd_decision_result *r, enum scd_decision_event_type t)
{
    for (size_t i = 0; i < r->n_events; i++)
        if (r->events[i].cls == SCD_DECISION_SCOUR && r->events[i].type == t)
            return true;
    return false;
}

struct res {
    long healthy, verdicts, scour_v, scour_a, outside;
    int runs, det2, alert3, cleared, never_trained;
};

static void run_cell(const struct scd_config *cfg, int runs, int healthy, uint64_t seed0,
                     struct res *res)
{
    memset(res, 0, sizeof(*res));
    struct scd_decision_params p;
    scd_pipeline_decision_params(cfg, &p);
    for (int run = 0; run < runs; run++) {
        struct scd_decision *d;
        if (scd_decision_new(&p, &d) < 0)
            abort();
        struct weather w;
        weather_init(&w, seed0 * 7919u + (uint64_t)run);
        double phase = 2 * M_PI * trng_uniform(&w.g);
        struct scd_decision_result r;
        uint64_t seq = 1;
        long k = 0;
        /* commissioning: the baseline, and the training when compensating */
        unsigned train = p.comp.mode != SCD_ENVCOMP_OFF ? p.comp.train_windows + 1 : 0;
        while (!scd_decision_baseline_ready(d) || k < (long)train) {
            weather_step(&w, k++, phase);
            window(d, &w, seq++, 0, &r);
        }
        if (p.comp.mode != SCD_ENVCOMP_OFF && !scd_envcomp_trained(scd_decision_envcomp(d)))
            res->never_trained++;
        for (int i = 0; i < healthy; i++) {
            weather_step(&w, k++, phase);
            window(d, &w, seq++, 0, &r);
            res->healthy++;
            if (r.comp.status == SCD_ENVCOMP_ST_OUTSIDE_RANGE)
                res->outside++;
            if (r.cls == SCD_DECISION_INVALID)
                continue;
            res->verdicts++;
            res->scour_v += r.cls == SCD_DECISION_SCOUR;
            res->scour_a += scour_event(&r, SCD_DECISION_EV_RAISED);
        }
        /* scour at a random time of day, for a day */
        long skip = (long)(DAY_W * trng_uniform(&w.g));
        for (long i = 0; i < skip; i++) {
            weather_step(&w, k++, phase);
            window(d, &w, seq++, 0, &r);
        }
        struct scd_decision_alert a;
        scd_decision_alert_get(d, SCD_DECISION_SCOUR, &a);
        bool pre = a.active; /* a false alert before the scour: not a detection */
        int first_v = -1, first_a = -1, cleared = 0, n = 0;
        for (int i = 0; i < 87; i++) {
            weather_step(&w, k++, phase);
            window(d, &w, seq++, 1.0, &r);
            if (r.cls == SCD_DECISION_INVALID)
                continue; /* no verdict: counts for neither */
            if (r.cls_baseline == SCD_DECISION_SCOUR && first_v < 0)
                first_v = n;
            if (scour_event(&r, SCD_DECISION_EV_RAISED) && first_a < 0)
                first_a = n;
            if (scour_event(&r, SCD_DECISION_EV_CLEARED))
                cleared = 1;
            n++;
        }
        res->runs++;
        res->det2 += first_v >= 0 && first_v <= 1;
        res->alert3 += (first_a >= 0 && first_a <= 2) || (pre && first_a < 0);
        res->cleared += cleared;
        scd_decision_free(d);
    }
}

int main(int argc, char **argv)
{
    int runs = 200, healthy = 3 * 87;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (strcmp(argv[i], "--runs") == 0)
            runs = atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--healthy") == 0)
            healthy = atoi(argv[i + 1]);
    }
    printf("# bench_scd_compensation: %d runs per row, %d healthy monitoring windows each, then "
           "1.0 m of scour for a day\n",
           runs, healthy);
    printf("%-16s %6s %6s %6s | %8s %8s %8s | %6s %6s %8s | %s\n", "mode", "train", "margin",
           "ridge", "scour/k", "alert/k", "novrd/k", "P<=2", "A<=3", "cleared", "untrained");
    static const struct {
        enum scd_cfg_comp_mode mode;
        bool no_temps;
        double train_h, margin, ridge;
    } rows[] = {
        {SCD_CFG_COMP_OFF, false, 0, 0, 0},
        {SCD_CFG_COMP_COVARIATES, false, 24, 1, 0.01},
        {SCD_CFG_COMP_COVARIATES, false, 24, 2, 0.01},
        {SCD_CFG_COMP_COVARIATES, false, 48, 1, 0.01},
        {SCD_CFG_COMP_COVARIATES, false, 48, 2, 0.01},
        {SCD_CFG_COMP_COVARIATES, false, 48, 3, 0.01},
        {SCD_CFG_COMP_COVARIATES, false, 72, 2, 0.01},
        {SCD_CFG_COMP_COVARIATES, false, 48, 2, 0.0},
        {SCD_CFG_COMP_COVARIATES, false, 48, 2, 0.1},
        {SCD_CFG_COMP_OUTPUT_ONLY, false, 24, 0.005, 0.01},
        {SCD_CFG_COMP_OUTPUT_ONLY, false, 48, 0.005, 0.01},
        {SCD_CFG_COMP_OUTPUT_ONLY, false, 48, 0.01, 0.01},
        {SCD_CFG_COMP_OUTPUT_ONLY, false, 72, 0.01, 0.01},
        {SCD_CFG_COMP_AUTO, false, 48, 2, 0.01},
        {SCD_CFG_COMP_AUTO, true, 48, 0.01, 0.01},
    };
    for (size_t i = 0; i < sizeof(rows) / sizeof(rows[0]); i++) {
        struct scd_config cfg;
        scd_config_defaults(&cfg);
        cfg.compensation.mode = rows[i].mode;
        no_temps = rows[i].no_temps;
        if (rows[i].mode != SCD_CFG_COMP_OFF) {
            cfg.compensation.training_h = rows[i].train_h;
            cfg.compensation.ridge = rows[i].ridge;
            if (rows[i].mode == SCD_CFG_COMP_COVARIATES ||
                (rows[i].mode == SCD_CFG_COMP_AUTO && !no_temps))
                cfg.compensation.range_margin_c = rows[i].margin;
            else
                cfg.compensation.range_margin_rel = rows[i].margin;
        }
        struct res r;
        run_cell(&cfg, runs, healthy, 1 + i, &r);
        const char *names[] = {"off", "covariates", "output-only", "auto"};
        char name[32];
        snprintf(name, sizeof(name), "%s%s", names[rows[i].mode], no_temps ? ",no-T" : "");
        printf("%-16s %6.0f %6g %6g | %8.2f %8.2f %8.1f | %6.3f %6.3f %8d | %d\n", name,
               rows[i].train_h, rows[i].margin, rows[i].ridge,
               r.verdicts ? 1000.0 * r.scour_v / r.verdicts : NAN,
               r.verdicts ? 1000.0 * r.scour_a / r.verdicts : NAN,
               r.healthy ? 1000.0 * r.outside / r.healthy : NAN, (double)r.det2 / r.runs,
               (double)r.alert3 / r.runs, r.cleared, r.never_trained);
        fflush(stdout);
    }
    return 0;
}
