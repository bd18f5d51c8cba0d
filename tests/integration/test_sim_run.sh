#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# bridge-sim run: bad input (unknown option, no or unknown output target, bad scenario files,
# off-mesh or negative scour) exits 64 (EX_USAGE) with a clear message; CSV line count and --json fields;
# same seed -> identical output, other seed -> different; a candump log decodes with the drivers'
# codec (test_drv_candump --decode-log) into exactly the expected frame counts and into the same
# raw samples as the quantised CSV written by the same run (an independent re-quantisation in
# python); log2asc (can-utils) accepts the log; a scenario's sample count and state changes;
# --can fails loudly on a kernel without CAN (the live path is tested in a qemu guest).
source "$(dirname "$0")/../lib/itest.sh"
itest_need "$SIM"
if ! "$SIM" run --help 2>&1 | grep -q 'usage: bridge-sim run'; then
    tap_fail "bridge-sim dispatches run" "$("$SIM" run --help 2>&1 | head -3)"
    tap_done
    exit
fi

# expect_fail NAME PATTERN ARGS...: exit status 64 (EX_USAGE) and PATTERN in stderr.
expect_fail() {
    local name=$1 pat=$2
    shift 2
    "$SIM" run "$@" >"$tmp/out" 2>"$tmp/err"
    local rc=$?
    if [ "$rc" -eq 64 ] && grep -qi -- "$pat" "$tmp/err"; then
        tap_ok "$name"
    else
        tap_fail "$name" "exit $rc, stderr: $(cat "$tmp/err")"
    fi
}

expect_fail "unknown option" "unknown or incomplete option '--bogus'" --bogus --csv -
expect_fail "no output target" "no output" --duration 1
expect_fail "unwritable output target" "/nonexistent/dir/x.csv" --duration 1 --csv /nonexistent/dir/x.csv
expect_fail "bad --load" "ambient, truck or both" --load wind --csv -
expect_fail "negative scour" "must not be negative" --scour -1 --csv -
expect_fail "off-mesh scour" "0.5 m mesh" --scour 0.3 --csv -
expect_fail "missing scenario file" "nope.scn: No such file" --scenario "$tmp/nope.scn" --csv -
: >"$tmp/empty.scn"
expect_fail "empty scenario file" "the file is empty" --scenario "$tmp/empty.scn" --csv -
printf 'healthy 10 s\nscour 1.0 ramp\n' >"$tmp/bad1.scn"
expect_fail "malformed scenario line" "line 2: missing duration" --scenario "$tmp/bad1.scn" --csv -
printf 'run 1\nflood 2.0\n' >"$tmp/bad2.scn"
expect_fail "unknown scenario keyword" "line 2: unknown keyword 'flood'" --scenario "$tmp/bad2.scn" --csv -
printf 'scour 0.75 ramp 10 s\n' >"$tmp/bad3.scn"
expect_fail "off-mesh scenario depth" "line 1: scour depth 0.75 m is not on the 0.5 m mesh" --scenario "$tmp/bad3.scn" --csv -

# CSV and --json: 10 s at 100 Hz = 1000 rows after the header.
if "$SIM" run --duration 10 --seed 3 --csv "$tmp/a.csv" --json >"$tmp/a.json" 2>"$tmp/err"; then
    tap_ok "run --csv exits 0"
else
    tap_fail "run --csv exits 0" "$(cat "$tmp/err")"
fi
n=$(wc -l <"$tmp/a.csv")
[ "$n" -eq 1001 ] && tap_ok "CSV has header + 1000 rows" || tap_fail "CSV has header + 1000 rows" "got $n lines"
[ "$(head -1 "$tmp/a.csv")" = "t_s,s1_ms2,s2_ms2,s3_ms2" ] && tap_ok "CSV header" || tap_fail "CSV header" "$(head -1 "$tmp/a.csv")"
tap_check "--json fields" "$PY" -c "
import json, sys
j = json.load(open(sys.argv[1]))
assert j['samples'] == 1000 and j['fs_hz'] == 100 and j['method'] == 'wilson', j
assert abs(j['f1_hz'] - 1.43) / 1.43 < 0.01, j['f1_hz']
# ambient response RMS: sim/bridge-model.md say ~2e-3 m/s^2; accept 0.3 .. 10 mm/s^2
assert all(3e-4 < r < 1e-2 for r in j['rms_ms2']), j['rms_ms2']
assert j['max_rss_kib'] < 64 * 1024, j['max_rss_kib']
" "$tmp/a.json"

# --json is JSON whatever the paths hold (a quote, a backslash): jansson writes it
q="$tmp/x\"y\\z.csv"
if "$SIM" run --duration 1 --csv "$q" --json >"$tmp/q1.json" 2>"$tmp/err"; then
    tap_check "--json: a path with a quote and a backslash is valid JSON and echoed exactly" \
        "$PY" -c "import json, sys; j = json.load(open(sys.argv[1])); assert j['csv'] == sys.argv[2], j['csv']" \
        "$tmp/q1.json" "$q"
else
    tap_fail "--json: a path with a quote and a backslash is valid JSON" "$(cat "$tmp/err")"
fi

# durations with units, as scenario files accept them (drivers/drv_text.h): 0.005h = 18 s,
# "0.25 min" = 15 s, a warm-up of "2s" simulated and not output
"$SIM" run --duration 0.005h --warmup 2s --csv "$tmp/u.csv" 2>"$tmp/err"
n=$(wc -l <"$tmp/u.csv" 2>/dev/null)
[ "$n" = 1801 ] && tap_ok "--duration 0.005h: 1800 rows" || tap_fail "--duration 0.005h: 1800 rows" "got $n lines: $(cat "$tmp/err")"
"$SIM" run --duration "0.25 min" --csv "$tmp/u2.csv" 2>"$tmp/err"
n=$(wc -l <"$tmp/u2.csv" 2>/dev/null)
[ "$n" = 1501 ] && tap_ok "--duration '0.25 min': 1500 rows" || tap_fail "--duration '0.25 min': 1500 rows" "got $n lines: $(cat "$tmp/err")"
expect_fail "unknown duration unit" "unit s, min, h or d" --duration 3hours --csv -
expect_fail "integer option given a fraction" "an integer 1 .. 100" --substeps 2.5 --csv -

# reproducibility through the CLI
"$SIM" run --duration 10 --seed 3 --csv "$tmp/b.csv" 2>/dev/null
"$SIM" run --duration 10 --seed 4 --csv "$tmp/c.csv" 2>/dev/null
cmp -s "$tmp/a.csv" "$tmp/b.csv" && tap_ok "same seed, identical CSV" || tap_fail "same seed, identical CSV"
cmp -s "$tmp/a.csv" "$tmp/c.csv" && tap_fail "other seed, different CSV" || tap_ok "other seed, different CSV"

# candump: 10 s = 1000 samples -> 3 x 500 classic sample frames + 3 x 10 status frames.
if "$SIM" run --duration 10 --snr 20 --seed 9 --quantize --csv "$tmp/q.csv" \
    --candump "$tmp/q.log" --json >"$tmp/q.json" 2>"$tmp/err"; then
    tap_ok "run --candump exits 0"
else
    tap_fail "run --candump exits 0" "$(cat "$tmp/err")"
fi
n=$(wc -l <"$tmp/q.log")
[ "$n" -eq 1530 ] && tap_ok "candump log has 1530 lines" || tap_fail "candump log has 1530 lines" "got $n"
if [ -x "$DEC" ]; then
    "$DEC" --decode-log "$tmp/q.log" >"$tmp/q.dec" 2>"$tmp/err"
    ns=$(grep -c '^samples ' "$tmp/q.dec")
    nst=$(grep -c '^status ' "$tmp/q.dec")
    [ "$ns" -eq 1500 ] && [ "$nst" -eq 30 ] && tap_ok "log decodes: 1500 sample + 30 status frames" ||
        tap_fail "log decodes: 1500 sample + 30 status frames" "samples $ns status $nst; $(head -3 "$tmp/err")"
    tap_check "decoded samples equal the quantised CSV" "$PY" -c "
import sys, re
rows = [l.strip().split(',') for l in open(sys.argv[1]).readlines()[1:]]
expect = {1: [], 2: [], 3: []}
for r in rows:
    for c in range(3):
        expect[c + 1].append(round(float(r[c + 1]) / 1e-5))
got = {1: [], 2: [], 3: []}
for l in open(sys.argv[2]):
    m = re.match(r'samples node=(\d+) classic index=(\d+) n=2 raw=(-?\d+),(-?\d+)', l)
    if m:
        node, idx = int(m.group(1)), int(m.group(2))
        assert idx == len(got[node]) % 65536, (node, idx)
        got[node] += [int(m.group(3)), int(m.group(4))]
for k in (1, 2, 3):
    assert got[k] == expect[k], k
" "$tmp/q.csv" "$tmp/q.dec"
else
    tap_fail "drivers' decoder available" "missing $DEC"
fi
tap_check "--json: SNR 20 noise sigma = 5 % of the calibration RMS order" "$PY" -c "
import json, sys
j = json.load(open(sys.argv[1]))
assert j['frames_sample'] == 1500 and j['frames_status'] == 30, j
for s, r in zip(j['noise_sigma_ms2'], j['rms_ms2']):
    assert 0.03 < s / r < 0.07, (s, r)  # window = the whole 10 s run here: exactly rms/20
" "$tmp/q.json"
if command -v log2asc >/dev/null; then
    log2asc -I "$tmp/q.log" -O "$tmp/q.asc" vcan0 >"$tmp/asc.err" 2>&1
    na=$(grep -cE '^ +[0-9]+\.[0-9]+ ' "$tmp/q.asc")
    [ "$na" -eq 1530 ] && tap_ok "log2asc reads all 1530 frames" || tap_fail "log2asc reads all 1530 frames" "got $na"
else
    tap_fail "can-utils log2asc installed" "install can-utils (make deps)"
fi

# scenario: 5 s healthy + 0 -> 1 m scour in 2 steps over 4 s + 2 s = 11 s = 1100 samples, three
# state changes (healthy sets the state once, the ramp twice).
printf '# test\nseed 5\nhealthy 5 s\nscour 1.0 ramp 4 s\nrun 2 s\n' >"$tmp/ok.scn"
if "$SIM" run --scenario "$tmp/ok.scn" --csv "$tmp/s.csv" --json >"$tmp/s.json" 2>"$tmp/err"; then
    tap_ok "scenario run exits 0"
else
    tap_fail "scenario run exits 0" "$(cat "$tmp/err")"
fi
tap_check "scenario: 1100 samples, 3 state changes, 3 segments" "$PY" -c "
import json, sys
j = json.load(open(sys.argv[1]))
assert j['samples'] == 1100 and j['state_changes'] == 3 and j['segments'] == 3, j
" "$tmp/s.json"

# modal method and truck load run and say so
if "$SIM" run --method modal --load truck --csv "$tmp/t.csv" --json >"$tmp/t.json" 2>"$tmp/err"; then
    tap_check "truck (modal): leaves at 18.7 s, 58.7 s recorded" "$PY" -c "
import json, sys
j = json.load(open(sys.argv[1]))
assert j['method'] == 'modal' and abs(j['truck_left_s'] - 18.66) < 0.05, j
assert j['samples'] == 5866 and j['vbi_unconverged'] == 0, j
" "$tmp/t.json"
else
    tap_fail "truck (modal) run exits 0" "$(cat "$tmp/err")"
fi

# live SocketCAN output
"$SIM" run --duration 1 --can vcan0 --speed max >"$tmp/out" 2>"$tmp/err"
rc=$?
if grep -q "no CAN support" "$tmp/err"; then
    [ "$rc" -ne 0 ] && tap_ok "--can without kernel CAN: clear error, non-zero exit" ||
        tap_fail "--can without kernel CAN: clear error, non-zero exit"
    tap_skip "--can live frames" "this kernel has no CAN (socket(AF_CAN) fails with EAFNOSUPPORT); the live path is tested on a real vcan0 by test_sim_run_vcan.sh (qemu guest)"
elif [ "$rc" -eq 0 ]; then
    tap_ok "--can vcan0 sends (vcan present on this host)"
else
    tap_skip "--can live frames" "vcan0 not available here: $(head -1 "$tmp/err")"
fi
"$SIM" run --duration 1 --can nosuch0 --speed max >"$tmp/out" 2>"$tmp/err"
rc=$?
if [ "$rc" -ne 0 ] && grep -qE "no CAN support|no such CAN interface" "$tmp/err"; then
    tap_ok "--can to an unknown interface: clear error"
else
    tap_fail "--can to an unknown interface: clear error" "exit $rc: $(cat "$tmp/err")"
fi

tap_done
