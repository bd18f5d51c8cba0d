/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_truck: 4-DOF truck, Wilson-theta, for the vehicle-bridge interaction. */
#include "sim/sim_truck.h"

#include <errno.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct sim_truck {
    struct sim_truck_params p;
    double dt, theta, b[9];
    double M[4], C[16], K[16]; /* M diagonal; C, K row-major 4 x 4 */
    double fac[16];            /* Cholesky of Keff (LAPACK, column-major upper) */
    double P[2];
    double q[4], v[4], a[4], w0[2]; /* committed */
    double tq[4], tv[4], ta[4], tw[2];
    double time;
};

void sim_truck_params_default(struct sim_truck_params *ret)
{
    ret->wheelbase_m = 5.5;
    ret->s1_m = 3.66;
    ret->s2_m = 1.84;
    ret->m_body = 13300;
    ret->m_front = 700;
    ret->m_rear = 1100;
    ret->i_pitch = 41008;
    ret->ks_front = 400e3;
    ret->ks_rear = 1000e3;
    ret->cs_front = 10e3;
    ret->cs_rear = 10e3;
    ret->kt_front = 1750e3;
    ret->kt_rear = 3500e3;
    ret->speed_mps = 30.0 / 3.6;
    ret->approach_m = 100.0;
    ret->g = 9.81;
}

static int params_ok(const struct sim_truck_params *p)
{
    const double pos[] = {p->wheelbase_m, p->s1_m,      p->s2_m,     p->m_body,  p->m_front,
                          p->m_rear,      p->i_pitch,   p->ks_front, p->ks_rear, p->kt_front,
                          p->kt_rear,     p->speed_mps, p->g};
    for (size_t i = 0; i < sizeof(pos) / sizeof(pos[0]); i++)
        if (!isfinite(pos[i]) || !(pos[i] > 0))
            return 0;
    if (!isfinite(p->cs_front) || p->cs_front < 0 || !isfinite(p->cs_rear) || p->cs_rear < 0 ||
        !isfinite(p->approach_m) || p->approach_m < 0)
        return 0;
    return fabs(p->s1_m + p->s2_m - p->wheelbase_m) < 1e-3;
}

int sim_truck_new(const struct sim_truck_params *p, double dt, double theta, struct sim_truck **ret)
{
    if (!ret || !p || !params_ok(p) || !(dt > 0) || !isfinite(dt) || !(theta >= 1.0) || theta > 3.0)
        return -EINVAL;
    struct sim_truck *t = calloc(1, sizeof(*t));
    if (!t)
        return -ENOMEM;
    t->p = *p;
    t->dt = dt;
    t->theta = theta;
    double tau = theta * dt, *b = t->b;
    b[0] = 6 / (tau * tau), b[1] = 3 / tau, b[2] = 6 / tau, b[3] = tau / 2, b[4] = b[0] / theta;
    b[5] = -b[2] / theta, b[6] = 1 - 3 / theta, b[7] = dt / 2, b[8] = dt * dt / 6;
    const double g1[4] = {1, p->s1_m, -1, 0}, g2[4] = {1, -p->s2_m, 0, -1};
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            t->K[i * 4 + j] = p->ks_front * g1[i] * g1[j] + p->ks_rear * g2[i] * g2[j];
            t->C[i * 4 + j] = p->cs_front * g1[i] * g1[j] + p->cs_rear * g2[i] * g2[j];
        }
    t->K[2 * 4 + 2] += p->kt_front;
    t->K[3 * 4 + 3] += p->kt_rear;
    t->M[0] = p->m_body, t->M[1] = p->i_pitch, t->M[2] = p->m_front, t->M[3] = p->m_rear;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            t->fac[i + 4 * j] =
                t->K[i * 4 + j] + b[1] * t->C[i * 4 + j] + (i == j ? b[0] * t->M[i] : 0.0);
    if (LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'U', 4, t->fac, 4) != 0) {
        free(t);
        return -EDOM;
    }
    t->P[0] = p->m_front * p->g + p->m_body * p->g * p->s2_m / p->wheelbase_m;
    t->P[1] = p->m_rear * p->g + p->m_body * p->g * p->s1_m / p->wheelbase_m;
    sim_truck_reset(t);
    *ret = t;
    return 0;
}

struct sim_truck *sim_truck_free(struct sim_truck *t)
{
    free(t);
    return NULL;
}

void sim_truck_reset(struct sim_truck *t)
{
    memset(t->q, 0, sizeof(t->q));
    memset(t->v, 0, sizeof(t->v));
    memset(t->a, 0, sizeof(t->a));
    memset(t->w0, 0, sizeof(t->w0));
    t->time = 0;
}

double sim_truck_time(const struct sim_truck *t)
{
    return t->time;
}

void sim_truck_axles_at(const struct sim_truck *t, double t_s, double ret_x[2])
{
    ret_x[0] = -t->p.approach_m + t->p.speed_mps * t_s;
    ret_x[1] = ret_x[0] - t->p.wheelbase_m;
}

void sim_truck_static_loads(const struct sim_truck *t, double ret_p[2])
{
    ret_p[0] = t->P[0];
    ret_p[1] = t->P[1];
}

static void force(const struct sim_truck *t, const double w[2], double f[4])
{
    f[0] = 0, f[1] = 0;
    f[2] = t->p.kt_front * w[0];
    f[3] = t->p.kt_rear * w[1];
}

void sim_truck_trial(struct sim_truck *t, const double w1[2], double ret_f[2])
{
    const double *b = t->b;
    double f0[4], f1[4], rhs[4], x1[4], x2[4];
    force(t, t->w0, f0);
    force(t, w1, f1);
    for (int i = 0; i < 4; i++) {
        x1[i] = b[0] * t->q[i] + b[2] * t->v[i] + 2 * t->a[i];
        x2[i] = b[1] * t->q[i] + 2 * t->v[i] + b[3] * t->a[i];
    }
    for (int i = 0; i < 4; i++) {
        double s = f0[i] + t->theta * (f1[i] - f0[i]) + t->M[i] * x1[i];
        for (int j = 0; j < 4; j++)
            s += t->C[i * 4 + j] * x2[j];
        rhs[i] = s;
    }
    LAPACKE_dpotrs(LAPACK_COL_MAJOR, 'U', 4, 1, t->fac, 4, rhs, 4);
    for (int i = 0; i < 4; i++) {
        double an = b[4] * (rhs[i] - t->q[i]) + b[5] * t->v[i] + b[6] * t->a[i];
        t->ta[i] = an;
        t->tv[i] = t->v[i] + b[7] * (an + t->a[i]);
        t->tq[i] = t->q[i] + t->dt * t->v[i] + b[8] * (an + 2 * t->a[i]);
    }
    t->tw[0] = w1[0], t->tw[1] = w1[1];
    ret_f[0] = t->P[0] + t->p.kt_front * (w1[0] - t->tq[2]);
    ret_f[1] = t->P[1] + t->p.kt_rear * (w1[1] - t->tq[3]);
}

void sim_truck_commit(struct sim_truck *t)
{
    memcpy(t->q, t->tq, sizeof(t->q));
    memcpy(t->v, t->tv, sizeof(t->v));
    memcpy(t->a, t->ta, sizeof(t->a));
    memcpy(t->w0, t->tw, sizeof(t->w0));
    t->time += t->dt;
}

const double *sim_truck_q(const struct sim_truck *t)
{
    return t->q;
}
