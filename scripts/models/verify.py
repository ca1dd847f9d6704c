"""Checks an ONNX model against the TFLite model it was converted from, on random inputs.

python verify.py model.tflite model.onnx  -> prints the largest absolute difference per output.
"""
import sys

import numpy as np
import onnxruntime as ort
import tensorflow as tf

tfl, onx = sys.argv[1], sys.argv[2]
interp = tf.lite.Interpreter(model_path=tfl)
interp.allocate_tensors()
inp = interp.get_input_details()[0]
sess = ort.InferenceSession(onx, providers=["CPUExecutionProvider"])
rng = np.random.default_rng(1)
worst = {}
for _ in range(5):
    x = rng.uniform(0.0, 1.0, size=inp["shape"]).astype(np.float32)
    interp.set_tensor(inp["index"], x)
    interp.invoke()
    ref = {d["name"]: interp.get_tensor(d["index"]) for d in interp.get_output_details()}
    outs = sess.run(None, {sess.get_inputs()[0].name: x})
    for o, got in zip(sess.get_outputs(), outs):
        match = [r for r in ref.values() if r.size == got.size]
        best = min(float(np.abs(r.reshape(-1) - got.reshape(-1)).max()) for r in match)
        worst[o.name] = max(worst.get(o.name, 0.0), best)
print(f"{onx}: input {list(inp['shape'])}; max |onnx - tflite| per output:",
      ", ".join(f"{k} {v:.2e}" for k, v in worst.items()))
bad = {k: v for k, v in worst.items() if v > 5e-4}
if bad:
    raise SystemExit(f"{onx}: outputs differ from TFLite: {bad}")
