#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# vcan-selftest.sh OUTDIR PORT: the half of tests/integration/test_vcan_harness.sh that runs
# through vcan-run.sh (with VCAN_FD=1), on the host's vcan0 or inside the guest. It only records
# what happens, in OUTDIR (which must be writable there: VCAN_OUT); the test on the host judges it.
#   OUTDIR/env        pwd, SCOURWATCH_SELFTEST_TOKEN, VCAN_GUEST, VCAN_IP_TOOL as seen here
#   OUTDIR/mtu        MTU of vcan0
#   OUTDIR/candump    `candump -L vcan0` while one classic and one CAN FD frame are sent
#   OUTDIR/cansend.rc exit status of the two cansend calls
#   OUTDIR/afcan      python3 opening a raw CAN socket and sending/receiving one frame itself
#   OUTDIR/mqtt       what mosquitto_sub received from a mosquitto on 127.0.0.1:PORT
#   OUTDIR/log        diagnostics
# Exit status 0 when every step could be attempted (the checks are the test's).
out=$1
port=$2
set -u
exec 3>>"$out/log"
# No forks in loops and helpers: every fork+exec costs ~0.25 s under TCG on a loaded machine.
log() {
    local up _
    read -r up _ </proc/uptime
    echo "$up $*" >&3
}

{
    echo "pwd=$(pwd -P)"
    echo "token=${SCOURWATCH_SELFTEST_TOKEN:-}"
    echo "guest=${VCAN_GUEST:-0}"
    echo "ip=${VCAN_IP_TOOL:-}"
} >"$out/env"
cat /sys/class/net/vcan0/mtu >"$out/mtu"

# ---- candump / cansend ------------------------------------------------------------------------
# Wait until candump's socket is registered (a receiver on vcan0 in /proc/net/can/rcvlist_all),
# so that no frame is sent before it listens; 20 s cap (TCG is slow, the machine may be loaded).
rcv_count() { # sets n: receivers registered on vcan0
    local l
    n=0
    while read -r l; do [[ $l == vcan0* ]] && n=$((n + 1)); done </proc/net/can/rcvlist_all
}
rcv_count
before=$n
candump -L -n 2 -T 20000 vcan0 >"$out/candump" 2>>"$out/log" &
dump=$!
for ((i = 0; i < 200; i++)); do
    rcv_count
    [ "$n" -gt "$before" ] && break
    sleep 0.1
done
log "candump listening (receivers on vcan0: $before -> $n)"
rc1=0 rc2=0
cansend vcan0 181#0100E8030000F4FF >>"$out/log" 2>&1 || rc1=$?
cansend vcan0 181##10102030405060708090A0B0C >>"$out/log" 2>&1 || rc2=$?
echo "$rc1 $rc2" >"$out/cansend.rc"
wait "$dump"
log "candump exited with $?"

# ---- a raw CAN socket from another host binary --------------------------------------------------
# Debian's python3 (not the pyenv one first on PATH): AF_CAN/CAN_RAW socket, bound to vcan0, with
# its own frames looped back (CAN_RAW_RECV_OWN_MSGS), one frame sent and read back.
/usr/bin/python3 - >"$out/afcan" 2>>"$out/log" <<'EOF'
import socket, struct
s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
s.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_RECV_OWN_MSGS, 1)
s.settimeout(10)
s.bind(("vcan0",))
s.send(struct.pack("=IB3x8s", 0x281, 8, bytes.fromhex("1122334455667788")))
can_id, dlc, data = struct.unpack("=IB3x8s", s.recv(16))
print("%03X#%s" % (can_id, data[:dlc].hex().upper()))
EOF

# ---- mosquitto on 127.0.0.1 ----------------------------------------------------------------------
cat >"$out/mosquitto.conf" <<EOF
listener $port 127.0.0.1
allow_anonymous true
persistence false
EOF
mosquitto -c "$out/mosquitto.conf" >>"$out/log" 2>&1 &
broker=$!
up=0
for ((i = 0; i < 100; i++)); do
    if mosquitto_pub -h 127.0.0.1 -p "$port" -t vcan-selftest/probe -m x 2>/dev/null; then
        up=1
        break
    fi
    sleep 0.2
done
log "broker up=$up"
# A retained QoS 1 message, then a subscriber that must receive exactly it.
msg="vcan-selftest ${SCOURWATCH_SELFTEST_TOKEN:-}"
mosquitto_pub -h 127.0.0.1 -p "$port" -q 1 -r -t scourwatch/vcan-selftest -m "$msg" 2>>"$out/log"
mosquitto_sub -h 127.0.0.1 -p "$port" -q 1 -t scourwatch/vcan-selftest -C 1 -W 20 \
    >"$out/mqtt" 2>>"$out/log"
log "mosquitto_sub exited with $?"
kill "$broker" 2>/dev/null
wait "$broker" 2>/dev/null
echo "selftest stdout marker"
echo "selftest stderr marker" >&2
exit 0
