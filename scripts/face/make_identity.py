#!/usr/bin/env python3
"""Cuts a virtual-pilot identity out of a portrait and its MediaPipe landmarks.

Usage: make_identity.py PHOTO.png REFERENCE.json OUT_STEM

REFERENCE.json is what scripts/models/reference.py writes (MediaPipe 0.10.21's own face mesh
and iris centres, in pixels of PHOTO). Writes OUT_STEM.png (the face, with a margin) and
OUT_STEM.json (the 468 landmarks and both iris centres in the crop's pixels). Needs Pillow.
"""
import json
import sys

from PIL import Image

photo, ref_path, out = sys.argv[1:4]
ref = json.load(open(ref_path))
lm = ref["landmarks_px"]
xs = [p[0] for p in lm]
ys = [p[1] for p in lm]
w, h = max(xs) - min(xs), max(ys) - min(ys)
margin = 0.12
x0 = max(0, int(min(xs) - margin * w))
y0 = max(0, int(min(ys) - margin * h))
x1 = int(max(xs) + margin * w) + 1
y1 = int(max(ys) + margin * h) + 1
img = Image.open(photo).convert("RGB").crop((x0, y0, x1, y1))
img.save(out + ".png", optimize=True)
shift = lambda p: [round(p[0] - x0, 3), round(p[1] - y0, 3)]
json.dump(
    {
        "source": ref.get("image", photo),
        "crop_origin_px": [x0, y0],
        "width": img.width,
        "height": img.height,
        "landmarks_px": [shift(p) for p in lm],
        "right_iris_center_px": shift(ref["right_iris_center_px"]),
        "left_iris_center_px": shift(ref["left_iris_center_px"]),
    },
    open(out + ".json", "w"),
)
print(f"{out}.png: {img.width}x{img.height} from ({x0}, {y0})")
