#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# Soak of the whole daemon (issue 14): HOURS simulated hours of bridge-sim frames piped into
# `scourd --replay - --speed SPEED` (a pipe, as from a live recorder), publishing to a real
# mosquitto that is stopped and restarted every RESTART_S seconds, with a SIGHUP every HUP_S
# seconds that changes a live key. Every second the daemon's resident memory (VmRSS) and open
# file descriptors are sampled from /proc. Printed: the samples over time, and the ratios of the
# last quarter's mean to the baseline, the mean of the second quarter (after the start-up's
# allocations; measured in the same run):
# memory and fds flat means a ratio of 1.00; also the windows produced against the windows the
# log holds (nothing lost through the outages: every window delivered once after de-duplication
# by msg_id). Defaults: HOURS=6 at SPEED=100 (about 3.6 min), RESTART_S=40, HUP_S=25.
set -u
source "$(dirname "$0")/../lib/itest.sh"
source "$(dirname "$0")/../lib/daemon.sh"
top=$SCOURWATCH_TOP bin=$BIN
HOURS=${HOURS:-6}
SPEED=${SPEED:-100}
RESTART_S=${RESTART_S:-40}
HUP_S=${HUP_S:-25}
secs=$((HOURS * 3600))
windows=$((secs / 1000))

MQTT_PORT= # mqtt_start picks a free port, kept for the restarts
mqtt_start "$T/broker"
tone_conf "$T/c.conf" "$T/state"
sed -i '/^\[analysis\]/,/^\[mqtt\]/{/^\[mqtt\]/!d}' "$T/c.conf" # shipped analysis/decision
printf '[decision]\nalpha = 0.01\n' >>"$T/c.conf"                  # the key SIGHUP toggles
mqtt_sub "$T/sub.txt"

"$bin/bridge-sim" run --duration "$secs" --method modal --snr 20 --candump - --quiet 2>/dev/null |
    "$bin/scourd" -c "$T/c.conf" --replay - --speed "$SPEED" --exit-on-eof --state-dir "$T/state" \
        2>"$T/scourd.log" &
pid=$! # the pipeline's last command: scourd
echo "soak: $HOURS h simulated at ${SPEED}x ($windows windows), broker restart every ${RESTART_S} s," \
    "SIGHUP every ${HUP_S} s"
printf '%6s %10s %5s %8s %s\n' "t (s)" "RSS (KiB)" "fds" "windows" "event"
t=0 restarts=0 hups=0 alpha=0.01
: >"$T/samples"
while kill -0 "$pid" 2>/dev/null; do
    rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null) || break
    fds=$(ls "/proc/$pid/fd" 2>/dev/null | wc -l)
    n=$(grep -c '/window ' "$T/sub.txt" 2>/dev/null)
    ev=""
    if [ $t -gt 0 ] && [ $((t % RESTART_S)) -eq 0 ]; then
        mqtt_stop
        sleep 2
        mqtt_start "$T/broker"
        restarts=$((restarts + 1)) ev="broker restarted"
    fi
    if [ $t -gt 0 ] && [ $((t % HUP_S)) -eq 0 ]; then
        alpha=$([ "$alpha" = 0.01 ] && echo 0.011 || echo 0.01)
        sed -i "s/^alpha = .*/alpha = $alpha/" "$T/c.conf"
        kill -HUP "$pid" 2>/dev/null
        hups=$((hups + 1)) ev="$ev${ev:+, }SIGHUP"
    fi
    [ -n "$rss" ] && echo "$t $rss $fds" >>"$T/samples"
    [ $((t % 10)) -eq 0 ] || [ -n "$ev" ] && printf '%6d %10s %5s %8s %s\n' "$t" "$rss" "$fds" "$n" "$ev"
    sleep 1
    t=$((t + 1))
done
wait "$pid"
sub_stop "$T/sub.txt" "status offline"
mqtt_stop
# de-duplicated by msg_id, as the README tells consumers to; seqs checked complete
uniq=$(grep '/window ' "$T/sub.txt" | grep -o '"msg_id":[0-9]*' | sort -u | wc -l)
seqs=$(grep '/window ' "$T/sub.txt" | grep -o '"seq":[0-9]*' | sort -u | wc -l)
dups=$(($(grep -c '/window ' "$T/sub.txt") - uniq))
[ "$seqs" = "$uniq" ] || echo "WARNING: $uniq msg_ids but $seqs seqs"
awk -v w="$windows" -v u="$uniq" -v d="$dups" -v r="$restarts" -v h="$hups" '
    { t[NR] = $1; m[NR] = $2; f[NR] = $3 }
    END {
        if (NR < 8) { print "too few samples"; exit 1 }
        q = int(NR / 4)
        for (i = q + 1; i <= 2 * q; i++) { m0 += m[i]; f0 += f[i] }
        for (i = NR - q + 1; i <= NR; i++) { m1 += m[i]; f1 += f[i] }
        for (i = 1; i <= NR; i++) { if (m[i] > mx) mx = m[i]; if (f[i] > fx) fx = f[i] }
        printf "memory: second quarter %.0f KiB, last quarter %.0f KiB, ratio %.2f; peak %.0f KiB\n",
            m0 / q, m1 / q, (m1 / q) / (m0 / q), mx
        printf "fds: second quarter %.1f, last quarter %.1f, ratio %.2f; most %d\n",
            f0 / q, f1 / q, (f1 / q) / (f0 / q), fx
        printf "windows delivered: %d of %d (%d duplicates dropped by msg_id); %d broker restarts, %d SIGHUPs\n",
            u, w, d, r, h
    }' "$T/samples"
grep -c 'reload: .* key(s) changed' "$T/scourd.log" | sed 's/^/reloads logged: /'
