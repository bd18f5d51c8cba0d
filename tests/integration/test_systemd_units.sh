#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# systemd/scourd.service and systemd/scourd@.service:
#  - `systemd-analyze verify` passes with EMPTY output on stderr (any warning fails);
#  - the same check reports a deliberately broken copy (so this check can fail);
#  - `systemd-analyze security --offline=true` exposure is at most 2.0 (measured 1.3 when
#    written; a regression of the hardening fails here) and is printed;
#  - the directives DESIGN.md requires are present, and Documentation= names the man pages,
#    LoadCredential= the MQTT password file with its SetCredential= fallback;
#  - no restart on scourd's usage and configuration errors (RestartPreventExitStatus=64 78,
#    EX_USAGE and EX_CONFIG: test_scourd_outage.sh checks that scourd exits so), and a finite
#    start limit (StartLimitIntervalSec= not 0, StartLimitBurst= set) instead of restarting a
#    failing start for ever.
#
# Why a stub binary: verify checks that ExecStart='s program exists and is executable, and the
# units name the installed path /usr/local/bin/scourd, which a build machine need not have.
# The copies verified here differ from the shipped files in that path only, replaced by a stub
# script in a temporary directory; the test checks that the ExecStart= line is the only
# difference, so what is verified is what is shipped. The real binary is built and run by the
# daemon's own tests (tests/integration/test_scourd*.sh), not here.
source "$(dirname "$0")/../lib/tap.sh"

units=$SCOURWATCH_TOP/systemd
if ! command -v systemd-analyze >/dev/null 2>&1; then
    tap_fail "systemd-analyze is available" "install the systemd package (in DEB_PACKAGES)"
    tap_done
    exit
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/bin" "$tmp/units" "$tmp/broken"
printf '#!/bin/sh\nexit 0\n' >"$tmp/bin/scourd"
chmod +x "$tmp/bin/scourd"

for u in scourd.service scourd@.service; do
    if [ ! -f "$units/$u" ]; then
        tap_fail "$u exists"
        continue
    fi
    sed "s|^ExecStart=/usr/local/bin/scourd |ExecStart=$tmp/bin/scourd |" "$units/$u" \
        >"$tmp/units/$u"
    # Exactly one line differs, and it is ExecStart=.
    changed=$(diff "$units/$u" "$tmp/units/$u" | grep -c '^<')
    if [ "$changed" = 1 ] && diff "$units/$u" "$tmp/units/$u" | grep -q '^< ExecStart='; then
        tap_ok "$u: verified copy differs from the shipped unit in ExecStart= only"
    else
        tap_fail "$u: verified copy differs from the shipped unit in ExecStart= only" \
            "$(diff "$units/$u" "$tmp/units/$u")"
    fi
done

# verify runs man(1) for every man: page of Documentation=; the pages are the source tree's
# (an uninstalled build machine has none), in a man tree of their own.
mkdir -p "$tmp/man/man5" "$tmp/man/man8"
cp "$SCOURWATCH_TOP/daemon/scourd/scourd.8" "$tmp/man/man8/"
cp "$SCOURWATCH_TOP/daemon/scourd/scourd.conf.5" "$tmp/man/man5/"
verify() { # UNIT-PATH: passes when verify exits 0 and prints nothing on stderr
    local err rc
    err=$(MANPATH=$tmp/man systemd-analyze verify "$1" 2>&1 >/dev/null)
    rc=$?
    if [ $rc -eq 0 ] && [ -z "$err" ]; then return 0; fi
    printf 'rc=%s\n%s\n' "$rc" "$err"
    return 1
}

tap_check "scourd.service: systemd-analyze verify, empty stderr" verify "$tmp/units/scourd.service"
# The template is verified through an instance; verify finds scourd@.service beside it.
tap_check "scourd@can0.service: systemd-analyze verify, empty stderr" \
    verify "$tmp/units/scourd@can0.service"

# The check must be able to fail: an unknown key and a missing binary are both reported.
cp "$tmp/units/scourd@.service" "$tmp/broken/scourd@.service"
echo "NoSuchKey=1" >>"$tmp/broken/scourd@.service"
sed "s|^ExecStart=[^ ]*|ExecStart=$tmp/nonexistent/scourd|" "$tmp/units/scourd.service" \
    >"$tmp/broken/scourd.service"
if verify "$tmp/broken/scourd@can0.service" >/dev/null; then
    tap_fail "verify reports an unknown key in the template"
else
    tap_ok "verify reports an unknown key in the template"
fi
if verify "$tmp/broken/scourd.service" >/dev/null; then
    tap_fail "verify reports a missing ExecStart binary"
else
    tap_ok "verify reports a missing ExecStart binary"
fi

for u in scourd.service scourd@can0.service; do
    out=$(systemd-analyze security --offline=true "$tmp/units/$u" 2>&1)
    score=$(printf '%s\n' "$out" | sed -n 's/.*exposure level for [^:]*: \([0-9.]*\).*/\1/p')
    if [ -z "$score" ]; then
        tap_fail "$u: security exposure measured" "$out"
        continue
    fi
    echo "# $u: systemd-analyze security --offline=true exposure $score"
    if awk -v s="$score" 'BEGIN { exit !(s <= 2.0) }'; then
        tap_ok "$u: exposure $score <= 2.0"
    else
        tap_fail "$u: exposure $score <= 2.0" "$(printf '%s\n' "$out" | grep '✗')"
    fi
done

# Directives required by DESIGN.md "Daemon runtime" (exact lines).
required=(
    'Type=notify'
    'Restart=on-failure'
    'ExecReload=/bin/kill -HUP $MAINPID'
    'DynamicUser=yes'
    'ProtectSystem=strict'
    'ProtectHome=yes'
    'PrivateTmp=yes'
    'NoNewPrivileges=yes'
    'RestrictAddressFamilies=AF_CAN AF_NETLINK AF_UNIX AF_INET AF_INET6'
    'CapabilityBoundingSet='
    'SystemCallFilter=@system-service'
    'MemoryDenyWriteExecute=yes'
    'LockPersonality=yes'
    'ProtectKernelTunables=yes'
    'ProtectKernelModules=yes'
    'ProtectControlGroups=yes'
    'RestrictNamespaces=yes'
    'RestrictRealtime=yes'
    'Documentation=man:scourd(8) man:scourd.conf(5)'
    'SetCredential=mqtt-password:\n'
)
for u in scourd.service scourd@.service; do
    missing=()
    for line in "${required[@]}"; do
        grep -qxF -- "$line" "$units/$u" || missing+=("$line")
    done
    grep -qE '^WatchdogSec=[1-9]' "$units/$u" || missing+=("WatchdogSec=<n>")
    grep -qE '^StateDirectory=scourd' "$units/$u" || missing+=("StateDirectory=scourd...")
    grep -qE '^LoadCredential=mqtt-password:/etc/scourd/[^ ]+$' "$units/$u" ||
        missing+=("LoadCredential=mqtt-password:/etc/scourd/...")
    if grep -qE '^PrivateNetwork=(yes|true|1)' "$units/$u"; then
        missing+=("no PrivateNetwork (CAN lives in the host namespace)")
    fi
    if [ ${#missing[@]} -eq 0 ]; then
        tap_ok "$u: required directives present"
    else
        tap_fail "$u: required directives present" "$(printf 'missing: %s\n' "${missing[@]}")"
    fi
done
start_limit() { # UNIT: RestartPreventExitStatus=64 78 and a finite start limit in [Unit]
    local u=$1 unit
    grep -qxE 'RestartPreventExitStatus=(64 78|78 64)' "$u" ||
        { echo "no RestartPreventExitStatus=64 78"; return 1; }
    unit=$(sed -n '/^\[Unit\]/,/^\[/p' "$u")
    grep -qxE 'StartLimitIntervalSec=[1-9][0-9]*(s|min|h)?' <<<"$unit" ||
        { echo "no finite StartLimitIntervalSec= in [Unit]: $(grep StartLimitIntervalSec "$u")"; return 1; }
    grep -qxE 'StartLimitBurst=[1-9][0-9]*' <<<"$unit" || { echo "no StartLimitBurst= in [Unit]"; return 1; }
}
for u in scourd.service scourd@.service; do
    tap_check "$u: no restart on exit 64/78, finite start limit" start_limit "$units/$u"
done
tap_check "scourd@.service: per-instance state directory and interface" \
    bash -c "grep -qxF 'StateDirectory=scourd/%i' '$units/scourd@.service' &&
             grep -qE '^ExecStart=.* --interface %i( |\$)' '$units/scourd@.service'"

tap_done
