/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_dyn: model + integrator + loads -> sensor accelerations; see sim_dyn.h. */
#include "sim/sim_dyn.h"

#include <cblas.h>
#include <errno.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim_eigen.h"
#include "sim/sim_load.h"
#include "sim/sim_wilson.h"

#define BLOCK 256 /* output samples per ambient block */

struct sim_dyn {
    struct sim_model *model;
    struct sim_dyn_params p;
    int n, kd, nl;
    int sensor[3];
    double dt; /* integration step */
    unsigned loads;
    double time;
    long isteps; /* integration steps done */
    /* integrators */
    struct sim_wilson *wil;
    struct sim_modal *mod;
    struct sim_eigen *eig;
    struct sim_modes modes;
    int modes_valid;
    /* ambient */
    struct sim_ambient *amb;
    const int *amb_dofs;
    double *F;     /* [BLOCK x nl] column-major, current block */
    int fpos;      /* next unread row of F; BLOCK: empty */
    double *fprev; /* [nl]: the row consumed last (the load at the start of the next sample) */
    double *G;     /* [BLOCK x m] modal forces of the block (modal method) */
    double *XI;    /* [BLOCK x m] equivalent-load normals (modal_equivalent) */
    double *xlast; /* [m] the XI row consumed last */
    double *glast; /* [m] the modal force of the sample consumed last */
    double *Lq;    /* [m x m] sigma V sqrt(Lambda) of Phi_L' Phi_L = V Lambda V' */
    double *phil;  /* [nl x m] scratch */
    struct sim_rng *xrng;       /* [m] */
    double *gprev, *gcur, *gtr; /* [m] modal force scratch */
    double *r;                  /* [n] ambient part of the load (direct) */
    double *rr;                 /* [n] ambient + truck (direct) */
    /* truck */
    struct sim_truck *truck;
    struct sim_road *road;
    int truck_phase;
    double truck_t0, truck_left;
    double fax[2]; /* last axle forces */
    int vbi_max;
    long vbi_unconv;
    double *wk; /* [m] per-mode weights */
};

void sim_dyn_params_default(struct sim_dyn_params *ret)
{
    memset(ret, 0, sizeof(*ret));
    ret->method = SIM_METHOD_WILSON;
    ret->fs = 100.0;
    ret->substeps = 1;
    ret->theta = 1.4;
    ret->nmodes = 32;
    ret->modal_scheme = SIM_MODAL_EXACT;
    ret->sigma_n = SIM_AMBIENT_SIGMA_DEFAULT;
    ret->seed = 1;
    sim_truck_params_default(&ret->truck);
    sim_road_params_default(&ret->road);
    ret->vbi_tol_n = 1e-3;
    ret->vbi_max_iter = 50;
    ret->modal_equivalent = 0;
}

#define XI_STREAM 0xe91e000000000000ull

static void seed_xi(struct sim_dyn *d, uint64_t seed)
{
    for (int k = 0; k < d->p.nmodes; k++)
        sim_rng_seed(&d->xrng[k], seed, XI_STREAM + (uint64_t)k);
}

/* Lq for the equivalent modal load: g = Lq xi, xi ~ N(0, I), has covariance sigma^2 Phi_L'
 * Phi_L, that of Phi_L' f for independent N(0, sigma^2) forces f on the ambient DOFs. */
static int compute_lq(struct sim_dyn *d)
{
    int m = d->modes.nmodes, n = d->n, nl = d->nl;
    for (int k = 0; k < m; k++)
        for (int i = 0; i < nl; i++)
            d->phil[(size_t)k * nl + i] = d->modes.phi[(size_t)k * n + d->amb_dofs[i]];
    double *C = d->Lq; /* C = Phi_L' Phi_L in place, then V with scaled columns */
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, m, m, nl, 1.0, d->phil, nl, d->phil, nl,
                0.0, C, m);
    double w[SIM_EIGEN_MAX_MODES];
    if (LAPACKE_dsyev(LAPACK_COL_MAJOR, 'V', 'U', m, C, m, w) != 0)
        return -EDOM;
    for (int j = 0; j < m; j++) {
        double sc = d->p.sigma_n * sqrt(w[j] > 0 ? w[j] : 0.0);
        for (int i = 0; i < m; i++)
            C[i + (size_t)j * m] *= sc;
    }
    return 0;
}

/* Modal forces of rows [from, BLOCK) of the current block. */
static void modal_forces(struct sim_dyn *d, int from)
{
    int m = sim_modal_m(d->mod), nb = BLOCK - from;
    if (nb <= 0)
        return;
    if (d->p.modal_equivalent)
        cblas_dgemm(CblasColMajor, CblasNoTrans, CblasTrans, nb, m, m, 1.0, d->XI + from, BLOCK,
                    d->Lq, m, 0.0, d->G + from, BLOCK);
    else
        sim_modal_project(d->mod, nb, d->F + from, BLOCK, d->G + from, BLOCK);
}

/* The modal force of the last consumed sample in the current modes. */
static void recompute_glast(struct sim_dyn *d)
{
    int m = sim_modal_m(d->mod);
    if (d->p.modal_equivalent) {
        for (int i = 0; i < m; i++) {
            double s = 0;
            for (int j = 0; j < m; j++)
                s += d->Lq[i + (size_t)j * m] * d->xlast[j];
            d->glast[i] = s;
        }
    } else {
        const double *phi = sim_modal_phi(d->mod);
        for (int q = 0; q < m; q++) {
            double s = 0;
            for (int i = 0; i < d->nl; i++)
                s += phi[(size_t)q * d->n + d->amb_dofs[i]] * d->fprev[i];
            d->glast[q] = s;
        }
    }
    sim_modal_set_g0(d->mod, d->glast);
}

static int solve_modes(struct sim_dyn *d)
{
    int rc = sim_eigen_solve(d->eig, d->model, &d->modes);
    d->modes_valid = rc == 0;
    return rc;
}

static int apply_system(struct sim_dyn *d)
{
    double c_m, c_k;
    sim_model_rayleigh(d->model, &c_m, &c_k);
    const double *mb = sim_model_m_band(d->model);
    if (d->p.method == SIM_METHOD_WILSON) {
        d->modes_valid = 0;
        return sim_wilson_set_system(d->wil, mb, sim_model_k_band(d->model), c_m, c_k);
    }
    int rc = solve_modes(d);
    if (rc < 0)
        return rc;
    rc = sim_modal_set_modes(d->mod, d->modes.nmodes, d->modes.phi, d->modes.omega, c_m, c_k, mb);
    if (rc == 0 && d->p.modal_equivalent)
        rc = compute_lq(d);
    if (rc < 0)
        return rc;
    modal_forces(d, d->fpos);
    recompute_glast(d);
    return 0;
}

int sim_dyn_new(struct sim_model *model, const struct sim_dyn_params *p, struct sim_dyn **ret)
{
    if (!ret || !model || !p || !(p->fs > 0) || !isfinite(p->fs) || p->substeps < 1 ||
        p->substeps > 1000 || !(p->theta >= 1.0) || p->theta > 3.0 || p->nmodes < 1 ||
        p->nmodes > SIM_EIGEN_MAX_MODES || !(p->sigma_n > 0) || !isfinite(p->sigma_n) ||
        !(p->vbi_tol_n > 0) || p->vbi_max_iter < 1 ||
        (p->method != SIM_METHOD_WILSON && p->method != SIM_METHOD_MODAL))
        return -EINVAL;
    struct sim_dyn *d = calloc(1, sizeof(*d));
    if (!d)
        return -ENOMEM;
    d->model = model;
    d->p = *p;
    d->n = sim_model_n(model);
    d->kd = sim_model_kd(model);
    d->dt = 1.0 / (p->fs * p->substeps);
    d->truck_left = -1;
    d->fpos = BLOCK;
    int rc = 0;
    for (int s = 0; s < 3; s++) {
        d->sensor[s] = sim_model_sensor_dof(model, (enum sim_sensor)s);
        if (d->sensor[s] < 0)
            rc = -EINVAL;
    }
    d->nl = sim_model_ambient_dofs(model, &d->amb_dofs);
    if (d->nl < 1)
        rc = -EINVAL;
    if (rc < 0)
        goto fail;
    int m = p->nmodes;
    d->F = calloc((size_t)BLOCK * d->nl, sizeof(double));
    d->fprev = calloc(d->nl, sizeof(double));
    d->G = calloc((size_t)BLOCK * m, sizeof(double));
    d->XI = calloc((size_t)BLOCK * m, sizeof(double));
    d->xlast = calloc(m, sizeof(double));
    d->glast = calloc(m, sizeof(double));
    d->Lq = calloc((size_t)m * m, sizeof(double));
    d->phil = calloc((size_t)d->nl * m, sizeof(double));
    d->xrng = calloc(m, sizeof(struct sim_rng));
    d->gprev = calloc(m, sizeof(double));
    d->gcur = calloc(m, sizeof(double));
    d->gtr = calloc(m, sizeof(double));
    d->wk = calloc(m, sizeof(double));
    d->r = calloc(d->n, sizeof(double));
    d->rr = calloc(d->n, sizeof(double));
    if (!d->F || !d->fprev || !d->G || !d->XI || !d->xlast || !d->glast || !d->Lq || !d->phil ||
        !d->xrng || !d->gprev || !d->gcur || !d->gtr || !d->wk || !d->r || !d->rr) {
        rc = -ENOMEM;
        goto fail;
    }
    seed_xi(d, p->seed);
    rc = sim_ambient_new(d->nl, d->amb_dofs, p->sigma_n, p->seed, &d->amb);
    if (rc == 0)
        /* the direct method needs the modes only for f1: solve for a few */
        rc = sim_eigen_new(d->n, d->kd, p->method == SIM_METHOD_MODAL ? m : 4, SIM_EIGEN_DEFAULT,
                           &d->eig);
    if (rc == 0)
        rc = sim_truck_new(&p->truck, d->dt, p->theta, &d->truck);
    if (rc == 0)
        rc = sim_road_new(&p->road, p->seed, &d->road);
    if (rc < 0)
        goto fail;
    if (p->method == SIM_METHOD_WILSON) {
        struct sim_wilson_params wp = {.dt = d->dt, .theta = p->theta};
        rc = sim_wilson_new(d->n, d->kd, &wp, &d->wil);
    } else {
        struct sim_modal_params mp = {.dt = d->dt, .theta = p->theta, .scheme = p->modal_scheme};
        rc = sim_modal_new(d->n, d->kd, m, d->nl, d->amb_dofs, 3, d->sensor, BLOCK, &mp, &d->mod);
    }
    if (rc == 0)
        rc = apply_system(d);
    if (rc < 0)
        goto fail;
    *ret = d;
    return 0;
fail:
    sim_dyn_free(d);
    return rc;
}

struct sim_dyn *sim_dyn_free(struct sim_dyn *d)
{
    if (!d)
        return NULL;
    sim_wilson_free(d->wil);
    sim_modal_free(d->mod);
    sim_eigen_free(d->eig);
    sim_ambient_free(d->amb);
    sim_truck_free(d->truck);
    sim_road_free(d->road);
    free(d->XI), free(d->xlast), free(d->glast), free(d->Lq), free(d->phil), free(d->xrng);
    free(d->F), free(d->fprev), free(d->G), free(d->gprev), free(d->gcur), free(d->gtr);
    free(d->wk), free(d->r), free(d->rr);
    free(d);
    return NULL;
}

int sim_dyn_set_state_small(struct sim_dyn *d, const struct sim_state *s)
{
    if (!d || !s)
        return -EINVAL;
    if (d->eig)
        sim_eigen_set_tol(d->eig, SIM_DYN_SMALL_TOL);
    int rc = sim_dyn_set_state(d, s);
    if (d->eig)
        sim_eigen_set_tol(d->eig, SIM_EIGEN_TOL_DEFAULT);
    return rc;
}

int sim_dyn_set_state(struct sim_dyn *d, const struct sim_state *s)
{
    if (!d || !s)
        return -EINVAL;
    struct sim_state old;
    sim_model_state(d->model, &old);
    int rc = sim_model_set_state(d->model, s);
    if (rc < 0)
        return rc;
    rc = apply_system(d);
    if (rc < 0) { /* keep model and integrator consistent */
        sim_model_set_state(d->model, &old);
        apply_system(d);
    }
    return rc;
}

int sim_dyn_set_load(struct sim_dyn *d, unsigned loads)
{
    if (!d || (loads & ~(SIM_LOAD_AMBIENT | SIM_LOAD_TRUCK)))
        return -EINVAL;
    if (!(loads & SIM_LOAD_AMBIENT) && (d->loads & SIM_LOAD_AMBIENT)) {
        /* ambient off from now: the remaining samples of the block are zero */
        for (int i = 0; i < d->nl; i++)
            for (int k = d->fpos; k < BLOCK; k++)
                d->F[k + (size_t)i * BLOCK] = 0.0;
        for (int i = 0; i < d->p.nmodes; i++)
            for (int k = d->fpos; k < BLOCK; k++)
                d->XI[k + (size_t)i * BLOCK] = 0.0;
        if (d->p.method == SIM_METHOD_MODAL)
            modal_forces(d, d->fpos);
    } else if ((loads & SIM_LOAD_AMBIENT) && !(d->loads & SIM_LOAD_AMBIENT) && d->fpos < BLOCK) {
        /* ambient on from now: the rest of the current (zero) block comes from the streams */
        int nb = BLOCK - d->fpos;
        if (d->p.method == SIM_METHOD_MODAL && d->p.modal_equivalent) {
            for (int k = 0; k < d->p.nmodes; k++)
                for (int s = d->fpos; s < BLOCK; s++)
                    d->XI[s + (size_t)k * BLOCK] = sim_rng_normal(&d->xrng[k]);
        } else {
            sim_ambient_fill(d->amb, nb, BLOCK, d->F + d->fpos);
        }
        if (d->p.method == SIM_METHOD_MODAL)
            modal_forces(d, d->fpos);
    }
    d->loads = loads;
    if (loads & SIM_LOAD_TRUCK) {
        sim_truck_reset(d->truck);
        sim_truck_static_loads(d->truck, d->fax);
        d->truck_phase = 1;
        d->truck_t0 = d->time;
        d->truck_left = -1;
    } else {
        d->truck_phase = 0;
    }
    return 0;
}

int sim_dyn_reseed(struct sim_dyn *d, uint64_t seed)
{
    if (!d)
        return -EINVAL;
    sim_ambient_reseed(d->amb, seed);
    seed_xi(d, seed);
    d->fpos = BLOCK; /* drop the rest of the current block */
    struct sim_road *r = NULL;
    int rc = sim_road_new(&d->p.road, seed, &r);
    if (rc < 0)
        return rc;
    sim_road_free(d->road);
    d->road = r;
    d->p.seed = seed;
    return 0;
}

static void fill_block(struct sim_dyn *d)
{
    int amb = (d->loads & SIM_LOAD_AMBIENT) != 0;
    if (d->p.method == SIM_METHOD_MODAL && d->p.modal_equivalent) {
        int m = sim_modal_m(d->mod);
        for (int k = 0; k < m; k++) {
            double *col = d->XI + (size_t)k * BLOCK;
            for (int s = 0; s < BLOCK; s++)
                col[s] = amb ? sim_rng_normal(&d->xrng[k]) : 0.0;
        }
    } else if (amb) {
        sim_ambient_fill(d->amb, BLOCK, BLOCK, d->F);
    } else {
        memset(d->F, 0, sizeof(double) * BLOCK * d->nl);
    }
    d->fpos = 0;
    if (d->p.method == SIM_METHOD_MODAL)
        modal_forces(d, 0);
}

/* Bookkeeping after row k of the block was consumed. */
static void consumed(struct sim_dyn *d, int k)
{
    if (d->p.method == SIM_METHOD_MODAL) {
        int m = sim_modal_m(d->mod);
        for (int q = 0; q < m; q++) {
            d->glast[q] = d->G[k + (size_t)q * BLOCK];
            d->xlast[q] = d->XI[k + (size_t)q * BLOCK];
        }
    }
    if (!(d->p.method == SIM_METHOD_MODAL && d->p.modal_equivalent))
        for (int i = 0; i < d->nl; i++)
            d->fprev[i] = d->F[k + (size_t)i * BLOCK];
}

/* Per-mode weights of the deck's vertical displacement at x (Hermitian shape functions). */
static int mode_weights(struct sim_dyn *d, double x, double *w)
{
    int idx[4];
    double sw[4];
    int m = sim_modal_m(d->mod), n = d->n;
    const double *phi = sim_modal_phi(d->mod);
    int cnt = sim_model_deck_shape(d->model, x, idx, sw);
    for (int k = 0; k < m; k++) {
        double s = 0;
        for (int j = 0; j < cnt; j++)
            if (idx[j] >= 0)
                s += sw[j] * phi[(size_t)k * n + idx[j]];
        w[k] = s;
    }
    return cnt;
}

static int on_deck(const struct sim_dyn *d, double x)
{
    int idx[4];
    double w[4];
    return sim_model_deck_shape(d->model, x, idx, w) > 0;
}

/* The truck's axles at the end of this step (ret_x). With both axles off the deck the truck
 * runs on the road alone: its step is taken here (road profile, no coupling), the phase moves
 * to "left" once it is past the bridge, and the function returns 1. With an axle on the deck
 * the phase is "on the bridge" and the caller couples it (returns 0). */
static int truck_off_deck_step(struct sim_dyn *d, double ret_x[2])
{
    double w[2], f[2];
    sim_truck_axles_at(d->truck, sim_truck_time(d->truck) + d->dt, ret_x);
    if (on_deck(d, ret_x[0]) || on_deck(d, ret_x[1])) {
        d->truck_phase = 2;
        return 0;
    }
    w[0] = sim_road_height(d->road, ret_x[0]);
    w[1] = sim_road_height(d->road, ret_x[1]);
    sim_truck_trial(d->truck, w, f);
    sim_truck_commit(d->truck);
    d->fax[0] = f[0], d->fax[1] = f[1];
    if (ret_x[1] > 0 && d->truck_phase == 2) {
        d->truck_phase = 3;
        d->truck_left = d->time + d->dt;
    }
    return 1;
}

/* One vehicle-bridge interaction iteration: the truck's trial step on the contact heights w
 * gives new axle forces; returns 1 when they moved less than vbi_tol_n (converged). */
static int vbi_update(struct sim_dyn *d, const double w[2])
{
    double f[2];
    sim_truck_trial(d->truck, w, f);
    double df = fmax(fabs(f[0] - d->fax[0]), fabs(f[1] - d->fax[1]));
    d->fax[0] = f[0], d->fax[1] = f[1];
    return df < d->p.vbi_tol_n;
}

/* Iteration statistics of one coupled step that ended after iteration `it`. */
static void vbi_count(struct sim_dyn *d, int it)
{
    if (it + 1 > d->vbi_max)
        d->vbi_max = it + 1;
    if (it == d->p.vbi_max_iter)
        d->vbi_unconv++;
}

/* One integration step of the direct method ending at the load rr/r; the truck, if crossing,
 * is coupled iteratively. Writes the sensor accelerations if acc != NULL. */
static void step_direct(struct sim_dyn *d, double *acc)
{
    const double *load = d->r;
    if (d->truck_phase == 1 || d->truck_phase == 2) {
        double x[2], w[2];
        if (!truck_off_deck_step(d, x)) {
            int it;
            for (it = 0; it < d->p.vbi_max_iter; it++) {
                memcpy(d->rr, d->r, sizeof(double) * d->n);
                for (int i = 0; i < 2; i++)
                    sim_model_deck_point_load(d->model, x[i], -d->fax[i], d->rr);
                sim_wilson_trial(d->wil, d->rr);
                const double *ut = sim_wilson_trial_u(d->wil);
                for (int i = 0; i < 2; i++)
                    w[i] = sim_road_height(d->road, x[i]) + sim_model_deck_v_at(d->model, x[i], ut);
                if (vbi_update(d, w))
                    break;
            }
            vbi_count(d, it);
            /* the last trial used the forces before the final update; they agree within tol */
            sim_truck_commit(d->truck);
            sim_wilson_commit(d->wil);
            goto done;
        }
    }
    sim_wilson_step(d->wil, load);
done:
    if (acc) {
        const double *a = sim_wilson_a(d->wil);
        for (int s = 0; s < 3; s++)
            acc[s] = a[d->sensor[s]];
    }
    d->time += d->dt;
    d->isteps++;
}

/* One modal integration step with ambient modal force g (end of step); truck coupled. */
static void step_modal(struct sim_dyn *d, const double *g, double *acc)
{
    int m = sim_modal_m(d->mod);
    if (d->truck_phase == 1 || d->truck_phase == 2) {
        double x[2], w[2];
        if (!truck_off_deck_step(d, x)) {
            double w0k[SIM_EIGEN_MAX_MODES] = {0}, w1k[SIM_EIGEN_MAX_MODES] = {0};
            mode_weights(d, x[0], w0k);
            mode_weights(d, x[1], w1k);
            int it;
            for (it = 0; it < d->p.vbi_max_iter; it++) {
                for (int k = 0; k < m; k++)
                    d->gtr[k] = g[k] - d->fax[0] * w0k[k] - d->fax[1] * w1k[k];
                sim_modal_trial(d->mod, d->gtr);
                w[0] = sim_road_height(d->road, x[0]) + sim_modal_trial_disp(d->mod, w0k);
                w[1] = sim_road_height(d->road, x[1]) + sim_modal_trial_disp(d->mod, w1k);
                if (vbi_update(d, w))
                    break;
            }
            vbi_count(d, it);
            sim_truck_commit(d->truck);
            goto commit;
        }
    }
    sim_modal_trial(d->mod, g);
commit:
    if (acc)
        memcpy(acc, sim_modal_trial_out_acc(d->mod), 3 * sizeof(double));
    sim_modal_commit(d->mod);
    d->time += d->dt;
    d->isteps++;
}

int sim_dyn_advance(struct sim_dyn *d, long nsamples, double *ret)
{
    if (!d || nsamples < 0 || (nsamples > 0 && !ret))
        return -EINVAL;
    const int nl = d->nl, sub = d->p.substeps;
    long done = 0;
    while (done < nsamples) {
        if (d->fpos >= BLOCK)
            fill_block(d);
        int avail = BLOCK - d->fpos;
        if (avail > nsamples - done)
            avail = (int)(nsamples - done);
        int truck = d->truck_phase == 1 || d->truck_phase == 2;
        if (d->p.method == SIM_METHOD_MODAL && sub == 1 && !truck) {
            /* fast path: per-mode recurrences over the block's modal forces, batched output */
            sim_modal_advance_g(d->mod, avail, d->G + d->fpos, BLOCK, ret + 3 * done);
            d->time += avail * d->dt;
            d->isteps += avail;
            d->fpos += avail;
            consumed(d, d->fpos - 1);
            done += avail;
            continue;
        }
        int m = d->p.method == SIM_METHOD_MODAL ? sim_modal_m(d->mod) : 0;
        for (int s = 0; s < avail; s++) {
            int k = d->fpos;
            double *acc = ret + 3 * (done + s);
            if (d->p.method == SIM_METHOD_WILSON) {
                for (int j = 1; j <= sub; j++) {
                    double fr = (double)j / sub;
                    for (int i = 0; i < nl; i++) {
                        double f1 = d->F[k + (size_t)i * BLOCK];
                        d->r[d->amb_dofs[i]] = d->fprev[i] + fr * (f1 - d->fprev[i]);
                    }
                    step_direct(d, j == sub ? acc : NULL);
                }
            } else {
                for (int j = 1; j <= sub; j++) {
                    double fr = (double)j / sub;
                    for (int q = 0; q < m; q++)
                        d->gcur[q] = d->glast[q] + fr * (d->G[k + (size_t)q * BLOCK] - d->glast[q]);
                    step_modal(d, d->gcur, j == sub ? acc : NULL);
                }
            }
            consumed(d, k);
            d->fpos++;
        }
        done += avail;
    }
    return 0;
}

double sim_dyn_time(const struct sim_dyn *d)
{
    return d->time;
}

double sim_dyn_fs(const struct sim_dyn *d)
{
    return d->p.fs;
}

double sim_dyn_disp(const struct sim_dyn *d, int i)
{
    if (i < 0 || i >= d->n)
        return NAN;
    if (d->p.method == SIM_METHOD_WILSON)
        return sim_wilson_u(d->wil)[i];
    return sim_modal_disp(d->mod, i);
}

int sim_dyn_truck_phase(const struct sim_dyn *d)
{
    return d->truck_phase;
}

double sim_dyn_truck_left_s(const struct sim_dyn *d)
{
    return d->truck_left;
}

void sim_dyn_vbi_stats(const struct sim_dyn *d, int *ret_max_iter, long *ret_unconverged)
{
    if (ret_max_iter)
        *ret_max_iter = d->vbi_max;
    if (ret_unconverged)
        *ret_unconverged = d->vbi_unconv;
}

double sim_dyn_f1_hz(struct sim_dyn *d)
{
    if (!d->modes_valid && solve_modes(d) < 0)
        return NAN;
    return d->modes.f_hz[0];
}

struct sim_model *sim_dyn_model(const struct sim_dyn *d)
{
    return d->model;
}
