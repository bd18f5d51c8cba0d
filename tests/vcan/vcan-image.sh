#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# vcan-image.sh: makes sure a guest kernel and initramfs for vcan-run.sh are in the cache and
# prints their paths as shell assignments (VCAN_KVER=, VCAN_KERNEL=, VCAN_INITRD=).
#
# The kernel is Debian's: the package that linux-image-amd64 depends on, fetched with
# `apt-get download` and unpacked once (only vmlinuz and the modules the guest needs). The
# initramfs is busybox-static plus those modules (decompressed when Debian ships them as
# .ko.xz/.ko.zst/.ko.gz) plus tests/vcan/vcan-init.sh as /init; its file name carries a hash of
# everything that goes into it, so editing the init script rebuilds it.
#
# Cache: $SCOURWATCH_VCAN_CACHE (default /var/cache/scourwatch-vcan, or ~/.cache/scourwatch-vcan
# when that is not writable), kept between CI runs;
# concurrent callers serialise on a lock file there (every write happens under it, each file is
# published whole by mv). The caller boots the printed files after the lock is released, so
# nothing used in the last 15 minutes is deleted (an older kernel, surplus initramfs images):
# another run may be about to boot it. Without apt (no lists, no network) the newest
# kernel already in the cache is used. Exit status non-zero, with a message, when nothing usable
# can be produced.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cache=${SCOURWATCH_VCAN_CACHE:-/var/cache/scourwatch-vcan}
# Not root and no override: the user's cache directory instead.
if [ -z "${SCOURWATCH_VCAN_CACHE:-}" ] && ! { mkdir -p "$cache" && [ -w "$cache" ]; } 2>/dev/null; then
    cache=${XDG_CACHE_HOME:-$HOME/.cache}/scourwatch-vcan
fi
init_script=$here/vcan-init.sh

# Modules the guest loads (dependencies are added from each module's .modinfo "depends=", and the
# load order is a dependency-first order): virtio transport, 9p (host root and the result
# exports), CAN (raw, bcm) and vcan, and virtio-rng so that the guest has entropy at once.
WANT_MODULES="virtio_pci 9pnet_virtio 9p can-raw can-bcm vcan virtio-rng"

die() { echo "vcan-image: $*" >&2; exit 1; }
log() { echo "vcan-image: $*" >&2; }

recent() { [ -n "$(find "$1" -maxdepth 0 -mmin -15 2>/dev/null)" ]; } # FILE: modified < 15 min ago

mkdir -p "$cache" || die "cannot create cache directory $cache"
exec 9>"$cache/.lock"
flock -w 600 9 || die "timed out waiting for the cache lock $cache/.lock"

busybox=/bin/busybox
[ -x "$busybox" ] || busybox=$(command -v busybox || true)
[ -n "$busybox" ] || die "busybox not found (Debian package busybox-static)"
ldd "$busybox" >/dev/null 2>&1 && die "$busybox is dynamically linked; install busybox-static"

# ---- which kernel -------------------------------------------------------------------------------
want_pkg() { # prints linux-image-<version>-amd64 that linux-image-amd64 depends on
    # apt-cache costs ~1 s; its answer is kept until apt's lists or package cache change.
    local key
    key=$(stat -c '%Y %s' /var/lib/apt/lists /var/cache/apt/pkgcache.bin 2>/dev/null | tr '\n' ' ')
    if [ -f "$cache/resolved" ] && [ "$(head -1 "$cache/resolved")" = "$key" ]; then
        sed -n 2p "$cache/resolved"
        return
    fi
    local p
    p=$(apt-cache depends linux-image-amd64 2>/dev/null |
        sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*-amd64\)$/\1/p' | head -1)
    [ -n "$p" ] && printf '%s\n%s\n' "$key" "$p" >"$cache/resolved"
    echo "$p"
}
pkg=$(want_pkg || true)
if [ -z "$pkg" ]; then
    log "apt-cache knows no linux-image-amd64; running apt-get update"
    apt-get update -q >/dev/null 2>&1 || true
    pkg=$(want_pkg || true)
fi
if [ -n "$pkg" ]; then
    kver=${pkg#linux-image-}
else
    kver=$(ls -1 "$cache" 2>/dev/null | sed -n 's/^kernel-\(.*\)$/\1/p' | sort -V | tail -1)
    [ -n "$kver" ] || die "no linux-image-amd64 in apt and no kernel in $cache"
    [ -f "$cache/kernel-$kver/.complete" ] || die "no complete kernel in $cache"
    log "apt unavailable; using cached kernel $kver"
fi
kdir=$cache/kernel-$kver

# ---- fetch and unpack once ------------------------------------------------------------------------
if [ ! -f "$kdir/.complete" ]; then
    log "fetching $pkg into $cache"
    tmp=$(mktemp -d "$cache/.tmp.XXXXXX")
    trap 'rm -rf "$tmp"' EXIT
    (cd "$tmp" && apt-get download -q "$pkg" >/dev/null 2>"$tmp/apt.err") ||
        die "apt-get download $pkg failed: $(cat "$tmp/apt.err")"
    deb=$(ls "$tmp"/*.deb)
    # One pass over the package, extracting vmlinuz and only the module directories we need (the
    # whole package unpacks to ~400 MB). Patterns for both /lib and /usr/lib module trees: the
    # one that is absent makes tar complain, so tar's status is not used; what counts is below.
    pats=(./boot/vmlinuz-*)
    for l in lib usr/lib; do
        pats+=("./$l/modules/*/modules.builtin")
        for d in drivers/virtio drivers/net/can net/can net/9p fs/9p fs/netfs fs/fscache \
            drivers/char/hw_random; do
            pats+=("./$l/modules/*/kernel/$d")
        done
    done
    mkdir -p "$tmp/x"
    dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tmp/x" --wildcards "${pats[@]}" 2>"$tmp/tar.err" || true
    vmlinuz=$(cd "$tmp/x" && ls ./boot/vmlinuz-* 2>/dev/null | head -1)
    [ -n "$vmlinuz" ] || die "$deb has no boot/vmlinuz ($(head -3 "$tmp/tar.err"))"
    (cd "$tmp/x" && find . -name '*.ko' -o -name '*.ko.xz' -o -name '*.ko.zst' -o -name '*.ko.gz' \
        -o -name modules.builtin) >"$tmp/members"
    rm -rf "$kdir.new"
    mkdir -p "$kdir.new/modules"
    cp "$tmp/x/$vmlinuz" "$kdir.new/vmlinuz"
    # Flatten the modules into one directory, decompressed (busybox insmod reads plain ELF only).
    while read -r m; do
        f=$tmp/x/$m
        b=$(basename "$m")
        case $b in
        *.ko.xz) xz -dc "$f" >"$kdir.new/modules/${b%.xz}" 2>/dev/null ||
            "$busybox" xz -dc "$f" >"$kdir.new/modules/${b%.xz}" ;;
        *.ko.zst) zstd -qdc "$f" >"$kdir.new/modules/${b%.zst}" ||
            die "zstd needed to decompress $b (Debian package zstd)" ;;
        *.ko.gz) "$busybox" gzip -dc "$f" >"$kdir.new/modules/${b%.gz}" ;;
        *.ko) cp "$f" "$kdir.new/modules/$b" ;;
        modules.builtin) cp "$f" "$kdir.new/modules.builtin" ;;
        *) ;;
        esac
    done <"$tmp/members"
    echo "$pkg" >"$kdir.new/package"
    touch "$kdir.new/.complete"
    rm -rf "$kdir"
    mv "$kdir.new" "$kdir"
    # Older kernels (and their initramfs images) are no longer wanted, unless recently used.
    for old in "$cache"/kernel-*; do
        [ "$old" = "$kdir" ] && continue
        recent "$old/.used" && continue
        rm -rf "$old" "$cache/initramfs-${old##*/kernel-}"-*.cpio
    done
    rm -rf "$tmp"
    trap - EXIT
fi

# ---- uncompressed kernel for PVH boot --------------------------------------------------------------
# qemu boots an ELF vmlinux with a Xen PVH entry note directly (no real-mode setup, no
# decompression under TCG): measured ~3 s faster per boot than the bzImage. Debian compresses its
# bzImage with xz; the payload is found by its magic. Any failure falls back to the bzImage.
kernel=$kdir/vmlinuz
if [ ! -f "$kdir/.vmlinux-tried" ]; then
    off=$(LC_ALL=C grep -obUaP '\xfd7zXZ\x00' "$kdir/vmlinuz" 2>/dev/null | head -1 | cut -d: -f1)
    # (process substitution, not a pipe: xz stops at the stream's end and tail gets SIGPIPE)
    if [ -n "$off" ] && xz -dc --single-stream <(tail -c +$((off + 1)) "$kdir/vmlinuz") \
        >"$kdir/vmlinux.new" 2>/dev/null &&
        [ "$(head -c 4 "$kdir/vmlinux.new" | od -An -tx1 | tr -d ' ')" = 7f454c46 ] &&
        readelf -n "$kdir/vmlinux.new" 2>/dev/null | grep -q 'Xen .*(0x00000012)'; then
        mv "$kdir/vmlinux.new" "$kdir/vmlinux"
    else
        rm -f "$kdir/vmlinux.new"
        log "no PVH vmlinux could be extracted from $kdir/vmlinuz; booting the bzImage"
    fi
    touch "$kdir/.vmlinux-tried"
fi
[ -f "$kdir/vmlinux" ] && [ "${VCAN_BZIMAGE:-0}" != 1 ] && kernel=$kdir/vmlinux

# ---- initramfs ------------------------------------------------------------------------------------
# Named by a hash of all its inputs: kernel, module list, this script, the init script, busybox.
hash=$({
    echo "$kver $WANT_MODULES"
    sha256sum "${BASH_SOURCE[0]}" "$init_script" "$busybox" | cut -d' ' -f1
} | sha256sum | cut -c1-16)
initrd=$cache/initramfs-$kver-$hash.cpio
if [ ! -f "$initrd" ]; then
    # Module load order: dependencies first, from each module's .modinfo "depends=".
    modname() { local b=${1##*/}; b=${b%.ko}; echo "${b//-/_}"; } # file -> canonical module name
    declare -A mfile=()
    for f in "$kdir"/modules/*.ko; do mfile[$(modname "$f")]=$f; done
    order=()
    declare -A seen=()
    visit() {
        local n=${1//-/_} d deps
        [ -n "${seen[$n]:-}" ] && return 0
        seen[$n]=1
        [ -n "${mfile[$n]:-}" ] || {
            # Built into the kernel (or absent): nothing to load; absent is fatal only for our own list.
            grep -q "/${1}.ko\$\|/${n}.ko\$" "$kdir"/modules.builtin 2>/dev/null && return 0
            return 1
        }
        deps=$(tr '\0' '\n' <"${mfile[$n]}" | sed -n 's/^depends=//p' | head -1)
        for d in ${deps//,/ }; do visit "$d" || die "module $n needs $d, which is not in the package"; done
        order+=("$n")
    }
    for m in $WANT_MODULES; do
        if ! visit "$m"; then
            [ "$m" = virtio-rng ] && continue # optional: entropy only
            die "kernel $kver has no module $m"
        fi
    done
    log "building $initrd"
    tmp=$(mktemp -d "$cache/.tmp.XXXXXX")
    trap 'rm -rf "$tmp"' EXIT
    mkdir -p "$tmp/root/bin" "$tmp/root/lib/modules" "$tmp/root/proc" "$tmp/root/sys" \
        "$tmp/root/dev" "$tmp/root/host" "$tmp/root/ctl" "$tmp/root/tmp"
    cp "$busybox" "$tmp/root/bin/busybox"
    ln -s busybox "$tmp/root/bin/sh"
    cp "$init_script" "$tmp/root/init"
    chmod 755 "$tmp/root/init"
    for n in "${order[@]}"; do
        cp "${mfile[$n]}" "$tmp/root/lib/modules/"
        echo "${mfile[$n]##*/}" >>"$tmp/root/lib/modules/load-order"
    done
    (cd "$tmp/root" && find . | LC_ALL=C sort | "$busybox" cpio -o -H newc -R 0:0 2>/dev/null) \
        >"$tmp/initrd.cpio"
    mv "$tmp/initrd.cpio" "$initrd"
    # Keep the four most recently used images of this kernel, and any used in the last 15 minutes
    # (other checkouts on the same machine may use other versions of the init script; a run
    # about to boot one must still find it).
    ls -1t "$cache/initramfs-$kver"-*.cpio | tail -n +5 | while read -r old; do
        recent "$old" || rm -f "$old"
    done
    rm -rf "$tmp"
    trap - EXIT
fi

touch "$initrd" "$kdir/.used" # most recently used
printf 'VCAN_KVER=%q\nVCAN_KERNEL=%q\nVCAN_INITRD=%q\n' "$kver" "$kernel" "$initrd"
