#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# What a subscriber that connects late reads (issue 13): the first K windows of the standard
# scenario (sim/scenarios/standard.scn, SNR 20, shipped defaults) are replayed into a real
# mosquitto by `scourd --replay - --exit-on-eof`, one bridge id and state directory per K; then
# a late subscriber collects the retained messages. Expected, independently of the code that
# builds the document: the retained <base>/alerts lists exactly the alerts that the event
# stream on <base>/alert (recorded by a subscriber that was there from the start) leaves active,
# sorted by severity then id, each with the evidence of its latest event; no alert event is
# retained; the retained health says connected, outbox_pending 0; status offline.
# K (the scenario: scour from window 8, a warm spell 12-17, refilling 18-21):
#    7  nothing active yet          12  scour           16  scour and warming (both active)
#   20  scour (warming cleared while scour is active; the refilling windows 19-20 are 2, a
#       warning alert needs 3: raise_windows_warning)
#   22  refilling (raised at 21, where the scour alert cleared)
# Then the K = 16 daemon starts again on the same state with no input: the same document.
source "$(dirname "$0")/../lib/itest.sh"
source "$(dirname "$0")/../lib/daemon.sh"

std_log "$T/std.log"

KS="7 12 16 20 22"
declare -A WANT=([7]="" [12]="scour" [16]="scour,warming" [20]="scour" [22]="refilling")
# lines of the first K windows: frames stamped before the start + K * 1000 s + 2 s (window K
# closes, the 2 s of window K + 1 are an incomplete window, no verdict); one pass over the log
declare -A LINES
while read -r k n; do LINES[$k]=$n; done < <(awk -v ks="$KS" '
    BEGIN { nk = split(ks, K, " "); i = 1 }
    { ts = substr($1, 2, length($1) - 2) + 0 }
    NR == 1 { t0 = ts }
    { while (i <= nk && ts >= t0 + 1000 * K[i] + 2) { print K[i], NR - 1; i++ } }
    END { while (i <= nk) { print K[i], NR; i++ } }' "$T/std.log")

cat >"$T/check.py" <<'PYEOF'
# check.py EARLY LATE BASE K WANT [SAME_AS]: see the head of test_mqtt_alerts.sh
import json, sys
early, late, base, k, want = sys.argv[1:6]
same_as = sys.argv[6] if len(sys.argv) > 6 else None
k = int(k)
want = [c for c in want.split(",") if c]
RANK = {"critical": 0, "warning": 1, "info": 2}

errors = []

def fail(msg):  # fatal
    errors.append(msg)
    print("FAIL: " + "; ".join(errors))
    sys.exit(1)

def lines(path, flag):
    for l in open(path, errors="replace"):
        l = l.rstrip("\n")
        if flag:
            r, _, l = l.partition(" ")
        t, _, p = l.partition(" ")
        if t.startswith(base + "/"):
            yield t[len(base) + 1:], (p if p != "(null)" else ""), (r == "1" if flag else None)

seen, wins, events, docs, empties = set(), [], [], [], 0
for kind, p, _ in lines(early, False):
    if kind in ("window", "alert", "alerts") and not p:
        empties += kind == "alert"
        if kind != "alert":
            fail("empty payload on " + kind)
        continue
    if kind not in ("window", "alert", "alerts"):
        continue
    d = json.loads(p)
    if d["msg_id"] in seen:
        continue
    seen.add(d["msg_id"])
    {"window": wins, "alert": events, "alerts": docs}[kind].append(d)
if not same_as and [w["seq"] for w in wins] != list(range(1, k + 1)):
    fail("window seqs %s, expected 1..%d" % ([w["seq"] for w in wins], k))

# the independent expectation: replay the event stream
active = {}
for e in events:
    if e["event"] in ("raised", "updated"):
        active[e["alert_id"]] = e
    elif e["event"] == "cleared":
        active.pop(e["alert_id"], None)
exp = sorted(active.values(), key=lambda e: (RANK[e["severity"]], e["alert_id"]))
if same_as:
    try:
        exp = json.load(open(same_as))["active"]
    except OSError:
        fail("no document from the first run to compare with")
if not same_as and [e["class"] for e in exp] != want:
    fail("the event stream leaves %s active, the scenario says %s" % ([e["class"] for e in exp], want))

ret = {kind: (p, r) for kind, p, r in lines(late, True)}
if "alert" in ret:  # not fatal: the health and status checks below still run
    errors.append("an alert event is retained: %s..." % ret["alert"][0][:120])
h = json.loads(ret.get("health", ("{}", 0))[0] or "{}")
if h.get("mqtt", {}).get("connected") is not True or h.get("outbox_pending") != 0:
    errors.append("retained health: connected %s, outbox_pending %s" % (
        h.get("mqtt", {}).get("connected"), h.get("outbox_pending")))
if ret.get("status", ("",))[0] != "offline":
    errors.append("retained status %r" % (ret.get("status", ("",))[0],))
if "alerts" not in ret:
    fail("no retained alerts document (retained topics: %s)" % sorted(ret))
doc = json.loads(ret["alerts"][0])
got = [(e["alert_id"], e["class"], e["severity"]) for e in doc["active"]]
exp_ids = [(e["alert_id"], e["class"], e["severity"]) for e in exp]
if got != exp_ids:
    fail("retained alerts %s, the event stream leaves %s" % (got, exp_ids))
if doc["count"] != len(got) or doc["max_severity"] != (got[0][2] if got else "none"):
    fail("count %s / max_severity %s for %s" % (doc["count"], doc["max_severity"], got))
for e, x in zip(doc["active"], exp):
    for f in ("raised_seq", "windows", "seq", "against", "compensation", "f_change", "msr_change",
              "message", "window_end_utc"):
        if e[f] != x[f]:
            fail("alert %d: %s %r, its latest event says %r" % (e["alert_id"], f, e[f], x[f]))
if docs and json.loads(ret["alerts"][0]) != docs[-1]:
    fail("the retained document is not the last one published")
if errors:
    fail(errors.pop())
with open(late + ".doc", "w") as f:
    json.dump(doc, f)
print("K=%d: %s; %d alert events, %d documents, %d empty alert payloads" % (
    k, ", ".join("%s #%d [%s]" % (c, i, s) for i, c, s in got) or "no active alert",
    len(events), len(docs), empties))
PYEOF

# late_retained BASE FILE: the retained messages under BASE ("RETAIN TOPIC PAYLOAD" lines); a
# non-retained probe ends the subscriber (--retained-only) once the retained ones are in
late_retained() {
    mosquitto_sub -h 127.0.0.1 -p "$MQTT_PORT" -t "$1/#" -F '%r %t %p' --retained-only -W 20 \
        >"$2" 2>/dev/null &
    local pid=$!
    for _ in $(seq 200); do
        kill -0 "$pid" 2>/dev/null || break
        mosquitto_pub -h 127.0.0.1 -p "$MQTT_PORT" -t "$1/_probe" -m end -q 1
        sleep 0.1
    done
    wait "$pid"
}

conf() { # K
    {
        sed -n '1,/^\[mqtt\]/p' "$SCOURWATCH_TOP/etc/scourd.conf" | sed '$d'
        printf '[mqtt]\nhost = 127.0.0.1\nport = %s\nbridge_id = k%s\n' "$MQTT_PORT" "$1"
        printf '[state]\ndirectory = %s\n' "$T/state$1"
    } >"$T/k$1.conf"
    mkdir -p "$T/state$1"
}

mqtt_start "$T/broker"
for k in $KS; do
    conf "$k"
    mqtt_sub "$T/early$k.txt"
    t1=$(date +%s.%N)
    head -n "${LINES[$k]}" "$T/std.log" |
        "$BIN/scourd" -c "$T/k$k.conf" --replay - --exit-on-eof 2>"$T/scourd$k.txt"
    rc=$?
    dt=$($PY -c "import sys, time; print('%.1f' % (time.time() - float(sys.argv[1])))" "$t1")
    sub_stop "$T/early$k.txt" "k$k/status offline"
    late_retained "scourwatch/k$k" "$T/late$k.txt"
    tap_check "K=$k: scourd replays ${LINES[$k]} lines and exits 0 (${dt} s)" test $rc -eq 0
    out=$($PY "$T/check.py" "$T/early$k.txt" "$T/late$k.txt" "scourwatch/k$k" "$k" "${WANT[$k]}")
    rc=$?
    if [ $rc -eq 0 ]; then
        tap_ok "K=$k: a late subscriber reads every active alert, healthy and drained ($out)"
    else
        tap_fail "K=$k: a late subscriber reads every active alert, healthy and drained" "$out"
    fi
done
# at K = 20 the warming alert was cleared while the scour alert is still active
tap_check "K=20: warming cleared, scour still active in the event stream" $PY -c '
import json, sys
ev = [json.loads(l.split(" ", 1)[1]) for l in open(sys.argv[1]) if l.split(" ", 1)[0] == "scourwatch/k20/alert" and "{" in l]
ev = ["%s:%s" % (e["event"], e["class"]) for e in ev if e["event"] != "updated"]
sys.exit(0 if "cleared:warming" in ev and "cleared:scour" not in ev else ev)' "$T/early20.txt"

# restart: the K = 16 daemon on its state, no input: the same document (the restored engine's
# alerts, the saved evidence), and no second removal of an old retained alert
rm -f "$T/early16b.txt"
mqtt_sub "$T/early16b.txt"
"$BIN/scourd" -c "$T/k16.conf" --replay /dev/null --exit-on-eof 2>"$T/scourd16b.txt"
rc=$?
# the old retained "offline" came first: wait for this run's
wait_for bash -c "[ \$(grep -c '^scourwatch/k16/status offline' '$T/early16b.txt') -ge 2 ]"
sub_stop "$T/early16b.txt" "k16/status offline"
late_retained "scourwatch/k16" "$T/late16b.txt"
tap_check "restart at K=16 exits 0" test $rc -eq 0
out=$($PY "$T/check.py" "$T/early16b.txt" "$T/late16b.txt" "scourwatch/k16" 16 "" "$T/late16.txt.doc" &&
    $PY -c '
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
a.pop("msg_id"); b.pop("msg_id")
sys.exit(0 if a == b else "documents differ:\n%s\n%s" % (a, b))' "$T/late16.txt.doc" "$T/late16b.txt.doc" &&
    ! grep -q '^scourwatch/k16/alert (null)' "$T/early16b.txt")
tap_check "restart at K=16: the same retained document, nothing cleared again" test $? -eq 0
[ -n "$out" ] && echo "# $out"

# every member of the document is documented: in bold in scourd(8), in backquotes in the README
tap_check "scourd(8) and the README name every member of the alerts document" $PY -c '
import json, re, sys
page, readme = open(sys.argv[1]).read(), open(sys.argv[2]).read()
bold = set(re.findall(r"^\.BR? ([a-z_0-9]+)", page, re.M))
doc = json.load(open(sys.argv[3]))
keys = set(doc) | {k for e in doc["active"] for k in e}
missing = sorted(k for k in keys if k not in bold or "`%s`" % k not in readme)
sys.exit("missing: %s" % missing if missing else 0)' "$SCOURWATCH_TOP/daemon/scourd/scourd.8" \
    "$SCOURWATCH_TOP/README.md" "$T/late16.txt.doc"
mqtt_stop
tap_done
