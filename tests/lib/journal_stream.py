#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""Runs a command with its stdout and stderr on a stream to the journal, as systemd connects a
unit's (StandardError=journal): a connection to journald's /run/systemd/journal/stdout socket,
the stream header (identifier, no unit id, default priority 6, "<N>" prefixes parsed, no
forwarding), and $JOURNAL_STREAM set to the connection's "DEV:INODE". Writes that value to
STREAM_FILE, then execs the command.

usage: journal_stream.py IDENTIFIER STREAM_FILE -- CMD [ARGS...]
"""
import os
import socket
import sys

if len(sys.argv) < 5 or sys.argv[3] != "--":
    sys.exit(__doc__)
ident, out = sys.argv[1], sys.argv[2]
s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
s.connect("/run/systemd/journal/stdout")
s.shutdown(socket.SHUT_RD)
# identifier, unit id, priority, level prefix, forward to syslog, to kmsg, to the console
s.sendall(("%s\n\n6\n1\n0\n0\n0\n" % ident).encode())
st = os.fstat(s.fileno())
stream = "%d:%d" % (st.st_dev, st.st_ino)
with open(out, "w") as f:
    f.write(stream + "\n")
os.dup2(s.fileno(), 1)
os.dup2(s.fileno(), 2)
os.environ["JOURNAL_STREAM"] = stream
os.execv(sys.argv[4], sys.argv[4:])
