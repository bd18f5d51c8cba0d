#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""Reads `mosquitto_sub -v` output and checks what scourd published.

usage: mqtt_check.py FILE [--windows N] [--classes c1,c2,...] [--alerts e1:c1,...]
                          [--status s1,s2,...] [--fields f1,f2,...]
Window messages are de-duplicated by msg_id (QoS 1 is at least once); then there must be
exactly N, with seq strictly increasing by 1, in publication order, each with the fields named.
--classes: the window classes in order; --alerts: the alert events as event:class in order;
--raise-clear: the same without the "updated" events; --status: the status payloads in order. Prints a one-line summary; exit 1 with a reason."""
import json
import sys
import argparse

ap = argparse.ArgumentParser()
ap.add_argument("file")
ap.add_argument("--windows", type=int)
ap.add_argument("--first-seq", type=int, default=1)
ap.add_argument("--classes")
ap.add_argument("--alerts")
ap.add_argument("--status")
ap.add_argument("--raise-clear", help="raised/cleared alert events as event:class, in order")
ap.add_argument("--fields", default="seq,start,end,f_mean,f_std,msr_mean,msr_std,n_segments,class")
a = ap.parse_args()

wins, alerts, status, seen = [], [], [], set()
dups = 0
for line in open(a.file, errors="replace"):
    line = line.rstrip("\n")
    if " " not in line:
        topic, payload = line, ""
    else:
        topic, payload = line.split(" ", 1)
    if payload == "(null)":  # mosquitto_sub -v prints an empty payload so
        payload = ""
    kind = topic.rsplit("/", 1)[-1]
    if kind == "status":
        status.append(payload)
        continue
    if kind not in ("window", "alert") or not payload:
        continue
    doc = json.loads(payload)
    if doc["msg_id"] in seen:
        dups += 1
        continue
    seen.add(doc["msg_id"])
    (wins if kind == "window" else alerts).append(doc)


def fail(msg):
    print("mqtt_check: FAIL: " + msg)
    sys.exit(1)


seqs = [w["seq"] for w in wins]
if a.windows is not None:
    if len(wins) != a.windows:
        fail("%d window messages, expected %d (seqs %s)" % (len(wins), a.windows, seqs))
    want = list(range(a.first_seq, a.first_seq + a.windows))
    if seqs != want:
        fail("window seqs %s, expected %s" % (seqs, want))
for w in wins:
    missing = [f for f in a.fields.split(",") if f not in w]
    if missing:
        fail("window %s lacks %s" % (w.get("seq"), missing))
classes = [w["class"] for w in wins]
if a.classes and classes != a.classes.split(","):
    fail("classes %s, expected %s" % (classes, a.classes.split(",")))
ev = ["%s:%s" % (x["event"], x["class"]) for x in alerts]
if a.alerts and ev != a.alerts.split(","):
    fail("alerts %s, expected %s" % (ev, a.alerts.split(",")))
rc = [e for e in ev if not e.startswith("updated:")]
if a.raise_clear and rc != a.raise_clear.split(","):
    fail("raised/cleared %s, expected %s" % (rc, a.raise_clear.split(",")))
if a.status and status != a.status.split(","):
    fail("status %s, expected %s" % (status, a.status.split(",")))
print("mqtt_check: %d windows (seq %s..%s), classes %s, alerts %s, status %s, %d duplicates "
      "removed" % (len(wins), seqs[0] if seqs else "-", seqs[-1] if seqs else "-",
                   ",".join(classes), ",".join(ev), ",".join(status), dups))
