/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_model: nodes, members, soil springs, scour, temperature and banded assembly of the bridge
 * model of sim/bridge-model.md (see sim_model.h for the conventions). */
#include "sim/sim_model.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "drivers/drv_text.h"
#include "sim/sim_eigen.h"
#include "sim/sim_elem.h"

#define TEMP_MIN_C   (-60.0)
#define TEMP_MAX_C   100.0
#define MESH_TOL     1e-9
#define NSUPPORTS    3
#define SUPPORT_PIER 1

struct elem {
    int a, b;   /* node ids */
    int member; /* enum sim_member */
    double c, s;
};

struct spring {
    int node;
    int comp;      /* SIM_DOF_U (lateral) or SIM_DOF_V (vertical) */
    double k;      /* N/m */
    int pier;      /* on a pier pile: removed by scour */
    double z_node; /* depth of the node below the pile head, m (scour removes z_node <= depth) */
};

struct sim_model {
    struct sim_model_params p;
    struct sim_state state;
    int ne_left, ne_right, ne_col, ne_pile; /* elements per span, column, pile */
    int s1_node, s3_node;                   /* deck nodes of S1 and S3 */
    int nodes, ndeck;
    double *x, *y; /* [nodes] */
    int *dofmap;   /* [3 nodes] banded index or -1 */
    int n, kd;
    struct elem *el;
    int nel;
    struct spring *sp;
    int nsp;
    double *kb, *mb; /* [(kd + 1) n] */
    int *ambient;
    int nambient;
    int *deck_node;
    double *deck_x;
    int sensor[SIM_SENSOR_COUNT];
    double a0, a1;
    struct sim_eigen *eig; /* for SIM_DAMPING_CURRENT */
};

void sim_model_params_default(struct sim_model_params *ret)
{
    memset(ret, 0, sizeof(*ret));
    ret->span_m = 25.0;
    ret->elem_len_m = 0.5;
    ret->column_height_m = 6.0;
    ret->pile_length_m = 15.0;
    /* Table 1 (EI in kN m^2 there, N m^2 here) */
    ret->member[SIM_MEMBER_DECK] = (struct sim_member_props){0.1032e9 * 1e3, 22.84e3, 0.0, 0.0};
    ret->member[SIM_MEMBER_LHS_COLUMNS] =
        (struct sim_member_props){0.8694e6 * 1e3, 4.241e3, 0.0, 0.0};
    ret->member[SIM_MEMBER_PIER] = (struct sim_member_props){39806550.0 * 1e3, 17325.0, 0.0, 0.0};
    ret->member[SIM_MEMBER_RHS_COLUMNS] =
        (struct sim_member_props){1.0626e6 * 1e3, 4.241e3, 0.0, 0.0};
    ret->member[SIM_MEMBER_LHS_PILES] =
        (struct sim_member_props){2.2266e6 * 1e3, 6.7858e3, 0.6, 0.0};
    ret->member[SIM_MEMBER_PIER_PILES] =
        (struct sim_member_props){4.3488e6 * 1e3, 8.4823e3, 0.75, 0.0};
    ret->member[SIM_MEMBER_RHS_PILES] =
        (struct sim_member_props){2.2266e6 * 1e3, 6.7858e3, 0.6, 0.0};
    ret->e0_pa = 35e9;
    ret->density = 2400.0;
    ret->soil_k = 16.3e6;
    ret->spring_h_m = 0.5;
    ret->tz_K = 0.8;
    ret->tz_delta_deg = 25.0;
    ret->gamma_sub = 10e3;
    ret->z_peak_m = 2.54e-3;
    ret->spring_multiplier = 1.0;
    ret->spring_z_shift_m = 0.0;
    ret->pile_tip = SIM_TIP_PINNED;
    ret->abutment_piles_soil = 1;
    ret->beta_per_c = -0.0118;
    ret->t0_c = 10.0;
    ret->damping_ratio = 0.02;
    ret->damping_mode_a = 1;
    ret->damping_mode_b = 2;
    ret->damping_ref = SIM_DAMPING_REFERENCE;
    ret->span_right_m = 0.0; /* = span_m */
    ret->s1_x_m = -1.0;      /* middle of the left span */
    ret->s3_x_m = -1.0;      /* middle of the right span */
}

double sim_model_span_right(const struct sim_model_params *p)
{
    return p->span_right_m > 0.0 ? p->span_right_m : p->span_m;
}

double sim_model_sensor_x(const struct sim_model_params *p, enum sim_sensor s)
{
    switch (s) {
    case SIM_S1:
        return p->s1_x_m >= 0.0 ? p->s1_x_m : 0.5 * p->span_m;
    case SIM_S2:
        return p->span_m;
    default:
        return p->s3_x_m >= 0.0 ? p->s3_x_m : p->span_m + 0.5 * sim_model_span_right(p);
    }
}

void sim_temps_t0(struct sim_temps *ret)
{
    *ret = (struct sim_temps){10.0, 10.0, 10.0, 10.0};
}

void sim_temps_tk(struct sim_temps *ret)
{
    *ret = (struct sim_temps){26.5, 26.5, 19.25, 10.0};
}

void sim_state_default(struct sim_state *ret)
{
    ret->scour_m = 0.0;
    sim_temps_t0(&ret->temp);
}

static int temp_ok(double t)
{
    return isfinite(t) && t >= TEMP_MIN_C && t <= TEMP_MAX_C;
}

int sim_temps_parse(const char *spec, const struct sim_temps *base, struct sim_temps *ret)
{
    if (!spec || !*spec)
        return -EINVAL;
    if (!strcasecmp(spec, "T0")) {
        sim_temps_t0(ret);
        return 0;
    }
    if (!strcasecmp(spec, "Tk")) {
        sim_temps_tk(ret);
        return 0;
    }
    struct sim_temps t;
    if (base)
        t = *base;
    else
        sim_temps_t0(&t);
    const char *p = spec;
    for (;;) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        const char *eq = memchr(p, '=', len);
        if (!eq)
            return -EINVAL;
        size_t klen = (size_t)(eq - p);
        double v;
        if (drv_text_double_n(eq + 1, len - klen - 1, &v) < 0)
            return -EINVAL;
        if (!temp_ok(v))
            return -EINVAL;
#define KEY(s) (klen == strlen(s) && !strncasecmp(p, s, klen))
        if (KEY("deck"))
            t.deck_c = v;
        else if (KEY("pier"))
            t.pier_c = v;
        else if (KEY("abutment") || KEY("columns"))
            t.abutment_c = v;
        else if (KEY("piles") || KEY("pile"))
            t.pile_c = v;
        else if (KEY("all"))
            t = (struct sim_temps){v, v, v, v};
        else
            return -EINVAL;
#undef KEY
        if (!comma)
            break;
        p = comma + 1;
    }
    *ret = t;
    return 0;
}

/* ---- geometry -------------------------------------------------------------------------- */

/* n such that len = n * h within MESH_TOL, or -1. */
static int mesh_count(double len, double h)
{
    double q = len / h;
    double r = round(q);
    if (r < 1.0 || r > 100000.0 || fabs(len - r * h) > MESH_TOL)
        return -1;
    return (int)r;
}

/* Node id of support s (0 LHS, 1 pier, 2 RHS) at level j (0 = deck joint, 1 .. ne_col column,
 * ne_col + 1 .. ne_col + ne_pile pile, the last one the tip). */
static int support_node(const struct sim_model *m, int s, int j)
{
    if (j == 0)
        return s == 0 ? 0 : s == 1 ? m->ne_left : m->ne_left + m->ne_right;
    return m->ndeck + s * (m->ne_col + m->ne_pile) + (j - 1);
}

static int column_member(int s)
{
    return s == 0 ? SIM_MEMBER_LHS_COLUMNS : s == 1 ? SIM_MEMBER_PIER : SIM_MEMBER_RHS_COLUMNS;
}

static int pile_member(int s)
{
    return s == 0 ? SIM_MEMBER_LHS_PILES : s == 1 ? SIM_MEMBER_PIER_PILES : SIM_MEMBER_RHS_PILES;
}

int sim_model_layers_check(const struct sim_model_params *p)
{
    if (p->n_layers < 1 || p->n_layers > SIM_SOIL_MAX_LAYERS)
        return -1;
    for (int i = 0; i < p->n_layers; i++) {
        const struct sim_soil_layer *ly = &p->layer[i];
        double top = i == 0 ? 0.0 : p->layer[i - 1].z_bottom_m;
        if (fabs(ly->z_top_m - top) > MESH_TOL || !(ly->z_bottom_m > ly->z_top_m) ||
            !isfinite(ly->z_bottom_m) || !(ly->k_lateral >= 0.0) || !(ly->k_vertical >= 0.0) ||
            !isfinite(ly->k_lateral) || !isfinite(ly->k_vertical))
            return i + 1;
    }
    /* the profile covers every spring: down to the pile tip (and any z shift) */
    if (p->layer[p->n_layers - 1].z_bottom_m < p->pile_length_m + p->spring_z_shift_m - MESH_TOL)
        return p->n_layers;
    return 0;
}

static int params_valid(const struct sim_model_params *p)
{
    if (!(p->elem_len_m > 0.0) || !isfinite(p->elem_len_m))
        return 0;
    if (mesh_count(p->span_m, p->elem_len_m) < 1 ||
        mesh_count(sim_model_span_right(p), p->elem_len_m) < 1 ||
        mesh_count(p->column_height_m, p->elem_len_m) < 1 ||
        mesh_count(p->pile_length_m, p->elem_len_m) < 1)
        return 0;
    for (int i = 0; i < SIM_MEMBER_COUNT; i++)
        if (!(p->member[i].ei > 0.0) || !(p->member[i].mass > 0.0) || !isfinite(p->member[i].ei) ||
            !isfinite(p->member[i].mass) || !(p->member[i].diameter_m >= 0.0))
            return 0;
    if (!(p->e0_pa > 0.0) || !(p->density > 0.0) || !(p->soil_k >= 0.0) || !(p->spring_h_m > 0.0) ||
        !(p->tz_K >= 0.0) || !(p->gamma_sub >= 0.0) || !(p->z_peak_m > 0.0) ||
        !(p->spring_multiplier >= 0.0) || !isfinite(p->spring_z_shift_m) ||
        !isfinite(p->tz_delta_deg))
        return 0;
    if (p->soil_model != SIM_SOIL_API_SAND && p->soil_model != SIM_SOIL_LAYERED)
        return 0;
    if (p->soil_model == SIM_SOIL_LAYERED && sim_model_layers_check(p) != 0)
        return 0;
    for (int i = 0; i < SIM_MEMBER_COUNT; i++)
        if (!(p->member[i].ea >= 0.0) || !isfinite(p->member[i].ea))
            return 0;
    if (p->pile_tip != SIM_TIP_PINNED && p->pile_tip != SIM_TIP_FIXED &&
        p->pile_tip != SIM_TIP_FREE)
        return 0;
    if (!isfinite(p->beta_per_c) || !temp_ok(p->t0_c) || !(p->damping_ratio >= 0.0) ||
        p->damping_ratio >= 1.0)
        return 0;
    if (p->damping_mode_a < 1 || p->damping_mode_b < 1 || p->damping_mode_a == p->damping_mode_b ||
        p->damping_mode_a > SIM_EIGEN_MAX_MODES || p->damping_mode_b > SIM_EIGEN_MAX_MODES)
        return 0;
    if (p->damping_ref != SIM_DAMPING_REFERENCE && p->damping_ref != SIM_DAMPING_CURRENT)
        return 0;
    /* S1 on a deck node inside the left span, S3 inside the right span */
    double x1 = sim_model_sensor_x(p, SIM_S1), x3 = sim_model_sensor_x(p, SIM_S3);
    double sl = p->span_m, sr = sim_model_span_right(p);
    if (mesh_count(x1, p->elem_len_m) < 1 || !(x1 < sl) || mesh_count(x3, p->elem_len_m) < 1 ||
        !(x3 > sl) || !(x3 < sl + sr))
        return 0;
    return 1;
}

/* The layer with z_top <= z < z_bottom (the last one also holds its bottom), or NULL. */
static const struct sim_soil_layer *layer_at(const struct sim_model_params *p, double z)
{
    for (int i = 0; i < p->n_layers; i++) {
        const struct sim_soil_layer *ly = &p->layer[i];
        if (z >= ly->z_top_m &&
            (z < ly->z_bottom_m || (i == p->n_layers - 1 && z <= ly->z_bottom_m)))
            return ly;
    }
    return NULL;
}

static int build_geometry(struct sim_model *m)
{
    const struct sim_model_params *p = &m->p;
    double h = p->elem_len_m;
    m->ne_left = mesh_count(p->span_m, h);
    m->ne_right = mesh_count(sim_model_span_right(p), h);
    m->s1_node = mesh_count(sim_model_sensor_x(p, SIM_S1), h);
    m->s3_node = mesh_count(sim_model_sensor_x(p, SIM_S3), h);
    m->ne_col = mesh_count(p->column_height_m, h);
    m->ne_pile = mesh_count(p->pile_length_m, h);
    m->ndeck = m->ne_left + m->ne_right + 1;
    int per = m->ne_col + m->ne_pile;
    m->nodes = m->ndeck + NSUPPORTS * per;
    m->nel = m->ne_left + m->ne_right + NSUPPORTS * per;
    m->nsp = 2 * NSUPPORTS * m->ne_pile;
    m->x = calloc((size_t)m->nodes, sizeof(double));
    m->y = calloc((size_t)m->nodes, sizeof(double));
    m->dofmap = calloc((size_t)m->nodes * 3, sizeof(int));
    m->el = calloc((size_t)m->nel, sizeof(*m->el));
    m->sp = calloc((size_t)m->nsp, sizeof(*m->sp));
    m->deck_node = calloc((size_t)m->ndeck, sizeof(int));
    m->deck_x = calloc((size_t)m->ndeck, sizeof(double));
    if (!m->x || !m->y || !m->dofmap || !m->el || !m->sp || !m->deck_node || !m->deck_x)
        return -ENOMEM;

    int e = 0;
    for (int i = 0; i < m->ndeck; i++) {
        m->x[i] = i * h;
        m->y[i] = 0.0;
        m->deck_node[i] = i;
        m->deck_x[i] = i * h;
        if (i + 1 < m->ndeck)
            m->el[e++] = (struct elem){i, i + 1, SIM_MEMBER_DECK, 1.0, 0.0};
    }
    int ns = 0;
    for (int s = 0; s < NSUPPORTS; s++) {
        double xs = support_node(m, s, 0) * h;
        for (int j = 1; j <= per; j++) {
            int id = support_node(m, s, j);
            m->x[id] = xs;
            m->y[id] = -j * h;
            int member = j <= m->ne_col ? column_member(s) : pile_member(s);
            /* local x' points down: from the upper node a to the lower node b */
            m->el[e++] = (struct elem){support_node(m, s, j - 1), id, member, 0.0, -1.0};
            if (j > m->ne_col && (s == SUPPORT_PIER || p->abutment_piles_soil)) {
                int i = j - m->ne_col; /* 1 .. ne_pile: node below the pile head */
                double zn = i * h;
                double z = zn + p->spring_z_shift_m;
                if (z < 0.0)
                    z = 0.0;
                double d = p->member[pile_member(s)].diameter_m;
                /* lateral p-y: k z h; vertical t-z: t_max / z_peak pi D h,
                   t_max = K sigma_v' tan(delta), sigma_v' = gamma' z (API RP2A) */
                double klat, kver;
                if (p->soil_model == SIM_SOIL_LAYERED) {
                    /* direct stiffness per metre of pile of the layer holding z */
                    const struct sim_soil_layer *ly = layer_at(p, z);
                    klat = ly ? ly->k_lateral * p->spring_h_m : 0.0;
                    kver = ly ? ly->k_vertical * p->spring_h_m : 0.0;
                } else {
                    klat = p->soil_k * z * p->spring_h_m;
                    double tmax = p->tz_K * p->gamma_sub * z * tan(p->tz_delta_deg * M_PI / 180.0);
                    kver = tmax / p->z_peak_m * M_PI * d * p->spring_h_m;
                }
                m->sp[ns++] = (struct spring){id, SIM_DOF_U, klat * p->spring_multiplier,
                                              s == SUPPORT_PIER, zn};
                m->sp[ns++] = (struct spring){id, SIM_DOF_V, kver * p->spring_multiplier,
                                              s == SUPPORT_PIER, zn};
            }
        }
    }
    m->nsp = ns;
    return 0;
}

/* Cuthill-McKee numbering from the LHS pile tip: breadth-first along the structure, neighbours
 * of lower degree first. On this tree it interleaves the right deck with the pier below the
 * joint, so every element spans at most 2 positions (kd = 8 with 3 DOFs per node). */
static int number_dofs(struct sim_model *m)
{
    int nn = m->nodes;
    int *deg = calloc((size_t)nn, sizeof(int));
    int *adj = calloc((size_t)nn * 4, sizeof(int));
    int *order = calloc((size_t)nn, sizeof(int));
    int *seen = calloc((size_t)nn, sizeof(int));
    int *pos = calloc((size_t)nn, sizeof(int));
    int r = -ENOMEM;
    if (!deg || !adj || !order || !seen || !pos)
        goto out;
    r = -EINVAL;
    for (int e = 0; e < m->nel; e++) {
        int a = m->el[e].a, b = m->el[e].b;
        if (deg[a] >= 4 || deg[b] >= 4)
            goto out;
        adj[a * 4 + deg[a]++] = b;
        adj[b * 4 + deg[b]++] = a;
    }
    int head = 0, tail = 0;
    int start = support_node(m, 0, m->ne_col + m->ne_pile);
    order[tail++] = start;
    seen[start] = 1;
    while (head < tail) {
        int v = order[head++];
        int nb[4], k = 0;
        for (int i = 0; i < deg[v]; i++)
            if (!seen[adj[v * 4 + i]])
                nb[k++] = adj[v * 4 + i];
        for (int i = 1; i < k; i++) /* insertion sort by degree, then node id */
            for (int j = i; j > 0 && (deg[nb[j]] < deg[nb[j - 1]] ||
                                      (deg[nb[j]] == deg[nb[j - 1]] && nb[j] < nb[j - 1]));
                 j--) {
                int t = nb[j];
                nb[j] = nb[j - 1];
                nb[j - 1] = t;
            }
        for (int i = 0; i < k; i++) {
            seen[nb[i]] = 1;
            order[tail++] = nb[i];
        }
    }
    if (tail != nn)
        goto out;
    /* constrained DOFs: the pile tips */
    for (int i = 0; i < nn * 3; i++)
        m->dofmap[i] = 0;
    for (int s = 0; s < NSUPPORTS; s++) {
        int tip = support_node(m, s, m->ne_col + m->ne_pile);
        if (m->p.pile_tip != SIM_TIP_FREE) {
            m->dofmap[tip * 3 + SIM_DOF_U] = -1;
            m->dofmap[tip * 3 + SIM_DOF_V] = -1;
        }
        if (m->p.pile_tip == SIM_TIP_FIXED)
            m->dofmap[tip * 3 + SIM_DOF_THETA] = -1;
    }
    int n = 0;
    for (int k = 0; k < nn; k++)
        for (int c = 0; c < 3; c++) {
            int *d = &m->dofmap[order[k] * 3 + c];
            *d = *d < 0 ? -1 : n++;
        }
    m->n = n;
    int kd = 0;
    for (int e = 0; e < m->nel; e++) {
        int lo = n, hi = -1;
        for (int c = 0; c < 6; c++) {
            int d = m->dofmap[(c < 3 ? m->el[e].a : m->el[e].b) * 3 + c % 3];
            if (d < 0)
                continue;
            lo = d < lo ? d : lo;
            hi = d > hi ? d : hi;
        }
        if (hi - lo > kd)
            kd = hi - lo;
    }
    m->kd = kd;
    r = 0;
out:
    free(deg);
    free(adj);
    free(order);
    free(seen);
    free(pos);
    return r;
}

static void band_add(double *ab, int kd, int i, int j, double v)
{
    if (i > j) {
        int t = i;
        i = j;
        j = t;
    }
    ab[(kd + i - j) + j * (kd + 1)] += v;
}

static void add_elem(const struct sim_model *m, double *ab, const struct elem *el,
                     const double a[36])
{
    int d[6];
    for (int c = 0; c < 6; c++)
        d[c] = m->dofmap[(c < 3 ? el->a : el->b) * 3 + c % 3];
    for (int i = 0; i < 6; i++) {
        if (d[i] < 0)
            continue;
        for (int j = 0; j < 6; j++)
            if (d[j] >= d[i])
                band_add(ab, m->kd, d[i], d[j], a[i * 6 + j]);
    }
}

static double temp_of(const struct sim_temps *t, int member)
{
    switch (member) {
    case SIM_MEMBER_DECK:
        return t->deck_c;
    case SIM_MEMBER_PIER:
        return t->pier_c;
    case SIM_MEMBER_LHS_COLUMNS:
    case SIM_MEMBER_RHS_COLUMNS:
        return t->abutment_c;
    default:
        return t->pile_c;
    }
}

static int spring_active(const struct spring *sp, double scour)
{
    return !(sp->pier && sp->z_node <= scour + MESH_TOL);
}

static void assemble_k(struct sim_model *m)
{
    const struct sim_model_params *p = &m->p;
    size_t len = (size_t)(m->kd + 1) * (size_t)m->n;
    memset(m->kb, 0, len * sizeof(double));
    double h = p->elem_len_m;
    for (int e = 0; e < m->nel; e++) {
        const struct elem *el = &m->el[e];
        const struct sim_member_props *mp = &p->member[el->member];
        /* Eq. 6: E_k = E_0 (1 + beta dT), scaling EI and EA alike */
        double f = 1.0 + p->beta_per_c * (temp_of(&m->state.temp, el->member) - p->t0_c);
        double ea = f * (mp->ea > 0.0 ? mp->ea : p->e0_pa * mp->mass / p->density);
        double k[36];
        sim_elem_frame_k_global(ea, f * mp->ei, h, el->c, el->s, k);
        add_elem(m, m->kb, el, k);
    }
    for (int i = 0; i < m->nsp; i++) {
        const struct spring *sp = &m->sp[i];
        int d = m->dofmap[sp->node * 3 + sp->comp];
        /* ground DOF fixed: only the structural diagonal term remains */
        if (d >= 0 && spring_active(sp, m->state.scour_m))
            band_add(m->kb, m->kd, d, d, sp->k);
    }
}

static void assemble_m(struct sim_model *m)
{
    const struct sim_model_params *p = &m->p;
    size_t len = (size_t)(m->kd + 1) * (size_t)m->n;
    memset(m->mb, 0, len * sizeof(double));
    for (int e = 0; e < m->nel; e++) {
        const struct elem *el = &m->el[e];
        double a[36];
        sim_elem_frame_m_global(p->member[el->member].mass, p->elem_len_m, el->c, el->s, a);
        add_elem(m, m->mb, el, a);
    }
}

static int build_lists(struct sim_model *m)
{
    m->ambient = calloc(2 * (size_t)m->ndeck + (size_t)m->ne_col, sizeof(int));
    if (!m->ambient)
        return -ENOMEM;
    int k = 0;
    for (int i = 0; i < m->ndeck; i++) {
        m->ambient[k++] = m->dofmap[i * 3 + SIM_DOF_U];
        m->ambient[k++] = m->dofmap[i * 3 + SIM_DOF_V];
    }
    for (int j = 1; j <= m->ne_col; j++)
        m->ambient[k++] = m->dofmap[support_node(m, SUPPORT_PIER, j) * 3 + SIM_DOF_U];
    /* sort ascending (small list, insertion sort) */
    for (int i = 1; i < k; i++)
        for (int j = i; j > 0 && m->ambient[j] < m->ambient[j - 1]; j--) {
            int t = m->ambient[j];
            m->ambient[j] = m->ambient[j - 1];
            m->ambient[j - 1] = t;
        }
    m->nambient = k;
    m->sensor[SIM_S1] = m->dofmap[m->s1_node * 3 + SIM_DOF_V];
    m->sensor[SIM_S2] = m->dofmap[m->ne_left * 3 + SIM_DOF_U];
    m->sensor[SIM_S3] = m->dofmap[m->s3_node * 3 + SIM_DOF_V];
    return 0;
}

static int fit_damping(struct sim_model *m)
{
    struct sim_modes modes;
    int r = sim_eigen_solve(m->eig, m, &modes);
    /* -ERANGE (no sway mode found) still leaves frequencies; treat as an error all the same */
    if (r < 0)
        return r;
    sim_rayleigh_fit(m->p.damping_ratio, modes.omega[m->p.damping_mode_a - 1],
                     modes.omega[m->p.damping_mode_b - 1], &m->a0, &m->a1);
    return 0;
}

int sim_model_new(const struct sim_model_params *params, struct sim_model **ret)
{
    if (!params || !ret || !params_valid(params))
        return -EINVAL;
    struct sim_model *m = calloc(1, sizeof(*m));
    if (!m)
        return -ENOMEM;
    m->p = *params;
    sim_state_default(&m->state);
    int r = build_geometry(m);
    if (r < 0)
        goto fail;
    r = number_dofs(m);
    if (r < 0)
        goto fail;
    r = build_lists(m);
    if (r < 0)
        goto fail;
    size_t len = (size_t)(m->kd + 1) * (size_t)m->n;
    m->kb = calloc(len, sizeof(double));
    m->mb = calloc(len, sizeof(double));
    r = -ENOMEM;
    if (!m->kb || !m->mb)
        goto fail;
    assemble_m(m);
    assemble_k(m);
    int nm = m->p.damping_mode_a > m->p.damping_mode_b ? m->p.damping_mode_a : m->p.damping_mode_b;
    if (nm < 2)
        nm = 2;
    r = sim_eigen_new(m->n, m->kd, nm, SIM_EIGEN_DEFAULT, &m->eig);
    if (r < 0)
        goto fail;
    r = fit_damping(m);
    if (r < 0)
        goto fail;
    *ret = m;
    return 0;
fail:
    sim_model_free(m);
    return r;
}

struct sim_model *sim_model_free(struct sim_model *m)
{
    if (!m)
        return NULL;
    sim_eigen_free(m->eig);
    free(m->x);
    free(m->y);
    free(m->dofmap);
    free(m->el);
    free(m->sp);
    free(m->kb);
    free(m->mb);
    free(m->ambient);
    free(m->deck_node);
    free(m->deck_x);
    free(m);
    return NULL;
}

const struct sim_model_params *sim_model_params(const struct sim_model *m)
{
    return &m->p;
}

int sim_model_set_state(struct sim_model *m, const struct sim_state *s)
{
    if (!m || !s)
        return -EINVAL;
    double sc = s->scour_m;
    if (!isfinite(sc) || sc < 0.0 || sc > m->p.pile_length_m + MESH_TOL)
        return -EINVAL;
    double q = round(sc / m->p.elem_len_m);
    if (fabs(sc - q * m->p.elem_len_m) > MESH_TOL)
        return -EINVAL;
    const struct sim_temps *t = &s->temp;
    if (!temp_ok(t->deck_c) || !temp_ok(t->pier_c) || !temp_ok(t->abutment_c) ||
        !temp_ok(t->pile_c))
        return -EINVAL;
    struct sim_state old = m->state;
    m->state = *s;
    m->state.scour_m = q * m->p.elem_len_m;
    assemble_k(m);
    if (m->p.damping_ref == SIM_DAMPING_CURRENT) {
        int r = fit_damping(m);
        if (r < 0) {
            m->state = old;
            assemble_k(m);
            return r;
        }
    }
    return 0;
}

void sim_model_state(const struct sim_model *m, struct sim_state *ret)
{
    *ret = m->state;
}

int sim_model_n(const struct sim_model *m)
{
    return m->n;
}

int sim_model_kd(const struct sim_model *m)
{
    return m->kd;
}

int sim_model_node_count(const struct sim_model *m)
{
    return m->nodes;
}

int sim_model_nodal_dofs(const struct sim_model *m)
{
    return 3 * m->nodes;
}

int sim_model_spring_count(const struct sim_model *m)
{
    int k = 0;
    for (int i = 0; i < m->nsp; i++)
        k += spring_active(&m->sp[i], m->state.scour_m);
    return k;
}

int sim_model_ndof(const struct sim_model *m)
{
    return sim_model_nodal_dofs(m) + sim_model_spring_count(m);
}

const double *sim_model_k_band(const struct sim_model *m)
{
    return m->kb;
}

const double *sim_model_m_band(const struct sim_model *m)
{
    return m->mb;
}

void sim_model_rayleigh(const struct sim_model *m, double *ret_a0, double *ret_a1)
{
    if (ret_a0)
        *ret_a0 = m->a0;
    if (ret_a1)
        *ret_a1 = m->a1;
}

int sim_model_node_xy(const struct sim_model *m, int node, double *ret_x, double *ret_y)
{
    if (node < 0 || node >= m->nodes)
        return -EINVAL;
    if (ret_x)
        *ret_x = m->x[node];
    if (ret_y)
        *ret_y = m->y[node];
    return 0;
}

int sim_model_dof(const struct sim_model *m, int node, enum sim_dof comp)
{
    if (node < 0 || node >= m->nodes || (int)comp < 0 || (int)comp > 2)
        return -EINVAL;
    int d = m->dofmap[node * 3 + (int)comp];
    return d < 0 ? -ENOENT : d;
}

int sim_model_sensor_dof(const struct sim_model *m, enum sim_sensor s)
{
    if ((int)s < 0 || s >= SIM_SENSOR_COUNT)
        return -EINVAL;
    return m->sensor[s];
}

int sim_model_ambient_dofs(const struct sim_model *m, const int **ret)
{
    *ret = m->ambient;
    return m->nambient;
}

int sim_model_deck_nodes(const struct sim_model *m, const int **ret_nodes, const double **ret_x)
{
    if (ret_nodes)
        *ret_nodes = m->deck_node;
    if (ret_x)
        *ret_x = m->deck_x;
    return m->ndeck;
}

int sim_model_deck_shape(const struct sim_model *m, double x, int ret_idx[4], double ret_w[4])
{
    if (isnan(x))
        return -EINVAL;
    double h = m->p.elem_len_m;
    double xmax = m->deck_x[m->ndeck - 1];
    if (x < 0.0 || x > xmax)
        return 0;
    int e = (int)floor(x / h);
    if (e > m->ndeck - 2)
        e = m->ndeck - 2;
    double xi = x - e * h;
    sim_elem_hermite(h, xi < 0.0 ? 0.0 : xi, ret_w);
    ret_idx[0] = m->dofmap[e * 3 + SIM_DOF_V];
    ret_idx[1] = m->dofmap[e * 3 + SIM_DOF_THETA];
    ret_idx[2] = m->dofmap[(e + 1) * 3 + SIM_DOF_V];
    ret_idx[3] = m->dofmap[(e + 1) * 3 + SIM_DOF_THETA];
    return 4;
}

int sim_model_deck_point_load(const struct sim_model *m, double x, double fy, double *f)
{
    int idx[4];
    double w[4];
    int k = sim_model_deck_shape(m, x, idx, w);
    if (k < 0 || !isfinite(fy))
        return -EINVAL;
    for (int i = 0; i < k; i++)
        if (idx[i] >= 0)
            f[idx[i]] += fy * w[i];
    return 0;
}

double sim_model_deck_v_at(const struct sim_model *m, double x, const double *u)
{
    int idx[4];
    double w[4];
    int k = sim_model_deck_shape(m, x, idx, w);
    double v = 0.0;
    for (int i = 0; i < k; i++)
        if (idx[i] >= 0)
            v += w[i] * u[idx[i]];
    return v;
}
