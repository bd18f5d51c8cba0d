#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# make demo's script, as CI runs it (issue 7): it must finish, show the alerts of the standard
# scenario in the order the scenario makes them (scour raised, warming raised and cleared, scour
# cleared and refilling raised by the same window: test_e2e_replay.sh), and leave a valid PNG
# of the expected size (1200 x 800). It must also clean up: no broker or daemon left running,
# no temporary directory left behind.
# The weather scenario (issue 11), against its truth as sim/scenarios/weather-flood.scn states it
# (tests/demo/scenario.py reads the depth's steps from it; the window length from the messages):
# all its windows arrive; the compensation is trained before the flood (the last window before
# it is compensated); no scour alert is raised by a window that ends before the flood begins;
# one is raised at most 3 windows after the first window wholly at 1 m or more (the
# compensation study, scourd(8), caught 1.0 m within 2 windows in 98-99 % of runs; one more as
# the margin of a single run), and it is still active at the end (no scour clear after it, the
# retained active set names it). The whole demo, both scenarios, in under 2 minutes.
source "$(dirname "$0")/../lib/tap.sh"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
t0=$(date +%s)
BUILD=$BUILD bash "$SCOURWATCH_TOP/tests/demo/demo.sh" >"$out" 2>&1
rc=$?
dt=$(($(date +%s) - t0))
tap_check "demo.sh exits 0 (in ${dt} s)" test $rc -eq 0
seq=$(grep -o 'ALERT \(RAISED\|CLEARED\) #[0-9]* \[[a-z]*\] [a-z]*:' "$out" | awk '{print $2 ":" $5}' | tr '\n' ' ')
echo "# alerts shown: $seq"
# the scour alert is held while f or the MSR is still down: refilling comes before its clear
tap_check "alerts in scenario order: scour, warming raised; warming cleared; refilling raised; scour cleared" \
    test "$seq" = "RAISED:scour: RAISED:warming: CLEARED:warming: RAISED:refilling: CLEARED:scour: "
tap_check "one line per window (22) from the subscriber" \
    test "$(grep -cE '^[0-9]+ +20[0-9-]+ ' "$out")" -eq 22
png=$SCOURWATCH_TOP/$BUILD/demo/scourwatch-demo.png
case $BUILD in /*) png=$BUILD/demo/scourwatch-demo.png ;; esac
tap_check "the plot is a 1200 x 800 PNG" bash -c "file '$png' | grep -q 'PNG image data, 1200 x 800'"
work=$(sed -n 's/^  work    \(.*\) (removed at the end)$/\1/p' "$out")
if [ -n "$work" ] && ! pgrep -f "$work/" >/dev/null; then
    tap_ok "no scourd, broker or subscriber of the demo left running"
else tap_fail "no scourd, broker or subscriber of the demo left running" "$(pgrep -af "$work/")"; fi
tap_check "its work directory ($work) is removed" bash -c "test -n '$work' && ! test -e '$work'"

msgs=$SCOURWATCH_TOP/$BUILD/demo/messages-weather.txt
case $BUILD in /*) msgs=$BUILD/demo/messages-weather.txt ;; esac
weather_truth() { # the checks above, one line each; exit 1 at the first that fails
    /usr/bin/python3 - "$msgs" "$SCOURWATCH_TOP/sim/scenarios/weather-flood.scn" <<'PY'
import json, sys
sys.path.insert(0, sys.argv[2].rsplit("/sim/", 1)[0] + "/tests/demo")
import scenario
from format import utc_s
steps, end = scenario.timeline(sys.argv[2])
flood, one_m = scenario.first_at(steps, 0.5), scenario.first_at(steps, 1.0)
wins, alerts, active = {}, [], None
for line in open(sys.argv[1]):
    topic, _, payload = line.rstrip("\n").partition(" ")
    kind = topic.rsplit("/", 1)[-1]
    if not payload.startswith("{"):
        continue
    d = json.loads(payload)
    if kind == "window" and d["complete"]:
        wins[d["seq"]] = d
    elif kind == "alert" and d["event"] in ("raised", "cleared"):
        alerts.append(d)
    elif kind == "alerts":
        active = [a["class"] for a in d["active"]]
t0 = utc_s(wins[1]["start_utc"])
win_s = utc_s(wins[1]["end_utc"]) - t0
t_end = lambda seq: utc_s(wins[seq]["end_utc"]) - t0
n = round(end / win_s)
print("%d windows of %.0f s; flood from %.0f s, 1 m from %.0f s" % (len(wins), win_s, flood, one_m))
ok = len(wins) == n
print("all %d windows: %s" % (n, ok))
last_before = max(s for s in wins if t_end(s) <= flood)
st = (wins[last_before].get("compensation") or {}).get("status")
print("window %d (the last before the flood): compensation %s" % (last_before, st))
ok &= st == "compensated"
scour = [a for a in alerts if a["class"] == "scour"]
early = [a["seq"] for a in scour if a["event"] == "raised" and t_end(a["seq"]) <= flood]
print("scour raised before the flood: %s" % (early or "none"))
ok &= not early
first_whole = min(s for s in wins if t_end(s) - win_s >= one_m)
raised = [a["seq"] for a in scour if a["event"] == "raised" and t_end(a["seq"]) > flood]
print("scour raised at window %s; first window wholly at 1 m: %d (limit %d)" % (
    raised[:1] or "none", first_whole, first_whole + 3))
ok &= bool(raised) and raised[0] <= first_whole + 3
cleared = [a["seq"] for a in scour if a["event"] == "cleared" and raised and a["seq"] > raised[0]]
print("scour cleared after: %s; active at the end: %s" % (cleared or "never", active))
ok &= not cleared and active is not None and "scour" in active
sys.exit(0 if ok else 1)
PY
}
tap_check "weather scenario: every window, trained before the flood, scour alert in time, kept" \
    weather_truth
echo "# $(weather_truth 2>&1 | tr '\n' ';')"
wpng=${msgs%/*}/scourwatch-demo-weather.png
tap_check "the weather plot is a 1200 x 800 PNG" \
    bash -c "file '$wpng' | grep -q 'PNG image data, 1200 x 800'"
tap_check "the weather summary names the alerts active at the end" \
    grep -q '^Active at the end: .*scour #' "$out"
tap_check "finished in under 2 minutes" test "$dt" -lt 120
tap_done
