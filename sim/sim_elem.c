/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_elem: 2D Euler-Bernoulli frame element and axial spring (see sim_elem.h). */
#include "sim/sim_elem.h"

#include <string.h>

void sim_elem_frame_k_local(double ea, double ei, double len, double ret_k[36])
{
    double a = ea / len;
    double b12 = 12.0 * ei / (len * len * len);
    double b6 = 6.0 * ei / (len * len);
    double b4 = 4.0 * ei / len;
    double b2 = 2.0 * ei / len;
    const double k[36] = {
        a,  0,    0,   -a, 0,    0,   /* u_a */
        0,  b12,  b6,  0,  -b12, b6,  /* v_a */
        0,  b6,   b4,  0,  -b6,  b2,  /* theta_a */
        -a, 0,    0,   a,  0,    0,   /* u_b */
        0,  -b12, -b6, 0,  b12,  -b6, /* v_b */
        0,  b6,   b2,  0,  -b6,  b4,  /* theta_b */
    };
    memcpy(ret_k, k, sizeof(k));
}

void sim_elem_frame_m_local(double mass, double len, double ret_m[36])
{
    double a = mass * len / 6.0;
    double c = mass * len / 420.0;
    double l = len;
    const double m[36] = {
        2 * a, 0,           0,
        a,     0,           0, /* u_a */
        0,     156 * c,     22 * l * c,
        0,     54 * c,      -13 * l * c, /* v_a */
        0,     22 * l * c,  4 * l * l * c,
        0,     13 * l * c,  -3 * l * l * c, /* theta_a */
        a,     0,           0,
        2 * a, 0,           0, /* u_b */
        0,     54 * c,      13 * l * c,
        0,     156 * c,     -22 * l * c, /* v_b */
        0,     -13 * l * c, -3 * l * l * c,
        0,     -22 * l * c, 4 * l * l * c, /* theta_b */
    };
    memcpy(ret_m, m, sizeof(m));
}

/* ret = T' A T with T = diag(R, R), R = [c s 0; -s c 0; 0 0 1] (local = R global). */
static void rotate(const double a[36], double c, double s, double ret[36])
{
    double t[36] = {0};
    for (int blk = 0; blk < 2; blk++) {
        int o = 3 * blk;
        t[(o + 0) * 6 + o + 0] = c;
        t[(o + 0) * 6 + o + 1] = s;
        t[(o + 1) * 6 + o + 0] = -s;
        t[(o + 1) * 6 + o + 1] = c;
        t[(o + 2) * 6 + o + 2] = 1.0;
    }
    double at[36];
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) {
            double sum = 0.0;
            for (int k = 0; k < 6; k++)
                sum += a[i * 6 + k] * t[k * 6 + j];
            at[i * 6 + j] = sum;
        }
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) {
            double sum = 0.0;
            for (int k = 0; k < 6; k++)
                sum += t[k * 6 + i] * at[k * 6 + j];
            ret[i * 6 + j] = sum;
        }
}

void sim_elem_frame_k_global(double ea, double ei, double len, double c, double s, double ret_k[36])
{
    double k[36];
    sim_elem_frame_k_local(ea, ei, len, k);
    rotate(k, c, s, ret_k);
}

void sim_elem_frame_m_global(double mass, double len, double c, double s, double ret_m[36])
{
    double m[36];
    sim_elem_frame_m_local(mass, len, m);
    rotate(m, c, s, ret_m);
}

void sim_elem_spring_k(double k, double ret_k[4])
{
    ret_k[0] = k;
    ret_k[1] = -k;
    ret_k[2] = -k;
    ret_k[3] = k;
}

void sim_elem_hermite(double len, double xi_m, double ret_n[4])
{
    double x = xi_m / len;
    double x2 = x * x, x3 = x2 * x;
    ret_n[0] = 1.0 - 3.0 * x2 + 2.0 * x3;
    ret_n[1] = len * (x - 2.0 * x2 + x3);
    ret_n[2] = 3.0 * x2 - 2.0 * x3;
    ret_n[3] = len * (x3 - x2);
}
