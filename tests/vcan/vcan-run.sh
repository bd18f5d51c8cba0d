#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# vcan-run.sh [--force-guest] [--force-host] -- CMD [ARGS...]
#
# Runs CMD where a real vcan0 exists and exits with CMD's exit status:
#   - on the host, when vcan0 already exists there or can be created (modprobe vcan; ip link add);
#     an interface created here is deleted afterwards. Where a network namespace can be made
#     (root, unshare -n) and the interfaces can be created in it, CMD runs in one of its own
#     instead (lo up, fresh vcan interfaces): then no other run on this machine shares its vcan0
#     or its loopback ports;
#   - otherwise inside a qemu guest (TCG): Debian kernel + busybox initramfs (tests/vcan/
#     vcan-image.sh), the host's root read-only over 9p, chroot into it, lo and vcan0 up, CMD run
#     with the host's binaries in the same working directory and the passed-through environment.
# The first line on stderr says which: "vcan-run: host vcan0" or
# "vcan-run: qemu guest, kernel <version>".
#
# Environment:
#   VCAN_FD=1           interfaces get MTU 72 (CAN FD); otherwise 16 (classic CAN only)
#   VCAN_IFACES         interfaces to provide (default "vcan0")
#   VCAN_OUT=DIR        guest only: DIR (on the host) is mounted writable at the same path in the
#                       guest; everything else of the host is read-only there, and the guest's
#                       /tmp, /run, /var/tmp are its own tmpfs. Default: none.
#   VCAN_TIMEOUT=S      the command (host) or qemu (guest) is killed after S seconds (default
#                       300); status 124
#   VCAN_MEM=MB, VCAN_SMP=N   guest memory (default 1024) and CPUs (default 1: see README, 2 was slower)
#   VCAN_QEMU=PROG      the qemu binary (default qemu-system-x86_64)
#   VCAN_VERBOSE=1      print the guest's console and diagnostics even on success
#   VCAN_PASS_ENV="A B" further variables to pass into the guest
#   SCOURWATCH_VCAN_CACHE     kernel/initramfs cache (default /var/cache/scourwatch-vcan)
#   For experiments: VCAN_QEMU_ARGS (extra qemu options), VCAN_APPEND (extra kernel command
#   line), VCAN_9P_CACHE (cache mode of the host root mount, default loose), VCAN_BZIMAGE=1 (boot
#   the compressed bzImage instead of the PVH vmlinux).
#   VCAN_IP=busybox: the guest brings interfaces up with busybox ip, not the host's iproute2.
#   VCAN_NETNS=0: the host path stays in the host's network namespace (an existing vcan0 there
#   is used, shared with whatever else uses it).
# The command sees VCAN_GUEST=1 in the guest, VCAN_GUEST=0 on the host, and in the guest
# VCAN_IP_TOOL=iproute2|busybox.
# Passed into the guest: PATH HOME LANG LC_* TZ USER LOGNAME TERM BUILD CMOCKA_* *SAN_OPTIONS
# SCOURWATCH_* VCAN_* and VCAN_PASS_ENV. CMD's stdin is /dev/null in the guest.
#
# Exit status: CMD's; 124 when the guest timed out; 125 when vcan-run.sh itself failed (neither
# the host nor the guest path could run, the guest did not boot, ...). It never skips.
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
say() { echo "vcan-run: $*" >&2; }
die() {
    say "FAILED: $*"
    exit 125
}

mode=auto
while [ $# -gt 0 ]; do
    case $1 in
    --force-guest) mode=guest ;;
    --force-host) mode=host ;;
    --) shift; break ;;
    -h | --help) sed -n '2,/^set -u/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown option $1 (usage: vcan-run.sh [--force-guest|--force-host] -- CMD [ARGS...])" ;;
    esac
    shift
done
[ $# -gt 0 ] || die "no command (usage: vcan-run.sh [--force-guest|--force-host] -- CMD [ARGS...])"
ifaces=${VCAN_IFACES:-vcan0}
fd=${VCAN_FD:-0}
timeout_s=${VCAN_TIMEOUT:-300}
case $timeout_s in '' | *[!0-9]* | 0) die "VCAN_TIMEOUT must be whole seconds > 0, not '$timeout_s'" ;; esac

# ---- host path ------------------------------------------------------------------------------------
# Two runs on one CAN-capable machine would share the host's vcan0 (each seeing the other's
# frames, one deleting it under the other) and its loopback: where it can, the host path runs in
# a network namespace of its own. Probed first: a namespace where the interfaces can be created
# (it vanishes with the probe). Inside, VCAN_IN_NETNS=1 and lo is brought up.
if [ "$mode" != guest ] && [ "${VCAN_NETNS:-1}" = 1 ] && [ -z "${VCAN_IN_NETNS:-}" ] &&
    unshare -n -- bash -c 'modprobe vcan 2>/dev/null
        for i in $1; do ip link add dev "$i" type vcan || exit 1; done' probe "$ifaces" \
        >/dev/null 2>&1; then
    VCAN_IN_NETNS=1 exec unshare -n -- bash "$0" --force-host -- "$@"
fi
if [ -n "${VCAN_IN_NETNS:-}" ]; then
    ip link set dev lo up || die "cannot bring lo up in the private network namespace"
fi
created=()  # interfaces created here: deleted afterwards
restore=()  # "iface mtu" of existing interfaces whose MTU was changed here: restored afterwards
host_cleanup() {
    local i r
    for i in "${created[@]}"; do ip link del dev "$i" 2>/dev/null; done
    for r in "${restore[@]}"; do
        set -- $r
        ip link set dev "$1" down && ip link set dev "$1" mtu "$2" && ip link set dev "$1" up
    done
}
host_prepare() { # 0 when every interface exists (or was created) as a vcan and is up
    local i
    command -v ip >/dev/null 2>&1 || return 1
    for i in $ifaces; do
        if ip -d link show dev "$i" 2>/dev/null | grep -qw vcan; then
            :
        else
            ip link show dev "$i" >/dev/null 2>&1 && { say "host $i exists but is not vcan"; return 1; }
            modprobe vcan 2>/dev/null
            ip link add dev "$i" type vcan 2>/dev/null || return 1
            created+=("$i")
        fi
        local mtu=16
        [ "$fd" = 1 ] && mtu=72
        local old
        old=$(ip link show dev "$i" | sed -n 's/.* mtu \([0-9]*\) .*/\1/p')
        if [ "$old" != "$mtu" ]; then
            case " ${created[*]} " in *" $i "*) ;; *) restore+=("$i $old") ;; esac
            ip link set dev "$i" down && ip link set dev "$i" mtu "$mtu" || return 1
        fi
        ip link set dev "$i" up || return 1
    done
}

if [ "$mode" != guest ]; then
    if host_prepare; then
        trap host_cleanup EXIT
        trap 'exit 130' INT TERM
        say "host $ifaces${created[*]:+ (created here${VCAN_IN_NETNS:+, in a network namespace of its own})}"
        export VCAN_GUEST=0
        # On a terminal, --foreground keeps the command in the terminal's process group (it may
        # read from it); without a terminal, timeout's own group also catches its children.
        fg=()
        [ -t 0 ] && fg=(--foreground)
        timeout "${fg[@]}" -k 5 "$timeout_s" "$@"
        rc=$?
        [ "$rc" = 124 ] && say "FAILED: timeout: command killed after ${timeout_s} s (VCAN_TIMEOUT)"
        exit "$rc"
    fi
    host_cleanup
    created=()
    restore=()
    [ "$mode" = host ] && die "no vcan on this host (--force-host)"
fi

# ---- guest path -----------------------------------------------------------------------------------
qemu=$(command -v "${VCAN_QEMU:-qemu-system-x86_64}") ||
    die "no vcan on this host and no ${VCAN_QEMU:-qemu-system-x86_64} (Debian package qemu-system-x86)"
ctl=$(mktemp -d "${TMPDIR:-/tmp}/vcan-run.XXXXXX") || die "mktemp failed"
qpid=
cleanup() {
    if [ -n "$qpid" ] && kill -0 "$qpid" 2>/dev/null; then
        kill -TERM -- "-$qpid" 2>/dev/null
        sleep 0.5
        kill -KILL -- "-$qpid" 2>/dev/null
    fi
    rm -rf "$ctl"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# vcan-image.sh's messages (fetching, building) are shown after the path line, which stays first.
if ! img=$("$here/vcan-image.sh" 2>"$ctl/image.log"); then
    cat "$ctl/image.log" >&2
    die "no vcan on this host and no guest image (vcan-image.sh failed)"
fi
eval "$img" # VCAN_KVER VCAN_KERNEL VCAN_INITRD

cwd=$(pwd -P)
out=
if [ -n "${VCAN_OUT:-}" ]; then
    mkdir -p "$VCAN_OUT" || die "cannot create VCAN_OUT=$VCAN_OUT"
    out=$(cd "$VCAN_OUT" && pwd -P)
    case $out in /) die "VCAN_OUT must not be /" ;; esac
    # qemu's -virtfs option syntax cannot carry a comma in a path.
    case $out in *,*) die "VCAN_OUT must not contain a comma: $out" ;; esac
fi
case $ctl in *,*) die "TMPDIR must not contain a comma: $ctl" ;; esac

# Environment for the guest: bash assignments, read back by vcan-guest.sh.
{
    for v in $(compgen -e); do
        case $v in
        PATH | HOME | LANG | LC_* | TZ | USER | LOGNAME | TERM | BUILD | CMOCKA_* | *SAN_OPTIONS | \
            SCOURWATCH_* | VCAN_*) ;;
        *) case " ${VCAN_PASS_ENV:-} " in *" $v "*) ;; *) continue ;; esac ;;
        esac
        printf 'export %s=%q\n' "$v" "${!v}"
    done
    printf 'export VCAN_CWD=%q VCAN_IFACES=%q VCAN_FD=%q VCAN_GUEST=1\n' "$cwd" "$ifaces" "$fd"
} >"$ctl/env"
printf 'cmd=(' >"$ctl/cmd"
printf '%q ' "$@" >>"$ctl/cmd"
printf ')\n' >>"$ctl/cmd"
{
    printf 'VCAN_G_OUT=%q\n' "$out"
    printf 'VCAN_G_CWD=%q\n' "$cwd"
    printf 'VCAN_G_RUNNER=%q\n' "$here/vcan-guest.sh"
    printf 'VCAN_G_CACHE=%q\n' "${VCAN_9P_CACHE:-loose}"
} >"$ctl/params"
# Host directories the guest must see although they lie under /tmp (which is the guest's own
# tmpfs there): the working directory, this checkout (a CI clone may live under /tmp) and
# SCOURWATCH_TOP. One per line; vcan-init.sh binds each from its view of the host's /tmp.
{
    echo "$cwd"
    (cd "$here/../.." && pwd -P)
    [ -n "${SCOURWATCH_TOP:-}" ] && (cd "$SCOURWATCH_TOP" 2>/dev/null && pwd -P)
} >"$ctl/show"

qargs=(-accel tcg -m "${VCAN_MEM:-1024}" -smp "${VCAN_SMP:-1}" -nographic -monitor none
    -no-reboot -nic none -kernel "$VCAN_KERNEL" -initrd "$VCAN_INITRD"
    -append "console=ttyS0 quiet loglevel=3 panic=-1 mitigations=off ${VCAN_APPEND:-}"
    -virtfs "local,path=/,mount_tag=host,security_model=none,readonly=on,multidevs=remap"
    -virtfs "local,path=$ctl,mount_tag=ctl,security_model=none"
    -device virtio-rng-pci)
# shellcheck disable=SC2206 # word splitting wanted: extra qemu options for experiments
qargs+=(${VCAN_QEMU_ARGS:-})
[ -n "$out" ] && qargs+=(-virtfs "local,path=$out,mount_tag=out,security_model=none")

say "qemu guest, kernel $VCAN_KVER"
sed 's/^/vcan-run: /' "$ctl/image.log" >&2
t0=$(date +%s.%N)
# The outer timeout(1) bounds qemu even if this script is killed without a chance to clean up
# (the guest also runs the command under timeout VCAN_TIMEOUT: see vcan-guest.sh).
timeout -k 5 $((timeout_s + 60)) "$qemu" "${qargs[@]}" </dev/null >"$ctl/console.log" 2>&1 &
qpid=$!
# Watchdog: qemu gets VCAN_TIMEOUT seconds, then SIGTERM, then SIGKILL.
timed_out=0
deadline=$((SECONDS + timeout_s))
while kill -0 "$qpid" 2>/dev/null; do
    if [ "$SECONDS" -ge "$deadline" ]; then
        timed_out=1
        # timeout(1) leads its own process group (itself and qemu): signal the group.
        kill -TERM -- "-$qpid" 2>/dev/null
        for _ in 1 2 3 4 5 6 7 8 9 10; do kill -0 -- "-$qpid" 2>/dev/null || break; sleep 0.2; done
        kill -KILL -- "-$qpid" 2>/dev/null
        break
    fi
    sleep 0.2
done
wait "$qpid" 2>/dev/null
qrc=$?
qpid_done=$qpid
qpid=
t1=$(date +%s.%N)

[ -f "$ctl/stdout" ] && cat "$ctl/stdout"
[ -f "$ctl/stderr" ] && cat "$ctl/stderr" >&2
diag() {
    say "---- guest console ----"
    sed 's/^/  | /' "$ctl/console.log" >&2
    if [ -f "$ctl/guest.log" ]; then
        say "---- guest diagnostics ----"
        sed 's/^/  | /' "$ctl/guest.log" >&2
    fi
}
elapsed=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')
if [ "$timed_out" = 1 ]; then
    diag
    say "FAILED: timeout: qemu (process group $qpid_done) killed after ${timeout_s} s (VCAN_TIMEOUT)"
    exit 124
fi
if [ -f "$ctl/init-error" ] || [ -f "$ctl/guest-error" ] || [ ! -f "$ctl/rc" ]; then
    diag
    why=$(cat "$ctl/init-error" "$ctl/guest-error" 2>/dev/null)
    die "guest did not run the command (qemu status $qrc${why:+: $why})"
fi
rc=$(cat "$ctl/rc")
[ "${VCAN_VERBOSE:-0}" = 1 ] && diag
say "guest finished in $elapsed s, command status $rc"
exit "$rc"
