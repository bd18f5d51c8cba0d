#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# bridge-sim's records through scour-analyze, as they are (issue 12, "the tools do not compose"):
#  - `bridge-sim run --csv` read with no options: the t_s column is the time, not S1; the rate
#    comes from it; f and MSR of the window against bridge-sim's own eigen solution
#    (`bridge-sim modes --json`: an independent computation, not the dsp);
#  - an --fs that disagrees with the time column is an error;
#  - at 10 Hz the Welch lengths follow the rate (2048 / 8192 at 100 Hz -> 256 / 1024; 12 Hz,
#    which bridge-sim does not write, is in test_dsp_analyze.sh);
#  - --candump on a CSV file is an error ("not a candump log"), exit 1;
#  - one analysis path: a scour scenario written as a CSV of the quantised samples and as a
#    candump log in the same run gives, through --csv and --candump with one config, the same
#    window messages in every member but those the CSV cannot have (the UTC times and the frame
#    counters); a CSV of the unquantised samples of the same seed agrees within the
#    quantisation's effect (stated below).
source "$(dirname "$0")/../lib/itest.sh"
itest_need "$SA" "$SIM"
"$SIM" modes --json >"$tmp/modes.json" || { tap_fail "bridge-sim modes --json"; tap_done; exit 1; }

# ---- a 1000 s bridge-sim CSV at 100 and 10 Hz, read with no options ----------------------
# Expectation: the eigen solution's f1 and MSR of the healthy bridge. Tolerances: f within 1 %
# (segment COV of f about 1 % at SNR 20, 10 segments: standard error 0.3 %), MSR within 8 %
# (segment COV about 4 %: standard error 1.2 %, plus the noise bias the cross estimator leaves).
check_window() { # JSON FS NPERSEG NFFT
    $PY - "$1" "$tmp/modes.json" "$2" "$3" "$4" <<'PY'
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
m = json.load(open(sys.argv[2]))
fs, npseg, nfft = float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
c = [l for l in lines if l["type"] == "config"][0]
w = [l for l in lines if l["type"] == "window"]
print(f"fs {c['fs_hz']} from {c['fs_from']}, Welch {c['nperseg']}/{c['nfft']}; f {w[0]['f_mean']:.5f}"
      f" (eigen {m['f_sway_hz']:.5f}), MSR {w[0]['msr_mean']:.5f} (eigen {m['msr']:.5f})")
assert c["fs_hz"] == fs and c["fs_from"] == "time column", c
assert c["nperseg"] == npseg and c["nfft"] == nfft and c["nch"] == 3, c
assert len(w) == 1 and w[0]["complete"] and w[0]["n_segments"] == 10, w
assert abs(w[0]["f_mean"] / m["f_sway_hz"] - 1) < 0.01
assert abs(w[0]["msr_mean"] / m["msr"] - 1) < 0.08
PY
}
for spec in "100 2048 8192" "10 256 1024"; do
    read -r fs np nf <<<"$spec"
    "$SIM" run --duration 1000 --snr 20 --method modal --fs "$fs" --csv "$tmp/r$fs.csv" 2>/dev/null
    "$SA" --csv "$tmp/r$fs.csv" --json >"$tmp/r$fs.json" 2>"$tmp/r$fs.err"
    rc=$?
    if [ $rc -ne 0 ]; then
        tap_fail "bridge-sim CSV at $fs Hz, no options: exit 0" "exit $rc: $(cat "$tmp/r$fs.err")"
    else
        tap_check "bridge-sim CSV at $fs Hz, no options: rate from t_s, Welch $np/$nf, f 1 % and MSR 8 % of the eigen solution" \
            check_window "$tmp/r$fs.json" "$fs" "$np" "$nf"
    fi
done

"$SA" --csv "$tmp/r100.csv" --fs 50 >/dev/null 2>"$tmp/fs50.err"
rc=$?
tap_check "--fs 50 on a 100 Hz time column is an error (exit 1), not an analysis at 50 Hz" \
    bash -c "[ $rc -eq 1 ] && grep -q 'disagrees with the time column' '$tmp/fs50.err'"
"$SA" --csv "$tmp/r100.csv" --fs 100 --json >"$tmp/fs100.json" 2>/dev/null
tap_check "--fs 100 that agrees with it gives the same windows" \
    bash -c "cmp <(grep '\"type\":\"window\"' '$tmp/fs100.json') <(grep '\"type\":\"window\"' '$tmp/r100.json')"

"$SA" --candump "$tmp/r100.csv" >/dev/null 2>"$tmp/notlog.err"
rc=$?
tap_check "--candump on a CSV file: exit 1, 'not a candump log'" \
    bash -c "[ $rc -eq 1 ] && grep -q 'not a candump log' '$tmp/notlog.err'"
: >"$tmp/empty.log"
"$SA" --candump "$tmp/empty.log" >/dev/null 2>&1
rc=$?
tap_check "--candump on an empty file: exit 1" test $rc -eq 1

# ---- one analysis path: --csv equals --candump ---------------------------------------------------
# A scour scenario (4 min healthy, 3 m of scour over 1 min, 3 min scoured) in windows of 4
# segments of 15 s, with a configuration that commissions on two windows and raises at once.
printf '%s\n' '[analysis]' 'segment_s = 15' 'segments_per_window = 4' 'welch_nperseg = 512' \
    'welch_nfft = 4096' '[decision]' 'baseline_windows = 2' 'current_windows = 1' \
    'min_window_segments = 3' 'test = ksigma' 'k = 1.5' 'raise_windows = 1' 'clear_windows = 2' \
    >"$tmp/fast.conf"
printf 'seed 5\nhealthy 240 s\nscour 3 ramp 60 s\nrun 180 s\n' >"$tmp/scour.scn"
"$SIM" run --scenario "$tmp/scour.scn" --snr 20 --quantize --csv "$tmp/q.csv" \
    --candump "$tmp/q.log" 2>"$tmp/sim.err" &&
    "$SIM" run --scenario "$tmp/scour.scn" --snr 20 --csv "$tmp/u.csv" 2>>"$tmp/sim.err" ||
    tap_fail "bridge-sim wrote the scenario" "$(cat "$tmp/sim.err")"
"$SA" --csv "$tmp/q.csv" -c "$tmp/fast.conf" --json >"$tmp/q.csv.jsonl" 2>"$tmp/q.err"
"$SA" --candump "$tmp/q.log" -c "$tmp/fast.conf" --json >"$tmp/q.log.jsonl" 2>>"$tmp/q.err"
"$SA" --csv "$tmp/u.csv" -c "$tmp/fast.conf" --json >"$tmp/u.csv.jsonl" 2>>"$tmp/q.err"
# Exact: the CSV holds the samples the frames carry (raw * 1e-5 m/s^2, printed with 10 digits
# and read back to the nearest double, which is raw * 1e-5 again), so every member of every
# window and alert message must be the same, but for start_utc, end_utc (a CSV has no receive
# times), the frame counters (no frames) and temperature_c: the status frames carry the nodes'
# temperatures (bridge-sim: the members' at T0, 10 deg C, plus each sensor's offset within
# +-0.3 and its 0.05 noise), a CSV none: a window from the log has the mean of the nodes within
# 0.31 deg C of 10, one from the CSV null; the same for temp_c, each node's: within 0.5 deg C
# of 10 (the offset's 0.3 and 4 sd of the noise) and their mean temperature_c, or null.
tap_check "--csv of the quantised samples == --candump of the same run: every window and alert member" \
    $PY - "$tmp/q.csv.jsonl" "$tmp/q.log.jsonl" <<'PY'
import json, sys
def load(p):
    out = []
    for l in open(p):
        o = json.loads(l)
        if o["type"] not in ("window", "alert"):
            continue
        for k in ("start_utc", "end_utc", "window_start_utc", "window_end_utc"):
            o.pop(k, None)
        for k in ("frames", "sample_frames", "status_frames"):
            o.get("counters", {}).pop(k, None)
        out.append(o)
    return out
def temps(p):
    return [o["temperature_c"] for o in map(json.loads, open(p)) if o["type"] == "window"]
def nodes(p):
    return [o["temp_c"] for o in map(json.loads, open(p)) if o["type"] == "window"]
tc, tl = temps(sys.argv[1]), temps(sys.argv[2])
assert tc and all(t is None for t in tc), tc
assert tl and all(t is not None and abs(t - 10) <= 0.31 for t in tl), tl
nc, nl = nodes(sys.argv[1]), nodes(sys.argv[2])
assert all(n is None for n in nc), nc
assert all(sorted(n) == ["s1", "s2", "s3"] and all(abs(v - 10) <= 0.5 for v in n.values()) and
           abs(sum(n.values()) / 3 - t) < 1e-9 for n, t in zip(nl, tl)), nl
a, b = load(sys.argv[1]), load(sys.argv[2])
for o in a + b:
    o.pop("temperature_c", None)
    o.pop("temp_c", None)
wins = [x for x in b if x["type"] == "window" and x["complete"]]
cls = [x["class"] for x in wins]
alerts = [x for x in b if x["type"] == "alert"]
print(f"{len(wins)} complete windows, classes {cls}, {len(alerts)} alert messages")
assert len(wins) >= 5 and "scour" in cls and alerts, (cls, len(alerts))
assert len(a) == len(b), (len(a), len(b))
for x, y in zip(a, b):
    assert x == y, (x.get("seq"), [k for k in x if x[k] != y.get(k)])
PY
# Unquantised: the CAN path rounds every sample to 1e-5 m/s^2 (a uniform error of RMS 2.9e-6
# m/s^2 per sample, about 0.1 % of the ~2e-3 m/s^2 response, white: spread over 0-50 Hz, so
# far less in the mode's band). With these short segments (15 s, Welch 512) it moved f by at
# most 3.5e-4 and the MSR by 1.7e-2 relative per segment (100 s segments: 2e-5 and 2e-3).
# Asserted: f 1e-3, MSR 5e-2 per segment, and the same class for every window.
tap_check "--csv of the unquantised samples: per segment f within 1e-3, MSR within 5e-2, same classes" \
    $PY - "$tmp/u.csv.jsonl" "$tmp/q.log.jsonl" <<'PY'
import json, sys
w = lambda p: [o for o in map(json.loads, open(p)) if o["type"] == "window"]
a, b = w(sys.argv[1]), w(sys.argv[2])
assert len(a) == len(b)
worst_f = worst_m = 0
for x, y in zip(a, b):
    assert x["class"] == y["class"], (x["seq"], x["class"], y["class"])
    for s, t in zip(x["segments"], y["segments"]):
        assert s["valid"] == t["valid"]
        if s["valid"]:
            worst_f = max(worst_f, abs(s["f_hz"] / t["f_hz"] - 1))
            worst_m = max(worst_m, abs(s["msr"] / t["msr"] - 1))
print(f"worst relative difference: f {worst_f:.2e}, MSR {worst_m:.2e}")
assert worst_f < 1e-3 and worst_m < 5e-2
PY

tap_done
