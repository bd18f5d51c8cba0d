# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# shellcheck shell=bash disable=SC2034
# Helpers for the MQTT security and uplink tests (source after tap.sh and daemon.sh).
# Everything is made in a directory the caller owns (a mktemp -d); nothing outside it is touched.
#   msec_certs DIR              test CA + server certificate for 127.0.0.1/localhost + a client
#                               certificate (CN scourd), EC P-256, made with openssl:
#                               DIR/ca.crt, server.{crt,key}, client.{crt,key}
#   msec_test_ca DIR            msec_certs DIR and MSEC_CA=DIR/ca.crt, or not ok and exit
#   msec_passwd FILE USER PASS [USER PASS...]   mosquitto password file (mosquitto_passwd -b)
#   msec_conf SRC DST SED-EXPR...   DST = the shipped broker config SRC with the deployment
#                               paths and ports replaced (sed -e each expression), plus a log file
#                               with subscribe events (DST.log) for msec_wait_sub
#   msec_start CONF PORT        start mosquitto -c CONF; sets MSEC_PID; waits until it listens
#                               on PORT (fails if it cannot have the port)
#   msec_stop PID               SIGTERM and wait (persistence is written at exit)
#   msec_sub FILE PORT USER PASS CLIENT_ID LOG [ARGS]   TLS subscriber on scourwatch/# (-v, QoS 1,
#                               persistent session); waits until LOG shows its subscription;
#                               sets SUB_PID
#   msec_pub PORT USER PASS ARGS...   one TLS mosquitto_pub (its exit status and stderr pass)
#   msec_windows FILE           the distinct window seqs in a mosquitto_sub -v file, in order
MSEC_PY=/usr/bin/python3

msec_certs() {
    local d=$1
    mkdir -p "$d"
    (
        cd "$d" || exit 1
        openssl ecparam -name prime256v1 -genkey -noout -out ca.key
        openssl req -x509 -new -key ca.key -sha256 -days 2 -subj "/CN=scourwatch test CA" \
            -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" \
            -out ca.crt
        for who in server client; do
            openssl ecparam -name prime256v1 -genkey -noout -out $who.key
            if [ $who = server ]; then cn=localhost; else cn=scourd; fi
            openssl req -new -key $who.key -subj "/CN=$cn" -out $who.csr
            if [ $who = server ]; then
                printf 'subjectAltName=IP:127.0.0.1,DNS:localhost\nextendedKeyUsage=serverAuth\n'
            else
                printf 'extendedKeyUsage=clientAuth\n'
            fi >$who.ext
            openssl x509 -req -in $who.csr -CA ca.crt -CAkey ca.key -CAcreateserial -days 2 \
                -sha256 -extfile $who.ext -out $who.crt
        done
        chmod 600 ./*.key
    ) >"$d/openssl.log" 2>&1
}

msec_test_ca() {
    msec_certs "$1" || {
        tap_fail "openssl makes the test CA and certificates" "$(cat "$1/openssl.log")"
        tap_done
        exit 1
    }
    MSEC_CA=$1/ca.crt
}

msec_passwd() {
    local f=$1; shift
    : >"$f"
    chmod 600 "$f"
    while [ $# -ge 2 ]; do
        mosquitto_passwd -b "$f" "$1" "$2" || return 1
        shift 2
    done
}

msec_conf() {
    local src=$1 dst=$2; shift 2
    local args=()
    for e in "$@"; do args+=(-e "$e"); done
    sed "${args[@]}" "$src" >"$dst" || return 1
    # the test owns its files: the broker keeps the test's user (no switch to "mosquitto")
    printf '\n# added by the test\nuser %s\nlog_dest file %s.log\nlog_type all\n' "$(id -un)" "$dst" >>"$dst"
}

msec_start() {
    local conf=$1 port=$2
    mosquitto -c "$conf" >>"$conf.stderr" 2>&1 &
    MSEC_PID=$!
    # our broker's own listening socket, not one that another run's broker holds on this port
    wait_listening "$MSEC_PID" "$port"
}

msec_stop() {
    [ -n "${1:-}" ] || return 0
    kill "$1" 2>/dev/null
    wait "$1" 2>/dev/null
    return 0
}

msec_sub() {
    local file=$1 port=$2 user=$3 pass=$4 id=$5 log=$6; shift 6
    local n0
    # the broker names the client by its id, or by its user name (use_username_as_clientid)
    local pat=" \\($id\\|$user\\) 1 scourwatch/#"
    n0=$(grep -c "$pat" "$log" 2>/dev/null)
    mosquitto_sub -h 127.0.0.1 -p "$port" --cafile "$MSEC_CA" -u "$user" -P "$pass" -i "$id" -c \
        -q 1 -v -t 'scourwatch/#' "$@" >>"$file" 2>>"$file.err" &
    SUB_PID=$!
    # subscribed once the broker logged the SUBSCRIBE of this client (log_type all)
    wait_for bash -c "[ \"\$(grep -c '$pat' '$log')\" -gt ${n0:-0} ]"
}

msec_pub() {
    local port=$1 user=$2 pass=$3; shift 3
    mosquitto_pub -h 127.0.0.1 -p "$port" --cafile "$MSEC_CA" -u "$user" -P "$pass" "$@"
}

msec_windows() {
    $MSEC_PY - "$1" <<'PYEOF'
import json, sys
seen, out = set(), []
for line in open(sys.argv[1], errors="replace"):
    topic, _, payload = line.rstrip("\n").partition(" ")
    if topic.endswith("/window") and payload:
        d = json.loads(payload)
        if d["msg_id"] not in seen:
            seen.add(d["msg_id"])
            out.append(str(d["seq"]))
print(" ".join(out))
PYEOF
}
