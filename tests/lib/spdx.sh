#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
#
# SPDX headers on the project's source files (the licence: etc/LICENSE, README "Licence").
#   tests/lib/spdx.sh --check   lists every source file without both header lines; exit 1 if any
#   tests/lib/spdx.sh --add     adds the two lines to each such file (make spdx), then checks
# Source files: the git-tracked C sources and headers, shell and Python scripts, Makefiles
# (Makefile, .debian/rules), .ci/run and the systemd units; not data (fuzz corpora, scenarios,
# the generated etc/scourd.conf), documentation or the licence text. The lines go at the top,
# after a "#!" line where there is one: "/* ... */" comments in C, "#" comments elsewhere.
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
cd "$top"
LICENSE_ID=Apache-2.0
COPYRIGHT="2026 The scourwatch authors"

sources() {
    git ls-files -z -- '*.c' '*.h' '*.sh' '*.py' Makefile .ci/run .debian/rules \
        'systemd/*.service' | tr '\0' '\n' | grep -v '^tests/fuzz/corpus/' || true
}
add_header() { # FILE
    local f=$1 tmp
    tmp=$(mktemp "$f.spdx.XXXXXX")
    case "$f" in
    *.c | *.h)
        printf '/* SPDX-License-Identifier: %s */\n/* SPDX-FileCopyrightText: %s */\n' \
            "$LICENSE_ID" "$COPYRIGHT" >"$tmp"
        cat "$f" >>"$tmp"
        ;;
    *)
        if head -n 1 "$f" | grep -q '^#!'; then
            head -n 1 "$f" >"$tmp"
            printf '# SPDX-License-Identifier: %s\n# SPDX-FileCopyrightText: %s\n' \
                "$LICENSE_ID" "$COPYRIGHT" >>"$tmp"
            tail -n +2 "$f" >>"$tmp"
        else
            printf '# SPDX-License-Identifier: %s\n# SPDX-FileCopyrightText: %s\n' \
                "$LICENSE_ID" "$COPYRIGHT" >"$tmp"
            cat "$f" >>"$tmp"
        fi
        ;;
    esac
    chmod --reference="$f" "$tmp"
    mv -f "$tmp" "$f"
}

mode=${1:---check}
missing=()
# one awk over every file (a pair of greps per file took minutes on a loaded machine): the
# files that lack either line within their first 5 lines
while IFS= read -r f; do
    [ -n "$f" ] && missing+=("$f")
done < <(sources | while IFS= read -r f; do [ -f "$f" ] && printf '%s\0' "$f"; done |
    xargs -0 -r awk -v id="SPDX-License-Identifier: $LICENSE_ID" '
        function done_file() { if (name != "" && !(l && c)) print name }
        FNR == 1 { done_file(); name = FILENAME; l = 0; c = 0 }
        FNR <= 5 && index($0, id) && substr($0, index($0, id) + length(id), 1) !~ /[A-Za-z0-9.+-]/ { l = 1 }
        FNR <= 5 && index($0, "SPDX-FileCopyrightText: ") { c = 1 }
        END { done_file() }')
case "$mode" in
--check)
    if [ ${#missing[@]} -gt 0 ]; then
        printf 'no SPDX header: %s\n' "${missing[@]}"
        echo "${#missing[@]} source files without an SPDX header (make spdx adds them)"
        exit 1
    fi
    echo "all $(sources | wc -l) source files have an SPDX header ($LICENSE_ID)"
    ;;
--add)
    for f in "${missing[@]}"; do
        add_header "$f"
        echo "spdx: added the header to $f"
    done
    exec "$0" --check
    ;;
*)
    echo "usage: $0 --check | --add" >&2
    exit 64
    ;;
esac
