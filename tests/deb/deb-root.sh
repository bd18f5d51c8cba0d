#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
#
# tests/deb/deb-root.sh PACKAGE...: prints the path of a tarball of a fresh Debian 12 root
# (mmdebstrap --variant=minbase of bookworm from the configured Debian mirror) with PACKAGE...
# installed, building it once and caching it. The packages are what the test needs beyond the
# base (the runtime dependencies of the .deb files, so that installing them needs no download,
# and the tools a user has: man-db, mosquitto, mosquitto-clients, systemd); the cache key is
# their sorted list and the mirror.
# Cache: $SCOURWATCH_DEB_CACHE (default /var/cache/scourwatch, or ~/.cache/scourwatch when that
# is not writable); concurrent callers serialise on the lock file .lock there (the tarball is
# published whole by mv), as tests/vcan/vcan-image.sh does for the qemu kernel.
# Mirror: $SCOURWATCH_DEB_MIRROR, default the machine's own bookworm source (deb.debian.org).
set -euo pipefail
die() { echo "deb-root: $*" >&2; exit 1; }
cache=${SCOURWATCH_DEB_CACHE:-/var/cache/scourwatch}
mkdir -p "$cache" 2>/dev/null && [ -w "$cache" ] || {
    cache=$HOME/.cache/scourwatch
    mkdir -p "$cache"
}
mirror=${SCOURWATCH_DEB_MIRROR:-http://deb.debian.org/debian}
pkgs=$(printf '%s\n' "$@" | sort -u | tr '\n' ',' | sed 's/,$//')
key=$(printf '%s %s' "$mirror" "$pkgs" | sha256sum | cut -c1-16)
tarball=$cache/bookworm-$key.tar
exec 9>"$cache/.lock"
flock -w 900 9 || die "timed out waiting for the cache lock $cache/.lock"
if [ ! -s "$tarball" ]; then
    command -v mmdebstrap >/dev/null || die "mmdebstrap is missing (make deps)"
    t0=$(date +%s)
    echo "deb-root: building the Debian 12 root ($pkgs) from $mirror" >&2
    # the old roots (other package lists) go: one root is about 150 MiB
    rm -rf "$cache"/bookworm-*.tar
    tmp=$cache/bookworm-$key.new.tar
    mmdebstrap --quiet --variant=minbase --format=tar --include="$pkgs" \
        --customize-hook='chroot "$1" apt-get clean' \
        bookworm "$tmp" "deb $mirror bookworm main" >&2 ||
        { rm -f "$tmp"; die "mmdebstrap failed"; }
    mv -f "$tmp" "$tarball"
    echo "deb-root: built $tarball in $(($(date +%s) - t0)) s" >&2
fi
echo "$tarball"
