#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# make demo: the whole pipeline on its embedded defaults, end to end, for two scenarios:
#   bridge-sim (standard scenario: healthy, 2 m scour, warm spell, refilling; SNR 20)
#     -> CAN frames (vcan0 where the kernel has CAN, else a candump pipe into the replay driver)
#     -> scourd (the shipped etc/scourd.conf; only the broker port and the state directory set)
#     -> a private mosquitto on 127.0.0.1
#     -> a real MQTT subscriber printing one line per window and the alerts
# then a PNG plot of f and MSR per window; and the weather scenario (three days of weather, a
# flood on day 3: sim/scenarios/weather-flood.scn) through the same pipeline by a candump pipe,
# with a second scourd (bridge_id demo-weather) on the same broker, started first and run while
# the standard scenario is shown (the two share the machine's cores); its 259 windows are shown
# as one line per 6 hours with every alert (format.py --hours), the alerts against the
# scenario's scour at the end, and a second plot with the compensated values and the node
# temperatures. Everything runs in a temporary directory that is removed at the end; the plots
# and the captured messages stay in $BUILD/demo/.
set -u
BUILD=${BUILD:-build}
top=$(cd "$(dirname "$0")/../.." && pwd)
bin=$top/$BUILD/bin
out=$top/$BUILD/demo
PY=/usr/bin/python3
for p in bridge-sim scourd scour-analyze; do
    [ -x "$bin/$p" ] || { echo "demo: $bin/$p is missing: run make first" >&2; exit 1; }
done
tmp=$(mktemp -d)
pids=()
cleanup() {
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
    wait 2>/dev/null
    [ -n "${vcan_made:-}" ] && ip link del dev vcan0 2>/dev/null
    rm -rf "$tmp"
}
trap cleanup EXIT
mkdir -p "$out"
rm -f "$out/messages.txt" "$out/scourwatch-demo.png" "$out/messages-weather.txt" \
    "$out/scourwatch-demo-weather.png"
weather_scn=$top/sim/scenarios/weather-flood.scn
start=$(date +%s)

# a private broker on a free loopback port; started only once it holds the port itself (another
# run's broker may answer on a port ours could not have: then another port)
source "$top/tests/lib/daemon.sh" # free_port, wait_listening
port=
for _ in 1 2 3; do
    p=$(free_port) || break
    printf 'listener %s 127.0.0.1\nallow_anonymous true\n' "$p" >"$tmp/mosquitto.conf"
    mosquitto -c "$tmp/mosquitto.conf" >>"$tmp/mosquitto.log" 2>&1 &
    pids+=($!)
    if wait_listening "$!" "$p"; then port=$p; break; fi
done
[ -n "$port" ] || { echo "demo: mosquitto could not listen: $(tail -n 3 "$tmp/mosquitto.log")" >&2; exit 1; }

# the daemons' configuration: the shipped one, with the broker, the bridge and the state
# directory; commissioning: the calibration curve MSR(depth), f(depth) of this bridge's model,
# so that the scour alert carries an estimated depth
"$bin/bridge-sim" calibrate >"$tmp/calibration.conf" || exit 1
make_conf() { # BRIDGE_ID STATE_DIR > conf
    sed -n '1,/^\[mqtt\]/p' "$top/etc/scourd.conf" | sed '$d'
    printf '[mqtt]\nhost = 127.0.0.1\nport = %s\nbridge_id = %s\n' "$port" "$1"
    printf '[state]\ndirectory = %s\n' "$2"
    cat "$tmp/calibration.conf"
}
make_conf demo "$tmp/state" >"$tmp/scourd.conf"
make_conf demo-weather "$tmp/state-weather" >"$tmp/scourd-weather.conf"
mkdir -p "$tmp/state" "$tmp/state-weather" # scourd does not create a [state] directory
for c in scourd scourd-weather; do
    "$bin/scourd" --check-config "$tmp/$c.conf" >/dev/null || exit 1
done

# the weather scenario, in the background from now on: its own subscriber, then bridge-sim into
# scourd through a pipe (on vcan0 at 500x real time its three days would take 9 minutes), a
# FIFO so that each end is a process of ours to stop. The simulation is cut to what the
# analysis needs, a fifth of the CPU of the full model's (weather-flood.scn states that one):
# 11 s for the three days, measured on the 2-core build machine (their analysis, scour-analyze
# --candump of the same frames, 6 s):
# CAN FD frames of 20 samples (a tenth of the candump lines to write and parse), the modal
# method with equivalent modal loads (statistically the same response, bridge-sim(1)) and 16 of
# its 32 modes (f1, f2 and f3, the modes the analysis and the compensation read, are modes 1-3,
# 1.4-7.7 Hz: bridge-sim modes; the recovery study, sim/README.md, runs on 8). scourd has the
# shipped defaults.
mosquitto_sub -h 127.0.0.1 -p "$port" -t 'scourwatch/demo-weather/#' -v -q 1 \
    >"$out/messages-weather.txt" &
pids+=($!)
sleep 0.3
mkfifo "$tmp/weather.candump" || exit 1
"$bin/scourd" -c "$tmp/scourd-weather.conf" --replay - --exit-on-eof \
    <"$tmp/weather.candump" 2>"$tmp/scourd-weather.log" &
weather=$!
pids+=($weather)
"$bin/bridge-sim" run --scenario "$weather_scn" --method modal --modal-load equivalent \
    --modes 16 --fd 20 --snr 20 --candump - >"$tmp/weather.candump" 2>"$tmp/sim-weather.log" &
weather_sim=$!
pids+=($weather_sim)

echo "scourwatch demo: a two-span integral bridge, 22 windows of 1000 s (about 6 hours)"
echo "  broker  mosquitto on 127.0.0.1:$port, topics scourwatch/demo/{status,window,alert,alerts,health}"
echo "  work    $tmp (removed at the end)"

# the subscriber: what a control room would see
mosquitto_sub -h 127.0.0.1 -p "$port" -t 'scourwatch/demo/#' -v -q 1 >"$out/messages.txt" &
pids+=($!)
sleep 0.3
tail -n +1 -f "$out/messages.txt" | $PY "$top/tests/demo/format.py" &
pids+=($!)

sim=(run --scenario "$top/sim/scenarios/standard.scn" --method modal --snr 20)
vcan_made=
if ip link add dev vcan0 type vcan 2>/dev/null || { modprobe vcan 2>/dev/null &&
    ip link add dev vcan0 type vcan 2>/dev/null; }; then
    vcan_made=1
    ip link set vcan0 up
    echo "  CAN     vcan0 (virtual CAN in this kernel), frames paced at 500x real time"
    echo
    "$bin/scourd" -c "$tmp/scourd.conf" --interface vcan0 2>"$tmp/scourd.log" &
    d=$!
    pids+=($d)
    sleep 0.5
    "$bin/bridge-sim" "${sim[@]}" --can vcan0 --speed 500 2>"$tmp/sim.log"
    for _ in $(seq 100); do grep -q '"seq":22' "$out/messages.txt" && break; sleep 0.2; done
    kill -TERM "$d"
    wait "$d"
    rc=$?
else
    echo "  CAN     this kernel has no CAN: frames go through a candump pipe into the replay driver"
    echo
    "$bin/bridge-sim" "${sim[@]}" --candump - 2>"$tmp/sim.log" |
        "$bin/scourd" -c "$tmp/scourd.conf" --replay - --exit-on-eof 2>"$tmp/scourd.log"
    rc=$?
fi
sleep 1
if [ "$rc" -ne 0 ]; then
    echo "demo: scourd failed (exit $rc); its log:" >&2
    cat "$tmp/scourd.log" >&2
    exit 1
fi
"$bin/scour-analyze" --windows "$out/messages.txt" --plot "$out/scourwatch-demo.png" \
    2>"$tmp/plot.log" || { cat "$tmp/plot.log" >&2; exit 1; }
echo
echo "scourd's log (notice and above):"
grep -E '^scourd: (emerg|alert|crit|err|warning|notice): ' "$tmp/scourd.log" | sed 's/^/  /'
echo
echo "standard scenario done in $(($(date +%s) - start)) s"
echo "  plot      $out/scourwatch-demo.png"
echo "  messages  $out/messages.txt (as received by the subscriber)"

echo
echo "scourwatch demo, second scenario: $(basename "$weather_scn"), three days of weather and a"
echo "flood on day 3 (running since the start; topics scourwatch/demo-weather/...), one line per"
echo "6 hours and every alert raised or cleared:"
echo
wait "$weather_sim"
rc=$?
if [ "$rc" -ne 0 ]; then
    echo "demo: the weather scenario's bridge-sim failed (exit $rc): $(tail -n 3 "$tmp/sim-weather.log")" >&2
    exit 1
fi
wait "$weather"
rc=$?
sleep 1
if [ "$rc" -ne 0 ]; then
    echo "demo: the weather scenario's scourd failed (exit $rc); its log:" >&2
    cat "$tmp/scourd-weather.log" >&2
    exit 1
fi
$PY "$top/tests/demo/format.py" --hours 6 --scenario "$weather_scn" <"$out/messages-weather.txt"
"$bin/scour-analyze" --windows "$out/messages-weather.txt" --plot \
    "$out/scourwatch-demo-weather.png" 2>"$tmp/plot-weather.log" ||
    { cat "$tmp/plot-weather.log" >&2; exit 1; }
echo
echo "scourd's log (notice and above), weather scenario:"
grep -E '^scourd: (emerg|alert|crit|err|warning|notice): ' "$tmp/scourd-weather.log" |
    grep -v -E ': alert [0-9]+ (raised|cleared)' | sed 's/^/  /'
echo
echo "both done in $(($(date +%s) - start)) s"
echo "  plot      $out/scourwatch-demo-weather.png"
echo "  messages  $out/messages-weather.txt (as received by the subscriber)"
