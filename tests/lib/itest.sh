# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# The common start of an integration script: source it first, in place of tap.sh (a script
# that re-executes itself in a namespace sources it after that exec, so that the exec does not
# leave a directory behind). It gives:
#   tap.sh                        the TAP helpers; BUILD, SCOURWATCH_TOP, BUILD_DIR, BIN
#   PY, LIB                       /usr/bin/python3; tests/lib (the helpers' directory)
#   SA, SIM, SCOURD               the programs: scour-analyze, bridge-sim, scourd
#   DEC, STUDY                    test_drv_candump (the candump decoder), the detection study
#   T (tmp: the same)             a directory of this run's own (mktemp -d), removed at exit
#                                 unless ITEST_KEEP is set; at exit, first, fd 3 is closed and
#                                 the script's background jobs are killed and waited for
#   itest_need FILE...            not ok and exit 1 unless every FILE is an executable
#   on_pty TTY OUT PROG ARGS...   PROG with stderr (only) on a pseudo-terminal (pty_run.py):
#                                 what the terminal received in TTY, stdout in OUT; PROG's
#                                 exit status
source "$(dirname "${BASH_SOURCE[0]}")/tap.sh"
PY=/usr/bin/python3
LIB=$SCOURWATCH_TOP/tests/lib
SA=$BIN/scour-analyze
SIM=$BIN/bridge-sim
SCOURD=$BIN/scourd
DEC=$BUILD_DIR/tests/test_drv_candump
STUDY=$BUILD_DIR/bench/bench_all_detection
T=$(mktemp -d "${TMPDIR:-/tmp}/$(basename "$0" .sh).XXXXXX") || exit 1
tmp=$T
trap 'exec 3>&- 2>/dev/null; kill $(jobs -p) 2>/dev/null; wait 2>/dev/null
      [ -n "${ITEST_KEEP:-}" ] || rm -rf "$T"' EXIT

itest_need() { # FILE...
    local f
    for f in "$@"; do
        [ -x "$f" ] || { tap_fail "${f##*/} built" "not found: $f"; tap_done; exit 1; }
    done
}

on_pty() { # TTY OUT PROG ARGS...
    "$PY" "$LIB/pty_run.py" "$@"
}
