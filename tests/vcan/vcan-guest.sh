#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# vcan-guest.sh CTL: the part of a vcan-run.sh guest run that runs inside the chroot (the host's
# root, read-only), with the host's bash. CTL is the control directory (writable 9p export):
#   CTL/env   bash assignments of the passed-through environment (written by vcan-run.sh)
#   CTL/cmd   the command, as a bash array assignment: cmd=(...)
#   CTL/stdout, CTL/stderr, CTL/rc: written here; vcan-run.sh hands them back to its caller.
#   CTL/guest.log (diagnostics), CTL/guest-error (why the command could not be run; no rc then).
# Brings up lo (mosquitto on 127.0.0.1 needs it) and the vcan interfaces (VCAN_IFACES, default
# vcan0; MTU 72 for CAN FD with VCAN_FD=1, else 16) with the host's iproute2 `ip`, or busybox's
# if that fails, then runs the command in the caller's working directory.
ctl=$1
set -u
. "$ctl/env"
cmd=()
. "$ctl/cmd" # sets cmd=(...)
log() { echo "vcan-guest: $*" >>"$ctl/guest.log"; }
# OpenBLAS (Debian's libopenblas0-serial behind libblas.so.3) picks its kernels from CPUID, and
# qemu's TCG CPU (qemu64: AuthenticAMD with 3dnowprefetch, SSE3 but no SSSE3) makes it pick one
# that TCG cannot run: SIGILL in the first BLAS call. Prescott's kernels need SSE3 only.
export OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-Prescott}

# One ip process for all of it (every exec costs under TCG): lo up, then each interface created,
# its MTU set (72 CAN FD with VCAN_FD=1, else 16 classic CAN: vcan's own default is 72) and up.
net_cmds() {
    local i mtu=16
    [ "${VCAN_FD:-0}" = 1 ] && mtu=72
    echo "link set lo up"
    for i in ${VCAN_IFACES:-vcan0}; do
        echo "link add dev $i type vcan"
        echo "link set dev $i mtu $mtu"
        echo "link set dev $i up"
    done
}
# VCAN_IP=busybox skips iproute2 (to exercise the fallback). The command sees VCAN_IP_TOOL.
if [ "${VCAN_IP:-}" != busybox ] && net_cmds | ip -batch - 2>>"$ctl/guest.log"; then
    log "interfaces up with $(command -v ip) (iproute2)"
    export VCAN_IP_TOOL=iproute2
else
    for i in ${VCAN_IFACES:-vcan0}; do ip link del dev "$i" 2>/dev/null; done
    # busybox ip has no -batch: one command at a time.
    ok=1
    net_cmds >/run/vcan-net.cmds
    while read -r line; do
        # shellcheck disable=SC2086 # the words of one ip command
        busybox ip $line </dev/null 2>>"$ctl/guest.log" || { ok=0; break; }
    done </run/vcan-net.cmds
    if [ "$ok" = 1 ]; then
        log "interfaces up with busybox ip (iproute2 ip failed or VCAN_IP=busybox)"
        export VCAN_IP_TOOL=busybox
    else
        log "FAILED: cannot bring up lo and ${VCAN_IFACES:-vcan0}"
        echo "cannot bring up lo and ${VCAN_IFACES:-vcan0} (see guest.log)" >"$ctl/guest-error"
        exit 1
    fi
fi
for i in lo ${VCAN_IFACES:-vcan0}; do
    [ -d "/sys/class/net/$i" ] || {
        echo "$i missing after setup with $VCAN_IP_TOOL ip (see guest.log)" >"$ctl/guest-error"
        exit 1
    }
done
[ "${VCAN_VERBOSE:-0}" = 1 ] && ip -d link show >>"$ctl/guest.log" 2>&1

cd "$VCAN_CWD" || {
    echo "cannot enter the working directory $VCAN_CWD" >"$ctl/guest-error"
    exit 1
}
# timeout: a second bound, for when vcan-run.sh dies without killing qemu (its own watchdog
# fires first otherwise: the guest's clock starts after the boot).
timeout -k 5 "${VCAN_TIMEOUT:-300}" "${cmd[@]}" >"$ctl/stdout" 2>"$ctl/stderr" </dev/null
echo $? >"$ctl/rc"
