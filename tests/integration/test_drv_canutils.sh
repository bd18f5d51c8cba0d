#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# can-utils compatibility of the candump log reader and writer (drivers/drv_candump).
#
# How: no shipped program writes logs yet, and test-only programs should not be shipped, so the
# unit test binary $BUILD/tests/test_drv_candump doubles as the tool (see its header comment):
#   --write-log FILE   writes the canonical log (24 frames: 11 classic + 7 FD sample frames,
#                      2 status, 2 remote, 1 error, 1 extended), made by our encoder and writer;
#   --parse-log FILE   prints each frame read by our reader as "ID LEN BYTES..." / "ID LEN R";
#   --decode-log FILE  prints each frame decoded by drv_proto.
# Checks (independent expectations: can-utils' own parsers, and values worked out by hand):
#  1. log2asc accepts our log: 24 frame lines, 7 of them CANFD, with BRS exactly where we set it.
#  2. log2long (can-utils' reader) and our reader agree on ID, length and bytes of every line.
#  3. hand-written lines in `candump -L` style decode to hand-computed values, and log2long
#     reads those lines the same way as we do.
#  4. canplayer, when a vcan interface exists (otherwise skipped, saying so).
source "$(dirname "$0")/../lib/itest.sh"
itest_need "$DEC"
for t in log2asc log2long; do
    if ! command -v $t >/dev/null; then
        tap_fail "can-utils $t installed" "install can-utils (make deps)"
        tap_done
        exit
    fi
done

tap_check "our writer produces the canonical log" "$DEC" --write-log "$tmp/ours.log"
n=$(wc -l <"$tmp/ours.log")
[ "$n" -eq 24 ] && tap_ok "canonical log has 24 lines" || tap_fail "canonical log has 24 lines" "got $n"

# 1. log2asc: frame lines start with a relative time; header lines do not.
if log2asc -I "$tmp/ours.log" -O "$tmp/ours.asc" vcan0 can1 2>"$tmp/asc.err"; then
    tap_ok "log2asc accepts our log"
else
    tap_fail "log2asc accepts our log" "$(cat "$tmp/asc.err")"
fi
frames=$(grep -cE '^ +[0-9]+\.[0-9]+ ' "$tmp/ours.asc")
[ "$frames" -eq 24 ] && tap_ok "log2asc converts all 24 frames" ||
    tap_fail "log2asc converts all 24 frames" "got $frames: $(cat "$tmp/ours.asc")"
fd=$(grep -c ' CANFD ' "$tmp/ours.asc")
[ "$fd" -eq 7 ] && tap_ok "log2asc sees 7 CAN FD frames" || tap_fail "log2asc sees 7 CAN FD frames" "got $fd"
# ASC CANFD line: time CANFD ch Rx id [name] BRS ESI DLC len data...; we set BRS on every other.
brs=$(awk '$2 == "CANFD" { printf "%s", $6 }' "$tmp/ours.asc")
[ "$brs" = "0101010" ] && tap_ok "log2asc reads the BRS flags we wrote" ||
    tap_fail "log2asc reads the BRS flags we wrote" "got '$brs', want 0101010"
err=$(grep -c 'ErrorFrame' "$tmp/ours.asc")
[ "$err" -eq 1 ] && tap_ok "log2asc sees the error frame" || tap_fail "log2asc sees the error frame" "got $err"

# 2. log2long -> "ID LEN BYTES" (remote frames: "ID LEN R"), compared with our reader's view.
normalise_long() {
    awk '{
        id = $3; len = $4; gsub(/[][]/, "", len); out = id " " len
        if ($5 == "remote") out = out " R"
        else for (i = 5; i <= NF; i++) if ($i ~ /^[0-9A-F][0-9A-F]$/) out = out " " $i
        print out
    }'
}
agree_long() { # NAME LOG: log2long's and our reader's view of LOG are the same
    log2long <"$2" | normalise_long >"$tmp/long.txt"
    "$DEC" --parse-log "$2" >"$tmp/mine.txt"
    if diff -u "$tmp/long.txt" "$tmp/mine.txt" >"$tmp/diff.txt"; then
        tap_ok "$1"
    else
        tap_fail "$1" "$(head -40 "$tmp/diff.txt")"
    fi
}
agree_long "log2long and our reader agree on all 24 frames of our log" "$tmp/ours.log"

# 3. Hand-written candump -L lines (format of candump's man page: "(%010lu.%06lu) %s %s").
cat >"$tmp/hand.log" <<'LOG'
(1700000000.123456) vcan0 181#0100E8030000F4FF
(1700000000.133456) vcan0 182#FFFF00008 0FFFF7F
(1700000000.143456) vcan0 183#FFFF0000800100FF
(1700000000.153456) vcan0 283#03020100F3FD0505
(1700000000.163456) can1 181##1D4C3B2A1010000FFFFFF000080563412
(1700000000.173456) vcan0 123#R
(1700000000.183456) vcan0 20000004#0004000000000000
(1700000000.193456) vcan0 184#0000000000000000
LOG
# line 2 deliberately has a blank inside the data: both readers must reject it; remove it for
# the value checks below after checking that we report it.
"$DEC" --decode-log "$tmp/hand.log" >"$tmp/hand.txt"
grep -q '^error bad hex$' "$tmp/hand.txt" && tap_ok "a malformed hand-written line is reported" ||
    tap_fail "a malformed hand-written line is reported" "$(cat "$tmp/hand.txt")"
sed -i 2d "$tmp/hand.log"
"$DEC" --decode-log "$tmp/hand.log" >"$tmp/hand.txt"
# Expected values, by hand: E8 03 00 = 1000; 00 F4 FF = 0xFFF400 - 2^24 = -3072;
# 00 00 80 = invalid marker; 01 00 FF = 0xFF0001 - 2^24 = -65535; 03 02 01 00 = 66051;
# F3 FD = -525; D4 C3 B2 A1 = 2712847316; 56 34 12 = 1193046; 184: node 4 not configured.
cat >"$tmp/want.txt" <<'WANT'
samples node=1 classic index=1 n=2 raw=1000,-3072
samples node=3 classic index=65535 n=2 raw=invalid,-65535
status node=3 counter=66051 temp_centi=-525 flags=0x05 rate=5
samples node=1 fd index=2712847316 n=4 raw=1,-1,invalid,1193046
remote id=0x123 len=0
error-frame class=0x4
other id=0x184 err=-42
WANT
if diff -u "$tmp/want.txt" "$tmp/hand.txt" >"$tmp/diff.txt"; then
    tap_ok "hand-written candump -L lines decode to the hand-computed values"
else
    tap_fail "hand-written candump -L lines decode to the hand-computed values" "$(cat "$tmp/diff.txt")"
fi
agree_long "log2long and our reader agree on the hand-written lines" "$tmp/hand.log"

# 4. canplayer needs a CAN socket; only where vcan0 exists (the qemu vcan stage covers it).
if ip link show vcan0 >/dev/null 2>&1 && command -v canplayer >/dev/null; then
    # classic frames only (vcan0 may lack FD MTU), no error frame (candump does not subscribe)
    grep -v -e ' can1 ' -e ' 2[0-9A-F]\{7\}#' "$tmp/ours.log" >"$tmp/classic.log"
    timeout 5 candump -L -n 16 vcan0 >"$tmp/replayed.log" &
    dump=$!
    sleep 0.5
    canplayer -I "$tmp/classic.log" vcan0=vcan0
    wait $dump
    got=$(wc -l <"$tmp/replayed.log")
    [ "$got" -eq 16 ] && tap_ok "canplayer replays our log on vcan0 (16 classic frames)" ||
        tap_fail "canplayer replays our log on vcan0 (16 classic frames)" "got $got"
else
    tap_skip "canplayer replays our log" "no vcan0 on this host (see the vcan stage)"
fi
tap_done
