/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* bridge-sim fit (bridge-sim-fit.c): argv[0] is "fit". Returns the exit status. */
#ifndef BRIDGE_SIM_FIT_H
#define BRIDGE_SIM_FIT_H

int bridge_sim_fit(int argc, char **argv);

#endif
