#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""Writes a candump log of protocol v1 frames (classic CAN) carrying a known tone, for the
daemon's tests: an independent generator (it shares no code with the project's encoder).

S1, S2, S3 carry a sinusoid of frequency f with amplitudes a1, a2, a3 (m/s^2) plus independent
white noise (RMS 2e-4 m/s^2), quantised at 1e-5 m/s^2 per LSB; status frames at 1 Hz. From
--change-at seconds on, f is multiplied by --f-factor and a1 by --msr-factor (so MSR = a1/a2
changes by that factor): a step the decision engine must classify (Table 8).

usage: tonelog.py OUT DURATION_S [--change-at S] [--f-factor X] [--msr-factor X] [--seed N]
                  [--t0 UNIX_S] [--bad-lines N] [--iface NAME] [--stop-node N --stop-at S]
"""
import argparse
import math
import random

p = argparse.ArgumentParser()
p.add_argument("out")
p.add_argument("duration", type=float)
p.add_argument("--change-at", type=float, default=1e18)
p.add_argument("--f-factor", type=float, default=1.0)
p.add_argument("--msr-factor", type=float, default=1.0)
p.add_argument("--seed", type=int, default=1)
p.add_argument("--t0", type=float, default=1700000000.0)
p.add_argument("--bad-lines", type=int, default=0)
p.add_argument("--iface", default="vcan0")
p.add_argument("--stop-node", type=int, default=0)
p.add_argument("--stop-at", type=float, default=1e18)
a = p.parse_args()

rnd = random.Random(a.seed)
fs = 100
amp = [1e-3, 1e-2, -0.95e-3]
f0 = 1.4


def enc24(v):
    r = int(round(v / 1e-5))
    r = max(-(2**23 - 1), min(2**23 - 1, r))
    return (r & 0xFFFFFF).to_bytes(3, "little").hex().upper()


def stamp(t):
    us = int(round(t * 1e6))
    return "(%d.%06d)" % (us // 1000000, us % 1000000)


n = int(a.duration * fs)
bad_every = n // (a.bad_lines + 1) if a.bad_lines else 0
phase = 0.0  # continuous phase across the frequency step
with open(a.out, "w") as out:
    for j in range(0, n, 2):
        t = j / fs
        for k in range(2):
            pass
        ff = f0 * (a.f_factor if t >= a.change_at else 1.0)
        a1 = amp[0] * (a.msr_factor if t >= a.change_at else 1.0)
        amps = [a1, amp[1], amp[2]]
        vals = [[], [], []]
        ph = phase
        for k in range(2):
            for ch in range(3):
                vals[ch].append(amps[ch] * math.sin(ph) + 2e-4 * rnd.gauss(0, 1))
            ph += 2 * math.pi * ff / fs
        phase = ph
        ts = a.t0 + t
        for ch in range(3):
            if a.stop_node == ch + 1 and t >= a.stop_at:
                continue
            data = (j & 0xFFFF).to_bytes(2, "little").hex().upper()
            data += "".join(enc24(v) for v in vals[ch])
            out.write("%s %s %03X#%s\n" % (stamp(ts), a.iface, 0x181 + ch, data))
        if j % fs == 0:
            for ch in range(3):
                st = j.to_bytes(4, "little").hex().upper()
                st += (1250).to_bytes(2, "little", signed=True).hex().upper() + "0005"
                out.write("%s %s %03X#%s\n" % (stamp(ts), a.iface, 0x281 + ch, st))
        if bad_every and j and j % bad_every < 2:
            out.write("%s %s 181#01ZZ\n" % (stamp(ts), a.iface))
