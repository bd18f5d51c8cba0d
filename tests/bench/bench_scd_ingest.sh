#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# Replay ingest of the daemon's pipeline (issue 5): decode, align, segment, analyse, decide.
# A bridge-sim log of HOURS hours (3 nodes at 100 Hz, SNR 20, classic CAN: 150 sample frames/s
# plus 3 status frames/s) goes through
#   - scour-analyze --candump (the pipeline without the network), and
#   - scourd --replay --exit-on-eof publishing to a real mosquitto (the whole daemon),
# each timed with GNU time (CPU s, peak RSS). Baseline in the same run: a plain-Python parse of
# the same log (tests/bench/scd_ingest_baseline.py: split, unhex, unpack; no analysis).
# Targets: >= 200 000 frames/s on one core; peak memory <= 20 MiB. Also printed: CPU seconds per
# simulated hour at the design rate, analysis time per window, the longest event-loop dispatch.
set -u
source "$(dirname "$0")/../lib/itest.sh"
source "$(dirname "$0")/../lib/daemon.sh"
top=$SCOURWATCH_TOP bin=$BIN
HOURS=${HOURS:-2}
secs=$((HOURS * 3600))
"$bin/bridge-sim" run --duration "$secs" --method modal --modal-load equivalent --snr 20 \
    --candump "$T/log" 2>/dev/null ||
    "$bin/bridge-sim" run --duration "$secs" --method modal --snr 20 --candump "$T/log" 2>/dev/null
frames=$(wc -l <"$T/log")
windows=$((secs / 1000))
echo "log: $HOURS h simulated, $frames frames, $windows windows"

/usr/bin/time -f "%U %S %M %e" -o "$T/t1" "$bin/scour-analyze" --candump "$T/log" >/dev/null 2>&1
read -r u1 s1 m1 e1 <"$T/t1"
calc() { awk "BEGIN { printf \"%.6f\", $1 }"; }
cpu1=$(calc "$u1 + $s1")

MQTT_PORT= # mqtt_start picks a free port
mqtt_start "$T/broker"
tone_conf "$T/c.conf" "$T/state"
sed -i '/^\[analysis\]/,/^\[mqtt\]/{/^\[mqtt\]/!d}' "$T/c.conf" # shipped analysis/decision
mqtt_sub "$T/sub.txt"
/usr/bin/time -f "%U %S %M %e" -o "$T/t2" "$bin/scourd" -c "$T/c.conf" --replay "$T/log" \
    --exit-on-eof 2>"$T/scourd.log"
read -r u2 s2 m2 e2 <"$T/t2"
cpu2=$(calc "$u2 + $s2")
sub_stop "$T/sub.txt" "status offline"
mqtt_stop
maxdisp=$(grep -o '"loop_max_dispatch_ms":[0-9.]*' "$T/sub.txt" | tail -1 | cut -d: -f2)

read -r pyn pycpu < <(/usr/bin/python3 "$top/tests/bench/scd_ingest_baseline.py" "$T/log")

fps1=$(calc "$frames / $cpu1")
fps2=$(calc "$frames / $cpu2")
fpspy=$(calc "$pyn / $pycpu")
printf 'scour-analyze --candump: %6.2f s CPU (%6.2f wall), %8.0f frames/s, peak %5.1f MiB\n' \
    "$cpu1" "$e1" "$fps1" "$(calc "$m1 / 1024")"
printf 'scourd --replay (MQTT):  %6.2f s CPU (%6.2f wall), %8.0f frames/s, peak %5.1f MiB\n' \
    "$cpu2" "$e2" "$fps2" "$(calc "$m2 / 1024")"
printf 'python parse baseline:   %6.2f s CPU, %8.0f frames/s\n' "$pycpu" "$fpspy"
printf 'ratio scourd / python parse: %.1fx; target 200000 frames/s: %s\n' \
    "$(calc "$fps2 / $fpspy")" "$( (($(printf '%.0f' "$fps2") >= 200000)) && echo met || echo MISSED)"
printf 'CPU per simulated hour (scourd, 3 nodes at 100 Hz): %.2f s; per window: %.1f ms\n' \
    "$(calc "$cpu2 / $HOURS")" "$(calc "$cpu2 * 1000 / $windows")"
printf 'peak memory target 20 MiB: %s; longest event-loop dispatch: %s ms (a replay batch\n' \
    "$( ((m2 <= 20480)) && echo met || echo MISSED)" "${maxdisp:-?}"
echo "  of up to 16 x 1024 frames with the segment analyses it completes; live CAN batches are 64)"
