#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# bridge-sim run --weather and scenario weather lines, end to end: a day of weather written as a
# candump log, decoded with the drivers' codec (test_drv_candump --decode-log), gives per node a
# daily temperature cycle whose amplitude, time of maximum and mean match the --weather spec
# (amplitude within 0.05 deg C, peak within 5 min, mean within the sensor offset bound 0.3 + 0.01;
# the residual scatter is the sensor noise, 0.05 deg C within 25 %); plain temperature lines
# give S1, S3 the deck's and S2 the pier's temperature within the offset bound; a bad weather
# line names the file, the line and the key and exits 64; --weather with a bad key exits 64; the
# shipped weather scenario parses and starts.
source "$(dirname "$0")/../lib/tap.sh"

SIM=$BIN/bridge-sim
PY=/usr/bin/python3
DEC=$SCOURWATCH_TOP/$BUILD/tests/test_drv_candump
case $BUILD in /*) DEC=$BUILD/tests/test_drv_candump ;; esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

if [ ! -x "$SIM" ] || [ ! -x "$DEC" ]; then
    tap_fail "bridge-sim and the decoder exist" "missing $SIM or $DEC"
    tap_done
    exit
fi

# A day at 10 Hz with FD frames of 20 samples (a small log; the status frames are 1 Hz at any
# rate), modal with the equivalent load (fast); the model follows the weather hourly.
if "$SIM" run --duration 1d --fs 10 --fd 20 --method modal --modal-load equivalent \
    --weather "mean=12 amplitude=6 peak=15:00 every=1h step=0" --seed 5 \
    --candump "$tmp/w.log" --quiet --json >"$tmp/w.json" 2>"$tmp/err"; then
    tap_ok "run --weather exits 0"
else
    tap_fail "run --weather exits 0" "$(cat "$tmp/err")"
fi
"$DEC" --decode-log "$tmp/w.log" >"$tmp/w.dec" 2>"$tmp/err"
tap_check "status temperatures: the daily cycle of the spec per node" "$PY" -c "
import math, re, sys
t = {1: [], 2: [], 3: []}
for l in open(sys.argv[1]):
    m = re.match(r'status node=(\d) counter=(\d+) temp_centi=(-?\d+)', l)
    if m:
        t[int(m.group(1))].append((int(m.group(2)) / 10.0, int(m.group(3)) / 100.0))
w = 2 * math.pi / 86400
for node, v in t.items():
    assert len(v) == 86400, (node, len(v))
    n = len(v)
    mean = sum(x for _, x in v) / n
    c = sum(x * math.cos(w * s) for s, x in v) * 2 / n
    s_ = sum(x * math.sin(w * s) for s, x in v) * 2 / n
    amp = math.hypot(c, s_)
    peak = (math.atan2(s_, c) / w) % 86400
    res = [x - mean - c * math.cos(w * s) - s_ * math.sin(w * s) for s, x in v]
    sd = math.sqrt(sum(r * r for r in res) / n)
    print('# node %d: mean %.3f amplitude %.3f peak %.0f s (%.2f h) noise %.4f' % (node, mean, amp, peak, peak / 3600, sd))
    assert abs(mean - 12) <= 0.31, mean
    assert abs(amp - 6) < 0.05, amp
    assert abs(peak - 15 * 3600) < 300, peak
    assert abs(sd / 0.05 - 1) < 0.25, sd
" "$tmp/w.dec"
tap_check "--json: the model followed the weather (24 state changes: the start, then hourly)" "$PY" -c "
import json, sys
j = json.load(open(sys.argv[1]))
assert j['state_changes'] == 24, j['state_changes']
" "$tmp/w.json"

# plain temperature lines: the nodes measure the members (S1, S3 deck; S2 pier)
cat >"$tmp/t.scn" <<'SCN'
temperature deck=18 pier=12
run 60 s
SCN
"$SIM" run --scenario "$tmp/t.scn" --candump "$tmp/t.log" --quiet 2>"$tmp/err"
"$DEC" --decode-log "$tmp/t.log" >"$tmp/t.dec" 2>>"$tmp/err"
tap_check "temperature lines: S1, S3 read the deck, S2 the pier" "$PY" -c "
import re, sys
t = {1: [], 2: [], 3: []}
for l in open(sys.argv[1]):
    m = re.match(r'status node=(\d) counter=\d+ temp_centi=(-?\d+)', l)
    if m:
        t[int(m.group(1))].append(int(m.group(2)) / 100.0)
want = {1: 18, 2: 12, 3: 18}
for node, v in t.items():
    assert len(v) == 60, len(v)
    m = sum(v) / len(v)
    assert abs(m - want[node]) < 0.31 + 0.03, (node, m)
" "$tmp/t.dec"

# bad input: file, line and key
printf 'seed 1\nweather mean=10 amplitude=-3\nrun 1 h\n' >"$tmp/bad.scn"
"$SIM" run --scenario "$tmp/bad.scn" --csv /dev/null 2>"$tmp/err"
rc=$?
[ "$rc" -eq 64 ] && grep -q "bad.scn: line 2: weather: amplitude '-3': deg C, 0 .. 50" "$tmp/err" &&
    tap_ok "a bad weather line: exit 64, file, line and key" ||
    tap_fail "a bad weather line: exit 64, file, line and key" "rc $rc: $(cat "$tmp/err")"
"$SIM" run --weather "mean=10 sunny=1" --csv /dev/null 2>"$tmp/err"
rc=$?
[ "$rc" -eq 64 ] && grep -q "\-\-weather 'mean=10 sunny=1': weather: unknown key 'sunny'" "$tmp/err" &&
    tap_ok "--weather with an unknown key: exit 64 and the key" ||
    tap_fail "--weather with an unknown key: exit 64 and the key" "rc $rc: $(cat "$tmp/err")"

# a weather that leaves the model's range: the line, the temperatures, exit 1
printf 'weather mean=95 amplitude=8 peak=00:00 every=10s\nrun 1 h\n' >"$tmp/hot.scn"
"$SIM" run --scenario "$tmp/hot.scn" --method modal --csv /dev/null --quiet 2>"$tmp/err"
rc=$?
[ "$rc" -eq 1 ] && grep -q "scenario line 2: state (scour 0 m; deck 102.86, .*rejected by the model (temperatures -60 .. 100 deg C)" "$tmp/err" &&
    tap_ok "a weather beyond 100 deg C: exit 1, the line and the temperatures" ||
    tap_fail "a weather beyond 100 deg C: exit 1, the line and the temperatures" "rc $rc: $(cat "$tmp/err")"

# the shipped weather scenario parses and starts (stopped by SIGTERM after 2 s: exit 143)
timeout --preserve-status -s TERM 2 "$SIM" run --scenario "$SCOURWATCH_TOP/sim/scenarios/weather-flood.scn" \
    --method modal --csv /dev/null --quiet 2>"$tmp/err"
rc=$?
[ "$rc" -eq 143 ] && tap_ok "sim/scenarios/weather-flood.scn parses and runs" ||
    tap_fail "sim/scenarios/weather-flood.scn parses and runs" "rc $rc: $(cat "$tmp/err")"
tap_done
