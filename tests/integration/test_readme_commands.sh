#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# The commands of README.md and etc/mosquitto/README.md, run as written on a fresh "gateway":
# a private mount and network namespace (unshare -m -n, root) in which /usr/local, /run and
# /tmp are empty tmpfs mounts and /etc and /var are copy-on-write overlays of the host's
# (whatever the commands write there stays in the namespace; /etc/scourd, /var/lib/scourd and
# the broker's persistence start empty). Port 8883 of the shipped broker config is the
# namespace's own loopback: no other test run can collide with it.
#
# The commands are the ```sh blocks of the two READMEs (tests/lib/readme_sh.py: the
# convention, the placeholders), with only the documented placeholders replaced: <bridge_id>
# (bridge1, the shipped value) and the accounts' passwords. The test runs them in the order an
# installer would: `make install`, the config copy, the gateway broker's setup
# (etc/mosquitto/README.md: certificates with openssl, accounts, the shipped conf and ACL, the
# bridge section removed, scourd's password, the clients' option files), the calibration, the
# config check, the reader's subscriber, the operator's rebaseline, the man pages and the
# staged install. Commands that need systemd as PID 1 (systemctl, journalctl -u) are listed
# and not run: in their place the test starts what the units would start,
#   mosquitto: the ExecStart= of Debian's mosquitto.service;
#   scourd@can0: the ExecStart= of the installed scourd@.service (%i = can0), its
#     LoadCredential= done by hand ($CREDENTIALS_DIRECTORY), its Environment=, plus
#     --replay LOG (this kernel has no CAN: a bridge-sim candump log of 1100 s, one window) and
#     --state-dir /var/lib/scourd/can0 (created as StateDirectory= would); as root, not as a
#     DynamicUser (test_systemd_units.sh verifies the units);
# and the README's "edit it" of can0.conf is done by the test: the [mqtt] lines of
# etc/mosquitto/README.md's gateway snippet replace those keys of the copied config.
# Every command of a ```sh block is either run or listed with the reason it is not (a check
# fails otherwise), so a command added to a README is run or explained here.
source "$(dirname "$0")/../lib/tap.sh"
source "$(dirname "$0")/../lib/daemon.sh"
top=$SCOURWATCH_TOP
PY=/usr/bin/python3

# ---- outside: skip loudly where no private namespace can be made, else re-run inside one
if [ -z "${READMECMD_IN_NS:-}" ]; then
    why=""
    if [ "$(id -u)" != 0 ]; then
        why="not root: the commands install into /usr/local, /etc and /var (private mounts)"
    elif ! command -v unshare >/dev/null || ! command -v ip >/dev/null; then
        why="no unshare(1) or ip(8)"
    elif ! unshare -m -n --propagation private true 2>/dev/null; then
        why="unshare -m -n is not permitted here"
    elif ! grep -qw overlay /proc/filesystems; then
        why="no overlayfs in this kernel (the private /etc and /var)"
    fi
    if [ -n "$why" ]; then
        tap_skip "the README's commands, run as written on a private gateway" "$why"
        tap_done; exit
    fi
    READMECMD_IN_NS=1 exec unshare -m -n --propagation private bash "$0" "$@"
fi

# ---- inside: the private gateway
fatal() { tap_fail "$1" "${2:-}"; tap_done; exit 1; }
ip link set lo up || fatal "loopback up in the network namespace"
mount -t tmpfs -o mode=755 tmpfs /run || fatal "tmpfs on /run"
# /tmp and /usr/local become empty; the source tree and the build directory may live below
# them, so they stay reachable through bind mounts of the host's directories
mkdir -p /run/host/tmp /run/host/usr-local && mount --bind /tmp /run/host/tmp &&
    mount --bind /usr/local /run/host/usr-local || fatal "bind the host's /tmp and /usr/local"
mount -t tmpfs -o mode=1777 tmpfs /tmp && mount -t tmpfs -o mode=755 tmpfs /usr/local ||
    fatal "tmpfs on /tmp and /usr/local"
case $BUILD in /*) build_dir=$BUILD ;; *) build_dir=$top/$BUILD ;; esac
for p in "$top" "$build_dir"; do
    case $p in
    /tmp/*) src=/run/host/tmp/${p#/tmp/} ;;
    /usr/local/*) src=/run/host/usr-local/${p#/usr/local/} ;;
    *) continue ;;
    esac
    mkdir -p "$p" && mount --bind "$src" "$p" || fatal "bind $p back"
done
for d in /etc /var; do
    o=/run/overlay$d
    mkdir -p "$o/upper" "$o/work" &&
        mount -t overlay overlay -o "lowerdir=$d,upperdir=$o/upper,workdir=$o/work" "$d" ||
        fatal "a copy-on-write overlay on $d"
done
# a fresh gateway: nothing of scourwatch yet, the broker without persistent state; the
# mosquitto package's own files (/etc/mosquitto, /var/lib/mosquitto owned by mosquitto) stay
rm -rf /etc/scourd /var/lib/scourd /var/lib/mosquitto/* /etc/mosquitto/scourwatch.* \
    /etc/mosquitto/certs/*.crt /etc/mosquitto/certs/*.key
T=$(mktemp -d)
export HOME=$T/home PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
mkdir -p "$HOME"
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null' EXIT
echo "# private gateway: mount and network namespace; tmpfs /usr/local /run /tmp, overlays /etc /var"

# ---- the commands
BID=bridge1
SC_PW=sc-$RANDOM$RANDOM OP_PW=op-$RANDOM$RANDOM RD_PW=rd-$RANDOM$RANDOM
SYSTEMD="needs systemd as PID 1"
C=$T/cmds
if ! $PY "$top/tests/lib/readme_sh.py" "$C" \
    --set bridge_id=$BID --set scourd_password="$SC_PW" --set operator_password="$OP_PW" \
    --set reader_password="$RD_PW" \
    --skip '^systemctl (restart|start) mosquitto' "$SYSTEMD: the test starts the ExecStart= of mosquitto.service" \
    --skip '^systemctl ' "$SYSTEMD: the test starts the ExecStart= of scourd@.service; test_systemd_units.sh verifies the units" \
    --skip '/etc/mosquitto/central\.|^systemctl reload mosquitto' "the central broker's host (test_mqtt_uplink.sh makes its ACL from the shipped files so)" \
    --skip '^journalctl ' "$SYSTEMD: the unit's journal (test_scourd_logs.sh checks scourd's journal fields)" \
    --skip '^make check( |$)' "the test suite itself, which runs this test" \
    --skip '^make demo( |$)' "tests/integration/test_demo.sh runs the demo" \
    --skip 'bench_all_detection --full' "the 1.5-minute study in a source checkout; make bench runs the quick one" \
    --skip '^make (deps|check)-arm64( |$)' "adds an apt architecture and takes tens of minutes under qemu-user: not in CI (README, arm64)" \
    "$top/README.md" "$top/etc/mosquitto/README.md" >"$T/extract.txt" 2>&1; then
    fatal "the READMEs' command blocks extract, only documented placeholders" "$(cat "$T/extract.txt")"
fi
nb=$(wc -l <"$C/blocks.tsv")
nrun=$(awk -F'\t' '$3 == "run"' "$C/commands.tsv" | wc -l)
nskip=$(awk -F'\t' '$3 == "skip"' "$C/commands.tsv" | wc -l)
if [ "$nrun" -gt 0 ]; then
    tap_ok "the READMEs have $nb command blocks (\`\`\`sh): $nrun commands to run, $nskip not runnable here"
else
    fatal "the READMEs have command blocks (\`\`\`sh)" \
        "no command to run in a \`\`\`sh block of README.md or etc/mosquitto/README.md (blocks: $nb)"
fi

# Under `make check` the parent's MAKEFLAGS carry its command-line variables (keep them) and
# its jobserver (drop it and -j), as in test_docs.sh; BUILD comes from the environment.
MAKEFLAGS=$(printf '%s' "${MAKEFLAGS-}" | sed -E 's/(^| )-j[0-9]*//g; s/(^| )--jobserver-(auth|fds)=[^ ]*//g')
export MAKEFLAGS BUILD

# block FILE TEXT: the number of the first block of FILE (README.md, etc/mosquitto/README.md)
# that contains TEXT and has not run yet
block() {
    local n where
    while IFS=$'\t' read -r n where _; do
        [ "${where%:*}" = "$top/$1" ] && grep -qF -- "$2" "$C/$n.txt" &&
            ! grep -qx "$n" "$T/ran" 2>/dev/null && echo "$n" && return 0
    done <"$C/blocks.tsv"
}
where_of() { awk -F'\t' -v n="$1" '$1 == n {print $2}' "$C/blocks.tsv" | sed "s|^$top/||"; }
# run_block N [bg]: its runnable commands in one bash -e (as typed, one after the other), in
# the source tree; stdout and the -x trace in $T/block-N.out. bg: in the background (BG_PID)
run_block() {
    local n=$1
    echo "$n" >>"$T/ran"
    if [ "${2:-}" = bg ]; then
        (cd "$top" && exec bash -e "$C/$n.sh") >"$T/block-$n.out" 2>&1 &
        BG_PID=$!
        return 0
    fi
    (cd "$top" && bash -e -x "$C/$n.sh") >"$T/block-$n.out" 2>&1
}
# step NAME FILE TEXT [bg]: run that block as a TAP check
step() {
    local name=$1 n
    n=$(block "$2" "$3")
    if [ -z "$n" ]; then
        tap_fail "$name" "no \`\`\`sh block of $2 (not run yet) contains '$3'"
        return 1
    fi
    if run_block "$n" "${4:-}"; then
        tap_ok "$name ($(where_of "$n"))"
    else
        tap_fail "$name ($(where_of "$n"))" "$(tail -n 15 "$T/block-$n.out")"
        return 1
    fi
}

# 1. make install, the config per CAN interface
step "make install; cp scourd.conf can0.conf" README.md "cp /etc/scourd/scourd.conf /etc/scourd/can0.conf" &&
    tap_check "installed: /usr/local/bin/scourd is the scourd on PATH, /etc/scourd/can0.conf" bash -c \
        '[ "$(command -v scourd)" = /usr/local/bin/scourd ] && [ -f /etc/scourd/can0.conf ]'

# 2. the gateway's broker, as etc/mosquitto/README.md sets it up: its blocks in order
while IFS=$'\t' read -r n where _; do
    [ "${where%:*}" = "$top/etc/mosquitto/README.md" ] || continue
    head=$(grep -vE '^\s*(#|$)' "$C/$n.txt" | head -n 1 | cut -c1-60)
    if run_block "$n"; then tap_ok "gateway setup: '$head'... (${where#"$top/"})"
    else tap_fail "gateway setup: '$head'... (${where#"$top/"})" "$(tail -n 15 "$T/block-$n.out")"; fi
done <"$C/blocks.tsv"
# what mosquitto.service would start
exe=$(sed -n 's/^ExecStart=//p' /lib/systemd/system/mosquitto.service)
[ -n "$exe" ] || exe="/usr/sbin/mosquitto -c /etc/mosquitto/mosquitto.conf"
$exe >"$T/mosquitto.log" 2>&1 &
MQ_PID=$!
if wait_for bash -c 'exec 3<>/dev/tcp/127.0.0.1/8883'; then
    tap_ok "mosquitto ($exe) listens on 8883 with the installed config"
else
    fatal "mosquitto ($exe) listens on 8883 with the installed config" "$(cat "$T/mosquitto.log")"
fi
tap_check "mosquitto runs as user mosquitto: the README's groups and modes let it read its files" \
    test "$(ps -o uid= -p "$MQ_PID" | tr -d " ")" = "$(id -u mosquitto)"
tap_check "the installed broker config has no bridge section and the TLS listener 8883" bash -c \
    "! grep -q '^connection ' /etc/mosquitto/mosquitto.conf && grep -q '^listener 8883\$' /etc/mosquitto/mosquitto.conf"

# 3. "edit it": the gateway [mqtt] settings of etc/mosquitto/README.md into can0.conf
snippet=$(awk '/^ *```ini *$/ {b = 1; s = ""; next} b && /^ *``` *$/ {b = 0; if (s ~ /port = 8883/) print s; next}
    b {sub(/^ +/, ""); s = s $0 "\n"}' "$top/etc/mosquitto/README.md")
if [ -n "$snippet" ] && $PY - /etc/scourd/can0.conf "$snippet" >"$T/edit.txt" 2>&1 <<'EOF'; then
import re, sys
path, lines = sys.argv[1], [l for l in sys.argv[2].split("\n") if l.strip()]
conf = open(path).read().split("\n")
sec, done = None, set()
for i, l in enumerate(conf):
    m = re.match(r"^\[([a-z]+)\]", l)
    if m:
        sec = m.group(1)
    for s in lines:
        key = s.split("=")[0].strip()
        if sec == "mqtt" and re.match(r"^%s\s*=" % re.escape(key), l):
            conf[i] = s; done.add(key)
missing = [s for s in lines if s.split("=")[0].strip() not in done]
if missing:
    sys.exit("not keys of [mqtt] in the shipped config: %s" % missing)
open(path, "w").write("\n".join(conf))
print("set in [mqtt]: " + ", ".join(sorted(done)))
EOF
    tap_ok "can0.conf edited with the gateway [mqtt] lines of etc/mosquitto/README.md ($(cat "$T/edit.txt"))"
else
    tap_fail "can0.conf edited with the gateway [mqtt] lines of etc/mosquitto/README.md" \
        "snippet: '$snippet' $(cat "$T/edit.txt")"
fi

# 4. commissioning: the calibration curve, the config check
step "bridge-sim calibrate >> can0.conf" README.md "bridge-sim calibrate" &&
    tap_check "can0.conf has the calibration points" grep -q '^point = 0, ' /etc/scourd/can0.conf
n=$(block README.md "scourd --check-config")
if step "scourd --check-config" README.md "scourd --check-config"; then
    tap_check "check-config: the gateway settings (TLS 8883, user scourd, the credential) and the curve" \
        bash -c "grep -q '^port = 8883' '$T/block-$n.out' && grep -q '^tls = true' '$T/block-$n.out' &&
                 grep -q '^username = scourd' '$T/block-$n.out' && grep -q '^point = 0, ' '$T/block-$n.out'"
fi

# 5. the reader's subscriber (before scourd starts: windows are not retained)
ns=$(block README.md "mosquitto_sub ")
if step "the reader's subscriber (TLS, account reader)" README.md "mosquitto_sub " bg; then
    SUB_PID=$BG_PID
    wait_for grep -q "u'reader'" "$T/mosquitto.log" ||
        tap_fail "the subscriber logged in as reader" "$(tail -n 5 "$T/block-$ns.out" "$T/mosquitto.log")"
fi

# 6. scourd as scourd@can0 would run, on a simulated log
unit=/usr/local/lib/systemd/system/scourd@.service
start=$(sed -n 's/^ExecStart=//p' "$unit" | sed 's/%i/can0/g')
cred=$(sed -n 's/^LoadCredential=//p' "$unit" | sed 's/%i/can0/g')
envs=$(sed -n 's/^Environment=//p' "$unit")
CREDENTIALS_DIRECTORY=/run/credentials/scourd@can0.service
mkdir -p /var/lib/scourd/can0 "$CREDENTIALS_DIRECTORY"
cp "${cred#*:}" "$CREDENTIALS_DIRECTORY/${cred%%:*}" 2>"$T/cred.err" ||
    tap_fail "LoadCredential=$cred: the README's password file is there" "$(cat "$T/cred.err")"
bridge-sim run --duration 1100 --snr 20 --candump "$T/sim.log" --quiet 2>"$T/sim.err" ||
    tap_fail "bridge-sim run --duration 1100 --candump" "$(cat "$T/sim.err")"
# shellcheck disable=SC2086 # the unit's command line and environment, split as systemd does
env CREDENTIALS_DIRECTORY="$CREDENTIALS_DIRECTORY" $envs $start --replay "$T/sim.log" \
    --state-dir /var/lib/scourd/can0 2>"$T/scourd.log" &
SD_PID=$!
if wait_for grep -q "mqtt: connected to 127.0.0.1:8883" "$T/scourd.log"; then
    tap_ok "scourd ($start --replay ... --state-dir ...) connects to 127.0.0.1:8883 over TLS as scourd"
else
    tap_fail "scourd ($start) connects to the broker" "$(tail -n 10 "$T/scourd.log")"
fi
tap_check "the reader's subscriber gets status online and window 1 (class baseline)" \
    wait_for grep -qE "^scourwatch/$BID/window .*\"seq\":1,.*\"class\":\"baseline\"" "$T/block-$ns.out"
grep -q "^scourwatch/$BID/status online" "$T/block-$ns.out" ||
    tap_fail "status online before the command" "$(cut -c1-200 "$T/block-$ns.out")"

# 7. the operator's rebaseline, as the README writes it
if step "the operator's rebaseline command" README.md "cmd/rebaseline"; then
    if wait_for grep -q "command rebaseline" "$T/scourd.log"; then
        tap_ok "scourd logs it: $(grep -m1 -o 'command rebaseline.*' "$T/scourd.log" | cut -c1-100)"
    else
        tap_fail "scourd logs 'command rebaseline'" "$(tail -n 5 "$T/scourd.log"; cat "$T/mosquitto.log")"
    fi
fi
kill -TERM "$SD_PID" 2>/dev/null
wait "$SD_PID"; rc=$?
wait_for grep -q "^scourwatch/$BID/status offline" "$T/block-$ns.out"
tap_check "scourd stops on SIGTERM with status 0 (status $rc), the reader sees offline" bash -c \
    "[ $rc = 0 ] && grep -q '^scourwatch/$BID/status offline' '$T/block-$ns.out'"
# the subscriber runs under the block's bash
[ -n "${SUB_PID:-}" ] && kill $(pgrep -P "$SUB_PID") "$SUB_PID" 2>/dev/null

# 8. the man pages, the staged install
n=$(block README.md "man scourd")
if step "man pages" README.md "man scourd"; then
    tap_check "man finds the four installed pages" bash -c \
        "[ \$(grep -cE '^(SCOURD|SCOURD\.CONF|SCOUR-ANALYZE|BRIDGE-SIM)\(' '$T/block-$n.out') -ge 4 ]"
fi
step "the Installation commands" README.md "make install PREFIX=/usr DESTDIR=/tmp/pkg" &&
    tap_check "staged install in /tmp/pkg" test -x /tmp/pkg/usr/bin/scourd

# ---- every command of a ```sh block was run, or is listed with its reason
sort -u "$T/ran" -o "$T/ran" 2>/dev/null
missed=$(awk -F'\t' 'NR == FNR {ran[$1] = 1; next} $3 == "run" && !ran[$1] {print $2 ": " $5}' \
    "$T/ran" "$C/commands.tsv" | sed "s|$top/||")
if [ -z "$missed" ]; then tap_ok "every README command to run was run"
else tap_fail "every README command to run was run" "$missed"; fi
while IFS=$'\t' read -r _ where _ reason cmd; do
    tap_skip "${where#"$top/"}: $cmd" "$reason"
done < <(awk -F'\t' '$3 == "skip"' "$C/commands.tsv")
kill "$MQ_PID" 2>/dev/null
# READMECMD_KEEP=NAME keeps the test's files (the blocks as run, their output, the logs) in the
# host's /tmp/NAME
[ -n "${READMECMD_KEEP:-}" ] && cp -r "$T" "/run/host/tmp/${READMECMD_KEEP##*/}"
tap_done
