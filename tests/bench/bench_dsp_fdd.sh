#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# One 1000 s window (3 channels, 100 Hz, 10 segments of 100 s): dsp_segment in C against
# scipy.signal.csd + numpy.linalg.svd doing the same computation on the same record, in the same
# run. Prints both CPU times per window and their ratio, checks that both give the same f and MSR
# per segment (relative 1e-6), the 20 ms budget, the 20x target and zero allocations per segment.
set -u
BUILD=${BUILD:-build}
top=${SCOURWATCH_TOP:-$(cd "$(dirname "$0")/../.." && pwd)}
bin=$top/$BUILD/bench/bench_dsp_fdd
case $BUILD in /*) bin=$BUILD/bench/bench_dsp_fdd ;; esac
[ -x "$bin" ] || { echo "bench_dsp_fdd.sh: $bin not built (make BUILD=$BUILD all)"; exit 1; }
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
"$bin" "$tmp/rec.bin" >"$tmp/c.txt"
c_status=$?
/usr/bin/python3 "$top/tests/bench/dsp_fdd_scipy.py" "$tmp/rec.bin" >"$tmp/py.txt" || {
    echo "scipy baseline failed"; exit 1; }
cat "$tmp/c.txt"
grep py_window_ms "$tmp/py.txt"
/usr/bin/python3 - "$tmp/c.txt" "$tmp/py.txt" <<'PY'
import re, sys
c, p = (open(f).read() for f in sys.argv[1:3])
seg = lambda t: {int(m[0]): (float(m[1]), float(m[2]))
                 for m in re.findall(r"segment (\d+) f_hz (\S+) msr (\S+)", t)}
sc, sp = seg(c), seg(p)
worst = max(max(abs(sc[g][0] / sp[g][0] - 1), abs(sc[g][1] / sp[g][1] - 1)) for g in sp)
tc = float(re.search(r"c_window_ms_zheevd (\S+)", c)[1])
tp = float(re.search(r"py_window_ms (\S+)", p)[1])
ok = len(sc) == len(sp) == 10 and worst < 1e-6
print(f"agreement C vs scipy (f, MSR per segment): worst relative difference {worst:.2e}"
      f" -> {'ok' if ok else 'MISMATCH'}")
print(f"ratio scipy/C (cpu per window): {tp / tc:.1f}x (target >= 20x) -> "
      f"{'met' if tp / tc >= 20 else 'MISSED'}")
sys.exit(0 if ok and tp / tc >= 20 else 1)
PY
py_status=$?
[ $c_status -eq 0 ] && [ $py_status -eq 0 ]
