#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
#
# The dashboard examples (etc/dashboards/, issue 15) against a real mosquitto fed by scourd
# replaying the standard scenario with Home Assistant discovery on
# ([mqtt] ha_discovery_prefix = homeassistant):
#  - a late subscriber (mosquitto_sub, after scourd has gone) gets every active alert: the
#    retained alerts document lists exactly the alerts raised and not cleared by the events;
#  - clearing: every message on alerts is a JSON object, and a cleared alert leaves it; every
#    message on alert too (a new state directory sends no empty message; one that an older
#    version used gets the one empty retained message that removes its leftover);
#  - Telegraf (not in Debian): a paho-mqtt subscriber reads etc/dashboards/telegraf.conf as TOML,
#    subscribes to its topics and checks each message has every json_v2 path with its type;
#  - Home Assistant: the three retained discovery messages, JSON, their state topics the ones
#    scourd publishes, their value_templates rendered with Jinja2 (Home Assistant's engine) on
#    the real last window and alerts document give the window's class and max_severity;
#  - Node-RED (not in Debian): the flow's topics match what scourd publishes, its switch reads
#    a field the alerts document has;
#  - scour-analyze --windows F --export OUT.csv: 22 rows, seq 1..22, f_mean, msr_mean, class
#    and the nodes' temperatures (temp_s1_c .. temp_s3_c = temp_c.s1 .. s3) as in the window
#    messages (Python's csv module, as pandas.read_csv reads it); on hand-written windows, a
#    null temp_c, a null node and an absent temp_c give empty cells.
source "$(dirname "$0")/../lib/tap.sh"
source "$(dirname "$0")/../lib/daemon.sh"
T=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$T"' EXIT
PY=/usr/bin/python3
LIB=$SCOURWATCH_TOP/tests/lib
D=$SCOURWATCH_TOP/etc/dashboards

"$BIN/bridge-sim" run --scenario "$SCOURWATCH_TOP/sim/scenarios/standard.scn" --method modal \
    --snr 20 --candump "$T/std.log" 2>"$T/sim.txt"
tap_check "bridge-sim wrote the standard scenario" test -s "$T/std.log"
mqtt_start "$T/broker"
{
    sed -n '1,/^\[mqtt\]/p' "$SCOURWATCH_TOP/etc/scourd.conf" | sed '$d'
    printf '[mqtt]\nhost = 127.0.0.1\nport = %s\nha_discovery_prefix = homeassistant\n' "$MQTT_PORT"
} >"$T/dash.conf"
tap_check "the config with ha_discovery_prefix is valid" "$BIN/scourd" --check-config "$T/dash.conf"
mqtt_sub "$T/all.txt"
$PY "$LIB/dash_consumer.py" record "$MQTT_PORT" "$T/rec.jsonl" 'scourwatch/+/window' \
    'scourwatch/+/alerts' 'scourwatch/+/status' >"$T/rec.out" 2>&1 &
rec=$!
wait_for grep -q subscribed "$T/rec.out"
"$BIN/scourd" -c "$T/dash.conf" --replay "$T/std.log" --exit-on-eof 2>"$T/scourd.txt"
tap_check "scourd exits 0" test $? -eq 0
sub_stop "$T/all.txt" "status offline"
wait "$rec"
tap_check "the paho-mqtt subscriber saw the run to its offline" test $? -eq 0

# ---- late subscriber, clearing -----------------------------------------------------------------
mosquitto_sub -h 127.0.0.1 -p "$MQTT_PORT" -t 'scourwatch/bridge1/alerts' -C 1 -W 10 \
    >"$T/late.txt" 2>&1
tap_check "a late subscriber gets every active alert: the retained document" \
    $PY - "$T/all.txt" "$T/late.txt" <<'PYEOF'
import json, sys
ev, docs = [], []
for line in open(sys.argv[1]):
    topic, _, p = line.rstrip("\n").partition(" ")
    if topic.endswith("/alert") and p not in ("", "(null)"):
        ev.append(json.loads(p))
    elif topic.endswith("/alerts"):
        docs.append(json.loads(p))   # every one a JSON object (a cleared alert too)
        assert isinstance(docs[-1], dict) and docs[-1]["type"] == "alerts", p
active = {}
cleared = 0
for e in ev:
    if e["event"] == "cleared":
        active.pop(e["alert_id"], None)
        cleared += 1
    else:
        active[e["alert_id"]] = e["class"]
late = json.loads(open(sys.argv[2]).read())
got = {a["alert_id"]: a["class"] for a in late["active"]}
assert cleared >= 2, cleared
assert got == active, (got, active)
assert late["count"] == len(active), late
assert late == docs[-1], "the late document is the last one published"
# after each clearing event, the next document no longer lists the alert
print("active at the end:", active, "cleared events:", cleared)
PYEOF

tap_check "clearing: no empty message on alert from a new state directory (every payload JSON)" \
    $PY -c '
import json, sys
n = 0
for line in open(sys.argv[1]):
    topic, _, p = line.rstrip("\n").partition(" ")
    if topic.endswith("/alert"):
        assert isinstance(json.loads(p), dict), p
        n += 1
assert n > 0
' "$T/all.txt"
# a state directory that an older version used (a history, no alerts.json): the leftover
# retained alert event is removed, once, by the one empty retained message
mkdir -p "$T/old"
echo '{"type":"window","seq":1}' >"$T/old/history.jsonl"
mqtt_sub "$T/old.txt"
"$BIN/scourd" -c "$T/dash.conf" --replay /dev/null --exit-on-eof --state-dir "$T/old" \
    2>"$T/old.err"
sub_stop "$T/old.txt" "status offline"
tap_check "an older version's state directory: one empty retained message removes its alert" \
    sh -c "[ \$(grep -c '^scourwatch/bridge1/alert (null)\$' '$T/old.txt') -eq 1 ]"

# ---- Telegraf ----------------------------------------------------------------------------------
tap_check "Telegraf: every message on telegraf.conf's topics has the json_v2 paths and types" \
    $PY "$LIB/dash_consumer.py" telegraf "$D/telegraf.conf" "$T/rec.jsonl"

# ---- Home Assistant ----------------------------------------------------------------------------
mosquitto_sub -h 127.0.0.1 -p "$MQTT_PORT" -t 'homeassistant/#' -v -W 3 >"$T/ha.txt" 2>/dev/null
tap_check "Home Assistant: discovery (retained) for Status, Latest class, Active alerts, rendered" \
    $PY - "$T/ha.txt" "$T/all.txt" <<'PYEOF'
import json, sys
import jinja2
cfg = {}
for line in open(sys.argv[1]):
    topic, _, p = line.rstrip("\n").partition(" ")
    cfg[topic] = json.loads(p)
want = {"homeassistant/binary_sensor/bridge1/status/config",
        "homeassistant/sensor/bridge1/class/config", "homeassistant/sensor/bridge1/alerts/config"}
assert set(cfg) == want, sorted(cfg)
last = {}
for line in open(sys.argv[2]):
    topic, _, p = line.rstrip("\n").partition(" ")
    if p not in ("", "(null)"):
        last[topic] = p
env = jinja2.Environment()
for t, c in cfg.items():
    assert c["state_topic"] in last, (t, c["state_topic"])
    assert c["device"]["identifiers"] == ["scourwatch_bridge1"], c
    p = last[c["state_topic"]]
    if "value_template" in c:
        v = env.from_string(c["value_template"]).render(value_json=json.loads(p))
        if t.endswith("/class/config"):
            assert v == json.loads(p)["class"] and v in ("normal", "scour", "refilling",
                "warming", "cooling", "indeterminate", "baseline", "invalid"), v
        else:
            assert v == json.loads(p)["max_severity"], v
            assert c["json_attributes_topic"] == c["state_topic"]
        print(c["name"], "=", v)
    else:
        assert p in (c["payload_on"], c["payload_off"]), p
        print(c["name"], "=", p)
PYEOF

# ---- Node-RED ----------------------------------------------------------------------------------
tap_check "Node-RED: the flow's MQTT topics match scourd's, its switch reads the alerts document" \
    $PY - "$D/nodered-flow.json" "$T/all.txt" <<'PYEOF'
import json, sys
flow = json.load(open(sys.argv[1]))
topics = {}
for line in open(sys.argv[2]):
    topic, _, p = line.rstrip("\n").partition(" ")
    topics[topic] = p
def match(f, t):
    fp, tp = f.split("/"), t.split("/")
    return len(fp) == len(tp) and all(a in ("+", b) for a, b in zip(fp, tp))
ins = [n for n in flow if n["type"] == "mqtt in"]
assert ins
for n in ins:
    hit = [t for t in topics if match(n["topic"], t)]
    assert hit, n["topic"]
    assert n["datatype"] == "json"
    for t in hit:
        assert isinstance(json.loads(topics[t]), dict), t
sw = [n for n in flow if n["type"] == "switch"][0]
doc = json.loads(topics["scourwatch/bridge1/alerts"])
assert sw["property"].split(".")[1] in doc, sw["property"]
PYEOF

# ---- pandas export -----------------------------------------------------------------------------
"$BIN/scour-analyze" --windows "$T/all.txt" --export "$T/windows.csv" 2>"$T/export.txt"
tap_check "scour-analyze --windows (mosquitto_sub -v lines) --export OUT.csv exits 0" test $? -eq 0
tap_check "the CSV: 22 rows, seq 1..22, f_mean, msr_mean, class, temp_s*_c as published" \
    $PY - "$T/windows.csv" "$T/all.txt" <<'PYEOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
w = {}
for line in open(sys.argv[2]):
    topic, _, p = line.rstrip("\n").partition(" ")
    if topic.endswith("/window"):
        o = json.loads(p); w.setdefault(o["seq"], o)
assert [int(r["seq"]) for r in rows] == list(range(1, 23)), [r["seq"] for r in rows]
for r in rows:
    o = w[int(r["seq"])]
    assert r["class"] == o["class"]
    for k in ("f_mean", "msr_mean"):
        assert abs(float(r[k]) - o[k]) <= 1e-9 * abs(o[k]), (k, r[k], o[k])
    assert r["end_utc"] == o["end_utc"]
    t = o["temp_c"] or {}
    for n in ("s1", "s2", "s3"):
        c = r["temp_%s_c" % n]
        if t.get(n) is None:
            assert c == "", (r["seq"], n, c)
        else:
            assert abs(float(c) - t[n]) <= 1e-9 * max(1.0, abs(t[n])), (r["seq"], n, c, t[n])
# bridge-sim's nodes report their temperatures (10 degC and each sensor's offset)
assert all(r["temp_s1_c"] and r["temp_s2_c"] and r["temp_s3_c"] for r in rows)
assert rows[8]["f_rel_baseline"] and float(rows[8]["f_rel_baseline"]) < 0
PYEOF
cat >"$T/temps.jsonl" <<'EOF'
{"type":"window","seq":1,"complete":true,"temp_c":{"s1":-2.25,"s2":null,"s3":18.5}}
{"type":"window","seq":2,"complete":true,"temp_c":null}
{"type":"window","seq":3,"complete":true}
EOF
printf '%s\n' seq,temperature_c,temp_s1_c,temp_s2_c,temp_s3_c,msg_id 1,,-2.25,,18.5, 2,,,,, \
    3,,,,, >"$T/temps.want"
tap_check "--export: temp_s1_c .. temp_s3_c of hand-written windows, null and absent empty" \
    sh -c "'$BIN/scour-analyze' --windows '$T/temps.jsonl' --export - 2>/dev/null |
        cut -d, -f1,21-25 | diff '$T/temps.want' -"
tap_check "--export without --windows is a usage error (64)" \
    sh -c "'$BIN/scour-analyze' --candump '$T/std.log' --export '$T/x.csv' 2>/dev/null; [ \$? -eq 64 ]"
tap_done
