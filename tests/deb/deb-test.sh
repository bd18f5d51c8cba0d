#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
#
# tests/deb/deb-test.sh (make deb-test, after make deb; a stage of .ci/run): the Debian
# packages used as a user would, in a fresh Debian 12 root (tests/deb/deb-root.sh: mmdebstrap
# of bookworm, cached), as root, with the mounts in a namespace of their own:
#  - apt installs the four .deb files with their recommendations (all in the root: no
#    download);
#    /etc/scourd/scourd.conf is a conffile; the units are installed and not enabled;
#  - scourd --check-config on the installed config and on can0.conf copied from it (README);
#  - systemd-analyze verify of the installed units (empty stderr), man scourd, man 5 scourd.conf;
#  - the standard scenario: bridge-sim (the installed scenario) into a candump log, scourd
#    --replay against the packaged mosquitto, read by mosquitto_sub: 22 windows, the scour
#    alert raised and cleared; the window history in the state directory /var/lib/scourd/can0
#    (laid out as systemd's StateDirectory= with DynamicUser= does); scour-analyze plots it;
#  - apt remove keeps the conffile and the state; apt purge removes both, and the root then
#    holds exactly the files it held before the install (logs and caches aside).
# Writes $BUILD/deb/test/windows-amd64.tsv (seq, f_mean, msr_mean, class) for the arm64
# comparison (tests/deb/cross-test.sh). Prints TAP and exits non-zero on a failure.
set -u
top=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${BUILD:-build}
case $BUILD in /*) ;; *) BUILD=$top/$BUILD ;; esac
export SCOURWATCH_TOP=$top BUILD
source "$top/tests/lib/tap.sh"

if [ "${1:-}" != --inside ]; then
    [ "$(id -u)" = 0 ] || { echo "deb-test: needs root (chroot, mounts)"; exit 2; }
    mapfile -t debs < <(ls "$BUILD"/deb/scourwatch*_"$(dpkg --print-architecture)".deb \
        "$BUILD"/deb/scourwatch*_all.deb 2>/dev/null | grep -v -- -dbgsym_)
    [ ${#debs[@]} -eq 4 ] || { echo "deb-test: expected 4 packages in $BUILD/deb (make deb): ${debs[*]}"; exit 2; }
    # the root: the packages' own dependencies and what the test uses, as a user would have
    # (Recommends too: apt installs them by default)
    deps=$(for d in "${debs[@]}"; do dpkg-deb -f "$d" Depends Recommends; done |
        sed 's/^[A-Za-z-]*: //' | tr ',' '\n' |
        sed 's/(.*//; s/|.*//; s/ //g' | grep -v '^scourwatch' | grep -v '^$' | sort -u)
    t0=$(date +%s)
    tarball=$("$top/tests/deb/deb-root.sh" $deps man-db mosquitto mosquitto-clients systemd) ||
        { echo "deb-test: no Debian 12 root"; exit 1; }
    echo "# the Debian 12 root: $tarball ($(($(date +%s) - t0)) s)"
    work=$(mktemp -d /tmp/deb-test.XXXXXX)
    trap 'rm -rf "$work"' EXIT
    mkdir -p "$work/root" "$work/debs"
    tar -xf "$tarball" -C "$work/root" || { echo "deb-test: cannot unpack $tarball"; exit 1; }
    cp "${debs[@]}" "$work/debs/"
    # the mounts (proc, dev, tmpfs) vanish with the namespace, whatever happens
    unshare --mount --propagation private "$0" --inside "$work"
    exit $?
fi

work=$2
R=$work/root
out=$BUILD/deb/test
mkdir -p "$out"
mount -t proc proc "$R/proc"
mount --rbind /dev "$R/dev"
mount -t tmpfs tmpfs "$R/run"
mkdir -p "$R/tmp/debs"
cp "$work"/debs/*.deb "$R/tmp/debs/"
in_root() { chroot "$R" env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin LC_ALL=C.UTF-8 HOME=/root "$@"; }
# every file and link of the root but the volatile ones (logs, caches, dpkg's and apt's own
# records, the mounts)
files() {
    (cd "$R" && find . -xdev \( -path ./proc -o -path ./dev -o -path ./run -o -path ./tmp \
        -o -path ./var/log -o -path ./var/cache -o -path ./var/lib/dpkg -o -path ./var/lib/apt \
        -o -path ./etc/ld.so.cache \) -prune -o -print | sort)
}
files >"$work/before.txt"

pkgs="scourwatch scourwatch-sim scourwatch-analyze scourwatch-doc"
t0=$(date +%s)
apt_install() { # the four packages and nothing else: their dependencies are in the root
    local log
    log=$(in_root apt-get install -y -q \
        $(cd "$R" && ls tmp/debs/*.deb | sed 's|^|/|') 2>&1) || { echo "$log"; return 1; }
    grep -q '^0 upgraded, 4 newly installed, 0 to remove' <<<"$log" || { echo "$log"; return 1; }
}
tap_check "apt installs the four packages, and no other (the dependencies are in the root)" \
    apt_install
echo "# install: $(($(date +%s) - t0)) s"
tap_check "/etc/scourd/scourd.conf is a conffile of scourwatch" \
    sh -c "chroot '$R' dpkg-query -W -f='\${Conffiles}' scourwatch | grep -q '^ /etc/scourd/scourd.conf '"
tap_check "the units are in /lib/systemd/system" \
    test -f "$R/lib/systemd/system/scourd.service" -a -f "$R/lib/systemd/system/scourd@.service"
tap_check "scourd.service is installed disabled (the bridge is not commissioned yet)" \
    sh -c "[ \"\$(chroot '$R' systemctl is-enabled scourd.service 2>&1)\" = disabled ]"
tap_check "the units start the packaged /usr/bin/scourd" \
    grep -q '^ExecStart=/usr/bin/scourd ' "$R/lib/systemd/system/scourd@.service"
tap_check "scourd --check-config /etc/scourd/scourd.conf" \
    in_root scourd --check-config /etc/scourd/scourd.conf
in_root cp /etc/scourd/scourd.conf /etc/scourd/can0.conf
tap_check "scourd --check-config /etc/scourd/can0.conf (copied as the README says)" \
    in_root scourd --check-config /etc/scourd/can0.conf

verify() { # UNIT: systemd-analyze verify in the root, exit 0 and an empty stderr
    local err rc
    err=$(in_root systemd-analyze verify "$1" 2>&1 >/dev/null)
    rc=$?
    [ $rc -eq 0 ] && [ -z "$err" ] && return 0
    printf 'rc=%s\n%s\n' "$rc" "$err"
    return 1
}
tap_check "systemd-analyze verify scourd.service (installed), empty stderr" \
    verify /lib/systemd/system/scourd.service
tap_check "systemd-analyze verify scourd@can0.service (installed), empty stderr" \
    verify scourd@can0.service
man_has() { # SECTION PAGE WORD
    local txt
    txt=$(in_root env MANWIDTH=80 man -P cat "$1" "$2" 2>&1) || { echo "$txt"; return 1; }
    grep -q "$3" <<<"$txt" || { echo "$txt" | head -n 20; return 1; }
}
tap_check "man scourd shows scourd(8)" man_has 8 scourd SYNOPSIS
tap_check "man 5 scourd.conf" man_has 5 scourd.conf '\[mqtt\]'
tap_check "man bridge-sim, man scour-analyze" \
    sh -c "chroot '$R' man -w bridge-sim && chroot '$R' man -w scour-analyze"

# ---- the standard scenario against the packaged mosquitto -----------------------------------
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
printf 'listener %s 127.0.0.1\nallow_anonymous true\npersistence false\n' "$port" \
    >"$R/tmp/mosquitto.conf"
in_root mosquitto -c /tmp/mosquitto.conf >"$work/mosquitto.log" 2>&1 &
mosq=$!
for _ in $(seq 50); do
    in_root mosquitto_pub -h 127.0.0.1 -p "$port" -t probe -n 2>/dev/null && break
    sleep 0.1
done
# the state directory as systemd lays it out for DynamicUser=yes, StateDirectory=scourd/can0
mkdir -p "$R/var/lib/private/scourd/can0"
chmod 700 "$R/var/lib/private" "$R/var/lib/private/scourd/can0"
ln -s private/scourd "$R/var/lib/scourd"
# the broker here is a plain anonymous test broker on loopback, so the shipped [mqtt] account
# of the gateway broker (TLS, user scourd, the credential mqtt-password) is set back to a plain
# connection; test_mqtt_security.sh runs the shipped [mqtt] against the shipped gateway broker
sed -i -e "/^\[mqtt\]/,/^\[/ s/^host = .*/host = 127.0.0.1/" \
    -e "/^\[mqtt\]/,/^\[/ s/^port = .*/port = $port/" \
    -e "/^\[mqtt\]/,/^\[/ s/^username = .*/username =/" \
    -e "/^\[mqtt\]/,/^\[/ s/^password_file = .*/password_file =/" \
    -e "/^\[mqtt\]/,/^\[/ s/^tls = .*/tls = false/" "$R/etc/scourd/can0.conf"
t0=$(date +%s)
tap_check "bridge-sim runs the installed standard scenario into a candump log" \
    in_root bridge-sim run --scenario /usr/share/doc/scourwatch/scenarios/standard.scn \
    --method modal --snr 20 --candump /tmp/std.log
echo "# bridge-sim: $(($(date +%s) - t0)) s"
in_root mosquitto_sub -h 127.0.0.1 -p "$port" -v -q 1 -t 'scourwatch/#' >"$R/tmp/sub.txt" 2>&1 &
sub=$!
sleep 0.5
t0=$(date +%s)
tap_check "scourd --replay --exit-on-eof against the packaged mosquitto exits 0" \
    in_root scourd -c /etc/scourd/can0.conf --replay /tmp/std.log --exit-on-eof \
    --state-dir /var/lib/scourd/can0
echo "# scourd replay: $(($(date +%s) - t0)) s"
for _ in $(seq 50); do grep -q '/status offline' "$R/tmp/sub.txt" && break; sleep 0.1; done
kill "$sub" 2>/dev/null
wait "$sub" 2>/dev/null
cp "$R/tmp/sub.txt" "$out/mqtt-$(dpkg --print-architecture).txt"
tap_check "22 windows, the scour alert raised then cleared, the alerts document at the end" \
    python3 - "$R/tmp/sub.txt" "$out/windows-$(dpkg --print-architecture).tsv" <<'PYEOF'
import json, sys
w, ev, docs = [], [], []
for line in open(sys.argv[1]):
    topic, _, payload = line.rstrip("\n").partition(" ")
    if topic.endswith("/window"):
        try:
            w.append(json.loads(payload))
        except ValueError:
            sys.exit("not JSON on %s: %r" % (topic, payload[:200]))
    elif topic.endswith("/alert") and payload not in ("", "(null)"):  # see README "alerts"
        ev.append(json.loads(payload))
    elif topic.endswith("/alerts"):
        docs.append(json.loads(payload))
assert [x["seq"] for x in w] == list(range(1, 23)), [x["seq"] for x in w]
got = [(e["event"], e["class"]) for e in ev if e["event"] in ("raised", "cleared")]
assert ("raised", "scour") in got and ("cleared", "scour") in got, got
assert got.index(("raised", "scour")) < got.index(("cleared", "scour")), got
assert docs and docs[-1]["type"] == "alerts", docs[-1:]
with open(sys.argv[2], "w") as f:
    for x in w:
        f.write("%d\t%r\t%r\t%s\n" % (x["seq"], x.get("f_mean"), x.get("msr_mean"), x["class"]))
PYEOF
tap_check "the window history is in /var/lib/scourd/can0 (the state directory)" \
    sh -c "ls '$R/var/lib/private/scourd/can0/' | grep -q ."
in_root sh -c 'scour-analyze --candump /tmp/std.log --json >/tmp/windows.jsonl'
tap_check "scour-analyze (packaged) plots the windows as PNG with PLplot's cairo driver" \
    sh -c "chroot '$R' scour-analyze --windows /tmp/windows.jsonl --plot /tmp/m.png &&
        file '$R/tmp/m.png' | grep -q 'PNG image'"
kill "$mosq" 2>/dev/null
wait "$mosq" 2>/dev/null

# ---- remove, purge ---------------------------------------------------------------------------
tap_check "apt remove of the four packages" in_root apt-get remove -y -q $pkgs
tap_check "after remove: no program, the conffile and the state are kept" \
    sh -c "[ ! -e '$R/usr/bin/scourd' ] && [ -f '$R/etc/scourd/scourd.conf' ] &&
        [ -d '$R/var/lib/private/scourd/can0' ]"
# the operator's own file (not the package's: dpkg leaves it, as it should)
rm -f "$R/etc/scourd/can0.conf"
tap_check "apt purge of the four packages" in_root apt-get purge -y -q $pkgs
tap_check "after purge: /etc/scourd and the state directory are gone" \
    sh -c "[ ! -e '$R/etc/scourd' ] && [ ! -e '$R/var/lib/scourd' ] && [ ! -e '$R/var/lib/private/scourd' ]"
files >"$work/after.txt"
tap_check "after purge the root holds exactly the files it held before the install" \
    diff "$work/before.txt" "$work/after.txt"
tap_done
rc=$?
# the closing line .ci/run adds up (the package build's own tests are those of make check)
echo "$((TAP_N - TAP_FAILED)) passed, $TAP_FAILED failed"
exit $rc
