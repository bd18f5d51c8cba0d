#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# Runs every benchmark: $BUILD/bench/bench_* binaries, then tests/bench/bench_*.sh scripts.
# Each prints its own figures and its ratio against a baseline measured in the same run.
set -u
BUILD=${BUILD:-build}
top=$(cd "$(dirname "$0")/../.." && pwd)
cd "$top" || exit 2
export BUILD SCOURWATCH_TOP=$top
status=0
for b in "$BUILD"/bench/bench_*; do
    [ -x "$b" ] || continue
    echo "== $(basename "$b")"; "$b" || status=1
done
for b in tests/bench/bench_*.sh; do
    [ -f "$b" ] || continue
    echo "== $(basename "$b" .sh)"; bash "$b" || status=1
done
exit $status
