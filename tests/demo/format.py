#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""make demo: turns `mosquitto_sub -v` output of scourd's topics into what an operator reads:
one line per window (time, f, MSR, change against the baseline, class), the alerts as they
are raised and cleared (the `alert` events) and, when it changes, the set of active alerts (the
retained `alerts` document). Reads standard input, writes standard output, line-buffered.

With --hours H --scenario FILE (the weather scenario: 259 windows, too many to read one by
one): one line per H hours of windows instead (measured and compensated f and MSR, the nodes'
temperatures, the compensation's state, the classes seen), every alert raised or cleared on a
line of its own as it comes, and at the end the alerts against the scenario's scour timeline
(scenario.py)."""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

COLOURS = {"scour": "\033[1;31m", "warming": "\033[33m", "cooling": "\033[36m",
           "refilling": "\033[35m", "indeterminate": "\033[33m", "normal": "\033[32m"}
tty = sys.stdout.isatty()


def paint(cls, text):
    if not tty or cls not in COLOURS:
        return text
    return COLOURS[cls] + text + "\033[0m"


def pct(change):
    return "%+6.2f %%" % (100 * change["rel"]) if change else "   --   "




def per_window():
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


def utc_s(iso):
    """s since 1970 of scd_report's "2026-01-01T00:16:40.010Z"."""
    import calendar
    import time
    return calendar.timegm(time.strptime(iso[:19], "%Y-%m-%dT%H:%M:%S")) + float(iso[19:-1] or 0)


def summary(hours, scenario_path):
    import scenario
    steps, _ = scenario.timeline(scenario_path)
    block, t0, win_s, windows, events = [], None, None, 0, []
    active = []
    print("%-11s %-7s %-15s %-17s %-11s %-22s %s" % (
        "until (UTC)", "windows", "f (Hz) meas/comp", "MSR meas/comp", "T (degC)",
        "compensation", "classes"), flush=True)

    def flush_block():
        if not block:
            return
        mean = lambda v: sum(v) / len(v) if v else None
        fm = mean([d["f_mean"] for d in block if d["f_mean"] is not None])
        mm = mean([d["msr_mean"] for d in block if d["msr_mean"] is not None])
        fc, mc, temps, st, cls = [], [], [], {}, {}
        for d in block:
            c = d.get("compensation") or {}
            base = (d.get("baseline") or {}).get("stats") or {}
            if c.get("status") == "compensated" and base:
                fc.append(base["f_mean"] * (1 + c["f_comp_rel"]))
                mc.append(base["msr_mean"] * (1 + c["msr_comp_rel"]))
            temps += [v for v in (d.get("temp_c") or {}).values() if v is not None]
            s = c.get("status", "off")
            if s == "training":
                s = "training %d/%d" % (c["training_windows"], c["training_needed"])
            st[s.split(" ")[0]] = s
            cls[d["class"]] = cls.get(d["class"], 0) + 1
        num = lambda v, f: f % v if v is not None else "--"
        print("%-11s %-7s %-15s %-17s %-11s %-22s %s" % (
            block[-1]["end_utc"][5:16].replace("T", " "),
            "%d-%d" % (block[0]["seq"], block[-1]["seq"]),
            num(fm, "%.3f") + "/" + num(mean(fc), "%.3f"),
            num(mm, "%.4f") + "/" + num(mean(mc), "%.4f"),
            "%.1f..%.1f" % (min(temps), max(temps)) if temps else "--",
            ", ".join(st.values()),
            ", ".join(paint(k, "%s %d" % (k, n)) for k, n in cls.items())), flush=True)
        block.clear()

    for line in sys.stdin:
        topic, _, payload = line.rstrip("\n").partition(" ")
        kind = topic.rsplit("/", 1)[-1]
        if not payload.startswith("{"):
            continue
        doc = json.loads(payload)
        if kind == "window" and doc.get("complete"):
            t = utc_s(doc["end_utc"])
            if t0 is None:
                t0 = utc_s(doc["start_utc"])
                win_s = t - t0
            if block and int((t - t0 - 1) // (3600 * hours)) != \
                    int((utc_s(block[-1]["end_utc"]) - t0 - 1) // (3600 * hours)):
                flush_block()
            block.append(doc)
            windows += 1
            last = doc
        elif kind == "alert" and doc["event"] in ("raised", "cleared"):
            t = last["end_utc"][5:16].replace("T", " ")
            print(paint(doc["class"], "   >>> %s window %d: %s alert #%d %s [%s]%s" % (
                t, doc["seq"], doc["class"], doc["alert_id"], doc["event"], doc["severity"],
                ": " + doc["message"] if doc["class"] == "scour" else "")), flush=True)
            events.append((doc["seq"], t, doc["class"], doc["alert_id"], doc["event"],
                           (last.get("compensation") or {}).get("status", "off")))
        elif kind == "alerts":
            active = ["%s #%d" % (a["class"], a["alert_id"]) for a in doc["active"]]
    flush_block()
    if t0 is None:
        print("no windows")
        return
    print()
    print("%d windows. The scenario (%s): the pier's scour" % (windows,
                                                               os.path.basename(scenario_path)))
    clock = lambda s: __import__("time").strftime("%m-%d %H:%M", __import__("time").gmtime(t0 + s))
    for t, d in steps:
        print("  %.1f m from %s (window %d)" % (d, clock(t), int(t // win_s) + 1))
    flood = scenario.first_at(steps, 0.5)
    raised = [e for e in events if e[4] == "raised"]
    before = [e for e in raised if flood is None or e[0] * win_s <= flood]
    print("Alerts raised before the flood: %d (%s)" % (len(before), ", ".join(sorted(
        {"%s %s" % (e[2], "in training" if e[5] == "training" else "compensated")
         for e in before})) or "none"))
    print("  (until the compensation is trained, [compensation] training_h of windows, the verdict "
          "is the uncompensated one,\n  and the daily cycle of f and the MSR reads as warming, "
          "refilling or indeterminate)")
    for e in raised:
        if flood is not None and e[0] * win_s > flood:
            print("Raised after the flood began: %s #%d at %s (window %d)" % (e[2], e[3], e[1],
                                                                             e[0]))
    print("Active at the end: %s" % (", ".join(active) or "none"))


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "--hours" and sys.argv[3] == "--scenario":
        summary(float(sys.argv[2]), sys.argv[4])
    else:
        per_window()
