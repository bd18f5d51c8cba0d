#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""Paced sender of a candump log onto a SocketCAN interface that keeps going while the interface
goes down or away (what a CAN bus does to its nodes: frames sent meanwhile are lost on the wire).
For tests/vcan/scourd-*.sh; run with Debian's /usr/bin/python3 (AF_CAN raw sockets).

  feeder.py pack LOG OUT.bin
      host side: candump log (classic frames, `(s.us) iface id#data`) -> fixed 24-byte records
      (float64 log time in s, struct can_frame of 16 bytes), so that the guest, where Python runs
      ~12x slower, does no parsing. Lines that are not classic frames are counted and skipped;
      prints `packed N frames, M lines skipped`.
  feeder.py send OUT.bin [--iface vcan0] [--speed X] [--at T CMD]... [--stats FILE]
      sends the records paced at X times the log's time (0 = as fast as possible), starting from
      the first record's time. --at T CMD runs CMD (split on blanks, no shell) when log time T
      (s after the first record) is reached, waits for it, then goes on: frames due meanwhile go
      out late, at once. A send that fails because the interface is down (ENETDOWN) or gone
      (ENXIO/ENODEV) loses that frame (counted); after ENXIO/ENODEV the socket is re-created and
      bound by name again (a re-created interface has a new ifindex) once it exists, at most
      every 20 ms; frames due meanwhile are lost too. A full queue (ENOBUFS) is waited out
      (0.5 ms steps), never a loss.
      --stats FILE: a JSON object: frames, sent, lost_down, lost_gone, rebinds, enobufs_waits,
      events [[T, wall_s, CMD, status]], lost_ids {"181": n, ...} (frames lost per CAN id),
      wall_s, frames_per_s (sent / wall_s).
Exit status: 0; 2 bad usage or input; 1 the socket cannot be opened at the start.
"""
import errno
import json
import os
import socket
import struct
import subprocess
import sys
import time

REC = struct.Struct("=d16s")
FRAME = struct.Struct("=IB3x8s")
CAN_EFF_FLAG = 0x80000000
CAN_RTR_FLAG = 0x40000000
CAN_RAW_FILTER = 1  # linux/can/raw.h


def usage(msg):
    sys.stderr.write("feeder.py: %s\n" % msg)
    sys.exit(2)


def parse_frame(tok):
    """'181#0102' / '12345678#' / '181#R' -> 16-byte can_frame, or None if not a classic frame."""
    if "#" not in tok or "##" in tok:
        return None
    ids, data = tok.split("#", 1)
    if len(ids) == 3:
        flag = 0
    elif len(ids) == 8:
        flag = CAN_EFF_FLAG
    else:
        return None
    try:
        cid = int(ids, 16)
    except ValueError:
        return None
    if (flag == 0 and cid > 0x7FF) or cid > 0x1FFFFFFF:
        return None
    if data.startswith("R"):
        return FRAME.pack(cid | flag | CAN_RTR_FLAG, 0, b"")
    data = data.replace(".", "")
    if len(data) % 2 or len(data) > 16:
        return None
    try:
        b = bytes.fromhex(data)
    except ValueError:
        return None
    return FRAME.pack(cid | flag, len(b), b)


def pack(log, out):
    n = bad = 0
    with open(log, errors="replace") as f, open(out, "wb") as o:
        for line in f:
            w = line.split()
            if len(w) != 3 or not (w[0].startswith("(") and w[0].endswith(")")):
                bad += 1
                continue
            try:
                t = float(w[0][1:-1])
            except ValueError:
                bad += 1
                continue
            fr = parse_frame(w[2])
            if fr is None:
                bad += 1
                continue
            o.write(REC.pack(t, fr))
            n += 1
    print("packed %d frames, %d lines skipped" % (n, bad))


def open_sock(iface):
    s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    s.setsockopt(socket.SOL_CAN_RAW, CAN_RAW_FILTER, b"")  # send only: receive nothing
    try:
        s.bind((iface,))
    except OSError:
        s.close()
        raise
    return s


def send(path, iface, speed, events, stats_path):
    data = open(path, "rb").read()
    if len(data) % REC.size:
        usage("%s: not a whole number of %d-byte records" % (path, REC.size))
    recs = list(REC.iter_unpack(data))
    try:
        s = open_sock(iface)
    except OSError as e:
        sys.stderr.write("feeder.py: %s: %s\n" % (iface, e.strerror))
        sys.exit(1)
    st = {"frames": len(recs), "sent": 0, "lost_down": 0, "lost_gone": 0, "rebinds": 0,
          "enobufs_waits": 0, "events": [], "lost_ids": {}}
    lost_ids = st["lost_ids"]
    events.sort(key=lambda e: e[0])  # stable: same-time events keep their order
    base = recs[0][0] if recs else 0.0
    t0 = time.monotonic()
    mono = time.monotonic
    need_bind = False
    next_bind = 0.0
    sysfs = "/sys/class/net/" + iface
    for t, fr in recs:
        rel = t - base
        while events and events[0][0] <= rel:
            et, cmd = events.pop(0)
            rc = subprocess.run(cmd.split(), stdin=subprocess.DEVNULL).returncode
            st["events"].append([et, round(mono() - t0, 3), cmd, rc])
        if speed > 0:
            d = t0 + rel / speed - mono()
            if d > 0.0005:
                time.sleep(d)
        if need_bind:
            # like a node retrying its bus: at most one attempt per 20 ms and only once the
            # interface exists again; frames due meanwhile are lost (a failed socket+bind costs
            # tens of ms under TCG: one per frame puts the feeder seconds behind its schedule)
            now = mono()
            ok = False
            if now >= next_bind and os.path.exists(sysfs):  # a stat: cheap
                try:
                    s.close()
                    s = open_sock(iface)
                    need_bind = False
                    ok = True
                    st["rebinds"] += 1
                except OSError:
                    next_bind = now + 0.02
            if not ok:
                st["lost_gone"] += 1
                k = "%03X" % FRAME.unpack(fr)[0]
                lost_ids[k] = lost_ids.get(k, 0) + 1
                continue
        while True:
            try:
                s.send(fr)
                st["sent"] += 1
                break
            except OSError as e:
                if e.errno == errno.ENOBUFS:
                    st["enobufs_waits"] += 1
                    time.sleep(0.0005)
                    continue
                k = "%03X" % FRAME.unpack(fr)[0]
                lost_ids[k] = lost_ids.get(k, 0) + 1
                if e.errno == errno.ENETDOWN:
                    st["lost_down"] += 1
                elif e.errno in (errno.ENXIO, errno.ENODEV):
                    st["lost_gone"] += 1
                    need_bind = True
                else:
                    raise
                break
    for et, cmd in events:  # events after the last frame
        rc = subprocess.run(cmd.split(), stdin=subprocess.DEVNULL).returncode
        st["events"].append([et, round(mono() - t0, 3), cmd, rc])
    st["wall_s"] = round(mono() - t0, 3)
    st["frames_per_s"] = round(st["sent"] / st["wall_s"], 1) if st["wall_s"] > 0 else None
    if stats_path:
        with open(stats_path, "w") as f:
            json.dump(st, f)
            f.write("\n")
    s.close()


def main(argv):
    if len(argv) >= 3 and argv[0] == "pack":
        pack(argv[1], argv[2])
        return
    if len(argv) < 2 or argv[0] != "send":
        usage("usage: feeder.py pack LOG OUT.bin | send OUT.bin [--iface IF] [--speed X] "
              "[--at T CMD]... [--stats FILE]")
    path, iface, speed, events, stats = argv[1], "vcan0", 1.0, [], None
    i = 2
    try:
        while i < len(argv):
            a = argv[i]
            if a == "--iface":
                iface = argv[i + 1]
                i += 2
            elif a == "--speed":
                speed = float(argv[i + 1])
                if not speed >= 0:
                    raise ValueError
                i += 2
            elif a == "--at":
                events.append((float(argv[i + 1]), argv[i + 2]))
                i += 3
            elif a == "--stats":
                stats = argv[i + 1]
                i += 2
            else:
                usage("unknown option %s" % a)
    except (IndexError, ValueError):
        usage("%s: missing or bad value" % argv[i])
    send(path, iface, speed, events, stats)


if __name__ == "__main__":
    main(sys.argv[1:])
