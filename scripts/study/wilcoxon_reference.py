"""Reference results of the Wilcoxon signed-rank test from SciPy, for tests/study.rs.

Cases: n from 5 to 30, with and without ties, with zero differences, one-sided extremes.
For each: x, y, V (sum of ranks of positive differences, zeros dropped), the two-sided p and
the method: exact when no ties and fewer than 50 non-zero differences, else the normal
approximation with continuity correction (SciPy's tie-corrected variance) — R's conventions.

Run: python scripts/study/wilcoxon_reference.py > tests/data/wilcoxon_reference.json
"""
import json

import numpy as np
import scipy
from scipy.stats import rankdata, wilcoxon

rng = np.random.default_rng(2026)
cases = []


def add(name, x, y):
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    d = x - y
    nz = d[d != 0]
    r = rankdata(np.abs(nz))
    v = float(r[nz > 0].sum())
    ties = len(np.unique(np.abs(nz))) < len(nz)
    method = "exact" if (not ties and len(nz) < 50) else "approx"
    res = wilcoxon(x, y, zero_method="wilcox", correction=True, method=method)
    cases.append({"name": name, "x": x.tolist(), "y": y.tolist(), "v": v,
                  "p": float(res.pvalue), "method": method, "n": int(len(nz))})


for n in (5, 6, 8, 10, 12, 15, 20, 25, 30):
    x = rng.normal(50, 15, n).round(3)
    y = (x + rng.normal(5, 10, n)).round(3)
    add(f"continuous n={n}", x, y)
for n in (5, 8, 10, 15, 20, 30):
    # 21-point scale answers ×5: many ties, some zeros.
    x = rng.integers(0, 21, n) * 5.0
    y = np.clip(x + rng.integers(-4, 6, n) * 5.0, 0, 100)
    add(f"likert ties n={n}", x, y)
for n in (6, 10, 14):
    x = rng.normal(0, 1, n).round(4)
    y = x.copy()
    y[: n // 3] += 0.0  # zeros
    y[n // 3:] -= rng.uniform(0.1, 2.0, n - n // 3).round(4)
    add(f"zeros n={n}", x, y)
add("all one way n=10", np.arange(10) + 20.0, np.arange(10) * 1.01)
add("paper-like frustration", [46.5, 50, 40, 55, 60, 35, 45, 52, 48, 38], [22.5, 30, 25, 20, 35, 15, 28, 30, 26, 18])
json.dump({"scipy": scipy.__version__, "cases": cases}, __import__("sys").stdout, indent=1)
print()
