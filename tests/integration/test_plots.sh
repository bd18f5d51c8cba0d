#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# The figures (issue 12, item 6): every plot is rendered and what can be checked is checked.
# The plotting code places its texts through daemon/analyze/scour-analyze-layout.c, which writes
# each text's box (page fractions) to $SCOUR_ANALYZE_TEXT_BOXES; here, for each figure:
#  - the PNG has the documented size;
#  - every text box lies inside the page, no two overlap, and titles, axis labels, legends, alert
#    labels and band labels stay off the data frames (the peak label and the detection study's
#    legend and goal label are inside theirs by design);
#  - every box holds ink in the PNG (the boxes are where the texts were drawn, not a claim);
#  - the axis texts: time in UTC (or hours from the start when the windows have no end_utc),
#    the singular values in (m/s^2)^2/Hz, the band's edges, the legend entries.
# Inputs: window messages made here (a 6 h record with alerts crowded near the end, as the
# standard scenario makes them; a 24 h record with every class and an incomplete last window; a
# record without times), a bridge-sim CSV for --csv --plot, a real run with temperature
# compensation (bridge-sim's weather, 8 h, through scour-analyze --candump: windows in training,
# compensated and outside the training range, with node temperatures; training shortened to 4 h
# and one window per coefficient so that 8 h show all three), and the detection study on a tiny
# pool (--pool-cap 6 --runs 1: figures without meaning, the layout is the same).
source "$(dirname "$0")/../lib/itest.sh"
itest_need "$SA" "$SIM"

# ---- inputs -----------------------------------------------------------------------------------
$PY - "$tmp" <<'PY' || { echo "generator failed"; exit 1; }
import json, sys, math, datetime
out = sys.argv[1]
t0 = datetime.datetime(2026, 1, 1, tzinfo=datetime.timezone.utc)
def window(seq, cls, f, m, times=True, complete=True):
    end = t0 + datetime.timedelta(seconds=1000 * seq)
    iso = lambda t: t.strftime("%Y-%m-%dT%H:%M:%S.010Z")
    return {"type": "window", "seq": seq, "class": cls if complete else "incomplete",
            "complete": complete, "f_mean": f, "f_std": 0.01, "msr_mean": m, "msr_std": 0.003,
            "start_utc": iso(end - datetime.timedelta(seconds=1000)) if times else None,
            "end_utc": iso(end) if times else None,
            "baseline": {"ready": seq > 5, "stats": {"f_mean": 1.427, "msr_mean": 0.0953}}}
def alert(seq, cls, ev):
    return {"type": "alert", "event": ev, "class": cls, "seq": seq}
# 6 h, as the standard scenario: scour, warming, refilling; five alert events, three of them
# in the last three windows (the labels that used to pile up there)
cls6 = ["baseline"] * 5 + ["normal"] * 2 + ["scour"] * 5 + ["warming"] * 6 + ["scour"] + \
       ["refilling"] * 2 + ["normal"]
ev6 = {9: [("scour", "raised")], 14: [("warming", "raised")],
       20: [("warming", "cleared"), ("refilling", "raised")], 21: [("scour", "cleared")]}
with open(f"{out}/short.txt", "w") as fo:
    for i, c in enumerate(cls6, 1):
        fo.write("scourwatch/t/window " + json.dumps(window(i, c, 1.43 - 0.1 * (c == "scour"),
                                                           0.095 - 0.01 * (c == "scour"))) + "\n")
        for cl, ev in ev6.get(i, []):
            fo.write("scourwatch/t/alert " + json.dumps(alert(i, cl, ev)) + "\n")
# 24 h: every class, many alerts, an incomplete last window
names = ["normal", "scour", "warming", "refilling", "cooling", "indeterminate", "invalid"]
with open(f"{out}/day.jsonl", "w") as fo:
    for i in range(1, 88):
        c = "baseline" if i <= 5 else names[(i // 7) % len(names)] if i % 3 == 0 else "normal"
        fo.write(json.dumps(window(i, c, 1.42 + 0.01 * math.sin(i / 9), 0.095 +
                                   0.002 * math.cos(i / 7), complete=i < 87)) + "\n")
        if i % 11 == 0 or i in (80, 81, 82, 83, 84):
            fo.write(json.dumps(alert(i, names[1 + i % 5], "raised" if i % 2 else "cleared")) + "\n")
# no times (a CSV record's windows)
with open(f"{out}/notime.jsonl", "w") as fo:
    for i in range(1, 13):
        fo.write(json.dumps(window(i, "baseline" if i <= 5 else "normal", 1.43, 0.095,
                                   times=False)) + "\n")
PY
"$BIN/bridge-sim" run --duration 1000 --snr 20 --csv "$tmp/sim.csv" 2>/dev/null ||
    tap_fail "bridge-sim run --csv" "failed"
"$BIN/bridge-sim" run --duration 8h --weather "mean=10 amplitude=8 peak=14:00 seed=3 step=0.2" \
    --method modal --modal-load equivalent --fd 20 --snr 20 --candump "$tmp/comp.log" 2>/dev/null &&
    "$SA" --candump "$tmp/comp.log" --json --set compensation.training_h=4 \
        --set compensation.min_windows_per_param=1 >"$tmp/comp.jsonl" 2>"$tmp/comp.err" ||
    tap_fail "bridge-sim run --weather | scour-analyze --candump --json" "$(tail -3 "$tmp/comp.err")"

# ---- the checks of one figure -----------------------------------------------------------------
cat >"$tmp/check.py" <<'EOF'
# argv: png, boxes, width, height, kinds allowed on a frame (comma list), then required texts
# (regular expressions; "KIND:RE" to ask for a kind)
import re, struct, sys, zlib
png, boxf, W, H, inframe = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), \
    set(sys.argv[5].split(","))
need = sys.argv[6:]
bad = []
d = open(png, "rb").read()
if d[:8] != b"\x89PNG\r\n\x1a\n":
    sys.exit("not a PNG")
w, h, depth, ctype = struct.unpack(">IIBB", d[16:26])
if (w, h) != (W, H):
    bad.append("PNG is %d x %d, not %d x %d" % (w, h, W, H))
# decode (8-bit RGB or RGBA, the five filters)
pos, idat = 8, b""
while pos < len(d):
    n, = struct.unpack(">I", d[pos:pos + 4]); typ = d[pos + 4:pos + 8]
    if typ == b"IDAT":
        idat += d[pos + 8:pos + 8 + n]
    pos += 12 + n
bpp = {2: 3, 6: 4}[ctype]; raw = zlib.decompress(idat); stride = w * bpp
rows, prev = [], bytearray(stride)
for y in range(h):
    f = raw[y * (stride + 1)]; line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
    for x in range(stride):
        a = line[x - bpp] if x >= bpp else 0; b = prev[x]; c = prev[x - bpp] if x >= bpp else 0
        p = 0 if f == 0 else a if f == 1 else b if f == 2 else (a + b) // 2 if f == 3 else \
            (a if abs(b - c) <= abs(a - c) and abs(b - c) <= abs(a + b - 2 * c) else
             b if abs(a - c) <= abs(a + b - 2 * c) else c)
        line[x] = (line[x] + p) & 255
    rows.append(bytes(line)); prev = line
def ink(b):
    x0, x1 = max(0, int(b[0] * w)), min(w - 1, int(b[2] * w))
    y0, y1 = max(0, int((1 - b[3]) * h)), min(h - 1, int((1 - b[1]) * h))
    return any(sum(rows[y][x * bpp:x * bpp + 3]) < 500 for y in range(y0, y1 + 1)
               for x in range(x0, x1 + 1))
texts, frames = [], []
for l in open(boxf):
    k, x0, y0, x1, y1, t = l.rstrip("\n").split(" ", 5)
    (frames if k == "frame" else texts).append((k, (float(x0), float(y0), float(x1),
                                                    float(y1)), t))
over = lambda a, b: a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]
for k, b, t in texts:
    if not (0 <= b[0] and b[2] <= 1 and 0 <= b[1] and b[3] <= 1):
        bad.append("%s '%s' leaves the page: %s" % (k, t, b))
    if k not in inframe:
        for fk, fb, ft in frames:
            if over(b, fb):
                bad.append("%s '%s' lies on the frame %s" % (k, t, ft))
    if not ink(b):
        bad.append("%s '%s': no ink in its box %s" % (k, t, b))
for i in range(len(texts)):
    for j in range(i):
        if over(texts[i][1], texts[j][1]):
            bad.append("'%s' overlaps '%s'" % (texts[i][2], texts[j][2]))
for r in need:
    k, _, rr = r.partition(":") if re.match(r"^[a-z]+:", r) else ("", "", r)
    if not any(re.search(rr, t) and (not k or k == kk) for kk, b, t in texts):
        bad.append("no %stext matching %s" % (k + " " if k else "", rr))
print("%d texts, %d frames" % (len(texts), len(frames)))
for b in bad:
    print(b)
sys.exit(1 if bad else 0)
EOF

# FIGURE-NAME PNG W H IN-FRAME-KINDS REQUIRED... : the checks on $tmp/$1.boxes
check_fig() {
    local name=$1
    shift
    if [ ! -s "$tmp/$name.boxes" ]; then
        tap_fail "$name: text boxes written (SCOUR_ANALYZE_TEXT_BOXES)" "none"
        return
    fi
    tap_check "$name: size, texts inside the page, none overlapping, off the data, inked, axis texts" \
        $PY "$tmp/check.py" "$1" "$tmp/$name.boxes" "${@:2}"
}

plot_windows() { # NAME INPUT
    SCOUR_ANALYZE_TEXT_BOXES=$tmp/$1.boxes "$SA" --windows "$2" --plot "$tmp/$1.png" \
        2>"$tmp/$1.err" || tap_fail "$1: scour-analyze --windows --plot" "$(cat "$tmp/$1.err")"
}
plot_windows short "$tmp/short.txt"
check_fig short "$tmp/short.png" 1200 800 none 'axis:UTC.*2026-01-01 00:16' 'axis:^f \(Hz\)$' \
    'axis:^MSR' 'event:^scour raised$' 'event:^warming raised$' 'event:^warming cleared$' \
    'event:^refilling raised$' 'event:^scour cleared$' 'legend:^refilling$' 'legend:^alert raised$' \
    'legend:^minimum change$'
plot_windows day "$tmp/day.jsonl"
check_fig day "$tmp/day.png" 1200 800 none 'axis:UTC.*2026-01-01 00:16 to 2026-01-02 00:' \
    'legend:^indeterminate$' 'legend:^incomplete$' 'legend:^invalid$' 'legend:^cooling$' 'event:'
plot_windows notime "$tmp/notime.jsonl"
check_fig notime "$tmp/notime.png" 1200 800 none 'axis:hours from the start \(h\)'
# without compensation objects (the three records above) there is no temperature panel
tap_check "without compensation: f and MSR panels only (as before)" \
    bash -c "! grep -q -e '^frame .* temperature$' -e 'compensated' $tmp/short.boxes $tmp/day.boxes"
# with them: the compensated values, the shades of training and outside the training range, the
# nodes' temperatures on a third panel; the run must hold all three states to mean something
comp_states() {
    $PY -c 'import json, sys
w = [d for d in map(json.loads, open(sys.argv[1])) if d.get("type") == "window" and d["complete"]]
st = {d["compensation"]["status"] for d in w if isinstance(d.get("temp_c"), dict)}
sys.exit(not {"training", "compensated", "outside_training_range"} <= st)' "$tmp/comp.jsonl"
}
tap_check "the weather run has windows in training, compensated and outside the range, with temp_c" \
    comp_states
plot_windows comp "$tmp/comp.jsonl"
check_fig comp "$tmp/comp.png" 1200 800 none 'title:measured and compensated' 'axis:^f \(Hz\)$' \
    'axis:^MSR' 'axis:^T \(degC\)$' 'axis:UTC' 'legend:^compensated$' \
    'legend:^compensation training$' 'legend:^outside training range$' 'legend:^T at S1$' \
    'legend:^T at S2$' 'legend:^T at S3$'
tap_check "comp: three panels (f, msr, temperature)" \
    test "$(grep -c '^frame ' "$tmp/comp.boxes" 2>/dev/null)" = 3
"$SA" --windows "$tmp/comp.jsonl" --plot "$tmp/comp.svg" 2>/dev/null
tap_check "--windows --plot x.svg with compensation writes SVG" grep -q '<svg' "$tmp/comp.svg"
# every alert of the short record has its label (five events, all in the track)
tap_check "short: all 5 alert events labelled, none left out" \
    test "$(grep -c '^event ' "$tmp/short.boxes" 2>/dev/null)" = 5

SCOUR_ANALYZE_TEXT_BOXES=$tmp/sv.boxes "$SA" --csv "$tmp/sim.csv" --plot "$tmp/sv.png" \
    >/dev/null 2>"$tmp/sv.err" || tap_fail "scour-analyze --csv --plot" "$(tail -3 "$tmp/sv.err")"
check_fig sv "$tmp/sv.png" 1100 650 peak 'axis:^frequency \(Hz\)$' \
    'axis:singular values of G \(\(m/s#u2#d\)#u2#d/Hz\)' 'band:0\.80 Hz' 'band:3\.00 Hz' \
    'legend:^s1$' 'legend:^s3$' 'peak:^peak 1\.4[0-9]* Hz$'
# the SVG of the same figure is written too (cairo draws the glyphs as paths: no text to read)
"$SA" --csv "$tmp/sim.csv" --plot "$tmp/sv.svg" >/dev/null 2>&1
tap_check "--csv --plot x.svg writes SVG" grep -q '<svg' "$tmp/sv.svg"

# the figures are a module (lib/scourwatch/scour-analyze-plot.so beside the program's bin/): a
# run that does not plot does not load PLplot; a copy of the program without its module
# analyses, and its plot fails naming the path it looked at
no_plplot() { ! LD_TRACE_LOADED_OBJECTS=1 "$SA" | grep -q libplplot; }
tap_check "scour-analyze does not load PLplot unless it plots (ldd)" no_plplot
mkdir -p "$tmp/copy/bin" && cp "$SA" "$tmp/copy/bin/"
"$tmp/copy/bin/scour-analyze" --windows "$tmp/day.jsonl" --plot "$tmp/copy.png" 2>"$tmp/copy.err"
rc=$?
want="$tmp/copy/lib/scourwatch/scour-analyze-plot.so"
[ $rc = 1 ] && grep -qF "the plotting module $want: No such file or directory" "$tmp/copy.err" &&
    [ ! -e "$tmp/copy.png" ] && tap_ok "without its module, a plot fails (1) naming the path" ||
    tap_fail "without its module, a plot fails (1) naming the path" "rc $rc: $(cat "$tmp/copy.err")"
tap_check "without its module, --csv still analyses" \
    "$tmp/copy/bin/scour-analyze" --csv "$tmp/sim.csv" --json

if [ -x "$STUDY" ]; then
    SCOUR_ANALYZE_TEXT_BOXES=$tmp/det.boxes "$STUDY" --quick --pool-cap 6 --runs 1 --quiet \
        --plot "$tmp/det.png" >"$tmp/det.out" 2>&1 ||
        tap_fail "the detection study's plot (tiny pool)" "$(tail -3 "$tmp/det.out")"
    check_fig det "$tmp/det.png" 900 600 legend,goal 'axis:^pier scour depth \(m\)$' \
        'axis:^P\(correct scour verdict' 'legend:^cross, no noise$' 'legend:^cross, SNR 20$' \
        'legend:^svd, SNR 10$' 'legend:Wilson 95 %' 'goal:^goal 0\.95'
else
    tap_skip "the detection study's plot" "$STUDY not built"
fi
tap_check "the committed detection.png is 900 x 600" \
    bash -c "file '$SCOURWATCH_TOP/tests/bench/detection.png' | grep -q 'PNG image data, 900 x 600'"
tap_done
