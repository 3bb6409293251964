#!/usr/bin/env bash
# Golden image of the bundled CT head, and its error against the reference renderer.
# usage: check_golden.sh VOXLUM SCENE GOLDEN.png WORKDIR [--bless]
set -euo pipefail
voxlum=$1 scene=$2 golden=$3 work=$4
mkdir -p "$work"
"$voxlum" render "$scene" -o "$work/golden.png"
"$voxlum" render "$scene" -o "$work/golden.pfm"
if [ "${5:-}" = --bless ]; then
    cp "$work/golden.png" "$golden"
    echo "blessed $golden"
    exit 0
fi
# The renderer is deterministic, so the golden image is matched to one 8-bit level: a
# change of rounding in the last bit of a Q30 sum may move a pixel across a level
# boundary; anything larger is a real change of the picture (re-bless deliberately).
"$voxlum" compare "$work/golden.png" "$golden" --max-abs 0.00393
# Against ground truth: the README promises at least 45 dB on real data at the defaults;
# the measured value is about 62 dB, so 45 dB leaves room only for real regressions of
# the method, not for noise.
"$voxlum" reference "$scene" -o "$work/reference.pfm" >/dev/null
"$voxlum" compare "$work/golden.pfm" "$work/reference.pfm" --min-psnr 45
