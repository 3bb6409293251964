#!/usr/bin/env bash
# Every test: the suite, the suite under ASan+UBSan, the whole tree cross-built for aarch64
# and armhf with its tests under qemu-user, and each fuzzer for a bounded time.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${VL_TEST_DIR:-$here/build-tests}
fuzz_seconds=${VL_FUZZ_SECONDS:-60}
jobs=$(nproc)

bash "$here/tools/deps.sh" --cross arm64 armhf
mkdir -p "$out"
status=0
step() { echo; echo "=== $*"; }

step "formatting (tools/check-format.sh)"
bash "$here/tools/check-format.sh" || status=1

step "suite (release build)"
cmake -S "$here" -B "$out/release" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$out/release" -j"$jobs"
(cd "$out/release" && ctest --output-on-failure -j"$jobs") || status=1

step "suite under AddressSanitizer and UndefinedBehaviorSanitizer"
cmake -S "$here" -B "$out/asan" -DCMAKE_BUILD_TYPE=Debug -DVL_SANITIZE=ON >/dev/null
cmake --build "$out/asan" -j"$jobs"
(cd "$out/asan" && ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure -j"$jobs" -LE devices) || status=1

step "voxlum-kiosk without libpng (VL_KIOSK_PNG=OFF)"
cmake -S "$here" -B "$out/nopng" -DCMAKE_BUILD_TYPE=Release -DVL_KIOSK_PNG=OFF >/dev/null
cmake --build "$out/nopng" -j"$jobs" --target voxlum-kiosk voxlum
(cd "$out/nopng" && ctest --output-on-failure -R '^kiosk\.nopng$') || status=1

# The whole tree (CLI, firmware, every test program) for the two ARM ABIs, each on its
# board's CPU model under qemu-user (boards/<board>/toolchain.cmake, docs/boards.md).
for board in rpi-zero2w beaglebone-black; do
    step "whole tree on $board (cross-built, tests under qemu-user)"
    started=$SECONDS
    cmake -S "$here" -B "$out/$board" -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_TOOLCHAIN_FILE="$here/boards/$board/toolchain.cmake" >/dev/null
    cmake --build "$out/$board" -j"$jobs"
    (cd "$out/$board" && ctest --output-on-failure -j"$jobs" -LE 'devices|emulation-slow') || status=1
    echo "voxlum: $board took $((SECONDS - started)) s"
done

step "Debian packages: amd64, arm64, armhf; the ARM ones run in clean roots under qemu"
started=$SECONDS
sh "$here/tests/boards/check_deb.sh" "$out/release" amd64 || status=1
sh "$here/tests/boards/check_deb.sh" "$out/rpi-zero2w" arm64 --root "$out/root-arm64" || status=1
sh "$here/tests/boards/check_deb.sh" "$out/beaglebone-black" armhf --root "$out/root-armhf" || status=1
echo "voxlum: packages took $((SECONDS - started)) s"

step "fuzzers, ${fuzz_seconds}s each"
CC=clang cmake -S "$here" -B "$out/fuzz" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVL_FUZZ=ON >/dev/null
cmake --build "$out/fuzz" -j"$jobs"
for f in "$out"/fuzz/fuzz_*; do
    [ -x "$f" ] || continue
    name=$(basename "$f")
    corpus="$here/fuzz/corpus/${name#fuzz_}"
    work="$out/fuzz/corpus-$name"
    mkdir -p "$work"
    echo "--- $name"
    dict=(); [ -f "$here/fuzz/${name#fuzz_}.dict" ] && dict=(-dict="$here/fuzz/${name#fuzz_}.dict")
    "$f" "${dict[@]}" -max_total_time="$fuzz_seconds" -print_final_stats=1 "$work" "$corpus" 2>&1 | tail -3 || status=1
done

echo
[ "$status" = 0 ] && echo "voxlum: all tests passed" || echo "voxlum: SOME TESTS FAILED"
exit "$status"
