/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* bridge-sim: the finite-element bridge simulator (sim/bridge-model.md).
 *
 * Subcommands: modes, sweep, calibrate (eigen analysis, in this file) and run (time series;
 * see sim/README.md). Exit status: 0 success, 1 a computation failed, 64 (EX_USAGE) bad usage or
 * input.
 * Output numbers are printed in the C locale (the program never calls setlocale).
 */
#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sysexits.h>

#include "drivers/drv_text.h"
#include "drivers/drv_version.h"
#include "sim/bridge-sim-fit.h"
#include "sim/bridge-sim-run.h"
#include "sim/sim_bridge.h"
#include "sim/sim_calib.h"
#include "sim/sim_eigen.h"
#include "sim/sim_model.h"

#define EXIT_USAGE EX_USAGE /* 64, as scourd and scour-analyze */
#define NMODES     6
#define SWEEP_MAX  1000

static const char usage_text[] =
    "usage: bridge-sim COMMAND [OPTIONS]\n"
    "\n"
    "Finite-element model of the two-span integral bridge of Malekjafarian, Prendergast &\n"
    "OBrien (2D frame on soil springs; scour at the pier, temperature by Eq. 6).\n"
    "\n"
    "commands:\n"
    "  modes      DOF count, first six natural frequencies, MSR = S1/S2 and S3/S2\n"
    "             of the global sway mode\n"
    "  sweep      the same for a range of scour depths, one row per depth (Table 3)\n"
    "  calibrate  the MSR(depth) and f(depth) curve as a [calibration] section for\n"
    "             scourd.conf\n"
    "  run        time series for a load case or scenario (see bridge-sim(1))\n"
    "  bridge     print the bridge description file of the model (the paper's bridge,\n"
    "             or --bridge FILE as read, every key written out)\n"
    "  fit        fit the uncertain parameters of --bridge FILE to commissioning\n"
    "             measurements; writes the fitted bridge file (see bridge-sim(1))\n"
    "\n"
    "options (modes, sweep, calibrate, bridge; run and fit take --bridge too):\n"
    "  --bridge FILE         bridge description file (default: the paper's bridge;\n"
    "                        files in PREFIX/share/doc/scourwatch/bridges)\n"
    "  --span M              length of each span, m (default 25; 20 and 30 are the paper's\n"
    "                        variants); a multiple of 1 m (twice the 0.5 m element)\n"
    "  --scour M             modes: pier scour depth, m, on the 0.5 m mesh (default 0)\n"
    "  --scour A:B:STEP      sweep, calibrate: depths A, A+STEP, ..., B (default 0:5:0.5)\n"
    "  --temperature SPEC    T0 (default, all members 10 degC), Tk (the paper's warm state:\n"
    "                        deck and pier 26.5, abutment columns 19.25, piles 10), or\n"
    "                        member=degC,... with members deck, pier, abutment, piles, all\n"
    "  --json                machine-readable output (fields in bridge-sim(1))\n"
    "  -h, --help            this text\n"
    "\n"
    "bridge-sim --version prints the scourwatch version.\n";

static void usage(FILE *f)
{
    fputs(usage_text, f);
}

struct opts {
    const char *cmd;
    const char *bridge_path; /* --bridge FILE or NULL */
    struct sim_bridge bridge;
    int have_span;
    double span_m;
    int have_scour;
    double scour_a, scour_b, scour_step;
    struct sim_temps temp;
    const char *temp_spec;
    int json;
};

static int on_mesh(double v, double h)
{
    return fabs(v - round(v / h) * h) <= 1e-9;
}

/* A:B:STEP, every value on the element mesh, A <= B, B - A a multiple of STEP. */
static int parse_range(const char *s, double h, struct opts *o)
{
    char buf[128];
    if (strlen(s) >= sizeof(buf))
        return -EINVAL;
    strcpy(buf, s);
    char *c1 = strchr(buf, ':');
    char *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
    if (!c1 || !c2 || strchr(c2 + 1, ':'))
        return -EINVAL;
    *c1 = *c2 = '\0';
    double a, b, st;
    if (drv_text_double(buf, &a) < 0 || drv_text_double(c1 + 1, &b) < 0 ||
        drv_text_double(c2 + 1, &st) < 0)
        return -EINVAL;
    if (a < 0.0 || b < a || !(st > 0.0) || !on_mesh(a, h) || !on_mesh(b, h) || !on_mesh(st, h))
        return -EINVAL;
    double q = (b - a) / st;
    if (fabs(q - round(q)) > 1e-9 || round(q) + 1 > SWEEP_MAX)
        return -EINVAL;
    o->scour_a = a;
    o->scour_b = b;
    o->scour_step = st;
    return 0;
}

static int parse_opts(int argc, char **argv, struct opts *o)
{
    static const struct option longopts[] = {
        {"span", required_argument, NULL, 's'},
        {"bridge", required_argument, NULL, 'b'},
        {"scour", required_argument, NULL, 'd'},
        {"temperature", required_argument, NULL, 't'},
        {"json", no_argument, NULL, 'j'},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0},
    };
    struct sim_model_params p;
    sim_model_params_default(&p);
    int range = strcmp(o->cmd, "modes") != 0;
    o->span_m = p.span_m;
    o->scour_a = 0.0;
    o->scour_b = range ? 5.0 : 0.0;
    o->scour_step = p.elem_len_m;
    sim_temps_t0(&o->temp);
    o->temp_spec = "T0";
    optind = 1;
    opterr = 0;
    int c;
    const char *scour_arg = NULL;
    while ((c = getopt_long(argc, argv, ":h", longopts, NULL)) != -1) {
        switch (c) {
        case 's':
            if (drv_text_double(optarg, &o->span_m) < 0 || !(o->span_m > 0.0) ||
                o->span_m > 1000.0 || !on_mesh(o->span_m, 2.0 * p.elem_len_m)) {
                fprintf(stderr,
                        "bridge-sim %s: --span '%s': expected a length in m, a multiple of "
                        "%g m, at most 1000\n",
                        o->cmd, optarg, 2.0 * p.elem_len_m);
                return -EINVAL;
            }
            o->have_span = 1;
            break;
        case 'd':
            scour_arg = optarg;
            break;
        case 'b':
            o->bridge_path = optarg;
            break;
        case 't':
            if (sim_temps_parse(optarg, NULL, &o->temp) < 0) {
                fprintf(stderr,
                        "bridge-sim %s: --temperature '%s': expected T0, Tk or member=degC,... "
                        "(members deck, pier, abutment, piles, all; -60..100 degC)\n",
                        o->cmd, optarg);
                return -EINVAL;
            }
            o->temp_spec = optarg;
            break;
        case 'j':
            o->json = 1;
            break;
        case 'h':
            usage(stdout);
            exit(0);
        case ':':
            fprintf(stderr, "bridge-sim %s: option '%s' needs a value\n", o->cmd, argv[optind - 1]);
            return -EINVAL;
        default:
            fprintf(stderr, "bridge-sim %s: unknown option '%s' (see bridge-sim --help)\n", o->cmd,
                    argv[optind - 1]);
            return -EINVAL;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "bridge-sim %s: unexpected argument '%s'\n", o->cmd, argv[optind]);
        return -EINVAL;
    }
    sim_bridge_default(&o->bridge);
    if (o->bridge_path) {
        char err[512];
        if (o->have_span) {
            fprintf(stderr, "bridge-sim %s: --span and --bridge: the bridge file sets the spans\n",
                    o->cmd);
            return -EINVAL;
        }
        if (sim_bridge_read(o->bridge_path, &o->bridge, err, sizeof(err)) < 0) {
            fprintf(stderr, "bridge-sim %s: %s\n", o->cmd, err);
            return -EINVAL;
        }
        p = o->bridge.p;
        o->span_m = p.span_m;
    } else {
        o->bridge.p.span_m = o->span_m;
    }
    if (scour_arg) {
        o->have_scour = 1;
        if (!range) {
            double d;
            if (drv_text_double(scour_arg, &d) < 0 || d < 0.0 || !on_mesh(d, p.elem_len_m)) {
                fprintf(stderr,
                        "bridge-sim %s: --scour '%s': expected a depth in m >= 0 on the %g m "
                        "mesh\n",
                        o->cmd, scour_arg, p.elem_len_m);
                return -EINVAL;
            }
            o->scour_a = o->scour_b = d;
        } else if (parse_range(scour_arg, p.elem_len_m, o) < 0) {
            fprintf(stderr,
                    "bridge-sim %s: --scour '%s': expected A:B:STEP, 0 <= A <= B, STEP > 0, "
                    "all on the %g m mesh, B - A a multiple of STEP, at most %d rows\n",
                    o->cmd, scour_arg, p.elem_len_m, SWEEP_MAX);
            return -EINVAL;
        }
    }
    return 0;
}

struct result {
    double scour_m;
    int ndof, nodal, springs, nfree, kd;
    struct sim_modes modes;
    double a0, a1;
};

struct ctx {
    struct sim_model *m;
    struct sim_eigen *e;
};

static int ctx_init(struct ctx *c, const struct opts *o)
{
    int r = sim_model_new(&o->bridge.p, &c->m);
    if (r < 0) {
        fprintf(stderr, "bridge-sim %s: cannot build the model: %s\n", o->cmd, strerror(-r));
        return r;
    }
    r = sim_eigen_new(sim_model_n(c->m), sim_model_kd(c->m), NMODES, SIM_EIGEN_DEFAULT, &c->e);
    if (r < 0) {
        fprintf(stderr, "bridge-sim %s: eigen solver: %s\n", o->cmd, strerror(-r));
        c->m = sim_model_free(c->m);
    }
    return r;
}

static void ctx_done(struct ctx *c)
{
    c->e = sim_eigen_free(c->e);
    c->m = sim_model_free(c->m);
}

static int analyse(struct ctx *c, const struct opts *o, double scour, struct result *ret)
{
    struct sim_state s = {.scour_m = scour, .temp = o->temp};
    int r = sim_model_set_state(c->m, &s);
    if (r < 0) {
        fprintf(stderr, "bridge-sim %s: scour %g m: %s (the pile is %g m long)\n", o->cmd, scour,
                "not a valid depth", sim_model_params(c->m)->pile_length_m);
        return r;
    }
    r = sim_eigen_solve(c->e, c->m, &ret->modes);
    if (r < 0) {
        fprintf(stderr, "bridge-sim %s: eigen analysis failed at scour %g m: %s\n", o->cmd, scour,
                strerror(-r));
        return r;
    }
    ret->scour_m = scour;
    ret->ndof = sim_model_ndof(c->m);
    ret->nodal = sim_model_nodal_dofs(c->m);
    ret->springs = sim_model_spring_count(c->m);
    ret->nfree = sim_model_n(c->m);
    ret->kd = sim_model_kd(c->m);
    sim_model_rayleigh(c->m, &ret->a0, &ret->a1);
    return 0;
}

static json_t *temps_json(const struct sim_temps *t)
{
    return json_pack("{s:f,s:f,s:f,s:f}", "deck", t->deck_c, "pier", t->pier_c, "abutment",
                     t->abutment_c, "piles", t->pile_c);
}

static json_t *freqs_json(const struct sim_modes *md)
{
    json_t *a = json_array();
    for (int k = 0; k < md->nmodes; k++)
        json_array_append_new(a, json_real(md->f_hz[k]));
    return a;
}

static int dump_json(json_t *j)
{
    if (!j)
        return -ENOMEM;
    int r = json_dumpf(j, stdout, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(10));
    json_decref(j);
    if (r < 0)
        return -EIO;
    fputc('\n', stdout);
    return 0;
}

/* "span 25 m", or "spans 22 m + 25 m" for unequal spans (the default output is unchanged). */
static const char *span_text(const struct opts *o)
{
    static char buf[80];
    double r = sim_model_span_right(&o->bridge.p);
    if (r == o->span_m)
        snprintf(buf, sizeof(buf), "span %g m", o->span_m);
    else
        snprintf(buf, sizeof(buf), "spans %g m + %g m", o->span_m, r);
    return buf;
}

static void print_temps(const struct opts *o)
{
    printf("temperature %s: deck %g, pier %g, abutment columns %g, piles %g degC\n", o->temp_spec,
           o->temp.deck_c, o->temp.pier_c, o->temp.abutment_c, o->temp.pile_c);
}

static int cmd_modes(struct ctx *c, const struct opts *o)
{
    struct result res;
    int r = analyse(c, o, o->scour_a, &res);
    if (r < 0)
        return r;
    const struct sim_modes *md = &res.modes;
    if (o->json) {
        json_t *j = json_pack(
            "{s:i,s:i,s:i,s:i,s:i,s:f,s:f,s:o,s:o,s:i,s:f,s:f,s:f,s:{s:f,s:f,s:f}}", "ndof",
            res.ndof, "nodal_dofs", res.nodal, "springs", res.springs, "n_free", res.nfree, "kd",
            res.kd, "span_m", o->span_m, "scour_m", res.scour_m, "temperature_c",
            temps_json(&o->temp), "f_hz", freqs_json(md), "sway_mode", md->sway + 1, "f_sway_hz",
            md->f_sway_hz, "msr", md->msr, "msr_s3", md->msr_s3, "rayleigh", "zeta",
            sim_model_params(c->m)->damping_ratio, "a0", res.a0, "a1", res.a1);
        double sr = sim_model_span_right(&o->bridge.p);
        if (j && sr != o->span_m)
            json_object_set_new(j, "span_right_m", json_real(sr));
        return dump_json(j);
    }
    printf("bridge-sim modes: %s, pier scour %g m\n", span_text(o), res.scour_m);
    print_temps(o);
    printf("DOFs: %d (%d nodal + %d spring ground DOFs; %d free, half-bandwidth %d)\n", res.ndof,
           res.nodal, res.springs, res.nfree, res.kd);
    printf("frequencies (Hz):");
    for (int k = 0; k < md->nmodes; k++)
        printf(" f%d %.4f", k + 1, md->f_hz[k]);
    printf("\nglobal sway mode: %d, f = %.4f Hz\n", md->sway + 1, md->f_sway_hz);
    printf("MSR = phi(S1)/phi(S2) = %.5f, phi(S3)/phi(S2) = %.5f\n", md->msr, md->msr_s3);
    printf("Rayleigh damping (%g %% on modes 1, 2 of the unscoured T0 state): a0 = %.6g 1/s, "
           "a1 = %.6g s\n",
           100.0 * sim_model_params(c->m)->damping_ratio, res.a0, res.a1);
    return 0;
}

static int sweep_rows(const struct opts *o)
{
    return (int)round((o->scour_b - o->scour_a) / o->scour_step) + 1;
}

static double depth_at(const struct opts *o, int i)
{
    return o->scour_a + i * o->scour_step;
}

static int cmd_bridge(struct ctx *c, const struct opts *o)
{
    (void)c;
    struct sim_bridge b = o->bridge;
    if (!o->bridge_path) /* the paper's bridge: the shipped files are this output */
        snprintf(b.name, sizeof(b.name), "paper-%gm", o->span_m);
    return sim_bridge_write(stdout, &b);
}

static int cmd_sweep(struct ctx *c, const struct opts *o)
{
    int rows = sweep_rows(o);
    struct result first, res;
    json_t *arr = o->json ? json_array() : NULL;
    if (o->json && !arr)
        return -ENOMEM;
    if (!o->json) {
        printf("bridge-sim sweep: %s, pier scour %g..%g m step %g m\n", span_text(o), o->scour_a,
               o->scour_b, o->scour_step);
        print_temps(o);
        printf("%8s %5s %10s %9s %9s %9s %9s\n", "scour_m", "ndof", "f_sway_Hz", "f_chg_%", "MSR",
               "MSR_chg_%", "S3/S2");
    }
    for (int i = 0; i < rows; i++) {
        int r = analyse(c, o, depth_at(o, i), &res);
        if (r < 0) {
            json_decref(arr);
            return r;
        }
        if (i == 0)
            first = res;
        double fchg = 100.0 * (res.modes.f_sway_hz / first.modes.f_sway_hz - 1.0);
        double mchg = 100.0 * (res.modes.msr / first.modes.msr - 1.0);
        if (o->json) {
            json_array_append_new(
                arr,
                json_pack("{s:f,s:i,s:o,s:i,s:f,s:f,s:f,s:f,s:f}", "scour_m", res.scour_m, "ndof",
                          res.ndof, "f_hz", freqs_json(&res.modes), "sway_mode", res.modes.sway + 1,
                          "f_sway_hz", res.modes.f_sway_hz, "f_change_pct", fchg, "msr",
                          res.modes.msr, "msr_change_pct", mchg, "msr_s3", res.modes.msr_s3));
        } else {
            printf("%8.2f %5d %10.4f %9.2f %9.5f %9.2f %9.5f\n", res.scour_m, res.ndof,
                   res.modes.f_sway_hz, fchg, res.modes.msr, mchg, res.modes.msr_s3);
        }
    }
    if (o->json)
        return dump_json(json_pack("{s:f,s:o,s:o}", "span_m", o->span_m, "temperature_c",
                                   temps_json(&o->temp), "rows", arr));
    return 0;
}

/* The band of a fitted bridge (sim_calib.h) at the calibrate depths: ret[rows], allocated. */
static int compute_band(const struct opts *o, int rows, struct sim_calib_band **ret)
{
    double *d = calloc((size_t)rows, sizeof(double));
    struct sim_calib_band *bd = calloc((size_t)rows, sizeof(*bd));
    int r = -ENOMEM;
    if (d && bd) {
        for (int i = 0; i < rows; i++)
            d[i] = depth_at(o, i);
        r = sim_calib_band(&o->bridge, &o->temp, d, (size_t)rows, bd);
    }
    free(d);
    if (r < 0) {
        fprintf(stderr, "bridge-sim calibrate: uncertainty band: %s\n", strerror(-r));
        free(bd);
        return r;
    }
    *ret = bd;
    return 0;
}

/* The daemon's [calibration] section (daemon/lib/scd_config.h): one "point = depth_m, msr, f_hz"
 * line per depth, the first at depth 0, depths increasing. */
static int cmd_calibrate(struct ctx *c, const struct opts *o)
{
    if (o->scour_a != 0.0) {
        fprintf(stderr, "bridge-sim calibrate: the curve must start at depth 0 (got %g)\n",
                o->scour_a);
        return -EINVAL;
    }
    int rows = sweep_rows(o);
    if (rows < 2) {
        fprintf(stderr, "bridge-sim calibrate: need at least two depths\n");
        return -EINVAL;
    }
    printf("; scour calibration curve written by bridge-sim calibrate: global sway mode of the\n"
           "; finite-element model, span %g m, temperature %s (deck %g, pier %g, abutment %g,\n"
           "; piles %g degC). point = depth_m, msr (phi(S1)/phi(S2)), f_hz\n",
           o->span_m, o->temp_spec, o->temp.deck_c, o->temp.pier_c, o->temp.abutment_c,
           o->temp.pile_c);
    struct sim_calib_band *band = NULL;
    if (o->bridge.fitted) {
        int r = compute_band(o, rows, &band);
        if (r < 0)
            return r;
        printf("; fitted bridge %s (%d observations): each point also carries sd_rel_msr and\n"
               "; sd_rel_f, the standard deviations of msr/msr_0 - 1 and f/f_0 - 1 from the "
               "fit\n",
               o->bridge_path, o->bridge.n_observations);
    } else if (o->bridge_path) {
        fprintf(stderr,
                "bridge-sim calibrate: note: no uncertainty band: %s has no [fitted] section "
                "(bridge-sim fit writes it)\n",
                o->bridge_path);
    }
    printf("[calibration]\n");
    double prev_msr = 0.0, prev_f = 0.0;
    int monotone = 1;
    for (int i = 0; i < rows; i++) {
        struct result res;
        int r = analyse(c, o, depth_at(o, i), &res);
        if (r < 0) {
            free(band);
            return r;
        }
        if (i > 0 && (res.modes.msr >= prev_msr || res.modes.f_sway_hz >= prev_f))
            monotone = 0;
        prev_msr = res.modes.msr;
        prev_f = res.modes.f_sway_hz;
        printf("point = %.6g, %.8g, %.8g", res.scour_m, res.modes.msr, res.modes.f_sway_hz);
        if (band)
            printf(", %.3g, %.3g", band[i].sd_r_msr, band[i].sd_r_f);
        printf("\n");
    }
    if (band) {
        printf("; depth standard uncertainty from the band (sd_rel_msr over the curve's slope), "
               "m:\n;");
        for (int i = 0; i < rows; i++)
            printf(" %g: %.3f", depth_at(o, i), band[i].sd_depth_m);
        printf("\n");
    }
    free(band);
    if (!monotone)
        fprintf(stderr, "bridge-sim calibrate: warning: MSR or f is not strictly decreasing "
                        "with depth; the daemon needs a monotone curve\n");
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return EXIT_USAGE;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "-h") || !strcmp(cmd, "--help") || !strcmp(cmd, "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(cmd, "--version")) {
        printf("bridge-sim %s (scourwatch; CAN protocol v1)\n", SCOURWATCH_VERSION);
        return 0;
    }
    if (!strcmp(cmd, "run"))
        return bridge_sim_run(argc - 1, argv + 1); /* sim/bridge-sim-run.c; argv[0] = "run" */
    if (!strcmp(cmd, "fit"))
        return bridge_sim_fit(argc - 1, argv + 1); /* sim/bridge-sim-fit.c */
    int (*fn)(struct ctx *, const struct opts *) = NULL;
    if (!strcmp(cmd, "modes"))
        fn = cmd_modes;
    else if (!strcmp(cmd, "sweep"))
        fn = cmd_sweep;
    else if (!strcmp(cmd, "calibrate"))
        fn = cmd_calibrate;
    else if (!strcmp(cmd, "bridge"))
        fn = cmd_bridge;
    else {
        fprintf(stderr, "bridge-sim: unknown command '%s' (see bridge-sim --help)\n", cmd);
        return EXIT_USAGE;
    }
    struct opts o = {.cmd = cmd};
    if (parse_opts(argc - 1, argv + 1, &o) < 0)
        return EXIT_USAGE;
    struct ctx c = {0};
    if (ctx_init(&c, &o) < 0)
        return 1;
    int r = fn(&c, &o);
    ctx_done(&c);
    if (r == -EINVAL)
        return EXIT_USAGE;
    return r < 0 ? 1 : 0;
}
