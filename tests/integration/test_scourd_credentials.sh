#!/usr/bin/env bash
# [mqtt] password_file as a systemd credential name (scourd.conf(5)): scourd reads
# $CREDENTIALS_DIRECTORY/NAME, as the units' LoadCredential=mqtt-password:FILE provide it.
#  - with the credential: scourd logs in to a broker that refuses anonymous clients and
#    delivers every window;
#  - without $CREDENTIALS_DIRECTORY: scourd refuses to start and says why;
#  - with the units' fallback credential (SetCredential=mqtt-password:\n, what systemd passes
#    when the password file is missing): refused, "empty";
#  - --check-config accepts a credential name and refuses a relative path.
source "$(dirname "$0")/../lib/tap.sh"
source "$(dirname "$0")/../lib/daemon.sh"
T=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$T"' EXIT
PY=/usr/bin/python3
LIB=$SCOURWATCH_TOP/tests/lib
SCOURD=$BIN/scourd

$PY "$LIB/tonelog.py" "$T/tone.log" 1500 --change-at 900 --f-factor 0.97 --msr-factor 0.9

# the broker: anonymous on one port (the test's subscriber), password only on the other
PW=s3cret-$$
mosquitto_passwd -b -c "$T/passwd" scourd "$PW" >/dev/null 2>&1
P1=$(free_port)
P2=$(free_port)
cat >"$T/mosquitto.conf" <<EOF
per_listener_settings true
user $(id -un)
listener $P1 127.0.0.1
allow_anonymous true
listener $P2 127.0.0.1
allow_anonymous false
password_file $T/passwd
EOF
mosquitto -c "$T/mosquitto.conf" >"$T/mosquitto.log" 2>&1 &
MQTT_PID=$!
wait_for bash -c "exec 3<>/dev/tcp/127.0.0.1/$P2"
MQTT_PORT=$P1

conf() { # FILE STATE_DIR: the tone config, on the password port, with a credential name
    MQTT_PORT=$P2 tone_conf "$1" "$2"
    sed -i "/^bridge_id = test\$/a username = scourd\npassword_file = mqtt-password" "$1"
}
conf "$T/s.conf" "$T/state"
tap_check "--check-config accepts password_file = mqtt-password (a credential name)" \
    bash -c "'$SCOURD' --check-config '$T/s.conf' | grep -qx 'password_file = mqtt-password'"
sed 's|^password_file = .*|password_file = etc/mqtt.password|' "$T/s.conf" >"$T/rel.conf"
out=$("$SCOURD" --check-config "$T/rel.conf" 2>&1)
rc=$?
name="--check-config refuses a relative path (exit $rc)"
if [ $rc -ne 0 ] && grep -q "password_file: 'etc/mqtt.password' is neither an absolute path nor a credential name" <<<"$out"; then
    tap_ok "$name"
else tap_fail "$name" "$out"; fi

mkdir -p "$T/creds"
printf '%s\n' "$PW" >"$T/creds/mqtt-password"
mqtt_sub "$T/sub.txt"
CREDENTIALS_DIRECTORY=$T/creds "$SCOURD" -c "$T/s.conf" --replay "$T/tone.log" --exit-on-eof \
    --drain-timeout 10 2>"$T/log1.txt"
rc=$?
sub_stop "$T/sub.txt" "status offline"
tap_check "with \$CREDENTIALS_DIRECTORY/mqtt-password: logged in, exit 0" \
    bash -c "[ $rc -eq 0 ] && grep -q 'mqtt: connected' '$T/log1.txt'"
tap_check "with the credential: all 5 windows delivered through the password listener" \
    $PY "$LIB/mqtt_check.py" "$T/sub.txt" --windows 5

conf "$T/s2.conf" "$T/state2"
env -u CREDENTIALS_DIRECTORY "$SCOURD" -c "$T/s2.conf" --replay "$T/tone.log" --exit-on-eof \
    2>"$T/log2.txt"
rc=$?
tap_check "without \$CREDENTIALS_DIRECTORY: refused (exit $rc), and the log says why" \
    bash -c "[ $rc -ne 0 ] && grep -q 'password_file = mqtt-password is a credential name, but \$CREDENTIALS_DIRECTORY is not set' '$T/log2.txt'"

mkdir -p "$T/creds-missing"
printf '\n' >"$T/creds-missing/mqtt-password"
CREDENTIALS_DIRECTORY=$T/creds-missing "$SCOURD" -c "$T/s2.conf" --replay "$T/tone.log" \
    --exit-on-eof 2>"$T/log3.txt"
rc=$?
tap_check "the units' fallback credential (a bare newline): refused (exit $rc), 'empty'" \
    bash -c "[ $rc -ne 0 ] && grep -q 'mqtt-password is empty' '$T/log3.txt'"
mqtt_stop
tap_done
