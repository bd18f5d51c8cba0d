#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# The temperature compensation through the whole pipeline (scour-analyze --candump on a
# bridge-sim log; issue 11, part 2):
#  - f2 and f3 of every window against bridge-sim's own eigen solution (`bridge-sim modes
#    --json`, an independent computation) within 1 % (window means at SNR 20 scatter 0.23 %);
#  - output-only with a short training (training_h = 4: 15 windows; see the loop): the window
#    message says "training" and keeps the uncompensated class until the model is fitted, then "compensated" with the
#    changes and the temperature part; the warm state Tk (deck and pier warmer: f2 -9 %) lies
#    outside the training range of f2 and f3, and those windows say
#    "outside_training_range" with class invalid instead of guessing;
#  - covariates on a log whose nodes report no temperature (bridge-sim sends "unknown"): never
#    trained, every window "training", the classes those of mode off;
#  - mode off: no compensation member, the classes of before;
#  - the alert messages (the warm state raises a warming alert at window 23 in modes off and
#    covariates) carry "compensation": null with mode off, else the status of their window
#    ("training" for covariates without temperatures).
# The simulator's weather directive (node temperatures that move) is not used here: a test of
# the covariates mode on simulated weather is left for when it is in the simulator.
source "$(dirname "$0")/../lib/tap.sh"
SA=$BIN/scour-analyze
SIM=$BIN/bridge-sim
PY=/usr/bin/python3
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT

printf 'seed 5\nhealthy 20000 s\ntemperature Tk ramp 1000 s\nrun 3000 s\n' >"$tmp/t.scn"
"$SIM" modes --json >"$tmp/modes.json"
tap_check "bridge-sim wrote a 24-window log" \
    "$SIM" run --scenario "$tmp/t.scn" --method modal --snr 20 --candump "$tmp/t.log"
for m in off covariates output-only; do
    # output-only, 4 h of training: 2 windows per coefficient (ln f2, ln f3 through 3 filters
    # and the intercept: 14 <= 15) and no joint check (4 h of one state leave the slow filters'
    # combinations unexplored; the joint check has its unit test)
    oo=()
    [ $m = output-only ] && oo=(--set compensation.min_windows_per_param=2
        --set compensation.max_leverage_ratio=0)
    "$SA" --candump "$tmp/t.log" --set compensation.mode=$m --set compensation.training_h=4 \
        "${oo[@]}" \
        --json >"$tmp/$m.jsonl" 2>"$tmp/$m.err"
    tap_check "scour-analyze --candump with mode $m" test -s "$tmp/$m.jsonl"
done

$PY - "$tmp" <<'PY'
import json, math, sys
d = sys.argv[1]
def windows(m):
    return [l for l in map(json.loads, open(f"{d}/{m}.jsonl")) if l.get("type") == "window"
            and l.get("complete")]
modes = json.load(open(f"{d}/modes.json"))
f2, f3 = modes["f_hz"][1], modes["f_hz"][2]
n = failed = 0
def check(name, ok, why=""):
    global n, failed
    n += 1
    failed += not ok
    print(("ok" if ok else "not ok") + f" {n + 4} - {name}" + ("" if ok else f" # {why}"))
off, cov, oo = windows("off"), windows("covariates"), windows("output-only")
check("24 complete windows in each mode", len(off) == len(cov) == len(oo) == 24,
      f"{len(off)} {len(cov)} {len(oo)}")
check("mode off: no compensation member", all("compensation" not in w for w in off))
healthy = [w for w in oo if w["seq"] <= 20]
bad = [(w["seq"], w["f2_hz"], w["f3_hz"]) for w in healthy
       if not (abs(w["f2_hz"] / f2 - 1) < 0.01 and abs(w["f3_hz"] / f3 - 1) < 0.01)]
check(f"f2, f3 of the healthy windows within 1 % of bridge-sim modes ({f2:.4f}, {f3:.4f} Hz)",
      not bad, str(bad))
st = [w["compensation"]["status"] for w in oo]
check("output-only: windows 1-15 training, 16-20 compensated",
      st[:15] == ["training"] * 15 and st[15:20] == ["compensated"] * 5, str(st))
check("output-only: the training windows have the classes of mode off",
      [w["class"] for w in oo[:15]] == [w["class"] for w in off[:15]])
c = [w for w in oo if w["compensation"]["status"] == "compensated"]
check("compensated healthy windows: class normal, changes and temperature part reported",
      all(w["class"] == "normal" and abs(w["compensation"]["f_raw_rel"] -
          w["compensation"]["f_temp_rel"] - w["compensation"]["f_comp_rel"]) < 1e-9
          and w["compensation"]["mode"] == "output-only" for w in c),
      str([(w["seq"], w["class"]) for w in c]))
warm = [w for w in oo if w["seq"] >= 22]
check("output-only: the warm state Tk is outside the training range, no verdict",
      all(w["compensation"]["status"] == "outside_training_range" and w["class"] == "invalid"
          for w in warm), str([(w["seq"], w["compensation"]["status"], w["class"]) for w in warm]))
check("covariates without node temperatures: never trained, the classes of mode off",
      all(w["compensation"]["status"] == "training" for w in cov)
      and [w["class"] for w in cov] == [w["class"] for w in off])
def alerts(m):
    return [l for l in map(json.loads, open(f"{d}/{m}.jsonl")) if l.get("type") == "alert"]
a_off, a_cov = alerts("off"), alerts("covariates")
check("alert messages: warming raised at window 23 in modes off and covariates",
      [(a["seq"], a["event"], a["class"]) for a in a_off][:1] == [(23, "raised", "warming")]
      and [(a["seq"], a["event"], a["class"]) for a in a_cov] ==
      [(a["seq"], a["event"], a["class"]) for a in a_off],
      str([(a["seq"], a["event"], a["class"]) for a in a_off + a_cov]))
check("alert messages: compensation null with mode off (the member present)",
      all("compensation" in a and a["compensation"] is None for a in a_off),
      str([a.get("compensation", "absent") for a in a_off]))
st_cov = {w["seq"]: w["compensation"]["status"] for w in cov}
check("alert messages: compensation \"training\" with covariates, their window's status",
      a_cov and all(a["compensation"] == "training" == st_cov[a["seq"]] for a in a_cov),
      str([(a["seq"], a.get("compensation")) for a in a_cov]))
print(f"1..{n + 4}")
sys.exit(1 if failed else 0)
PY
rc=$?
[ "$TAP_FAILED" -eq 0 ] && [ "$rc" -eq 0 ]
