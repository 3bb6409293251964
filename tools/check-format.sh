#!/usr/bin/env bash
# Checks that the C sources of the listed directories are as clang-format (.clang-format at
# the top of the tree) would write them; names every file that is not, with the diff.
# --fix rewrites them instead.
set -euo pipefail

# The directories whose *.c and *.h are kept formatted: every one of the tree that holds C
# sources (a new one is added here; build directories are not listed).
DIRS="firmware firmware/app fuzz host io src tests/accuracy tests/boards tests/core tests/devices tests/devices/display tests/devices/knobs tests/display tests/formats tests/hostile tests/image tests/io tests/kiosk tests/knobs tests/numerics tests/reference tests/scene tests/stream"

here=$(cd "$(dirname "$0")/.." && pwd)
fix=0
case "${1:-}" in
    "") ;;
    --fix) fix=1 ;;
    *) echo "usage: tools/check-format.sh [--fix]" >&2; exit 2 ;;
esac
cf=${CLANG_FORMAT:-clang-format}
if ! command -v "$cf" >/dev/null; then
    echo "check-format: $cf not found (Debian package clang-format)" >&2
    exit 2
fi

bad=0
cd "$here"
for d in $DIRS; do
    [ -d "$d" ] || { echo "check-format: no directory $d" >&2; exit 2; }
    for f in "$d"/*.c "$d"/*.h; do
        [ -f "$f" ] || continue
        if [ "$fix" = 1 ]; then
            "$cf" -i --style=file "$f"
        elif ! "$cf" --style=file "$f" | diff -u --label "$f" --label "$f (formatted)" "$f" -; then
            bad=$((bad + 1))
        fi
    done
done
if [ "$bad" != 0 ]; then
    echo "check-format: $bad file(s) not formatted; tools/check-format.sh --fix formats them" >&2
    exit 1
fi
[ "$fix" = 1 ] || echo "check-format: $DIRS formatted"
