#!/usr/bin/env bash
# make demo: the whole pipeline on its embedded defaults, end to end:
#   bridge-sim (standard scenario: healthy, 2 m scour, warm spell, refilling; SNR 20)
#     -> CAN frames (vcan0 where the kernel has CAN, else a candump pipe into the replay driver)
#     -> scourd (the shipped etc/scourd.conf; only the broker port and the state directory set)
#     -> a private mosquitto on 127.0.0.1
#     -> a real MQTT subscriber printing one line per window and the alerts
# then a PNG plot of f and MSR per window. Everything runs in a temporary directory that is
# removed at the end; the plot and the captured messages stay in $BUILD/demo/.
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
rm -f "$out/messages.txt" "$out/scourwatch-demo.png"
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

# the daemon's configuration: the shipped one, with the broker and the state directory
{
    sed -n '1,/^\[mqtt\]/p' "$top/etc/scourd.conf" | sed '$d'
    printf '[mqtt]\nhost = 127.0.0.1\nport = %s\nbridge_id = demo\n' "$port"
    printf '[state]\ndirectory = %s/state\n' "$tmp"
} >"$tmp/scourd.conf"
mkdir -p "$tmp/state" # scourd does not create a [state] directory
# commissioning: the calibration curve MSR(depth), f(depth) of this bridge's model, so that the
# scour alert carries an estimated depth
"$bin/bridge-sim" calibrate >>"$tmp/scourd.conf" || exit 1
"$bin/scourd" --check-config "$tmp/scourd.conf" >/dev/null || exit 1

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
echo "done in $(($(date +%s) - start)) s"
echo "  plot      $out/scourwatch-demo.png"
echo "  messages  $out/messages.txt (as received by the subscriber)"
