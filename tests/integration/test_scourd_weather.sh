#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# Temperature compensation through scourd and a real mosquitto, with a restart in the middle
# (issue 11: "a restart in the middle keeps the trained model"). bridge-sim runs 36 h of
# weather (10 +- 8 degC, the daily mean drifting 1.5 degC a day, members lagging the air) on the
# healthy bridge, then a flood scours the pier to 2 m in 2 h, 4 h more (130 windows of
# 1000 s). The config is the shipped one with a shorter commissioning (training_h 12, daily mean
# over 12 h, a refit every 6 h) so that training, learning after the fit, a refit and the
# daily-mean ring all happen before the restart. The log is cut at window 70 (the first 70 000 s
# of frames); scourd reads the first part, exits, and a second scourd on the same state
# directory reads the rest. Expected, each from an independent source:
#  - the two runs together publish the windows scour-analyze computes from the uncut log in one
#    run (the same pipeline with no restart): same class, compensation status, model windows,
#    learning, and compensated changes within 1e-9 relative (JSON's 17 digits), but for the
#    windows at the cut (the one the cut falls in may be incomplete);
#  - the first window after the restart is compensated against the model of before it (status
#    "compensated", model_windows as before the stop): the model, its learning rows and the
#    daily-mean ring survived;
#  - no scour alert while the bridge is healthy (the scenario), a scour alert raised within 4
#    windows of the scour reaching 1 m (DETECTION.md: 1.0 m within 2 windows in 200 of 200 runs)
#    and still active at the end (the hole does not refill).
source "$(dirname "$0")/../lib/itest.sh"
source "$(dirname "$0")/../lib/daemon.sh"
itest_need "$SIM" "$SCOURD" "$SA"

cat >"$T/w.scn" <<'EOF'
seed 4
weather mean=10 amplitude=8 peak=14:00 drift=1.5/day seed=4 step=0.2
healthy 30 h
scour 2.0 ramp 2 h
run 4 h
EOF
"$SIM" run --scenario "$T/w.scn" --method modal --modal-load equivalent --modes 16 --fd 20 \
    --snr 20 --candump - 2>"$T/sim.err" | gzip -1 >"$T/w.log.gz"
tap_check "bridge-sim wrote 36 h of weather and a flood" test -s "$T/w.log.gz"

mqtt_start "$T/broker"
mkdir -p "$T/state"
{
    sed -n '1,/^\[mqtt\]/p' "$SCOURWATCH_TOP/etc/scourd.conf" | sed '$d'
    printf '[mqtt]\nhost = 127.0.0.1\nport = %s\n' "$MQTT_PORT"
    printf '[state]\ndirectory = %s\n' "$T/state"
} | sed -e 's/^training_h = .*/training_h = 12/' -e 's/^daily_mean_h = .*/daily_mean_h = 12/' \
    -e 's/^refit_h = .*/refit_h = 6/' >"$T/w.conf"
tap_check "the test config (shipped + shorter commissioning + broker + state) is valid" \
    bash -c "grep -q '^training_h = 12' '$T/w.conf' && grep -q '^refit_h = 6' '$T/w.conf' &&
             '$SCOURD' --check-config '$T/w.conf' >/dev/null"

t0=$(zcat "$T/w.log.gz" | head -1 | sed 's/^(\([0-9]*\)\..*/\1/')
cut_s=$((t0 + 70000))
zcat "$T/w.log.gz" | awk -v c="$cut_s" '{ t = substr($1, 2) + 0; print > (t < c ? "/dev/stdout" : "/dev/stderr") }' \
    >"$T/a.log" 2>"$T/b.log"
replay_sub "$T/sub1.txt" "$T/w.conf" "$T/a.log" "$T/scourd1.err"
rc1=$?
replay_sub "$T/sub2.txt" "$T/w.conf" "$T/b.log" "$T/scourd2.err"
rc2=$?
tap_check "both scourd runs exit 0" test "$rc1$rc2" = 00
zcat "$T/w.log.gz" | "$SA" --candump /dev/stdin -c "$T/w.conf" --json >"$T/offline.jsonl" \
    2>"$T/offline.err"
tap_check "scour-analyze read the uncut log" test -s "$T/offline.jsonl"

out=$($PY - "$T/sub1.txt" "$T/sub2.txt" "$T/offline.jsonl" <<'PYEOF' 2>&1
import json, sys
def wins(f):
    return [json.loads(l.split(" ", 1)[1]) for l in open(f) if l.split(" ", 1)[0].endswith("/window")]
def events(f):
    return [json.loads(l.split(" ", 1)[1]) for l in open(f) if l.split(" ", 1)[0].endswith("/alert")
            and l.split(" ", 1)[1].strip()]
w1, w2 = wins(sys.argv[1]), wins(sys.argv[2])
off = [x for x in map(json.loads, open(sys.argv[3])) if x["type"] == "window" and x["complete"]]
live = {x["seq"]: x for x in w1 + w2}
bad = []
def comp(x, k):
    return x.get("compensation", {}).get(k)
n_cmp = 0
for o in off:
    s = o["seq"]
    if 69 <= s <= 71:
        continue  # the window the cut falls in, and its neighbours
    x = live.get(s)
    if x is None:
        bad.append((s, "missing"))
        continue
    for k in ("status", "model_windows", "learned", "refitted", "outside"):
        if comp(x, k) != comp(o, k):
            bad.append((s, k, comp(x, k), comp(o, k)))
    if x["class"] != o["class"]:
        bad.append((s, "class", x["class"], o["class"]))
    for k in ("f_comp_rel", "msr_comp_rel"):
        a, b = comp(x, k), comp(o, k)
        if (a is None) != (b is None) or (a is not None and abs(a - b) > 1e-9 * max(1e-3, abs(b))):
            bad.append((s, k, a, b))
    n_cmp += 1
assert not bad, bad[:8]
assert n_cmp >= 120, n_cmp
# the first window after the restart, against the model of before it
first2 = min(w2, key=lambda x: x["seq"])
last1 = max(w1, key=lambda x: x["seq"])
assert comp(first2, "status") == "compensated", (first2["seq"], comp(first2, "status"))
assert comp(first2, "model_windows") == comp(last1, "model_windows") or comp(first2, "refitted"), \
    (comp(last1, "model_windows"), comp(first2, "model_windows"))
learned = sum(1 for x in off if comp(x, "learned"))
refits = sum(1 for x in off if comp(x, "refitted"))
assert learned >= 20 and refits >= 2, (learned, refits)
# alerts: none of scour before the flood (30 h = window 108), raised within 4 windows of 1 m
# (the ramp reaches 1 m at 31 h: window 112), active at the end
ev = events(sys.argv[1]) + events(sys.argv[2])
sc = [e for e in ev if e["class"] == "scour" and e["event"] == "raised"]
assert sc, [(e["event"], e["class"]) for e in ev]
assert 108 < sc[0]["raised_seq"] <= 116, sc[0]["raised_seq"]
assert not [e for e in ev if e["class"] == "scour" and e["event"] == "cleared"]
print("compared %d windows; restart at window %d: %s, model %d windows; learnt %d, %d refits; "
      "scour raised at window %d" % (n_cmp, first2["seq"], comp(first2, "status"),
                                      comp(first2, "model_windows"), learned, refits,
                                      sc[0]["raised_seq"]))
PYEOF
)
tap_check "the restarted scourd publishes the windows of one uninterrupted run; model kept; scour alert after the flood" \
    test $? -eq 0
echo "# $out"
tap_done
