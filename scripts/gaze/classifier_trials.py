#!/usr/bin/env python3
"""Offline trials of the gaze classifier on virtual pilots' frames: what the README's "Where the
posed accuracy is stuck" and `ClassifierTuning::raise_margin_sd` were measured with.

    gazerace gaze eval --persons 16 --first-seed 101 --frontal-blocks 1 --nuisance \
        --posed-blocks 6 --engine litert --frames train.csv
    gazerace gaze eval --persons 5 --nuisance --first-seed 1 --engine litert \
        --frames test1.csv   # and 6, 11, …
    python3 scripts/gaze/classifier_trials.py train.csv test1.csv [test6.csv …]

It reads the frames as `scripts/gaze/fit_pose.py` does (each person's profile rebuilt from the
calibration frames; the held frames, 0.35 s after the intent changed, eyes open) and prints,
per test file, the per-frame nearest-mean accuracy (frontal %, posed %) of:

- the classifier as shipped before December 23, every action read in the face-mesh view (the
  face mesh and iris models' pose weights and nuisance spread, `LandmarkFit::face_mesh_and_iris`
  in `src/tuning/`; the eye view since, `Features::eye_gaze`, is modelled by `two_views.py`);
- two more pose terms, the brow's products with yaw and pitch (refitted on the training file);
- each action's own spread, with its log-determinant, instead of the pooled spread;
- each action's features predicted under the head's pose from its calibrated mean, instead
  of compensating the observed features (refitted);
- the features averaged over the last three frames;
- a first-order pose correction of each person's own (yaw and pitch terms per feature, on
  top of the shipped ones) fitted on that person's posed `center` frames: what a calibration
  step "look at the centre and turn your head" could give at best (fitted on the test frames
  themselves, so an upper bound).

Then, for the raise margin, on the training file: of the frames nearest `raise`, the share
whose margin over the runner-up is at least m standard deviations, for frames meant as raise
and frames meant as something else. Needs numpy and pandas.
"""
import os
import re
import sys

import numpy as np
import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fit_pose as fp  # noqa: E402

ACTIONS, FEATURES = fp.ACTIONS, fp.FEATURES
ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


def shipped():
    """The face mesh and iris models' pose weights and nuisance spread in src/tuning/fits.rs."""
    src = open(os.path.join(ROOT, "src", "tuning", "fits.rs")).read()
    rows = []
    for name in ["HORIZONTAL", "VERTICAL", "OPENNESS", "BROW"]:
        m = re.search(r"COEF_%s: \[f32; POSE_TERMS\] = \[(.*?)\];" % name, src, re.S)
        rows.append([float(v) for v in m.group(1).split(",") if v.strip()])
    nuisance = re.search(r" NUISANCE_SD: \[f32; 4\] = \[(.*?)\]", src)
    return np.array(rows), [float(v) for v in nuisance.group(1).split(",")]


def terms_with_brow(x, dy, dp):
    """PoseCompensation::terms and the brow's products with yaw and pitch."""
    return np.concatenate([fp.terms(x, dy, dp), np.stack([dy * x[:, 3], dp * x[:, 3]], 1)], 1)


def distances(g, cal_p, w, nuisance, terms, own_spread=False, predict=False, own_pose=False):
    """Squared distances of frames `g` to each action (rows: frames, columns: ACTIONS)."""
    head0, stats = fp.profile(cal_p, w, terms)
    M = np.array([stats[a][0] for a in ACTIONS])
    c = stats["center"][0]
    nu = np.asarray(nuisance)
    X = g[FEATURES].values
    dy = g.head_yaw_rad.values - head0[0]
    dp = g.head_pitch_rad.values - head0[1]
    if own_spread:
        S = np.array([np.hypot(np.maximum(stats[a][1], fp.NOISE_FLOOR), nu) for a in ACTIONS])
        Xc = X - terms(X - c, dy, dp) @ w.T
        return (((Xc[:, None] - M[None]) / S[None]) ** 2).sum(-1) + 2 * np.log(S).sum(-1)[None]
    pooled = np.maximum(np.sqrt(np.mean([s[1] ** 2 for s in stats.values()], axis=0)), fp.NOISE_FLOOR)
    scale = np.hypot(pooled, nu)
    if predict:
        D = np.zeros((len(g), len(ACTIONS)))
        for i in range(len(ACTIONS)):
            pred = M[i] + terms(np.repeat((M[i] - c)[None], len(g), 0), dy, dp) @ w.T
            D[:, i] = (((X - pred) / scale) ** 2).sum(-1)
        return D
    Xc = X - terms(X - c, dy, dp) @ w.T
    if own_pose:
        turned = ((g.intent == "center") & g.posed).values
        k = np.linalg.lstsq(np.stack([dy, dp], 1)[turned], Xc[turned] - c, rcond=None)[0]
        Xc = Xc - np.stack([dy, dp], 1) @ k
    return (((Xc[:, None] - M[None]) / scale) ** 2).sum(-1)


def accuracy(cal, held, w, nuisance, terms=fp.terms, **kw):
    ok = []
    for p, g in held.groupby("person"):
        D = distances(g, cal[cal.person == p], w, nuisance, terms, **kw)
        ok.append(pd.Series(np.array(ACTIONS)[D.argmin(1)] == g.intent.values, index=g.index))
    ok = pd.concat(ok)
    return "%.1f %.1f" % (100 * ok[~held.posed].mean(), 100 * ok[held.posed].mean())


def smoothed(path, frames=3):
    """fit_pose.load with each held frame's features the mean of its last `frames` (eyes open)."""
    d = pd.read_csv(path)
    cal, _ = fp.split(d.copy())
    open_ = d.horizontal.notna() & ~d.eyes_closed.astype(bool)
    by = d[open_].groupby(["person", "block", "phase"])
    for f in FEATURES + ["head_yaw_rad", "head_pitch_rad"]:
        d.loc[open_, f] = by[f].transform(lambda s: s.rolling(frames, min_periods=1).mean())
    _, held = fp.split(d)
    return cal, held


def raise_margins(path, w, nuisance):
    cal, _ = fp.load(path)
    d = pd.read_csv(path)
    d = d[(d.phase != "calibration") & d.horizontal.notna() & ~d.eyes_closed.astype(bool)]
    meant, other = [], []
    for p, g in d.groupby("person"):
        D = np.sqrt(distances(g, cal[cal.person == p], w, nuisance, fp.terms))
        o = np.sort(D, 1)
        nearest_raise = D.argmin(1) == ACTIONS.index("raise")
        margin = o[:, 1] - o[:, 0]
        meant.append(margin[nearest_raise & (g.intent.values == "raise")])
        other.append(margin[nearest_raise & (g.intent.values != "raise")])
    meant, other = np.concatenate(meant), np.concatenate(other)
    print(f"raise margin on {path} ({len(meant)} raise frames and {len(other)} others nearest raise):")
    for m in [0.25, 0.5, 0.75, 1.0]:
        print(f"  ≥ {m:.2f} sd: keeps {100 * (meant >= m).mean():.0f} % of the raise frames, "
              f"{100 * (other >= m).mean():.0f} % of the others")


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    train, tests = sys.argv[1], sys.argv[2:]
    w0, nu = shipped()
    tcal, theld = fp.load(train)
    w_brow, _ = fp.fit(tcal, theld, terms=terms_with_brow)
    w_pred, _ = fp.fit(tcal, theld, from_means=True)
    print("per-frame accuracy, frontal % posed %:")
    for t in tests:
        cal, held = fp.load(t)
        print(t)
        print("  as shipped:                        ", accuracy(cal, held, w0, nu))
        print("  + brow x yaw, brow x pitch terms:  ", accuracy(cal, held, w_brow, nu, terms_with_brow))
        print("  each action's own spread:          ", accuracy(cal, held, w0, nu, own_spread=True))
        print("  actions' features predicted (refit):", accuracy(cal, held, w_pred, nu, predict=True))
        print("  features averaged over 3 frames:   ", accuracy(*smoothed(t), w0, nu))
        print("  + each person's own pose terms:    ", accuracy(cal, held, w0, nu, own_pose=True))
    raise_margins(train, w0, nu)


if __name__ == "__main__":
    main()
