#!/usr/bin/env python3
"""make demo: turns `mosquitto_sub -v` output of scourd's topics into what an operator reads:
one line per window (time, f, MSR, change against the baseline, class), the alerts as they
are raised and cleared (the `alert` events) and, when it changes, the set of active alerts (the
retained `alerts` document). Reads standard input, writes standard output, line-buffered."""
import json
import sys

COLOURS = {"scour": "\033[1;31m", "warming": "\033[33m", "cooling": "\033[36m",
           "refilling": "\033[35m", "indeterminate": "\033[33m", "normal": "\033[32m"}
tty = sys.stdout.isatty()


def paint(cls, text):
    if not tty or cls not in COLOURS:
        return text
    return COLOURS[cls] + text + "\033[0m"


def pct(change):
    return "%+6.2f %%" % (100 * change["rel"]) if change else "   --   "


active = None  # the last active set shown
# df and dMSR are against the commissioning baseline; a class decided against the scoured state
# (the scour episode: warming, cooling or refilling of a scoured bridge) says so
print("%-4s %-16s %-11s %-9s %-9s %-9s  %s" % ("win", "end (UTC)", "f (Hz)", "df", "MSR",
                                                "dMSR", "class"), flush=True)
print("%-4s %-16s %-11s %-9s %-9s %-9s" % ("", "", "", "vs base", "", "vs base"), flush=True)
for line in sys.stdin:
    topic, _, payload = line.rstrip("\n").partition(" ")
    kind = topic.rsplit("/", 1)[-1]
    if kind == "status":
        print("-- scourd is %s" % payload, flush=True)
        continue
    if not payload.startswith("{"):
        continue
    doc = json.loads(payload)
    if kind == "window":
        ch = doc.get("change") or {}
        cls = doc["class"]
        f = doc["f_mean"]
        m = doc["msr_mean"]
        print("%-4d %-16s %-11s %-9s %-9s %-9s  %s" % (
            doc["seq"], (doc.get("end_utc") or "")[:16].replace("T", " "),
            "%.4f" % f if f is not None else "--", pct(ch.get("f_vs_baseline")),
            "%.5f" % m if m is not None else "--", pct(ch.get("msr_vs_baseline")),
            paint(cls, cls + (" (masking)" if doc.get("masking") else "") +
                  (" vs scoured state" if doc.get("class_against") == "scoured_state" else ""))),
            flush=True)
    elif kind == "alerts":
        now = ", ".join("%s #%d [%s]" % (a["class"], a["alert_id"], a["severity"])
                        for a in doc["active"]) or "none"
        if now != active:
            print("   === active: %s" % now, flush=True)
            active = now
    elif kind == "alert":
        ev = doc["event"]
        if ev == "updated":
            continue
        tag = "ALERT %s" % ev.upper()
        print(paint(doc["class"], "   >>> %s #%d [%s] %s: %s" % (
            tag, doc["alert_id"], doc["severity"], doc["class"], doc["message"])), flush=True)
