#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# Results survive a full or unwritable disk (issue 14, "Nothing lost"), and a window decided
# again after a crash keeps its msg_id.
#  a. the state directory (a 1 MiB tmpfs) full for a while, broker up: every window reaches MQTT
#     once (de-duplicated by msg_id), in order, and history.jsonl; health says "full" meanwhile;
#     the journal has one warning (ENOSPC as it is, not EIO) and one notice.
#  b. the same with the broker down: everything waits and goes out when the broker is back.
#  c. the directory unwritable for a while (mode 0500: compaction cannot make its temporary
#     file, so the outbox fills up at its cap), then writable again: nothing lost; "EACCES".
#  d. more than [state] pending_max_bytes waits: the oldest are dropped, their number is
#     published in health.disk.dropped (exactly the windows missing), the newest arrive in order.
#  e. SIGKILL while the decision state cannot be saved (the directory unwritable: the windows are
#     in the outbox, the state is not), restart on the same log: the windows decided again keep
#     their msg_ids, so de-duplicating by msg_id gives each window once.
# A full disk is a tmpfs filled by a file; it is mounted in a private mount namespace (root:
# unshare -m). Unwritable is chmod 0500 with scourd run without CAP_DAC_OVERRIDE (setpriv):
# root would ignore the mode, and a read-only remount of a file system with files open for
# writing fails with EBUSY. Input: a tone log from tests/lib/tonelog.py through a fifo, fed in
# three parts (windows 1-4, 5-8, 9-12) so that the disk fails between known windows.
source "$(dirname "$0")/../lib/tap.sh"
source "$(dirname "$0")/../lib/daemon.sh"
if [ "$(id -u)" -ne 0 ] || ! command -v unshare >/dev/null || ! command -v setpriv >/dev/null; then
    tap_skip "disk full / unwritable state directory" "needs root, unshare and setpriv"
    tap_done
    exit
fi
if [ -z "${SCD_DISK_NS:-}" ]; then # a private mount namespace: the tmpfs mounts vanish with it
    SCD_DISK_NS=1 exec unshare -m --propagation private bash "$0" "$@"
fi
T=$(mktemp -d)
trap 'exec 3>&- 2>/dev/null; kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; umount "$T"/*/st 2>/dev/null; rm -rf "$T"' EXIT
PY=/usr/bin/python3
LIB=$SCOURWATCH_TOP/tests/lib
SCOURD=$BIN/scourd
NODAC=(setpriv --bounding-set -dac_override,-dac_read_search,-fowner --inh-caps -all)

T0=1700000000
$PY "$LIB/tonelog.py" "$T/tone.log" 3600
awk -F'[()]' -v t=$T0 '$2 < t + 1250' "$T/tone.log" >"$T/partA"
awk -F'[()]' -v t=$T0 '$2 >= t + 1250 && $2 < t + 2450' "$T/tone.log" >"$T/partB"
awk -F'[()]' -v t=$T0 '$2 >= t + 2450' "$T/tone.log" >"$T/partC"
# for c: windows 5-10 while unwritable (6 windows of 2.4 KB pass the 12 KiB cap), then 11-12
awk -F'[()]' -v t=$T0 '$2 >= t + 1250 && $2 < t + 3050' "$T/tone.log" >"$T/partB10"
awk -F'[()]' -v t=$T0 '$2 >= t + 3050' "$T/tone.log" >"$T/partC10"
MQTT_PORT=$(free_port)

# setup CASE [CONF LINES]: $T/CASE/st on its own 1 MiB tmpfs, $T/CASE/s.conf, the fifo
setup() {
    local c=$1; shift
    mkdir -p "$T/$c/st"
    # never fill anything but that tmpfs
    mount -t tmpfs -o size=1m,mode=0700 tmpfs "$T/$c/st" && mountpoint -q "$T/$c/st" ||
        { echo "Bail out! cannot mount a tmpfs on $T/$c/st"; exit 1; }
    tone_conf "$T/$c/s.conf" "$T/$c/st"
    printf '[mqtt]\nreconnect_max_s = 1\n[state]\n' >>"$T/$c/s.conf"
    for l in "$@"; do echo "$l" >>"$T/$c/s.conf"; done
    mkfifo "$T/$c/in"
}
# start CASE [PREFIX...]: scourd reading the fifo (fd 3 keeps its writer end open)
start() {
    local c=$1; shift
    exec 3<>"$T/$c/in"
    "$@" "$SCOURD" -c "$T/$c/s.conf" --replay - --exit-on-eof --drain-timeout "${DRAIN:-10}" \
        <"$T/$c/in" 3>&- 2>"$T/$c/log.txt" &
    D=$!
}
feed() { timeout 20 cat "$1" >&3; } # (bounded: a daemon that died reads nothing)
fill() { mountpoint -q "$1" && dd if=/dev/zero of="$1/filler" bs=4k 2>/dev/null; true; }
finish() { # end of input; wait for the daemon
    exec 3>&-
    wait "$D"
}
# history.jsonl holds the windows FIRST..LAST, each once, in order
history_is() {
    $PY - "$1" "$2" "$3" <<'PYEOF'
import json, sys
seqs = [json.loads(l)["seq"] for l in open(sys.argv[1])]
want = list(range(int(sys.argv[2]), int(sys.argv[3]) + 1))
if seqs != want:
    sys.exit("history seqs %s, expected %s" % (seqs, want))
PYEOF
}
# the journal: exactly one warning naming WHAT, one notice of the recovery, no EIO
journal_once() {
    local log=$1 what=$2 w n
    w=$(grep -c "warning: disk: cannot write to the state directory .*: $what" "$log")
    n=$(grep -c "notice: disk: the state directory .* is written again" "$log")
    [ "$w" -eq 1 ] && [ "$n" -eq 1 ] && ! grep -q "Input/output error" "$log" ||
        { echo "warnings $w, notices $n:"; grep -E "disk|outbox|history|Input/output" "$log"; return 1; }
}
health_says() { grep "/health " "$1" | grep -q "\"disk\":{\"state\":\"$2\""; }
# outage CASE PART LAST STATE BREAK MEND: the disk made to fail by BREAK while PART goes in (up
# to window LAST; health says STATE, unless ""), then mended by MEND, until the notice
outage() {
    local c=$1 part=$2 last=$3 state=$4 brk=$5 mend=$6
    eval "$brk"
    feed "$part"
    wait_for grep -q "window $last:" "$T/$c/log.txt"
    [ -z "$state" ] || wait_for health_says "$T/$c/sub.txt" "$state"
    sleep 1
    eval "$mend"
    wait_for grep -q "is written again" "$T/$c/log.txt"
}
# ended CASE TITLE: end of input; scourd exits 0, everything delivered (below)
ended() {
    local rc
    finish; rc=$?
    sub_stop "$T/$1/sub.txt" "status offline"
    tap_check "$2: exit 0" test $rc -eq 0
    delivered "$@"
}
# delivered CASE TITLE: all 12 windows on MQTT once, in order, and in history.jsonl
delivered() {
    tap_check "$2: all 12 windows on MQTT once, in order" \
        $PY "$LIB/mqtt_check.py" "$T/$1/sub.txt" --windows 12
    tap_check "$2: all 12 windows in history.jsonl, in order" \
        history_is "$T/$1/st/history.jsonl" 1 12
}

mqtt_start "$T/broker"

# ---- a. disk full for a while, broker up -------------------------------------------------------
setup a
rm -f "$T/a/sub.txt"; mqtt_sub "$T/a/sub.txt"
start a
feed "$T/partA"
wait_for grep -q "window 4:" "$T/a/log.txt"
outage a "$T/partB" 8 full 'fill "$T/a/st"' 'rm -f "$T/a/st/filler"'
feed "$T/partC"
ended a "a. disk full, broker up"
tap_check "a. health said disk full meanwhile, ok at the end" \
    bash -c "grep '/health ' '$T/a/sub.txt' | grep -q '\"state\":\"full\",\"error\":\"No space left on device\"' &&
             grep '/health ' '$T/a/sub.txt' | tail -n 1 | grep -q '\"disk\":{\"state\":\"ok\"'"
tap_check "a. journal: one warning (No space left on device, no EIO), one notice" \
    journal_once "$T/a/log.txt" "No space left on device"

# ---- b. disk full for a while, broker down; then the broker is back --------------------------------
mqtt_stop
setup b
DRAIN=1 start b
feed "$T/partA"
wait_for grep -q "window 4:" "$T/b/log.txt"
outage b "$T/partB" 8 "" 'fill "$T/b/st"' 'rm -f "$T/b/st/filler"'
feed "$T/partC"
finish
tap_check "b. broker down: the results wait in the outbox" grep -q "still in the outbox" "$T/b/log.txt"
mqtt_start "$T/broker"
rm -f "$T/b/sub.txt"; mqtt_sub "$T/b/sub.txt"
"$SCOURD" -c "$T/b/s.conf" --replay /dev/null --exit-on-eof 2>>"$T/b/log.txt"
sub_stop "$T/b/sub.txt" "status offline"
delivered b "b. disk full, broker down, then up"
tap_check "b. journal: one warning, one notice" journal_once "$T/b/log.txt" "No space left on device"

# ---- c. the directory unwritable for a while (the outbox at its cap cannot compact) ----------------
setup c "outbox_max_bytes = 12288"
rm -f "$T/c/sub.txt"; mqtt_sub "$T/c/sub.txt"
start c "${NODAC[@]}"
wait_for grep -q "mqtt: connected" "$T/c/log.txt" # (windows 1-4 at once fit under the cap)
feed "$T/partA"
wait_for grep -q "window 4:" "$T/c/log.txt"
sleep 2 # acknowledged and compacted
outage c "$T/partB10" 10 unwritable 'chmod 0500 "$T/c/st"' 'chmod 0700 "$T/c/st"'
feed "$T/partC10"
ended c "c. unwritable directory"
tap_check "c. health said unwritable meanwhile" health_says "$T/c/sub.txt" unwritable
tap_check "c. journal: one warning (Permission denied), one notice" \
    journal_once "$T/c/log.txt" "Permission denied"

# ---- d. more waits than pending_max_bytes: the oldest dropped, counted, published -----------------
setup d "pending_max_bytes = 4096"
rm -f "$T/d/sub.txt"; mqtt_sub "$T/d/sub.txt"
start d
feed "$T/partA"
wait_for grep -q "window 4:" "$T/d/log.txt"
cat "$T/partB" "$T/partC" >"$T/partBC"
outage d "$T/partBC" 11 full 'fill "$T/d/st"' 'rm -f "$T/d/st/filler"'
finish
sub_stop "$T/d/sub.txt" "status offline"
dropped_published() {
    $PY - "$1" <<'PYEOF'
import json, sys
wins, seen, dropped = [], set(), None
for line in open(sys.argv[1]):
    topic, _, payload = line.rstrip("\n").partition(" ")
    if topic.endswith("/health"):
        dropped = json.loads(payload)["disk"]["dropped"]
    elif topic.endswith("/window") and payload:
        d = json.loads(payload)
        if d["msg_id"] not in seen:
            seen.add(d["msg_id"]); wins.append(d["seq"])
lost = 12 - len(wins)
ok = (0 < lost and dropped == lost and wins == sorted(wins)
      and len(set(wins)) == len(wins) and wins[:4] == [1, 2, 3, 4] and wins[-1] == 12)
print("windows %s, %d missing, health.disk.dropped %s" % (wins, lost, dropped))
sys.exit(0 if ok else 1)
PYEOF
}
tap_check "d. over the memory bound: the oldest waiting dropped, counted in health, the newest in order" \
    dropped_published "$T/d/sub.txt"

# ---- e. SIGKILL while the decision state cannot be saved: same msg_ids when decided again ---------
setup e
rm -f "$T/e/sub.txt"; mqtt_sub "$T/e/sub.txt"
start e "${NODAC[@]}"
feed "$T/partA"
wait_for grep -q "window 4:" "$T/e/log.txt"
chmod 0500 "$T/e/st"
feed "$T/partB"
wait_for grep -q "window 8:" "$T/e/log.txt"
wait_for grep -q '"seq":8,' "$T/e/sub.txt"
kill -KILL "$D"; wait "$D" 2>/dev/null
exec 3>&-
chmod 0700 "$T/e/st"
"$SCOURD" -c "$T/e/s.conf" --replay "$T/tone.log" --exit-on-eof 2>"$T/e/log2.txt"
sub_stop "$T/e/sub.txt" "status offline"
tap_check "e. restart after SIGKILL: the state is that of window 4" \
    grep -q "state: restored (last window 4," "$T/e/log2.txt"
tap_check "e. windows 5-8 decided again keep their msg_ids: 12 windows once by msg_id, in order" \
    $PY "$LIB/mqtt_check.py" "$T/e/sub.txt" --windows 12
# the history was appended through its open file (the directory's mode does not stop that) while
# the decision state could not be saved: windows 5-8, decided again, are not appended twice
tap_check "e. history.jsonl: windows 1..12, each once, in order" \
    $PY -c 'import json,sys; s=[json.loads(l)["seq"] for l in open(sys.argv[1])]; print(s) if s!=list(range(1,13)) else None; sys.exit(s!=list(range(1,13)))' \
    "$T/e/st/history.jsonl"

mqtt_stop
tap_done
