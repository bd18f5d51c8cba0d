#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# scourd's log output, by destination (scourd(8), LOGGING):
#  - on a terminal (a pty from python3's pty module) and into a regular file: plain lines
#    "scourd: LEVEL: message", no "<N>" prefix; also when $JOURNAL_STREAM is inherited but names
#    another stream;
#  - into a pipe: "<N>message" lines (sd-daemon(3) prefixes, for systemd-cat and the like);
#  - to the journal ($JOURNAL_STREAM = stderr's dev:inode): native entries with structured
#    fields, read back with `journalctl -o json` from a real systemd-journald. The journald runs
#    in a private mount namespace (unshare -m, a tmpfs on /run, volatile storage), so the host's
#    journal (if any) is neither used nor touched; scourd's stderr is a stream connected to that
#    journald's stdout socket exactly as systemd connects a unit's (tests/lib/journal_stream.py).
#    Where no journal can be started (not root, no unshare, no journald) those checks are
#    skipped with the reason.
# The journal run is the standard scenario (bridge-sim, SNR 20, shipped defaults plus the
# calibration curve): the scour alert raised at PRIORITY=2 (critical), its updates at 6, its id
# the MQTT alert message's, BRIDGE_ID the config's, one entry per window with its numbers.
source "$(dirname "$0")/../lib/itest.sh"
source "$(dirname "$0")/../lib/daemon.sh"
LEVELS='(emerg|alert|crit|err|warning|notice|info|debug)'

$PY "$LIB/tonelog.py" "$T/tone.log" 1500 --change-at 900 --f-factor 0.97 --msr-factor 0.9
mqtt_start "$T/broker"

# ---- terminal, file, pipe ------------------------------------------------------------------------
plain_only() { # FILE: every line "scourd: LEVEL: ...", none with a <N> prefix, the scour alert
    local bad
    bad=$(grep -vE "^scourd: $LEVELS: " "$1" | head -n 5)
    [ -z "$bad" ] || { echo "lines not in the plain form:"; echo "$bad"; return 1; }
    grep -q '^scourd: crit: alert 1 raised: Scour suspected' "$1" ||
        { echo "no 'scourd: crit: alert 1 raised' line"; cat "$1"; return 1; }
    grep -qE '^scourd: info: window 5: class scour' "$1" ||
        { echo "no 'scourd: info: window 5' line"; return 1; }
}

tone_conf "$T/pty.conf" "$T/state-pty"
# stderr on a terminal (on_pty; the terminal's \r\n line ends made \n)
on_pty "$T/pty.raw" /dev/null "$SCOURD" -c "$T/pty.conf" --replay "$T/tone.log" \
    --exit-on-eof
rc=$?
tr -d '\r' <"$T/pty.raw" >"$T/pty.txt"
tap_check "on a terminal: exit 0" test $rc -eq 0
tap_check "on a terminal: 'scourd: LEVEL: message' lines, no <N> prefix" plain_only "$T/pty.txt"

tone_conf "$T/file.conf" "$T/state-file"
JOURNAL_STREAM=1:1 "$SCOURD" -c "$T/file.conf" --replay "$T/tone.log" --exit-on-eof \
    2>"$T/file.txt"
tap_check "into a file (an inherited \$JOURNAL_STREAM of another stream): plain lines" \
    plain_only "$T/file.txt"

tone_conf "$T/pipe.conf" "$T/state-pipe"
"$SCOURD" -c "$T/pipe.conf" --replay "$T/tone.log" --exit-on-eof 2>&1 >/dev/null |
    cat >"$T/pipe.txt"
tap_check "into a pipe: <N> priority prefixes (<2> for the scour alert, <6> for a window)" \
    bash -c "grep -q '^<2>alert 1 raised: Scour suspected' '$T/pipe.txt' &&
             grep -q '^<6>window 5: class scour' '$T/pipe.txt' &&
             ! grep -vqE '^<[0-7]>' '$T/pipe.txt'"

# ---- the journal -------------------------------------------------------------------------------
why=""
if [ "$(id -u)" != 0 ]; then
    why="not root: a private journald needs a mount namespace"
elif ! command -v unshare >/dev/null; then
    why="no unshare(1)"
elif [ ! -x /lib/systemd/systemd-journald ]; then
    why="no /lib/systemd/systemd-journald (package systemd)"
elif ! unshare -m --propagation private true 2>/dev/null; then
    why="unshare -m is not permitted here"
fi
if [ -n "$why" ]; then
    tap_skip "journal: native entries with structured fields" "$why"
    mqtt_stop
    tap_done
    exit
fi

BID=river_x_north
{
    sed -n '1,/^\[mqtt\]/p' "$SCOURWATCH_TOP/etc/scourd.conf" | sed '$d'
    printf '[mqtt]\nhost = 127.0.0.1\nport = %s\nbridge_id = %s\n' "$MQTT_PORT" "$BID"
    printf '[state]\ndirectory = %s\n' "$T/state-journal"
    "$BIN/bridge-sim" calibrate
} >"$T/journal.conf"
tone_conf "$T/ctl.conf" "$T/state-ctl"
sed -i 's/^bridge_id = test$/bridge_id = control/' "$T/ctl.conf"
std_log "$T/std.log"
mqtt_sub "$T/sub.txt"

# In the namespace: journald on a tmpfs /run, then scourd with stderr on a journal stream, then
# (the control) scourd with that $JOURNAL_STREAM but stderr in a file; the journal as JSON.
cat >"$T/ns.sh" <<EOF
mount -t tmpfs -o mode=755 tmpfs /run || exit 3
mkdir -p /run/systemd/journal /run/systemd/journald.conf.d
printf '[Journal]\nStorage=volatile\nReadKMSG=no\nForwardToSyslog=no\nForwardToWall=no\nRateLimitBurst=0\n' \
    >/run/systemd/journald.conf.d/test.conf
/lib/systemd/systemd-journald >"$T/journald.txt" 2>&1 &
J=\$!
for _ in \$(seq 100); do [ -S /run/systemd/journal/stdout ] && break; sleep 0.1; done
[ -S /run/systemd/journal/stdout ] || exit 4
$PY "$LIB/journal_stream.py" scourd "$T/stream.txt" -- \
    "$SCOURD" -c "$T/journal.conf" --replay "$T/std.log" --exit-on-eof
echo \$? >"$T/rc.txt"
JOURNAL_STREAM=\$(cat "$T/stream.txt") "$SCOURD" -c "$T/ctl.conf" --replay /dev/null \
    --exit-on-eof 2>"$T/ctl.txt"
for _ in \$(seq 200); do
    journalctl -D /run/log/journal --no-pager -o cat SYSLOG_IDENTIFIER=scourd 2>/dev/null |
        grep -q '^stopped after' && break
    sleep 0.1
done
journalctl -D /run/log/journal --no-pager -o json SYSLOG_IDENTIFIER=scourd >"$T/journal.json"
journalctl -D /run/log/journal --no-pager -o json ALERT_CLASS=scour >"$T/scour.json"
kill \$J; wait \$J
EOF
unshare -m --propagation private bash "$T/ns.sh"
nsrc=$?
sub_stop "$T/sub.txt" "status offline"
if [ $nsrc -eq 3 ] || [ $nsrc -eq 4 ]; then
    tap_skip "journal: native entries with structured fields" \
        "could not start systemd-journald in a mount namespace ($nsrc): $(head -c 300 "$T/journald.txt")"
    mqtt_stop
    tap_done
    exit
fi
echo "# journal: systemd-journald in a private mount namespace (unshare -m, tmpfs /run," \
    "Storage=volatile); read back with journalctl -D /run/log/journal -o json"
tap_check "journal run: scourd exits 0" test "$(cat "$T/rc.txt" 2>/dev/null)" = 0
out=$($PY - "$T/journal.json" "$T/sub.txt" "$BID" <<'PYEOF'
import json, sys
entries = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
bid = sys.argv[3]
mq_alerts, mq_windows = [], {}
for line in open(sys.argv[2]):
    topic, _, payload = line.rstrip("\n").partition(" ")
    # "(null)": mosquitto_sub's text for the empty retained message that clears an older
    # version's retained alert once, at the first start
    if topic.endswith("/alert") and payload not in ("", "(null)"):
        mq_alerts.append(json.loads(payload))
    elif topic.endswith("/window"):
        w = json.loads(payload)
        mq_windows[w["seq"]] = w
bad = []
def check(cond, what):
    if not cond:
        bad.append(what)
check(entries, "no scourd entries in the journal")
for e in entries:
    if e.get("_TRANSPORT") != "journal":
        bad.append("entry not sent natively (_TRANSPORT=%s): %s" % (e.get("_TRANSPORT"),
                                                                     e.get("MESSAGE")))
        break
for e in entries:
    if e.get("BRIDGE_ID") != bid:
        bad.append("entry without BRIDGE_ID=%s: %s %s" % (bid, e.get("BRIDGE_ID"),
                                                          e.get("MESSAGE")))
        break
check(not [e for e in entries if str(e.get("MESSAGE", "")).startswith("<")],
      "a MESSAGE starts with a <N> prefix")
# windows: one info entry per window with the window message's numbers
wins = [e for e in entries if "WINDOW_SEQ" in e and "ALERT_ID" not in e]
seqs = sorted(int(e["WINDOW_SEQ"]) for e in wins)
check(seqs == sorted(mq_windows) and len(seqs) == 22,
      "window entries %s, MQTT windows %s" % (seqs, sorted(mq_windows)))
for e in wins:
    w = mq_windows.get(int(e["WINDOW_SEQ"]))
    if not w:
        continue
    check(e["PRIORITY"] == "6", "window %s at PRIORITY=%s" % (e["WINDOW_SEQ"], e["PRIORITY"]))
    check(e.get("CLASS") == w["class"], "window %s CLASS=%s, MQTT %s" %
          (e["WINDOW_SEQ"], e.get("CLASS"), w["class"]))
    if w.get("f_mean") is not None:
        check(abs(float(e["F_HZ"]) - w["f_mean"]) < 1e-5, "window %s F_HZ" % e["WINDOW_SEQ"])
    rel = ((w.get("change") or {}).get("msr_vs_baseline") or {}).get("rel")
    if rel is not None:
        check(abs(float(e["MSR_REL"]) - rel) < 1e-4, "window %s MSR_REL %s, MQTT %s" %
              (e["WINDOW_SEQ"], e.get("MSR_REL"), rel))
# the scour alert: raised at 2 with the MQTT alert's id, updates at 6, cleared at 2
raised = [a for a in mq_alerts if a["event"] == "raised" and a["class"] == "scour"]
check(len(raised) == 1, "MQTT: %d scour raises" % len(raised))
if raised:
    a = raised[0]
    aid = str(a["alert_id"])
    je = [e for e in entries if e.get("ALERT_ID") == aid]
    r = [e for e in je if e.get("ALERT_EVENT") == "raised"]
    check(len(r) == 1, "journal: %d raised entries for alert %s" % (len(r), aid))
    for e in r:
        for k, v in (("PRIORITY", "2"), ("ALERT_CLASS", "scour"), ("SEVERITY", "critical"),
                     ("WINDOW_SEQ", str(a["seq"])), ("ALERT_AGAINST", "baseline")):
            check(e.get(k) == v, "raised: %s=%s, expected %s" % (k, e.get(k), v))
        check(abs(float(e["F_REL"]) - a["f_change"]["rel"]) < 1e-4, "raised: F_REL")
        check(abs(float(e["MSR_REL"]) - a["msr_change"]["rel"]) < 1e-4, "raised: MSR_REL")
        check(a.get("depth_m") is not None and
              abs(float(e.get("DEPTH_M", "nan")) - a["depth_m"]) < 1e-3,
              "raised: DEPTH_M=%s, MQTT depth_m %s" % (e.get("DEPTH_M"), a.get("depth_m")))
        print("scour alert %s raised at window %s: PRIORITY=%s F_REL=%s MSR_REL=%s DEPTH_M=%s" %
              (aid, e["WINDOW_SEQ"], e["PRIORITY"], e["F_REL"], e["MSR_REL"], e.get("DEPTH_M")))
    u = [e for e in je if e.get("ALERT_EVENT") == "updated"]
    check(u and all(e["PRIORITY"] == "6" for e in u),
          "updates: %s" % [e["PRIORITY"] for e in u])
    c = [e for e in je if e.get("ALERT_EVENT") == "cleared"]
    check(len(c) == 1 and c[0]["PRIORITY"] == "2", "cleared: %s" % [e["PRIORITY"] for e in c])
    print("journal entries: %d, windows %d; alert %s: %d updates at PRIORITY=%s, cleared at %s"
          % (len(entries), len(wins), aid, len(u), sorted(set(e["PRIORITY"] for e in u)),
             [e["PRIORITY"] for e in c]))
# the warming alert (severity info): raised at notice
wr = [e for e in entries if e.get("ALERT_CLASS") == "warming" and e.get("ALERT_EVENT") == "raised"]
check(wr and wr[0]["PRIORITY"] == "5" and wr[0]["SEVERITY"] == "info",
      "warming raised: %s" % [(e["PRIORITY"], e.get("SEVERITY")) for e in wr])
for b in bad:
    print(b)
sys.exit(1 if bad else 0)
PYEOF
)
rc=$?
printf '%s\n' "$out" | sed 's/^/# /'
if [ $rc -eq 0 ]; then tap_ok "journal: the entries, their fields and priorities match the MQTT messages"
else tap_fail "journal: the entries, their fields and priorities match the MQTT messages"; fi
tap_check "journal: 'journalctl ALERT_CLASS=scour' finds the scour alert's entries only" \
    $PY -c '
import json, sys
e = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
ev = sorted(set(x["ALERT_EVENT"] for x in e))
print(len(e), "entries:", ev)
sys.exit(0 if e and all(x["ALERT_CLASS"] == "scour" for x in e) and
         ev == ["cleared", "raised", "updated"] else 1)' "$T/scour.json"
tap_check "journal: a child with an inherited \$JOURNAL_STREAM but stderr in a file writes the file, not the journal" \
    bash -c "grep -q '^scourd: notice: stopped after' '$T/ctl.txt' &&
             ! grep -q '\"BRIDGE_ID\":\"control\"' '$T/journal.json'"
mqtt_stop
tap_done
