#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
#
# Licensing (issue 15): every source file carries an SPDX header naming the project's licence
# (tests/lib/spdx.sh --check; `make spdx` adds missing ones), the licence text is the
# Apache-2.0 text as Debian ships it, and .debian/copyright is machine-readable (DEP-5) and
# names the same licence for every file.
source "$(dirname "$0")/../lib/tap.sh"
top=$SCOURWATCH_TOP
cd "$top" || exit 2

spdx_check() { # the last lines only: the count and the files before it
    local out rc
    out=$(tests/lib/spdx.sh --check 2>&1)
    rc=$?
    echo "$out" | tail -n 12
    return $rc
}
tap_check "every source file has an SPDX header (make spdx adds missing ones)" spdx_check
tap_check "etc/LICENSE is the Apache License 2.0 text" \
    cmp -s etc/LICENSE /usr/share/common-licenses/Apache-2.0
# the check can fail: a C file and a script without the header are listed
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
git clone -q "$top" "$tmp/c" 2>/dev/null
cp tests/lib/spdx.sh "$tmp/c/tests/lib/spdx.sh"
printf 'int x;\n' >"$tmp/c/dsp/zz_noheader.c"
printf '#!/bin/sh\necho\n' >"$tmp/c/tests/lib/zz_noheader.sh"
git -C "$tmp/c" add dsp/zz_noheader.c tests/lib/zz_noheader.sh
"$tmp/c/tests/lib/spdx.sh" --check >"$tmp/out" 2>&1
rc=$?
tap_check "a file without the header fails the check and is named" \
    sh -c "[ $rc -ne 0 ] && grep -q 'no SPDX header: dsp/zz_noheader.c' '$tmp/out' &&
        grep -q 'tests/lib/zz_noheader.sh' '$tmp/out'"
"$tmp/c/tests/lib/spdx.sh" --add >/dev/null 2>&1
tap_check "spdx.sh --add puts the header after the #! line and keeps the file" \
    sh -c "head -n 1 '$tmp/c/tests/lib/zz_noheader.sh' | grep -q '^#!/bin/sh' &&
        sed -n 2p '$tmp/c/tests/lib/zz_noheader.sh' | grep -q 'SPDX-License-Identifier: Apache-2.0' &&
        tail -n 1 '$tmp/c/dsp/zz_noheader.c' | grep -qx 'int x;'"

# .debian/copyright: DEP-5 format, one Files: * paragraph under Apache-2.0, and a License:
# paragraph that points to the common licence (lintian checks the rest in test_deb)
cp=.debian/copyright
tap_check "$cp is machine-readable (DEP-5 Format: line)" \
    grep -qx 'Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/' "$cp"
tap_check "$cp: Files: * is Apache-2.0, with the copyright of the SPDX headers" \
    sh -c "grep -A3 -x 'Files: \*' '$cp' | grep -qx 'License: Apache-2.0' &&
        grep -q 'Copyright: 2026 The scourwatch authors' '$cp'"
tap_check "$cp points to /usr/share/common-licenses/Apache-2.0" \
    grep -q '/usr/share/common-licenses/Apache-2.0' "$cp"
tap_done
