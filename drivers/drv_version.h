/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The scourwatch release, defined once for every program (scourd, scour-analyze, bridge-sim
 * print it for --version) and matched by the man pages' title lines (tests/integration/
 * test_docs.sh). In drivers/ because it is the one folder every program links. */
#ifndef DRV_VERSION_H
#define DRV_VERSION_H

#define SCOURWATCH_VERSION "0.1.0"

#endif
