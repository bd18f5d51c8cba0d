#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# Runs each libFuzzer target in $1/fuzz for $2 seconds on a scratch copy of its seed corpus
# (tests/fuzz/corpus/<target>/), and prints the number of executions of each.
set -u
build=$1 secs=$2
top=$(cd "$(dirname "$0")/.." && pwd)
status=0
for f in "$top/$build"/fuzz/fuzz_*; do
    [ -x "$f" ] || continue
    name=$(basename "$f")
    work=$(mktemp -d)
    [ -d "$top/tests/fuzz/corpus/$name" ] && cp -r "$top/tests/fuzz/corpus/$name/." "$work/"
    log=$top/$build/$name.log
    if "$f" -max_total_time="$secs" -max_len=4096 -print_final_stats=1 "$work" >"$log" 2>&1; then
        execs=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}')
        echo "$name: ${execs:-?} executions in ${secs} s, no crash"
    else
        echo "$name: FAILED (see $log)"; tail -n 30 "$log"; status=1
    fi
    rm -rf "$work"
done
exit $status
