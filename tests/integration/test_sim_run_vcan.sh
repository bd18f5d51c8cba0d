#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# bridge-sim run --can: live frames on a real vcan0 (the host's, or a qemu guest's when the host
# kernel has no CAN; tests/vcan/vcan-run.sh, which says which path it took and never skips).
#   1. `--speed max` for 2 s: candump -L on vcan0 receives exactly the 300 sample + 6 status
#      frames, and their IDs and payloads are identical, in order, to the candump log the same
#      run (same seed) writes with --candump: the live path and the log path share one framer.
#   2. `--speed 1` (real time) for 2 s of samples takes at least 1.9 s of wall time (pacing);
#      `--speed 4` for 4 s of samples takes at least 0.9 s of wall time, and its frames go out
#      within about 1 s: the kernel's receive timestamps (candump -L) of its first and last frame,
#      nominally 0.995 s apart (its --candump log's first and last times / 4), are at most 3 s
#      apart (the guest's TCG on a loaded host delays frames, never advances them), and its first
#      quarter is not a burst (the pacing clock starts at the first frame, not at start-up). The wall time
#      is not bounded above: it includes starting bridge-sim and building the model, which a
#      loaded host can stretch to seconds under TCG (3.07 s seen once, two suites at once).
source "$(dirname "$0")/../lib/tap.sh"
SIM=$BIN/bridge-sim
run=$SCOURWATCH_TOP/tests/vcan/vcan-run.sh
tmp=$(mktemp -d /tmp/test_sim_run_vcan.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
if [ ! -x "$SIM" ] || [ ! -x "$run" ]; then
    tap_fail "bridge-sim and tests/vcan/vcan-run.sh exist" "missing $SIM or $run"
    tap_done
    exit
fi
cat >"$tmp/guest.sh" <<'GUEST'
#!/usr/bin/env bash
# guest side: $1 = bridge-sim, $2 = output directory
sim=$1 out=$2
# -n: candump exits by itself after the expected count and flushes its output (a killed candump
# loses what stdio still buffers); -r: a receive buffer for the whole burst (--speed max sends
# faster than candump reads under TCG; the default buffer holds ~280 frames); timeout: ends it
# if frames are missing
timeout 60 candump -L -n 306 -r 4194304 vcan0 >"$out/live.log" 2>"$out/candump.err" &
cpid=$!
sleep 1
"$sim" run --duration 2 --seed 5 --can vcan0 --speed max 2>"$out/run1.err"
echo "run1 $?" >>"$out/status"
wait "$cpid" 2>/dev/null
"$sim" run --duration 2 --seed 5 --candump "$out/file.log" 2>"$out/run2.err"
echo "run2 $?" >>"$out/status"
t0=$(date +%s.%N)
"$sim" run --duration 2 --seed 5 --can vcan0 --speed 1 2>"$out/run3.err"
echo "run3 $?" >>"$out/status"
t1=$(date +%s.%N)
# the frames of the --speed 4 run as received (kernel timestamps), once candump is registered
timeout 60 candump -L -n "$(cat "$out/n4")" -r 4194304 vcan0 >"$out/live4.log" 2>>"$out/candump.err" &
cpid=$!
for ((i = 0; i < 200; i++)); do
    while read -r l; do [[ $l == vcan0\ * ]] && break 2; done </proc/net/can/rcvlist_all
    sleep 0.1
done
t3=$(date +%s.%N)
"$sim" run --duration 4 --seed 5 --can vcan0 --speed 4 2>"$out/run4.err"
echo "run4 $?" >>"$out/status"
t2=$(date +%s.%N)
echo "$t0 $t1 $t3 $t2" >"$out/times"
wait "$cpid" 2>/dev/null
GUEST
# the --speed 4 run's frames, from the log path on the host: their count (for candump -n) and
# the nominal span of their times at 4x
"$SIM" run --duration 4 --seed 5 --candump "$tmp/file4.log" 2>/dev/null
wc -l <"$tmp/file4.log" >"$tmp/n4"
VCAN_OUT=$tmp VCAN_TIMEOUT=240 "$run" -- bash "$tmp/guest.sh" "$SIM" "$tmp" >"$tmp/stdout" 2>"$tmp/stderr"
rc=$?
path=$(grep -m1 -E '^vcan-run: (host vcan0|qemu guest, kernel [^ ]+)' "$tmp/stderr")
echo "# path taken: ${path#vcan-run: }"
if [ "$rc" -ne 0 ]; then
    tap_fail "vcan-run ran the guest script (status $rc; 124 timeout, 125 harness failure)" \
        "$(tail -n 30 "$tmp/stderr")"
    tap_done
    exit
fi
tap_ok "vcan-run ran the guest script (${path#vcan-run: })"
st=$(tr '\n' ' ' <"$tmp/status")
[ "$st" = "run1 0 run2 0 run3 0 run4 0 " ] && tap_ok "all four runs exit 0" ||
    tap_fail "all four runs exit 0" "$st; $(cat "$tmp"/run*.err)"
n=$(wc -l <"$tmp/live.log")
[ "$n" -eq 306 ] && tap_ok "candump received 306 frames live" || tap_fail "candump received 306 frames live" "got $n; $(head -3 "$tmp/candump.err")"
if cmp -s <(cut -d' ' -f3 "$tmp/live.log") <(cut -d' ' -f3 "$tmp/file.log"); then
    tap_ok "live frames identical to the --candump log of the same run"
else
    tap_fail "live frames identical to the --candump log of the same run" \
        "$(diff <(cut -d' ' -f3 "$tmp/live.log") <(cut -d' ' -f3 "$tmp/file.log") | head -5)"
fi
read -r t0 t1 t3 t2 <"$tmp/times"
tap_check "--speed 1: 2 s of samples take >= 1.9 s (got $(echo "$t1 - $t0" | bc) s)" \
    /usr/bin/python3 -c "import sys; d = float(sys.argv[2]) - float(sys.argv[1]); assert d >= 1.9, d" "$t0" "$t1"
tap_check "--speed 4: 4 s of samples take >= 0.9 s (got $(echo "$t2 - $t3" | bc) s)" \
    /usr/bin/python3 -c "import sys; d = float(sys.argv[2]) - float(sys.argv[1]); assert d >= 0.9, d" "$t3" "$t2"
span() { # candump -L FILE: last time - first time, s
    awk -F'[()]' 'NR == 1 { a = $2 } { b = $2 } END { printf "%.3f", b - a }' "$1"
}
nominal=$(awk -v s="$(span "$tmp/file4.log")" 'BEGIN { printf "%.3f", s / 4 }')
got=$(span "$tmp/live4.log")
tap_check "--speed 4: its $(cat "$tmp/n4") frames go out in <= 3 s (got $got s on the wire, nominal $nominal s)" \
    bash -c "[ \$(wc -l <'$tmp/live4.log') -eq $(cat "$tmp/n4") ] && awk 'BEGIN { exit !($got <= 3 && $got > 0) }'"
# The first frames are paced too: the first quarter of the frames (nominally a quarter of the
# span) does not come in a burst because the model took its time to build before the first one
# (the pacing clock starts at the first frame). At least 80 % of the nominal span: a frame is
# never sent early, and the kernel's receive stamps lag their sends by far less than the 50 ms
# of slack this leaves.
q=$(( $(cat "$tmp/n4") / 4 ))
nq=$(head -n "$q" "$tmp/file4.log" | awk -F'[()]' 'NR == 1 { a = $2 } { b = $2 } END { printf "%.3f", (b - a) / 4 }')
gq=$(head -n "$q" "$tmp/live4.log" | awk -F'[()]' 'NR == 1 { a = $2 } { b = $2 } END { printf "%.3f", b - a }')
tap_check "--speed 4: the first $q frames span >= 80 % of their nominal $nq s (got $gq s): no start-up burst" \
    awk "BEGIN { exit !($gq >= 0.8 * $nq) }"
tap_done
