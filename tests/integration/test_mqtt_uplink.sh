#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# The uplink: scourd publishes to the gateway's mosquitto, whose bridge forwards scourwatch/# to
# a central mosquitto (QoS 1, persistent bridge session), both over TLS with passwords and ACLs.
# Both brokers run the shipped etc/mosquitto/scourwatch-gateway.conf and central.conf (paths,
# ports, bridge id and password replaced by sed; the bridge's restart_timeout shortened to 1 2)
# on free 127.0.0.1 ports. A dashboard on the central broker holds a persistent session (fixed
# client id, clean session false, QoS 1). The uplink is cut (central broker stopped) for several
# windows while scourd keeps producing (paced replay); then the central broker comes back:
# every window must reach the dashboard, in order, none lost (duplicates removed by msg_id).
# The time from the central broker's return to the backlog's arrival is printed. Then the
# gateway broker itself is restarted while the uplink is down (its persistence must keep the
# bridge's queue), and a command sent on the central broker travels down to scourd. Before
# that, the central broker's accounts: dashboard and operator cannot publish a bridge's topics,
# a bridge cannot publish as another, and no account takes a bridge's session (and the command
# queued in it) by connecting with its uplink client id.
# Input: tests/lib/tonelog.py's known tone, 8 windows of 300 s, f -3 % and MSR -10 % from 900 s.
source "$(dirname "$0")/../lib/itest.sh"
source "$(dirname "$0")/../lib/daemon.sh"
source "$(dirname "$0")/../lib/mqttsec.sh"
ETC=$SCOURWATCH_TOP/etc/mosquitto
BID="test" # tone_conf's bridge_id

msec_test_ca "$T/certs" # one test CA signs both brokers (central-ca.crt is the same file here)

# ---- central broker
CP=$(free_port)
mkdir -p "$T/cdb"
msec_passwd "$T/central.passwd" "$BID" 'bridge-pw' dashboard 'db-pw' operator 'op-pw' \
    bridge2 'b2-pw' bridge3 'b3-pw'
# the shipped ACL plus one section per bridge, made as etc/mosquitto/README.md says
cp "$ETC/central.acl" "$T/central.acl"
for b in "$BID" bridge2 bridge3; do sed "s/bridge1/$b/g" "$ETC/central-bridge.acl" >>"$T/central.acl"; done
msec_conf "$ETC/central.conf" "$T/central.conf" \
    "s|/etc/mosquitto/certs/|$T/certs/|" "s|/etc/mosquitto/central.passwd|$T/central.passwd|" \
    "s|/etc/mosquitto/central.acl|$T/central.acl|" "s|/var/lib/mosquitto/|$T/cdb/|" \
    "s|^listener 8883\$|listener $CP 127.0.0.1|"
CLOG=$T/central.conf.log
# ---- gateway broker, bridge included
GW=$(free_port)
[ "$GW" != "$CP" ] || GW=$(free_port) # two distinct ports (nothing listens on either yet)
mkdir -p "$T/gwdb"
msec_passwd "$T/gw.passwd" scourd 'sc0urd-pw' operator 'op-pw' reader 'rd-pw'
sed "s/bridge1/$BID/g" "$ETC/scourwatch.acl" >"$T/gw.acl"
msec_conf "$ETC/scourwatch-gateway.conf" "$T/gw.conf" "s/bridge1/$BID/g" \
    "s|/etc/mosquitto/certs/central-ca.crt|$MSEC_CA|" \
    "s|/etc/mosquitto/certs/|$T/certs/|" "s|/etc/mosquitto/scourwatch.passwd|$T/gw.passwd|" \
    "s|/etc/mosquitto/scourwatch.acl|$T/gw.acl|" "s|/var/lib/mosquitto/|$T/gwdb/|" \
    "s|^listener 8883\$|listener $GW 127.0.0.1|" \
    "s|^address central.example.net:8883\$|address 127.0.0.1:$CP|" \
    "s|^remote_password CHANGE-ME\$|remote_password bridge-pw|" \
    "s|^restart_timeout 1 30\$|restart_timeout 1 2|"
GLOG=$T/gw.conf.log
tap_check "sed found every line it replaces in the shipped configs" bash -c "
    grep -q '^listener $CP 127.0.0.1\$' '$T/central.conf' && grep -q '^listener $GW 127.0.0.1\$' '$T/gw.conf' &&
    grep -q '^address 127.0.0.1:$CP\$' '$T/gw.conf' && grep -q '^remote_password bridge-pw\$' '$T/gw.conf' &&
    grep -q '^restart_timeout 1 2\$' '$T/gw.conf' &&
    ! cat '$T/gw.conf' '$T/central.conf' | grep -v '^#' | grep -q '/etc/mosquitto\|/var/lib'"

msec_start "$T/central.conf" "$CP" || { tap_fail "central broker starts" "$(cat "$T/central.conf.stderr")"; tap_done; exit; }
C_PID=$MSEC_PID
msec_start "$T/gw.conf" "$GW" || { tap_fail "gateway broker starts" "$(cat "$T/gw.conf.stderr")"; tap_done; exit; }
G_PID=$MSEC_PID
tap_check "the bridge connects to the central broker over TLS with its account" \
    wait_for grep -q "New bridge connected from .* as $BID (p2, c0, .*u'$BID')" "$CLOG"

# ---- impersonation on the central broker: the consumers' accounts may not publish a bridge's
# topics, not even below a base named after themselves (retained: a dashboard subscribing later
# would show them)
CPUB() { mosquitto_pub -h 127.0.0.1 -p "$CP" --cafile "$MSEC_CA" "$@"; }
CPUB -u dashboard -P db-pw -q 1 -r -t scourwatch/dashboard/window -m '{"msg_id":1,"seq":1,"fake":1}'
CPUB -u dashboard -P db-pw -q 1 -r -t scourwatch/dashboard/status -m online
CPUB -u operator -P op-pw -q 1 -r -t scourwatch/operator/alerts -m '{"msg_id":1,"count":1,"fake":1}'
CPUB -u operator -P op-pw -q 1 -t scourwatch/operator/alert -m '{"msg_id":2,"event":"raised","fake":1}'
tap_check "central ACL: dashboard and operator may not publish windows, status or alerts (4 denied)" \
    test "$(grep -c "Denied PUBLISH from \(dashboard\|operator\) .*'scourwatch/\(dashboard\|operator\)/" "$CLOG")" -eq 4

# ---- session takeover on the central broker: another bridge's account connecting with a
# bridge's uplink client id (remote_clientid scourwatch-gw-<bridge_id>) must not take its
# session, nor the command queued in it while that bridge is away. bridge2: a session of its
# own (subscribed to its commands), then away; the operator sends it a command; bridge3 connects
# with bridge2's client id; bridge2 comes back.
CSUB() { mosquitto_sub -h 127.0.0.1 -p "$CP" --cafile "$MSEC_CA" -c -q 1 -v "$@"; }
CSUB -u bridge2 -P b2-pw -i scourwatch-gw-bridge2 -t 'scourwatch/bridge2/cmd/#' -E
CPUB -u operator -P op-pw -q 1 -t scourwatch/bridge2/cmd/ping -m '{"for":"bridge2"}'
kicks0=$(grep -c "already connected, closing old connection" "$CLOG")
CSUB -u bridge3 -P b3-pw -i scourwatch-gw-bridge2 -t 'scourwatch/bridge2/cmd/#' -W 2 >"$T/steal.txt" 2>&1
# and the operator with the live gateway's own uplink client id
CSUB -u operator -P op-pw -i "scourwatch-gw-$BID" -t "scourwatch/$BID/cmd/#" -W 2 >>"$T/steal.txt" 2>&1
CSUB -u bridge2 -P b2-pw -i scourwatch-gw-bridge2 -t 'scourwatch/bridge2/cmd/#' -C 1 -W 5 >"$T/b2.txt" 2>&1
tap_check "central: bridge2 back gets the command queued for it (bridge3 with its client id took nothing)" \
    grep -q '^scourwatch/bridge2/cmd/ping {"for":"bridge2"}' "$T/b2.txt"
tap_check "central: connecting with another's client id disconnects nobody (the live bridge stays)" \
    test "$(grep -c "already connected, closing old connection" "$CLOG")" -eq "$kicks0"

# the dashboard: persistent session on the central broker (it reconnects by itself)
DASH=dash-$$
msec_sub "$T/dash.txt" "$CP" dashboard db-pw "$DASH" "$CLOG"

# ---- fleet ACL on the central broker: a gateway's account cannot publish as another bridge
# (bridge2's account: a second client of the account $BID would take over the live bridge's
# session); then a probe of bridge2's own, which arrives after the denied ones would have
msec_pub "$CP" bridge2 b2-pw -q 1 -t "scourwatch/$BID/window" -m '{"msg_id":1,"seq":1,"fake":1}'
msec_pub "$CP" bridge2 b2-pw -q 1 -t "scourwatch/$BID/cmd/rebaseline" -m '{"fake":1}'
msec_pub "$CP" bridge2 b2-pw -q 1 -t scourwatch/bridge2/health -m "probe-$$"
wait_for grep -q "probe-$$" "$T/dash.txt"
tap_check "central ACL: bridge2 may not publish below scourwatch/$BID/ nor command it (denied, dropped)" \
    bash -c "[ \$(grep -c \"Denied PUBLISH from bridge2 .*'scourwatch/$BID/\" '$CLOG') -eq 2 ] && ! grep -q fake '$T/dash.txt'"
tap_check "the dashboard shows nothing retained by the dashboard or operator accounts" \
    bash -c "! grep -q '^scourwatch/\(dashboard\|operator\)/' '$T/dash.txt'"

# ---- scourd on the gateway: paced replay, 2400 s at 150x = 16 s, a window every 2 s
$PY "$LIB/tonelog.py" "$T/tone.log" 2400 --change-at 900 --f-factor 0.97 --msr-factor 0.9
printf 'sc0urd-pw\n' >"$T/scourd.pw"; chmod 600 "$T/scourd.pw"
MQTT_PORT=$GW tone_conf "$T/s.conf" "$T/st"
sed -i "/^bridge_id = $BID\$/a username = scourd\npassword_file = $T/scourd.pw\ntls = true\ntls_ca_file = $MSEC_CA\nreconnect_max_s = 2" "$T/s.conf"
"$SCOURD" -c "$T/s.conf" --replay "$T/tone.log" --speed 150 --exit-on-eof --drain-timeout 30 \
    2>"$T/scourd.log" &
D=$!

# 1. uplink cut for windows 3..5: stop the central broker once window 2 is out, restart it after
# window 5 has been decided
wait_for grep -q "window 2:" "$T/scourd.log"
msec_stop "$C_PID"
t_down=$(date +%s.%N)
wait_for grep -q "window 5:" "$T/scourd.log"
last=$(sed -n 's/^scourd: info: window \([0-9]*\):.*/\1/p' "$T/scourd.log" | tail -n 1)
msec_start "$T/central.conf" "$CP"
C_PID=$MSEC_PID
t_up=$(date +%s.%N)
ok=0
for _ in $(seq 300); do # up to 30 s
    if msec_windows "$T/dash.txt" | tr ' ' '\n' | grep -qx "$last"; then ok=1; break; fi
    sleep 0.1
done
t_in=$(date +%s.%N)
tap_check "uplink back: the backlog (up to window $last) reaches the central dashboard" test $ok -eq 1
awk -v d="$t_down" -v u="$t_up" -v i="$t_in" -v l="$last" 'BEGIN {
    printf "# uplink down %.1f s (windows 3..%d produced meanwhile); backlog at the central", u - d, l
    printf " dashboard %.2f s after the central broker was back\n", i - u }' 

# 2. the gateway broker restarted while the uplink is down: queued messages survive in its
# persistence; scourd reconnects to it (reconnect_max_s = 2)
wait_for grep -q "window 6:" "$T/scourd.log"
msec_stop "$C_PID"
wait_for grep -q "window 7:" "$T/scourd.log"
# window 7 received by the gateway broker (and acknowledged: it leaves scourd's outbox), so after
# the restart the gateway's persistence holds its only copy
wait_for bash -c "[ \$(grep -c \"Received PUBLISH from scourd (d0, q1, r0, m[0-9]*, 'scourwatch/$BID/window'\" '$GLOG') -ge 7 ]"
sleep 0.3
msec_stop "$G_PID"
msec_start "$T/gw.conf" "$GW"
G_PID=$MSEC_PID
wait $D; rc=$?
tap_check "scourd: replay done, everything acknowledged by the gateway broker, exit 0" \
    bash -c "[ $rc -eq 0 ] && ! grep -q 'still in the outbox' '$T/scourd.log'"
msec_start "$T/central.conf" "$CP"
C_PID=$MSEC_PID
wait_for grep -q '"seq":8,' "$T/dash.txt"

# 3. a command sent on the central broker by the operator travels down the bridge to scourd
# (running again on the same state, reading a FIFO that stays open)
mkfifo "$T/fifo"
"$SCOURD" -c "$T/s.conf" --replay "$T/fifo" --exit-on-eof --drain-timeout 10 2>"$T/scourd2.log" &
D=$!
exec 3>"$T/fifo"
wait_for grep -q "mqtt: connected" "$T/scourd2.log"
msec_pub "$CP" operator op-pw -q 1 -t "scourwatch/$BID/cmd/ping" -m '{"from":"central"}'
wait_for grep -q "command 'ping' unknown" "$T/scourd2.log"
exec 3>&-
wait $D
tap_check "a command published on the central broker reaches scourd through the bridge" \
    grep -q "command 'ping' unknown" "$T/scourd2.log"
tap_check "no loop: the command is not sent back up the bridge (central log)" \
    bash -c "grep -q \"Sending PUBLISH to $BID .*'scourwatch/$BID/cmd/ping'\" '$CLOG' &&
        ! grep -q \"Received PUBLISH from $BID .*'scourwatch/$BID/cmd/ping'\" '$CLOG'"

kill "$SUB_PID" 2>/dev/null; wait "$SUB_PID" 2>/dev/null
grep -v ' (null)$' "$T/dash.txt" >"$T/dashf.txt"
tap_check "central dashboard: all 8 windows, in order, none lost (duplicates removed by msg_id)" \
    $PY "$LIB/mqtt_check.py" "$T/dashf.txt" --windows 8 \
    --classes baseline,baseline,normal,scour,scour,scour,scour,scour
echo "# $($PY "$LIB/mqtt_check.py" "$T/dashf.txt" 2>&1)"
msec_stop "$G_PID"
msec_stop "$C_PID"
tap_done
