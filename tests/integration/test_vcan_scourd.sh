#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# test_vcan_scourd: scourd's SocketCAN path for real, on a vcan0 (the host's, or a qemu guest's:
# tests/vcan/vcan-run.sh), with a mosquitto inside. One run of tests/vcan/scourd-live.sh there;
# everything that can be computed outside runs here on the host (12x faster than the guest).
#   0. bridge-sim --can vcan0: candump -L in the guest records exactly the frames that
#      bridge-sim --candump writes here for the same options.
#   1. scenario (healthy 600 s, 2 m scour, 630 s; bridge-sim modal, SNR 20, seed 7) simulated
#      here, played by canplayer at 20x real time onto vcan0 into scourd (3 segments of 100 s per
#      window, baseline of 2 windows, k-sigma test): windows baseline, baseline, scour, scour,
#      once each, in order; alerts raised:scour then updated:scour (Table 8: f and MSR both
#      down). bridge-sim's live path in the guest is ~20x real time at most (modal step + one
#      write(2) per frame under TCG: 3-4k frames/s), too slow for the whole scenario; it is
#      exercised by 0.
#   2. candump -L vcan0 recorded during 1 (no frame missing, none dropped), replayed by canplayer
#      into a fresh scourd: the same windows (seq, class, f_mean, f_std, msr_mean, msr_std,
#      n_segments) as scourd --replay of that log here. Identical to the 10 significant digits the
#      daemon prints; the samples and their indices are the same, so the arithmetic is too.
#   3. speed ladder (canplayer of consecutive slices of the log, timestamps compressed 10x, 50x,
#      200x, 1000x, then unpaced): per step frames + drops == frames sent (nothing lost silently);
#      the highest multiple without a drop and the frames/s are reported; with rcvbuf_bytes = 4096
#      the drop counter must move, still frames + drops == sent. On the host: scourd --replay of a
#      long log at --speed 0, frames/s.
#   4. a known tone fed by tests/vcan/feeder.py (20x real time) while vcan0 goes down and up (in
#      window 3) and is deleted and re-created (in window 4): scourd logs both, can_state is "up"
#      again (down/up keeps the socket; a deletion re-opens it), link_losses and reopens count
#      them, every node counts >= 2 gaps covering at least
#      the frames the feeder could not send, the broken segments are invalid ("missing_samples",
#      no verdict from them), windows 5-6 are whole and equal the replay of the same tone here.
#   5. error frames (bus-off x3, controller x2, protocol, ack, bus-off|controller) written to vcan0:
#      the kernel delivers each to an error-mask socket; health can_errors 4/3/1/1.
# The path taken (host vcan0 or qemu guest) is printed. A harness failure fails every check.
source "$(dirname "$0")/../lib/tap.sh"
source "$(dirname "$0")/../lib/daemon.sh"
PY=/usr/bin/python3
LIB=$SCOURWATCH_TOP/tests/lib
VC=$SCOURWATCH_TOP/tests/vcan
T=$(mktemp -d /tmp/test_vcan_scourd.XXXXXX)
# SCOURWATCH_VCAN_KEEP=1 keeps the directory (printed) for a look afterwards
if [ "${SCOURWATCH_VCAN_KEEP:-0}" = 1 ]; then
    echo "# keeping $T"
    trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null' EXIT
else
    trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$T"' EXIT
fi
out=$T/out
mkdir -p "$out"
cd "$SCOURWATCH_TOP" || exit 2
echo "$BIN" >"$out/bin"

# ---- host side: inputs and references ----------------------------------------------------------
# the broker of scourd-live.sh: any port is free in the guest; on the host path it must be free here
MQTT_PORT=$(free_port)
echo "$MQTT_PORT" >"$out/port"
conf() { # NAME STATE [extra lines appended]; scourd-live.sh runs it with a --state-dir of its own
    local n=$1 st=$2
    shift 2
    tone_conf "$out/$n.conf" "$st" "test = ksigma"
    printf '[can]\ninterface = vcan0\n' >>"$out/$n.conf"
    for l in "$@"; do echo "$l" >>"$out/$n.conf"; done
}
# state directories under $T: in the guest that is its own tmpfs (only $T/out is the host's), on
# the host path this run's own directory, never a path another run could share
conf a "$T/st-a"
conf b "$T/st-b"
conf c "$T/st-c"
conf c2 "$T/st-c2" "rcvbuf_bytes = 4096"
conf d "$T/st-d" "reopen_s = 0.2" "[analysis]" "segment_s = 20" "welch_nperseg = 1024"
for n in a c2 d; do
    tap_check "config $n.conf is valid" "$BIN/scourd" --check-config "$out/$n.conf"
done
printf 'seed 7\nload ambient\nhealthy 600 s\nscour 2.0\nrun 630 s\n' >"$T/scour.scn"
"$BIN/bridge-sim" run --scenario "$T/scour.scn" --method modal --snr 20 --candump "$out/h.log" \
    2>"$T/sim.txt"
echo "--duration 30 --method modal --seed 3 --snr 20" >"$out/bs.args" # the guest adds --speed 10
read -r -a bsargs <"$out/bs.args"
"$BIN/bridge-sim" run "${bsargs[@]}" --candump "$T/bs-host.log" 2>/dev/null
# speed ladder: consecutive slices of h.log, timestamps compressed by the factor
$PY - "$out" <<'EOF'
import sys
out = sys.argv[1]
lines = open(out + "/h.log").read().splitlines()
def write_compressed(path, part, k):  # candump lines, timestamps compressed k times (0: as is)
    t0 = float(part[0].split()[0][1:-1])
    with open(path, "w") as f:
        for l in part:
            ts, rest = l.split(" ", 1)
            t = float(ts[1:-1])
            f.write("(%.6f) %s\n" % (t0 + (t - t0) / k if k else t, rest))
# parts 1 and 2 play the scenario at 20x real time (3060 frames/s): no drop is the daemon's
# guarantee there; what it does unpaced is measured by the ladder, not asserted (a 2-core
# machine under TCG and a sanitizer build drops a few frames unpaced, 14 of 188190 seen once)
write_compressed(out + "/h20.log", lines, 20)
steps = [("10x", 10, 3000), ("50x", 50, 8000), ("200x", 200, 15000), ("1000x", 1000, 15000),
         ("max", 0, 15000)]
pos = 0
with open(out + "/ladder.txt", "w") as lad:
    for name, k, n in steps:
        part = lines[pos:pos + n]
        pos += n
        fn = "c%s.log" % name
        write_compressed(out + "/" + fn, part[:-1], k)
        # the slice's last frame goes alone, a moment later: the kernel stamps the socket's drop
        # count on each frame it queues (SO_RXQ_OVFL), so this one carries every drop before it
        with open(out + "/p" + fn, "w") as f:
            f.write(part[-1] + "\n")
        lad.write("%s %s p%s %s\n" % (name, fn, fn, "-t -g 0" if k == 0 else ""))
EOF
# outage: a known tone (tests/lib/tonelog.py), 20 s segments, windows of 60 s
$PY "$LIB/tonelog.py" "$T/tone.log" 380
$PY "$VC/feeder.py" pack "$T/tone.log" "$out/tone.bin" >/dev/null
cat >"$out/outage.txt" <<'EOF'
143 ip link set vcan0 down
146 ip link set vcan0 up
203 ip link del vcan0
206 ip link add dev vcan0 mtu 16 type vcan
206 ip link set vcan0 up
EOF
# host references: the replay driver on the same inputs
ref() { # CONF LOG NAME: history of scourd --replay LOG into $T/ref-NAME.jsonl
    local c=$T/ref-$3.conf
    # port 1: nothing listens there, so nothing reaches any broker on this host
    sed -e "s|^directory = .*|directory = $T/ref-$3|" -e "s|^port = .*|port = 1|" "$1" >"$c"
    mkdir -p "$T/ref-$3"
    "$BIN/scourd" -c "$c" --replay "$2" --exit-on-eof --drain-timeout 0 2>"$T/ref-$3.log"
    cp "$T/ref-$3/history.jsonl" "$T/ref-$3.jsonl" 2>/dev/null
}
ref "$out/a.conf" "$out/h.log" h
ref "$out/d.conf" "$T/tone.log" tone
# host throughput of the replay driver: a long log at --speed 0
"$BIN/bridge-sim" run --duration 6000 --method modal --seed 11 --candump "$T/long.log" 2>/dev/null
nlong=$(wc -l <"$T/long.log")
s=$EPOCHREALTIME
ref "$out/a.conf" "$T/long.log" long
e=$EPOCHREALTIME
host_ms=$(((${e/./} - ${s/./}) / 1000))
host_got=$(sed -n 's/.*end of input after [0-9]* lines, \([0-9]*\) frames.*/\1/p' "$T/ref-long.log")

# ---- the guest (or host vcan0) run -------------------------------------------------------------
t0=$SECONDS
VCAN_OUT=$out VCAN_TIMEOUT=420 "$VC/vcan-run.sh" -- bash "$VC/scourd-live.sh" "$out" \
    >"$T/stdout" 2>"$T/stderr"
rc=$?
echo "# vcan run: status $rc in $((SECONDS - t0)) s"
path=$(grep -m1 -E '^vcan-run: (host vcan0|qemu guest, kernel [^ ]+)' "$T/stderr")
if [ -n "$path" ]; then
    echo "# path taken: ${path#vcan-run: }"
    tap_ok "vcan-run says which path it took"
else
    tap_fail "vcan-run says which path it took" "$(tail -n 20 "$T/stderr")"
fi
if [ "$rc" -eq 0 ]; then
    tap_ok "scourd-live.sh ran through vcan-run (status 0)"
else
    tap_fail "scourd-live.sh ran through vcan-run (status $rc; 124 timeout, 125 harness)" \
        "$(tail -n 40 "$T/stderr"; tail -n 20 "$out/log" 2>/dev/null)"
fi
sed 's/^/# guest times (ms, status): /' "$out/times.txt" 2>/dev/null
ref "$out/b.conf" "$out/rec.log" rec

# ---- judging ------------------------------------------------------------------------------------
$PY - "$out" "$T" "$host_ms" "$nlong" "${host_got:-0}" >"$T/judge.txt" 2>&1 <<'EOF'
import json, sys
out, T, host_ms, nlong, host_got = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
res = []
def check(name, ok, detail=""):
    res.append(("PASS" if ok else "FAIL", name, str(detail).replace("\n", " | ")))
def note(s):
    res.append(("NOTE", s, ""))
def rd(p, default=None):
    try:
        return open(p).read()
    except OSError:
        return default
def frames(p):  # id#data of a candump log, in order; DROPCOUNT lines counted apart
    fr, drops = [], 0
    for l in (rd(p, "") or "").splitlines():
        if l.startswith("("):
            fr.append(l.split()[2])
        elif "DROPCOUNT" in l:
            drops += 1
    return fr, drops
def sub(name):  # windows (dedup by msg_id), alerts, health messages from NAME.sub
    w, a, h, seen = [], [], [], set()
    for l in (rd("%s/%s.sub" % (out, name), "") or "").splitlines():
        if " " not in l:
            continue
        topic, payload = l.split(" ", 1)
        kind = topic.rsplit("/", 1)[-1]
        if "/cmd/" in topic or not payload.startswith("{"):
            continue
        d = json.loads(payload)
        if kind == "health":
            h.append(d)
        elif kind in ("window", "alert") and d["msg_id"] not in seen:
            seen.add(d["msg_id"])
            (w if kind == "window" else a).append(d)
    return w, a, h
def hist(p):
    return [json.loads(l) for l in (rd(p, "") or "").splitlines() if l.strip()]
KEYS = ("seq", "class", "f_mean", "f_std", "msr_mean", "msr_std", "n_segments")
def key(ws):
    return [tuple(x.get(k) for k in KEYS) for x in ws if x.get("complete")]
def health(name):
    try:
        return json.loads(rd("%s/%s.health" % (out, name), "") or "null")
    except ValueError:
        return None

# 0. bridge-sim --can
bs, bsd = frames(out + "/bs.log")
host_bs, _ = frames(T + "/bs-host.log")
try:
    bj = json.loads(rd(out + "/bs.json", "") or "null") or {}
except ValueError:
    bj = {}
nbs = bj.get("frames_sample", -1) + bj.get("frames_status", 0)
check("bridge-sim --can vcan0: candump saw exactly the frames bridge-sim --candump writes "
      "(%d frames, %d in its JSON)" % (len(bs), nbs),
      bs == host_bs and len(bs) == nbs and nbs > 0 and bsd == 0,
      "guest %d frames, host %d, first difference at %s, DROPCOUNT lines %d" % (
          len(bs), len(host_bs), next((i for i, (x, y) in enumerate(zip(bs, host_bs)) if x != y), "-"), bsd))
note("bridge-sim --can %s: %.2f s wall for %d frames" % (" ".join(rd(out + "/bs.args", "").split()),
                                                         bj.get("wall_s", -1), nbs))

# 1. scenario through vcan0
h, _ = frames(out + "/h.log")
wa, aa, ha = sub("a")
cls = [x["class"] for x in wa]
ev = ["%s:%s" % (x["event"], x["class"]) for x in aa]
check("live: 4 windows, seq 1..4 in order", [x["seq"] for x in wa] == [1, 2, 3, 4], [x["seq"] for x in wa])
check("live: classes baseline, baseline, scour, scour", cls == ["baseline", "baseline", "scour", "scour"], cls)
check("live: alerts raised:scour, updated:scour", ev == ["raised:scour", "updated:scour"], ev)
ref_h = hist(T + "/ref-h.jsonl")
check("live windows equal scourd --replay of the same log on the host (%s)" % ",".join(KEYS),
      key(wa) == key(ref_h) and len(key(wa)) == 4, "live %s\nreplay %s" % (key(wa), key(ref_h)))
hA = health("a") or {}
ia = hA.get("input", {})
check("live: every frame received (%d), no drop" % len(h),
      ia.get("frames") == len(h) and ia.get("drops") == 0, ia)
rc, rcd = frames(out + "/rec.log")
check("candump -L recorded all %d frames, in order, none dropped" % len(h), rc == h and rcd == 0,
      "recorded %d, DROPCOUNT lines %d" % (len(rc), rcd))
check("scourd exited 0 on SIGTERM (live)", (rd(out + "/a.rc", "") or "").strip() == "0", rd(out + "/a.rc"))

# 2. recorded log: canplayer vs replay driver
wb, _, _ = sub("b")
ref_r = hist(T + "/ref-rec.jsonl")
check("canplayer of the recorded log: the same windows as scourd --replay of it on the host",
      key(wb) == key(ref_r) and len(key(wb)) == 4, "canplayer %s\nreplay %s" % (key(wb), key(ref_r)))
ib = (health("b") or {}).get("input", {})
check("canplayer of the recorded log: all %d frames received, no drop" % len(rc),
      ib.get("frames") == len(rc) and ib.get("drops") == 0, ib)

# 3. ladder
steps = []
for l in (rd(out + "/ladder.out", "") or "").splitlines():
    name, n, ms, prc, cum, hj = l.split(" ", 5)
    try:
        hh = json.loads(hj)
    except ValueError:
        hh = {}
    steps.append((name, int(n), int(ms), int(prc), int(cum), hh.get("input", {})))
prev_drops, best, rate_best = 0, None, 0
for name, n, ms, prc, cum, i in steps:
    fr, dr = i.get("frames", -1), i.get("drops", -1)
    rate = n / (ms / 1000.0) if ms > 0 else 0
    if name == "tiny":
        check("rcvbuf_bytes = 4096, unpaced: the drop counter moves (%d of %d), frames + drops == sent"
              % (dr, n), dr > 0 and fr + dr == n and prc == 0, i)
        note("tiny rcvbuf: %d frames sent at %.0f frames/s, %d received, %d dropped" % (n, rate, fr, dr))
        continue
    check("ladder %s: frames + drops == frames sent (%d)" % (name, cum), fr + dr == cum and prc == 0, i)
    step_drops = dr - prev_drops
    prev_drops = dr
    note("ladder %s: %d frames in %.3f s = %.0f frames/s (%.1fx real time at 153 frames/s), "
         "%d dropped" % (name, n, ms / 1000.0, rate, rate / 153.0, step_drops))
    if step_drops == 0 and prev_drops == 0:
        best, rate_best = name, max(rate_best, rate)
note("highest multiple without a drop (default rcvbuf): %s; best rate without drops %.0f frames/s"
     % (best, rate_best))
check("ladder ran all five steps and the tiny-rcvbuf run", len(steps) == 6, [s[0] for s in steps])
note("host: scourd --replay of %d frames at --speed 0 in %.3f s = %.0f frames/s (%d read)"
     % (nlong, host_ms / 1000.0, nlong / (host_ms / 1000.0) if host_ms else 0, host_got))
check("host replay read every frame of the long log", host_got == nlong, "%d of %d" % (host_got, nlong))

# 4. outage
fj = json.loads(rd(out + "/feeder.json", "") or "{}")
wd, _, _ = sub("d")
hd = health("d") or {}
idd = hd.get("input", {})
dlog = rd(out + "/d.scourd", "") or ""
note("feeder: %s" % json.dumps({k: fj.get(k) for k in ("frames", "sent", "lost_down", "lost_gone",
                                                        "rebinds", "wall_s", "frames_per_s", "lost_ids")}))
note("feeder events (log s, wall s, command, status): %s" % fj.get("events"))
evok = [e[3] for e in fj.get("events", [])] == [0] * 5
check("feeder: all five interface commands ran (status 0)", evok, fj.get("events"))
check("feeder: frames lost while down (%s) and while gone (%s), re-bound after re-creation"
      % (fj.get("lost_down"), fj.get("lost_gone")),
      fj.get("lost_down", 0) > 0 and fj.get("lost_gone", 0) > 0 and fj.get("rebinds", 0) >= 1, fj)
check("outage: scourd logged both outages and both recoveries",
      "can: interface vcan0 is down" in dlog and "can: interface vcan0 is up again" in dlog
      and "can: interface vcan0 is gone" in dlog and "can: listening on vcan0 again" in dlog,
      dlog[-800:])
ndown = dlog.count("can: interface vcan0 is down")
nup = dlog.count("can: interface vcan0 is up again")
ngone = dlog.count("can: interface vcan0 is gone")
nre = dlog.count("listening on vcan0 again")
# down/up keeps the bound socket (no re-open: its queue survives); only the deletion re-opens.
# A deletion reports ENETDOWN first (the interface goes down, then away), then ENODEV.
check("outage: can_state back to up; every loss logged (down %d, gone %d) and counted (%s), "
      "one re-open after the deletion" % (ndown, ngone, idd.get("link_losses")),
      hd.get("can_state") == "up" and idd.get("link_losses") == ndown + ngone
      and ndown >= 1 and nup >= 1 and ngone == nre == idd.get("reopens") == 1,
      "can_state %s, input %s, logged down %d, up %d, gone %d, re-open %d"
      % (hd.get("can_state"), idd, ndown, nup, ngone, nre))
nodes = hd.get("nodes", [])
lost = fj.get("lost_ids", {})
gapok = len(nodes) == 3
for nd in nodes:
    want = 2 * lost.get("%03X" % (0x180 + nd["node"]), 0)
    gapok = gapok and nd["gaps"] >= 2 and nd["gap_samples"] >= want and nd["reboots"] == 0
note("outage: node gaps %s" % [(nd["node"], nd["gaps"], nd["gap_samples"]) for nd in nodes])
check("outage: every node counts >= 2 gaps, at least the samples the feeder lost, no reboot",
      gapok, nodes)
check("outage: 6 windows, in order", [x["seq"] for x in wd] == [1, 2, 3, 4, 5, 6], [x["seq"] for x in wd])
def segs(x):
    return [(s["pos"], s["valid"], s["reason"], s["valid_fraction"]) for s in x.get("segments", [])]
broken_ok = len(wd) >= 4
for x in wd[2:4]:
    ss = segs(x)
    bad = [s for s in ss if not s[1]]
    # the outage falls into segment 1 (143-146 s, 203-206 s); it may spill into segment 2, never 0.
    # 3 s of a 20 s segment: more than the default interpolation bridges, so the segment is
    # either left out for its missing samples or analysed without the Welch blocks the gap
    # touches, too few of which remain (too_few_valid)
    broken_ok = broken_ok and bool(bad) and \
        all(s[2] in ("missing_samples", "too_few_valid") for s in bad) \
        and not ss[1][1] and ss[0][1] and x["n_segments"] == 3 - len(bad) \
        and all(s[3] == 1.0 for s in ss if s[1]) \
        and (x["class"] == "invalid" or x["n_segments"] >= 2)
note("outage windows 3, 4: %s" % [(x["seq"], x["class"], x["n_segments"], segs(x)) for x in wd[2:4]])
check("outage: windows 3 and 4 have the broken segment invalid (missing samples, no verdict "
      "from it), the rest whole", broken_ok, [(x["seq"], x["class"], segs(x)) for x in wd[2:4]])
ref_t = hist(T + "/ref-tone.jsonl")
kk = lambda ws: [(x["seq"], x["f_mean"], x["msr_mean"], x["n_segments"]) for x in ws]
check("outage: windows 1, 2, 5, 6 whole and equal to the replay of the same tone on the host",
      len(wd) == 6 and len(ref_t) >= 6 and kk(wd[:2] + wd[4:6]) == kk(ref_t[:2] + ref_t[4:6])
      and all(x["n_segments"] == 3 for x in wd[:2] + wd[4:6]),
      "live %s\nreplay %s" % (kk(wd), kk(ref_t)))
check("outage: scourd alive to the end, exit 0 on SIGTERM", (rd(out + "/d.rc", "") or "").strip() == "0",
      rd(out + "/d.rc"))

# 5. error frames
ef = (rd(out + "/errframes.txt", "") or "").splitlines()
check("the kernel delivers all 8 error frames to an error-mask socket",
      len(ef) == 8 and all(l.split()[1] == l.split()[3] for l in ef), ef)
ce = hd.get("can_errors", {})
check("health can_errors: busoff 4, controller 3, protocol 1, other 1; input.error_frames 8",
      ce == {"busoff": 4, "controller": 3, "protocol": 1, "other": 1} and idd.get("error_frames") == 8,
      "can_errors %s, input %s" % (ce, idd))
for r in res:
    print("\t".join(r))
EOF
while IFS=$'\t' read -r kind name detail; do
    case $kind in
    PASS) tap_ok "$name" ;;
    FAIL) tap_fail "$name" "$detail" ;;
    NOTE) echo "# $name" ;;
    *) tap_fail "judge: $kind $name" "$detail" ;;
    esac
done <"$T/judge.txt"
[ -s "$T/judge.txt" ] || tap_fail "judge ran" ""
tap_done
