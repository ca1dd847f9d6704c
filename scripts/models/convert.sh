#!/usr/bin/env bash
# Reproduces assets/models/*.onnx from the MediaPipe 0.10.21 wheel on PyPI (the last release
# that ships the legacy .tflite models), with tf2onnx. Offline-friendly: only PyPI is needed.
#
#   scripts/models/convert.sh [VENV_DIR]
#
# It creates a virtual environment (default build/model-venv), downloads the wheel, extracts
# the three models, converts them at opset 13 and checks each ONNX model against the TFLite
# interpreter on random inputs (verify.py), and extracts the face mesh with attention (kept as
# it is: LiteRT only). Output: assets/models/ and their SHA-256 sums.
set -euo pipefail
cd "$(dirname "$0")/../.."
venv="${1:-build/model-venv}"
work=build/models
mkdir -p "$work" assets/models
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q tensorflow-cpu==2.21.0 tf2onnx==1.17.0 onnxruntime
fi
"$venv/bin/pip" download -q --no-deps mediapipe==0.10.21 -d "$work"
wheel=$(ls "$work"/mediapipe-0.10.21-*.whl | head -1)
for m in face_detection/face_detection_short_range face_landmark/face_landmark iris_landmark/iris_landmark; do
    unzip -o -q -j "$wheel" "mediapipe/modules/$m.tflite" -d "$work"
    name=$(basename "$m")
    cp "$work/$name.tflite" assets/models/   # the original, for the LiteRT engine
    "$venv/bin/python" -m tf2onnx.convert --tflite "$work/$name.tflite" \
        --output "assets/models/$name.onnx" --opset 13 >/dev/null 2>&1
    "$venv/bin/python" scripts/models/verify.py "$work/$name.tflite" "assets/models/$name.onnx"
done
# The face mesh with attention, for LiteRT only (its custom operations have no ONNX form).
unzip -o -q -j "$wheel" mediapipe/modules/face_landmark/face_landmark_with_attention.tflite -d assets/models
(cd assets/models && sha256sum *.onnx *.tflite | sort -k2 > SHA256SUMS && cat SHA256SUMS)
