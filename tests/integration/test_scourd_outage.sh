#!/usr/bin/env bash
# Exit status (issue 13, item 2): configuration errors 78 (EX_CONFIG), usage errors 64
# (EX_USAGE), and the units do not restart on either (RestartPreventExitStatus=).
source "$(dirname "$0")/../lib/tap.sh"
source "$(dirname "$0")/../lib/daemon.sh"
T=$(mktemp -d)
trap 'exec 3>&-; kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$T"' EXIT
PY=/usr/bin/python3
LIB=$SCOURWATCH_TOP/tests/lib
SCOURD=$BIN/scourd
WD_S=2 # WATCHDOG_USEC, s

# ---- exit status --------------------------------------------------------------------------------
printf '[analysis]\nband_high_hz = 80\n' >"$T/bad.conf"
exit_is() { # WANT CMD...: the command's exit status is WANT
    local want=$1 rc
    shift
    "$@" >/dev/null 2>&1 </dev/null
    rc=$?
    [ "$rc" -eq "$want" ] || { echo "exit status $rc, want $want"; return 1; }
}
tap_check "bad option: exit 64 (EX_USAGE)" exit_is 64 "$SCOURD" --no-such-option
tap_check "bad --speed value: exit 64" exit_is 64 "$SCOURD" --speed fast --replay /dev/null
tap_check "unexpected argument: exit 64" exit_is 64 "$SCOURD" stray
tap_check "--check-config of a bad file: exit 78 (EX_CONFIG)" exit_is 78 "$SCOURD" --check-config "$T/bad.conf"
tap_check "-c with a bad file: exit 78" exit_is 78 "$SCOURD" -c "$T/bad.conf" --replay /dev/null
tap_check "-c with a missing file: exit 78" exit_is 78 "$SCOURD" -c "$T/none.conf" --replay /dev/null
for u in scourd.service scourd@.service; do
    tap_check "$u: no restart on exit 64 or 78 (RestartPreventExitStatus=)" \
        grep -qxE 'RestartPreventExitStatus=(64 78|78 64)' "$SCOURWATCH_TOP/systemd/$u"
done

tap_done
