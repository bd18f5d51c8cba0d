#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# [mqtt] password_file as a systemd credential name (scourd.conf(5)): scourd reads
# $CREDENTIALS_DIRECTORY/NAME, as the units' LoadCredential=mqtt-password:FILE provide it.
#  - with the credential: scourd logs in to a broker that refuses anonymous clients and
#    delivers every window;
#  - without $CREDENTIALS_DIRECTORY: scourd refuses to start and says why;
#  - with the units' fallback credential (SetCredential=mqtt-password:\n, what systemd passes
#    when the password file is missing): refused, "empty";
#  - --check-config accepts a credential name and refuses a relative path;
#  - the password file's kind, mode and owner (as ssh checks a key): a file readable or writable
#    by group or others (0666, 0640), owned by another user, missing, or a FIFO is refused, by
#    --check-config and at start, with the file's name; a credential may have group bits (the
#    ACL systemd grants the unit's user shows there), not others'.
source "$(dirname "$0")/../lib/itest.sh"
source "$(dirname "$0")/../lib/daemon.sh"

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
chmod 400 "$T/creds/mqtt-password" # as systemd makes a credential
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

# ---- the password file's kind, mode and owner
pconf() { # FILE STATE_DIR PASSWORD_FILE: an absolute password_file
    MQTT_PORT=$P2 tone_conf "$1" "$2"
    sed -i "/^bridge_id = test\$/a username = scourd\npassword_file = $3" "$1"
}
printf '%s\n' "$PW" >"$T/pw"
pconf "$T/p.conf" "$T/statep" "$T/pw"
for mode in 600 400; do
    chmod $mode "$T/pw"
    tap_check "--check-config accepts a password file of mode $mode" "$SCOURD" --check-config "$T/p.conf"
done
refused() { # NAME PATTERN: --check-config and a start both refuse, and say PATTERN
    local out rc out2 rc2
    out=$("$SCOURD" --check-config "$T/p.conf" 2>&1 >/dev/null); rc=$?
    out2=$(timeout 20 "$SCOURD" -c "$T/p.conf" --replay /dev/null --exit-on-eof --drain-timeout 1 2>&1); rc2=$?
    if [ $rc -eq 78 ] && grep -q "$2" <<<"$out" && [ $rc2 -ne 0 ] && [ $rc2 -ne 124 ] && grep -q "$2" <<<"$out2"; then
        tap_ok "$1: refused by --check-config (exit $rc) and at start (exit $rc2), named"
    else tap_fail "$1: refused by --check-config and at start, named" "check: $rc $out; start: $rc2 $out2"; fi
}
chmod 666 "$T/pw"
refused "password file mode 0666" "password file $T/pw is accessible by group or others (mode 0666)"
chmod 640 "$T/pw"
refused "password file mode 0640" "password file $T/pw is accessible by group or others (mode 0640)"
chmod 600 "$T/pw"
if [ "$(id -u)" = 0 ]; then
    chown 65534 "$T/pw"
    refused "password file owned by another user (uid 65534)" "password file $T/pw belongs to uid 65534"
    chown 0 "$T/pw"
else
    tap_skip "password file owned by another user" "not root: cannot chown"
fi
pconf "$T/p.conf" "$T/statep" "$T/missing.pw"
refused "a missing password file" "password file $T/missing.pw: No such file or directory"
mkfifo "$T/pw.fifo"
pconf "$T/p.conf" "$T/statep" "$T/pw.fifo"
refused "a FIFO as password file (no hang)" "password file $T/pw.fifo is not a regular file"
# a credential: group bits allowed (systemd's ACL for the unit's user), others' refused
chmod 440 "$T/creds/mqtt-password"
tap_check "a credential of mode 0440 (an ACL's mask): --check-config accepts it" \
    env CREDENTIALS_DIRECTORY="$T/creds" "$SCOURD" --check-config "$T/s.conf"
chmod 444 "$T/creds/mqtt-password"
out=$(CREDENTIALS_DIRECTORY=$T/creds "$SCOURD" --check-config "$T/s.conf" 2>&1 >/dev/null); rc=$?
if [ $rc -eq 78 ] && grep -q "password file $T/creds/mqtt-password is accessible by others (mode 0444)" <<<"$out"; then
    tap_ok "a credential readable by others (0444): refused, named"
else tap_fail "a credential readable by others (0444): refused, named" "rc=$rc $out"; fi
mqtt_stop
tap_done
