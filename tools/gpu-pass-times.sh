#!/usr/bin/env bash
# The fields' GPU time per pass on this machine's GPU, in one command:
#
#     tools/gpu-pass-times.sh [BLADES]
#
# Builds the sandbox (release) and renders the meadow offscreen at 1920 x 1080 with
# BLADES blades (1,000,000 by default) and the sun's shadows, once without MSAA and once
# with 4 samples. For each it prints Bevy's render diagnostics for the passes (GPU
# timestamps where the driver has them: "grass field pass", "grass field cull", the main
# opaque pass, ...), the frame time, and the sandbox's `--stats` line (what the field drew
# a frame). Each figure is an average over the frames after the pipelines were ready.
# On a machine without a GPU it runs on the software driver, whose times are not a GPU's.
set -euo pipefail
cd "$(dirname "$0")/.."
blades="${1:-1000000}"
cargo build --release
exe="${CARGO_TARGET_DIR:-target}/release/grass-sandbox"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
for msaa in 1 4; do
    echo "== 1920x1080, $blades blades, sun shadows, MSAA $msaa"
    "$exe" --blades "$blades" --resolution 1920x1080 --msaa "$msaa" --no-panel --offscreen \
        --start-time 3.7 --frames 120 --screenshot "$out/msaa$msaa.png" --gpu-times --stats \
        | grep -E '^(render/|rendered |stats )' \
        | grep -E 'grass field|main_opaque|shadow|elapsed_gpu|^rendered |^stats ' || true
done
