/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_model: the finite-element model of the two-span integral bridge (sim/bridge-model.md).
 *
 * A 2D frame (x along the bridge to the right, y up, rotations counter-clockwise) of
 * Euler-Bernoulli elements with consistent mass, on Winkler springs to ground (sim_elem.h).
 * Deck 2 x span, three supports (LHS abutment at x = 0, pier at x = span, RHS abutment at
 * x = 2 span), each a lumped column member over a lumped pile member on the same vertical line,
 * both moment-connected. Reference configuration (defaults): 227 nodes, 681 nodal DOFs, pile tips
 * pinned (6 constrained), 675 free DOFs, 180 springs (ndof 861 counting each spring's ground DOF).
 *
 * Storage of the assembled matrices: symmetric banded, LAPACK upper band storage, column-major,
 * n columns of kd + 1 rows: A(i, j) for max(0, j - kd) <= i <= j is
 *     ab[(kd + i - j) + j * (kd + 1)]
 * (the layout of dsbgvx / dpbtrf / dsbmv with uplo = 'U', ldab = kd + 1). The free DOFs are
 * numbered node by node in Cuthill-McKee order from the LHS pile tip (a breadth-first walk along
 * the structure, which interleaves the right deck and the pier at the pier joint), so kd = 8 in
 * the reference configuration. The numbering depends only on the geometry and the pile-tip
 * condition: sim_model_set_state() re-assembles K in place and never renumbers, so a time
 * integration can carry its state vectors across a state change.
 *
 * Units: SI throughout (m, kg, N, Pa, s, rad); temperatures in deg C.
 * Thread safety: a model is not shared between threads while it is being changed.
 */
#ifndef SIM_MODEL_H
#define SIM_MODEL_H

#include <stddef.h>

/* The lumped members of Table 1. */
enum sim_member {
    SIM_MEMBER_DECK = 0,
    SIM_MEMBER_LHS_COLUMNS, /* LHS abutment, 9 columns lumped */
    SIM_MEMBER_PIER,        /* 2 leaves lumped */
    SIM_MEMBER_RHS_COLUMNS, /* RHS abutment, 9 columns lumped */
    SIM_MEMBER_LHS_PILES,   /* abutment piles, 10 lumped, D = 0.6 m */
    SIM_MEMBER_PIER_PILES,  /* 8 lumped, D = 0.75 m */
    SIM_MEMBER_RHS_PILES,   /* abutment piles, 10 lumped, D = 0.6 m */
    SIM_MEMBER_COUNT
};

struct sim_member_props {
    double ei;         /* bending stiffness at T0, N m^2 (Table 1 gives kN m^2) */
    double mass;       /* mass per length, kg/m */
    double diameter_m; /* pile diameter for the t-z spring, m (piles only; 0 elsewhere) */
    double ea;         /* axial stiffness at T0, N; 0 (default): e0 * mass / density */
};

enum sim_soil_model {
    SIM_SOIL_API_SAND = 0, /* API RP2A sand, initial stiffness (soil_k, tz_* below) */
    SIM_SOIL_LAYERED,      /* a layered profile with direct stiffness (layer[] below) */
};

/* One soil layer of a layered profile: from z_top_m to z_bottom_m below the pile head, springs
 * of k_lateral and k_vertical per metre of pile (N/m per m = N/m^2): a node's spring is that
 * times spring_h_m. Layers are contiguous from z = 0 and reach the pile tip. */
struct sim_soil_layer {
    double z_top_m, z_bottom_m;
    double k_lateral, k_vertical;
};
#define SIM_SOIL_MAX_LAYERS 64

enum sim_pile_tip {
    SIM_TIP_PINNED = 0, /* u = v = 0 (reference) */
    SIM_TIP_FIXED,      /* u = v = theta = 0 */
    SIM_TIP_FREE,       /* no constraint: the tip is held by its springs only */
};

/* Where the Rayleigh coefficients come from. */
enum sim_damping_ref {
    SIM_DAMPING_REFERENCE = 0, /* fitted once, in sim_model_new, to the unscoured T0 state */
    SIM_DAMPING_CURRENT,       /* refitted to the current state by every sim_model_set_state */
};

/* Every parameter of sim/bridge-model.md. sim_model_params_default() fills in the reference
 * configuration; change fields after that. */
struct sim_model_params {
    double span_m;          /* length of the left span (and of both when span_right_m is 0), m
                               (25; 20 and 30 are variants); a multiple of elem_len_m */
    double span_right_m;    /* length of the right span, m; 0 (default): equal to span_m */
    double elem_len_m;      /* element length everywhere, m (0.5); every length must be a
                               multiple of it */
    double column_height_m; /* abutment columns and pier height, m (6) */
    double pile_length_m;   /* pile length below the column, m (15) */
    struct sim_member_props member[SIM_MEMBER_COUNT]; /* Table 1 */
    double e0_pa;                                     /* Young's modulus at T0, Pa (35e9) */
    double density; /* concrete density, kg/m^3 (2400); EA = e0 * mass / density */
    /* Soil (API RP2A medium dense sand, initial stiffness only) */
    double soil_k;              /* p-y modulus gradient k, N/m^3 (16.3e6): lateral = k z h */
    double spring_h_m;          /* tributary length h of a spring, m (0.5; keep it equal to
                                   elem_len_m: one spring pair per node) */
    double tz_K;                /* coefficient of lateral earth pressure K (0.8) */
    double tz_delta_deg;        /* pile-soil friction angle delta, deg (25) */
    double gamma_sub;           /* submerged unit weight gamma', N/m^3 (10e3) */
    double z_peak_m;            /* t-z displacement at t_max, m (2.54e-3): vertical =
                                   K gamma' z tan(delta) / z_peak * pi D h */
    double spring_multiplier;   /* multiplies every spring stiffness (1: one pair per node per
                                   lumped group, not times the pile count) */
    double spring_z_shift_m;    /* z of the spring at pile node i (i = 1 .. pile elements, below
                                   the head) is i * elem_len + shift, m (0) */
    enum sim_pile_tip pile_tip; /* SIM_TIP_PINNED */
    int abutment_piles_soil;    /* 1: abutment piles have springs (reference); columns never do */
    /* Temperature, Eq. 6: E_k = E_0 (1 + beta (T - T0)) */
    double beta_per_c; /* -0.0118 per deg C */
    double t0_c;       /* 10 deg C */
    /* Rayleigh damping */
    double damping_ratio;             /* 0.02 */
    int damping_mode_a;               /* 1-based rank of the first fitted mode (1) */
    int damping_mode_b;               /* 1-based rank of the second fitted mode (2) */
    enum sim_damping_ref damping_ref; /* SIM_DAMPING_REFERENCE */
    /* Sensors (vertical, on deck nodes): x from the LHS abutment, m; < 0 (default): the middle
       of the span. S1 must lie inside the left span, S3 inside the right one. S2 is always the
       horizontal DOF of the pier-top joint. */
    double s1_x_m;
    double s3_x_m;
    /* Soil model: SIM_SOIL_API_SAND (default) or SIM_SOIL_LAYERED with n_layers layers */
    enum sim_soil_model soil_model;
    int n_layers;
    struct sim_soil_layer layer[SIM_SOIL_MAX_LAYERS];
};

void sim_model_params_default(struct sim_model_params *ret);

enum sim_sensor {
    SIM_S1 = 0, /* vertical (+ up), default at the middle of the left span (12.5 m) */
    SIM_S2 = 1, /* horizontal (+ right) at the pier top joint (x = span, deck level) */
    SIM_S3 = 2, /* vertical (+ up), default at the middle of the right span (37.5 m) */
    SIM_SENSOR_COUNT
};

/* A layered profile's consistency: 0, or the 1-based index of the first bad layer (not
 * contiguous from 0, empty, negative or non-finite stiffness; the last one when the profile
 * stops above the deepest spring), -1 for a bad layer count. */
int sim_model_layers_check(const struct sim_model_params *p);

/* The right span (span_right_m, or span_m when that is 0), m. */
double sim_model_span_right(const struct sim_model_params *p);
/* x of a sensor from the LHS abutment with the defaults resolved, m. */
double sim_model_sensor_x(const struct sim_model_params *p, enum sim_sensor s);

/* Member temperatures, deg C. */
struct sim_temps {
    double deck_c;
    double pier_c;
    double abutment_c; /* both abutments' columns */
    double pile_c;     /* all piles */
};

void sim_temps_t0(struct sim_temps *ret); /* all members at 10 deg C */
void sim_temps_tk(struct sim_temps *ret); /* Table 5's T_k: deck, pier 26.5; columns 19.25;
                                             piles 10 */

/* Parses a temperature spec: a preset ("T0", "Tk", case-insensitive) or a comma-separated list
 * of member=degC with members deck, pier, abutment (alias columns), piles (alias pile) and all;
 * members not named stay at `base`. Numbers in the C locale, -60 .. 100 deg C.
 * Returns 0, or -EINVAL (ret untouched) on a malformed spec. */
int sim_temps_parse(const char *spec, const struct sim_temps *base, struct sim_temps *ret);

struct sim_state {
    double scour_m; /* pier scour depth, m: 0, 0.5, ..., up to the pile length (on the element
                       mesh: a multiple of elem_len_m within 1e-9 m) */
    struct sim_temps temp;
};

void sim_state_default(struct sim_state *ret); /* no scour, T0 */

struct sim_model;

/* Builds the model in the default state (no scour, T0), assembles M and K, and (for
 * SIM_DAMPING_REFERENCE) fits the Rayleigh coefficients to that state. All allocation happens
 * here. Returns 0, -EINVAL on bad parameters, -ENOMEM, or the eigen solver's error. */
int sim_model_new(const struct sim_model_params *params, struct sim_model **ret);
struct sim_model *sim_model_free(struct sim_model *m); /* accepts NULL; returns NULL */

const struct sim_model_params *sim_model_params(const struct sim_model *m);

/* Sets scour and temperatures, re-assembles K (M does not depend on the state), refits the
 * Rayleigh coefficients if damping_ref is SIM_DAMPING_CURRENT. No allocation. Returns 0 or
 * -EINVAL (negative, off-mesh or too deep scour, temperature out of -60 .. 100 deg C; the model
 * is then unchanged), or the eigen solver's error for SIM_DAMPING_CURRENT. */
int sim_model_set_state(struct sim_model *m, const struct sim_state *s);
void sim_model_state(const struct sim_model *m, struct sim_state *ret);

/* Sizes. */
int sim_model_n(const struct sim_model *m);            /* free DOFs of the solved system (675) */
int sim_model_kd(const struct sim_model *m);           /* half-bandwidth of K and M (8) */
int sim_model_node_count(const struct sim_model *m);   /* structural nodes (227) */
int sim_model_nodal_dofs(const struct sim_model *m);   /* 3 * nodes, free + constrained (681) */
int sim_model_spring_count(const struct sim_model *m); /* active springs (180 unscoured) */
/* The published DOF count: nodal DOFs + one ground DOF per active spring (861 unscoured,
 * 2 fewer per 0.5 m of scour). */
int sim_model_ndof(const struct sim_model *m);

/* The banded matrices, [(kd + 1) x n] column-major upper band storage (see top). Valid until the
 * model is freed; K changes in place on sim_model_set_state. M in kg (kg m^2 for rotations),
 * K in N/m (N m/rad). */
const double *sim_model_k_band(const struct sim_model *m);
const double *sim_model_m_band(const struct sim_model *m);

/* Rayleigh damping C = a0 M + a1 K: a0 in 1/s, a1 in s. */
void sim_model_rayleigh(const struct sim_model *m, double *ret_a0, double *ret_a1);

/* Nodes: coordinates in m. Node ids are 0 .. node_count - 1 in geometric order: deck left to
 * right first, then per support (LHS, pier, RHS) the column and pile nodes top to bottom. */
int sim_model_node_xy(const struct sim_model *m, int node, double *ret_x, double *ret_y);

enum sim_dof {
    SIM_DOF_U = 0,     /* horizontal displacement, + right, m */
    SIM_DOF_V = 1,     /* vertical displacement, + up, m */
    SIM_DOF_THETA = 2, /* rotation, + counter-clockwise, rad */
};

/* Banded (solved-system) index 0 .. n - 1 of a nodal DOF; -ENOENT if that DOF is constrained,
 * -EINVAL for a bad node or component. */
int sim_model_dof(const struct sim_model *m, int node, enum sim_dof comp);

/* Banded index of a sensor DOF (always free), or -EINVAL. With this convention the sway mode
 * has phi(S1)/phi(S2) > 0 (about +0.095) and phi(S3)/phi(S2) < 0 (about -0.093). */
int sim_model_sensor_dof(const struct sim_model *m, enum sim_sensor s);

/* Free DOFs that receive ambient load: every deck u and v, every pier column u (deck joint nodes
 * counted once; no abutment, no pile, no rotation). *ret points into the model, sorted ascending.
 * Returns the count. */
int sim_model_ambient_dofs(const struct sim_model *m, const int **ret);

/* Deck nodes left to right: node ids and x (m), each array [count]. Returns the count (201 for
 * the reference). */
int sim_model_deck_nodes(const struct sim_model *m, const int **ret_nodes, const double **ret_x);

/* Hermitian (cubic) shape functions of the deck element under x, 0 <= x <= 2 span:
 * ret_idx[4] banded indices of (v_a, theta_a, v_b, theta_b) of that element, -1 where a DOF is
 * constrained; ret_w[4] the weights (m/m for v, m/rad for theta). The consistent nodal load of a
 * vertical force F at x is F * w[k] on idx[k] (forces and moments), and the deck vertical
 * displacement at x is sum w[k] u[idx[k]]: the same functions both ways. Returns 4, 0 when x is
 * off the deck (nothing to load), -EINVAL for a NaN x. */
int sim_model_deck_shape(const struct sim_model *m, double x, int ret_idx[4], double ret_w[4]);

/* f[n] += consistent nodal loads of a vertical force fy (N, + up) at x (m). Off the deck: no-op.
 * Returns 0 or -EINVAL. */
int sim_model_deck_point_load(const struct sim_model *m, double x, double fy, double *f);

/* Vertical deck displacement (m, + up) at x from u[n]; 0 off the deck. */
double sim_model_deck_v_at(const struct sim_model *m, double x, const double *u);

#endif
