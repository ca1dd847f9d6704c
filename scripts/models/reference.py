"""Reference landmarks for tests/data/astronaut.png from MediaPipe's own Python pipeline.

MediaPipe 0.10.21's Face Mesh solution runs the same face detector and face_landmark model as
GazeRace (refine_landmarks=False: the 468-point mesh), and with refine_landmarks=True its
attention model gives the iris centres (points 468 = right iris, 473 = left iris, "right"
being the subject's right, on the image's left) and its whole refined mesh (478 points: the
attention model's mesh with the eyes and lips replaced by their refined points, then both
irises), which the single-model path is checked against; and the same in video mode, the
image's fifth showing (tracked from the landmarks before, as a webcam's frames are). Pixel
coordinates, x right, y down.

Run: python scripts/models/reference.py tests/data/astronaut.png > tests/data/astronaut_reference.json
(needs `pip install mediapipe==0.10.21 scikit-image`; see scripts/models/README.md).
"""
import json
import sys

import mediapipe as mp
import numpy as np
from skimage import io


def mesh(image, refine, frames=1):
    """The landmarks of `image` (static mode), or of its `frames`-th showing in video mode, where
    every frame after the first is tracked from the last one's landmarks, as for a webcam."""
    with mp.solutions.face_mesh.FaceMesh(
        static_image_mode=frames == 1, max_num_faces=1, refine_landmarks=refine, min_detection_confidence=0.5
    ) as fm:
        for _ in range(frames):
            res = fm.process(image)
    if not res.multi_face_landmarks:
        raise SystemExit("no face found")
    h, w = image.shape[:2]
    return [[p.x * w, p.y * h, p.z * w] for p in res.multi_face_landmarks[0].landmark]


def main(path):
    image = io.imread(path)[:, :, :3].copy()
    plain = mesh(image, refine=False)
    refined = mesh(image, refine=True)
    tracked = mesh(image, refine=True, frames=5)
    with mp.solutions.face_detection.FaceDetection(model_selection=0, min_detection_confidence=0.5) as fd:
        det = fd.process(image).detections[0]
    out = {
        "image": path.split("/")[-1],
        "width": image.shape[1],
        "height": image.shape[0],
        "mediapipe": mp.__version__,
        "detector_score": det.score[0],
        "landmarks_px": [[round(x, 3), round(y, 3)] for x, y, _ in plain],
        "right_iris_center_px": [round(v, 3) for v in refined[468][:2]],
        "left_iris_center_px": [round(v, 3) for v in refined[473][:2]],
        "with_attention_px": [[round(x, 3), round(y, 3)] for x, y, _ in refined],
        "with_attention_tracked_px": [[round(x, 3), round(y, 3)] for x, y, _ in tracked],
    }
    json.dump(out, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main(sys.argv[1])
