#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# Detection-performance study (issue 8; results and method in tests/bench/DETECTION.md).
#
# `make bench` runs this in the quick mode: small segment pools (about 1500 simulated 100 s
# segments over 2 processes), 100 runs per detection cell, 50 x 25 healthy windows; it checks
# that the reduced modal truncation agrees with the full model and that the shipped defaults
# still reach the goal at SNR 20 with the quick mode's (wider) margin, and writes the plot to
# $BUILD/bench/detection_quick.png.
#
# The full study of DETECTION.md (about 14 000 segments, 200 runs per cell, 100 x 100 healthy
# windows with and without the daily temperature cycle, the candidate grid; ~10-20 min on this
# 2-core machine):
#     make BUILD=build all
#     build/bench/bench_all_detection --full --grid --plot tests/bench/detection.png
# On a terminal the long phases (model check, segment pools) keep a progress line on stderr
# (percent, simulated seconds, x real time, ETA); --quiet turns it off. The tables go to stdout.
set -u
BUILD=${BUILD:-build}
top=${SCOURWATCH_TOP:-$(cd "$(dirname "$0")/../.." && pwd)}
bin=$top/$BUILD/bench/bench_all_detection
out=$top/$BUILD/bench
case $BUILD in /*) bin=$BUILD/bench/bench_all_detection out=$BUILD/bench ;; esac
[ -x "$bin" ] || { echo "bench_all_detection.sh: $bin not built (make BUILD=$BUILD all)"; exit 1; }
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
start=$(date +%s)
"$bin" --quick --plot "$out/detection_quick.png" >"$tmp/q.txt"
status=$?
cat "$tmp/q.txt"
end=$(date +%s)
echo "quick study: $((end - start)) s wall (budget ~90 s)"
[ $status -eq 0 ] || { echo "bench_all_detection --quick failed (status $status)"; exit 1; }
# Quick-mode check of the goal: 100 runs over a 100-segment pool scatter by several percent,
# so the quick mode asks for >= 0.85 (the full study measures the 0.95 goal).
/usr/bin/python3 - "$tmp/q.txt" <<'PY'
import re, sys
t = open(sys.argv[1]).read()
m = re.search(r"goal \(SNR 20, estimator (\S+)\): P\(scour verdict <= 2 windows, 1.0 m\) = (\S+)", t)
fa = [float(x) for x in re.findall(r"^const\s+SNR20\s+\d+\s+(\S+)", t, re.M)]
tc = [float(x) for x in re.findall(r"^cycle\s+SNR20\s+\d+\s+(\S+)", t, re.M)]
ok = m is not None and float(m[2]) >= 0.85 and fa and max(fa) <= 1.0 and tc and max(tc) <= 1.0
print(f"quick check (defaults, SNR 20): P2(1.0 m) {m[2] if m else '?'} (>= 0.85), scour verdicts "
      f"per 1000 healthy windows {max(fa) if fa else '?'} (<= 1), under temperature cycles "
      f"{max(tc) if tc else '?'} (<= 1) -> {'ok' if ok else 'FAIL'}")
sys.exit(0 if ok else 1)
PY
