#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# The state directory is systemd's (StateDirectory=) or the operator's (--state-dir), never
# scourd's to create (issue 13, item 3). As root, in a private mount namespace with a tmpfs on
# /var/lib, so that nothing real is touched:
#  1. a replay with the default [state] directory and no --state-dir leaves /var/lib empty, keeps
#     its state in a temporary directory, says so, and removes it at exit;
#  2. a replay does not touch an existing /var/lib/scourd (the service's, with its baseline);
#  3. --state-dir DIR is created if missing and used (below /var/lib too: it was asked for);
#  4. $STATE_DIRECTORY (systemd's; the first of its ':'-separated paths) is used;
#  5. live CAN input without a state directory is refused with 78 (EX_CONFIG) and a message that
#     says how (--state-dir or the unit), and creates nothing.
source "$(dirname "$0")/../lib/tap.sh"
source "$(dirname "$0")/../lib/daemon.sh"
if [ "$(id -u)" != 0 ] || ! unshare -m true 2>/dev/null; then
    tap_skip "state directory checks in a private mount namespace" "needs root and unshare -m"
    tap_done
    exit
fi
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
PY=/usr/bin/python3
LIB=$SCOURWATCH_TOP/tests/lib

# two complete windows of 300 s; the broker port 1 has no listener (nothing is published)
$PY "$LIB/tonelog.py" "$T/tone.log" 700
MQTT_PORT=1 tone_conf "$T/c.conf" "$T/unused"
sed -i '/^\[state\]/,$d' "$T/c.conf" # [state] directory: the default, /var/lib/scourd
mkdir -p "$T/tmp" "$T/out"

cat >"$T/ns.sh" <<'EOF'
# in the namespace: BIN T; results into $T/out
B=$1 T=$2 o=$2/out
mount -t tmpfs -o mode=0755 tmpfs /var/lib || exit 3
run() { # NAME ARGS...: a replay of tone.log with the default-state config
    local n=$1
    shift
    TMPDIR=$T/tmp "$B/scourd" -c "$T/c.conf" --replay "$T/tone.log" --exit-on-eof \
        --drain-timeout 0 "$@" 2>"$o/$n.log"
    echo $? >"$o/$n.rc"
}
run r1
find /var/lib -mindepth 1 >"$o/r1.varlib"
find "$T/tmp" -mindepth 1 >"$o/r1.tmp"

mkdir -m 0700 /var/lib/scourd
echo '{"sentinel":true}' >/var/lib/scourd/baseline.json
run r2
find /var/lib -mindepth 1 >"$o/r2.varlib"
cat /var/lib/scourd/baseline.json >"$o/r2.baseline"

run r3 --state-dir /var/lib/scourd-trial
ls -A /var/lib/scourd-trial >"$o/r3.ls"
wc -l </var/lib/scourd-trial/history.jsonl >"$o/r3.hist"

mkdir -m 0700 /var/lib/sd
STATE_DIRECTORY=/var/lib/sd:/var/lib/other run r4
ls -A /var/lib/sd >"$o/r4.ls"
test -e /var/lib/other && echo other >>"$o/r4.ls"

rm -rf /var/lib/scourd
TMPDIR=$T/tmp "$B/scourd" -c "$T/c.conf" 2>"$o/r5.log" </dev/null
echo $? >"$o/r5.rc"
find /var/lib -mindepth 1 -maxdepth 1 >"$o/r5.varlib"
EOF
unshare -m bash "$T/ns.sh" "$BIN" "$T"
o=$T/out
tap_check "the namespace ran (tmpfs on /var/lib)" test -s "$o/r5.rc"

tap_check "1. replay without a state directory: exit 0, two windows" \
    bash -c "test \"\$(cat '$o/r1.rc')\" = 0 && grep -q 'window 2:' '$o/r1.log'"
tap_check "1. ... nothing below /var/lib (no /var/lib/scourd)" test ! -s "$o/r1.varlib"
tap_check "1. ... it says where the state went and how to keep it" \
    grep -qE "state: /var/lib/scourd does not exist, so this replay keeps .* in $T/tmp/scourd-replay-.*, removed at exit; pass --state-dir DIR" "$o/r1.log"
tap_check "1. ... and the temporary directory is gone at exit" test ! -s "$o/r1.tmp"

tap_check "2. replay with the service's /var/lib/scourd present: exit 0" \
    test "$(cat "$o/r2.rc")" = 0
tap_check "2. ... /var/lib/scourd untouched (its baseline only, unchanged)" \
    bash -c "test \"\$(cat '$o/r2.varlib')\" = /var/lib/scourd$'\n'/var/lib/scourd/baseline.json &&
             grep -qx '{\"sentinel\":true}' '$o/r2.baseline'"
tap_check "2. ... it says it does not use the service's directory" \
    grep -q "state: /var/lib/scourd is the service's, so this replay keeps" "$o/r2.log"

tap_check "3. --state-dir below /var/lib: created and used (baseline, 2 history lines, outbox)" \
    bash -c "test \"\$(cat '$o/r3.rc')\" = 0 && grep -qx baseline.json '$o/r3.ls' &&
             grep -qx outbox.log '$o/r3.ls' && test \"\$(cat '$o/r3.hist')\" = 2"

tap_check "4. \$STATE_DIRECTORY (first path): used, the second not created" \
    bash -c "test \"\$(cat '$o/r4.rc')\" = 0 && grep -qx history.jsonl '$o/r4.ls' &&
             ! grep -qx other '$o/r4.ls'"

tap_check "5. live input without a state directory: exit 78 (EX_CONFIG)" \
    test "$(cat "$o/r5.rc")" = 78
tap_check "5. ... the message says how: --state-dir or the unit" \
    grep -qE "^scourd: err: state: the state directory /var/lib/scourd does not exist .*scourd.service.*--state-dir DIR" "$o/r5.log"
tap_check "5. ... and nothing was created below /var/lib" \
    bash -c "! grep -qx /var/lib/scourd '$o/r5.varlib'"
tap_done
