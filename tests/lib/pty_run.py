#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""Run a program with its stderr (only) on a pseudo-terminal, for the progress-line tests.

usage: pty_run.py TTY_FILE OUT_FILE PROGRAM [ARGS...]

stdin is /dev/null, stdout goes to OUT_FILE (use /dev/null to drop it), and every byte the
terminal received is written to TTY_FILE once the program has closed it. Exits with the
program's exit status (128 + N when a signal N ended it)."""
import os
import pty
import subprocess
import sys


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    tty, out, argv = sys.argv[1], sys.argv[2], sys.argv[3:]
    master, slave = pty.openpty()
    with open(out, "wb") as fo:
        p = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=fo, stderr=slave)
    os.close(slave)
    data = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # EIO: the child closed the terminal
            break
        if not chunk:
            break
        data += chunk
    with open(tty, "wb") as ft:
        ft.write(data)
    st = p.wait()
    sys.exit(128 - st if st < 0 else st)


main()
