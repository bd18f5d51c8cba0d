#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# scourd end to end through the replay driver with a real mosquitto on loopback: publication,
# broker outage, SIGKILL and restart, sd_notify, SIGHUP, SIGTERM, bad config and bad input.
# The input is a candump log of a known tone written by tests/lib/tonelog.py (an independent
# generator): 5 windows of 300 s, the last two with f -3 % and MSR -10 % (scour by Table 8).
source "$(dirname "$0")/../lib/itest.sh"
source "$(dirname "$0")/../lib/daemon.sh"

tap_check "--version" bash -c "'$SCOURD' --version | grep -q '^scourd '"
tap_check "--check-config etc/scourd.conf prints the effective config" \
    bash -c "'$SCOURD' --check-config '$SCOURWATCH_TOP/etc/scourd.conf' | grep -q '^segments_per_window = 10$'"
printf '[analysis]\nband_high_hz = 80\n' >"$T/bad.conf"
out=$("$SCOURD" --check-config "$T/bad.conf" 2>&1); rc=$?
if [ $rc -ne 0 ] && echo "$out" | grep -q "bad.conf:2: \[analysis\] band_high_hz"; then
    tap_ok "a bad config exits non-zero naming file, line and key"
else tap_fail "a bad config exits non-zero naming file, line and key" "rc=$rc $out"; fi

$PY "$LIB/tonelog.py" "$T/tone.log" 1500 --change-at 900 --f-factor 0.97 --msr-factor 0.9 \
    --bad-lines 3
mqtt_start "$T/broker"
tone_conf "$T/s.conf" "$T/state1"

# 1. one run: every window once, in order, with the documented fields; the scour alert
replay_sub "$T/sub1.txt" "$T/s.conf" "$T/tone.log" "$T/log1.txt"
rc=$?
tap_check "replay run exits 0" test $rc -eq 0
tap_check "windows: baseline x2, normal, scour x2; alert raised then updated; online, offline" \
    $PY "$LIB/mqtt_check.py" "$T/sub1.txt" --windows 5 \
    --classes baseline,baseline,normal,scour,scour --alerts raised:scour,updated:scour \
    --status online,offline
tap_check "bad log lines are counted and skipped (3)" grep -q "3 bad lines skipped" "$T/log1.txt"
tap_check "history has one line per window" test "$(wc -l <"$T/state1/history.jsonl")" -eq 5
tap_check "log lines in a file name their level (crit: the scour alert)" grep -q '^scourd: crit: alert 1 raised: Scour suspected' "$T/log1.txt"

# 2. the broker is down during the whole run: everything waits in the outbox and goes out, in
# order, when the daemon runs again with the broker back
mqtt_stop
tone_conf "$T/s2.conf" "$T/state2"
"$SCOURD" -c "$T/s2.conf" --replay "$T/tone.log" --exit-on-eof --drain-timeout 1 2>"$T/log2.txt"
tap_check "broker down: results kept in the outbox" grep -q "still in the outbox" "$T/log2.txt"
mqtt_start "$T/broker"
rm -f "$T/sub2.txt"; mqtt_sub "$T/sub2.txt"
"$SCOURD" -c "$T/s2.conf" --replay /dev/null --exit-on-eof 2>>"$T/log2.txt"
sub_stop "$T/sub2.txt" "status offline"
tap_check "broker back: all 5 windows delivered in order, no loss" \
    $PY "$LIB/mqtt_check.py" "$T/sub2.txt" --windows 5 --classes baseline,baseline,normal,scour,scour

# 3. broker stopped and restarted mid-run (paced replay, 1500 s at 300x = 5 s)
tone_conf "$T/s3.conf" "$T/state3"
rm -f "$T/sub3.txt"; mqtt_sub "$T/sub3.txt"
"$SCOURD" -c "$T/s3.conf" --replay "$T/tone.log" --speed 300 --exit-on-eof --drain-timeout 20 \
    2>"$T/log3.txt" &
D=$!
sleep 1.5; mqtt_stop; sleep 2; mqtt_start "$T/broker"
wait $D; rc=$?
sub_stop "$T/sub3.txt" "status offline"
tap_check "broker restart mid-run: daemon exits 0" test $rc -eq 0
tap_check "broker restart mid-run: every window arrives once, in order" \
    $PY "$LIB/mqtt_check.py" "$T/sub3.txt" --windows 5

# 4. SIGKILL mid-run, then restart on the same log: the baseline is kept, the outbox delivered,
# no window decided twice
tone_conf "$T/s4.conf" "$T/state4"
rm -f "$T/sub4.txt"; mqtt_sub "$T/sub4.txt"
"$SCOURD" -c "$T/s4.conf" --replay "$T/tone.log" --speed 300 2>"$T/log4.txt" &
D=$!
wait_for grep -q "window 3:" "$T/log4.txt"
kill -KILL $D; wait $D 2>/dev/null
"$SCOURD" -c "$T/s4.conf" --replay "$T/tone.log" --exit-on-eof 2>"$T/log4b.txt"
sub_stop "$T/sub4.txt" "status offline"
tap_check "after SIGKILL the baseline is restored" grep -q "state: restored (last window [3-5], baseline complete)" "$T/log4b.txt"
tap_check "after SIGKILL: 5 windows in all, in order, none twice" \
    $PY "$LIB/mqtt_check.py" "$T/sub4.txt" --windows 5 --classes baseline,baseline,normal,scour,scour

# 5. sd_notify: READY, STATUS and WATCHDOG on a test NOTIFY_SOCKET
tone_conf "$T/s5.conf" "$T/state5"
$PY - "$T/notify.sock" "$T/notify.txt" <<'PYEOF' &
import socket, sys, time
s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
s.bind(sys.argv[1]); s.settimeout(30)
with open(sys.argv[2], "w") as f:
    t = time.time()
    while time.time() - t < 30:
        try:
            m = s.recv(4096).decode()
        except socket.timeout:
            break
        f.write(m.replace("\n", "|") + "\n"); f.flush()
        if "STOPPING=1" in m:
            break
PYEOF
N=$!
wait_for test -S "$T/notify.sock"
NOTIFY_SOCKET=$T/notify.sock WATCHDOG_USEC=600000 "$SCOURD" -c "$T/s5.conf" \
    --replay "$T/tone.log" --speed 500 2>"$T/log5.txt" &
D=$!
wait_for grep -q "window 5:" "$T/log5.txt"
sleep 0.5
kill -TERM $D; wait $D; rc=$?
wait $N 2>/dev/null
tap_check "sd_notify READY=1" grep -q "READY=1" "$T/notify.txt"
tap_check "sd_notify STATUS= with the latest window" grep -q "STATUS=window 5: scour" "$T/notify.txt"
tap_check "sd_notify WATCHDOG=1 while samples arrive" grep -q "WATCHDOG=1" "$T/notify.txt"
tap_check "SIGTERM: exit status 0" test $rc -eq 0

# 6. SIGHUP with a changed threshold takes effect: MSR changes must now exceed 50 %, so the
# scour windows become indeterminate (only f significant); [compensation] training_h 48 -> 1
# (a live key) restarts the model's training: logged, and the windows after the reload train
# towards 12 windows (1 h of 300 s windows) from 1 again, where 1 and 2 trained towards 576
tone_conf "$T/s6.conf" "$T/state6"
rm -f "$T/sub6.txt"; mqtt_sub "$T/sub6.txt"
"$SCOURD" -c "$T/s6.conf" --replay "$T/tone.log" --speed 200 --exit-on-eof 2>"$T/log6.txt" &
D=$!
wait_for grep -q "window 2:" "$T/log6.txt"
# two live keys (applied) and one restart-only key (logged, not applied)
tone_conf "$T/s6.conf" "$T/state6" "min_rel_change_msr = 0.5" "[can]" "rcvbuf_bytes = 4096" \
    "[compensation]" "training_h = 1"
kill -HUP $D
wait $D; rc=$?
sub_stop "$T/sub6.txt" "status offline"
tap_check "SIGHUP: each changed key logged, 3 in all" grep -q "reload: .*s6.conf: 3 key(s) changed" "$T/log6.txt"
tap_check "SIGHUP: a live key is logged as applied" \
    grep -qx "scourd: notice: reload: \[decision\] min_rel_change_msr: 0.015 -> 0.5" "$T/log6.txt"
tap_check "SIGHUP: a restart-only key is logged as not applied" \
    grep -q "reload: \[can\] rcvbuf_bytes: 2097152 -> 4096 needs a restart; still running with 2097152" "$T/log6.txt"
tap_check "SIGHUP: the new threshold decides windows 4 and 5 (indeterminate, not scour)" \
    $PY "$LIB/mqtt_check.py" "$T/sub6.txt" --windows 5 \
    --classes baseline,baseline,normal,indeterminate,indeterminate
tap_check "SIGHUP: training_h logged as applied, and that the model's training restarts" \
    bash -c "grep -qx 'scourd: notice: reload: \[compensation\] training_h: 48 -> 1' '$T/log6.txt' &&
        grep -q 'reload: compensation (auto): the model.s training restarts: 12 windows (1 h) from the next one; until then the verdicts are uncompensated' '$T/log6.txt'"
tap_check "SIGHUP: the windows after it train from 1 towards 12, those before towards 576" \
    $PY - "$T/sub6.txt" <<'PY'
import json, sys
w = {}
for line in open(sys.argv[1]):
    topic, _, p = line.rstrip("\n").partition(" ")
    if topic.endswith("/window"):
        o = json.loads(p)
        w.setdefault(o["seq"], o["compensation"])
c = [(w[s]["status"], w[s]["training_windows"], w[s]["training_needed"]) for s in sorted(w)]
print(c)
assert sorted(w) == [1, 2, 3, 4, 5], sorted(w)
assert c[0] == ("training", 1, 576) and c[1] == ("training", 2, 576), c
# the reload lands after window 2 (and before window 4: the classes above); window 3 is either
first = 3 if c[2][2] == 12 else 4
assert all(x[0] == "training" and x[2] == 12 and x[1] == s - first + 1
           for s, x in zip(range(first, 6), c[first - 1:])), (first, c)
assert first == 3 or c[2] == ("training", 3, 576), c
PY

# 7. SIGTERM publishes offline (status sequence online, offline) and exits 0
tone_conf "$T/s7.conf" "$T/state7"
rm -f "$T/sub7.txt"
mqtt_sub "$T/sub7.txt"
"$SCOURD" -c "$T/s7.conf" --replay "$T/tone.log" --speed 1 2>"$T/log7.txt" &
D=$!
wait_for grep -q "mqtt: connected" "$T/log7.txt"
kill -TERM $D; wait $D; rc=$?
sub_stop "$T/sub7.txt" "status offline"
tap_check "SIGTERM: 'offline' published by the daemon itself, exit 0" \
    bash -c "test $rc -eq 0 && grep '/status ' '$T/sub7.txt' | tail -n 1 | grep -q 'status offline'"

# 8. a node that stops sending: its windows are invalid, health says silent, no verdict
$PY "$LIB/tonelog.py" "$T/stop.log" 1500 --stop-node 1 --stop-at 650
tone_conf "$T/s8.conf" "$T/state8"
rm -f "$T/sub8.txt"
replay_sub "$T/sub8.txt" "$T/s8.conf" "$T/stop.log" "$T/log8.txt"
tap_check "node silent: windows after it are invalid (no verdict)" \
    $PY "$LIB/mqtt_check.py" "$T/sub8.txt" --windows 5 --classes baseline,baseline,invalid,invalid,invalid
tap_check "node silent: health reports it" grep -q '"node":1,"state":"silent"' "$T/sub8.txt"
mqtt_stop
tap_done
