#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# bridge-sim run on long work (issue 13, item 6):
#  - progress: with stderr on a pseudo-terminal the run keeps a '\r' status line whose percent
#    and simulated time increase, whose rate and ETA are numbers, that ends at 100 % with the
#    whole duration and a newline; the CSV is unchanged by it; none with stderr on a file, none
#    with --quiet on the terminal; --progress forces it onto a file;
#  - signals: SIGTERM in the middle of a long --csv run and SIGINT in a long --candump run:
#    exit status 143 / 130, every CSV line has the header's 4 columns of numbers, every candump
#    line parses and decodes (the drivers' parser, test_drv_candump --decode-log), the file ends
#    with a newline, stderr says how far it got and that time is the last sample's time stamp
#    plus one sample period (the candump frame counts are exactly those of that many samples);
#    SIGTERM while --snr holds the first samples for the noise calibration still writes them.
source "$(dirname "$0")/../lib/itest.sh"
itest_need "$SIM"


# ---- progress on a terminal ----------------------------------------------------------------
# 1000 s of direct Wilson-theta is about 1 s here: several lines at 4 a second.
if on_pty "$tmp/tty.txt" /dev/null "$SIM" run --duration 1000 --seed 2 --csv "$tmp/p.csv"; then
    tap_ok "run with stderr on a terminal exits 0"
else
    tap_fail "run with stderr on a terminal exits 0" "$(cat "$tmp/tty.txt")"
fi
tap_check "progress line on a terminal: percent and time increase, rate and ETA, 100 %, newline" \
    "$PY" - "$tmp/tty.txt" <<'PY'
import re, sys
raw = open(sys.argv[1], "rb").read().decode()
# the terminal's line discipline turns '\n' into '\r\n'
assert raw.endswith("\n"), repr(raw[-80:])
parts = [x for x in re.split(r"[\r\n]+", raw) if x.strip()]
pat = re.compile(r"bridge-sim run: +(\d+\.\d) %  +(\d+\.\d) / (\d+\.\d) s  x (\d+(?:\.\d+)?) "
                 r"real time  elapsed (\d+):(\d\d):(\d\d)  ETA (\d+):(\d\d):(\d\d) *$")
rows = []
for x in parts:
    m = pat.match(x)
    assert m, "not a progress line: %r" % x
    rows.append([float(g) for g in m.groups()])
assert len(rows) >= 3, "only %d progress lines: %r" % (len(rows), raw)
assert raw.count("\r") >= len(rows), "lines are not rewritten with \\r"
pct = [r[0] for r in rows]
done = [r[1] for r in rows]
assert all(b > a for a, b in zip(pct, pct[1:])), pct
assert all(b > a for a, b in zip(done, done[1:])), done
assert all(r[2] == 1000.0 for r in rows), rows
assert all(r[3] > 0 for r in rows), [r[3] for r in rows]
for r in rows:  # percent agrees with done / total
    assert abs(r[0] - 100 * r[1] / r[2]) <= 0.051, r
eta = [3600 * r[7] + 60 * r[8] + r[9] for r in rows]
assert all(b <= a + 1 for a, b in zip(eta, eta[1:])), eta  # time left does not grow
assert pct[-1] == 100.0 and done[-1] == 1000.0 and eta[-1] == 0, rows[-1]
assert pct[0] < 100.0
PY
n=$(wc -l <"$tmp/p.csv")
[ "$n" -eq 100001 ] && tap_ok "CSV complete beside the progress line (100001 lines)" ||
    tap_fail "CSV complete beside the progress line (100001 lines)" "got $n"

# 500 s: about 0.5 s, two progress intervals
on_pty "$tmp/quiet.txt" /dev/null "$SIM" run --duration 500 --seed 2 --quiet --csv /dev/null
[ ! -s "$tmp/quiet.txt" ] && tap_ok "--quiet: nothing on the terminal" ||
    tap_fail "--quiet: nothing on the terminal" "$(head -c 300 "$tmp/quiet.txt")"

"$SIM" run --duration 500 --seed 2 --csv /dev/null 2>"$tmp/file.err"
[ ! -s "$tmp/file.err" ] && tap_ok "stderr on a file: no progress line" ||
    tap_fail "stderr on a file: no progress line" "$(head -c 300 "$tmp/file.err")"

"$SIM" run --duration 500 --seed 2 --progress --csv /dev/null 2>"$tmp/forced.err"
grep -q ' 100\.0 %  500\.0 / 500\.0 s' "$tmp/forced.err" &&
    tap_ok "--progress: the line on a file too, ending at 100 %" ||
    tap_fail "--progress: the line on a file too, ending at 100 %" "$(head -c 300 "$tmp/forced.err")"

# ---- signals ---------------------------------------------------------------------------------
# interrupt SIGNAL WAIT_FOR OUT ERR ARGS...: runs bridge-sim ARGS (stdout to OUT, stderr to
# ERR) with the default signal dispositions, waits until file WAIT_FOR has 200 kB (or 1 s when
# WAIT_FOR is '-'), sends SIGNAL, prints the exit status (negative: killed by a signal).
interrupt() {
    "$PY" - "$@" <<'PY'
import os, signal, subprocess, sys, time
sig, wait_for, out, err = sys.argv[1:5]
argv = [os.environ["SIM"]] + sys.argv[5:]
p = subprocess.Popen(argv, stdout=open(out, "wb"), stderr=open(err, "wb"),
                     preexec_fn=lambda: [signal.signal(s, signal.SIG_DFL)
                                         for s in (signal.SIGINT, signal.SIGTERM)])
t0 = time.monotonic()
while time.monotonic() - t0 < 20 and p.poll() is None:
    if wait_for == "-":
        if time.monotonic() - t0 >= 1.0:
            break
    elif os.path.exists(wait_for) and os.path.getsize(wait_for) >= 200000:
        break
    time.sleep(0.02)
p.send_signal(getattr(signal, sig))
try:
    print(p.wait(timeout=20))
except subprocess.TimeoutExpired:
    p.kill()
    print("timeout")
PY
}
export SIM

# check_stop NAME ERR STATUS WANT_STATUS: the exit status and the message's form
check_stop() {
    local name=$1 err=$2 st=$3 want=$4
    if [ "$st" = "$want" ] && grep -qE '^bridge-sim run: interrupted by SIG(TERM|INT) at [0-9]+\.[0-9]{3} s of [0-9.]+ s \([0-9.]+ %\); output ends with a complete line$' "$err"; then
        tap_ok "$name: exit status $want and 'interrupted at T s of D s' on stderr"
    else
        tap_fail "$name: exit status $want and 'interrupted at T s of D s' on stderr" \
            "exit status $st; stderr: $(head -c 400 "$err")"
    fi
}

# A day of CSV, SIGTERM after 200 kB.
st=$(interrupt SIGTERM "$tmp/day.csv" "$tmp/o1" "$tmp/e1" run --duration 86400 --seed 5 \
    --csv "$tmp/day.csv")
check_stop "SIGTERM, --csv" "$tmp/e1" "$st" 143
tap_check "SIGTERM, --csv: every line complete, the reported time = last t_s + 1/fs" \
    "$PY" - "$tmp/day.csv" "$tmp/e1" <<'PY'
import re, sys
data = open(sys.argv[1], "rb").read()
assert data.endswith(b"\n"), "last line torn: %r" % data[-80:]
lines = data.decode().split("\n")[:-1]
head = lines[0].split(",")
assert head == ["t_s", "s1_ms2", "s2_ms2", "s3_ms2"], head
assert len(lines) > 1000, len(lines)
for k, l in enumerate(lines[1:]):
    f = l.split(",")
    assert len(f) == len(head), (k, l)
    v = [float(x) for x in f]
    assert abs(v[0] - k / 100.0) < 5e-7, (k, l)
m = re.search(r"interrupted by SIGTERM at ([0-9.]+) s of ([0-9.]+) s \(([0-9.]+) %\)",
              open(sys.argv[2]).read())
t, dur, pct = float(m[1]), float(m[2]), float(m[3])
last = float(lines[-1].split(",")[0])
assert dur == 86400 and abs(pct - 100 * t / dur) < 0.051, (t, dur, pct)
assert abs(t - (last + 0.01)) < 1e-6, (t, last)
assert t < dur / 2, "not interrupted mid-run: %g" % t
PY

# A day of candump, SIGINT after 200 kB.
st=$(interrupt SIGINT "$tmp/day.log" "$tmp/o2" "$tmp/e2" run --duration 86400 --seed 5 \
    --candump "$tmp/day.log")
check_stop "SIGINT, --candump" "$tmp/e2" "$st" 130
if [ -x "$DEC" ]; then
    "$DEC" --decode-log "$tmp/day.log" >"$tmp/day.dec" 2>&1
    dst=$?
    tap_check "SIGINT, --candump: every line parses and decodes, frame counts match the time" \
        "$PY" - "$tmp/day.log" "$tmp/day.dec" "$dst" "$tmp/e2" <<'PY'
import math, re, sys
data = open(sys.argv[1], "rb").read()
assert data.endswith(b"\n"), "last line torn: %r" % data[-80:]
dec = open(sys.argv[2]).read().split("\n")[:-1]
assert sys.argv[3] == "0" and not [d for d in dec if d.startswith("error")], \
    "decoder: status %s, %r" % (sys.argv[3], [d for d in dec if d.startswith("error")][:3])
lines = data.decode().split("\n")[:-1]
assert len(dec) == len(lines), (len(dec), len(lines))
pat = re.compile(r"^\((\d{10})\.(\d{6})\) vcan0 [0-9A-F]{3}#[0-9A-F]*$")
for l in lines:
    assert pat.match(l), l
m = re.search(r"interrupted by SIGINT at ([0-9.]+) s of ([0-9.]+) s", open(sys.argv[4]).read())
t = float(m[1])
n = round(t * 100)
ns = sum(d.startswith("samples ") for d in dec)
nst = sum(d.startswith("status ") for d in dec)
assert (ns, nst) == (3 * math.ceil(n / 2), 3 * (n // 100)), (t, n, ns, nst)
m = pat.match(lines[-1])
last = int(m[1]) + int(m[2]) * 1e-6 - 1767225600
assert abs(t - (last + 0.01)) < 1e-5, (t, last)  # a frame's time is its last sample's
assert 10 < t < 43200, t
PY
else
    tap_fail "drivers' decoder available" "missing $DEC"
fi

# SNR 20 with a one-hour noise window: nothing is written before the signal; after it, all the
# samples taken in are, with their noise.
st=$(interrupt SIGTERM - "$tmp/o3" "$tmp/e3" run --duration 86400 --seed 5 --snr 20 \
    --noise-window 3600 --csv "$tmp/cal.csv")
check_stop "SIGTERM in the noise window" "$tmp/e3" "$st" 143
tap_check "SIGTERM in the noise window: the held samples are written, complete" \
    "$PY" - "$tmp/cal.csv" "$tmp/e3" <<'PY'
import re, sys
data = open(sys.argv[1], "rb").read()
assert data.endswith(b"\n")
lines = data.decode().split("\n")[1:-1]
t = float(re.search(r"at ([0-9.]+) s of", open(sys.argv[2]).read())[1])
assert len(lines) == round(t * 100) and len(lines) > 100, (len(lines), t)
assert all(len(l.split(",")) == 4 for l in lines)
PY

tap_done
