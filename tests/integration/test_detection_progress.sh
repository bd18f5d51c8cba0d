#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# The detection study (tests/bench/bench_all_detection) on long work (issue 13, item 6): with
# stderr on a pseudo-terminal its model check and its segment pools each keep a '\r' progress
# line (the same sim_progress line as bridge-sim run) whose percent and simulated time increase
# and that ends at 100 % of the phase's total with a newline, while stdout keeps the tables;
# nothing on stderr when it is a file, nothing with --quiet on the terminal. A tiny study
# (--pool-cap 6 --runs 1: figures without meaning) keeps it to a few seconds.
source "$(dirname "$0")/../lib/itest.sh"
itest_need "$STUDY"


if on_pty "$tmp/tty.txt" "$tmp/out.txt" "$STUDY" --quick --pool-cap 6 --runs 1; then
    tap_ok "tiny study with stderr on a terminal exits 0"
else
    tap_fail "tiny study with stderr on a terminal exits 0" "$(tail -5 "$tmp/out.txt"; cat "$tmp/tty.txt")"
fi
tap_check "progress lines of the model check and the segment pools, each up to 100 %" \
    "$PY" - "$tmp/tty.txt" "$tmp/out.txt" <<'PY'
import re, sys
raw = open(sys.argv[1], "rb").read().decode()
out = open(sys.argv[2]).read()
assert raw.endswith("\n"), repr(raw[-80:])
pat = re.compile(r"bench_all_detection: (model check|segment pools): +(\d+\.\d) %  +(\d+\.\d) / "
                 r"(\d+\.\d) s  x (\d+(?:\.\d+)?|-) real time  elapsed \d+:\d\d:\d\d  "
                 r"ETA (\d+:\d\d:\d\d|--:--:--) *$")
phases = {}
for x in re.split(r"[\r\n]+", raw):
    if not x.strip():
        continue
    m = pat.match(x)
    assert m, "not a progress line: %r" % x
    # no rate and no ETA yet only while nothing is done (a loaded machine: the first line
    # can come before the first segment is finished)
    assert (m[5] == "-") == (float(m[3]) == 0) and (m[6] == "--:--:--") == (m[5] == "-"), x
    phases.setdefault(m[1], []).append([float(m[2]), float(m[3]), float(m[4]),
                                        float(m[5]) if m[5] != "-" else 0.0])
assert list(phases) == ["model check", "segment pools"], list(phases)
# the pools' total is the study's own count of segments x 100 s
nseg = int(re.search(r"^pools: \d+ states, (\d+) segments", out, re.M)[1])
totals = {"model check": 2 * 3 * (50 + 300), "segment pools": 100 * nseg}
for ph, rows in phases.items():
    pct = [r[0] for r in rows]
    done = [r[1] for r in rows]
    assert all(b >= a for a, b in zip(pct, pct[1:])), (ph, pct)
    assert all(b >= a for a, b in zip(done, done[1:])), (ph, done)
    assert all(r[2] == totals[ph] and (r[3] > 0) == (r[1] > 0) for r in rows), (ph, rows)
    assert pct[-1] == 100.0 and done[-1] == totals[ph], (ph, rows[-1])
    assert len(rows) >= 2, (ph, rows)
# each phase's lines end with a newline before the next phase
assert re.search(r"model check: 100\.0 %[^\r\n]*\r?\n", raw), raw
# the tables are still on stdout, without progress lines
assert "goal (SNR 20" in out and "\r" not in out and "ETA" not in out
PY

"$STUDY" --check >"$tmp/check.out" 2>"$tmp/check.err"
[ ! -s "$tmp/check.err" ] && grep -q '^model check: ' "$tmp/check.out" &&
    tap_ok "stderr on a file: no progress line" ||
    tap_fail "stderr on a file: no progress line" "$(head -c 300 "$tmp/check.err")"

on_pty "$tmp/quiet.txt" "$tmp/quiet.out" "$STUDY" --check --quiet
[ ! -s "$tmp/quiet.txt" ] && tap_ok "--quiet: nothing on the terminal" ||
    tap_fail "--quiet: nothing on the terminal" "$(head -c 300 "$tmp/quiet.txt")"

tap_done
