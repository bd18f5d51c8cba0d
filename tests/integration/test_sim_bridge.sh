#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# bridge-sim --bridge FILE, bridge-sim bridge, fit and calibrate with a band (issue 16):
#  - the shipped paper files are exactly `bridge-sim bridge --span S` (one fact in one place:
#    the defaults in sim_model.c), and every command gives byte-identical output with the file
#    and without it (modes text and JSON, sweep, calibrate, a short run);
#  - a bad file is refused with file:line: [section] key, exit 64;
#  - fit on a "real" bridge (22 m, soil +20 %, deck EI -20 %) from the model's own values of
#    that bridge (independent expectation: the perturbed values we wrote into the truth file)
#    recovers both within 1e-4 relative; the fitted file then calibrates with a band;
#  - fit from a history.jsonl: its baseline windows are used; too few windows, an unreachable
#    value, a bad measurement line: each a message, no file written;
#  - end to end: 5 h of commissioning of the truth bridge (bridge-sim run, SNR 20) through
#    scour-analyze (the daemon's pipeline), fit from its baseline windows, calibrate with the
#    band into a config, then 2 m of scour on the truth bridge: the scour alert gives the depth
#    as an interval that contains 2 m (fixed seeds: deterministic).
source "$(dirname "$0")/../lib/tap.sh"

SIM=$BIN/bridge-sim
PY=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [ ! -x "$SIM" ]; then
    tap_fail "bridge-sim exists" "not found: $SIM"
    tap_done
    exit
fi

for s in 20 25 30; do
    f=sim/bridges/paper-${s}m.ini
    tap_check "$f is bridge-sim bridge --span $s" cmp -s <("$SIM" bridge --span $s) "$f"
    same=1
    for a in "modes" "modes --json" "modes --scour 2.5 --temperature Tk" "sweep --json" \
        "calibrate"; do
        # shellcheck disable=SC2086
        cmp -s <("$SIM" $a --span $s) <("$SIM" $a --bridge "$f" 2>/dev/null) || { same=0; echo "# $a differs"; }
    done
    tap_check "span $s: modes, sweep, calibrate identical with $f" [ $same = 1 ]
done
tap_check "run: identical CSV with paper-25m.ini" cmp -s \
    <("$SIM" run --duration 5 --method modal --csv - --quiet) \
    <("$SIM" run --duration 5 --method modal --csv - --quiet --bridge sim/bridges/paper-25m.ini)

# bad files: file, line, section, key; exit 64
printf '[bridge]\nformat = 1\n[pier]\nei_nm2 = 0\n' >"$tmp/bad.ini"
"$SIM" modes --bridge "$tmp/bad.ini" >/dev/null 2>"$tmp/err"
rc=$?
tap_check "bad value: exit 64" [ $rc = 64 ]
tap_check "bad value: message names file, line, key" grep -qF \
    "bridge-sim modes: $tmp/bad.ini:4: [pier] ei_nm2: 0 out of range (0 < x <= 1e+15)" "$tmp/err"
"$SIM" run --bridge "$tmp/bad.ini" --csv /dev/null >/dev/null 2>"$tmp/err"
tap_check "run refuses it too (exit 64)" [ $? = 64 ]
"$SIM" modes --bridge sim/bridges/paper-25m.ini --span 20 >/dev/null 2>&1
tap_check "--span with --bridge: exit 64" [ $? = 64 ]

# truth_params_within TOL FILE [PYTHON]: FILE (a bridge file) has the truth bridge's soil_k and
# deck_ei (the values written into truth.ini below) within TOL relative; PYTHON, if given, is
# one more statement run with the file's keys in v ('[section]key' -> text).
truth_params_within() {
    "$PY" -c "import sys
v = {}
sec = ''
for l in open(sys.argv[1]):
    l = l.strip()
    if l.startswith('['): sec = l
    elif '=' in l and not l.startswith(';'):
        k, x = [t.strip() for t in l.split('=', 1)]
        v[sec + k] = x
tol = float(sys.argv[2])
assert abs(float(v['[soil]k_n_m3']) / 19560000 - 1) < tol, v['[soil]k_n_m3']
assert abs(float(v['[deck]ei_nm2']) / 82560000000 - 1) < tol, v['[deck]ei_nm2']
${3:-}" "$2" "$1"
}

# a "real" bridge and its nominal file
cat >"$tmp/nominal.ini" <<'INI'
[bridge]
format = 1
name = site-22m
[geometry]
span_left_m = 22
[fit]
parameter = soil_k, 8e6, 32e6
parameter = deck_ei, 6e10, 1.6e11
INI
sed 's/^span_left_m = 22$/span_left_m = 22\n[soil]\nk_n_m3 = 19560000\n[deck]\nei_nm2 = 82560000000/' \
    "$tmp/nominal.ini" >"$tmp/truth.ini"
"$SIM" modes --json --bridge "$tmp/truth.ini" >"$tmp/truth.json"
"$PY" -c "import json,sys
j = json.load(open(sys.argv[1]))
print('# the truth bridge, standard errors 0.1 %%')
print('f1 %.10g %.3g' % (j['f_sway_hz'], j['f_sway_hz'] * 1e-3))
print('msr %.10g %.3g' % (j['msr'], j['msr'] * 1e-3))
print('f2 %.10g %.3g' % (j['f_hz'][1], j['f_hz'][1] * 1e-3))" "$tmp/truth.json" >"$tmp/meas.txt"
"$SIM" fit --bridge "$tmp/nominal.ini" --measured "$tmp/meas.txt" --output "$tmp/fitted.ini" \
    >"$tmp/fit.out" 2>&1
tap_check "fit: exit 0" [ $? = 0 ]
"$SIM" bridge --bridge "$tmp/fitted.ini" >"$tmp/fitted.txt" 2>&1
tap_check "fitted file reads back" [ $? = 0 ]
tap_check "fit recovers soil_k and deck_ei within 1e-4" \
    truth_params_within 1e-4 "$tmp/fitted.ini" "assert '[fitted]chi2' in v"
"$SIM" calibrate --bridge "$tmp/fitted.ini" >"$tmp/cal.txt" 2>"$tmp/err"
tap_check "calibrate --bridge FITTED: 11 points, each with the band's two values" \
    [ "$(grep -cE '^point = ([^,]+, ){4}[^,]+$' "$tmp/cal.txt")" = 11 ]
sed -n '/^\[calibration\]/,$p' "$tmp/cal.txt" >"$tmp/cal.conf"
tap_check "the curve with its band is a valid scourd.conf section" \
    "$BIN/scourd" --check-config "$tmp/cal.conf"
"$SIM" calibrate --bridge "$tmp/nominal.ini" >"$tmp/cal0.txt" 2>&1
tap_check "calibrate of an unfitted file says there is no band" grep -q "no uncertainty band" "$tmp/cal0.txt"

# history.jsonl: baseline windows (as scourd writes them: one JSON object per line)
"$PY" -c "import json,sys,random
j = json.load(open(sys.argv[1]))
random.seed(1)
for k in range(8):
    cls = 'baseline' if k < 6 else 'normal'
    print(json.dumps({'type': 'window', 'seq': k + 1, 'complete': True, 'class': cls,
        'f_mean': j['f_sway_hz'] * (1 + random.gauss(0, 2e-3)),
        'msr_mean': j['msr'] * (1 + random.gauss(0, 5e-3))}))
print('{\"type\": \"window\", torn')" "$tmp/truth.json" >"$tmp/history.jsonl"
"$SIM" fit --bridge "$tmp/nominal.ini" --history "$tmp/history.jsonl" --output "$tmp/fh.ini" \
    >"$tmp/fh.out" 2>&1
tap_check "fit --history: exit 0, 6 baseline windows used" grep -q "6 baseline windows" "$tmp/fh.out"
tap_check "fit --history: file written" [ -s "$tmp/fh.ini" ]
head -3 "$tmp/history.jsonl" >"$tmp/short.jsonl"
"$SIM" fit --bridge "$tmp/nominal.ini" --history "$tmp/short.jsonl" --min-windows 5 \
    --output "$tmp/no1.ini" >/dev/null 2>"$tmp/err"
tap_check "too few baseline windows: exit 64, message, no file" \
    [ $? = 64 -a ! -e "$tmp/no1.ini" ] && grep -q "3 baseline window(s)" "$tmp/err"
printf 'f1 3.0 0.002\nmsr 0.094 0.0005\n' >"$tmp/far.txt"
"$SIM" fit --bridge "$tmp/nominal.ini" --measured "$tmp/far.txt" --output "$tmp/no2.ini" \
    >/dev/null 2>"$tmp/err"
tap_check "unreachable value: exit 1, message, no file" [ $? = 1 -a ! -e "$tmp/no2.ini" ]
tap_check "unreachable value: names the quantity" grep -q "cannot reach the measured f1 = 3" "$tmp/err"
printf 'f1 1.5\n' >"$tmp/short.txt"
"$SIM" fit --bridge "$tmp/nominal.ini" --measured "$tmp/short.txt" --output "$tmp/no3.ini" \
    >/dev/null 2>"$tmp/err"
tap_check "bad measurement line: exit 64, file:line, no file" \
    [ $? = 64 -a ! -e "$tmp/no3.ini" ] && grep -q "short.txt:1: expected 'NAME VALUE SE'" "$tmp/err"

SA=$BIN/scour-analyze
if [ -x "$SA" ]; then
    head -8 "$tmp/nominal.ini" >"$tmp/nom2.ini"
    "$SIM" run --bridge "$tmp/truth.ini" --duration 5h --method modal --modal-load equivalent \
        --snr 20 --seed 3 --csv "$tmp/comm.csv" --quiet &&
        "$SA" --csv "$tmp/comm.csv" --set decision.baseline_windows=18 --json \
            >"$tmp/comm.jsonl" 2>/dev/null &&
        "$SIM" fit --bridge "$tmp/nom2.ini" --history "$tmp/comm.jsonl" \
            --output "$tmp/e2e.ini" >"$tmp/e2e.out" 2>&1
    tap_check "end to end: commissioning through scour-analyze, fit from its windows" \
        grep -q "18 baseline windows" "$tmp/e2e.out"
    # --reference-history: the bias measured on the file's own model's simulation. With the
    # truth file and its own commissioning as the reference the corrected values are the
    # truth's eigen values exactly, so the fit returns the truth's parameters (1e-6).
    "$SIM" fit --bridge "$tmp/truth.ini" --history "$tmp/comm.jsonl" \
        --reference-history "$tmp/comm.jsonl" --output "$tmp/self.ini" >"$tmp/self.out" 2>&1
    tap_check "--reference-history: self-reference gives back the file's parameters" \
        truth_params_within 1e-6 "$tmp/self.ini"
    "$SIM" calibrate --bridge "$tmp/e2e.ini" --scour 0:4:0.5 | sed -n '/^\[calibration\]/,$p' \
        >"$tmp/band.conf"
    printf 'seed 9\nhealthy 5 h\nscour 2.0\nrun 3 h\n' >"$tmp/sc.scn"
    "$SIM" run --bridge "$tmp/truth.ini" --scenario "$tmp/sc.scn" --method modal \
        --modal-load equivalent --snr 20 --csv "$tmp/sc.csv" --quiet &&
        "$SA" --csv "$tmp/sc.csv" -c "$tmp/band.conf" --set decision.baseline_windows=18 --json \
            >"$tmp/sc.jsonl" 2>/dev/null
    tap_check "end to end: the scour alert's depth interval contains the true 2 m" "$PY" -c "import json,sys
a = [json.loads(l) for l in open(sys.argv[1]) if '\"type\":\"alert\"' in l]
r = [x for x in a if x['event'] == 'raised' and x['class'] == 'scour']
assert r, 'no scour alert'
x = r[0]
print('#', x['message'])
assert x['depth_lo_m'] <= 2.0 <= x['depth_hi_m'], (x['depth_lo_m'], x['depth_hi_m'])
import math
assert 'estimated scour depth %.1f-%.1f m' % (math.floor(x['depth_lo_m'] * 10) / 10.0,
    math.ceil(x['depth_hi_m'] * 10) / 10.0) in x['message'], x['message']" "$tmp/sc.jsonl"
else
    tap_skip "end to end" "scour-analyze not built"
fi
tap_done
