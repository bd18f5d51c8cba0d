#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""Baseline for bench_scd_ingest.sh: the least a replay must do, in plain Python: read every
candump line, split it, unhex the payload and unpack the protocol v1 samples (u16 seq and two
signed 24-bit values) of each sample frame. No alignment, no analysis. Prints frames/s."""
import sys
import time

t0 = time.process_time()
n = 0
acc = 0
with open(sys.argv[1]) as f:
    for line in f:
        parts = line.split()
        if len(parts) != 3:
            continue
        cid, _, data = parts[2].partition("#")
        b = bytes.fromhex(data)
        if len(b) == 8 and cid[0] == "1":
            seq = b[0] | b[1] << 8
            s0 = int.from_bytes(b[2:5], "little", signed=True)
            s1 = int.from_bytes(b[5:8], "little", signed=True)
            acc += seq + s0 + s1
        n += 1
dt = time.process_time() - t0
print("%d %.3f" % (n, dt))
