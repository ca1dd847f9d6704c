"""MediaPipe's own speed on the frames `gazerace bench --gaze` measures, for a side-by-side ratio.

Pinned to one CPU core (the first of this process's, or --cpu), as `bench --gaze` is when
`scripts/gaze/compare.sh` runs both. Three figures, each per frame, p50 / p95 / p99 in ms:

- `models`: MediaPipe Iris's two tracked-frame models, the very `.tflite` files of the installed
  mediapipe wheel (face_landmark + iris_landmark for one eye), run by TFLite/LiteRT with
  XNNPACK and one thread, as MediaPipe's graph runs them. Inputs are the frame resized to each
  model's size (the models are dense: content does not change their time). This is the
  comparison the issue names (the cost of the models alone, no crops or decoding).
- `face_mesh`: MediaPipe's whole Face Mesh solution in tracking mode (`static_image_mode=False`,
  468 points, no iris), graph and image conversion included.
- `face_mesh_iris`: the same with `refine_landmarks=True`, MediaPipe's own mesh-and-irises
  pipeline (the attention model).

Run (see scripts/gaze/compare.sh):
  python -m venv /tmp/mp && /tmp/mp/bin/pip install mediapipe==0.10.21
  /tmp/mp/bin/python scripts/gaze/mediapipe_timing.py tests/data/astronaut.png --frames 200 --out mp.json
"""
import argparse
import glob
import json
import os
import time

import mediapipe as mp
import numpy as np
from PIL import Image


def load_frames(path, frames):
    if os.path.isdir(path):
        files = sorted(glob.glob(os.path.join(path, "*.png")) + glob.glob(os.path.join(path, "*.jpg")))
        images = [np.asarray(Image.open(f).convert("RGB")) for f in files[:frames]]
    else:
        images = [np.asarray(Image.open(path).convert("RGB"))] * frames
    if not images:
        raise SystemExit(f"no images in {path}")
    return images


def stats(ms):
    a = np.asarray(ms)
    return {"p50": float(np.percentile(a, 50)), "p95": float(np.percentile(a, 95)),
            "p99": float(np.percentile(a, 99)), "n": int(a.size)}


def model_times(images):
    from ai_edge_litert.interpreter import Interpreter

    root = os.path.join(os.path.dirname(mp.__file__), "modules")
    paths = {
        "face_landmark": os.path.join(root, "face_landmark", "face_landmark.tflite"),
        "iris_landmark": os.path.join(root, "iris_landmark", "iris_landmark.tflite"),
    }
    interps = {}
    for name, p in paths.items():
        it = Interpreter(model_path=p, num_threads=1)
        it.allocate_tensors()
        interps[name] = it

    def run(it, image):
        inp = it.get_input_details()[0]
        side = inp["shape"][1]
        x = np.asarray(Image.fromarray(image).resize((side, side)), dtype=np.float32)[None] / 255.0
        t = time.perf_counter()
        it.set_tensor(inp["index"], x)
        it.invoke()
        for o in it.get_output_details():
            it.get_tensor(o["index"])
        return (time.perf_counter() - t) * 1e3

    for it in interps.values():  # warm-up
        for _ in range(5):
            run(it, images[0])
    per = {name: [] for name in interps}
    total = []
    for image in images:
        a = run(interps["face_landmark"], image)
        b = run(interps["iris_landmark"], image)
        per["face_landmark"].append(a)
        per["iris_landmark"].append(b)
        total.append(a + b)
    return {name: stats(v) for name, v in per.items()}, stats(total)


def solution_times(images, refine):
    with mp.solutions.face_mesh.FaceMesh(
        static_image_mode=False, max_num_faces=1, refine_landmarks=refine, min_detection_confidence=0.5
    ) as fm:
        fm.process(images[0])  # detection, then tracking
        ms, found = [], 0
        for image in images:
            t = time.perf_counter()
            res = fm.process(image)
            ms.append((time.perf_counter() - t) * 1e3)
            found += bool(res.multi_face_landmarks)
    s = stats(ms)
    s["frames_with_face"] = found
    return s


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("input", help="an image (repeated --frames times) or a folder of frames")
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--cpu", type=int, default=None, help="core to pin to (default: the first allowed)")
    ap.add_argument("--out", default=None, help="JSON file (default: standard output)")
    args = ap.parse_args()
    cpu = args.cpu if args.cpu is not None else min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    images = load_frames(args.input, args.frames)
    per_model, models = model_times(images)
    doc = {
        "mediapipe": mp.__version__,
        "input": args.input,
        "frames": len(images),
        "cpu": cpu,
        "per_model_ms": per_model,
        "models_ms": models,
        "face_mesh_ms": solution_times(images, refine=False),
        "face_mesh_iris_ms": solution_times(images, refine=True),
    }
    text = json.dumps(doc, indent=1)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
