#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# MQTT security of the gateway broker: the shipped etc/mosquitto/scourwatch-gateway.conf and
# scourwatch.acl (paths, port and bridge id replaced by sed, the bridge section removed) run by
# a real mosquitto on a free 127.0.0.1 port, with a test CA and server certificate made here by
# openssl and a password file made by mosquitto_passwd. Checks: TLS and login (scourd delivers
# its windows; anonymous, wrong password, plain TCP and an untrusted CA are refused; scourd with
# a wrong password keeps its results in the outbox and says so), the ACL (scourd cannot publish
# outside its base nor command itself; a reader cannot command), commands (a rebaseline from
# the operator takes effect: the next windows become the baseline; malformed bodies are rejected
# and have no effect) and sessions (another account connecting with scourd's client id neither
# disconnects scourd nor takes its persistent session and the command queued in it). The input is tests/lib/tonelog.py's known tone: 6 windows of 300 s, f -3 %
# and MSR -10 % from 900 s on, so without a rebaseline the classes are baseline x2, normal,
# scour x3 (test_scourd.sh checks that); here the command's effect changes them.
source "$(dirname "$0")/../lib/itest.sh"
source "$(dirname "$0")/../lib/daemon.sh"
source "$(dirname "$0")/../lib/mqttsec.sh"
ETC=$SCOURWATCH_TOP/etc/mosquitto
BID="test" # tone_conf's bridge_id

# ---- the broker: certificates, passwords, ACL, config from the shipped files
msec_test_ca "$T/certs"
msec_passwd "$T/passwd" scourd 'sc0urd-pw' operator 'op-pw' reader 'rd-pw'
sed "s/bridge1/$BID/g" "$ETC/scourwatch.acl" >"$T/acl"
GW=$(free_port)
mkdir -p "$T/gwdb"
msec_conf "$ETC/scourwatch-gateway.conf" "$T/gw.conf" '/^connection /,$d' \
    "s|/etc/mosquitto/certs/|$T/certs/|" "s|/etc/mosquitto/scourwatch.passwd|$T/passwd|" \
    "s|/etc/mosquitto/scourwatch.acl|$T/acl|" "s|/var/lib/mosquitto/|$T/gwdb/|" \
    "s|^listener 8883\$|listener $GW 127.0.0.1|"
BLOG=$T/gw.conf.log
if msec_start "$T/gw.conf" "$GW"; then
    tap_ok "the shipped gateway config starts mosquitto (TLS listener, passwords, ACL)"
else
    tap_fail "the shipped gateway config starts mosquitto" "$(cat "$T/gw.conf.stderr")"
    tap_done; exit
fi
GW_PID=$MSEC_PID

# ---- login: refused without credentials, with a wrong password, without TLS, with another CA
out=$(mosquitto_sub -h 127.0.0.1 -p "$GW" --cafile "$MSEC_CA" -t 'scourwatch/#' -C 1 -W 5 2>&1); rc=$?
if [ $rc -ne 0 ] && echo "$out" | grep -q "Connection Refused: not authorised"; then
    tap_ok "anonymous subscriber refused (CONNACK 'not authorised', exit $rc)"
else tap_fail "anonymous subscriber refused" "rc=$rc $out"; fi
out=$(mosquitto_pub -h 127.0.0.1 -p "$GW" --cafile "$MSEC_CA" -t "scourwatch/$BID/cmd/rebaseline" \
    -m '{"reason":"anon"}' -q 1 2>&1); rc=$?
if [ $rc -ne 0 ] && echo "$out" | grep -q "Connection Refused: not authorised"; then
    tap_ok "anonymous publisher refused (exit $rc)"
else tap_fail "anonymous publisher refused" "rc=$rc $out"; fi
out=$(msec_pub "$GW" operator wrong-pw -t "scourwatch/$BID/cmd/rebaseline" -m '{"reason":"x"}' -q 1 2>&1); rc=$?
if [ $rc -ne 0 ] && echo "$out" | grep -q "Connection Refused: not authorised"; then
    tap_ok "wrong password refused (exit $rc)"
else tap_fail "wrong password refused" "rc=$rc $out"; fi
# the broker's own record: a CONNACK with code 5 for each of the three
tap_check "broker log: 3 CONNACKs with return code 5" \
    test "$(grep -c 'Sending CONNACK to .* (0, 5)' "$BLOG")" -ge 3
out=$(mosquitto_sub -h 127.0.0.1 -p "$GW" -u reader -P rd-pw -t 'scourwatch/#' -C 1 -W 5 2>&1); rc=$?
tap_check "plain TCP (no TLS) to the TLS listener fails" bash -c "[ $rc -ne 0 ] && [ $rc -ne 27 ]"
openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -keyout "$T/other.key" \
    -subj "/CN=other CA" -days 1 -out "$T/other.crt" >/dev/null 2>&1
out=$(mosquitto_sub -h 127.0.0.1 -p "$GW" --cafile "$T/other.crt" -u reader -P rd-pw -t 'scourwatch/#' \
    -C 1 -W 5 2>&1); rc=$?
if [ $rc -ne 0 ] && echo "$out" | grep -q "TLS error"; then
    tap_ok "a client that trusts another CA rejects the broker (TLS error)"
else tap_fail "a client that trusts another CA rejects the broker" "rc=$rc $out"; fi

# ---- the input: 6 windows, split in three parts fed through a FIFO (scourd stays up between)
$PY "$LIB/tonelog.py" "$T/tone.log" 1800 --change-at 900 --f-factor 0.97 --msr-factor 0.9
awk -v a="$T/partA" -v b="$T/partB" -v c="$T/partC" '{
    t = substr($1, 2, 17) - 1700000000
    if (t < 905) print > a; else if (t < 1205) print > b; else print > c }' "$T/tone.log"
printf 'sc0urd-pw\n' >"$T/scourd.pw"
printf 'not-the-password\n' >"$T/bad.pw"
chmod 600 "$T"/*.pw
# last_health FILE KEY: KEY's value in the last health message of a mosquitto_sub -v FILE
last_health() {
    $PY - "$1" "$2" <<'PYEOF'
import json, sys
def find(d, k):
    if isinstance(d, dict):
        if k in d:
            return d[k]
        for v in d.values():
            r = find(v, k)
            if r is not None:
                return r
    return None
last = None
for line in open(sys.argv[1], errors="replace"):
    topic, _, payload = line.rstrip("\n").partition(" ")
    if topic.endswith("/health") and payload.startswith("{"):
        r = find(json.loads(payload), sys.argv[2])
        if r is not None:
            last = r
print("" if last is None else last)
PYEOF
}
sconf() { # FILE STATE PASSWORD_FILE [more [mqtt] lines]
    local f=$1 st=$2 pw=$3; shift 3
    MQTT_PORT=$GW tone_conf "$f" "$st"
    sed -i "/^bridge_id = $BID\$/a username = scourd\npassword_file = $pw\ntls = true\ntls_ca_file = $MSEC_CA" "$f"
    for l in "$@"; do sed -i "/^tls = true\$/a $l" "$f"; done
}

# ---- 1. scourd over TLS with its password (and a client certificate): the reader sees every
# window
sconf "$T/s1.conf" "$T/st1" "$T/scourd.pw" "tls_cert_file = $T/certs/client.crt" \
    "tls_key_file = $T/certs/client.key"
msec_sub "$T/sub1.txt" "$GW" reader rd-pw "rsub1-$$" "$BLOG"
"$SCOURD" -c "$T/s1.conf" --replay "$T/partA" --exit-on-eof --drain-timeout 20 2>"$T/log1.txt"
rc=$?
sub_stop "$T/sub1.txt" "status offline"
tap_check "scourd over TLS with user + password_file (client certificate configured): connected, exit 0" \
    bash -c "[ $rc -eq 0 ] && grep -q 'mqtt: connected to 127.0.0.1:$GW' '$T/log1.txt'"
tap_check "the TLS reader receives windows 1..3 in order, status online then offline" \
    $PY "$LIB/mqtt_check.py" "$T/sub1.txt" --windows 3 --classes baseline,baseline,normal \
    --status online,offline

# ---- 1b. the shipped etc/scourd.conf's [mqtt] section as it is (but for the test broker's port and
# CA and this test's bridge id), the password as the systemd credential mqtt-password, as the
# shipped units hand it over: scourd logs in as scourd over TLS and the reader sees its windows
shipped=$T/shipped-mqtt.conf
sed -n '/^\[mqtt\]/,/^\[/p' "$SCOURWATCH_TOP/etc/scourd.conf" | sed '$d' >"$shipped"
tap_check "shipped scourd.conf: [mqtt] is the gateway account (127.0.0.1:8883, scourd, credential, TLS)" \
    bash -c "grep -qx 'host = 127.0.0.1' '$shipped' && grep -qx 'port = 8883' '$shipped' &&
             grep -qx 'username = scourd' '$shipped' && grep -qx 'password_file = mqtt-password' '$shipped' &&
             grep -qx 'tls = true' '$shipped' && grep -qx 'tls_ca_file = /etc/mosquitto/certs/ca.crt' '$shipped'"
MQTT_PORT=$GW tone_conf "$T/s1b.top" "$T/st1b"
{
    sed '/^\[mqtt\]/,/^\[state\]/{/^\[state\]/!d}' "$T/s1b.top"
    sed -e "s|^port = 8883\$|port = $GW|" -e "s|^tls_ca_file = /etc/mosquitto/certs/ca.crt\$|tls_ca_file = $MSEC_CA|" \
        -e "s|^bridge_id = bridge1\$|bridge_id = $BID|" "$shipped"
} >"$T/s1b.conf"
mkdir -p "$T/cred"
cp "$T/scourd.pw" "$T/cred/mqtt-password"
chmod 600 "$T/cred/mqtt-password"
msec_sub "$T/sub1b.txt" "$GW" reader rd-pw "rsub1b-$$" "$BLOG"
CREDENTIALS_DIRECTORY=$T/cred "$SCOURD" -c "$T/s1b.conf" --replay "$T/partA" --exit-on-eof \
    --drain-timeout 20 2>"$T/log1b.txt"
rc=$?
sub_stop "$T/sub1b.txt" "status offline"
tap_check "shipped [mqtt] + credential: connected to the gateway broker as scourd, exit 0" \
    bash -c "[ $rc -eq 0 ] && grep -q 'mqtt: connected to 127.0.0.1:$GW' '$T/log1b.txt'"
tap_check "shipped [mqtt] + credential: the TLS reader receives windows 1..3" \
    $PY "$LIB/mqtt_check.py" "$T/sub1b.txt" --windows 3 --classes baseline,baseline,normal

# ---- 2. scourd with a wrong password: refused, says so, keeps the results in the outbox;
# with the right password the outbox goes out
sconf "$T/s2.conf" "$T/st2" "$T/bad.pw"
"$SCOURD" -c "$T/s2.conf" --replay "$T/partA" --exit-on-eof --drain-timeout 2 2>"$T/log2.txt"
tap_check "wrong password: scourd logs that the broker refused the login" \
    grep -q "mqtt: cannot connect to 127.0.0.1:$GW (the broker refused the login: .*CONNACK 5)" "$T/log2.txt"
tap_check "wrong password: never connected" bash -c "! grep -q 'mqtt: connected' '$T/log2.txt'"
tap_check "wrong password: results kept in the outbox" grep -q "still in the outbox" "$T/log2.txt"
sconf "$T/s2.conf" "$T/st2" "$T/scourd.pw"
rm -f "$T/sub2.txt"; msec_sub "$T/sub2.txt" "$GW" reader rd-pw "rsub2-$$" "$BLOG"
"$SCOURD" -c "$T/s2.conf" --replay /dev/null --exit-on-eof --drain-timeout 20 2>>"$T/log2.txt"
sub_stop "$T/sub2.txt" "status offline"
tap_check "right password again: the 3 windows kept in the outbox arrive, in order" \
    $PY "$LIB/mqtt_check.py" "$T/sub2.txt" --windows 3 --classes baseline,baseline,normal

# scourd trusting another CA does not connect (the broker's certificate is always verified);
# with windows to deliver it keeps trying for the whole drain timeout
sconf "$T/s2b.conf" "$T/st2b" "$T/scourd.pw"
sed -i "s|^tls_ca_file = .*|tls_ca_file = $T/other.crt|" "$T/s2b.conf"
"$SCOURD" -c "$T/s2b.conf" --replay "$T/partA" --exit-on-eof --drain-timeout 3 2>"$T/log2b.txt"
tap_check "scourd trusting another CA: cannot connect, says so, keeps the outbox" bash -c \
    "grep -q 'mqtt: cannot connect to 127.0.0.1:$GW' '$T/log2b.txt' && ! grep -q 'mqtt: connected' '$T/log2b.txt' &&
     grep -q 'still in the outbox' '$T/log2b.txt'"

# ---- 3. the ACL: scourd's account cannot publish outside its base; a message in its base
# published after it arrives, so the foreign one was dropped, not late
rm -f "$T/sub3.txt"; msec_sub "$T/sub3.txt" "$GW" reader rd-pw "rsub3-$$" "$BLOG"
msec_pub "$GW" scourd sc0urd-pw -q 1 -t scourwatch/other/window -m '{"msg_id":1,"seq":1}'
out=$(msec_pub "$GW" scourd sc0urd-pw -q 1 -V 5 -t scourwatch/other/alert -m '{"x":1}' 2>&1)
msec_pub "$GW" scourd sc0urd-pw -q 1 -t "scourwatch/$BID/cmd/rebaseline" -m '{"reason":"self"}'
msec_pub "$GW" scourd sc0urd-pw -q 1 -t "scourwatch/$BID/health" -m "probe-$$"
sub_stop "$T/sub3.txt" "probe-$$"
tap_check "the probe published after them arrives" grep -q "probe-$$" "$T/sub3.txt"
tap_check "scourd's account: nothing published outside scourwatch/$BID/ arrives" \
    bash -c "! grep -q '^scourwatch/other/' '$T/sub3.txt'"
tap_check "broker log: 'Denied PUBLISH' for both foreign topics" \
    test "$(grep -c "Denied PUBLISH .*'scourwatch/other/" "$BLOG")" -eq 2
if grep -q "Not authorized" <<<"$out"; then tap_ok "an MQTT v5 publisher is told 'Not authorized'"
else tap_fail "an MQTT v5 publisher is told 'Not authorized'" "$out"; fi

# ---- 4. commands while scourd runs (it reads a FIFO that stays open between the parts)
sconf "$T/s4.conf" "$T/st4" "$T/scourd.pw"
mkfifo "$T/fifo"
rm -f "$T/sub4.txt"; msec_sub "$T/sub4.txt" "$GW" reader rd-pw "rsub4-$$" "$BLOG"
"$SCOURD" -c "$T/s4.conf" --replay "$T/fifo" --exit-on-eof --drain-timeout 20 2>"$T/log4.txt" &
D=$!
exec 3>"$T/fifo"
cat "$T/partA" >&3
wait_for grep -q "window 3:" "$T/log4.txt"
wait_for grep -q "mqtt: connected" "$T/log4.txt"
CMD=scourwatch/$BID/cmd
# scourd's own account and the reader may not write cmd/: tried in 3 and 5, while no other client
# of that account runs (a second connection of an account takes over its session, see 5)
# the operator, with bodies that are not a JSON object (rejected and counted by scourd)
msec_pub "$GW" operator op-pw -q 1 -t "$CMD/rebaseline" -m 'rebaseline please'
msec_pub "$GW" operator op-pw -q 1 -t "$CMD/rebaseline" -m '["reason","array"]'
# marker: an unknown command (valid body) is logged; the ones before it have been handled
msec_pub "$GW" operator op-pw -q 1 -t "$CMD/ping" -m '{"marker":1}'
wait_for grep -q "command 'ping' unknown" "$T/log4.txt"
tap_check "broker log: cmd/rebaseline from scourd's own account denied" \
    test "$(grep -c "Denied PUBLISH .*'$CMD/rebaseline'" "$BLOG")" -eq 1
tap_check "marker command handled (so the earlier ones were too)" \
    grep -q "command 'ping' unknown" "$T/log4.txt"
tap_check "unauthorised and malformed commands: no rebaseline" \
    bash -c "! grep -q 'command rebaseline' '$T/log4.txt'"
cat "$T/partB" >&3
wait_for grep -q "window 4:" "$T/log4.txt"
tap_check "window 4 is still judged against the old baseline (class scour)" \
    grep -q "window 4: class scour" "$T/log4.txt"
msec_pub "$GW" operator op-pw -q 1 -t "$CMD/rebaseline" -m '{"reason":"test"}'
wait_for grep -q "command rebaseline" "$T/log4.txt"
tap_check "operator's rebaseline {\"reason\":\"test\"}: scourd logs 'command rebaseline'" \
    grep -q 'command rebaseline {"reason":"test"}' "$T/log4.txt"
cat "$T/partC" >&3
exec 3>&-
wait $D; rc=$?
sub_stop "$T/sub4.txt" "status offline"
tap_check "scourd exits 0 at the end of the FIFO" test $rc -eq 0
# mosquitto_sub -v prints an empty payload (the deletion of the retained alert) as "(null)",
# which mqtt_check.py would parse as JSON: drop those lines
grep -v ' (null)$' "$T/sub4.txt" >"$T/sub4f.txt"
tap_check "the rebaseline took effect: windows 5 and 6 form the new baseline" \
    $PY "$LIB/mqtt_check.py" "$T/sub4f.txt" --windows 6 \
    --classes baseline,baseline,normal,scour,baseline,baseline --alerts raised:scour,cleared:scour
# the health message carries the MQTT client's counters ("mqtt": {..., "cmd_rejected": N}):
# exactly the 2 malformed bodies and the unknown marker command were rejected (the ACL-denied
# ones never reached scourd), the rebaseline accepted
rej=$(last_health "$T/sub4.txt" cmd_rejected)
acc=$(last_health "$T/sub4.txt" cmd_accepted)
tap_check "health: the 2 malformed and the unknown command rejected, the rebaseline accepted (cmd_rejected = ${rej:-absent}, cmd_accepted = ${acc:-absent})" \
    test "${rej:-x}/${acc:-x}" = 3/1

# ---- 5. session takeover: another account connecting with scourd's client id (scourd-<bridge_id>,
# the default) must neither disconnect scourd nor take its persistent session, where the QoS 1
# commands sent while scourd is away wait for it
msec_steal() { # USER PASS OUT: a persistent-session subscriber with scourd's client id, 2 s
    mosquitto_sub -h 127.0.0.1 -p "$GW" --cafile "$MSEC_CA" -u "$1" -P "$2" -i "scourd-$BID" -c \
        -q 1 -v -t "scourwatch/$BID/cmd/#" -W 2 >>"$3" 2>&1
}
sconf "$T/s5.conf" "$T/st5" "$T/scourd.pw"
mkfifo "$T/fifo5"
"$SCOURD" -c "$T/s5.conf" --replay "$T/fifo5" --exit-on-eof --drain-timeout 10 2>"$T/log5.txt" &
D=$!
# (opened read-write: never blocks, even if scourd is not there to read)
exec 3<>"$T/fifo5"
wait_for grep -q "mqtt: connected" "$T/log5.txt"
kicks0=$(grep -c "already connected, closing old connection" "$BLOG")
msec_steal reader rd-pw "$T/steal5.txt"
msec_steal operator op-pw "$T/steal5.txt"
msec_pub "$GW" reader rd-pw -q 1 -t "$CMD/rebaseline" -m '{"reason":"reader"}'
msec_pub "$GW" operator op-pw -q 1 -t "$CMD/ping" -m '{"marker":5}'
wait_for grep -q "command 'ping' unknown" "$T/log5.txt"
tap_check "broker log: cmd/rebaseline from the reader denied; scourd did not rebaseline" bash -c \
    "[ \$(grep -c \"Denied PUBLISH .*'$CMD/rebaseline'\" '$BLOG') -eq 2 ] && ! grep -q 'command rebaseline' '$T/log5.txt'"
kicks=$(grep -c "already connected, closing old connection" "$BLOG")
tap_check "the reader and the operator connecting with scourd's client id do not disconnect it" \
    bash -c "[ $kicks -eq $kicks0 ] && ! grep -q 'connection to the broker lost' '$T/log5.txt'"
exec 3>&-
wait $D
# scourd away (its session kept by the broker): a command for it is queued; then the reader
# connects with scourd's client id and a persistent session
msec_pub "$GW" operator op-pw -q 1 -t "$CMD/ping" -m '{"queued":1}'
: >"$T/steal5b.txt"
msec_steal reader rd-pw "$T/steal5b.txt"
# (the reader may read cmd/ through its own session: what it must not get is scourd's)
tap_check "the broker names no connection scourd-$BID: each is its account's session" \
    bash -c "! grep -q 'as scourd-$BID ' '$BLOG' && grep -q \"as reader (p2, c0, .*u'reader')\" '$BLOG'"
rm -f "$T/fifo5"; mkfifo "$T/fifo5"
"$SCOURD" -c "$T/s5.conf" --replay "$T/fifo5" --exit-on-eof --drain-timeout 10 2>"$T/log5b.txt" &
D=$!
exec 3<>"$T/fifo5"
wait_for grep -q "command 'ping' unknown" "$T/log5b.txt"
exec 3>&-
wait $D
tap_check "scourd back: the command queued while it was away reaches it (its session is its own)" \
    grep -q "command 'ping' unknown" "$T/log5b.txt"

# ---- 6. a flood of commands from the operator: a rebaseline with a 1 kB body with newlines,
# then 1000 rebaselines at once. scourd acts on the first only (one rebaseline every 600 s,
# 10 commands at once and 10 a minute), counts the others as rejected, and logs a bounded
# number of single lines, each with an escaped excerpt of at most 120 characters of the body
sconf "$T/s6.conf" "$T/st6" "$T/scourd.pw"
rm -f "$T/fifo"; mkfifo "$T/fifo"
msec_sub "$T/sub6.txt" "$GW" reader rd-pw reader "$BLOG"
"$SCOURD" -c "$T/s6.conf" --replay "$T/fifo" --exit-on-eof --drain-timeout 10 2>"$T/log6.txt" &
D=$!
exec 3<>"$T/fifo"
wait_for grep -q "mqtt: connected" "$T/log6.txt"
big=$(printf '{"reason":\n"%s"\n}' "$(printf 'x%.0s' $(seq 1000))")
msec_pub "$GW" operator op-pw -q 1 -t "$CMD/rebaseline" -m "$big"
wait_for grep -q "command rebaseline" "$T/log6.txt"
for i in $(seq 1000); do printf '{"reason":"flood %d"}\n' "$i"; done |
    msec_pub "$GW" operator op-pw -q 1 -t "$CMD/rebaseline" -l
for _ in $(seq 200); do [ "$(last_health "$T/sub6.txt" cmd_rejected)" = 1000 ] && break; sleep 0.1; done
exec 3>&-
wait $D
sub_stop "$T/sub6.txt" "status offline"
rej=$(last_health "$T/sub6.txt" cmd_rejected); acc=$(last_health "$T/sub6.txt" cmd_accepted)
tap_check "1001 rebaselines: 1 acted on, 1000 rejected (health: cmd_accepted = ${acc:-absent}, cmd_rejected = ${rej:-absent})" \
    test "${acc:-x}/${rej:-x}" = 1/1000
tap_check "the flood: 1 rebaseline logged as acted on" \
    test "$(grep -c 'command rebaseline .*: the next 2 valid windows' "$T/log6.txt")" -eq 1
# the burst of 10 (1 acted on, 9 too soon), one more every 6 s, one line a minute for the rest
nl=$(grep -c 'command' "$T/log6.txt")
tap_check "the flood: at most 15 log lines about commands ($nl)" test "$nl" -le 15
tap_check "the 1 kB body: one log line with 120 characters of it, escaped, and its length" \
    grep -qE '^scourd: notice: command rebaseline \{"reason":\\n"x{107}\.\.\. \(1015 bytes\): ' "$T/log6.txt"
tap_check "the 1 kB body: no log line holds the rest of it" bash -c "! grep -q '^\"*x\|^\"*}' '$T/log6.txt'"
tap_check "every scourd log line is at most 300 characters" \
    bash -c "! awk 'length > 300' '$T/log6.txt' | grep -q ."

# ---- 7. the shipped scourd.conf's connection (anonymous, plain) to a stock local broker that
# lets anyone publish: commands are refused ([mqtt] commands = authenticated), and said so;
# with commands = always the same command is acted on
PLAIN=$(free_port)
MQTT_PORT=$PLAIN mqtt_start "$T/stock"
for mode in authenticated always; do
    MQTT_PORT=$PLAIN tone_conf "$T/s7$mode.conf" "$T/st7$mode"
    [ $mode = always ] && sed -i "/^bridge_id = $BID\$/a commands = always" "$T/s7$mode.conf"
    rm -f "$T/fifo"; mkfifo "$T/fifo"
    "$SCOURD" -c "$T/s7$mode.conf" --replay "$T/fifo" --exit-on-eof --drain-timeout 5 2>"$T/log7$mode.txt" &
    D=$!
    exec 3<>"$T/fifo"
    wait_for grep -q "mqtt: connected" "$T/log7$mode.txt"
    mosquitto_pub -h 127.0.0.1 -p "$PLAIN" -q 1 -t "$CMD/rebaseline" -m '{"reason":"anyone"}'
    wait_for grep -q "command '*rebaseline" "$T/log7$mode.txt"
    exec 3>&-
    wait $D
done
tap_check "stock broker, anonymous: scourd says at start that commands will be refused" \
    grep -q "mqtt: commands on scourwatch/$BID/cmd/# will be refused: \[mqtt\] commands = authenticated" "$T/log7authenticated.txt"
tap_check "stock broker, anonymous: anyone's rebaseline is refused, not acted on" bash -c \
    "grep -q \"command 'rebaseline' .* rejected: \[mqtt\] commands = authenticated\" '$T/log7authenticated.txt' &&
     ! grep -q 'command rebaseline .*: the next' '$T/log7authenticated.txt'"
tap_check "stock broker, commands = always: the rebaseline is acted on" \
    grep -q 'command rebaseline {"reason":"anyone"} (19 bytes): the next' "$T/log7always.txt"
mqtt_stop

msec_stop "$GW_PID"
tap_done
