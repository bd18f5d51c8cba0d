#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""A paho-mqtt subscriber standing in for Telegraf's mqtt_consumer (Telegraf is not in Debian).

dash_consumer.py record PORT OUT.jsonl TOPIC...   subscribe (QoS 1) and write every message as
    {"topic","retain","payload"} lines until a status "offline" arrives (or 180 s pass); prints
    "subscribed" once the subscription is acknowledged.
dash_consumer.py telegraf CONF OUT.jsonl          check every recorded message on the topics of
    each [[inputs.mqtt_consumer]] of CONF (parsed as TOML, as Telegraf does) against its json_v2
    section: a JSON object holding each tag path as a string and each field path with its type
    (an optional path may be absent or null); prints the count per measurement.
"""
import json
import sys
import time
import tomllib


def record(port, out, topics):
    import paho.mqtt.client as mqtt

    done = {"offline": False}
    f = open(out, "w")

    def on_connect(c, _u, _f, rc):
        assert rc == 0, rc
        c.subscribe([(t, 1) for t in topics])

    def on_subscribe(_c, _u, _mid, _q):
        print("subscribed", flush=True)

    def on_message(_c, _u, m):
        p = m.payload.decode("utf-8", "replace")
        f.write(json.dumps({"topic": m.topic, "retain": bool(m.retain), "payload": p}) + "\n")
        f.flush()
        if m.topic.endswith("/status") and p == "offline" and not m.retain:
            done["offline"] = True

    c = mqtt.Client(client_id="dash-%d" % time.time_ns(), clean_session=True)
    c.on_connect, c.on_subscribe, c.on_message = on_connect, on_subscribe, on_message
    c.connect("127.0.0.1", int(port))
    t0 = time.time()
    while not done["offline"] and time.time() - t0 < 180:
        c.loop(0.1)
    c.disconnect()
    f.close()
    return 0 if done["offline"] else 1


def match(filt, topic):
    fp, tp = filt.split("/"), topic.split("/")
    for i, x in enumerate(fp):
        if x == "#":
            return True
        if i >= len(tp) or (x != "+" and x != tp[i]):
            return False
    return len(fp) == len(tp)


def get(o, path):
    for k in path.split("."):
        if not isinstance(o, dict) or k not in o:
            return None, False
        o = o[k]
    return o, True


TYPES = {"float": (int, float), "int": (int,), "bool": (bool,), "string": (str,)}


def telegraf(conf, recorded):
    cfg = tomllib.load(open(conf, "rb"))
    msgs = [json.loads(line) for line in open(recorded)]
    bad = []
    for inp in cfg["inputs"]["mqtt_consumer"]:
        assert inp["data_format"] == "json_v2", inp["data_format"]
        for js in inp["json_v2"]:
            name, n = js["measurement_name"], 0
            for m in msgs:
                if not any(match(t, m["topic"]) for t in inp["topics"]):
                    continue
                n += 1
                try:
                    o = json.loads(m["payload"])
                except ValueError:
                    bad.append("%s: not JSON: %r" % (m["topic"], m["payload"][:80]))
                    continue
                if not isinstance(o, dict):
                    bad.append("%s: not an object" % m["topic"])
                    continue
                for tag in js.get("tag", []):
                    v, ok = get(o, tag["path"])
                    if not isinstance(v, str):
                        bad.append("%s seq %s: tag %s is %r" % (name, o.get("seq"), tag["path"], v))
                for fld in js.get("field", []):
                    v, ok = get(o, fld["path"])
                    if v is None and fld.get("optional"):
                        continue
                    want = TYPES[fld.get("type", "float")]
                    if not isinstance(v, want) or (isinstance(v, bool) and bool not in want):
                        bad.append("%s seq %s: field %s is %r" % (name, o.get("seq"), fld["path"], v))
                if "timestamp_path" in js:
                    v, ok = get(o, js["timestamp_path"])
                    if not (isinstance(v, str) and v.endswith("Z") and "T" in v):
                        bad.append("%s: timestamp %r" % (name, v))
            print("%s: %d messages" % (name, n))
            if n == 0:
                bad.append("%s: no message on %s" % (name, inp["topics"]))
    for b in bad[:20]:
        print(b)
    return 1 if bad else 0


if __name__ == "__main__":
    if sys.argv[1] == "record":
        sys.exit(record(sys.argv[2], sys.argv[3], sys.argv[4:]))
    sys.exit(telegraf(sys.argv[2], sys.argv[3]))
