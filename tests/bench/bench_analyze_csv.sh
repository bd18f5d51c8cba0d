#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# The whole job of scour-analyze --csv on one 1000 s window of a bridge-sim CSV (100 001 lines:
# t_s and three channels at 100 Hz): read, analyse (scourd's pipeline: segments, FDD, decision),
# print the JSON lines. Baseline in the same run: numpy/scipy doing the same job
# (tests/bench/analyze_csv_scipy.py: numpy.loadtxt, then dsp_fdd_scipy.py's per-segment FDD).
# Both are timed as whole processes in CPU seconds (user + sys from getrusage; the median of
# RUNS runs of C, RUNS/3 of Python, interleaved: a Python run after every third C run, so that
# a load that comes and goes on a shared machine weighs on both alike), which is what a user
# waits for; the Python job's own CPU time without the interpreter's start and imports is
# printed too (py_job_ms). Checks that both give the same f per segment (relative 1e-6) and the
# same MSR of the SVD estimator, and the target: the process ratio >= 20x (exit 1 if missed).
set -u
BUILD=${BUILD:-build}
top=${SCOURWATCH_TOP:-$(cd "$(dirname "$0")/../.." && pwd)}
bin=$top/$BUILD/bin
case $BUILD in /*) bin=$BUILD/bin ;; esac
RUNS=${RUNS:-9}
[ -x "$bin/scour-analyze" ] && [ -x "$bin/bridge-sim" ] ||
    { echo "bench_analyze_csv.sh: $bin/scour-analyze or bridge-sim not built"; exit 1; }
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
"$bin/bridge-sim" run --duration 1000 --snr 20 --method modal --csv "$tmp/sim.csv" 2>/dev/null ||
    { echo "bridge-sim failed"; exit 1; }
# CPU time (user + sys, from getrusage of the child: microseconds, where GNU time has 10 ms
# steps) of RUNS runs of C and (RUNS + 2) / 3 of Python, interleaved, one per line into
# $tmp/c.txt and $tmp/py.txt; the last runs' stdout in $tmp/c.json and $tmp/py1.out.
/usr/bin/python3 - "$tmp" "$RUNS" "$bin/scour-analyze" "$top/tests/bench/analyze_csv_scipy.py" <<'PY' ||
import os, resource, subprocess, sys
tmp, runs, sa, py = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
jobs = {"c": ([sa, "--csv", f"{tmp}/sim.csv", "--json"], f"{tmp}/c.json", {}),
        "py": (["/usr/bin/python3", py, f"{tmp}/sim.csv"], f"{tmp}/py1.out", {"NREP": "1"})}
times = {"c": [], "py": []}
def run(name):
    cmd, stdout, env = jobs[name]
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    with open(stdout, "w") as so:
        if subprocess.run(cmd, stdout=so, stderr=subprocess.DEVNULL,
                          env={**os.environ, **env}).returncode:
            sys.exit(f"{name} run failed")
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    times[name].append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
for i in range(runs):
    run("c")
    if i % 3 == 0:
        run("py")
for name in times:
    with open(f"{tmp}/{name}.txt", "w") as o:
        o.writelines(f"{t:.6f}\n" for t in times[name])
PY
    { echo "scour-analyze or the scipy baseline failed"; exit 1; }
median() { sort -n "$1" | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
NREP=3 /usr/bin/python3 "$top/tests/bench/analyze_csv_scipy.py" "$tmp/sim.csv" >"$tmp/py.out"
tc=$(median "$tmp/c.txt")
tp=$(median "$tmp/py.txt")
/usr/bin/python3 - "$tmp/c.json" "$tmp/py.out" "$tc" "$tp" <<'PY'
import json, re, sys
c = [json.loads(l) for l in open(sys.argv[1])]
seg = [x for x in c if x["type"] == "segment"]
p = open(sys.argv[2]).read()
ps = {int(m[0]): (float(m[1]), float(m[2]))
      for m in re.findall(r"segment (\d+) f_hz (\S+) msr (\S+)", p)}
tc, tp = float(sys.argv[3]), float(sys.argv[4])
job = float(re.search(r"py_job_ms (\S+)", p)[1]) / 1e3
worst = max(max(abs(s["f_hz"] / ps[s["index"]][0] - 1), abs(s["msr_svd"] / ps[s["index"]][1] - 1))
            for s in seg)
ok = len(seg) == len(ps) == 10 and worst < 1e-6
print(f"c_process_s {tc:.4f} (scour-analyze --csv --json, whole process, median)")
print(f"py_process_s {tp:.4f} (python3 analyze_csv_scipy.py, whole process, median)")
print(f"py_job_s {job:.3f} (loadtxt + analysis + print inside the interpreter, best of 3)")
print(f"agreement C vs scipy (f, SVD MSR per segment): worst relative difference {worst:.2e}"
      f" -> {'ok' if ok else 'MISMATCH'}")
print(f"ratio python/C, whole processes: {tp / tc:.1f}x (target >= 20x) -> "
      f"{'met' if tp / tc >= 20 else 'MISSED'}")
print(f"ratio python job (no interpreter start)/C process: {job / tc:.1f}x")
sys.exit(0 if ok and tp / tc >= 20 else 1)
PY
