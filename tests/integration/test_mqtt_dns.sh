#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# The broker's host name is looked up without ever stalling scourd (daemon/lib/scd_resolve). scourd
# runs in a private mount namespace (unshare -m, root) whose /etc/resolv.conf points at
# tests/lib/dnsstub.py on port 53 of a loopback address of this run's own, which swallows queries (a name server that does not
# answer: glibc gives up after resolv.conf's "timeout:6 attempts:1", 6 s) or answers NXDOMAIN,
# and whose /etc/hosts names the test broker. Input: tests/lib/tonelog.py's known tone, 1200 s
# (4 windows of 3 x 100 s), replayed at 1000x (A) or as fast as possible.
#   A. name whose lookup hangs: all 4 windows are computed and stored while the stub still holds
#      the first query (before glibc's 6 s can have passed: a blocking lookup in the loop would
#      hold them back until then); then the failure is logged with the resolver's reason
#      (EAI_AGAIN); SIGTERM during the second hanging lookup ends scourd within 1.5 s, status 0
#      (a blocking lookup would keep it for up to 6 s more).
#   B. NXDOMAIN: logged as "Name or service not known", retried with the backoff (1 s, 2 s).
#   C. a name from /etc/hosts: scourd connects to the real mosquitto on 127.0.0.1 and all 4
#      windows reach a subscriber; the stub sees no query for it.
# Test runs may share the machine (two checkouts' make check): the whole test runs in a network
# namespace of its own (unshare -n, only lo) where it can, so its stub, broker and daemons meet
# nothing of another run's; and the stub's address is chosen per run and bound before use
# (dnsstub.py auto), which keeps runs apart where no namespace can be made.
source "$(dirname "$0")/../lib/tap.sh"
source "$(dirname "$0")/../lib/daemon.sh"
if [ "$(id -u)" -ne 0 ] || ! unshare -m true 2>/dev/null; then
    tap_skip "host-name lookup tests" "needs root and unshare -m (a private /etc/resolv.conf)"
    tap_done
    exit
fi
if [ -z "${SCOURWATCH_DNS_NETNS:-}" ] && unshare -n true 2>/dev/null; then
    SCOURWATCH_DNS_NETNS=1 exec unshare -n -- bash "$0" "$@"
fi
if [ "${SCOURWATCH_DNS_NETNS:-}" = 1 ]; then
    ip link set dev lo up || { tap_fail "lo up in the test's network namespace"; tap_done; exit; }
    echo "# network: a namespace of this test's own (lo only)"
else
    echo "# network: the host's (no unshare -n); a loopback address of this run's own for the stub"
fi
PY=/usr/bin/python3
LIB=$SCOURWATCH_TOP/tests/lib
T=$(mktemp -d /tmp/test_mqtt_dns.XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$T"' EXIT
DNS_TIMEOUT=6

: >"$T/queries"
$PY "$LIB/dnsstub.py" auto 53 "$T/queries" --nxdomain gone.scourwatch.test >"$T/stub.out" 2>&1 &
# "ready ADDR" once bound ("^ready": a bind error says "already in use")
wait_for grep -q '^ready ' "$T/stub.out"
NS=$(sed -n 's/^ready //p' "$T/stub.out")
if [ -z "$NS" ]; then
    tap_fail "the DNS stub listens on a loopback address, port 53" "$(cat "$T/stub.out")"
    tap_done
    exit
fi
echo "# DNS stub on $NS:53"
printf 'nameserver %s\noptions timeout:%d attempts:1\n' "$NS" $DNS_TIMEOUT >"$T/resolv.conf"
printf '127.0.0.1 localhost\n127.0.0.1 broker.scourwatch.test\n' >"$T/hosts"
printf 'hosts: files dns\n' >"$T/nsswitch.conf"
$PY "$LIB/tonelog.py" "$T/tone.log" 1200

ns_scourd() { # NAME HOST [scourd options]: scourd -c NAME.conf in the namespace, stderr NAME.err;
    local n=$1 host=$2 # sets PID
    shift 2
    tone_conf "$T/$n.conf" "$T/st-$n"
    sed -i "s/^host = .*/host = $host/" "$T/$n.conf"
    unshare -m --propagation private bash -c \
        'mount --bind "$1" /etc/resolv.conf && mount --bind "$2" /etc/hosts &&
         mount --bind "$3" /etc/nsswitch.conf && shift 3 && exec "$@"' ns \
        "$T/resolv.conf" "$T/hosts" "$T/nsswitch.conf" \
        "$BIN/scourd" -c "$T/$n.conf" --replay "$T/tone.log" "$@" 2>"$T/$n.err" &
    PID=$!
}
windows() { # NAME: lines of its history
    { wc -l <"$T/st-$1/history.jsonl"; } 2>/dev/null || echo 0
}
queries() { # NAME: queries the stub logged for NAME
    grep -c "^$1 " "$T/queries"
}
more_queries() { # NAME N: the stub has logged more than N queries for NAME
    [ "$(queries "$1")" -gt "$2" ]
}
ms_since() { # START ($EPOCHREALTIME): ms elapsed
    local e=$EPOCHREALTIME
    echo $(((${e/./} - ${1/./}) / 1000))
}

# ---- A. a lookup that hangs ---------------------------------------------------------------------
MQTT_PORT=1 # nothing listens: only the lookup matters here
s=$EPOCHREALTIME
ns_scourd a hang.scourwatch.test --speed 1000 # 1.2 s of input: the loop's timers run meanwhile
for _ in $(seq 110); do [ "$(windows a)" -ge 4 ] && break; sleep 0.05; done
t_win=$(ms_since "$s")
nq=$(queries hang.scourwatch.test)
if [ "$(windows a)" -ge 4 ] && [ "$t_win" -lt $((DNS_TIMEOUT * 1000 - 500)) ] && [ "$nq" -ge 1 ] &&
    ! grep -q "lookup" "$T/a.err"; then
    tap_ok "hanging lookup: all 4 windows stored after $t_win ms, the query ($nq) still unanswered"
else
    tap_fail "hanging lookup: all 4 windows stored while the query is still unanswered" \
        "windows $(windows a) after $t_win ms, queries $nq; $(tail -n 5 "$T/a.err")"
fi
echo "# hanging lookup: 4 windows after $t_win ms (the resolver's timeout is $DNS_TIMEOUT s)"
want='mqtt: cannot connect to hang.scourwatch.test:1 (host name lookup failed: Temporary failure in name resolution), retrying in 1 s'
wait_for grep -qF "$want" "$T/a.err"
t_fail=$(ms_since "$s")
if grep -qF "$want" "$T/a.err" && [ "$t_fail" -ge $((DNS_TIMEOUT * 1000 - 200)) ]; then
    tap_ok "hanging lookup: the failure logged with the resolver's reason after $t_fail ms"
else
    tap_fail "hanging lookup: the failure logged with the resolver's reason (after ${DNS_TIMEOUT} s)" \
        "after $t_fail ms: $(grep mqtt "$T/a.err" | tail -n 3)"
fi
# the retry 1 s later starts a second lookup; SIGTERM while the stub holds it
nq=$(queries hang.scourwatch.test)
wait_for more_queries hang.scourwatch.test "$nq"
nq2=$(queries hang.scourwatch.test)
sleep 0.3
s2=$EPOCHREALTIME
kill -TERM "$PID"
wait "$PID"
rc=$?
t_term=$(ms_since "$s2")
if [ "$nq2" -gt "$nq" ] && [ "$rc" -eq 0 ] && [ "$t_term" -lt 1500 ]; then
    tap_ok "SIGTERM during a hanging lookup: exit 0 after $t_term ms"
else
    tap_fail "SIGTERM during a hanging lookup: exit 0 within 1.5 s" \
        "status $rc after $t_term ms; queries before $nq, after $nq2; $(tail -n 3 "$T/a.err")"
fi

# ---- B. NXDOMAIN ---------------------------------------------------------------------------------
ns_scourd b gone.scourwatch.test
want='mqtt: cannot connect to gone.scourwatch.test:1 (host name lookup failed: Name or service not known), retrying in'
wait_for bash -c "[ \$(grep -cF '$want' '$T/b.err') -ge 2 ]" # two failures logged
kill -TERM "$PID"
wait "$PID"
got=$(grep -F "$want" "$T/b.err" | sed 's/.*retrying in //' | head -n 2 | tr '\n' ' ')
if [ "$got" = "1 s 2 s " ] && [ "$(queries gone.scourwatch.test)" -ge 2 ]; then
    tap_ok "NXDOMAIN: logged as 'Name or service not known', retried after 1 s, then 2 s"
else
    tap_fail "NXDOMAIN: logged as 'Name or service not known', retried after 1 s, then 2 s" \
        "backoffs '$got', queries $(queries gone.scourwatch.test); $(grep mqtt "$T/b.err" | tail -n 3)"
fi

# ---- C. a name from /etc/hosts, the real broker -------------------------------------------------
MQTT_PORT=
mqtt_start "$T/mq"
mqtt_sub "$T/c.sub"
ns_scourd c broker.scourwatch.test --exit-on-eof --drain-timeout 20
wait "$PID"
rc=$?
sub_stop "$T/c.sub" '/status offline'
nwin=$(grep -c '^scourwatch/test/window ' "$T/c.sub")
if [ "$rc" -eq 0 ] && [ "$nwin" -eq 4 ] && [ "$(queries broker.scourwatch.test)" -eq 0 ] &&
    grep -q "mqtt: connected to broker.scourwatch.test:$MQTT_PORT" "$T/c.err"; then
    tap_ok "name from /etc/hosts: connected, 4 windows delivered, no DNS query"
else
    tap_fail "name from /etc/hosts: connected, 4 windows delivered, no DNS query" \
        "status $rc, windows $nwin, queries $(queries broker.scourwatch.test); $(grep mqtt "$T/c.err" | tail -n 3)"
fi
mqtt_stop
tap_done
