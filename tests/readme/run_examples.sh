#!/usr/bin/env bash
# Runs every command of the README's "Examples" block, from the repository root.
# usage: run_examples.sh REPO BUILD_DIR WORKDIR
set -euo pipefail
repo=$1 build=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
# the commands write their outputs into the current directory: use a copy of the scenes
cp -r "$repo/scenes" "$work/scenes"
awk '/^## Examples/{on=1} on && /^```sh/{inblock=1; next} inblock && /^```/{exit} inblock' \
    "$repo/README.md" >"$work/examples.sh"
n=$(grep -c . "$work/examples.sh")
[ "$n" -ge 5 ] || { echo "README examples block not found or too short ($n lines)"; exit 1; }
cd "$work"
PATH="$build:$PATH" bash -euo pipefail -x examples.sh
echo "ran $n README example commands"
