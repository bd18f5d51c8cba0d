#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""The commands of Markdown files: every fenced block whose info string is `sh`.

usage: readme_sh.py OUTDIR [--set NAME=VALUE]... [--skip REGEX REASON]... FILE...

The convention of the READMEs: a command meant to be typed stands in a ```sh block (one
command a line, `\\` continues it, `#` starts a comment); other blocks (output, file lists,
configuration text) have another info string or none. A fence may be indented (a block in a
list item); the indentation of its opening line is removed from its lines.

Placeholders are `<name>` (lower case, digits, `_`); each --set NAME=VALUE replaces `<NAME>`
by VALUE. A placeholder left over is an error: the README uses one that is not documented.
A command matching a --skip REGEX (Python re.search on the command, comments removed) is not
run: it is written to the block's script as a comment, with the REASON.

Writes into OUTDIR:
  blocks.tsv    N, FILE:LINE (of the opening fence), number of commands
  N.txt         block N as written; N.sh its runnable commands, placeholders replaced
  commands.tsv  N, FILE:LINE, run|skip, reason, the command on one line (as written)
Exit status 1 with a message on an unclosed fence or an undocumented placeholder."""
import os
import re
import sys


def strip_comment(line):
    """The line without a trailing # comment (a # that starts a word, outside quotes)."""
    q, prev, esc = None, " ", False
    for i, c in enumerate(line):
        if esc:
            esc = False
        elif c == "\\" and q != "'":
            esc = True
        elif q:
            if c == q:
                q = None
        elif c in "'\"":
            q = c
        elif c == "#" and prev in " \t;(":
            return line[:i].rstrip()
        prev = c
    return line.rstrip()


def blocks(path):
    """(line number of the fence, [lines]) for every ```sh block of the file."""
    out, cur, indent, start = [], None, 0, 0
    for n, raw in enumerate(open(path, encoding="utf-8"), 1):
        line = raw.rstrip("\n")
        m = re.match(r"^(\s*)```\s*(\S*)\s*$", line)
        if cur is None:
            if m:  # an opening fence: a command block (sh) or another kind (False)
                cur, indent, start = ([] if m.group(2) == "sh" else False), len(m.group(1)), n
            continue
        if m and not m.group(2):
            if cur is not False:
                out.append((start, cur))
            cur = None
        elif cur is not False:
            cur.append(line[indent:] if line[:indent].strip() == "" else line.lstrip())
    if cur is not None:
        sys.exit("%s:%d: the fenced block is not closed" % (path, start))
    return out


def commands(lines):
    """Logical commands of a block: continuation lines joined; blank and comment lines left out."""
    cmds, acc = [], []
    for line in lines:
        acc.append(line)
        if line.endswith("\\"):
            continue
        text = strip_comment(" ".join(l[:-1].strip() if l.endswith("\\") else l.strip() for l in acc))
        raw = acc
        acc = []
        if text:
            cmds.append((text, raw))
    if acc:
        cmds.append((strip_comment(" ".join(l.strip() for l in acc)), acc))
    return cmds


def main(argv):
    outdir, sets, skips, files = argv[0], {}, [], []
    i = 1
    while i < len(argv):
        if argv[i] == "--set":
            k, _, v = argv[i + 1].partition("=")
            sets[k] = v
            i += 2
        elif argv[i] == "--skip":
            skips.append((re.compile(argv[i + 1]), argv[i + 2]))
            i += 3
        else:
            files.append(argv[i])
            i += 1
    os.makedirs(outdir, exist_ok=True)
    bad = []
    n = 0
    with open(os.path.join(outdir, "blocks.tsv"), "w") as bt, \
            open(os.path.join(outdir, "commands.tsv"), "w") as ct:
        for f in files:
            for start, lines in blocks(f):
                n += 1
                where = "%s:%d" % (f, start)
                cmds = commands(lines)
                with open(os.path.join(outdir, "%d.txt" % n), "w") as t:
                    t.write("\n".join(lines) + "\n")
                script = []
                for text, raw in cmds:
                    reason = next((r for rx, r in skips if rx.search(text)), None)
                    ct.write("%d\t%s\t%s\t%s\t%s\n" % (n, where, "skip" if reason else "run",
                                                       reason or "", text))
                    if reason:
                        script.append("# not run (%s): %s" % (reason, text))
                        continue
                    body = "\n".join(raw)
                    for k, v in sets.items():
                        body = body.replace("<%s>" % k, v)
                    left = re.findall(r"<[a-z][a-z0-9_]*>", body)
                    if left:
                        bad.append("%s: undocumented placeholder %s in: %s" % (where, ", ".join(left), text))
                    script.append(body)
                with open(os.path.join(outdir, "%d.sh" % n), "w") as s:
                    s.write("\n".join(script) + "\n")
                bt.write("%d\t%s\t%d\n" % (n, where, len(cmds)))
    for b in bad:
        print(b, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
