/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* bridge-sim run: time series of S1, S2, S3 for a load case or a scenario (sim/README.md).
 * argv[0] is "run". Returns the exit status: 0 success, 1 a computation or output failed,
 * 2 bad usage or input. Program code: prints to stdout/stderr. */
#ifndef BRIDGE_SIM_RUN_H
#define BRIDGE_SIM_RUN_H

int bridge_sim_run(int argc, char **argv);

#endif
