#!/usr/bin/env bash
# Fresh Debian 12 machine to a rendered demo: packages, build, then the bundled CT head.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${VL_BUILD:-$here/build}

bash "$here/tools/deps.sh"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$(nproc)"
"$build/voxlum" render "$here/scenes/headsq.scene" -o "$here/headsq.png"
echo "voxlum: rendered $here/headsq.png"
