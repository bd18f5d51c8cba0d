# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# Helpers for the daemon's integration tests (source after tap.sh).
#   mqtt_start DIR [CONF-LINES]  start a private mosquitto on a free 127.0.0.1 port; sets
#                                MQTT_PORT and MQTT_PID (persistence on, in DIR). A port already
#                                in MQTT_PORT is kept (a restart); otherwise a new one is tried
#                                when the broker could not have the one chosen
#   mqtt_stop                    stop it (waits)
#   mqtt_sub FILE [ARGS]         mosquitto_sub -v on scourwatch/# into FILE (QoS 1, persistent
#                                session, a new client id per call), sets SUB_PID
#   wait_for CMD... (up to 20 s) / free_port
#   replay_sub SUB CONF LOG ERR [ARGS]   mqtt_sub SUB, scourd -c CONF --replay LOG --exit-on-eof
#                                ARGS (stderr into ERR), then sub_stop SUB at its "status
#                                offline"; returns scourd's exit status
#   std_log FILE                 the standard scenario (sim/scenarios/standard.scn, modal, SNR 20)
#                                as a candump log into FILE (bridge-sim's stderr in FILE.err),
#                                and a TAP line that it was written, with the time it took
#   listens PID PORT / wait_listening PID PORT: process PID holds the listening socket on
#                                127.0.0.1:PORT (now / within 20 s, failing at once if PID ends)
# Other test runs may share this machine and its loopback (a second checkout's make check, a
# benchmark): a port that answers is not proof that it is our broker that answers, so every
# broker is checked to own its listening socket before it is used.

# free_port: a random port on 127.0.0.1 where nothing listens, below the kernel's ephemeral range
# (ip_local_port_range): the kernel never gives such a port to an outgoing connection, so a
# broker restarted on it cannot find it taken by some client's socket.
free_port() {
    local lo=10000 hi p
    read -r hi _ </proc/sys/net/ipv4/ip_local_port_range 2>/dev/null || hi=32768
    [ "$hi" -gt $((lo + 1000)) ] 2>/dev/null || { lo=20000 hi=50000; }
    for _ in $(seq 50); do
        p=$((lo + (RANDOM * 32768 + RANDOM) % (hi - lo)))
        if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then echo "$p"; return 0; fi
    done
    return 1
}

listens() { # PID PORT
    ss -Hltnp "sport = :$2" 2>/dev/null | grep -q "pid=$1,"
}

wait_listening() { # PID PORT
    for _ in $(seq 200); do
        listens "$1" "$2" && return 0
        kill -0 "$1" 2>/dev/null || return 1
        sleep 0.1
    done
    return 1
}

wait_for() { # CMD...: poll for up to 20 s
    for _ in $(seq 200); do "$@" >/dev/null 2>&1 && return 0; sleep 0.1; done
    return 1
}

mqtt_start() {
    local dir=$1 keep=${MQTT_PORT:-} try
    shift
    mkdir -p "$dir"
    for try in 1 2 3; do
        [ -n "$keep" ] || MQTT_PORT=$(free_port)
        {
            echo "listener $MQTT_PORT 127.0.0.1"
            echo "allow_anonymous true"
            echo "persistence true"
            echo "persistence_location $dir/"
            echo "autosave_interval 1"
            # started as root, mosquitto would switch to user "mosquitto", which cannot write the
            # persistence file into our 0700 directory (and a restart would then lose the sessions)
            echo "user $(id -un)"
            for l in "$@"; do echo "$l"; done
        } >"$dir/mosquitto.conf"
        mosquitto -c "$dir/mosquitto.conf" >>"$dir/mosquitto.log" 2>&1 &
        MQTT_PID=$!
        wait_listening "$MQTT_PID" "$MQTT_PORT" && return 0
        echo "mqtt_start: mosquitto (try $try) does not listen on 127.0.0.1:$MQTT_PORT:" \
            "$(tail -n 2 "$dir/mosquitto.log" | tr '\n' ' ')" >&2
        mqtt_stop
        [ -z "$keep" ] || return 1 # the port was given: no other will do
    done
    return 1
}

mqtt_stop() {
    [ -n "${MQTT_PID:-}" ] || return 0
    kill "$MQTT_PID" 2>/dev/null
    wait "$MQTT_PID" 2>/dev/null
    MQTT_PID=
}

mqtt_sub() {
    local file=$1; shift
    mosquitto_sub -h 127.0.0.1 -p "$MQTT_PORT" -t 'scourwatch/#' -v -q 1 -c -i "tsub-$$-$RANDOM" "$@" \
        >>"$file" 2>/dev/null &
    SUB_PID=$!
    # subscribed only once a probe published now comes back (a loaded machine may need long)
    local probe=probe-$$-$RANDOM
    for _ in $(seq 100); do
        mosquitto_pub -h 127.0.0.1 -p "$MQTT_PORT" -t scourwatch/_probe/ping -m "$probe" -q 1
        grep -q "$probe" "$file" 2>/dev/null && return 0
        sleep 0.2
    done
    return 1
}

# sub_stop FILE PATTERN: wait (up to 20 s) until FILE has a line matching PATTERN, then stop
# the subscriber started by mqtt_sub.
sub_stop() {
    wait_for grep -q "$2" "$1"
    kill "$SUB_PID" 2>/dev/null
    wait "$SUB_PID" 2>/dev/null
}

# scourd config for the tone logs: 3 segments of 100 s per window, baseline of 2 windows,
# one window tested, alerts (the warning alerts too) raised at once: a short log exercises
# every class. STATE_DIR is
# created (scourd uses a [state] directory only if it exists, as systemd's StateDirectory= would).
tone_conf() { # FILE STATE_DIR [EXTRA LINES in [decision]]
    local f=$1 st=$2; shift 2
    mkdir -p "$st"
    cat >"$f" <<CONF
[analysis]
segments_per_window = 3
[decision]
baseline_windows = 2
current_windows = 1
raise_windows = 1
raise_windows_warning = 1
clear_windows = 1
min_window_segments = 2
$(for l in "$@"; do echo "$l"; done)
[mqtt]
host = 127.0.0.1
port = $MQTT_PORT
bridge_id = test
health_interval_s = 1
[state]
directory = $st
CONF
}

std_log() { # FILE
    local t0
    t0=$(date +%s)
    "$BIN/bridge-sim" run --scenario "$SCOURWATCH_TOP/sim/scenarios/standard.scn" --method modal \
        --snr 20 --candump "$1" 2>"$1.err"
    tap_check "bridge-sim wrote the standard scenario ($(($(date +%s) - t0)) s)" test -s "$1"
}

replay_sub() { # SUB CONF LOG ERR [ARGS]
    local sub=$1 conf=$2 log=$3 err=$4 rc
    shift 4
    mqtt_sub "$sub"
    "$BIN/scourd" -c "$conf" --replay "$log" --exit-on-eof "$@" 2>"$err"
    rc=$?
    sub_stop "$sub" "status offline"
    return $rc
}
