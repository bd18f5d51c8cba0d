#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# /init of the vcan-run.sh guest (busybox sh, PID 1, inside the initramfs built by vcan-image.sh).
#
# 1. loads the modules listed in /lib/modules/load-order (virtio, 9p, CAN, vcan; dependency
#    order computed by vcan-image.sh);
# 2. mounts the host's root read-only (9p tag "host") at /host and the run's control directory
#    (9p tag "ctl", writable) at /ctl, and reads /ctl/params (written by vcan-run.sh);
# 3. prepares /host as a chroot: proc, sysfs, devtmpfs (+ devpts, /dev/shm), tmpfs on /tmp, /run
#    and /var/tmp, the control directory at /run/vcan-ctl, the writable output export (9p tag
#    "out") at its host path, and the host's working directory and checkout when under /tmp;
# 4. runs tests/vcan/vcan-guest.sh (the host's own copy) with the host's bash in the chroot; that
#    script brings up lo and the vcan interfaces and runs the command;
# 5. syncs and reboots, which ends qemu (-no-reboot). Any failure writes /ctl/init-error first.
# Messages go to the serial console, which vcan-run.sh keeps in the control directory.
/bin/busybox mkdir -p /proc /sys /dev /usr/bin /usr/sbin /sbin
/bin/busybox --install -s
export PATH=/bin:/sbin:/usr/bin:/usr/sbin

log() { echo "vcan-init: $*"; }
finish() {
    sync
    reboot -f
    sleep 5
    poweroff -f
}
fail() {
    log "FAILED: $*"
    [ -n "${ctl_ok:-}" ] && echo "$*" >/ctl/init-error
    finish
}

mount -t proc proc /proc
hostname vcan-guest
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev

while read -r m; do
    insmod "/lib/modules/$m" || fail "insmod $m"
done </lib/modules/load-order

p9="trans=virtio,version=9p2000.L,msize=262144"
mount -t 9p -o "$p9,cache=none" ctl /ctl || fail "mount 9p ctl"
ctl_ok=1
[ -f /ctl/params ] || fail "no /ctl/params"
. /ctl/params # VCAN_G_CACHE VCAN_G_OUT VCAN_G_CWD VCAN_G_RUNNER
log "modules loaded ($(wc -l </lib/modules/load-order)), uptime $(cut -d' ' -f1 /proc/uptime) s"

# The host root: read-only, so a cache of its pages and metadata is safe for the run's duration.
mount -t 9p -o "$p9,ro,cache=${VCAN_G_CACHE:-loose}" host /host || fail "mount 9p host"
[ -x /host/bin/bash ] || fail "host root has no /bin/bash"

# A second view of the host's /tmp, for the working directory when it lies there.
mkdir -p /hosttmp
mount --bind /host/tmp /hosttmp || fail "bind host /tmp"

mount -t proc proc /host/proc || fail "mount proc in chroot"
mount -t sysfs sysfs /host/sys || fail "mount sysfs in chroot"
mount -t devtmpfs devtmpfs /host/dev || fail "mount devtmpfs in chroot"
mkdir -p /host/dev/pts /host/dev/shm
# What udev would add: /dev/fd (bash process substitution) and the std streams.
ln -sf /proc/self/fd /host/dev/fd
ln -sf /proc/self/fd/0 /host/dev/stdin
ln -sf /proc/self/fd/1 /host/dev/stdout
ln -sf /proc/self/fd/2 /host/dev/stderr
mount -t devpts -o newinstance,ptmxmode=0666 devpts /host/dev/pts
mount -t tmpfs -o mode=1777 tmpfs /host/dev/shm
mount -t tmpfs -o mode=1777 tmpfs /host/tmp || fail "mount tmpfs /tmp"
mount -t tmpfs -o mode=755 tmpfs /host/run || fail "mount tmpfs /run"
[ -d /host/var/tmp ] && mount -t tmpfs -o mode=1777 tmpfs /host/var/tmp
mkdir -p /host/run/vcan-ctl /host/run/lock
mount --bind /ctl /host/run/vcan-ctl || fail "bind ctl into chroot"

if [ -n "${VCAN_G_OUT:-}" ]; then
    mkdir -p "/host$VCAN_G_OUT" 2>/dev/null
    mount -t 9p -o "$p9,cache=none" out "/host$VCAN_G_OUT" || fail "mount 9p out at $VCAN_G_OUT"
fi
# Host directories under /tmp that the guest must see (read-only): the working directory and
# the checkout (/ctl/show, one per line; the default is the working directory alone). A path
# inside VCAN_OUT is already there, writable; one inside a path bound before is skipped.
{ [ -f /ctl/show ] && cat /ctl/show || echo "${VCAN_G_CWD:-/}"; } | while read -r d; do
    case $d in /tmp/*) ;; *) continue ;; esac
    [ -n "${VCAN_G_OUT:-}" ] && case $d/ in "$VCAN_G_OUT"/*) continue ;; esac
    [ -d "/hosttmp/${d#/tmp/}" ] || continue
    mountpoint -q "/host$d" 2>/dev/null && continue
    mkdir -p "/host$d"
    mount --bind "/hosttmp/${d#/tmp/}" "/host$d" || fail "bind host directory $d"
done

log "chroot ready, uptime $(cut -d' ' -f1 /proc/uptime) s"
chroot /host /bin/bash "$VCAN_G_RUNNER" /run/vcan-ctl
rc=$?
[ -f /ctl/rc ] || [ -f /ctl/guest-error ] || fail "guest runner ended with status $rc, no rc written"
log "done, uptime $(cut -d' ' -f1 /proc/uptime) s"
finish
