#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# scour-analyze in CSV mode: a 3-DOF response made here by numpy/scipy (exact ZOH discretisation,
# scipy.signal.cont2discrete; expected frequencies and shapes from scipy.linalg.eigh of the
# undamped problem: an implementation independent of dsp/), the koma shear-frame record when
# present, the plots (format by the file name), malformed CSV lines, the parameters scourd's
# config gives (estimator, Welch overlap, lengths following the rate), headers that are not
# accelerations, --windows with the decision's classes and no cap, and bad options.
# The bridge-sim records (rate from the time column, --csv equal to --candump) are in
# test_analyze_sim.sh.
source "$(dirname "$0")/../lib/itest.sh"
itest_need "$SA"

# ---- generator: 3-DOF chain, fs 50 Hz, 2000 s; columns time,a1,a2,a3 with a header ----------
$PY - "$tmp" <<'PY' || { echo "generator failed"; exit 1; }
import sys, numpy as np
from scipy import linalg, signal
out = sys.argv[1]
m = np.diag([1.0, 1.5, 0.8]); k = [120.0, 90.0, 60.0]
K = np.array([[k[0] + k[1], -k[1], 0], [-k[1], k[1] + k[2], -k[2]], [0, -k[2], k[2]]])
w2, phi = linalg.eigh(K, m)
f = np.sqrt(w2) / (2 * np.pi)
wa, wb = 2 * np.pi * f[0], 2 * np.pi * f[2]; z = 0.01
C = 2 * z * wa * wb / (wa + wb) * m + 2 * z / (wa + wb) * K
Mi = np.linalg.inv(m)
A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Mi @ K, -Mi @ C]])
B = np.vstack([np.zeros((3, 3)), Mi])
Cout = np.hstack([-Mi @ K, -Mi @ C]); D = Mi
fs, n, burn = 50.0, 100000, 5000
Ad, Bd, Cd, Dd, _ = signal.cont2discrete((A, B, Cout, D), 1 / fs, method="zoh")
u = np.random.default_rng(42).standard_normal((n + burn, 3))
_, y, _ = signal.dlsim((Ad, Bd, Cd, Dd, 1 / fs), u)
y = y[burn:]
t = np.arange(n) / fs
with open(f"{out}/rec.csv", "w") as fo:
    fo.write("time_s,a1,a2,a3\n")
    for i in range(n):
        fo.write(f"{t[i]:.2f},{y[i,0]:.9g},{y[i,1]:.9g},{y[i,2]:.9g}\n")
# the same chain at 12 Hz for 2000 s, the time printed to 6 decimals (0.083333, ...), so the
# rate has to be recovered from rounded times; header t_s as bridge-sim writes it
fs, n = 12.0, 24000
Ad, Bd, Cd, Dd, _ = signal.cont2discrete((A, B, Cout, D), 1 / fs, method="zoh")
u = np.random.default_rng(7).standard_normal((n + burn, 3))
_, y, _ = signal.dlsim((Ad, Bd, Cd, Dd, 1 / fs), u)
y = y[burn:]
with open(f"{out}/rec12.csv", "w") as fo:
    fo.write("t_s,a1,a2,a3\n")
    for i in range(n):
        fo.write(f"{i / fs:.6f},{y[i,0]:.9g},{y[i,1]:.9g},{y[i,2]:.9g}\n")
with open(f"{out}/expect.txt", "w") as fo:
    fo.write(" ".join(f"{v:.6f}" for v in f) + "\n")
    fo.write(f"{phi[0,0] / phi[1,0]:.6f} {phi[2,0] / phi[1,0]:.6f}\n")
    fo.write(",".join(f"{v:.6f}" for v in phi[:, 0]) + "\n")
PY
read -r F1 F2 F3 < <(sed -n 1p "$tmp/expect.txt")
read -r MSR S3 < <(sed -n 2p "$tmp/expect.txt")
REF=$(sed -n 3p "$tmp/expect.txt")

# ---- per-segment and per-window JSON ---------------------------------------------------------
# The rate comes from the time column (50 Hz); 10 segments of 200 s make one window (scourd's
# default segments_per_window).
args=(--csv "$tmp/rec.csv" --columns 2,3,4 --segment 200 --band 0.4:1.2 --ref-shape "$REF")
if "$SA" "${args[@]}" --json >"$tmp/out.json" 2>"$tmp/err.txt"; then
    tap_ok "scour-analyze --json runs on the generated record"
else
    tap_fail "scour-analyze --json runs on the generated record" "$(cat "$tmp/err.txt")"
fi
# 10 segments of 200 s: window mean within 0.5 % of f1, MSR and S3/S2 within 3 % (per-segment
# scatter at 200 s and 1 % damping is about 0.4 % in f and 1.5 % in MSR; 10 segments average it)
check_json() {
    $PY - "$tmp/out.json" "$F1" "$MSR" "$S3" <<'PY'
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
f1, msr, s3 = map(float, sys.argv[2:5])
seg = [l for l in lines if l["type"] == "segment"]
win = [l for l in lines if l["type"] == "window"]
assert len(seg) == 10 and all(s["valid"] for s in seg), seg
assert all("f_hz" in s and "msr" in s and "msr_s3" in s and "sv_ratio" in s for s in seg)
assert all(s["mac"] >= 0.99 for s in seg), [s["mac"] for s in seg]  # well-separated mode
assert len(win) == 1 and win[0]["complete"] and win[0]["n_segments"] == 10, win
w = win[0]
assert w["n_invalid"] == 0 and w["class"] == "baseline" and len(w["segments"]) == 10, w
err = lambda a, b: abs(a / b - 1)
q = w["quality"]["msr_s3"]
print(f"f_mean {w['f_mean']:.5f} (expect {f1:.5f}), msr_mean {w['msr_mean']:.4f} ({msr:.4f}),"
      f" msr_s3 {q:.4f} ({s3:.4f}), f_std {w['f_std']:.5f}")
assert err(w["f_mean"], f1) < 0.005
assert err(w["msr_mean"], msr) < 0.03 and err(q, s3) < 0.03
assert w["f_std"] > 0 and w["msr_std"] > 0
PY
}
tap_check "window f/MSR/S3 match the eigen solution (0.5 %, 3 %), MAC >= 0.99" check_json

# ---- the parameters are scourd's: its defaults (issue 12: --csv had svd and lround) -----------
# scourd.conf(5): msr_estimator cross; noverlap = floor(welch_overlap * welch_nperseg); at a
# rate that is not sample_rate_hz the Welch lengths keep their duration (2048 / 8192 at 100 Hz:
# 1024 / 4096 at 50 Hz), unless given.
check_params() { # JSON EXPECTED-PYTHON-DICT
    $PY - "$1" "$2" <<'PY'
import ast, json, sys
c = [json.loads(l) for l in open(sys.argv[1]) if '"config"' in l][0]
want = ast.literal_eval(sys.argv[2])
bad = {k: (c.get(k), v) for k, v in want.items() if c.get(k) != v}
print("config line:", c)
sys.exit(1 if bad else 0)
PY
}
tap_check "defaults of scourd: estimator cross, fs 50 Hz from the time column, Welch 1024/512/4096" \
    check_params "$tmp/out.json" "{'estimator': 'cross', 'fs_hz': 50.0, 'fs_from': 'time column', \
        'nperseg': 1024, 'noverlap': 512, 'nfft': 4096}"
"$SA" "${args[@]}" --json --overlap 0.6 --nperseg 2048 >"$tmp/ov.json" 2>"$tmp/ov.err"
tap_check "--overlap 0.6 of 2048: noverlap floor(1228.8) = 1228 as scourd, an explicit nperseg wins" \
    check_params "$tmp/ov.json" "{'nperseg': 2048, 'noverlap': 1228, 'nfft': 4096}"
# 12 Hz (scourd's 100 Hz defaults refused it: "a segment of 1000 samples is shorter than one
# Welch block of 2048"): 2048 * 0.12 = 245.8 -> 256, 8192 * 0.12 = 983 -> 1024; two windows of
# 10 segments of 100 s; f within 1 % of f1 (segment scatter about 1 % at 100 s, 20 segments)
"$SA" --csv "$tmp/rec12.csv" --band 0.4:1.2 --json >"$tmp/r12.json" 2>"$tmp/r12.err"
tap_check "12 Hz record: rate 12 from rounded times, Welch 256/128/1024" \
    check_params "$tmp/r12.json" "{'fs_hz': 12.0, 'nperseg': 256, 'noverlap': 128, 'nfft': 1024}"
tap_check "12 Hz record: two windows, f within 1 % of f1" $PY -c '
import json, sys
w = [o for o in map(json.loads, open(sys.argv[1])) if o["type"] == "window"]
print([x["f_mean"] for x in w], sys.argv[2])
assert len(w) == 2 and all(x["complete"] and abs(x["f_mean"] / float(sys.argv[2]) - 1) < 0.01 for x in w)
' "$tmp/r12.json" "$F1"
"$SA" "${args[@]}" --json --estimator svd >"$tmp/svd.json" 2>/dev/null
tap_check "--estimator svd sets [analysis] msr_estimator" \
    check_params "$tmp/svd.json" "{'estimator': 'svd'}"

# ---- --modes 3: all three modes within 1 % ---------------------------------------------------
"$SA" "${args[@]}" --json --modes 3 >"$tmp/modes.json" 2>/dev/null
check_modes() {
    $PY - "$tmp/modes.json" "$F1" "$F2" "$F3" <<'PY'
import json, sys
modes = [json.loads(l) for l in open(sys.argv[1])]
modes = [m for m in modes if m["type"] == "mode"]
want = list(map(float, sys.argv[2:5]))
assert len(modes) == 3, modes
got = sorted(m["f_hz"] for m in modes)
print("modes", got, "expected", want)
assert all(abs(g / w - 1) < 0.01 for g, w in zip(got, want))
assert all(len(m["shape_re"]) == 3 for m in modes)
PY
}
tap_check "--modes 3 finds the three modes (1 %)" check_modes

# ---- table output ----------------------------------------------------------------------------
"$SA" "${args[@]}" >"$tmp/table.txt" 2>/dev/null
tap_check "table output has 10 segment rows and 1 window row (class baseline)" \
    bash -c "[ \$(grep -c '^segment' '$tmp/table.txt') -eq 10 ] &&
             [ \$(grep -cE '^1 +2000.0 s .* 10/10  baseline\$' '$tmp/table.txt') -eq 1 ]"

# ---- --plot: the format follows the file name ---------------------------------------------------
"$SA" "${args[@]}" --plot "$tmp/sv.png" >/dev/null 2>"$tmp/plot.err"
check_png() {
    file "$tmp/sv.png" | grep -q 'PNG image data' && [ "$(stat -c %s "$tmp/sv.png")" -gt 10000 ]
}
tap_check "--plot x.png writes a PNG (file magic, > 10 kB)" check_png
"$SA" "${args[@]}" --plot "$tmp/sv.svg" >/dev/null 2>&1
tap_check "--plot x.svg writes SVG (it wrote PNG data)" \
    bash -c "file '$tmp/sv.svg' | grep -q 'SVG' && grep -q '<svg' '$tmp/sv.svg'"
"$SA" "${args[@]}" --plot "$tmp/sv.PDF" >/dev/null 2>&1
tap_check "--plot x.PDF writes a PDF" bash -c "head -c 5 '$tmp/sv.PDF' | grep -q '%PDF-'"
"$SA" "${args[@]}" --plot "$tmp/sv.gif" >/dev/null 2>"$tmp/gif.err"
rc=$?
tap_check "--plot x.gif is refused: exit 64 (EX_USAGE), no file" \
    bash -c "[ $rc -eq 64 ] && [ ! -e '$tmp/sv.gif' ] && grep -q 'png, .svg or .pdf' '$tmp/gif.err'"

# ---- malformed lines: counted, reported with line numbers, never used -------------------------
# line 1 is the header; data row i is line i + 1. With a time column the rows of bad lines are
# missing samples, as lost frames are in scourd: one-sample gaps (segment 0: rows 999, 1999, 2999
# of the 10000) are bridged by the default interpolation (max_gap_interp_samples = 4); with
# the strict settings (no interpolation, min_valid_fraction = 1) their segment is left out.
awk 'NR == 1001 { print "1,2,abc,4"; next } NR == 2001 { print "1,2"; next }
     NR == 3001 { print ""; next } { print }' "$tmp/rec.csv" >"$tmp/bad.csv"
"$SA" --csv "$tmp/bad.csv" --columns 2,3,4 --segment 200 --band 0.4:1.2 --json \
    >"$tmp/bad.json" 2>"$tmp/bad.err"
"$SA" --csv "$tmp/bad.csv" --columns 2,3,4 --segment 200 --band 0.4:1.2 --json \
    --set analysis.max_gap_interp_samples=0 --set analysis.min_valid_fraction=1 \
    >"$tmp/bads.json" 2>/dev/null
check_bad() {
    grep -q 'bad.csv:1001: malformed' "$tmp/bad.err" &&
        grep -q 'bad.csv:2001: malformed' "$tmp/bad.err" &&
        grep -q 'bad.csv:3001: malformed' "$tmp/bad.err" &&
        $PY - "$tmp/bad.json" "$tmp/bads.json" <<'PY'
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
s = [l for l in lines if l["type"] == "summary"][0]
seg = [l for l in lines if l["type"] == "segment"]
assert s["n_malformed"] == 3 and s["n_rows"] == 100000 and s["n_missing_rows"] == 3, s
assert seg[0]["valid"] and seg[0]["block_fraction"] == 1.0, seg[0]  # bridged
# the same f as its neighbour within 1 %: three interpolated samples of 10000 change nothing
assert abs(seg[0]["f_hz"] / seg[1]["f_hz"] - 1) < 0.01, (seg[0]["f_hz"], seg[1]["f_hz"])
strict = [json.loads(l) for l in open(sys.argv[2])]
seg = [l for l in strict if l["type"] == "segment"]
assert not seg[0]["valid"] and seg[0]["reason"] == "missing_samples", seg[0]
assert seg[0]["valid_fraction"] == 1 - 3 / 10000, seg[0]
assert seg[1]["valid"] and seg[1]["block_fraction"] == 1.0
PY
}
tap_check "malformed CSV lines counted, reported with line numbers, bridged (strict settings: their segment left out)" check_bad

# ---- rows the time column skips are missing samples; --set reaches any key of scourd.conf -------
# rows 15000-15004 (lines 15002-15006) removed: segment 1 (rows 10000-19999) has 5 missing
# samples per channel, more than the default interpolation bridges (4): the Welch blocks that
# hold the gap are left out of its average and the segment is still analysed (most of its
# blocks are whole); with [analysis] max_gap_interp_samples = 5 they are interpolated
# (scourd.conf(5)) and every block is used. --set of two [decision] keys gives two windows of
# 5 segments.
sed '15002,15006d' "$tmp/rec.csv" >"$tmp/gap.csv"
"$SA" --csv "$tmp/gap.csv" --columns 2,3,4 --segment 200 --band 0.4:1.2 --json >"$tmp/gap.json" 2>/dev/null
"$SA" --csv "$tmp/gap.csv" --columns 2,3,4 --segment 200 --band 0.4:1.2 --json \
    --set analysis.max_gap_interp_samples=5 --segments-per-window 5 \
    --set decision.min_window_segments=5 --set decision.baseline_windows=2 >"$tmp/gapi.json" \
    2>/dev/null
tap_check "a 5-row gap in the times: its Welch blocks left out of segment 1; interpolated with --set; --set decision keys" \
    $PY - "$tmp/gap.json" "$tmp/gapi.json" <<'PY'
import json, sys
a, b = ([json.loads(l) for l in open(f)] for f in sys.argv[1:3])
s = [x for x in a if x["type"] == "summary"][0]
assert s["n_rows"] == 100000 and s["n_missing_rows"] == 5 and s["n_malformed"] == 0, s
seg = [x for x in a if x["type"] == "segment"]
assert all(x["valid"] for x in seg), [x["reason"] for x in seg]
assert seg[1]["valid_fraction"] == 1 - 5 / 10000 and 0.5 <= seg[1]["block_fraction"] < 1, seg[1]
assert all(x["block_fraction"] == 1.0 for i, x in enumerate(seg) if i != 1), seg
seg = [x for x in b if x["type"] == "segment"]
win = [x for x in b if x["type"] == "window"]
assert all(x["valid"] and x["block_fraction"] == 1.0 for x in seg) and len(seg) == 10, \
    [x["reason"] for x in seg]
assert [w["n_segments"] for w in win] == [5, 5] and all(w["class"] == "baseline" for w in win), win
PY
exit_of() { "$SA" "$@" >/dev/null 2>&1; echo $?; }
tap_check "--set of a key scourd.conf does not have, or of a value it refuses: exit 64" \
    test "$(exit_of --csv "$tmp/rec.csv" --set decision.bogus=1)$(exit_of --csv "$tmp/rec.csv" \
        --set decision.baseline_windows=0)" = 6464

# ---- headers that do not name accelerations -------------------------------------------------------
printf 'depth_m,msr,f_hz\n0,0.09,1.42\n1,0.085,1.40\n' >"$tmp/cal.csv"
"$SA" --csv "$tmp/cal.csv" --fs 1 >/dev/null 2>"$tmp/cal.err"
rc=$?
tap_check "a header of other quantities (depth_m,msr,f_hz) is refused: exit 1" \
    bash -c "[ $rc -eq 1 ] && grep -q \"column 1 'depth_m' is not an acceleration\" '$tmp/cal.err'"
"$SA" --csv "$tmp/rec.csv" --columns 1,2,3 >/dev/null 2>"$tmp/tcol.err"
rc=$?
tap_check "selecting the time column as S1 is refused: exit 1" \
    bash -c "[ $rc -eq 1 ] && grep -q 'is the time column' '$tmp/tcol.err'"

# ---- bad options and bad records: the exit status and a message --------------------------------
bad_exit() { # NAME STATUS ARGS...: must exit with STATUS and say something on stderr
    local name=$1 want=$2; shift 2
    "$SA" "$@" >/dev/null 2>"$tmp/e.txt"
    local rc=$?
    if [ $rc -ne "$want" ]; then
        tap_fail "$name exits $want" "exit $rc: $(head -c 300 "$tmp/e.txt")"
    elif [ ! -s "$tmp/e.txt" ]; then
        tap_fail "$name prints a message"
    else
        tap_ok "$name exits $want with: $(head -c 100 "$tmp/e.txt" | head -1)"
    fi
}
tap_check "-h and --help print the usage, exit 0" \
    bash -c "'$SA' -h | grep -q '^usage: scour-analyze' && '$SA' --help | grep -q '^usage: scour-analyze'"
cut -d, -f2-4 "$tmp/rec.csv" >"$tmp/notime.csv"
bad_exit "no time column and no --fs" 1 --csv "$tmp/notime.csv"
bad_exit "--fs that disagrees with the time column" 1 --csv "$tmp/rec.csv" --fs 100
bad_exit "non-numeric --fs" 64 --csv "$tmp/rec.csv" --fs fifty
# option values as drivers/drv_text.h reads them
bad_exit "hexadecimal --fs (0x32)" 64 --csv "$tmp/rec.csv" --fs 0x32
bad_exit "--modes that is not an integer (2.0)" 64 --csv "$tmp/rec.csv" --modes 2.0
bad_exit "--ref-shape with a nan" 64 --csv "$tmp/rec.csv" --columns 2,3,4 --ref-shape 1,nan,1
bad_exit "reversed band" 64 --csv "$tmp/rec.csv" --band 3:1
bad_exit "band beyond Nyquist" 64 --csv "$tmp/rec.csv" --columns 2,3,4 --band 0.5:30
bad_exit "unknown option" 64 --csv "$tmp/rec.csv" --frobnicate
bad_exit "unknown estimator" 64 --csv "$tmp/rec.csv" --estimator magic
bad_exit "nperseg below scourd's range" 64 --csv "$tmp/rec.csv" --nperseg 4
bad_exit "column beyond the file" 1 --csv "$tmp/rec.csv" --columns 2,3,9
bad_exit "two columns" 64 --csv "$tmp/rec.csv" --columns 2,3
bad_exit "record shorter than one segment" 1 --csv "$tmp/rec.csv" --segment 5000
bad_exit "nonexistent file" 1 --csv "$tmp/nope.csv" --fs 50
bad_exit "nperseg longer than a segment" 64 --csv "$tmp/rec.csv" --segment 10
printf 'a,b,c\nx,y,z\n' >"$tmp/text.csv"
bad_exit "no numeric data" 1 --csv "$tmp/text.csv" --fs 50
bad_exit "reference shape of the wrong length" 64 --csv "$tmp/rec.csv" --columns 2,3,4 \
    --ref-shape 1,2
bad_exit "--columns with --candump" 64 --candump "$tmp/rec.csv" --columns 2,3,4

# ---- --windows: the decision's classes, no cap on the number of windows ------------------------
# 100 005 windows (the old reader stopped at 100 000 and called the rest "not window
# messages"), every class of scd_decision once at least, and one window of a class that does
# not exist, which must be counted as skipped (it was drawn as "invalid").
$PY - "$tmp/hist.jsonl" <<'PY'
import json, sys
cls = ["baseline", "normal", "scour", "warming", "refilling", "cooling", "indeterminate", "invalid"]
with open(sys.argv[1], "w") as f:
    for i in range(100005):
        w = {"type": "window", "seq": i + 1, "f_mean": 1.42 - 1e-7 * i, "f_std": 0.01,
             "msr_mean": 0.095, "msr_std": 0.004, "class": cls[i % len(cls)],
             "baseline": {"ready": i >= 5, "stats": {"f_mean": 1.42, "msr_mean": 0.095}}}
        f.write(json.dumps(w) + "\n")
    f.write(json.dumps({"type": "window", "seq": 100006, "class": "bogus", "f_mean": 1.4}) + "\n")
PY
"$SA" --windows "$tmp/hist.jsonl" --plot "$tmp/hist.png" >/dev/null 2>"$tmp/hist.err"
rc=$?
tap_check "--windows: 100 005 windows all read, the unknown class counted as skipped, PNG" \
    bash -c "[ $rc -eq 0 ] && grep -q '^scour-analyze: .*: 1 of 100006 lines were not' '$tmp/hist.err' &&
             file '$tmp/hist.png' | grep -q 'PNG image data'"
"$SA" --windows "$tmp/hist.jsonl" --plot "$tmp/hist.svg" >/dev/null 2>&1
tap_check "--windows --plot x.svg writes SVG" bash -c "grep -q '<svg' '$tmp/hist.svg'"

# ---- the external koma record, when present: five modes within 1 % of its effective f --------
KOMA=$SCOURWATCH_TOP/../shared/external/koma-shearframe
if [ -f "$KOMA/data_shearframe.csv" ]; then
    "$SA" --csv "$KOMA/data_shearframe.csv" --fs 12 --segment 1200 --band 0.1:0.3 --modes 5 \
        --json >"$tmp/koma.json" 2>/dev/null
    check_koma() {
        $PY - "$tmp/koma.json" "$KOMA/reference_modes.csv" <<'PY'
import csv, json, math, sys
modes = [m for m in map(json.loads, open(sys.argv[1])) if m["type"] == "mode"]
ref = list(csv.DictReader(open(sys.argv[2])))
dt = 1 / 12.0
eff = [(2 / dt) * math.atan(float(r["omega_rad_s"]) * dt / 2) / (2 * math.pi) for r in ref]
got = sorted(m["f_hz"] for m in modes)
print("koma", got, "effective", eff)
assert len(got) == 5 and all(abs(g / e - 1) < 0.01 for g, e in zip(got, sorted(eff)))
PY
    }
    tap_check "koma shear frame: five modes within 1 % of the effective frequencies" check_koma
else
    tap_skip "koma shear frame" "external record $KOMA absent"
fi

tap_done
