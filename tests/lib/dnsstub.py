#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""A DNS server for the tests that never gives an address: names given with --nxdomain are
answered NXDOMAIN at once, every other query is swallowed (the client times out), like a name
server that is unreachable. Each query is logged as "QNAME QTYPE ANSWER" (one line, flushed) to
LOG. Plain UDP on ADDR:PORT; written from RFC 1035 section 4.1 (header, question).

ADDR "auto" takes a loopback address of its own: a random one in 127.0.0.0/8 (not in 127.0.0.0/16,
where the host's own services sit), tried until one can be bound, so that test runs sharing a
machine never share a stub. Once bound, "ready ADDR" is printed; a bind that fails ends the stub
with "error: ..." (status 1).

usage: dnsstub.py ADDR|auto PORT LOG [--nxdomain NAME ...]
"""
import argparse
import errno
import random
import socket
import struct
import sys

p = argparse.ArgumentParser()
p.add_argument("addr")
p.add_argument("port", type=int)
p.add_argument("log")
p.add_argument("--nxdomain", action="append", default=[])
a = p.parse_args()
nx = {n.lower().rstrip(".") for n in a.nxdomain}

s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
addr = a.addr
for attempt in range(100):
    if a.addr == "auto":
        addr = "127.%d.%d.%d" % (random.randint(1, 254), random.randint(0, 255),
                                 random.randint(1, 254))
    try:
        s.bind((addr, a.port))
        break
    except OSError as e:
        if a.addr != "auto" or e.errno != errno.EADDRINUSE:
            print("error: cannot bind %s:%d: %s" % (addr, a.port, e), flush=True)
            sys.exit(1)
else:
    print("error: no free loopback address for port %d in 100 tries" % a.port, flush=True)
    sys.exit(1)
log = open(a.log, "a")
print("ready %s" % addr, flush=True)
while True:
    q, peer = s.recvfrom(4096)
    if len(q) < 12:
        continue
    qid, flags, qd = struct.unpack("!HHH", q[:6])
    pos, labels = 12, []
    while pos < len(q) and q[pos] != 0:
        n = q[pos]
        labels.append(q[pos + 1:pos + 1 + n].decode("ascii", "replace"))
        pos += 1 + n
    name = ".".join(labels).lower()
    qtype = struct.unpack("!H", q[pos + 1:pos + 3])[0] if pos + 3 <= len(q) else 0
    question = q[12:pos + 5]
    if name in nx:
        # QR=1, opcode 0, RD copied, RA=1, RCODE=3 (name error); the question echoed
        rflags = 0x8000 | (flags & 0x0100) | 0x0080 | 3
        s.sendto(struct.pack("!HHHHHH", qid, rflags, 1, 0, 0, 0) + question, peer)
        answer = "nxdomain"
    else:
        answer = "dropped"
    log.write("%s %d %s\n" % (name, qtype, answer))
    log.flush()
