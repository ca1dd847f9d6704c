#!/usr/bin/env python3
"""Fits the gaze classifier's pose compensation (`tuning::PoseCompensation`) and measures the
nuisance spread (`LandmarkFit::nuisance_sd`) from virtual pilots' frames.

    gazerace gaze eval --persons 16 --first-seed 101 --frontal-blocks 1 --nuisance \
        --posed-blocks 6 --engine litert --frames train.csv
    python3 scripts/gaze/fit_pose.py [--eye] train.csv [test.csv]

Each person's profile is rebuilt from their calibration frames (the last `frames_per_action`
frames with a face of each calibrated action) the way `Calibration::profile` builds it:
features compensated to the `center` phase's mean head pose. The weights are fitted by least
squares on the held frames (0.35 s after the intent changed, eyes open) of the blocks with
nuisance: the shift of each feature from its action's calibrated mean, against the terms of
`PoseCompensation::terms`. The fit is iterated (the profile depends on the weights). It prints
the weights as Rust arrays for `src/tuning/fits.rs`, the residual spread per feature, and the
nuisance spread (a small grid, the one that reads the fitting persons best); with a
second file (persons not in the fit), it also prints the per-frame accuracy a nearest-mean
reading gets there, frontal and posed, before and after. With `--eye`, the same for the
classifier's eye view (`LandmarkFit::eye_pose`, `COEF_EYE_*`): `horizontal` and
`vertical` taken from the file's `eye_horizontal` and `eye_vertical`, the iris against the
iris model's own eye corners. These are the face mesh and iris models' weights
(`LandmarkFit::face_mesh_and_iris`); `two_views.py` fits a landmark model's whole fit, both
views and the nuisance spread, as the single model's was. Needs numpy and pandas.
"""
import itertools
import sys

import numpy as np
import pandas as pd

FEATURES = ["horizontal", "vertical", "openness", "brow"]
ACTIONS = ["up", "down", "left", "right", "far-left", "far-right", "wide", "squint", "center", "raise"]
NOISE_FLOOR = np.array([0.015, 0.01, 0.02, 0.01])  # calibrate.rs NOISE_FLOOR
FRAMES_PER_ACTION = 30  # CalibrationTuning::default().frames_per_action
SETTLE_S = 0.35  # eval.rs: held frames


def load(path, eye=False):
    """A frames table's calibration frames and held test frames (see `split`); with `eye`, in
    the eye view."""
    d = pd.read_csv(path)
    if eye:
        d["horizontal"], d["vertical"] = d.eye_horizontal, d.eye_vertical
    return split(d)


def holds(d):
    """Each frame's hold, a run of frames of one person, block, phase and intent: its number,
    and the time it began, s."""
    run = ((d.intent != d.intent.shift()) | (d.person != d.person.shift())
           | (d.block != d.block.shift()) | (d.phase != d.phase.shift())).cumsum()
    return run, d.t_s.groupby(run).transform("min")


def split(d):
    """A frames table's calibration frames and held test frames (see `load`)."""
    d["run"], d["start"] = holds(d)
    d = d[d.horizontal.notna()]
    cal = d[d.phase == "calibration"].groupby("run").tail(FRAMES_PER_ACTION)
    held = d[(d.phase != "calibration") & (d.t_s - d.start >= SETTLE_S) & ~d.eyes_closed.astype(bool)].copy()
    held["posed"] = held.phase == "posed"
    return cal, held


def terms(x, dy, dp):
    """PoseCompensation::terms, one row per frame."""
    return np.stack([dy, dp, dy * x[:, 0], dp * x[:, 0], dy * x[:, 1], dp * x[:, 1],
                     dy * dy, dp * dp, dy * dp, dy * x[:, 2], dp * x[:, 2]], axis=1)


def compensate(g, head0, center, w, terms=terms):
    X = g[FEATURES].values
    if w is None:
        return X
    dy = g.head_yaw_rad.values - head0[0]
    dp = g.head_pitch_rad.values - head0[1]
    return X - terms(X - center, dy, dp) @ w.T


def profile(cal, w, terms=terms):
    """Calibration::profile: reference pose and centre from the centre frames, then every
    action's compensated mean and spread."""
    c = cal[cal.intent == "center"]
    head0 = c[["head_yaw_rad", "head_pitch_rad"]].mean().values
    center = c[FEATURES].mean().values
    stats = {}
    for a in ACTIONS:
        X = compensate(cal[cal.intent == a], head0, center, w, terms)
        stats[a] = (X.mean(0), X.std(0))
    return head0, stats


def fit(cal, held, iterations=3, terms=terms, from_means=False):
    """The pose weights by least squares (with `from_means`, the terms are taken at each frame's
    intended action's calibrated mean instead of at its observed features)."""
    w = None
    for _ in range(iterations):
        rows, shifts = [], []
        for p, g in held[held.posed].groupby("person"):
            head0, stats = profile(cal[cal.person == p], w, terms)
            X = g[FEATURES].values
            center = stats["center"][0]
            means = np.array([stats[a][0] for a in g.intent])
            x = (means if from_means else X) - center
            rows.append(terms(x, g.head_yaw_rad.values - head0[0], g.head_pitch_rad.values - head0[1]))
            shifts.append(X - means)
        T, S = np.vstack(rows), np.vstack(shifts)
        w = np.stack([np.linalg.lstsq(T, S[:, k], rcond=None)[0] for k in range(4)])
    residual = S - T @ w.T
    return w, residual.std(0)


def accuracy(cal, held, w, nuisance):
    ok = []
    for p, g in held.groupby("person"):
        head0, stats = profile(cal[cal.person == p], w)
        pooled = np.maximum(np.sqrt(np.mean([s[1] ** 2 for s in stats.values()], axis=0)), NOISE_FLOOR)
        scale = np.sqrt(pooled ** 2 + np.asarray(nuisance) ** 2)
        X = compensate(g, head0, stats["center"][0], w)
        M = np.array([stats[a][0] for a in ACTIONS])
        D = np.sqrt((((X[:, None, :] - M[None]) / scale) ** 2).sum(-1))
        ok.append(pd.Series(np.array(ACTIONS)[D.argmin(1)] == g.intent.values, index=g.index))
    ok = pd.concat(ok)
    return 100 * ok[~held.posed].mean(), 100 * ok[held.posed].mean()


def main():
    eye = "--eye" in sys.argv[1:]
    args = [a for a in sys.argv[1:] if a != "--eye"]
    cal, held = load(args[0], eye)
    w, spread = fit(cal, held)
    prefix = "EYE_" if eye else ""
    for name, row in zip(["HORIZONTAL", "VERTICAL", "OPENNESS", "BROW"], w):
        print(f"const COEF_{prefix}{name}: [f32; POSE_TERMS] = [{', '.join(f'{v:.4}' for v in row)}];")
    print("residual sd (horizontal, vertical, openness, brow):", np.round(spread, 4))
    # The residuals are heavy-tailed (a far-turned eye at the lids' edge): the spread that
    # reads best is picked on the fitting persons, not taken from the sd.
    grid = itertools.product([0.01, 0.02, 0.03], [0.005, 0.01, 0.015, 0.02], [0.005, 0.01, 0.02], [0.003, 0.006, 0.01])
    nuisance = max(grid, key=lambda n: sum(accuracy(cal, held, w, n)))
    print("nuisance_sd:", list(nuisance), "(fitting persons: %.1f %.1f)" % accuracy(cal, held, w, nuisance))
    if len(args) > 1:
        tcal, theld = load(args[1], eye)
        print("held-out persons, per-frame nearest mean (frontal %, posed %):")
        print("  no compensation, calibrated spread only: %.1f %.1f" % accuracy(tcal, theld, None, [0] * 4))
        print("  compensated, with nuisance spread:       %.1f %.1f" % accuracy(tcal, theld, w, nuisance))


if __name__ == "__main__":
    main()
