#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# Outages are states, not crashes (issue 13, item 2).
#  - A bus that goes silent for longer than stall_timeout_s is reported (one journal warning,
#    STATUS=, health "bus":"silent") while WATCHDOG=1 keeps coming: for several watchdog periods
#    of silence no gap between two pings reaches WATCHDOG_USEC (systemd would kill on one).
#  - A loop that does not run (SIGSTOP, for two watchdog periods) sends no WATCHDOG=1 at all, so
#    systemd would fire; after SIGCONT the hold-up is logged and the pings resume.
#  - The first sample after the silence ends it: one notice, STATUS= as before, health again.
#  - Exit status: configuration errors 78 (EX_CONFIG), usage errors 64 (EX_USAGE), and the
#    units do not restart on either (RestartPreventExitStatus=).
# The silent bus is a replay from a fifo that the test keeps open without writing (this host has
# no CAN in its kernel; tests/integration/test_vcan_scourd.sh runs the SocketCAN path in qemu).
# No systemd runs as PID 1 here, so the kill itself is not observed: the test reads the sd_notify
# datagrams on its own NOTIFY_SOCKET, with receive times, as systemd would.
source "$(dirname "$0")/../lib/itest.sh"
source "$(dirname "$0")/../lib/daemon.sh"
WD_S=2 # WATCHDOG_USEC, s

# ---- exit status --------------------------------------------------------------------------------
printf '[analysis]\nband_high_hz = 80\n' >"$T/bad.conf"
exit_is() { # WANT CMD...: the command's exit status is WANT
    local want=$1 rc
    shift
    "$@" >/dev/null 2>&1 </dev/null
    rc=$?
    [ "$rc" -eq "$want" ] || { echo "exit status $rc, want $want"; return 1; }
}
tap_check "bad option: exit 64 (EX_USAGE)" exit_is 64 "$SCOURD" --no-such-option
tap_check "bad --speed value: exit 64" exit_is 64 "$SCOURD" --speed fast --replay /dev/null
# numbers as drivers/drv_text.h reads them: decimal only, finite, the whole text
for v in 0x10 inf " 1" 1,5; do
    tap_check "--speed '$v': exit 64" exit_is 64 "$SCOURD" --speed="$v" --replay /dev/null
done
tap_check "--drain-timeout nan: exit 64" exit_is 64 "$SCOURD" --drain-timeout nan --replay /dev/null
tap_check "unexpected argument: exit 64" exit_is 64 "$SCOURD" stray
tap_check "--check-config of a bad file: exit 78 (EX_CONFIG)" exit_is 78 "$SCOURD" --check-config "$T/bad.conf"
tap_check "-c with a bad file: exit 78" exit_is 78 "$SCOURD" -c "$T/bad.conf" --replay /dev/null
tap_check "-c with a missing file: exit 78" exit_is 78 "$SCOURD" -c "$T/none.conf" --replay /dev/null
for u in scourd.service scourd@.service; do
    tap_check "$u: no restart on exit 64 or 78 (RestartPreventExitStatus=)" \
        grep -qxE 'RestartPreventExitStatus=(64 78|78 64)' "$SCOURWATCH_TOP/systemd/$u"
done

# ---- a silent bus, then a loop that does not run -------------------------------------------------
$PY "$LIB/tonelog.py" "$T/tone.log" 40
# the first 20 s at once, the rest after the silence
awk -F'[()]' '$2 < 1700000020' "$T/tone.log" >"$T/partA"
awk -F'[()]' '$2 >= 1700000020' "$T/tone.log" >"$T/partB"
mqtt_start "$T/broker"
tone_conf "$T/w.conf" "$T/st"
printf '[can]\nstall_timeout_s = 1\n' >>"$T/w.conf"
# sd_notify reader: one line per datagram, "MONOTONIC_S MESSAGE" ('|' for newlines)
$PY - "$T/notify.sock" "$T/notify.txt" <<'PYEOF' &
import socket, sys, time
s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
s.bind(sys.argv[1]); s.settimeout(60)
with open(sys.argv[2], "w") as f:
    while True:
        try:
            m = s.recv(4096).decode()
        except socket.timeout:
            break
        f.write("%.3f %s\n" % (time.monotonic(), m.replace("\n", "|"))); f.flush()
        if "STOPPING=1" in m or m == "MARK=end":
            break
PYEOF
N=$!
wait_for test -S "$T/notify.sock"
mark() { # a datagram of the test's own, ordered with the daemon's
    $PY -c 'import socket, sys; socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM).sendto(sys.argv[2].encode(), sys.argv[1])' \
        "$T/notify.sock" "MARK=$1"
}
mqtt_sub "$T/sub.txt"
mkfifo "$T/in"
exec 3<>"$T/in" # the writer end stays open: the input is silent, not ended
NOTIFY_SOCKET=$T/notify.sock WATCHDOG_USEC=$((WD_S * 1000000)) "$SCOURD" -c "$T/w.conf" \
    --replay - --exit-on-eof --drain-timeout 10 <"$T/in" 3>&- 2>"$T/log.txt" &
D=$!
timeout 20 cat "$T/partA" >&3 # (bounded: a daemon that died reads nothing)
wait_for grep -q "STATUS=bus silent" "$T/notify.txt"
sleep $((3 * WD_S)) # silent for three watchdog periods
kill -STOP $D
mark stop # after the stop: every datagram the daemon sent before it is already queued
sleep $((2 * WD_S))
mark cont
kill -CONT $D
wait_for bash -c "sed -n '/MARK=cont/,\$p' '$T/notify.txt' | grep -q WATCHDOG=1"
# the rest in four pieces, 0.3 s apart (less than stall_timeout_s), then the end of input: the
# replay drains and exits
split -n l/4 "$T/partB" "$T/partB."
for f in "$T"/partB.*; do
    timeout 20 cat "$f" >&3
    sleep 0.3
done
exec 3>&-
wait $D
rc=$?
mark end
wait $N 2>/dev/null
sub_stop "$T/sub.txt" "status offline"

tap_check "silent bus: one warning in the journal, naming the last sample" \
    test "$(grep -cE '^scourd: warning: can: no samples for [0-9]+ s \(last sample [0-9-]+T[0-9:]+Z\): the bus is silent$' "$T/log.txt")" -eq 1
tap_check "silent bus: STATUS=bus silent for N s (last sample UTC)" \
    grep -qE ' STATUS=bus silent for [0-9]+ s \(last sample [0-9-]+T[0-9:]+Z\)$' "$T/notify.txt"
out=$($PY - "$T/notify.txt" "$WD_S" <<'PYEOF'
import sys
wd = float(sys.argv[2])
ev = [(float(l.split(" ", 1)[0]), l.split(" ", 1)[1].strip()) for l in open(sys.argv[1])]
t_silent = next((t for t, m in ev if m.startswith("STATUS=bus silent")), None)
t_stop = next(t for t, m in ev if m == "MARK=stop")
t_cont = next(t for t, m in ev if m == "MARK=cont")
if t_silent is None:
    sys.exit(print("no STATUS=bus silent before the stop: silent:bad stopped:bad"))
wd_silent = [t for t, m in ev if m == "WATCHDOG=1" and t_silent <= t < t_stop]
gaps = [b - a for a, b in zip([t_silent] + wd_silent, wd_silent + [t_stop])]
wd_stopped = [t for t, m in ev if m == "WATCHDOG=1" and t_stop < t < t_cont]
print("silent %.1f s: %d WATCHDOG=1, longest gap %.2f s; stopped %.1f s: %d WATCHDOG=1"
      % (t_stop - t_silent, len(wd_silent), max(gaps), t_cont - t_stop, len(wd_stopped)))
ok_silent = t_stop - t_silent >= 2.5 * wd and len(wd_silent) >= 5 and max(gaps) < wd
ok_stopped = t_cont - t_stop > wd and len(wd_stopped) == 0
print("silent:%s stopped:%s" % ("ok" if ok_silent else "bad", "ok" if ok_stopped else "bad"))
PYEOF
)
echo "$out" | sed "s|^|# |"
tap_check "silent bus: WATCHDOG=1 keeps coming, no gap of WATCHDOG_USEC ($WD_S s)" \
    grep -q "silent:ok" <<<"$out"
tap_check "loop stopped (SIGSTOP) longer than WATCHDOG_USEC: no WATCHDOG=1 at all" \
    grep -q "stopped:ok" <<<"$out"
tap_check "after SIGCONT: the hold-up is logged" \
    grep -qE '^scourd: warning: watchdog: the event loop was held up for [0-9.]+ s' "$T/log.txt"
tap_check "samples again: one notice" \
    test "$(grep -cE '^scourd: notice: can: samples again after [0-9]+ s of silence$' "$T/log.txt")" -eq 1
tap_check "samples again: STATUS= as before the silence" \
    bash -c "sed -n '/MARK=cont/,\$p' '$T/notify.txt' | grep ' STATUS=' | tail -n 1 |
             grep -q 'STATUS=reading the replay, waiting for the first window'"
out=$($PY - "$T/sub.txt" <<'PYEOF'
import json, sys
h = [json.loads(l.split(" ", 1)[1]) for l in open(sys.argv[1]) if l.split(" ", 1)[0].endswith("/health")]
states = [x.get("bus") for x in h]
silent = [x for x in h if x.get("bus") == "silent"]
# the silent ones: the whole silence (>= 3 watchdog periods) was reported, with the last sample
ok = (silent and max(x["bus_silent_s"] for x in silent) >= 6 and
      all(isinstance(x["last_sample_utc"], str) for x in silent) and
      "receiving" in states[states.index("silent"):])
print("bus states %s: %s" % (",".join(dict.fromkeys(map(str, states))), "ok" if ok else "bad"))
PYEOF
)
echo "$out" | sed "s|^|# |"
tap_check "health: bus silent with bus_silent_s and last_sample_utc, then receiving" \
    grep -q ": ok$" <<<"$out"
tap_check "the daemon ran through it all and exits 0 at the end of input" test $rc -eq 0
mqtt_stop
tap_done
