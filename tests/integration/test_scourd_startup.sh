#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# scourd's start-up and reload against what can go wrong around them:
#  - the config file is a FIFO: --check-config and a start refuse it at once ("not a regular
#    file"), and a SIGHUP after the file was replaced by a FIFO keeps the running configuration
#    without blocking the event loop (SIGTERM then still stops it, exit 0);
#  - SIGTERM or SIGHUP during the start-up work (0..10 ms after the config file is opened):
#    never the signal's default action (exit 143, killed by SIGHUP); SIGTERM stops it cleanly
#    (exit 0), SIGHUP is a reload once the loop runs.
# No broker is needed: scourd retries a port where nothing listens, its replay is /dev/null.
source "$(dirname "$0")/../lib/itest.sh"
source "$(dirname "$0")/../lib/daemon.sh"
MQTT_PORT=$(free_port) tone_conf "$T/s.conf" "$T/state"

# ---- a FIFO as config file
mkfifo "$T/fifo.conf"
out=$(timeout 10 "$SCOURD" --check-config "$T/fifo.conf" 2>&1); rc=$?
if [ $rc -eq 78 ] && grep -q "$T/fifo.conf: not a regular file" <<<"$out"; then
    tap_ok "--check-config FIFO: refused at once (exit 78), 'not a regular file'"
else tap_fail "--check-config FIFO: refused at once (exit 78), 'not a regular file'" "rc=$rc $out"; fi
out=$(timeout 10 "$SCOURD" -c "$T/fifo.conf" --replay /dev/null 2>&1); rc=$?
if [ $rc -eq 78 ] && grep -q "not a regular file" <<<"$out"; then
    tap_ok "scourd -c FIFO: refused at once (exit 78)"
else tap_fail "scourd -c FIFO: refused at once (exit 78)" "rc=$rc $out"; fi

# SIGHUP after the config was replaced by a FIFO
cp "$T/s.conf" "$T/r.conf"
"$SCOURD" -c "$T/r.conf" --replay /dev/null 2>"$T/log-r.txt" &
D=$!
wait_for grep -q "reading the candump log" "$T/log-r.txt"
rm "$T/r.conf" && mkfifo "$T/r.conf"
kill -HUP $D
wait_for grep -q "reload: .*not a regular file; keeping the running configuration" "$T/log-r.txt"
kill -TERM $D
( sleep 10; kill -KILL $D 2>/dev/null ) &
W=$!
wait $D; rc=$?
kill $W 2>/dev/null; wait $W 2>/dev/null
tap_check "SIGHUP with the config replaced by a FIFO: refused, running config kept" \
    grep -q "reload: $T/r.conf: not a regular file; keeping the running configuration" "$T/log-r.txt"
tap_check "... and the loop still runs: SIGTERM stops it, exit 0 (exit $rc)" test $rc -eq 0

# ---- early signals: SIGTERM or SIGHUP 0..10 ms after scourd opened its config file (seen
# through inotify: the start-up work has begun, the loop is still far), 3 runs per delay
# and signal. A SIGTERM must stop scourd cleanly (exit 0: its loop reads the pending signal),
# a SIGHUP must become a reload (then a SIGTERM stops it, exit 0); never exit 143 or death
# by SIGHUP (the signals' default actions before they are blocked).
out=$($PY - "$SCOURD" "$T/s.conf" <<'PYEOF'
import ctypes, os, signal, struct, subprocess, sys, time
scourd, conf = sys.argv[1], sys.argv[2]
libc = ctypes.CDLL(None, use_errno=True)
IN_OPEN = 0x20
bad, runs = [], 0
for ms in range(0, 11):
    for sig in (signal.SIGTERM, signal.SIGHUP):
        for _ in range(3):
            fd = libc.inotify_init1(os.O_CLOEXEC)
            assert fd >= 0 and libc.inotify_add_watch(fd, conf.encode(), IN_OPEN) >= 0
            p = subprocess.Popen([scourd, "-c", conf, "--replay", "/dev/null"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            os.read(fd, 4096)  # scourd opened its config
            os.close(fd)
            if ms:
                time.sleep(ms / 1000)
            os.kill(p.pid, sig)
            if sig == signal.SIGHUP:
                time.sleep(0.5)
                if p.poll() is None:
                    os.kill(p.pid, signal.SIGTERM)
            try:
                rc = p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()
                rc = "hung"
            runs += 1
            if rc != 0:
                bad.append("%s@%dms:%s" % (signal.Signals(sig).name, ms, rc))
print(runs, " ".join(bad))
PYEOF
)
read -r n bad <<<"$out"
if [ -n "$n" ] && [ -z "$bad" ]; then
    tap_ok "SIGTERM / SIGHUP 0..10 ms after the config is opened ($n runs): every run stops cleanly, exit 0"
else
    tap_fail "SIGTERM / SIGHUP 0..10 ms after the config is opened: every run stops cleanly, exit 0" \
        "$(echo "$bad" | wc -w) of $n runs (exit -15: killed by SIGTERM, -1: by SIGHUP): $bad"
fi
tap_done
