#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# scourd-live.sh DIR: the guest-side half of tests/integration/test_vcan_scourd.sh (run through
# vcan-run.sh, classic CAN: MTU 16). The daemon's SocketCAN path, for real, on vcan0, with a
# mosquitto on 127.0.0.1 inside. It only records; the host test judges. DIR (VCAN_OUT) holds the
# inputs the host prepared and receives the results:
#   in:  bin (path of the build's bin/), port (for the broker started here), a.conf b.conf c.conf
#        c2.conf d.conf (scourd configs; X runs with --state-dir in a directory of this run's own),
#        h.log (the scenario's candump log,
#        from bridge-sim on the host), ladder.txt (lines "NAME FILE PROBE CANPLAYER-OPTIONS..."
#        of the speed ladder), tone.bin (feeder records), outage.txt (feeder --at arguments, one
#        "T CMD" a line), bs.args (bridge-sim run options)
#   out: bs.log bs.json (bridge-sim --can, recorded by candump), a.* (item 1: h.log by canplayer
#        into scourd, recorded as rec.log), b.* (item 2: rec.log by canplayer into scourd),
#        c.* c2.* ladder.out (item 3), d.* feeder.json errframes.txt (items 4, 5); for each daemon
#        X: X.sub (mosquitto_sub -v), X.scourd (its stderr), X.rc (its exit status after SIGTERM),
#        X.health (its last health message); log (diagnostics, guest uptime stamps)
out=$1
set -u
cd "$out" || exit 2
B=$(cat bin)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
exec 3>>log
PORT=$(cat port)
# scratch files (the broker's config, candump recordings before they are copied out): a directory
# of this run's own, on the guest's tmpfs there, and never a fixed /tmp path on the host path
scratch=$(mktemp -d "${TMPDIR:-/tmp}/scourd-live.XXXXXX") || exit 2
trap 'rm -rf "$scratch"' EXIT
# fork-free helpers where they run in loops (every fork+exec costs ~0.1-0.3 s under TCG)
log() {
    local up _
    read -r up _ </proc/uptime
    echo "$up $*" >&3
}
rcv_count() { # sets n: receivers registered on vcan0 (all lists: candump is in rcvlist_all,
    local l f # scourd's exact-ID filters in rcvlist_sff, its error mask in rcvlist_err)
    n=0
    for f in /proc/net/can/rcvlist_*; do
        while read -r l; do [[ $l == vcan0\ * ]] && n=$((n + 1)); done <"$f"
    done
}
wait_rcv() { # BEFORE: wait (up to 20 s) until more receivers than BEFORE are registered
    local i
    for ((i = 0; i < 200; i++)); do
        rcv_count
        [ "$n" -gt "$1" ] && return 0
        sleep 0.1
    done
    log "no new receiver on vcan0 (still $n)"
    return 1
}
last_health() { # FILE: sets H to the last health message in FILE, or ""
    local l
    H=
    while read -r l; do [[ $l == scourwatch/*/health\ \{* ]] && H=${l#* }; done <"$1"
}
wait_frames() { # FILE N SECONDS: wait until the daemon's health says input frames + drops >= N
    local i re='"input":\{"frames":([0-9]+),"drops":([0-9]+)'
    for ((i = 0; i < $3 * 5; i++)); do
        last_health "$1"
        if [[ $H =~ $re ]] && [ $((BASH_REMATCH[1] + BASH_REMATCH[2])) -ge "$2" ]; then
            return 0
        fi
        sleep 0.2
    done
    log "wait_frames $1 $2: timed out (${BASH_REMATCH[1]:-?} + ${BASH_REMATCH[2]:-?})"
    return 1
}
lines() { # FILE: sets c to the number of lines starting with '(' (frames of a candump log)
    c=$(grep -c '^(' "$1")
}
# scourd's state directories: in the run's own scratch directory
ST=$scratch
start_daemon() { # NAME: subscriber NAME.sub, scourd -c NAME.conf (state $ST/st-NAME); sets D, SUB
    rcv_count
    local before=$n
    mosquitto_sub -h 127.0.0.1 -p $PORT -t 'scourwatch/#' -v -q 1 >"$1.sub" 2>>log &
    SUB=$!
    "$B/scourd" -c "$1.conf" --state-dir "$ST/st-$1" 2>"$1.scourd" &
    D=$!
    wait_rcv "$before"
    log "$1: scourd $D listening"
}
stop_daemon() { # NAME: last health, SIGTERM, exit status, subscriber stopped after 'offline'
    local i
    sleep 1.2 # one more periodic health message (health_interval_s = 1)
    last_health "$1.sub"
    echo "$H" >"$1.health"
    if kill -0 "$D" 2>/dev/null; then
        kill -TERM "$D"
        wait "$D"
        echo $? >"$1.rc"
    else
        wait "$D"
        echo "gone:$?" >"$1.rc"
    fi
    local l
    for ((i = 0; i < 50; i++)); do
        while read -r l; do [[ $l == */status\ offline ]] && break 2; done <"$1.sub"
        sleep 0.1
    done
    kill "$SUB" 2>/dev/null
    wait "$SUB" 2>/dev/null
    log "$1: stopped, status $(cat "$1.rc")"
}
tm() { # NAME CMD...: runs CMD, appends "NAME wall_s status" to times.txt
    local s=$EPOCHREALTIME rc
    "${@:2}"
    rc=$?
    local e=$EPOCHREALTIME
    echo "$1 $(((${e/./} - ${s/./}) / 1000)) $rc" >>times.txt
    return $rc
}
: >times.txt
want() { [[ " ${SCOURWATCH_VCAN_PARTS:-0 1 2 3 4} " == *" $1 "* ]]; }

printf 'listener %s 127.0.0.1\nallow_anonymous true\npersistence false\n' $PORT >"$scratch/mosq.conf"
mosquitto -c "$scratch/mosq.conf" >>log 2>&1 &
broker=$!
for ((i = 0; i < 100; i++)); do
    (exec 5<>/dev/tcp/127.0.0.1/$PORT) 2>/dev/null && break
    sleep 0.1
done
log "broker up"

# ---- 0. bridge-sim's own --can path, recorded by candump ------------------------------------
if want 0; then
    log "part 0"
    rcv_count
    before=$n
    candump -L -d -r 16777216 vcan0 >"$scratch/bs.log" 2>>log &
    dump=$!
    wait_rcv "$before"
    read -r -a bsargs <bs.args
    tm bridge-sim "$B/bridge-sim" run "${bsargs[@]}" --can vcan0 --speed 10 --json >bs.json 2>>log
    sleep 0.5
    kill -INT "$dump"
    wait "$dump"
    cp "$scratch/bs.log" bs.log
    log "bridge-sim --can done"
fi

# ---- 1. the scenario log by canplayer into scourd, recorded by candump -------------------------
if want 1; then
    log "part 1"
    lines h.log
    nh=$c
    start_daemon a
    rcv_count
    before=$n
    candump -L -d -r 16777216 vcan0 >"$scratch/rec.log" 2>>log &
    dump=$!
    wait_rcv "$before"
    tm canplayer-a canplayer -I h20.log
    wait_frames a.sub "$nh" 60
    kill -INT "$dump"
    wait "$dump"
    stop_daemon a
    cp "$scratch/rec.log" rec.log
fi

# ---- 2. the recorded log by canplayer into a fresh scourd --------------------------------------
if want 2; then
    log "part 2"
    lines rec.log
    nr=$c
    start_daemon b
    tm canplayer-b canplayer -I rec.log
    wait_frames b.sub "$nr" 60
    stop_daemon b
fi

# ---- 3. speed ladder: one daemon, slices of the log at rising speed; then a tiny rcvbuf --------
if want 3; then
    log "part 3"
    start_daemon c
    sent=0
    : >ladder.out
    while read -r name file probe opts; do
        lines "$file"
        read -r -a o <<<"$opts"
        s=$EPOCHREALTIME
        canplayer "${o[@]}" -I "$file"
        rc=$?
        e=$EPOCHREALTIME
        sleep 0.3
        canplayer -I "$probe"
        c=$((c + 1))
        sent=$((sent + c))
        wait_frames c.sub "$sent" 30
        echo "$name $c $(((${e/./} - ${s/./}) / 1000)) $rc $sent $H" >>ladder.out
    done <ladder.txt
    stop_daemon c
    start_daemon c2
    lines cmax.log
    s=$EPOCHREALTIME
    canplayer -t -g 0 -I cmax.log
    e=$EPOCHREALTIME
    sleep 0.3
    canplayer -I pcmax.log
    c=$((c + 1))
    wait_frames c2.sub "$c" 30
    echo "tiny $c $(((${e/./} - ${s/./}) / 1000)) 0 $c $H" >>ladder.out
    stop_daemon c2
fi

# ---- 4. outage: vcan0 down/up, deleted/re-created while the feeder sends; 5. error frames -----
if want 4; then
    log "part 4"
    start_daemon d
    mapfile -t ev <outage.txt
    at=()
    for l in "${ev[@]}"; do at+=(--at "${l%% *}" "${l#* }"); done
    tm feeder /usr/bin/python3 "$here/feeder.py" send tone.bin --speed 20 \
        "${at[@]}" --stats feeder.json 2>>log
    sleep 1
    # error frames: CAN_ERR_FLAG with class bits in can_id; a raw socket with an error mask (all
    # classes) must get each back from the kernel, and the daemon must count them
    tm errframes /usr/bin/python3 - >errframes.txt 2>>log <<'EOF'
import socket, struct
ERR = 0x20000000
BUSOFF, CRTL, PROT, ACK = 0x40, 0x04, 0x08, 0x20
frames = [ERR | BUSOFF] * 3 + [ERR | CRTL] * 2 + [ERR | PROT] + [ERR | ACK] + [ERR | BUSOFF | CRTL]
s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
s.setsockopt(socket.SOL_CAN_RAW, 1, b"")  # CAN_RAW_FILTER: receive nothing
s.bind(("vcan0",))
r = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
r.setsockopt(socket.SOL_CAN_RAW, 2, struct.pack("=I", 0x1FFFFFFF))  # CAN_RAW_ERR_FILTER
r.setsockopt(socket.SOL_CAN_RAW, 1, b"")
r.bind(("vcan0",))
r.settimeout(5)
for cid in frames:
    data = bytes([0, 0x04 if cid & CRTL else 0, 0, 0, 0, 0, 0, 0])  # CAN_ERR_CRTL_RX_WARNING
    s.send(struct.pack("=IB3x8s", cid, 8, data))
    got = struct.unpack("=IB3x8s", r.recv(16))[0]
    print("sent %08X got %08X" % (cid, got))
EOF
    stop_daemon d
fi

kill "$broker" 2>/dev/null
wait "$broker" 2>/dev/null
log "done"
exit 0
