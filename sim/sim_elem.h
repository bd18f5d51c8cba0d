/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_elem: element matrices of the bridge model.
 *
 * 2D Euler-Bernoulli frame element, 2 nodes x (u, v, theta): DOF order
 * (u_a, v_a, theta_a, u_b, v_b, theta_b). Local axes: x' from node a to node b. Matrices are 6x6
 * row-major (symmetric). Units: EA in N, EI in N m^2, mass per length in kg/m, length in m;
 * stiffness in N/m (N m/rad for rotations), mass in kg (kg m^2).
 * Closed forms: e.g. Przemieniecki, Theory of Matrix Structural Analysis, ch. 5 and 11 (the
 * standard cubic-Hermite bending and linear axial interpolation).
 */
#ifndef SIM_ELEM_H
#define SIM_ELEM_H

/* Local stiffness [6 x 6] row-major. */
void sim_elem_frame_k_local(double ea, double ei, double len, double ret_k[36]);
/* Local consistent mass [6 x 6] row-major (axial m L/6 [2 1; 1 2], bending m L/420 [...];
 * no rotary inertia). */
void sim_elem_frame_m_local(double mass, double len, double ret_m[36]);

/* Global matrices for an element whose local x' axis makes angle (c, s) = (cos, sin) with the
 * global x axis: T' A_local T, T the block rotation. */
void sim_elem_frame_k_global(double ea, double ei, double len, double c, double s,
                             double ret_k[36]);
void sim_elem_frame_m_global(double mass, double len, double c, double s, double ret_m[36]);

/* Axial spring between a structural DOF (index 0) and a ground DOF (index 1), stiffness k N/m:
 * [2 x 2] row-major [k -k; -k k]. With the ground DOF fixed only k lands on the diagonal. */
void sim_elem_spring_k(double k, double ret_k[4]);

/* Hermitian cubic shape functions on an element of length len, at local 0 <= xi_m <= len:
 * ret_n[4] weights of (v_a, theta_a, v_b, theta_b). */
void sim_elem_hermite(double len, double xi_m, double ret_n[4]);

#endif
