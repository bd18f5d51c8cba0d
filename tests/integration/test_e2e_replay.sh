#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# End to end through the replay driver (issue 5): bridge-sim runs the standard scenario
# (sim/scenarios/standard.scn: healthy baseline, 2 m of scour, a warm spell, refilling) with
# SNR 20 sensor noise into a candump log; scourd with the SHIPPED defaults (only the broker
# address and the state directory changed) reads it and publishes to a real mosquitto.
# Expected (independent of the code: from the scenario and Table 8): one window message per
# 1000 s window (22), the scour alert raised during the scoured windows, a warming alert during
# the warm spell, the scour alert cleared at the end and a refilling alert as the hole refills:
# the refilling windows are the last three but one (19-21), a warning alert needs 3 of them
# (raise_windows_warning) and the scour alert clears after 3 windows that are not scour against
# the baseline, so both happen at window 21, the clear first (events in class order).
source "$(dirname "$0")/../lib/itest.sh"
source "$(dirname "$0")/../lib/daemon.sh"

std_log "$T/std.log"

mqtt_start "$T/broker"
{
    sed -n '1,/^\[mqtt\]/p' "$SCOURWATCH_TOP/etc/scourd.conf" | sed '$d'
    printf '[mqtt]\nhost = 127.0.0.1\nport = %s\n' "$MQTT_PORT"
    printf '[state]\ndirectory = %s\n' "$T/state"
} >"$T/e2e.conf"
tap_check "the test config (shipped defaults + broker + state) is valid" \
    "$BIN/scourd" --check-config "$T/e2e.conf"
replay_sub "$T/sub.txt" "$T/e2e.conf" "$T/std.log" "$T/scourd.txt"
rc=$?
tap_check "scourd exits 0" test $rc -eq 0
tap_check "22 windows, once each, in order, with the documented fields" \
    $PY "$LIB/mqtt_check.py" "$T/sub.txt" --windows 22
# the scour alert is held while f or the MSR is still down (scd_decision.h, "Holding a scour
# alert"): as the hole refills, refilling is raised before the scour alert clears
tap_check "alerts: scour raised, warming raised and cleared, refilling raised, scour cleared" \
    $PY "$LIB/mqtt_check.py" "$T/sub.txt" \
    --raise-clear raised:scour,raised:warming,cleared:warming,raised:refilling,cleared:scour
out=$($PY - "$T/sub.txt" <<'PYEOF'
import json, sys
w = [json.loads(l.split(" ", 1)[1]) for l in open(sys.argv[1]) if l.split(" ", 1)[0].endswith("/window")]
cls = [x["class"] for x in w]
# the first five are the commissioning baseline, the healthy windows after it are normal
assert cls[:5] == ["baseline"] * 5, cls
assert cls[5] == "normal", cls
# scoured windows (after the 1000 s ramp) are classed scour against the baseline, with MSR and
# f down by roughly the eigen values at 2 m (MSR -14 %, f -6 %: bridge-sim sweep)
for x in w[8:11]:
    assert x["class"] == "scour", (x["seq"], x["class"])
    r = x["change"]["msr_vs_baseline"]["rel"]
    assert -0.20 < r < -0.08, r
# every window says what its class was decided against: nothing for the baseline windows, the
# baseline while no scour episode reads otherwise, the scoured state when the class differs
# from the class against the baseline (the warm spell on the scoured bridge: warming against
# the scoured state, scour against the baseline)
for x in w:
    want = "none" if x["class"] in ("baseline", "invalid") else \
        "scoured_state" if x["class"] != x["class_vs_baseline"] else "baseline"
    assert x["class_against"] == want, (x["seq"], x["class"], x["class_vs_baseline"],
                                        x["class_against"])
warm = [x for x in w if x["class"] == "warming"]
assert warm and all(x["class_against"] == "scoured_state" and x["class_vs_baseline"] == "scour"
                    for x in warm), [(x["seq"], x["class_vs_baseline"]) for x in warm]
print("classes:", ",".join(cls))
PYEOF
)
tap_check "window classes follow the scenario, each labelled with what it was decided against" \
    test $? -eq 0
echo "# $out"
# scour-analyze --candump runs the same pipeline offline: its windows must be scourd's, exactly
"$BIN/scour-analyze" --candump "$T/std.log" -c "$T/e2e.conf" --json >"$T/offline.jsonl" \
    2>"$T/offline.txt"
tap_check "scour-analyze --candump gives windows identical to scourd's (all fields but msg_id)" \
    $PY - "$T/sub.txt" "$T/offline.jsonl" <<'PYEOF'
import json, sys
live = [json.loads(l.split(" ", 1)[1]) for l in open(sys.argv[1]) if l.split(" ", 1)[0].endswith("/window")]
off = [json.loads(l) for l in open(sys.argv[2])]
off = [x for x in off if x["type"] == "window" and x["complete"]]
for x in live:
    del x["msg_id"]
assert len(live) == len(off) == 22, (len(live), len(off))
for a, b in zip(live, off):
    assert a == b, (a["seq"], [k for k in a if a[k] != b.get(k)])
PYEOF
tap_check "the log names the alerts for the operator" grep -q "alert 1 raised: Scour suspected" "$T/scourd.txt"
mqtt_stop
tap_done
