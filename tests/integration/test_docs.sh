#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# The user's documentation and `make install`:
#  - the four man pages render with `man --warnings -l` with an empty stderr (and a broken copy
#    does not, so the check can fail), have the required sections, and name every option that
#    the program's --help prints (and no option the program does not have);
#  - scourd.conf(5) documents every key that `scourd --check-config` prints, under its section,
#    with the default the program really uses, the type, and the range or the choice of words
#    that scourd reports for an out-of-range value, and no key that does not exist (mutated
#    copies must be caught); its examples validate;
#  - `make install DESTDIR=$tmp PREFIX=/usr` installs exactly the list in
#    the README's "Installation" list (mode and path; `find` against the list), the binaries
#    run from the DESTDIR, the installed units start the installed binary; the same with
#    PREFIX=/usr/local; `make uninstall` removes all but the config.
source "$(dirname "$0")/../lib/tap.sh"
top=$SCOURWATCH_TOP
cd "$top" || exit 2
PY=/usr/bin/python3
tmp=$(mktemp -d /tmp/test_docs.XXXXXX)
trap 'rm -rf "$tmp"' EXIT

pages=(daemon/scourd/scourd.8 daemon/scourd/scourd.conf.5 daemon/analyze/scour-analyze.1 sim/bridge-sim.1)

# ---- man pages render without warnings ----------------------------------------------------------
render_clean() { # FILE: man --warnings output on stderr must be empty, exit 0
    local err
    err=$(LC_ALL=C.UTF-8 MANWIDTH=80 man --warnings -l "$1" 2>&1 >/dev/null) || {
        echo "man exited non-zero: $err"
        return 1
    }
    [ -z "$err" ] || {
        echo "$err"
        return 1
    }
}
for p in "${pages[@]}"; do
    if [ ! -f "$p" ]; then
        tap_fail "$p exists"
        continue
    fi
    tap_check "$p renders with man --warnings, empty stderr" render_clean "$p"
done
# negative control: an unknown macro and an unknown font must be reported
sed -e '0,/^\.SH DESCRIPTION/s//.SH DESCRIPTION\n.XZ undefined macro\n\\fQbad font\\fR/' \
    daemon/scourd/scourd.8 >"$tmp/broken.8"
if render_clean "$tmp/broken.8" >/dev/null; then
    tap_fail "a man page with an undefined macro and font is reported (the check can fail)"
else
    tap_ok "a man page with an undefined macro and font is reported (the check can fail)"
fi

# the version in the pages' title lines is the programs' (scourd --version)
if [ -x "$BIN/scourd" ]; then
    ver=$("$BIN/scourd" --version | awk '{print $2}')
    bad=""
    for p in "${pages[@]}"; do
        grep -qE "^\.TH .* \"scourwatch $ver\" " "$p" || bad="$bad $p"
    done
    [ -z "$bad" ] && tap_ok "the man pages are of scourwatch $ver (scourd --version)" ||
        tap_fail "the man pages are of scourwatch $ver (scourd --version)" "other version in:$bad"
fi

# ---- required sections -----------------------------------------------------------------------------
has_sections() { # FILE, sections separated by |
    local f=$1 missing="" s
    local IFS='|'
    for s in $2; do
        grep -qE "^\.SH \"?$s\"?\$" "$f" || missing="$missing [$s]"
    done
    [ -z "$missing" ] || {
        echo "$f lacks:$missing"
        return 1
    }
}
for p in "${pages[@]}"; do
    want="NAME|SYNOPSIS|DESCRIPTION|OPTIONS|FILES|EXIT STATUS|EXAMPLES|SEE ALSO"
    [ "$p" = daemon/scourd/scourd.8 ] && want="$want|SIGNALS"
    tap_check "$p has the sections ${want//|/, }" has_sections "$p" "$want"
done

# ---- options of --help are documented (and only those) ------------------------------------------
cat >"$tmp/opts.py" <<'EOF'
# argv: page, help text file(s). Every --option in the help text must appear in the page as
# \-\-option; every option in a .TP tag of the page must be in the help text (or be --help).
import re, sys
page = open(sys.argv[1]).read()
helptext = "".join(open(f).read() for f in sys.argv[2:])
helpopts = set(re.findall(r"(?<![\w-])--([a-z][a-z0-9-]*)", helptext))
doc_all = set(re.findall(r"\\-\\-([a-z][a-z0-9\\-]*[a-z0-9])", page))
doc_all = {o.replace("\\-", "-") for o in doc_all}
lines = page.split("\n")
tags = set()
for i, l in enumerate(lines[:-1]):
    if l.startswith(".TP"):
        for o in re.findall(r"\\-\\-([a-z][a-z0-9\\-]*[a-z0-9])", lines[i + 1]):
            tags.add(o.replace("\\-", "-"))
bad = False
for o in sorted(helpopts - doc_all):
    print("--%s is in --help but not in %s" % (o, sys.argv[1])); bad = True
for o in sorted(tags - helpopts - {"help"}):
    print("--%s is documented in %s but not in --help" % (o, sys.argv[1])); bad = True
if not helpopts:
    print("no options found in the help text"); bad = True
sys.exit(1 if bad else 0)
EOF
if [ -x "$BIN/scourd" ] && [ -x "$BIN/scour-analyze" ] && [ -x "$BIN/bridge-sim" ]; then
    "$BIN/scourd" --help >"$tmp/h.scourd" 2>&1
    "$BIN/scour-analyze" --help >"$tmp/h.sa" 2>&1
    "$BIN/bridge-sim" --help >"$tmp/h.bs" 2>&1
    "$BIN/bridge-sim" run --help >"$tmp/h.bsrun" 2>&1
    "$BIN/bridge-sim" fit --help >"$tmp/h.bsfit" 2>&1
    tap_check "scourd(8) documents exactly the options of scourd --help" \
        $PY "$tmp/opts.py" daemon/scourd/scourd.8 "$tmp/h.scourd"
    tap_check "scour-analyze(1) documents exactly the options of scour-analyze --help" \
        $PY "$tmp/opts.py" daemon/analyze/scour-analyze.1 "$tmp/h.sa"
    tap_check "bridge-sim(1) documents exactly the options of bridge-sim [run|fit] --help" \
        $PY "$tmp/opts.py" sim/bridge-sim.1 "$tmp/h.bs" "$tmp/h.bsrun" "$tmp/h.bsfit"
    # negative control: an option the page does not have
    printf '  --no-such-option  x\n' >"$tmp/h.extra"
    if $PY "$tmp/opts.py" daemon/scourd/scourd.8 "$tmp/h.scourd" "$tmp/h.extra" >/dev/null; then
        tap_fail "an undocumented option is caught (the check can fail)"
    else
        tap_ok "an undocumented option is caught (the check can fail)"
    fi
    # the figures bridge-sim(1) quotes for the reference bridge are what `modes` computes
    # (to the digits quoted: f1 4 decimals, MSR 5)
    quoted=$(grep -oE 'f1 = [0-9.]+ Hz and MSR = [0-9.]+ \([0-9]+ DOFs\)' sim/bridge-sim.1)
    "$BIN/bridge-sim" modes --json >"$tmp/modes.json" 2>&1
    tap_check "bridge-sim(1) quotes the reference bridge as computed: $quoted" $PY -c '
import json, re, sys
q = re.match(r"f1 = ([0-9.]+) Hz and MSR = ([0-9.]+) \(([0-9]+) DOFs\)", sys.argv[1])
m = json.load(open(sys.argv[2]))
ok = q and "%.4f" % m["f_sway_hz"] == q.group(1) and "%.5f" % m["msr"] == q.group(2) \
    and m["ndof"] == int(q.group(3))
print(sys.argv[1], "computed", m["f_sway_hz"], m["msr"], m["ndof"])
sys.exit(0 if ok else 1)' "$quoted" "$tmp/modes.json"
    for sub in modes sweep calibrate bridge fit run; do
        grep -qE "^\.B bridge\\\\-sim $sub\$" sim/bridge-sim.1 ||
            tap_fail "bridge-sim(1) synopsis has the command $sub"
    done
else
    tap_fail "programs built" "missing in $BIN: build with make BUILD=$BUILD all"
fi

# ---- scourd.conf(5): every key, with its real default -----------------------------------------
cat >"$tmp/keys.py" <<'EOF'
# argv: scourd.conf.5, check-config output. Entries are `.SS "[section]"` then `.TP` / `.B key`;
# the entry's text says "default X" (X on the same line, or the first argument of the next
# macro line; "default empty" = empty). Checks: the same (section, key) set both ways, and
# each documented default equals the printed effective value (numbers compared as numbers).
import re, sys
def unroff(s):
    s = s.replace("\\-", "-").replace("\\&", "").replace("\\(mu", "x")
    return re.sub(r"\\f[BIRP]", "", s)
doc, cur, key, body = {}, None, None, []
def close():
    if cur and key:
        doc[(cur, key)] = body[:]
lines = open(sys.argv[1]).read().split("\n")
i = 0
while i < len(lines):
    l = lines[i]
    if l.startswith(".SH") or l.startswith(".SS"):
        close(); key = None
        m = re.match(r'^\.SS "\[([a-z]+)\]"$', l)
        cur = m.group(1) if m else None
    elif l.startswith(".TP") and cur:
        close()
        m = re.match(r"^\.B ([a-z0-9_]+)$", lines[i + 1]) if i + 1 < len(lines) else None
        if not m:
            print("entry in [%s] at line %d is not '.TP' + '.B key'" % (cur, i + 2)); sys.exit(1)
        key, body = m.group(1), []
        i += 1
    elif key:
        body.append(l)
    i += 1
close()
out, sec = {}, None
for l in open(sys.argv[2]):
    l = l.rstrip("\n")
    m = re.match(r"^\[([a-z]+)\]$", l)
    if m:
        sec = m.group(1); continue
    m = re.match(r"^([a-z0-9_]+) = ?(.*)$", l)
    if m and sec:
        out.setdefault((sec, m.group(1)), m.group(2))
bad = []
for k in sorted(set(out) - set(doc)):
    bad.append("[%s] %s is printed by --check-config but not documented" % k)
for k in sorted(set(doc) - set(out)):
    bad.append("[%s] %s is documented but not a key of scourd" % k)
derived = {("mqtt", "base_topic"): "scourwatch/", ("mqtt", "client_id"): "scourd-"}
def default_of(body):
    for j, l in enumerate(body):
        if l.startswith("."):
            continue
        m = re.search(r"\bdefault\b(.*)$", l)
        if not m:
            continue
        rest = m.group(1).strip()
        if rest.startswith(":"):
            return None  # "default: none" (repeated key)
        if rest.startswith("empty"):
            return ""
        if rest:
            return unroff(rest.split()[0]).rstrip(".,;")
        if j + 1 < len(body) and re.match(r"^\.(B|BR|I|IR) ", body[j + 1]):
            return unroff(body[j + 1].split()[1])
        return "?"
    return "?"
def same(a, b):
    if a == b:
        return True
    try:
        return float(a) == float(b)
    except ValueError:
        return False
for k in sorted(set(doc) & set(out)):
    d = default_of(doc[k])
    if d is None and k == ("calibration", "point"):
        continue
    if d == "?":
        bad.append("[%s] %s: no 'default' in its entry" % k); continue
    v = out[k]
    if k in derived:
        ok = d == "" and v == derived[k] + out[("mqtt", "bridge_id")]
    else:
        ok = same(d, v)
    if not ok:
        bad.append("[%s] %s: documented default %r, scourd uses %r" % (k + (d, v)))
# Ranges (argv[3] = scourd): a value far out of range makes scourd name the key's range,
# "out of range (LO <= x <= HI)"; the documented range ("LO..HI" or "LO < x <= HI" before the
# default) must state the same numeric bounds and openness. A bound the page writes as another
# key or an expression (a cross-field limit, checked separately by scourd) is not compared.
ranges = 0
if len(sys.argv) > 3:
    import json, os, subprocess, tempfile
    # scourd's answers do not depend on the page: computed once, cached in argv[4]
    cache = {}
    if len(sys.argv) > 4 and os.path.exists(sys.argv[4]):
        cache = json.load(open(sys.argv[4]))
    def scourd_says(k):
        name = "%s.%s" % k
        if name not in cache:
            fd, path = tempfile.mkstemp(suffix=".conf")
            os.write(fd, ("[%s]\n%s = 99999999999999\n" % k).encode())
            os.close(fd)
            r = subprocess.run([sys.argv[3], "--check-config", path], capture_output=True,
                               text=True)
            os.unlink(path)
            cache[name] = r.stderr
        return cache[name]
    def num(t):
        try:
            return float(int(t, 16)) if t.lower().startswith("0x") else float(t)
        except ValueError:
            return None
    for k in sorted(set(doc) & set(out)):
        if k == ("calibration", "point"):
            continue
        stderr = scourd_says(k)
        first = unroff(doc[k][0]) if doc[k] else ""
        ch = re.search(r"invalid value '[^']*' \(expected (.*)\)", stderr)
        if ch:  # a choice: the page says so and names every accepted word in bold
            words = re.split(r", | or ", ch.group(1))
            bold = {unroff(l.split()[1]) for l in doc[k] if re.match(r"^\.BR? \S", l)}
            if not first.startswith("choice") or set(words) - bold:
                bad.append("[%s] %s: choice of %s not documented as such" % (k + (words,)))
            ranges += 1
            continue
        kind = "boolean" if "invalid boolean" in stderr else \
            "sign" if "(-1 or +1)" in stderr else None
        if kind:
            if not first.startswith(kind):
                bad.append("[%s] %s: documented as %r, scourd reads a %s" % (k + (first, kind)))
            ranges += 1
            continue
        m = re.search(r"out of range \((\S+) (<=?) x (<=?) (\S+)\)", stderr)
        if not m:
            if not first.startswith("string"):
                bad.append("[%s] %s: documented as %r, scourd reads a string" % (k + (first,)))
            continue
        text = unroff(" ".join(l for l in doc[k] if not l.startswith(".TP")))
        text = re.sub(r"^\.[A-Z]+ ", "", text)
        text = re.sub(r"\s+\.[A-Z]+ ", " ", " " + text)
        text = text.split("default")[0]
        text = re.sub(r"\s+", " ", text.replace('"', ""))
        d = re.search(r"(\S+) (<=?) x (<=?) ([^;,]+?) *[;,]", text) or \
            re.search(r"([^\s,;]+) ?\.\. ?([^;,]+?) *[;,]", text)
        if not d:
            bad.append("[%s] %s: no range before 'default' in its entry" % k); continue
        if d.re.groups == 4:
            dlo, dlop, dhop, dhi = d.group(1), d.group(2), d.group(3), d.group(4)
        else:
            dlo, dlop, dhop, dhi = d.group(1), "<=", "<=", d.group(2)
        ranges += 1
        for side, dv, dop, mv, mop in (("lower", dlo, dlop, m.group(1), m.group(2)),
                                      ("upper", dhi, dhop, m.group(4), m.group(3))):
            if num(dv) is None:
                continue
            if num(dv) != num(mv) or dop != mop:
                bad.append("[%s] %s: documented %s bound %s %s, scourd says %s %s" %
                           (k + (side, dop, dv, mop, mv)))
    if len(sys.argv) > 4:
        json.dump(cache, open(sys.argv[4], "w"))
for b in bad:
    print(b)
print("%d keys printed, %d documented, %d types and ranges compared" % (len(out), len(doc), ranges))
sys.exit(1 if bad else 0)
EOF
if [ -x "$BIN/scourd" ]; then
    # the built-in defaults (a file of two calibration points alone, so that check-config prints
    # the repeated key too; etc/scourd.conf sets the gateway account's [mqtt] keys)
    printf '[calibration]\npoint = 0, 0.095, 1.425\npoint = 1, 0.091, 1.41\n' >"$tmp/cal.conf"
    if "$BIN/scourd" --check-config "$tmp/cal.conf" >"$tmp/effective.conf" 2>"$tmp/cc.err"; then
        n=$(grep -cE '^[a-z0-9_]+ = ?' "$tmp/effective.conf")
        [ "$n" -ge 60 ] || tap_fail "check-config prints the keys" "only $n key lines"
        tap_check "scourd.conf(5) documents every key of scourd --check-config ($n) with its default and range" \
            $PY "$tmp/keys.py" daemon/scourd/scourd.conf.5 "$tmp/effective.conf" "$BIN/scourd" \
            "$tmp/scourd-says.json"
        # negative controls: a key left out, a wrong default
        sed 's/^\.B rx_batch$/.B rx_batches/' daemon/scourd/scourd.conf.5 >"$tmp/m1.5"
        awk '/^\.B rx_batch$/ {k=1} k && /^\.BR 64 \.$/ {$0=".BR 65 ."; k=0} {print}' \
            daemon/scourd/scourd.conf.5 >"$tmp/m2.5"
        sed 's/^integer; frames; 1\.\.1024; default$/integer; frames; 1..1000; default/' \
            daemon/scourd/scourd.conf.5 >"$tmp/m3.5"
        sed 's/^real; fraction; 0 < x <= 1; default$/real; fraction; 0 <= x <= 1; default/' \
            daemon/scourd/scourd.conf.5 >"$tmp/m4.5"
        sed 's/^\.BR hamming ,$/.BR hammingx ,/' daemon/scourd/scourd.conf.5 >"$tmp/m5.5"
        caught=0
        for m in m1 m2 m3 m4 m5; do
            ! cmp -s "$tmp/$m.5" daemon/scourd/scourd.conf.5 &&
                ! $PY "$tmp/keys.py" "$tmp/$m.5" "$tmp/effective.conf" "$BIN/scourd" \
                    "$tmp/scourd-says.json" >/dev/null &&
                caught=$((caught + 1))
        done
        if [ $caught = 5 ]; then
            tap_ok "a missing key, a wrong default, bound, openness and choice word are caught"
        else
            tap_fail "mutations of scourd.conf(5) are caught" "$caught of 5"
        fi
    else
        tap_fail "scourd --check-config etc/scourd.conf (+ 2 points)" "$(cat "$tmp/cc.err")"
    fi
    # the examples of scourd.conf(5) are valid: the EXAMPLES file and the [calibration] points
    awk '/^\.SH EXAMPLES/ {e=1} e && /^\.EX/ {x=1; next} x && /^\.EE/ {exit} x' daemon/scourd/scourd.conf.5 |
        sed -e 's/^\.sp$//' -e 's/\\-/-/g' >"$tmp/example.conf"
    awk '/^\.SH EXAMPLES/ {e=1} e && /^\.EX/ {n++; x=1; next} x && /^\.EE/ {x=0}
        x && n == 2' daemon/scourd/scourd.conf.5 >>"$tmp/example.conf"
    if [ "$(grep -c '^point = ' "$tmp/example.conf")" -ge 2 ] && grep -q '^\[mqtt\]' "$tmp/example.conf" &&
        "$BIN/scourd" --check-config "$tmp/example.conf" >/dev/null 2>"$tmp/ex.err"; then
        tap_ok "the example configuration and calibration points of scourd.conf(5) are valid"
    else
        tap_fail "the examples of scourd.conf(5) are valid" "$(cat "$tmp/ex.err" "$tmp/example.conf")"
    fi
fi

# ---- scourd(8) names every member of the window and alert messages --------------------------
# A short simulated scour (6 windows of 60 s, a configuration that raises and clears alerts at
# once) through scour-analyze --candump --json, which prints the payloads scourd publishes (one
# builder, scd_report); every top-level member must appear in bold in scourd(8).
if [ -x "$BIN/bridge-sim" ] && [ -x "$BIN/scour-analyze" ]; then
    cat >"$tmp/fast.conf" <<'EOF'
[analysis]
segment_s = 20
segments_per_window = 3
welch_nperseg = 1024
welch_nfft = 4096
[decision]
baseline_windows = 1
current_windows = 1
min_window_segments = 2
test = ksigma
k = 1
raise_windows = 1
clear_windows = 1
EOF
    printf 'seed 3\nhealthy 180 s\nscour 3 ramp 60 s\nrun 120 s\n' >"$tmp/scour.scn"
    if "$BIN/bridge-sim" run --scenario "$tmp/scour.scn" --snr 20 --candump "$tmp/scour.log" \
        2>"$tmp/sim.err" &&
        "$BIN/scour-analyze" --candump "$tmp/scour.log" -c "$tmp/fast.conf" --json \
            >"$tmp/msgs.jsonl" 2>"$tmp/sa.err"; then
        tap_check "scourd(8) names every member of the window and alert messages" $PY -c '
import json, re, sys
page = open(sys.argv[1]).read()
bold = set(re.findall(r"^\.BR? ([a-z_0-9]+)", page, re.M))
seen = {}
for l in open(sys.argv[2]):
    o = json.loads(l)
    seen.setdefault(o["type"], set()).update(o)
missing = ["%s.%s" % (t, k) for t in sorted(seen) for k in sorted(seen[t] - bold)]
print("types seen:", sorted(seen), "missing in the page:", missing)
sys.exit(1 if missing or set(seen) != {"window", "alert"} else 0)' daemon/scourd/scourd.8 "$tmp/msgs.jsonl"
    else
        tap_fail "simulated scour log for the message check" "$(cat "$tmp/sim.err" "$tmp/sa.err")"
    fi
fi

# ---- make install ------------------------------------------------------------------------------
# expected PREFIX: "MODE PATH" lines of the second code block of the README's "Installation"
# section, PREFIX substituted, the mosquitto and scenarios lines expanded over their folders.
expected() {
    awk '/^## / {sec = /^## Installation/} sec && /^```/ {b++; next} sec && b == 3' README.md |
        while read -r mode path; do
            [ -n "$mode" ] || continue
            path=${path//PREFIX/$1}
            path=${path#/}
            case $path in
            */mosquitto/FILE)
                for f in etc/mosquitto/*; do
                    [ -f "$f" ] && echo "$mode ${path%FILE}${f##*/}"
                done
                ;;
            */dashboards/FILE)
                for f in etc/dashboards/*; do
                    [ -f "$f" ] && echo "$mode ${path%FILE}${f##*/}"
                done
                ;;
            */scenarios/FILE)
                for f in sim/scenarios/*.scn; do
                    [ -f "$f" ] && echo "$mode ${path%FILE}${f##*/}"
                done
                ;;
            */bridges/FILE)
                for f in sim/bridges/*.ini; do
                    [ -f "$f" ] && echo "$mode ${path%FILE}${f##*/}"
                done
                ;;
            *) echo "$mode $path" ;;
            esac
        done | sort
}
installed() { # DESTDIR
    (cd "$1" && find . \( -type f -o -type l \) -printf '%m %P\n' | sort)
}
# Under `make check` the parent's MAKEFLAGS carry its command-line variables (EXTRA_CFLAGS of
# the sanitizer builds: keep them, so nothing is rebuilt differently) and its jobserver (drop
# it and -j: the nested make runs serially, on an already built tree).
run_make() {
    local mf
    mf=$(printf '%s' "${MAKEFLAGS-}" | sed -E 's/(^| )-j[0-9]*//g; s/(^| )--jobserver-(auth|fds)=[^ ]*//g')
    MAKEFLAGS=$mf make -C "$top" BUILD="$BUILD" "$@"
}
n_expected=$(expected /usr | wc -l)
[ "$n_expected" -ge 11 ] || tap_fail "the README's installation list lists the files" "$n_expected lines"

d1=$tmp/destdir-usr
if run_make install DESTDIR="$d1" PREFIX=/usr >"$tmp/make1.log" 2>&1; then
    tap_ok "make install DESTDIR=\$tmp PREFIX=/usr"
    expected /usr >"$tmp/want1"
    installed "$d1" >"$tmp/got1"
    if diff -u "$tmp/want1" "$tmp/got1" >"$tmp/diff1"; then
        tap_ok "PREFIX=/usr installs exactly the $n_expected documented files (modes too)"
    else
        tap_fail "PREFIX=/usr installs exactly the documented files (modes too)" "$(cat "$tmp/diff1")"
    fi
    empty=$(find "$d1" -mindepth 1 -type d -empty)
    [ -z "$empty" ] && tap_ok "no empty directories installed" ||
        tap_fail "no empty directories installed" "$empty"
    # binaries run from the DESTDIR and are the built ones
    v=$("$d1/usr/bin/scourd" --version 2>&1)
    case $v in
    "scourd "[0-9]*) tap_ok "installed scourd --version: $v" ;;
    *) tap_fail "installed scourd --version" "$v" ;;
    esac
    tap_check "installed scour-analyze --help exits 0" "$d1/usr/bin/scour-analyze" --help
    tap_check "installed bridge-sim --help exits 0" "$d1/usr/bin/bridge-sim" --help
    # the installed program plots with the installed module (PREFIX/lib/scourwatch)
    for i in 1 2 3; do
        echo '{"type":"window","seq":'$i',"class":"normal","f_mean":1.42,"f_std":0.01,"msr_mean":0.095,"msr_std":0.003}'
    done >"$tmp/w.jsonl"
    tap_check "installed scour-analyze --windows --plot (its installed module)" \
        "$d1/usr/bin/scour-analyze" --windows "$tmp/w.jsonl" --plot "$tmp/w.png"
    tap_check "installed binaries are the built ones" \
        bash -c "for p in scourd scour-analyze bridge-sim; do cmp '$BIN/'\$p '$d1/usr/bin/'\$p || exit 1; done"
    tap_check "installed scourd.conf validates with the installed scourd" \
        "$d1/usr/bin/scourd" --check-config "$d1/etc/scourd/scourd.conf"
    tap_check "installed scourd.conf is etc/scourd.conf" cmp etc/scourd.conf "$d1/etc/scourd/scourd.conf"
    # units: ExecStart is the installed binary; nothing else changed but the paths
    for u in scourd.service scourd@.service; do
        f=$d1/usr/lib/systemd/system/$u
        exe=$(sed -n 's/^ExecStart=\([^ ]*\).*/\1/p' "$f" 2>/dev/null)
        if [ "$exe" = /usr/bin/scourd ] && [ -x "$d1$exe" ]; then
            tap_ok "installed $u: ExecStart=$exe, present in the DESTDIR"
        else
            tap_fail "installed $u: ExecStart is the installed binary" "ExecStart binary '$exe'"
        fi
        if diff <(grep -vE '^(ExecStart|Documentation)=' "systemd/$u") \
            <(grep -vE '^(ExecStart|Documentation)=' "$f") >"$tmp/udiff" &&
            [ "$(grep -c '^ExecStart=' "$f")" = "$(grep -c '^ExecStart=' "systemd/$u")" ]; then
            tap_ok "installed $u differs from systemd/$u only in ExecStart/Documentation"
        else
            tap_fail "installed $u differs only in ExecStart/Documentation" "$(cat "$tmp/udiff")"
        fi
        doc=$(sed -n 's|^Documentation=file://\(.*\)|\1|p' "$f")
        if [ -z "$doc" ] || [ -f "$d1$doc" ]; then
            tap_ok "installed $u: Documentation= ${doc:-(none)} is installed"
        else
            tap_fail "installed $u: Documentation= points at an installed file" "$doc"
        fi
    done
    # installed man pages are found by man in their sections and render cleanly
    ok=1 msg=""
    for t in "8 scourd" "5 scourd.conf" "1 scour-analyze" "1 bridge-sim"; do
        read -r sec name <<<"$t"
        w=$(man -M "$d1/usr/share/man" -w "$sec" "$name" 2>&1)
        [ "$w" = "$d1/usr/share/man/man$sec/$name.$sec" ] ||
            { ok=0; msg="$msg man -w $sec $name -> $w;"; }
        render_clean "$w" >/dev/null 2>&1 || { ok=0; msg="$msg $w warns;"; }
    done
    [ $ok = 1 ] && tap_ok "man -M DESTDIR/usr/share/man finds and renders all four pages" ||
        tap_fail "man finds and renders the installed pages" "$msg"
    # the installed documentation sends nobody to a file they do not have: no literal PREFIX,
    # no team notes, and every path below the documentation directory that a man page, the
    # config or a unit names is installed
    docrefs_ok() {
        local bad="" f p
        for f in "$d1"/usr/share/man/man*/* "$d1"/etc/scourd/scourd.conf "$d1"/usr/lib/systemd/system/*; do
            grep -q 'PREFIX/' "$f" && bad="$bad ${f#"$d1"}: literal PREFIX;"
            grep -qE '\b(DESIGN|MODEL|STYLE)\.md\b|\.\./shared' "$f" && bad="$bad ${f#"$d1"}: team notes;"
            for p in $(grep -oE '/usr/share/doc/scourwatch/[A-Za-z0-9_.-]+' "$f" | sort -u); do
                [ -e "$d1$p" ] || bad="$bad ${f#"$d1"}: $p not installed;"
            done
        done
        [ -z "$bad" ] || { echo "$bad"; return 1; }
    }
    tap_check "installed man pages, config and units name only installed documentation" docrefs_ok
    # uninstall leaves only the config
    if run_make uninstall DESTDIR="$d1" PREFIX=/usr >"$tmp/make1u.log" 2>&1; then
        left=$(installed "$d1")
        [ "$left" = "644 etc/scourd/scourd.conf" ] && tap_ok "make uninstall removes all but the config" ||
            tap_fail "make uninstall removes all but the config" "$left"
    else
        tap_fail "make uninstall" "$(tail -n 20 "$tmp/make1u.log")"
    fi
else
    tap_fail "make install DESTDIR=\$tmp PREFIX=/usr" "$(tail -n 20 "$tmp/make1.log")"
fi

d2=$tmp/destdir-local
if run_make install DESTDIR="$d2" PREFIX=/usr/local >"$tmp/make2.log" 2>&1; then
    expected /usr/local >"$tmp/want2"
    installed "$d2" >"$tmp/got2"
    if diff -u "$tmp/want2" "$tmp/got2" >"$tmp/diff2"; then
        tap_ok "PREFIX=/usr/local installs exactly the documented files"
    else
        tap_fail "PREFIX=/usr/local installs exactly the documented files" "$(cat "$tmp/diff2")"
    fi
    exe=$(sed -n 's/^ExecStart=\([^ ]*\).*/\1/p' "$d2/usr/local/lib/systemd/system/scourd@.service")
    [ "$exe" = /usr/local/bin/scourd ] && [ -x "$d2$exe" ] &&
        tap_ok "PREFIX=/usr/local: scourd@.service ExecStart=$exe" ||
        tap_fail "PREFIX=/usr/local: scourd@.service ExecStart is the installed binary" "$exe"
else
    tap_fail "make install DESTDIR=\$tmp PREFIX=/usr/local" "$(tail -n 20 "$tmp/make2.log")"
fi

tap_done
