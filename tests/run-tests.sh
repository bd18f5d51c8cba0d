#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# Runs every unit test binary ($BUILD/tests/test_*) and every integration script
# (tests/integration/test_*.sh), collects their TAP output, and ends with the summary line
# "N passed, N failed, N skipped". Exit status is non-zero if anything failed or crashed.
# A binary or script that exits non-zero without reporting a "not ok" counts as one failure,
# so a crash can never be read as a pass. A last check fails when the run left untracked files
# in the source tree (outside BUILD): tests work in their own temporary directories.
#
# Logs: $BUILD/test-logs/NAME.log (stdout and stderr as they came) and NAME.err (stderr alone).
# A failing test's own output is printed here, so that a CI log alone shows why: its TAP lines
# (ok / not ok / diagnostics, up to SCOURWATCH_TAP_LINES, default 80) and the last
# SCOURWATCH_ERR_LINES (default 30) lines of its stderr, with the time it took and the load.
# Each test is killed after SCOURWATCH_TEST_TIMEOUT seconds (default 1200; the slowest, the vcan
# stage under a sanitizer, takes a few minutes), which fails it with the output it had so far.
set -u
BUILD=${BUILD:-build}
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top" || exit 2
logdir=$BUILD/test-logs
mkdir -p "$logdir"
export BUILD SCOURWATCH_TOP=$top CMOCKA_MESSAGE_OUTPUT=TAP
# Sanitizer builds: library caches that live until exit are not our leaks (tests/lsan.supp).
if [ "${SCOURWATCH_SANITIZER:-}" = address ]; then
    export LSAN_OPTIONS="suppressions=$top/tests/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
fi
test_timeout=${SCOURWATCH_TEST_TIMEOUT:-1200}
tap_lines=${SCOURWATCH_TAP_LINES:-80}
err_lines=${SCOURWATCH_ERR_LINES:-30}
pass=0 fail=0 skip=0
failed_names=()
# Untracked files in the source tree before the run: a test that leaves one behind fails below.
untracked() { git -C "$top" ls-files --others --exclude-standard 2>/dev/null | grep -v "^${BUILD#./}/" | sort; }
before_untracked=$(untracked)

run_one() { # name, command...
    local name=$1; shift
    local log=$logdir/$name.log err=$logdir/$name.err rc p f s t0 secs
    : >"$log"
    t0=$SECONDS
    # stdout to the log (fd 3), stderr through tee to NAME.err and the log; both append, so the
    # two interleave as written; the pipeline ends only once tee has written everything
    { timeout -k 10 "$test_timeout" "$@" 2>&1 >&3 3>&- </dev/null | tee "$err" >&3 3>&-; } 3>>"$log"
    rc=${PIPESTATUS[0]}
    secs=$((SECONDS - t0))
    p=$(grep -cE '^ok [0-9]+' "$log" | head -1)
    s=$(grep -ciE '^(not )?ok [0-9]+.*# *skip' "$log" | head -1)
    f=$(grep -cE '^not ok [0-9]+' "$log" | head -1)
    # TAP skips are reported on "ok ... # SKIP" (ours) or "not ok ... # SKIP" (cmocka).
    local skip_ok skip_notok
    skip_ok=$(grep -ciE '^ok [0-9]+.*# *skip' "$log")
    skip_notok=$(grep -ciE '^not ok [0-9]+.*# *skip' "$log")
    p=$((p - skip_ok)); f=$((f - skip_notok))
    if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then
        f=1
        if [ "$rc" -eq 124 ]; then
            echo "not ok - $name killed after ${test_timeout} s (SCOURWATCH_TEST_TIMEOUT)" >>"$log"
        elif [ "$rc" -gt 128 ]; then
            echo "not ok - $name killed by signal $((rc - 128)) (SIG$(kill -l $((rc - 128)) 2>/dev/null)) without a failing TAP line" >>"$log"
        else
            echo "not ok - $name exited with status $rc without a failing TAP line" >>"$log"
        fi
    fi
    pass=$((pass + p)); fail=$((fail + f)); skip=$((skip + s))
    if [ "$f" -gt 0 ]; then
        failed_names+=("$name")
        printf '%-40s FAIL (%d passed, %d failed, %d skipped) %d s\n' "$name" "$p" "$f" "$s" "$secs"
        echo "    ---- $name: TAP output (status $rc, $secs s, load average $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null)) ----"
        # every TAP line when they are few; else the failures with the diagnostics after them
        if [ "$(grep -cE '^(not )?ok\b|^# |^1\.\.' "$log")" -le "$tap_lines" ]; then
            grep -E '^(not )?ok\b|^# |^1\.\.' "$log"
        else
            echo "($p passed lines not shown)"
            grep -vE '^ok\b' "$log" | grep -E '^not ok\b|^# ' | head -n "$tap_lines"
        fi | grep -v '^# *$' | sed 's/^/    /'
        if [ -s "$err" ]; then
            echo "    ---- $name: last $err_lines lines of stderr ($(wc -l <"$err") in all) ----"
            tail -n "$err_lines" "$err" | sed 's/^/    | /'
        fi
        echo "    ---- end of $name (whole log: $log) ----"
    else
        printf '%-40s ok   (%d passed, %d skipped) %d s\n' "$name" "$p" "$s" "$secs"
        grep -iE '# *skip' "$log" | head -n 5 | sed 's/^/    /'
    fi
}

for t in "$BUILD"/tests/test_*; do
    [ -x "$t" ] || continue
    run_one "$(basename "$t")" "$t"
done
# SCOURWATCH_INTEGRATION="test_a test_b": only these integration scripts (make check-package);
# SCOURWATCH_SKIP="test_c": not these (named in the summary as skipped)
for t in tests/integration/test_*.sh; do
    [ -f "$t" ] || continue
    if [ -n "${SCOURWATCH_INTEGRATION+set}" ]; then
        case " $SCOURWATCH_INTEGRATION " in *" $(basename "$t" .sh) "*) ;; *) continue ;; esac
    fi
    case " ${SCOURWATCH_SKIP:-} " in *" $(basename "$t" .sh) "*)
        echo "$(basename "$t" .sh): not run here (SCOURWATCH_SKIP)"
        skip=$((skip + 1))
        continue ;;
    esac
    run_one "$(basename "$t" .sh)" bash "$t"
done

left=$(comm -13 <(echo "$before_untracked") <(untracked) | head -n 20)
if [ -n "$left" ]; then
    fail=$((fail + 1))
    failed_names+=("(source tree)")
    echo "not ok - the suite left files in the source tree: $(echo "$left" | tr '\n' ' ')"
else
    pass=$((pass + 1))
fi

echo
if [ ${#failed_names[@]} -gt 0 ]; then
    echo "failed: ${failed_names[*]} (logs in $logdir/)"
fi
echo "$pass passed, $fail failed, $skip skipped"
[ "$fail" -eq 0 ] && [ "$pass" -gt 0 ]
