/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_truck: the two-axle, 4-DOF truck of sim/bridge-model.md (Table 2) and its time stepping
 * for the iterative vehicle-bridge interaction.
 *
 * DOFs q = [y_b, phi_p, y_1, y_2]: body bounce (m, + up), body pitch (rad, + nose up: the front
 * rises), front and rear axle hop (m, + up), measured from static equilibrium on a flat rigid
 * road. The front axle is S1 ahead of the body's centre of mass, the rear axle S2 behind it.
 * Suspension i (spring ks_i, damper cs_i) stretches by e_1 = y_b + S1 phi - y_1 and e_2 = y_b -
 * S2 phi - y_2; tyre i (spring kt_i) is compressed by w_i - y_i, where w_i is the height of the
 * contact point (road profile + bridge deck displacement under axle i). Equations of motion
 *     M q'' + C q' + K q = [0, 0, kt_1 w_1, kt_2 w_2]',
 * with K = ks1 g1 g1' + ks2 g2 g2' + diag(0, 0, kt1, kt2), C = cs1 g1 g1' + cs2 g2 g2',
 * g1 = [1, S1, -1, 0], g2 = [1, -S2, 0, -1], M = diag(m_b, I_p, m_1, m_2).
 * Axle force on the deck (downward, N): F_i = P_i + kt_i (w_i - y_i), where P_i is the static
 * axle load (P_1 = m_1 g + m_b g S2 / S, P_2 = m_2 g + m_b g S1 / S): that is K_ti times the
 * tyre's total deflection, static part included.
 * Integration: Wilson-theta with the bridge's step and theta (dense 4 x 4, factorised once).
 *
 * The truck drives to the right at constant speed; at time 0 of a crossing its front axle is
 * `approach` metres before the bridge (x = -approach).
 */
#ifndef SIM_TRUCK_H
#define SIM_TRUCK_H

struct sim_truck_params {
    double wheelbase_m;             /* S = 5.5 */
    double s1_m;                    /* centre of mass to front axle, 3.66 */
    double s2_m;                    /* centre of mass to rear axle, 1.84 */
    double m_body, m_front, m_rear; /* kg: 13300, 700, 1100 */
    double i_pitch;                 /* kg m^2: 41008 */
    double ks_front, ks_rear;       /* N/m: 400e3, 1000e3 */
    double cs_front, cs_rear;       /* N s/m: 10e3, 10e3 */
    double kt_front, kt_rear;       /* N/m: 1750e3, 3500e3 */
    double speed_mps;               /* 30 km/h = 8.333 m/s */
    double approach_m;              /* 100 */
    double g;                       /* 9.81 m/s^2 */
};

void sim_truck_params_default(struct sim_truck_params *ret);

struct sim_truck;

/* A truck integrated with step dt (s) and Wilson theta. Returns 0, -EINVAL (a non-positive mass,
 * stiffness, speed, S1 + S2 != S within 1 mm, ...), -ENOMEM, -EDOM. */
int sim_truck_new(const struct sim_truck_params *p, double dt, double theta,
                  struct sim_truck **ret);
struct sim_truck *sim_truck_free(struct sim_truck *t); /* accepts NULL; returns NULL */

/* Back to the start: at rest in static equilibrium, time 0, front axle at -approach. */
void sim_truck_reset(struct sim_truck *t);

double sim_truck_time(const struct sim_truck *t); /* s since the start of the crossing */
/* Axle positions (m) at time t_s since the start: [0] front, [1] rear. */
void sim_truck_axles_at(const struct sim_truck *t, double t_s, double ret_x[2]);
/* Static axle loads P_i (N, downward). */
void sim_truck_static_loads(const struct sim_truck *t, double ret_p[2]);

/* One step to time + dt with contact heights w1[2] (m) at the end of the step (the heights at
 * the start are the last committed ones); ret_f[2] the axle forces on the deck at the end of
 * the step (N, downward, static part included). A trial does not change the state; commit
 * accepts the last trial. */
void sim_truck_trial(struct sim_truck *t, const double w1[2], double ret_f[2]);
void sim_truck_commit(struct sim_truck *t);

const double *sim_truck_q(const struct sim_truck *t); /* [4] current displacements */

#endif
