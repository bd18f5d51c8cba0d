/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_bridge: reading and writing bridge description files (sim_bridge.h).
 *
 * One table (keys[]) drives reading, range checks and writing, so that what is written reads
 * back and every key is documented by the writer's output. Line numbers: inih reports them to
 * the handler only when the library is built with INI_HANDLER_LINENO (Debian's is not), so the
 * text is fed through ini_parse_stream() with our own reader that hands inih one line per call
 * and counts them (the handler of a line runs before the next reader call); the reader also
 * strips leading blanks (no continuation lines), refuses overlong lines and checks section
 * headers (inih does not report an empty section).
 */
#include "sim/sim_bridge.h"

#include <assert.h>
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <ini.h>
#include <locale.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "drivers/drv_ini.h"
#include "drivers/drv_text.h"

#if INI_HANDLER_LINENO
#error "sim_bridge counts lines itself; build without INI_HANDLER_LINENO (see above)"
#endif

#define MESH_TOL 1e-9
#define FILE_MAX (1 << 20)
#define MAX_COV  ((size_t)SIM_BRIDGE_MAX_FIT * SIM_BRIDGE_MAX_FIT)

static const char *const member_sec[SIM_MEMBER_COUNT] = {
    "deck", "lhs_columns", "pier", "rhs_columns", "lhs_piles", "pier_piles", "rhs_piles",
};

/* ---- fit parameters ------------------------------------------------------------------------ */

static char param_names[SIM_BRIDGE_NPARAMS][32];

static void names_init(void)
{
    if (param_names[0][0])
        return;
    snprintf(param_names[SIM_BRIDGE_SOIL_K], 32, "soil_k");
    snprintf(param_names[SIM_BRIDGE_Z_PEAK], 32, "z_peak");
    snprintf(param_names[SIM_BRIDGE_SPRINGS], 32, "spring_multiplier");
    for (int i = 0; i < SIM_MEMBER_COUNT; i++) {
        snprintf(param_names[SIM_BRIDGE_MEMBER_EI + i], 32, "%s_ei", member_sec[i]);
        snprintf(param_names[SIM_BRIDGE_MEMBER_MASS + i], 32, "%s_mass", member_sec[i]);
    }
}

const char *sim_bridge_param_name(int param)
{
    if (param < 0 || param >= SIM_BRIDGE_NPARAMS)
        return NULL;
    names_init();
    return param_names[param];
}

int sim_bridge_param_find(const char *name, size_t len)
{
    names_init();
    for (int i = 0; i < SIM_BRIDGE_NPARAMS; i++)
        if (strlen(param_names[i]) == len && !strncmp(param_names[i], name, len))
            return i;
    return -EINVAL;
}

/* The field of a parameter (param in 0 .. SIM_BRIDGE_NPARAMS - 1: our callers' contract). */
static double *param_ptr(struct sim_model_params *p, int param)
{
    if (param >= SIM_BRIDGE_MEMBER_EI && param < SIM_BRIDGE_MEMBER_EI + SIM_MEMBER_COUNT)
        return &p->member[param - SIM_BRIDGE_MEMBER_EI].ei;
    if (param >= SIM_BRIDGE_MEMBER_MASS && param < SIM_BRIDGE_MEMBER_MASS + SIM_MEMBER_COUNT)
        return &p->member[param - SIM_BRIDGE_MEMBER_MASS].mass;
    assert(param == SIM_BRIDGE_SOIL_K || param == SIM_BRIDGE_Z_PEAK || param == SIM_BRIDGE_SPRINGS);
    return param == SIM_BRIDGE_Z_PEAK    ? &p->z_peak_m
           : param == SIM_BRIDGE_SPRINGS ? &p->spring_multiplier
                                         : &p->soil_k;
}

double sim_bridge_param_get(const struct sim_model_params *p, int param)
{
    return *param_ptr((struct sim_model_params *)p, param);
}

void sim_bridge_param_set(struct sim_model_params *p, int param, double v)
{
    *param_ptr(p, param) = v;
}

/* ---- the key table ------------------------------------------------------------------------- */

enum kind { K_REAL, K_INT, K_TIP, K_BOOL, K_DREF, K_FORMAT, K_NAME, K_SOIL_MODEL };

struct key {
    const char *sec, *name;
    enum kind kind;
    unsigned off;    /* into struct sim_model_params (K_REAL, K_INT, K_TIP, K_BOOL, K_DREF) */
    double lo, hi;   /* range */
    int lo_open;     /* lo itself refused */
    const char *doc; /* comment written above the key */
};

#define P(f) ((unsigned)offsetof(struct sim_model_params, f))
static struct key keys[] = {
    {"bridge", "format", K_FORMAT, 0, 1, 1, 0, "file format version (this is format 1)"},
    {"bridge", "name", K_NAME, 0, 0, 0, 0, "free text, for messages and reports"},
    {"geometry", "span_left_m", K_REAL, P(span_m), 0, 1000, 1,
     "span lengths, m (multiples of element_m)"},
    {"geometry", "span_right_m", K_REAL, P(span_right_m), 0, 1000, 1, NULL},
    {"geometry", "column_height_m", K_REAL, P(column_height_m), 0, 100, 1,
     "abutment columns and pier, deck to pile head, m"},
    {"geometry", "pile_length_m", K_REAL, P(pile_length_m), 0, 200, 1, "pile groups, m"},
    {"geometry", "element_m", K_REAL, P(elem_len_m), 0.05, 5, 0, "frame element length, m"},
    {"material", "e0_pa", K_REAL, P(e0_pa), 1e8, 1e13, 0, "Young's modulus at t0_c, Pa"},
    {"material", "density_kg_m3", K_REAL, P(density), 100, 30000, 0,
     "density, kg/m^3: axial stiffness EA = e0_pa * mass_kg_m / density_kg_m3"},
    {"material", "beta_per_c", K_REAL, P(beta_per_c), -0.05, 0.05, 0,
     "Eq. 6: E = e0 (1 + beta (T - t0))"},
    {"material", "t0_c", K_REAL, P(t0_c), -60, 100, 0, NULL},
    {"deck", "ei_nm2", K_REAL, P(member[0].ei), 0, 1e15, 1,
     "lumped members (Table 1): bending stiffness EI at t0_c, N m^2; mass per length, kg/m"},
    {"deck", "mass_kg_m", K_REAL, P(member[0].mass), 0, 1e7, 1, NULL},
    {"deck", "ea_n", K_REAL, P(member[0].ea), 0, 1e14, 0,
     "axial stiffness EA, N; 0: e0_pa * mass_kg_m / density_kg_m3"},
    {"lhs_columns", "ei_nm2", K_REAL, P(member[1].ei), 0, 1e15, 1, NULL},
    {"lhs_columns", "mass_kg_m", K_REAL, P(member[1].mass), 0, 1e7, 1, NULL},
    {"lhs_columns", "ea_n", K_REAL, P(member[1].ea), 0, 1e14, 0, NULL},
    {"pier", "ei_nm2", K_REAL, P(member[2].ei), 0, 1e15, 1, NULL},
    {"pier", "mass_kg_m", K_REAL, P(member[2].mass), 0, 1e7, 1, NULL},
    {"pier", "ea_n", K_REAL, P(member[2].ea), 0, 1e14, 0, NULL},
    {"rhs_columns", "ei_nm2", K_REAL, P(member[3].ei), 0, 1e15, 1, NULL},
    {"rhs_columns", "mass_kg_m", K_REAL, P(member[3].mass), 0, 1e7, 1, NULL},
    {"rhs_columns", "ea_n", K_REAL, P(member[3].ea), 0, 1e14, 0, NULL},
    {"lhs_piles", "ei_nm2", K_REAL, P(member[4].ei), 0, 1e15, 1,
     "pile groups, lumped: EI and mass of the group, pile diameter D for the t-z springs, m"},
    {"lhs_piles", "mass_kg_m", K_REAL, P(member[4].mass), 0, 1e7, 1, NULL},
    {"lhs_piles", "ea_n", K_REAL, P(member[4].ea), 0, 1e14, 0, NULL},
    {"lhs_piles", "diameter_m", K_REAL, P(member[4].diameter_m), 0, 10, 1, NULL},
    {"pier_piles", "ei_nm2", K_REAL, P(member[5].ei), 0, 1e15, 1, NULL},
    {"pier_piles", "mass_kg_m", K_REAL, P(member[5].mass), 0, 1e7, 1, NULL},
    {"pier_piles", "ea_n", K_REAL, P(member[5].ea), 0, 1e14, 0, NULL},
    {"pier_piles", "diameter_m", K_REAL, P(member[5].diameter_m), 0, 10, 1, NULL},
    {"rhs_piles", "ei_nm2", K_REAL, P(member[6].ei), 0, 1e15, 1, NULL},
    {"rhs_piles", "mass_kg_m", K_REAL, P(member[6].mass), 0, 1e7, 1, NULL},
    {"rhs_piles", "ea_n", K_REAL, P(member[6].ea), 0, 1e14, 0, NULL},
    {"rhs_piles", "diameter_m", K_REAL, P(member[6].diameter_m), 0, 10, 1, NULL},
    {"soil", "model", K_SOIL_MODEL, 0, 0, 0, 0,
     "api_sand: linear Winkler springs, initial stiffness of the API RP2A curves (the keys\n"
     "; below); layered: a profile of layer lines with direct stiffness"},
    {"soil", "k_n_m3", K_REAL, P(soil_k), 0, 1e10, 0, "p-y: lateral spring k z h, N/m^3"},
    {"soil", "spring_h_m", K_REAL, P(spring_h_m), 0, 5, 1, "tributary length h, m"},
    {"soil", "tz_k", K_REAL, P(tz_K), 0, 10, 0,
     "t-z: vertical spring K gamma' z tan(delta) / z_peak * pi D h"},
    {"soil", "tz_delta_deg", K_REAL, P(tz_delta_deg), 0, 60, 0, NULL},
    {"soil", "gamma_sub_n_m3", K_REAL, P(gamma_sub), 0, 50e3, 0, NULL},
    {"soil", "z_peak_m", K_REAL, P(z_peak_m), 0, 1, 1, NULL},
    {"soil", "spring_multiplier", K_REAL, P(spring_multiplier), 0, 1000, 0,
     "multiplies every spring (1: one pair per node of a lumped group)"},
    {"soil", "z_shift_m", K_REAL, P(spring_z_shift_m), -10, 10, 0,
     "spring depth z = node depth + z_shift_m, m"},
    {"soil", "pile_tip", K_TIP, P(pile_tip), 0, 0, 0, "pinned, fixed or free"},
    {"soil", "abutment_piles_soil", K_BOOL, P(abutment_piles_soil), 0, 0, 0,
     "yes: springs on the abutment piles too (abutment columns never)"},
    {"damping", "ratio", K_REAL, P(damping_ratio), 0, 0.999, 0,
     "Rayleigh damping ratio on modes mode_a and mode_b"},
    {"damping", "mode_a", K_INT, P(damping_mode_a), 1, 32, 0, NULL},
    {"damping", "mode_b", K_INT, P(damping_mode_b), 1, 32, 0, NULL},
    {"damping", "reference", K_DREF, P(damping_ref), 0, 0, 0,
     "healthy: fitted once to the unscoured state at t0_c; current: at every state change"},
    {"sensors", "s1_x_m", K_REAL, P(s1_x_m), 0, 2000, 1,
     "vertical sensors on deck nodes, m from the left abutment (S1 in the left span, S3 in the\n"
     "; right span); S2 is the horizontal sensor at the pier-top joint"},
    {"sensors", "s3_x_m", K_REAL, P(s3_x_m), 0, 2000, 1, NULL},
};
#define NKEYS (sizeof(keys) / sizeof(keys[0]))

static const char *const sections[] = {
    "bridge", "geometry",    "material",  "deck",       "lhs_columns",
    "pier",   "rhs_columns", "lhs_piles", "pier_piles", "rhs_piles",
    "soil",   "damping",     "sensors",   "fit",        "fitted",
};
#define NSECTIONS (sizeof(sections) / sizeof(sections[0]))

/* ---- parsing ------------------------------------------------------------------------------- */

struct parse {
    struct sim_bridge b;
    const char *name;
    const char *pos;
    unsigned lineno;
    unsigned errline;
    char *err;
    size_t errlen;
    unsigned key_line[NKEYS];
    unsigned fit_line[SIM_BRIDGE_MAX_FIT];
    unsigned fitted_line; /* first line of [fitted] content */
    /* covariance lines, by name, resolved at the end against [fit] */
    size_t ncov;
    int cov_a[MAX_COV], cov_b[MAX_COV];
    double cov_v[MAX_COV];
    unsigned cov_line[MAX_COV];
    size_t nunid;
    int unid[SIM_BRIDGE_MAX_FIT];
    unsigned unid_line[SIM_BRIDGE_MAX_FIT];
    unsigned chi2_line, nobs_line;
    unsigned layer_line; /* last [soil] layer line */
};

static int failf(struct parse *st, unsigned line, const char *sec, const char *key, const char *fmt,
                 ...) __attribute__((format(printf, 5, 6)));

static int failf(struct parse *st, unsigned line, const char *sec, const char *key, const char *fmt,
                 ...)
{
    if (st->errline)
        return -EINVAL;
    st->errline = line ? line : 1;
    if (st->err && st->errlen) {
        char msg[300];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(msg, sizeof(msg), fmt, ap);
        va_end(ap);
        drv_ini_format_error(st->err, st->errlen, st->name, st->errline, sec, key, msg);
    }
    return -EINVAL;
}

static int known_section(const char *s, size_t len)
{
    for (size_t i = 0; i < NSECTIONS; i++)
        if (strlen(sections[i]) == len && !strncmp(sections[i], s, len))
            return 1;
    return 0;
}

static char *reader(char *str, int num, void *stream)
{
    struct parse *st = stream;
    size_t len;
    const char *s = num < 3 ? NULL : drv_ini_next_line(&st->pos, &st->lineno, &len);
    if (!s)
        return NULL;
    while (len > 0 && isspace((unsigned char)*s)) {
        s++;
        len--;
    }
    if (len > (size_t)num - 2 || len > SIM_BRIDGE_LINE_MAX) {
        failf(st, st->lineno, NULL, NULL, "line longer than %d characters",
              SIM_BRIDGE_LINE_MAX < num - 2 ? SIM_BRIDGE_LINE_MAX : num - 2);
        len = 0;
    }
    if (len > 0 && *s == '[') {
        const char *close = memchr(s, ']', len);
        if (!close)
            failf(st, st->lineno, NULL, NULL, "section header without ']'");
        else {
            const char *a = s + 1, *z = close;
            while (a < z && isspace((unsigned char)*a))
                a++;
            while (z > a && isspace((unsigned char)z[-1]))
                z--;
            if (!known_section(a, (size_t)(z - a)))
                failf(st, st->lineno, NULL, NULL, "unknown section [%.*s]", (int)(z - a), a);
        }
    }
    memcpy(str, s, len);
    str[len] = '\n';
    str[len + 1] = '\0';
    return str;
}

static int parse_bool(const char *v, int *ret)
{
    if (!strcasecmp(v, "yes") || !strcasecmp(v, "true") || !strcmp(v, "1"))
        *ret = 1;
    else if (!strcasecmp(v, "no") || !strcasecmp(v, "false") || !strcmp(v, "0"))
        *ret = 0;
    else
        return -EINVAL;
    return 0;
}

static const char *const tip_names[] = {"pinned", "fixed", "free"};
static const char *const dref_names[] = {"healthy", "current"};

static int parse_enum(const char *v, const char *const *names, int n, int *ret)
{
    for (int i = 0; i < n; i++)
        if (!strcasecmp(v, names[i])) {
            *ret = i;
            return 0;
        }
    return -EINVAL;
}

/* "NAME, rest": the parameter index and a pointer to rest. */
static int split_param(const char *v, int *ret_param, const char **ret_rest)
{
    const char *comma = strchr(v, ',');
    const char *end = comma ? comma : v + strlen(v);
    const char *a = v, *z = end;
    while (z > a && isspace((unsigned char)z[-1]))
        z--;
    int p = sim_bridge_param_find(a, (size_t)(z - a));
    if (p < 0)
        return -ENOENT;
    *ret_param = p;
    *ret_rest = comma ? comma + 1 : end;
    while (**ret_rest && isspace((unsigned char)**ret_rest))
        (*ret_rest)++;
    return 0;
}

static const char *num_problem(int r)
{
    return r == -EDOM     ? "not a finite number"
           : r == -ERANGE ? "out of the double range"
                          : "not a number";
}

static int handle_fit(struct parse *st, const char *name, const char *v)
{
    unsigned ln = st->lineno;
    if (strcmp(name, "parameter") != 0)
        return failf(st, ln, "fit", name, "unknown key (expected parameter = NAME, LOW, HIGH)");
    struct sim_bridge *b = &st->b;
    if (b->nfit >= SIM_BRIDGE_MAX_FIT)
        return failf(st, ln, "fit", name, "more than %d fit parameters", SIM_BRIDGE_MAX_FIT);
    int p;
    const char *rest;
    if (split_param(v, &p, &rest) < 0)
        return failf(st, ln, "fit", name,
                     "'%s': unknown parameter (soil_k, z_peak, spring_multiplier, <member>_ei, "
                     "<member>_mass)",
                     v);
    for (size_t i = 0; i < b->nfit; i++)
        if (b->fit[i].param == p)
            return failf(st, ln, "fit", name, "%s already declared on line %u",
                         sim_bridge_param_name(p), st->fit_line[i]);
    double lh[2];
    int r = drv_text_double_list(rest, lh, 2);
    if (r != 2)
        return failf(st, ln, "fit", name, "expected %s, LOW, HIGH (two numbers after the name)",
                     sim_bridge_param_name(p));
    if (!(lh[0] > 0.0) || !(lh[1] > lh[0]))
        return failf(st, ln, "fit", name, "bounds %g, %g: need 0 < LOW < HIGH", lh[0], lh[1]);
    b->fit[b->nfit] = (struct sim_bridge_fitparam){p, lh[0], lh[1]};
    st->fit_line[b->nfit++] = ln;
    return 0;
}

static int handle_layer(struct parse *st, const char *v)
{
    unsigned ln = st->lineno;
    struct sim_model_params *p = &st->b.p;
    if (p->n_layers >= SIM_SOIL_MAX_LAYERS)
        return failf(st, ln, "soil", "layer", "more than %d layers", SIM_SOIL_MAX_LAYERS);
    double x[4];
    if (drv_text_double_list(v, x, 4) != 4)
        return failf(st, ln, "soil", "layer",
                     "'%s': expected Z_TOP_M, Z_BOTTOM_M, K_LATERAL, K_VERTICAL", v);
    double top = p->n_layers ? p->layer[p->n_layers - 1].z_bottom_m : 0.0;
    if (fabs(x[0] - top) > 1e-9)
        return failf(st, ln, "soil", "layer",
                     "top %g m: the layers are contiguous from 0 (this "
                     "one starts at %g m)",
                     x[0], top);
    if (!(x[1] > x[0]) || x[1] > 1000)
        return failf(st, ln, "soil", "layer", "bottom %g m: below the top %g m, at most 1000", x[1],
                     x[0]);
    if (!(x[2] >= 0 && x[2] <= 1e12 && x[3] >= 0 && x[3] <= 1e12))
        return failf(st, ln, "soil", "layer", "stiffness %g, %g out of range (0 <= x <= 1e+12)",
                     x[2], x[3]);
    p->layer[p->n_layers++] = (struct sim_soil_layer){x[0], x[1], x[2], x[3]};
    st->layer_line = ln;
    return 0;
}

static int handle_fitted(struct parse *st, const char *name, const char *v)
{
    unsigned ln = st->lineno;
    st->b.fitted = 1;
    if (!st->fitted_line)
        st->fitted_line = ln;
    if (!strcmp(name, "covariance")) {
        int a, bb;
        const char *rest, *rest2;
        if (split_param(v, &a, &rest) < 0 || split_param(rest, &bb, &rest2) < 0)
            return failf(st, ln, "fitted", name, "expected NAME, NAME, VALUE");
        if (st->ncov >= MAX_COV)
            return failf(st, ln, "fitted", name, "too many covariance lines");
        double c;
        int r = drv_text_double(rest2, &c);
        if (r < 0)
            return failf(st, ln, "fitted", name, "'%s': %s", rest2, num_problem(r));
        st->cov_a[st->ncov] = a;
        st->cov_b[st->ncov] = bb;
        st->cov_v[st->ncov] = c;
        st->cov_line[st->ncov++] = ln;
        return 0;
    }
    if (!strcmp(name, "unidentified")) {
        int a;
        const char *rest;
        if (split_param(v, &a, &rest) < 0 || *rest)
            return failf(st, ln, "fitted", name, "'%s': expected one parameter name", v);
        if (st->nunid >= SIM_BRIDGE_MAX_FIT)
            return failf(st, ln, "fitted", name, "too many lines");
        st->unid[st->nunid] = a;
        st->unid_line[st->nunid++] = ln;
        return 0;
    }
    if (!strcmp(name, "chi2") || !strcmp(name, "observations")) {
        unsigned *line = name[0] == 'c' ? &st->chi2_line : &st->nobs_line;
        if (*line)
            return failf(st, ln, "fitted", name, "given twice (first on line %u)", *line);
        *line = ln;
        if (name[0] == 'c') {
            int r = drv_text_double(v, &st->b.chi2);
            if (r < 0 || st->b.chi2 < 0)
                return failf(st, ln, "fitted", name, "'%s': expected a number >= 0", v);
        } else {
            long long n;
            if (drv_text_int(v, 1, 100000000, &n) < 0)
                return failf(st, ln, "fitted", name, "'%s': expected a count >= 1", v);
            st->b.n_observations = (int)n;
        }
        return 0;
    }
    return failf(st, ln, "fitted", name, "unknown key");
}

static int handle_key(struct parse *st, size_t k, const char *v)
{
    const struct key *ky = &keys[k];
    unsigned ln = st->lineno;
    char *base = (char *)&st->b.p;
    switch (ky->kind) {
    case K_FORMAT: {
        long long f;
        if (drv_text_int(v, 0, 1000000, &f) < 0 || f != SIM_BRIDGE_FORMAT)
            return failf(st, ln, ky->sec, ky->name, "'%s': this bridge-sim reads format %d only", v,
                         SIM_BRIDGE_FORMAT);
        return 0;
    }
    case K_NAME:
        if (strlen(v) >= SIM_BRIDGE_NAME_MAX)
            return failf(st, ln, ky->sec, ky->name, "longer than %d characters",
                         SIM_BRIDGE_NAME_MAX - 1);
        /* what the writer prints must read back: no comment characters, no control bytes */
        for (const char *c = v; *c; c++)
            if (*c == ';' || *c == '#' || (unsigned char)*c < 0x20 || *c == 0x7f)
                return failf(st, ln, ky->sec, ky->name,
                             "'%s': ';', '#' and control characters are not allowed", v);
        strcpy(st->b.name, v);
        return 0;
    case K_SOIL_MODEL:
        if (!strcmp(v, "api_sand"))
            st->b.p.soil_model = SIM_SOIL_API_SAND;
        else if (!strcmp(v, "layered"))
            st->b.p.soil_model = SIM_SOIL_LAYERED;
        else
            return failf(st, ln, ky->sec, ky->name, "'%s': expected api_sand or layered", v);
        return 0;
    case K_REAL: {
        double d;
        int r = drv_text_double(v, &d);
        if (r < 0)
            return failf(st, ln, ky->sec, ky->name, "'%s': %s", v, num_problem(r));
        if (d < ky->lo || (ky->lo_open && d == ky->lo) || d > ky->hi)
            return failf(st, ln, ky->sec, ky->name, "%s out of range (%g %s x <= %g)", v, ky->lo,
                         ky->lo_open ? "<" : "<=", ky->hi);
        memcpy(base + ky->off, &d, sizeof(d));
        return 0;
    }
    case K_INT: {
        long long n;
        if (drv_text_int(v, (long long)ky->lo, (long long)ky->hi, &n) < 0)
            return failf(st, ln, ky->sec, ky->name, "'%s': expected a whole number %g .. %g", v,
                         ky->lo, ky->hi);
        int i = (int)n;
        memcpy(base + ky->off, &i, sizeof(i));
        return 0;
    }
    case K_TIP:
    case K_DREF: {
        int i;
        if (ky->kind == K_TIP ? parse_enum(v, tip_names, 3, &i) < 0
                              : parse_enum(v, dref_names, 2, &i) < 0)
            return failf(st, ln, ky->sec, ky->name, "'%s': expected %s", v,
                         ky->kind == K_TIP ? "pinned, fixed or free" : "healthy or current");
        memcpy(base + ky->off, &i, sizeof(i));
        return 0;
    }
    case K_BOOL: {
        int i;
        if (parse_bool(v, &i) < 0)
            return failf(st, ln, ky->sec, ky->name, "'%s': expected yes or no", v);
        memcpy(base + ky->off, &i, sizeof(i));
        return 0;
    }
    }
    return -EINVAL;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    struct parse *st = user;
    if (st->errline)
        return 1; /* keep the first error; inih goes on, we ignore the rest */
    if (!name)
        return 1;
    if (!strcmp(section, "fit"))
        return handle_fit(st, name, value), 1;
    if (!strcmp(section, "soil") && !strcmp(name, "layer"))
        return handle_layer(st, value), 1;
    if (!strcmp(section, "fitted"))
        return handle_fitted(st, name, value), 1;
    for (size_t k = 0; k < NKEYS; k++) {
        if (strcmp(keys[k].sec, section) != 0 || strcmp(keys[k].name, name) != 0)
            continue;
        if (st->key_line[k]) {
            failf(st, st->lineno, section, name, "given twice (first on line %u)", st->key_line[k]);
            return 1;
        }
        st->key_line[k] = st->lineno;
        handle_key(st, k, value);
        return 1;
    }
    failf(st, st->lineno, section[0] ? section : NULL, section[0] ? name : NULL,
          section[0] ? "unknown key" : "key outside any section");
    return 1;
}

static size_t key_index(const char *sec, const char *name)
{
    for (size_t k = 0; k < NKEYS; k++)
        if (!strcmp(keys[k].sec, sec) && !strcmp(keys[k].name, name))
            return k;
    return 0;
}

/* Line of a key, or of the first line of the file when it was not given (default value). */
static unsigned kline(const struct parse *st, const char *sec, const char *name)
{
    unsigned l = st->key_line[key_index(sec, name)];
    return l ? l : 1;
}

static int on_mesh(double v, double h)
{
    double q = round(v / h);
    return q >= 1 && fabs(v - q * h) <= MESH_TOL;
}

static int check_model(struct parse *st)
{
    const struct sim_model_params *p = &st->b.p;
    double h = p->elem_len_m;
    static const char *const len_keys[] = {"span_left_m", "span_right_m", "column_height_m",
                                           "pile_length_m"};
    double lens[] = {p->span_m, sim_model_span_right(p), p->column_height_m, p->pile_length_m};
    for (int i = 0; i < 4; i++)
        if (!on_mesh(lens[i], h))
            return failf(st, kline(st, "geometry", len_keys[i]), "geometry", len_keys[i],
                         "%g m is not a multiple of element_m = %g m", lens[i], h);
    double sl = p->span_m, sr = sim_model_span_right(p);
    double x1 = sim_model_sensor_x(p, SIM_S1), x3 = sim_model_sensor_x(p, SIM_S3);
    if (!on_mesh(x1, h) || !(x1 < sl))
        return failf(st, kline(st, "sensors", "s1_x_m"), "sensors", "s1_x_m",
                     "%g m: S1 must be on a deck node (a multiple of %g m) inside the left span "
                     "(0 .. %g m)",
                     x1, h, sl);
    if (!on_mesh(x3, h) || !(x3 > sl) || !(x3 < sl + sr))
        return failf(st, kline(st, "sensors", "s3_x_m"), "sensors", "s3_x_m",
                     "%g m: S3 must be on a deck node (a multiple of %g m) inside the right span "
                     "(%g .. %g m)",
                     x3, h, sl, sl + sr);
    if (p->soil_model == SIM_SOIL_LAYERED && p->n_layers == 0)
        return failf(st, kline(st, "soil", "model"), "soil", "model",
                     "layered: give the profile as layer = Z_TOP_M, Z_BOTTOM_M, K_LATERAL, "
                     "K_VERTICAL lines");
    if (p->soil_model != SIM_SOIL_LAYERED && p->n_layers > 0)
        return failf(st, st->layer_line, "soil", "layer", "layers need model = layered");
    if (p->soil_model == SIM_SOIL_LAYERED && sim_model_layers_check(p) != 0)
        return failf(st, st->layer_line, "soil", "layer",
                     "the profile ends at %g m, above the deepest spring at %g m",
                     p->layer[p->n_layers - 1].z_bottom_m, p->pile_length_m + p->spring_z_shift_m);
    if (p->damping_mode_a == p->damping_mode_b)
        return failf(st, kline(st, "damping", "mode_b"), "damping", "mode_b",
                     "%d: the two damping modes must differ", p->damping_mode_b);
    return 0;
}

static int fit_index(const struct sim_bridge *b, int param)
{
    for (size_t i = 0; i < b->nfit; i++)
        if (b->fit[i].param == param)
            return (int)i;
    return -1;
}

static int check_fit(struct parse *st)
{
    struct sim_bridge *b = &st->b;
    for (size_t i = 0; i < b->nfit; i++) {
        double v = sim_bridge_param_get(&b->p, b->fit[i].param);
        if (v < b->fit[i].lo || v > b->fit[i].hi)
            return failf(st, st->fit_line[i], "fit", "parameter",
                         "%s: the bridge's value %g is outside the bounds %g .. %g",
                         sim_bridge_param_name(b->fit[i].param), v, b->fit[i].lo, b->fit[i].hi);
    }
    if (!b->fitted)
        return 0;
    size_t n = b->nfit;
    if (n == 0)
        return failf(st, st->fitted_line, "fitted", NULL, "a fit result without a [fit] section");
    memset(b->cov_log, 0, sizeof(b->cov_log));
    int seen[MAX_COV] = {0};
    for (size_t i = 0; i < n; i++)
        b->identified[i] = 1;
    for (size_t k = 0; k < st->nunid; k++) {
        int i = fit_index(b, st->unid[k]);
        if (i < 0)
            return failf(st, st->unid_line[k], "fitted", "unidentified",
                         "%s is not a [fit] parameter", sim_bridge_param_name(st->unid[k]));
        b->identified[i] = 0;
    }
    for (size_t k = 0; k < st->ncov; k++) {
        int i = fit_index(b, st->cov_a[k]), j = fit_index(b, st->cov_b[k]);
        if (i < 0 || j < 0)
            return failf(st, st->cov_line[k], "fitted", "covariance", "%s is not a [fit] parameter",
                         sim_bridge_param_name(i < 0 ? st->cov_a[k] : st->cov_b[k]));
        if (seen[i * n + j])
            return failf(st, st->cov_line[k], "fitted", "covariance", "%s, %s given twice",
                         sim_bridge_param_name(st->cov_a[k]), sim_bridge_param_name(st->cov_b[k]));
        if (i == j && !(st->cov_v[k] >= 0))
            return failf(st, st->cov_line[k], "fitted", "covariance", "a variance must be >= 0");
        seen[i * n + j] = seen[j * n + i] = 1;
        b->cov_log[i * n + j] = b->cov_log[j * n + i] = st->cov_v[k];
    }
    for (size_t i = 0; i < n; i++)
        if (!seen[i * n + i])
            return failf(st, st->fitted_line, "fitted", "covariance", "no variance for %s",
                         sim_bridge_param_name(b->fit[i].param));
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < i; j++)
            if (b->cov_log[i * n + j] * b->cov_log[i * n + j] >
                b->cov_log[i * n + i] * b->cov_log[j * n + j] * (1 + 1e-9))
                return failf(st, st->fitted_line, "fitted", "covariance",
                             "%s, %s: |correlation| > 1", sim_bridge_param_name(b->fit[i].param),
                             sim_bridge_param_name(b->fit[j].param));
    return 0;
}

void sim_bridge_default(struct sim_bridge *ret)
{
    memset(ret, 0, sizeof(*ret));
    sim_model_params_default(&ret->p);
}

int sim_bridge_parse_string(const char *text, const char *name, struct sim_bridge *ret, char *err,
                            size_t errlen)
{
    if (!text || !ret)
        return -EINVAL;
    struct parse *st = calloc(1, sizeof(*st));
    if (!st)
        return -ENOMEM;
    sim_bridge_default(&st->b);
    st->name = name ? name : "<string>";
    st->pos = text;
    st->err = err;
    st->errlen = errlen;
    if (err && errlen)
        err[0] = '\0';
    int r = ini_parse_stream(reader, st, handler, st);
    if (r < 0) {
        r = -ENOMEM;
        if (err && errlen)
            snprintf(err, errlen, "%s: out of memory", st->name);
    } else if (r > 0 && (!st->errline || (unsigned)r < st->errline)) {
        st->errline = 0;
        r = failf(st, (unsigned)r, NULL, NULL, "not 'key = value', a [section] or a comment");
    } else if (st->errline) {
        r = -EINVAL;
    } else if (!st->key_line[key_index("bridge", "format")]) {
        r = failf(st, 1, "bridge", "format",
                  "missing: a bridge file starts with [bridge] "
                  "format = %d",
                  SIM_BRIDGE_FORMAT);
    } else {
        r = check_model(st);
        if (r == 0)
            r = check_fit(st);
    }
    if (r == 0)
        *ret = st->b;
    free(st);
    return r;
}

int sim_bridge_read(const char *path, struct sim_bridge *ret, char *err, size_t errlen)
{
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        int e = errno;
        if (err && errlen)
            snprintf(err, errlen, "%s: %s", path, strerror(e));
        return -e;
    }
    char *buf = malloc(FILE_MAX + 1);
    if (!buf) {
        close(fd);
        return -ENOMEM;
    }
    size_t n = 0;
    int r = 0;
    for (;;) {
        ssize_t k = read(fd, buf + n, FILE_MAX + 1 - n);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0) {
            r = -errno;
            if (err && errlen)
                snprintf(err, errlen, "%s: %s", path, strerror(-r));
            break;
        }
        if (k == 0)
            break;
        n += (size_t)k;
        if (n > FILE_MAX) {
            r = -EFBIG;
            if (err && errlen)
                snprintf(err, errlen, "%s: larger than %d bytes", path, FILE_MAX);
            break;
        }
    }
    close(fd);
    if (r == 0) {
        buf[n] = '\0';
        if (memchr(buf, '\0', n)) {
            r = -EINVAL;
            if (err && errlen)
                snprintf(err, errlen, "%s: a NUL byte: not a text file", path);
        } else
            r = sim_bridge_parse_string(buf, path, ret, err, errlen);
    }
    free(buf);
    return r;
}

/* ---- writing ------------------------------------------------------------------------------- */

static int reads_back(const char *text, double v)
{
    double back;
    return drv_text_double(text, &back) == 0 && back == v;
}

/* The shortest text that reads back (drv_text) to the same double: %g, or plain decimals when
 * those are no longer (2400, not 2.4e+03). */
static void fmt_exact(char *buf, size_t len, double v)
{
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, len, "%.*g", prec, v);
        if (reads_back(buf, v))
            break;
    }
    if (!(fabs(v) < 1e15) || !strchr(buf, 'e'))
        return;
    char alt[64];
    for (int dec = 0; dec <= 17; dec++) {
        snprintf(alt, sizeof(alt), "%.*f", dec, v);
        if (reads_back(alt, v)) {
            if (strlen(alt) <= strlen(buf) && strlen(alt) < len)
                strcpy(buf, alt);
            return;
        }
    }
}

static int write_locked(FILE *f, const struct sim_bridge *b)
{
    struct sim_model_params q = b->p;
    q.span_right_m = sim_model_span_right(&b->p);
    q.s1_x_m = sim_model_sensor_x(&b->p, SIM_S1);
    q.s3_x_m = sim_model_sensor_x(&b->p, SIM_S3);
    const char *base = (const char *)&q;
    char num[64];
    fprintf(f, "; bridge description file (bridge-sim(1), BRIDGE FILES; sim/bridge-model.md)\n");
    const char *sec = "";
    for (size_t k = 0; k < NKEYS; k++) {
        const struct key *ky = &keys[k];
        if (strcmp(sec, ky->sec) != 0) {
            fprintf(f, "%s[%s]\n", k ? "\n" : "", ky->sec);
            sec = ky->sec;
        }
        if (ky->doc)
            fprintf(f, "; %s\n", ky->doc);
        int i;
        switch (ky->kind) {
        case K_FORMAT:
            fprintf(f, "%s = %d\n", ky->name, SIM_BRIDGE_FORMAT);
            break;
        case K_NAME:
            fprintf(f, "%s = %s\n", ky->name, b->name);
            break;
        case K_SOIL_MODEL:
            fprintf(f, "%s = %s\n", ky->name,
                    b->p.soil_model == SIM_SOIL_LAYERED ? "layered" : "api_sand");
            break;
        case K_REAL: {
            double d;
            memcpy(&d, base + ky->off, sizeof(d));
            fmt_exact(num, sizeof(num), d);
            fprintf(f, "%s = %s\n", ky->name, num);
            break;
        }
        case K_INT:
            memcpy(&i, base + ky->off, sizeof(i));
            fprintf(f, "%s = %d\n", ky->name, i);
            break;
        case K_TIP:
            memcpy(&i, base + ky->off, sizeof(i));
            fprintf(f, "%s = %s\n", ky->name, tip_names[i]);
            break;
        case K_DREF:
            memcpy(&i, base + ky->off, sizeof(i));
            fprintf(f, "%s = %s\n", ky->name, dref_names[i]);
            break;
        case K_BOOL:
            memcpy(&i, base + ky->off, sizeof(i));
            fprintf(f, "%s = %s\n", ky->name, i ? "yes" : "no");
            break;
        }
        if (!strcmp(ky->name, "abutment_piles_soil") && b->p.soil_model == SIM_SOIL_LAYERED) {
            fprintf(f, "; layered: layer = Z_TOP_M, Z_BOTTOM_M, K_LATERAL, K_VERTICAL (springs "
                       "per metre of pile, N/m^2)\n");
            for (int l = 0; l < b->p.n_layers; l++) {
                const struct sim_soil_layer *ly = &b->p.layer[l];
                char a[64], c[64], d[64], e[64];
                fmt_exact(a, sizeof(a), ly->z_top_m);
                fmt_exact(c, sizeof(c), ly->z_bottom_m);
                fmt_exact(d, sizeof(d), ly->k_lateral);
                fmt_exact(e, sizeof(e), ly->k_vertical);
                fprintf(f, "layer = %s, %s, %s, %s\n", a, c, d, e);
            }
        }
    }
    if (b->nfit) {
        fprintf(f, "\n[fit]\n; parameters uncertain on the real bridge, fitted by bridge-sim fit:"
                   "\n; parameter = NAME, LOW, HIGH (bounds in the parameter's unit)\n");
        for (size_t i = 0; i < b->nfit; i++) {
            char lo[64], hi[64];
            fmt_exact(lo, sizeof(lo), b->fit[i].lo);
            fmt_exact(hi, sizeof(hi), b->fit[i].hi);
            fprintf(f, "parameter = %s, %s, %s\n", sim_bridge_param_name(b->fit[i].param), lo, hi);
        }
    }
    if (b->fitted && b->nfit) {
        size_t n = b->nfit;
        fprintf(f, "\n[fitted]\n; written by bridge-sim fit: covariance of ln(parameter) (the "
                   "diagonal is the squared\n; relative standard error); a parameter the data "
                   "could not pin is 'unidentified' and\n; carries the variance of a uniform "
                   "distribution over its bounds\n");
        fmt_exact(num, sizeof(num), b->chi2);
        fprintf(f, "chi2 = %s\n", num);
        if (b->n_observations > 0) /* a hand-made [fitted] may leave it out */
            fprintf(f, "observations = %d\n", b->n_observations);
        for (size_t i = 0; i < n; i++)
            if (!b->identified[i])
                fprintf(f, "unidentified = %s\n", sim_bridge_param_name(b->fit[i].param));
        for (size_t i = 0; i < n; i++)
            for (size_t j = i; j < n; j++) {
                fmt_exact(num, sizeof(num), b->cov_log[i * n + j]);
                fprintf(f, "covariance = %s, %s, %s\n", sim_bridge_param_name(b->fit[i].param),
                        sim_bridge_param_name(b->fit[j].param), num);
            }
    }
    return ferror(f) ? -EIO : 0;
}

int sim_bridge_write(FILE *f, const struct sim_bridge *b)
{
    locale_t c = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    if (!c)
        return -ENOMEM;
    locale_t old = uselocale(c);
    int r = write_locked(f, b);
    uselocale(old);
    freelocale(c);
    return r;
}

int sim_bridge_write_file(const char *path, const struct sim_bridge *b)
{
    size_t len = strlen(path);
    char *tmp = malloc(len + 16);
    if (!tmp)
        return -ENOMEM;
    snprintf(tmp, len + 16, "%s.tmpXXXXXX", path);
    int fd = mkostemp(tmp, O_CLOEXEC);
    if (fd < 0) {
        int e = errno;
        free(tmp);
        return -e;
    }
    FILE *f = fdopen(fd, "w");
    if (!f) {
        int e = errno;
        close(fd);
        unlink(tmp);
        free(tmp);
        return -e;
    }
    int r = sim_bridge_write(f, b);
    if (fflush(f) != 0 && r == 0)
        r = -errno;
    if (r == 0 && fsync(fd) != 0)
        r = -errno;
    if (fchmod(fd, 0644) != 0 && r == 0)
        r = -errno;
    if (fclose(f) != 0 && r == 0)
        r = -EIO;
    if (r == 0 && rename(tmp, path) != 0)
        r = -errno;
    if (r < 0)
        unlink(tmp);
    free(tmp);
    return r;
}
