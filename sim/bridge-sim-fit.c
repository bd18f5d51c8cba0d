/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* bridge-sim fit: model updating from commissioning measurements (sim/sim_fit.h).
 *
 *   bridge-sim fit --bridge FILE (--measured FILE | --history FILE) --output FILE
 *                  [--temperature SPEC] [--min-windows N]
 *
 * --measured: one observation per line, "NAME VALUE SE" (NAME f1, f2, f3, msr, msr_s3; '#'
 * comments). --history: scourd's history.jsonl; the windows of class "baseline" (complete, with
 * f_mean and msr_mean) give f1 and msr as the mean of the window means, standard error = their
 * standard deviation / sqrt(windows). The fitted bridge file is written atomically, and only
 * when the fit succeeded.
 */
#include "sim/bridge-sim-fit.h"

#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sysexits.h>

#include "drivers/drv_text.h"
#include "sim/sim_bridge.h"
#include "sim/sim_fit.h"

#define MIN_WINDOWS_DEFAULT 3
#define LINE_MAX_LEN        512

static const char fit_usage[] =
    "usage: bridge-sim fit --bridge FILE (--measured FILE | --history FILE) --output FILE\n"
    "                      [--reference-history FILE] [--temperature SPEC] [--min-windows N]\n"
    "\n"
    "Adjusts the [fit] parameters of the bridge file so that the model's modal quantities\n"
    "match the measured ones; writes the fitted bridge file (with the parameters'\n"
    "covariance) and reports the residuals and which parameters the data could pin.\n"
    "\n"
    "  --bridge FILE        the bridge description, with a [fit] section\n"
    "  --measured FILE      lines 'NAME VALUE SE', NAME f1 (sway mode), f2, f3, msr, msr_s3\n"
    "  --history FILE       scourd's history.jsonl: its baseline windows give f1 and msr\n"
    "  --reference-history FILE  the same pipeline's windows for a simulation of the\n"
    "                       file's own model: its measured / eigen ratios (the estimator's\n"
    "                       bias) correct the measurements\n"
    "  --min-windows N      fewest baseline windows accepted (default 3)\n"
    "  --temperature SPEC   member temperatures during commissioning (default T0)\n"
    "  --output FILE        the fitted bridge file (written only on success)\n";

static int fail(const char *fmt, const char *a, const char *b)
{
    fprintf(stderr, "bridge-sim fit: ");
    fprintf(stderr, fmt, a, b);
    fputc('\n', stderr);
    return -EINVAL;
}

static int read_measured(const char *path, struct sim_fit_obs *obs, size_t *ret_n)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return fail("%s: %s", path, strerror(errno));
    char line[LINE_MAX_LEN];
    unsigned ln = 0;
    size_t n = 0;
    int r = 0;
    while (r == 0 && fgets(line, sizeof(line), f)) {
        ln++;
        char *hash = strchr(line, '#');
        if (hash)
            *hash = '\0';
        char *save = NULL, *w[4] = {0};
        int nw = 0;
        for (char *t = strtok_r(line, " \t\r\n", &save); t && nw < 4;
             t = strtok_r(NULL, " \t\r\n", &save))
            w[nw++] = t;
        if (nw == 0)
            continue;
        char where[300];
        snprintf(where, sizeof(where), "%s:%u", path, ln);
        int kind = nw == 3 ? sim_fit_kind_find(w[0]) : -EINVAL;
        double v, se;
        if (nw != 3)
            r = fail("%s: expected 'NAME VALUE SE'%s", where, "");
        else if (kind < 0)
            r = fail("%s: unknown quantity '%s' (f1, f2, f3, msr, msr_s3)", where, w[0]);
        else if (drv_text_double(w[1], &v) < 0)
            r = fail("%s: value '%s' is not a number", where, w[1]);
        else if (drv_text_double(w[2], &se) < 0 || !(se > 0))
            r = fail("%s: standard error '%s': expected a number > 0", where, w[2]);
        else if (n >= SIM_FIT_MAX_OBS)
            r = fail("%s: more than 16 observations%s", where, "");
        else {
            for (size_t i = 0; i < n; i++)
                if (obs[i].kind == kind)
                    r = fail("%s: %s given twice", where, w[0]);
            obs[n++] = (struct sim_fit_obs){kind, v, se};
        }
    }
    fclose(f);
    if (r == 0 && n == 0)
        r = fail("%s: no observation%s", path, "");
    *ret_n = n;
    return r;
}

static int read_history(const char *path, unsigned min_windows, struct sim_fit_obs *obs,
                        size_t *ret_n)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return fail("%s: %s", path, strerror(errno));
    double sf = 0, sf2 = 0, sm = 0, sm2 = 0;
    unsigned nw = 0, lines = 0, bad = 0;
    char *line = NULL;
    size_t cap = 0;
    while (getline(&line, &cap, f) > 0) {
        lines++;
        json_error_t e;
        json_t *o = json_loads(line, 0, &e);
        if (!o) {
            bad++; /* a torn last line after a crash: skipped, counted */
            continue;
        }
        const char *cls = json_string_value(json_object_get(o, "class"));
        json_t *jf = json_object_get(o, "f_mean"), *jm = json_object_get(o, "msr_mean");
        if (cls && !strcmp(cls, "baseline") && json_is_number(jf) && json_is_number(jm) &&
            json_is_true(json_object_get(o, "complete"))) {
            double fv = json_number_value(jf), mv = json_number_value(jm);
            if (isfinite(fv) && isfinite(mv) && fv > 0) {
                sf += fv;
                sf2 += fv * fv;
                sm += mv;
                sm2 += mv * mv;
                nw++;
            }
        }
        json_decref(o);
    }
    free(line);
    fclose(f);
    if (nw < min_windows || nw < 2) {
        fprintf(stderr,
                "bridge-sim fit: %s: %u baseline window(s) in %u line(s) (%u unreadable); at "
                "least %u are needed for a mean and its standard error\n",
                path, nw, lines, bad, min_windows < 2 ? 2 : min_windows);
        return -EINVAL;
    }
    double mf = sf / nw, mm = sm / nw;
    double vf = fmax(0, (sf2 - nw * mf * mf) / (nw - 1)),
           vm = fmax(0, (sm2 - nw * mm * mm) / (nw - 1));
    /* a floor of 1e-6 relative: windows that agree to round-off still leave model error */
    double sef = fmax(sqrt(vf / nw), 1e-6 * mf), sem = fmax(sqrt(vm / nw), 1e-6 * fabs(mm));
    obs[0] = (struct sim_fit_obs){SIM_FIT_F1, mf, sef};
    obs[1] = (struct sim_fit_obs){SIM_FIT_MSR, mm, sem};
    *ret_n = 2;
    printf("history %s: %u baseline windows: f1 = %.6g +- %.3g Hz, msr = %.6g +- %.3g\n", path, nw,
           mf, sef, mm, sem);
    return 0;
}

/* --reference-history: the pipeline's output for a simulation of the bridge file's own model
 * (bridge-sim run --bridge FILE, then scour-analyze or scourd --replay). measured / eigen of
 * that model is the estimator's bias (finite records, spectral resolution, noise); the site's
 * values are divided by it, and its sampling error is added to their standard errors. */
static int correct_bias(const char *ref, unsigned min_windows, const struct sim_bridge *b,
                        const struct sim_state *st, struct sim_fit_obs *obs, size_t nobs)
{
    struct sim_fit_obs robs[SIM_FIT_MAX_OBS];
    size_t rn = 0;
    if (read_history(ref, min_windows, robs, &rn) < 0)
        return -EINVAL;
    double v[SIM_FIT_NKINDS];
    int r = sim_fit_model_values(&b->p, st, v);
    if (r < 0) {
        fprintf(stderr, "bridge-sim fit: the bridge file's model: %s\n", strerror(-r));
        return r;
    }
    for (size_t k = 0; k < rn; k++) {
        int kind = robs[k].kind;
        double bias = robs[k].value / v[kind], bias_se = robs[k].se / fabs(v[kind]);
        printf("estimator bias from %s: %s x %.5f (+- %.5f)\n", ref, sim_fit_kind_name(kind), bias,
               bias_se);
        for (size_t i = 0; i < nobs; i++)
            if (obs[i].kind == kind) {
                double y = obs[i].value / bias;
                obs[i].se = hypot(obs[i].se / fabs(bias), fabs(y) * bias_se / fabs(bias));
                obs[i].value = y;
            }
    }
    return 0;
}

static void print_report(const struct sim_bridge *b, const struct sim_fit_obs *obs,
                         const struct sim_fit_report *rep)
{
    printf("fit: %d iterations, %d model evaluations, chi2 = %.4g for %zu observations\n",
           rep->iterations, rep->evaluations, rep->chi2, rep->nobs);
    printf("%-8s %12s %12s %10s\n", "quantity", "measured", "model", "residual/se");
    for (size_t i = 0; i < rep->nobs; i++)
        printf("%-8s %12.6g %12.6g %10.3f\n", sim_fit_kind_name(obs[i].kind), obs[i].value,
               rep->model[i], rep->residual[i]);
    printf("%-18s %12s %12s %9s  %s\n", "parameter", "file", "fitted", "rel_se_%", "status");
    for (size_t j = 0; j < b->nfit; j++) {
        const char *st = !rep->identified[j]    ? "UNIDENTIFIED: the data cannot pin it; kept at "
                                                  "the file's value, uncertainty = its bounds"
                         : rep->at_bound[j] < 0 ? "identified, at its lower bound"
                         : rep->at_bound[j] > 0 ? "identified, at its upper bound"
                                                : "identified";
        printf("%-18s %12.6g %12.6g %9.3f  %s\n", sim_bridge_param_name(b->fit[j].param),
               sim_bridge_param_get(&b->p, b->fit[j].param), rep->value[j], 100 * rep->rel_se[j],
               st);
    }
    printf("singular values of the weighted Jacobian:");
    for (size_t j = 0; j < b->nfit; j++)
        printf(" %.4g", rep->singular[j]);
    printf("\n");
}

int bridge_sim_fit(int argc, char **argv)
{
    static const struct option lo[] = {
        {"bridge", required_argument, NULL, 'b'},
        {"measured", required_argument, NULL, 'm'},
        {"history", required_argument, NULL, 'H'},
        {"output", required_argument, NULL, 'o'},
        {"temperature", required_argument, NULL, 't'},
        {"min-windows", required_argument, NULL, 'w'},
        {"reference-history", required_argument, NULL, 'R'},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0},
    };
    const char *bridge = NULL, *measured = NULL, *history = NULL, *output = NULL;
    const char *reference = NULL;
    struct sim_state st;
    sim_state_default(&st);
    unsigned min_windows = MIN_WINDOWS_DEFAULT;
    optind = 1;
    opterr = 0;
    int c;
    while ((c = getopt_long(argc, argv, ":h", lo, NULL)) != -1) {
        long long n;
        switch (c) {
        case 'b':
            bridge = optarg;
            break;
        case 'm':
            measured = optarg;
            break;
        case 'H':
            history = optarg;
            break;
        case 'o':
            output = optarg;
            break;
        case 'R':
            reference = optarg;
            break;
        case 't':
            if (sim_temps_parse(optarg, NULL, &st.temp) < 0)
                return fail("--temperature '%s': expected T0, Tk or member=degC,...%s", optarg, ""),
                       EX_USAGE;
            break;
        case 'w':
            if (drv_text_int(optarg, 2, 100000, &n) < 0)
                return fail("--min-windows '%s': expected an integer 2 .. 100000%s", optarg, ""),
                       EX_USAGE;
            min_windows = (unsigned)n;
            break;
        case 'h':
            fputs(fit_usage, stdout);
            return 0;
        case ':':
            return fail("option '%s' needs a value%s", argv[optind - 1], ""), EX_USAGE;
        default:
            return fail("unknown option '%s' (see bridge-sim fit --help)%s", argv[optind - 1], ""),
                   EX_USAGE;
        }
    }
    if (optind < argc)
        return fail("unexpected argument '%s'%s", argv[optind], ""), EX_USAGE;
    if (!bridge || !output || (!measured == !history))
        return fail("need --bridge FILE, --output FILE and one of --measured FILE or --history "
                    "FILE%s%s",
                    "", ""),
               EX_USAGE;
    struct sim_bridge b;
    char err[512];
    if (sim_bridge_read(bridge, &b, err, sizeof(err)) < 0)
        return fail("%s%s", err, ""), EX_USAGE;
    if (b.nfit == 0)
        return fail("%s: no [fit] section: declare the uncertain parameters (parameter = NAME, "
                    "LOW, HIGH)%s",
                    bridge, ""),
               EX_USAGE;
    struct sim_fit_obs obs[SIM_FIT_MAX_OBS];
    size_t nobs = 0;
    int r = measured ? read_measured(measured, obs, &nobs)
                     : read_history(history, min_windows, obs, &nobs);
    if (r < 0)
        return EX_USAGE;
    if (reference && correct_bias(reference, min_windows, &b, &st, obs, nobs) < 0)
        return EX_USAGE;
    struct sim_bridge out;
    struct sim_fit_report rep;
    r = sim_fit_run(&b, &st, obs, nobs, &out, &rep);
    if (r == -ETIMEDOUT) {
        print_report(&b, obs, &rep);
        fprintf(stderr,
                "bridge-sim fit: the fit did not converge (%d iterations); no file "
                "written\n",
                rep.iterations);
        return 1;
    }
    if (r == -EDOM) {
        print_report(&b, obs, &rep);
        int w = rep.worst_obs;
        fprintf(stderr,
                "bridge-sim fit: the model cannot reach the measured %s = %g (best %g, %.1f "
                "standard errors away) within the [fit] bounds",
                sim_fit_kind_name(obs[w].kind), obs[w].value, rep.model[w], rep.residual[w]);
        for (size_t j = 0; j < b.nfit; j++)
            if (rep.at_bound[j])
                fprintf(stderr, "%s %s at its %s bound", j ? ";" : ":",
                        sim_bridge_param_name(b.fit[j].param),
                        rep.at_bound[j] < 0 ? "lower" : "upper");
        fprintf(stderr, "; no file written\n");
        return 1;
    }
    if (r < 0) {
        fprintf(stderr, "bridge-sim fit: %s; no file written\n",
                r == -EINVAL ? "bad observations" : strerror(-r));
        return r == -EINVAL ? EX_USAGE : 1;
    }
    print_report(&b, obs, &rep);
    snprintf(out.name, sizeof(out.name), "%.50s (fitted)", b.name[0] ? b.name : "bridge");
    r = sim_bridge_write_file(output, &out);
    if (r < 0) {
        fprintf(stderr, "bridge-sim fit: %s: %s; no file written\n", output, strerror(-r));
        return 1;
    }
    printf("wrote %s\n", output);
    return 0;
}
