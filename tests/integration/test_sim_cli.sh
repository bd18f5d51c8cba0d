#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# bridge-sim modes / sweep / calibrate: JSON fields and values against sim/bridge-model.md (parsed with
# Debian's /usr/bin/python3), the calibrate output's syntax, and exit codes for bad input.
source "$(dirname "$0")/../lib/itest.sh"
itest_need "$SIM"

# py NAME FILE CODE: runs CODE with j = json.load(FILE); passes when CODE raises nothing.
py() {
    local name=$1 file=$2 code=$3
    tap_check "$name" "$PY" -c "import json,sys
j = json.load(open(sys.argv[1]))
$code" "$file"
}

# modes, reference configuration: 861 DOFs, six ascending frequencies, f1 within 1 % of 1.43 Hz
# and f2 of 5.61 Hz (published), MSR within 3 % of 0.095 and S3/S2 negative (sign convention).
if "$SIM" modes --json >"$tmp/modes.json" 2>"$tmp/err"; then
    tap_ok "modes --json exits 0"
else
    tap_fail "modes --json exits 0" "$(cat "$tmp/err")"
fi
py "modes: ndof 861, 675 free, 180 springs" "$tmp/modes.json" \
    "assert j['ndof'] == 861 and j['n_free'] == 675 and j['springs'] == 180 and j['nodal_dofs'] == 681, j"
py "modes: f_hz six ascending, f1 ~ 1.43 Hz, f2 ~ 5.61 Hz (1 %)" "$tmp/modes.json" "
f = j['f_hz']
assert len(f) == 6 and all(a < b for a, b in zip(f, f[1:])), f
assert abs(f[0] / 1.43 - 1) < 0.01 and abs(f[1] / 5.61 - 1) < 0.01, f
assert j['sway_mode'] == 1 and j['f_sway_hz'] == f[0]"
py "modes: msr ~ +0.095 (3 %), msr_s3 < 0" "$tmp/modes.json" \
    "assert abs(j['msr'] / 0.095 - 1) < 0.03 and j['msr_s3'] < 0, j"
py "modes: scour 0, T0 echoed; Rayleigh 2 %" "$tmp/modes.json" "
assert j['scour_m'] == 0 and j['span_m'] == 25 and j['temperature_c']['deck'] == 10
r = j['rayleigh']; assert r['zeta'] == 0.02 and r['a0'] > 0 and r['a1'] > 0"

# T0 -> Tk: f falls, MSR rises (sim/bridge-model.md)
"$SIM" modes --temperature Tk --json >"$tmp/tk.json" 2>"$tmp/err" || true
tap_check "modes Tk: f falls, MSR rises" "$PY" -c "import json,sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
assert b['f_sway_hz'] < a['f_sway_hz'] and b['msr'] > a['msr'], (a, b)
assert b['temperature_c'] == {'deck': 26.5, 'pier': 26.5, 'abutment': 19.25, 'piles': 10.0}" \
    "$tmp/modes.json" "$tmp/tk.json"

# a custom temperature spec is applied member by member
"$SIM" modes --temperature deck=20,piles=5 --json >"$tmp/tc.json" 2>"$tmp/err" || true
py "modes: member=degC spec applied" "$tmp/tc.json" \
    "t = j['temperature_c']; assert t == {'deck': 20.0, 'pier': 10.0, 'abutment': 10.0, 'piles': 5.0}, t"

# span variants: f1 ordered 30 < 25 < 20 m
for s in 20 30; do "$SIM" modes --span $s --json >"$tmp/s$s.json" 2>/dev/null || true; done
tap_check "span 20/25/30: f1 ordered, DOF counts 801/861/921" "$PY" -c "import json,sys
a, b, c = (json.load(open(p)) for p in sys.argv[1:4])
assert c['f_hz'][0] < b['f_hz'][0] < a['f_hz'][0]
assert (a['ndof'], b['ndof'], c['ndof']) == (801, 861, 921)" \
    "$tmp/s20.json" "$tmp/modes.json" "$tmp/s30.json"

# sweep: Table 3 (every MSR within 3 %, the change at 5 m within 1.5 points of -49.1 %)
"$SIM" sweep --scour 0:5:0.5 --json >"$tmp/sweep.json" 2>"$tmp/err" || true
py "sweep: Table 3 within 3 %, -49.1 % at 5 m" "$tmp/sweep.json" "
t3 = [0.095, 0.094, 0.091, 0.086, 0.082, 0.076, 0.071, 0.065, 0.059, 0.0537, 0.0484]
rows = j['rows']
assert [r['scour_m'] for r in rows] == [0.5 * i for i in range(11)]
for r, want in zip(rows, t3):
    assert abs(r['msr'] / want - 1) < 0.03, (r, want)
assert abs(rows[-1]['msr_change_pct'] - (-49.1)) < 1.5, rows[-1]
assert rows[0]['msr_change_pct'] == 0 and rows[0]['f_change_pct'] == 0
assert all(a['f_sway_hz'] > b['f_sway_hz'] for a, b in zip(rows, rows[1:]))
assert [r['ndof'] for r in rows] == [861 - 2 * i for i in range(11)]"
py "sweep: modes --scour 2.5 equals the sweep row" "$tmp/sweep.json" "
import subprocess
m = json.loads(subprocess.run(['$SIM', 'modes', '--scour', '2.5', '--json'], check=True,
               capture_output=True, text=True).stdout)
r = j['rows'][5]
assert abs(m['msr'] / r['msr'] - 1) < 1e-8 and abs(m['f_sway_hz'] / r['f_sway_hz'] - 1) < 1e-10"

# sweep text output: one row per depth after the header
n=$("$SIM" sweep --scour 0:2:0.5 2>/dev/null | grep -cE '^ +[0-9]+\.[0-9]+ +[0-9]+ ')
if [ "$n" = 5 ]; then tap_ok "sweep text: 5 rows for 0:2:0.5"; else tap_fail "sweep text: 5 rows" "got $n"; fi

# calibrate: a [calibration] section of 'point = depth, msr, f_hz' lines, depth 0 first,
# matching the sweep numbers, MSR and f decreasing
"$SIM" calibrate >"$tmp/cal.conf" 2>"$tmp/err" || true
tap_check "calibrate: [calibration] point lines match the sweep" "$PY" -c "import json,sys,re
lines = [l.strip() for l in open(sys.argv[1]) if l.strip() and not l.lstrip().startswith((';', '#'))]
assert lines[0] == '[calibration]', lines[0]
pts = []
for l in lines[1:]:
    m = re.fullmatch(r'point = ([-0-9.e+]+), ([-0-9.e+]+), ([-0-9.e+]+)', l)
    assert m, l
    pts.append(tuple(float(x) for x in m.groups()))
rows = json.load(open(sys.argv[2]))['rows']
assert len(pts) == len(rows) == 11 and pts[0][0] == 0
for p, r in zip(pts, rows):
    assert p[0] == r['scour_m'] and abs(p[1] / r['msr'] - 1) < 1e-6 and abs(p[2] / r['f_sway_hz'] - 1) < 1e-6
assert all(a[1] > b[1] and a[2] > b[2] for a, b in zip(pts, pts[1:]))" "$tmp/cal.conf" "$tmp/sweep.json"

# the daemon accepts the curve: scourd --check-config on the calibrate output alone (the parser
# starts from the defaults) must pass and print the same 11 points back
if [ -x "$BIN/scourd" ]; then
    if "$BIN/scourd" --check-config "$tmp/cal.conf" >"$tmp/eff.conf" 2>"$tmp/err"; then
        n=$(sed -n '/^\[calibration\]/,/^\[/p' "$tmp/eff.conf" | grep -c '^point *=')
        if [ "$n" = 11 ]; then tap_ok "scourd --check-config accepts the calibrate output"
        else tap_fail "scourd --check-config accepts the calibrate output" "$n points printed back"; fi
    else
        tap_fail "scourd --check-config accepts the calibrate output" "$(cat "$tmp/err")"
    fi
else
    tap_skip "scourd --check-config accepts the calibrate output" "scourd not built"
fi

# bad input: clear message on stderr, exit status 64 (EX_USAGE), nothing on stdout
bad() { # NAME ARGS...
    local name=$1; shift
    local out rc
    out=$("$SIM" "$@" 2>"$tmp/err"); rc=$?
    if [ $rc -eq 64 ] && [ -s "$tmp/err" ] && [ -z "$out" ] && grep -q 'bridge-sim' "$tmp/err"; then
        tap_ok "rejects $name"
    else
        tap_fail "rejects $name" "rc=$rc stdout='$out' stderr='$(cat "$tmp/err")'"
    fi
}
bad "unknown option" modes --bogus
bad "unknown command" frobnicate
bad "negative depth" modes --scour -0.5
bad "off-mesh depth" modes --scour 0.3
bad "depth below the pile tip" modes --scour 15.5
bad "malformed number" modes --scour 1.0x
bad "malformed temperature" modes --temperature deck=hot
bad "unknown member" modes --temperature roof=20
bad "temperature out of range" modes --temperature all=300
bad "off-mesh span" modes --span 25.3
bad "missing value" modes --span
bad "malformed range" sweep --scour 0:5
bad "off-mesh step" sweep --scour 0:5:0.25
bad "range not a multiple of step" sweep --scour 0:5:1.5
bad "calibration not from 0" calibrate --scour 1:5:0.5
bad "stray argument" modes 3
bad "blank before a number (one number rule: drivers/drv_text.h)" modes --span " 25"
bad "hex number" modes --span 0x19

# run dispatches to bridge_sim_run (sim/bridge-sim-run.c): its own usage, its own bad-option exit
if "$SIM" run --help 2>/dev/null | grep -q 'usage: bridge-sim run'; then tap_ok "run --help dispatches"
else tap_fail "run --help dispatches"; fi
bad "run: unknown option" run --bogus

if "$SIM" --help | grep -q 'usage: bridge-sim'; then tap_ok "--help prints usage, exit 0"; else tap_fail "--help"; fi

# --version: the scourwatch version, the same as scourd's and the man page's title line
v=$("$SIM" --version 2>&1); rc=$?
page_ver=$(sed -n 's/^\.TH .* "scourwatch \([^"]*\)".*/\1/p' "$SCOURWATCH_TOP/sim/bridge-sim.1")
if [ $rc -eq 0 ] && [ "$(echo "$v" | awk '{print $1, $2}')" = "bridge-sim $page_ver" ]; then
    tap_ok "--version: bridge-sim $page_ver (bridge-sim(1))"
else
    tap_fail "--version: bridge-sim $page_ver (bridge-sim(1))" "rc=$rc: $v"
fi
if [ -x "$BIN/scourd" ]; then
    sv=$("$BIN/scourd" --version | awk '{print $2}')
    [ "$(echo "$v" | awk '{print $2}')" = "$sv" ] && tap_ok "--version: the same as scourd's ($sv)" ||
        tap_fail "--version: the same as scourd's ($sv)" "$v"
fi

tap_done
