"""Reference landmarks for tests/data/astronaut.png from MediaPipe's own Python pipeline.

MediaPipe 0.10.21's Face Mesh solution runs the same face detector and face_landmark model as
GazeRace (refine_landmarks=False: the 468-point mesh), and with refine_landmarks=True its
attention model gives the iris centres (points 468 = right iris, 473 = left iris, "right"
being the subject's right, on the image's left) and its whole refined mesh (478 points: the
attention model's mesh with the eyes and lips replaced by their refined points, then both
irises), which the single-model path is checked against; and the same in video mode, the
image's fifth showing (tracked from the landmarks before, as a webcam's frames are). And the
iris model's own right iris (the two-model path's model, MediaPipe's `iris_landmark.tflite`),
run on the eye crop of the 468-point mesh above: the box of the eye corners 33 and 133,
turned along them, scaled 2.3, square, mapped onto the 64 px input corner to corner
(`cv2.getPerspectiveTransform`, `warpPerspective`) as the program maps its crops — it checks
the model's inference and the mapping back with MediaPipe's model and OpenCV's sampler, not
MediaPipe Iris's own graph, which is not in the wheel. Pixel coordinates, x right, y down,
pixel centres at whole numbers (MediaPipe's).

Run: python scripts/models/reference.py tests/data/astronaut.png > tests/data/astronaut_reference.json
(needs `pip install mediapipe==0.10.21 ai-edge-litert==2.3.0 scikit-image`).
"""
import json
import sys

import cv2
import mediapipe as mp
import numpy as np
from ai_edge_litert.interpreter import Interpreter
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


def iris_model(image, landmarks, outer, inner):
    """The iris model's iris centre for the eye whose corners are mesh points `outer` and
    `inner`, on MediaPipe's crop of it (not mirrored: the subject's right eye)."""
    a, b = np.array(landmarks[outer][:2]), np.array(landmarks[inner][:2])
    center, side = (a + b) / 2, np.abs(b - a).max() * 2.3
    r = np.arctan2(b[1] - a[1], b[0] - a[0])
    turn = np.array([[np.cos(r), -np.sin(r)], [np.sin(r), np.cos(r)]])
    to_frame = lambda u, v: center + turn @ ((np.array([u, v]) - 0.5) * side)
    box = np.float32([to_frame(0, 1), to_frame(0, 0), to_frame(1, 0), to_frame(1, 1)])
    square = np.float32([[0, 64], [0, 0], [64, 0], [64, 64]])
    crop = cv2.warpPerspective(image.astype(np.float32) / 255, cv2.getPerspectiveTransform(box, square),
                               (64, 64), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    it = Interpreter(model_path=mp.__path__[0] + "/modules/iris_landmark/iris_landmark.tflite")
    it.allocate_tensors()
    it.set_tensor(it.get_input_details()[0]["index"], crop[None])
    it.invoke()
    iris = next(o for o in (it.get_tensor(d["index"]).reshape(-1) for d in it.get_output_details()) if o.size == 15)
    return to_frame(*(iris[:2] / 64))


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
        "iris_model_right_px": [round(float(v), 3) for v in iris_model(image, plain, 33, 133)],
        "with_attention_px": [[round(x, 3), round(y, 3)] for x, y, _ in refined],
        "with_attention_tracked_px": [[round(x, 3), round(y, 3)] for x, y, _ in tracked],
    }
    json.dump(out, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main(sys.argv[1])
