#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# test_vcan_harness: tests/vcan/vcan-run.sh runs commands where a real vcan0 exists (the host's,
# or a qemu guest's when the host kernel has no CAN) and hands back their output and status.
#   1. VCAN_FD=1: tests/vcan/vcan-selftest.sh through the harness: `candump -L vcan0` sees exactly
#      the classic and the CAN FD frame that cansend wrote; Debian's python3 opens a raw CAN socket
#      and reads its own frame back; a mosquitto on 127.0.0.1 inside passes a retained QoS 1
#      message to mosquitto_sub; working directory, environment and VCAN_OUT come through.
#   2. a failing command, run from a directory under /tmp: its exit status (3), stdout and stderr
#      come back; the directory's file is readable; MTU 16 without VCAN_FD; in the guest, with
#      busybox ip (VCAN_IP=busybox), while run 1 used the host's iproute2 ip.
#   3. VCAN_TIMEOUT=15 with `sleep 1000`: status 124 well before the sleep ends, qemu gone.
#   4. harness failures (no command, no qemu for --force-guest) are status 125, never a pass.
#   5. the host path's create/MTU/delete/restore bookkeeping, against a stand-in `ip`.
#   6. (guest path) the initramfs cache: reused when unchanged, rebuilt when the init changes.
# Which path was taken is printed as a TAP comment. When neither path can run, every check of
# 1-3 fails: no vcan check is ever skipped (only 6, which needs the guest image, on the host path).
source "$(dirname "$0")/../lib/tap.sh"
run=$SCOURWATCH_TOP/tests/vcan/vcan-run.sh
cd "$SCOURWATCH_TOP" || exit 2
top=$(pwd -P)
tmp=$(mktemp -d /tmp/test_vcan_harness.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
out=$tmp/out
mkdir -p "$out"
check_eq() { # NAME GOT WANT
    if [ "$2" = "$3" ]; then tap_ok "$1"; else tap_fail "$1" "got: $2
want: $3"; fi
}

if /usr/bin/python3 -c 'import socket; socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)' \
    2>/dev/null; then
    echo "# host kernel: AF_CAN available"
else
    echo "# host kernel: no AF_CAN (socket() fails), so vcan needs the qemu guest"
fi

# ---- 1. selftest ------------------------------------------------------------------------------------
token=st$RANDOM$RANDOM
port=$((20000 + RANDOM % 20000))
t0=$SECONDS
SCOURWATCH_SELFTEST_TOKEN=$token VCAN_FD=1 VCAN_OUT=$out VCAN_TIMEOUT=150 \
    "$run" -- bash tests/vcan/vcan-selftest.sh "$out" "$port" >"$tmp/stdout" 2>"$tmp/stderr"
rc=$?
echo "# selftest run: status $rc in $((SECONDS - t0)) s"
path=$(head -1 "$tmp/stderr" | grep -E '^vcan-run: (host vcan0|qemu guest, kernel [^ ]+)')
if [ -n "$path" ]; then
    echo "# path taken: ${path#vcan-run: }"
    tap_ok "vcan-run says which path it took, on its first stderr line"
else
    tap_fail "vcan-run says which path it took, on its first stderr line" "$(cat "$tmp/stderr")"
fi
case $path in *"qemu guest"*) guest=1 ;; *) guest=0 ;; esac
if [ "$rc" -eq 0 ]; then
    tap_ok "selftest ran through vcan-run (status 0)"
else
    tap_fail "selftest ran through vcan-run (status $rc; 125 = neither host nor guest path ran)" \
        "$(tail -n 60 "$tmp/stderr")"
fi

# candump -L format: "(seconds.microseconds) iface id#data"; classic frame exactly as sent; the FD
# frame as sent (BRS flag 1, 12 data bytes, a valid FD length so nothing is padded), except that
# kernels from 6.1's later stable releases on also set CANFD_FDF (0x04): flags 1 or 5.
mapfile -t dump <"$out/candump" 2>/dev/null
ts='\([0-9]{10}\.[0-9]{6}\)'
if [ "${#dump[@]}" -eq 2 ] &&
    [[ ${dump[0]} =~ ^${ts}\ vcan0\ 181#0100E8030000F4FF$ ]] &&
    [[ ${dump[1]} =~ ^${ts}\ vcan0\ 181##[15]0102030405060708090A0B0C$ ]]; then
    tap_ok "candump -L vcan0 captured exactly the classic and the CAN FD frame"
else
    tap_fail "candump -L vcan0 captured exactly the classic and the CAN FD frame" \
        "got: $(cat "$out/candump" 2>&1)
log: $(cat "$out/log" 2>&1)"
fi
check_eq "both cansend calls succeeded" "$(cat "$out/cansend.rc" 2>&1)" "0 0"
check_eq "vcan0 has MTU 72 with VCAN_FD=1" "$(cat "$out/mtu" 2>&1)" 72
check_eq "a host binary (python3) opens a raw CAN socket and reads back its frame" \
    "$(cat "$out/afcan" 2>&1)" "281#1122334455667788"
if [ "$(cat "$out/mqtt" 2>&1)" = "vcan-selftest $token" ]; then
    tap_ok "mosquitto on 127.0.0.1:$port: mosquitto_pub -> mosquitto_sub round trip"
else
    tap_fail "mosquitto on 127.0.0.1:$port: mosquitto_pub -> mosquitto_sub round trip" \
        "got: $(cat "$out/mqtt" 2>&1)
log: $(cat "$out/log" 2>&1)"
fi
tap_check "working directory passed through" grep -qxF "pwd=$top" "$out/env"
tap_check "SCOURWATCH_* environment passed through" grep -qxF "token=$token" "$out/env"
tap_check "VCAN_GUEST matches the path taken" grep -qxF "guest=$guest" "$out/env"
if [ "$(cat "$tmp/stdout")" = "selftest stdout marker" ] &&
    grep -qxF "selftest stderr marker" "$tmp/stderr"; then
    tap_ok "stdout and stderr come back, each on its own stream"
else
    tap_fail "stdout and stderr come back, each on its own stream" \
        "stdout: $(cat "$tmp/stdout")
stderr: $(cat "$tmp/stderr")"
fi

# ---- 2. failing command ------------------------------------------------------------------------------
# Run from a working directory under /tmp that is not VCAN_OUT (the guest has its own /tmp; the
# harness must still show this directory, read-only).
mkdir -p "$tmp/cwd"
echo "cwd-marker $token" >"$tmp/cwd/marker"
t0=$SECONDS
# In the guest, VCAN_IP=busybox makes it bring the interfaces up with busybox ip (the fallback).
(cd "$tmp/cwd" && VCAN_IP=busybox VCAN_TIMEOUT=120 "$run" -- \
    bash -c 'cat /sys/class/net/vcan0/mtu; cat marker; echo to-stderr >&2; echo "ip=${VCAN_IP_TOOL:-}"; cat <(echo procsubst-ok); exit 3') \
    >"$tmp/stdout2" 2>"$tmp/stderr2"
rc=$?
echo "# failing-command run: status $rc in $((SECONDS - t0)) s"
if [ "$rc" -eq 3 ]; then
    tap_ok "a failing command's exit status (3) comes back"
else
    tap_fail "a failing command's exit status (3) comes back (got $rc)" "$(tail -n 40 "$tmp/stderr2")"
fi
check_eq "its stdout comes back; MTU 16 (classic CAN) without VCAN_FD; cwd under /tmp readable" \
    "$(sed -n 1,2p "$tmp/stdout2")" "16
cwd-marker $token"
if [ "$guest" = 1 ]; then
    check_eq "guest: VCAN_IP=busybox brought vcan0 up with busybox ip" \
        "$(sed -n 3p "$tmp/stdout2")" "ip=busybox"
    check_eq "guest: by default vcan0 is brought up with the host's iproute2 ip" \
        "$(grep -x 'ip=.*' "$out/env")" "ip=iproute2"
fi
check_eq "bash process substitution works (/dev/fd)" "$(sed -n 4p "$tmp/stdout2")" procsubst-ok
tap_check "its stderr comes back" grep -qxF to-stderr "$tmp/stderr2"

# ---- 3. timeout ---------------------------------------------------------------------------------------
# 15 s: long enough for the guest to boot on an idle machine, so that usually the command itself
# is what gets killed; the check holds either way. Allowed: 15 s + 15 s for image check and kill.
t0=$SECONDS
mkdir -p "$tmp/out3"
VCAN_OUT=$tmp/out3 VCAN_TIMEOUT=15 "$run" -- bash -c 'touch "$VCAN_OUT/started"; exec sleep 1000' \
    >"$tmp/stdout3" 2>"$tmp/stderr3"
rc=$?
dt=$((SECONDS - t0))
started=no
[ -f "$tmp/out3/started" ] && started=yes
echo "# timeout run: status $rc in $dt s (the command had started: $started)"
if [ "$rc" -eq 124 ] && [ "$dt" -le 30 ] && grep -q 'FAILED: timeout' "$tmp/stderr3"; then
    tap_ok "VCAN_TIMEOUT=15 ends 'sleep 1000' with status 124 in $dt s"
else
    tap_fail "VCAN_TIMEOUT=15 ends 'sleep 1000' with status 124 (got $rc in $dt s)" \
        "$(tail -n 30 "$tmp/stderr3")"
fi
qpg=$(sed -n 's/.*qemu (process group \([0-9]*\)) killed.*/\1/p' "$tmp/stderr3")
if [ "$guest" = 1 ]; then
    if [ -n "$qpg" ] && ! kill -0 -- "-$qpg" 2>/dev/null; then
        tap_ok "the timed-out qemu (process group $qpg) is gone"
    else
        tap_fail "the timed-out qemu (process group ${qpg:-?}) is gone" "$(tail -n 5 "$tmp/stderr3")"
    fi
fi

# ---- 4. harness failures ------------------------------------------------------------------------------
"$run" >/dev/null 2>"$tmp/stderr4"
rc=$?
tap_check "no command: status 125 with a message" \
    bash -c "[ $rc -eq 125 ] && grep -q 'FAILED: no command' '$tmp/stderr4'"
VCAN_QEMU=/nonexistent/qemu "$run" --force-guest -- true >/dev/null 2>"$tmp/stderr5"
rc=$?
tap_check "guest path impossible (no qemu): status 125, not success" \
    bash -c "[ $rc -eq 125 ] && grep -q 'FAILED: .*no /nonexistent/qemu' '$tmp/stderr5'"

# ---- 5. the host path's bookkeeping, with a stand-in `ip` ----------------------------------------
# This host may have no vcan, so the host path is checked against a fake ip/modprobe that keeps
# interface state in files and logs every call. Expected, from what vcan-run.sh promises: an
# interface it creates is deleted afterwards; an existing one whose MTU it changes gets it back.
fake=$tmp/fakebin
mkdir -p "$fake/state"
cat >"$fake/ip" <<'FAKE'
#!/bin/bash
st=$(dirname "$0")/state
echo "ip $*" >>"$st/../calls"
[ "$1" = -d ] && shift
case "$1 $2" in
"link show")
    [ -f "$st/$4" ] || exit 1
    echo "2: $4: <NOARP,UP,LOWER_UP> mtu $(cat "$st/$4") qdisc noqueue state UNKNOWN"
    echo "    link/can  promiscuity 0 minmtu 0 maxmtu 0"
    echo "    vcan numtxqueues 1 numrxqueues 1"
    ;;
"link add") echo 72 >"$st/$4" ;;
"link set")
    [ -f "$st/$4" ] || exit 1
    if [ "$5" = mtu ]; then echo "$6" >"$st/$4"; fi
    ;;
"link del") rm "$st/$4" ;;
*) exit 1 ;;
esac
FAKE
cat >"$fake/modprobe" <<'FAKE'
#!/bin/sh
echo "modprobe $*" >>"$(dirname "$0")/calls"
FAKE
chmod +x "$fake/ip" "$fake/modprobe"
: >"$fake/calls"
# (VCAN_NETNS=0: the host's own namespace; the private one is checked after these)
VCAN_NETNS=0 PATH=$fake:$PATH "$run" --force-host -- bash -c 'echo "ran guest=$VCAN_GUEST"; exit 4' \
    >"$tmp/stdout6" 2>"$tmp/stderr6"
rc=$?
want="modprobe vcan
ip link add dev vcan0 type vcan
ip link set dev vcan0 down
ip link set dev vcan0 mtu 16
ip link set dev vcan0 up
ip link del dev vcan0"
got=$(grep -v ' show ' "$fake/calls")
if [ "$rc" -eq 4 ] && [ "$(cat "$tmp/stdout6")" = "ran guest=0" ] &&
    [ "$(head -1 "$tmp/stderr6")" = "vcan-run: host vcan0 (created here)" ] &&
    [ "$got" = "$want" ] && [ ! -f "$fake/state/vcan0" ]; then
    tap_ok "host path: vcan0 created, MTU 16, up, command run (status 4 back), deleted"
else
    tap_fail "host path: vcan0 created, MTU 16, up, command run (status 4 back), deleted" \
        "status $rc; stdout: $(cat "$tmp/stdout6"); stderr: $(cat "$tmp/stderr6"); calls: $got"
fi
echo 16 >"$fake/state/vcan0"
: >"$fake/calls"
VCAN_NETNS=0 VCAN_FD=1 PATH=$fake:$PATH "$run" --force-host -- true >/dev/null 2>"$tmp/stderr7"
rc=$?
want="ip link set dev vcan0 down
ip link set dev vcan0 mtu 72
ip link set dev vcan0 up
ip link set dev vcan0 down
ip link set dev vcan0 mtu 16
ip link set dev vcan0 up"
got=$(grep -v ' show ' "$fake/calls")
if [ "$rc" -eq 0 ] && [ "$(head -1 "$tmp/stderr7")" = "vcan-run: host vcan0" ] &&
    [ "$got" = "$want" ] && [ "$(cat "$fake/state/vcan0")" = 16 ]; then
    tap_ok "host path: existing vcan0 set to MTU 72 for VCAN_FD=1, then its MTU 16 restored, kept"
else
    tap_fail "host path: existing vcan0 set to MTU 72 for VCAN_FD=1, then its MTU 16 restored, kept" \
        "status $rc; stderr: $(cat "$tmp/stderr7"); calls: $got"
fi

# The host path in a network namespace of its own (root): a stand-in ip whose interfaces live in
# the namespace it runs in (state per /proc/self/ns/net, as the kernel keeps them), with an
# existing vcan0 in this test's namespace that must stay untouched. Expected: the command runs in
# another network namespace than this test's, with its own vcan0 created there; this one's vcan0
# keeps its MTU; stderr says so.
if [ "$(id -u)" -eq 0 ] && unshare -n true 2>/dev/null; then
    nsfake=$tmp/nsfake
    mkdir -p "$nsfake"
    cat >"$nsfake/ip" <<'FAKE'
#!/bin/bash
st=$(dirname "$0")/state-$(readlink /proc/self/ns/net | tr -cd 0-9)
mkdir -p "$st"
echo "$(basename "$st") ip $*" >>"$(dirname "$0")/calls"
[ "$1" = -d ] && shift
[ "$4" = lo ] && exit 0
case "$1 $2" in
"link show")
    [ -f "$st/$4" ] || exit 1
    echo "2: $4: <NOARP,UP,LOWER_UP> mtu $(cat "$st/$4") qdisc noqueue state UNKNOWN"
    echo "    vcan numtxqueues 1 numrxqueues 1"
    ;;
"link add")
    [ -f "$st/$4" ] && exit 2
    # vcan-run's probe: its namespace vanishes with it, which a stand-in cannot see (and the
    # kernel reuses namespace inode numbers), so its interfaces leave no state
    tr '\0' '\n' <"/proc/$PPID/cmdline" | grep -qx probe || echo 72 >"$st/$4"
    ;;
"link set") [ -f "$st/$4" ] || exit 1; if [ "$5" = mtu ]; then echo "$6" >"$st/$4"; fi ;;
"link del") rm "$st/$4" ;;
*) exit 1 ;;
esac
FAKE
    printf '#!/bin/sh\n' >"$nsfake/modprobe"
    chmod +x "$nsfake/ip" "$nsfake/modprobe"
    myns=$(readlink /proc/self/ns/net | tr -cd 0-9)
    mkdir -p "$nsfake/state-$myns"
    echo 16 >"$nsfake/state-$myns/vcan0"
    : >"$nsfake/calls"
    PATH=$nsfake:$PATH "$run" --force-host -- bash -c \
        'echo "ns=$(readlink /proc/self/ns/net | tr -cd 0-9) guest=$VCAN_GUEST"; exit 5' \
        >"$tmp/stdout8" 2>"$tmp/stderr8"
    rc=$?
    ns8=$(sed -n 's/^ns=\([0-9]*\) guest=0$/\1/p' "$tmp/stdout8")
    if [ "$rc" -eq 5 ] && [ -n "$ns8" ] && [ "$ns8" != "$myns" ] &&
        [ "$(head -1 "$tmp/stderr8")" = "vcan-run: host vcan0 (created here, in a network namespace of its own)" ] &&
        grep -q "^state-$ns8 ip link add dev vcan0 type vcan\$" "$nsfake/calls" &&
        ! grep -q "^state-$myns ip link \(add\|set\|del\)" "$nsfake/calls" &&
        [ "$(cat "$nsfake/state-$myns/vcan0")" = 16 ]; then
        tap_ok "host path: the command in a network namespace of its own, vcan0 made there, this one's untouched"
    else
        tap_fail "host path: the command in a network namespace of its own, vcan0 made there, this one's untouched" \
            "status $rc (want 5); stdout: $(cat "$tmp/stdout8"); this namespace $myns; stderr: $(cat "$tmp/stderr8"); calls: $(cat "$nsfake/calls")"
    fi
else
    tap_skip "host path in a network namespace of its own" "needs root and unshare -n"
fi

# ---- 6. the initramfs cache ----------------------------------------------------------------------
# On a private cache holding (hard links to) the kernel the guest runs just used: the same inputs
# give the same image without a rebuild; a changed init script gives a new image that carries it.
if [ "$guest" = 1 ]; then
    eval "$("$SCOURWATCH_TOP/tests/vcan/vcan-image.sh" 2>/dev/null)"
    kdir=$(dirname "$VCAN_KERNEL")
    c=$tmp/cache
    mkdir -p "$c"
    cp -al "$kdir" "$c/"
    cp "$(dirname "$kdir")/resolved" "$c/" 2>/dev/null
    cp -r "$SCOURWATCH_TOP/tests/vcan" "$tmp/vcan"
    img() { SCOURWATCH_VCAN_CACHE=$c "$tmp/vcan/vcan-image.sh" 2>>"$tmp/img.err" | sed -n 's/^VCAN_INITRD=//p'; }
    i1=$(img)
    n1=$(grep -c building "$tmp/img.err")
    i2=$(img)
    n2=$(grep -c building "$tmp/img.err")
    echo "# cache check (changed init script)" >>"$tmp/vcan/vcan-init.sh"
    i3=$(img)
    n3=$(grep -c building "$tmp/img.err")
    if [ -n "$i1" ] && [ "$i1" = "$i2" ] && [ "$n1" = 1 ] && [ "$n2" = 1 ]; then
        tap_ok "initramfs cache: unchanged inputs reuse the image (no rebuild)"
    else
        tap_fail "initramfs cache: unchanged inputs reuse the image (no rebuild)" \
            "$i1 / $i2, builds $n1 $n2: $(cat "$tmp/img.err")"
    fi
    if [ -n "$i3" ] && [ "$i3" != "$i1" ] && [ "$n3" = 2 ] &&
        busybox cpio -i --to-stdout init <"$i3" 2>/dev/null | cmp -s - "$tmp/vcan/vcan-init.sh"; then
        tap_ok "initramfs cache: a changed init script rebuilds the image, which carries it"
    else
        tap_fail "initramfs cache: a changed init script rebuilds the image, which carries it" \
            "$i1 -> $i3, builds $n3: $(cat "$tmp/img.err")"
    fi
else
    tap_skip "initramfs cache checks" "the host path ran: no guest image in use"
fi
tap_done
