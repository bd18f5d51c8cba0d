# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# TAP helpers for the integration scripts (source this file).
#   tap_ok NAME / tap_fail NAME [DETAIL] / tap_skip NAME REASON / tap_check NAME CMD...
#   tap_done: exits non-zero if any check failed.
# Binaries are found in $BUILD/bin (BUILD is set by tests/run-tests.sh; default build; relative
# to the checkout or absolute): BUILD_DIR is that build directory, BIN its bin/.
TAP_N=0
TAP_FAILED=0
: "${BUILD:=build}"
: "${SCOURWATCH_TOP:=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}"
BUILD_DIR=$SCOURWATCH_TOP/$BUILD
case $BUILD in /*) BUILD_DIR=$BUILD ;; esac
BIN=$BUILD_DIR/bin

tap_ok() { TAP_N=$((TAP_N + 1)); echo "ok $TAP_N - $1"; }
tap_fail() {
    TAP_N=$((TAP_N + 1)); TAP_FAILED=$((TAP_FAILED + 1))
    echo "not ok $TAP_N - $1"
    [ $# -gt 1 ] && printf '%s\n' "$2" | sed 's/^/# /'
    return 0
}
tap_skip() { TAP_N=$((TAP_N + 1)); echo "ok $TAP_N - $1 # SKIP $2"; }
tap_check() { # NAME CMD...: passes when CMD exits 0
    local name=$1; shift
    local out
    if out=$("$@" 2>&1); then tap_ok "$name"; else tap_fail "$name" "$out"; fi
}
tap_done() { echo "1..$TAP_N"; [ "$TAP_FAILED" -eq 0 ]; }
