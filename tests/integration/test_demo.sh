#!/usr/bin/env bash
# make demo's script, as CI runs it (issue 7): it must finish, show the alerts of the standard
# scenario in the order the scenario makes them (scour raised, warming raised and cleared, scour
# cleared and refilling raised by the same window: test_e2e_replay.sh), and leave a valid PNG of the expected size (1200 x 800). It must also clean up:
# no broker or daemon left running, no temporary directory left behind.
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
tap_check "alerts in scenario order: scour, warming raised; warming cleared; scour cleared; refilling raised" \
    test "$seq" = "RAISED:scour: RAISED:warming: CLEARED:warming: CLEARED:scour: RAISED:refilling: "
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
tap_check "finished in under 2 minutes" test "$dt" -lt 120
tap_done
