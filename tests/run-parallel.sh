#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# run-parallel.sh [N]: the `make check-parallel` runner. N (default 2) copies of the whole suite
# run at the same time on this machine, each in a fresh clone of its own, as two developers'
# checkouts would: tests must not collide with another run (ports, addresses, paths, the vcan
# cache). Passes only when every copy passes.
#
# The copies are $BUILD/parallel/copy-K (K = 1..N), removed and cloned anew each time: HEAD of
# this checkout plus its uncommitted changes to tracked files (git stash create; untracked files
# are not copied). Each is built first (make all, one after the other), then `make check` starts
# in all of them at once, in a clean environment (no BUILD, MAKEFLAGS or SCOURWATCH_* from here).
# Each copy's output is $BUILD/parallel/copy-K.log; for a failing copy its failing tests' own
# output (printed by run-tests.sh) is shown here. PARALLEL_TARGET (default check) is the make
# target each copy runs.
set -u
BUILD=${BUILD:-build}
n=${1:-2}
target=${PARALLEL_TARGET:-check}
case $n in '' | *[!0-9]* | 0 | 1) echo "run-parallel: N must be a whole number >= 2, not '$n'" >&2; exit 2 ;; esac
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top" || exit 2
dir=$top/$BUILD/parallel
rm -rf "$dir"
mkdir -p "$dir" || exit 2
rev=$(git stash create 2>/dev/null)
[ -n "$rev" ] || rev=$(git rev-parse HEAD) || exit 2
echo "run-parallel: $n copies of $(git log -1 --format='%h %s' HEAD | cut -c1-70)$(
    [ "$rev" != "$(git rev-parse HEAD)" ] && echo " + uncommitted changes") in $dir"

# a clean environment, as in a developer's new shell: nothing of this run leaks into the copies
clean_env=(env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS -u BUILD -u SCOURWATCH_TOP
    -u SCOURWATCH_SANITIZER -u CMOCKA_MESSAGE_OUTPUT)
for k in $(seq "$n"); do
    c=$dir/copy-$k
    # --shared: the copy reads this repository's objects (the stash commit is not a ref)
    if ! { git clone -q --shared --no-checkout "$top" "$c" && git -C "$c" checkout -q --detach "$rev"; } \
        >"$c.log" 2>&1; then
        echo "run-parallel: cloning copy $k failed:"; cat "$c.log"; exit 2
    fi
    s=$SECONDS
    if ! "${clean_env[@]}" make -C "$c" -j2 all >>"$c.log" 2>&1; then
        echo "run-parallel: building copy $k failed:"; tail -n 30 "$c.log"; exit 2
    fi
    echo "run-parallel: copy $k built in $((SECONDS - s)) s"
done

s=$SECONDS
pids=()
for k in $(seq "$n"); do
    "${clean_env[@]}" make -C "$dir/copy-$k" --no-print-directory "$target" >>"$dir/copy-$k.log" 2>&1 &
    pids+=($!)
done
ok=0
for k in $(seq "$n"); do
    wait "${pids[$((k - 1))]}"
    rc=$?
    log=$dir/copy-$k.log
    sum=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$log" | tail -n 1)
    if [ "$rc" -eq 0 ]; then
        ok=$((ok + 1))
        echo "copy $k: ok: ${sum:-no summary line}"
    else
        echo "copy $k: FAILED (status $rc): ${sum:-no summary line}"
        # the failing tests' blocks as run-tests.sh printed them, else the log's end
        if grep -q ' FAIL (' "$log"; then
            awk '/ FAIL \(/ { on = 1 } on { print "  " $0 } /^    ---- end of / { on = 0 }' "$log"
            grep -E '^failed: |^not ok - the suite left' "$log" | sed 's/^/  /'
        else
            tail -n 40 "$log" | sed 's/^/  /'
        fi
    fi
done
echo "run-parallel: $ok of $n copies passed, suites ran $((SECONDS - s)) s side by side (logs $dir/copy-K.log)"
[ "$ok" -eq "$n" ]
