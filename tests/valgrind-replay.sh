#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# valgrind's memcheck on the end-to-end replay (issue 6): scourd reads a candump log of a known
# tone (tests/lib/tonelog.py: 5 windows, scour in the last two) and publishes to a real mosquitto;
# then scour-analyze --candump runs the same log. Both must finish with no memcheck error and no
# leak ("definitely" or "indirectly lost": 0 bytes). Run by .ci/run on the plain build (valgrind
# and the sanitizer builds do not mix). Prints TAP.
source "$(dirname "$0")/lib/tap.sh"
source "$(dirname "$0")/lib/daemon.sh"
T=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$T"' EXIT
/usr/bin/python3 "$SCOURWATCH_TOP/tests/lib/tonelog.py" "$T/tone.log" 1500 --change-at 900 \
    --f-factor 0.97 --msr-factor 0.9 --bad-lines 2
mqtt_start "$T/broker"
tone_conf "$T/s.conf" "$T/state"
VG=(valgrind --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect
    --show-leak-kinds=definite,indirect)
mqtt_sub "$T/sub.txt"
"${VG[@]}" --log-file="$T/vg-scourd.txt" "$BIN/scourd" -c "$T/s.conf" --replay "$T/tone.log" \
    --exit-on-eof 2>"$T/scourd.txt"
rc=$?
sub_stop "$T/sub.txt" "status offline"
grep -E "ERROR SUMMARY|definitely lost|indirectly lost" "$T/vg-scourd.txt" | sed 's/^==[0-9]*== /# scourd: /'
tap_check "scourd under memcheck: exit 0, no error, no leak" test $rc -eq 0
tap_check "scourd under memcheck still delivered the 5 windows and the scour alert" \
    /usr/bin/python3 "$SCOURWATCH_TOP/tests/lib/mqtt_check.py" "$T/sub.txt" --windows 5 \
    --raise-clear raised:scour
"${VG[@]}" --log-file="$T/vg-sa.txt" "$BIN/scour-analyze" --candump "$T/tone.log" -c "$T/s.conf" \
    --json >"$T/sa.jsonl" 2>"$T/sa.txt"
rc=$?
grep -E "ERROR SUMMARY|definitely lost|indirectly lost" "$T/vg-sa.txt" | sed 's/^==[0-9]*== /# scour-analyze: /'
tap_check "scour-analyze --candump under memcheck: exit 0, no error, no leak" test $rc -eq 0
mqtt_stop
tap_done
