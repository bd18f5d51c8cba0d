#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
#
# tests/deb/cross-test.sh (make check-arm64, after the cross build into $BUILD, default
# build-arm64): the arm64 build run under qemu-user (qemu-aarch64-static, the arm64 libraries
# of Debian's multiarch from /usr/lib/aarch64-linux-gnu), against the x86-64 build in
# $NATIVE_BUILD (default build):
#  - the standard scenario end to end on arm64 (bridge-sim into a candump log, scourd --replay
#    to a mosquitto on loopback): 22 windows, the same classes as on x86-64, f and MSR of
#    every window equal to the x86-64 run within a relative 1e-6; the same x86-64 candump log
#    through the arm64 scourd too (the analysis alone), within 1e-9;
#  - every unit test of the arm64 build passes.
# Why not bit-equal: -std=c11 keeps GCC from contracting a*b+c into FMA on either
# architecture, and glibc is the same version, but FFTW's and OpenBLAS's kernels differ by
# architecture (SSE2/AVX against NEON: other summation orders), so sums differ in the last
# bits (1e-15 relative); the simulator quantizes to integer counts, where such a difference
# can move a sample by one count, which changes f and MSR by far less than 1e-6 (their
# window-to-window scatter is 1e-2). What the detection uses (classes, alerts) must be equal.
set -u
top=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${BUILD:-build-arm64}
NATIVE_BUILD=${NATIVE_BUILD:-build}
export SCOURWATCH_TOP=$top
source "$top/tests/lib/tap.sh"
source "$top/tests/lib/daemon.sh"
QEMU=$(command -v qemu-aarch64-static || command -v qemu-aarch64) ||
    { echo "not ok 1 - qemu-aarch64-static is installed (make deps-arm64)"; exit 1; }
export QEMU_LD_PREFIX=/
A=$top/$BUILD/bin
X=$top/$NATIVE_BUILD/bin
T=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$T"' EXIT
out=$top/$BUILD/cross-test
mkdir -p "$out"

tap_check "the arm64 scourd is an aarch64 ELF" sh -c "file '$A/scourd' | grep -q 'ARM aarch64'"

run() { # ARCH-BIN-DIR LOG OUT.txt: scourd --replay LOG to a fresh broker, windows into OUT
    local bin=$1 log=$2 sub=$3 pre=()
    [ "$bin" = "$A" ] && pre=("$QEMU")
    {
        sed -n '1,/^\[mqtt\]/p' "$top/etc/scourd.conf" | sed '$d'
        printf '[mqtt]\nhost = 127.0.0.1\nport = %s\n' "$MQTT_PORT"
    } >"$T/c.conf"
    mqtt_sub "$sub"
    "${pre[@]}" "$bin/scourd" -c "$T/c.conf" --replay "$log" --exit-on-eof 2>"$sub.err"
    local rc=$?
    sub_stop "$sub" "status offline"
    return $rc
}
mqtt_start "$T/broker"
scn=$top/sim/scenarios/standard.scn
t0=$(date +%s)
"$X/bridge-sim" run --scenario "$scn" --method modal --snr 20 --candump "$T/x86.log" 2>/dev/null
tx=$(($(date +%s) - t0))
t0=$(date +%s)
tap_check "arm64 bridge-sim runs the standard scenario under qemu-user" \
    "$QEMU" "$A/bridge-sim" run --scenario "$scn" --method modal --snr 20 --candump "$T/arm.log"
ta=$(($(date +%s) - t0))
echo "# bridge-sim: x86-64 $tx s, arm64 under qemu $ta s"
if cmp -s "$T/x86.log" "$T/arm.log"; then
    echo "# the two candump logs are byte-identical"
else
    echo "# candump logs differ in $(cmp -l "$T/x86.log" "$T/arm.log" 2>/dev/null | wc -l) bytes"
fi
t0=$(date +%s)
tap_check "x86-64 scourd replays its log" run "$X" "$T/x86.log" "$T/x86.txt"
tap_check "arm64 scourd replays its log under qemu-user" run "$A" "$T/arm.log" "$T/arm.txt"
tap_check "arm64 scourd replays the x86-64 log under qemu-user" run "$A" "$T/x86.log" "$T/armx.txt"
echo "# replays: $(($(date +%s) - t0)) s"
compare() { # A.txt B.txt TOL
    /usr/bin/python3 - "$@" <<'PYEOF'
import json, sys
def windows(p):
    w = {}
    for line in open(p):
        topic, _, payload = line.rstrip("\n").partition(" ")
        if topic.endswith("/window"):
            o = json.loads(payload); w.setdefault(o["seq"], o)
    return [w[k] for k in sorted(w)]
a, b, tol = windows(sys.argv[1]), windows(sys.argv[2]), float(sys.argv[3])
assert len(a) == len(b) == 22, (len(a), len(b))
worst = 0.0
for x, y in zip(a, b):
    assert x["class"] == y["class"], (x["seq"], x["class"], y["class"])
    for k in ("f_mean", "msr_mean", "f_std", "msr_std"):
        if x[k] is None or y[k] is None:
            assert x[k] == y[k]; continue
        d = abs(x[k] - y[k]) / max(abs(x[k]), 1e-300)
        worst = max(worst, d)
        assert d <= tol, (x["seq"], k, x[k], y[k], d)
print("22 windows, the same classes; largest relative difference of f, MSR and their stds: %.3g" % worst)
PYEOF
}
tap_check "arm64 end to end = x86-64: classes equal, f and MSR within 1e-6" \
    compare "$T/x86.txt" "$T/arm.txt" 1e-6
tap_check "arm64 analysis of the x86-64 log = x86-64: within 1e-9" \
    compare "$T/x86.txt" "$T/armx.txt" 1e-9
compare "$T/x86.txt" "$T/arm.txt" 1 | sed 's/^/# end to end: /'
compare "$T/x86.txt" "$T/armx.txt" 1 | sed 's/^/# same log: /'
cp "$T/x86.txt" "$T/arm.txt" "$T/armx.txt" "$out/" 2>/dev/null
# the unit tests last: under emulation they take the longest (test_dsp_msr above all)
t0=$(date +%s)
n=0 bad=()
for t in "$top/$BUILD"/tests/test_*; do
    [ -x "$t" ] || continue
    n=$((n + 1))
    if ! (cd "$top" && CMOCKA_MESSAGE_OUTPUT=TAP timeout 900 "$QEMU" "$t" >"$T/$(basename "$t").log" 2>&1); then
        bad+=("$(basename "$t")")
        tail -n 15 "$T/$(basename "$t").log" | sed 's/^/# /'
    fi
done
tap_check "all $n arm64 unit tests pass under qemu-user ($(($(date +%s) - t0)) s)" test ${#bad[@]} -eq 0
[ ${#bad[@]} -eq 0 ] || echo "# failed: ${bad[*]}"
tap_done
