#!/usr/bin/env bash
# MediaPipe against gazerace on the same frames, on the same core, in one run: prints
# `bench --gaze`'s table with each engine's ratio to MediaPipe's own time (ROUNDS times).
#
#   scripts/gaze/compare.sh [IMAGE_OR_FOLDER]      (default: tests/data/astronaut.png)
#
# Environment: CPU (the core both are pinned to; default the last one), MP_VENV (a virtualenv
# to create or reuse; default .mp-venv). The virtualenv gets mediapipe 0.10.21 (MediaPipe's
# timing), ai-edge-litert (whose libLiteRt.so is gazerace's LiteRT engine) and onnxruntime.
set -euo pipefail
cd "$(dirname "$0")/../.."
input=${1:-tests/data/astronaut.png}
cpu=${CPU:-$(($(nproc) - 1))}
venv=${MP_VENV:-.mp-venv}
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install -q mediapipe==0.10.21 "ai-edge-litert==2.3.0" "onnxruntime>=1.31"
site=$(ls -d "$venv"/lib/python3*/site-packages | tail -1)
export LITERT_LIB_PATH="$site/ai_edge_litert/libLiteRt.so"
ORT_DYLIB_PATH=$(ls "$site"/onnxruntime/capi/libonnxruntime.so* | sort | tail -1)
export ORT_DYLIB_PATH
cargo build --release --quiet
# Shared machines speed up and slow down: ROUNDS rounds (default 3) of MediaPipe then
# gazerace, each printing its ratios, show the spread.
rounds=${ROUNDS:-3}
for round in $(seq "$rounds"); do
    timing=$(mktemp --suffix=.json)
    taskset -c "$cpu" "$venv/bin/python" scripts/gaze/mediapipe_timing.py "$input" --frames 200 \
        --cpu "$cpu" --out "$timing" > /dev/null 2>&1
    echo "round $round of $rounds, core $cpu; MediaPipe's timing in $timing"
    taskset -c "$cpu" "${CARGO_TARGET_DIR:-target}/release/gazerace" bench --gaze \
        --gaze-input "$input" --mediapipe "$timing" 2>&1 | grep -v '^INFO: Created TensorFlow Lite'
done
