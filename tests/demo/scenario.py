#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""The scour timeline of a bridge-sim scenario file (bridge-sim(1), SCENARIO FILES), for the
demo's summary (format.py) and test_demo.sh: when the depth changes, in seconds from the start
of the run. Only what moves the depth or the clock is read (healthy, run/hold, scour D [ramp
DURATION]); a ramp moves in 0.5 m steps spread evenly over its duration, the first step at its
start, as bridge-sim does. As a program: prints "t_s depth_m" lines, one per change."""
import re
import sys

UNITS = {"": 1.0, "s": 1.0, "min": 60.0, "h": 3600.0, "d": 86400.0}
STEP_M = 0.5  # the model's mesh


def duration(words):
    m = re.fullmatch(r"([0-9.]+)\s*(s|min|h|d)?", " ".join(words))
    if not m:
        raise ValueError("not a duration: %r" % " ".join(words))
    return float(m.group(1)) * UNITS[m.group(2) or ""]


def timeline(path):
    """[(t_s, depth_m)] at each change of depth, and the run's end (s)."""
    t, depth, steps = 0.0, 0.0, []
    for line in open(path):
        w = line.split("#", 1)[0].split()
        if not w:
            continue
        if w[0] == "healthy":
            if depth != 0.0:
                steps.append((t, 0.0))
            depth = 0.0
            t += duration(w[1:])
        elif w[0] in ("run", "hold"):
            t += duration(w[1:])
        elif w[0] == "temperature" and "ramp" in w:
            t += duration(w[w.index("ramp") + 1:][:2] if "every" not in w else
                          w[w.index("ramp") + 1:w.index("every")])
        elif w[0] == "scour":
            to = float(w[1])
            if "ramp" not in w:
                steps.append((t, to))
                depth = to
                continue
            dur = duration(w[3:])
            n = max(1, round(abs(to - depth) / STEP_M))
            for k in range(n):
                steps.append((t + k * dur / n, depth + (k + 1) * (to - depth) / n))
            depth = to
            t += dur
    return steps, t


def first_at(steps, depth_m):
    """The first time (s) the depth is at least depth_m, or None."""
    return next((t for t, d in steps if d >= depth_m - 1e-9), None)


if __name__ == "__main__":
    steps, end = timeline(sys.argv[1])
    for t, d in steps:
        print("%.0f %.1f" % (t, d))
    print("%.0f end" % end)
