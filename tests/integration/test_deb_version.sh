#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
#
# One version in one place: SCOURWATCH_VERSION (drivers/drv_version.h) is what the programs
# print for --version and what .debian/changelog's newest entry must say (make deb builds
# scourwatch_VERSION_*.deb from it); the changelog parses (dpkg-parsechangelog) and names the
# source package of .debian/control.
source "$(dirname "$0")/../lib/tap.sh"
top=$SCOURWATCH_TOP
cd "$top" || exit 2
# in the source tree .debian/; in the tree make deb exports (the package build's tests) debian/
d=.debian
[ -d "$d" ] || d=debian
want=$(sed -n 's/^#define SCOURWATCH_VERSION "\(.*\)"/\1/p' drivers/drv_version.h)
tap_check "drivers/drv_version.h defines SCOURWATCH_VERSION ($want)" test -n "$want"
if command -v dpkg-parsechangelog >/dev/null; then
    got=$(dpkg-parsechangelog -l "$d/changelog" -S Version 2>&1)
    src=$(dpkg-parsechangelog -l "$d/changelog" -S Source 2>&1)
else # dpkg-dev absent (the package build has it): the first line, as dpkg reads it
    got=$(sed -n '1s/^[^ ]* (\([^)]*\)).*/\1/p' "$d/changelog")
    src=$(sed -n '1s/ .*//p' "$d/changelog")
fi
tap_check "$d/changelog's version ($got) is SCOURWATCH_VERSION ($want)" test "$got" = "$want"
tap_check "$d/changelog names the source package of $d/control ($src)" \
    grep -qx "Source: $src" "$d/control"
# the same version where the programs say it (built programs only)
for p in scourd scour-analyze bridge-sim; do
    if [ -x "$BIN/$p" ]; then
        tap_check "$p --version says $want" sh -c "'$BIN/$p' --version 2>&1 | grep -qF '$want'"
    fi
done
tap_done
