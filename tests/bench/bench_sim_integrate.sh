#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# bridge-sim integration benchmark with its same-run baseline: the C integrators
# ($BUILD/bench/bench_sim_integrate: 1000 s of ambient response, direct Wilson-theta and modal)
# against tests/bench/sim_wilson_scipy.py, the same banded Wilson-theta in numpy/scipy (dsbmv +
# cho_solve_banded), which first checks that it reproduces the C integrator's response to a
# deterministic load, then runs SCIPY_SECONDS (default 20 s) of ambient response and is scaled to
# 1000 s (its cost per step is constant). Ratios use CPU time (the machine is shared; wall time
# is printed too). Override: SIM_BENCH_SECONDS (C, default 1000), SCIPY_SECONDS.
set -u
BUILD=${BUILD:-build}
top=${SCOURWATCH_TOP:-$(cd "$(dirname "$0")/../.." && pwd)}
bin=$top/$BUILD/bench/bench_sim_integrate
case $BUILD in /*) bin=$BUILD/bench/bench_sim_integrate ;; esac
PY=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
[ -x "$bin" ] || { echo "bench_sim_integrate: missing $bin (make bench)"; exit 1; }
"$bin" --dump "$tmp/dump" || exit 1
"$bin" --seconds "${SIM_BENCH_SECONDS:-1000}" --json >"$tmp/c.json" || exit 1
"$PY" "$top/tests/bench/sim_wilson_scipy.py" "$tmp/dump" "${SCIPY_SECONDS:-20}" >"$tmp/py.json" ||
    { echo "scipy baseline failed or disagrees with the C integrator:"; cat "$tmp/py.json"; exit 1; }
# the BLAS the C benchmark actually loads (Debian alternatives, or LD_LIBRARY_PATH)
blas=$(readlink -f "$(ldd "$bin" | awk '/libblas\.so/ {print $3}')" 2>/dev/null)
"$PY" - "$tmp/c.json" "$tmp/py.json" "$blas" <<'PYEOF'
import json, sys
c = json.load(open(sys.argv[1])); p = json.load(open(sys.argv[2]))
s = 1000.0 / c["seconds"]
w, m, e = c["wilson"], c["modal"], c["modal_equivalent"]
print(f"1000 s of ambient response, 100 Hz, S1-S3, 675 DOFs; BLAS: {sys.argv[3]}")
print(f"  {'case':34s} {'wall s':>8s} {'cpu s':>8s} {'peak MiB':>9s}")
print(f"  {'C direct Wilson-theta':34s} {w['wall_s']*s:8.3f} {w['cpu_s']*s:8.3f} {w['rss_kib']/1024:9.1f}")
print(f"  {'C modal, 32 modes':34s} {m['wall_s']*s:8.3f} {m['cpu_s']*s:8.3f} {m['rss_kib']/1024:9.1f}")
print(f"  {'C modal, 32, equivalent load':34s} {e['wall_s']*s:8.3f} {e['cpu_s']*s:8.3f} {e['rss_kib']/1024:9.1f}")
print(f"  {'scipy banded Wilson (scaled)':34s} {p['wall_per_1000s']:8.3f} {p['cpu_per_1000s']:8.3f} {'':>9s}")
print(f"  scipy check against C: max rel. error {p['check_max_rel_err']:.1e} ({p['steps']} timed steps)")
rd = p["cpu_per_1000s"] / (w["cpu_s"] * s); rm = p["cpu_per_1000s"] / (m["cpu_s"] * s)
print(f"  speed-up over scipy (cpu): direct {rd:.1f}x, modal {rm:.1f}x (target >= 5x: {'met' if rd >= 5 else 'NOT met'})")
print(f"  targets: direct <= 1 s {'met' if w['wall_s']*s <= 1 else 'NOT met'} (cpu {'met' if w['cpu_s']*s <= 1 else 'NOT met'}),"
      f" modal <= 0.1 s {'met' if m['wall_s']*s <= 0.1 else 'NOT met'} (cpu {'met' if m['cpu_s']*s <= 0.1 else 'NOT met'};"
      f" equivalent load: {'met' if e['wall_s']*s <= 0.1 else 'NOT met'}, cpu {'met' if e['cpu_s']*s <= 0.1 else 'NOT met'}),"
      f" memory <= 64 MiB {'met' if max(w['rss_kib'], m['rss_kib']) <= 65536 else 'NOT met'}")
PYEOF
