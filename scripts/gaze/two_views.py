#!/usr/bin/env python3
"""Fits one landmark model's whole `tuning::LandmarkFit` (both views' pose compensation, the
nuisance spread and the eye view's spread per action) and measures it the way the classifier
reads: `raise` in the face-mesh view with its margin, the other nine actions in the eye view.
What `LandmarkFit::attention` was made with:

    gazerace gaze eval --persons 16 --first-seed 101 --frontal-blocks 1 --nuisance \
        --posed-blocks 6 --engine litert-one --frames train.csv
    gazerace gaze eval --persons 5 --first-seed 1 --nuisance --engine litert-one \
        --frames test1.csv   # and 6, 11, 16, 21
    python3 scripts/gaze/two_views.py --prefix ATTENTION_ --from-means train.csv [test1.csv …]

and the two models' spread per action (their weights and nuisance spread are `fit_pose.py`'s,
which this reproduces on the same frames, read with `--engine litert`):

    gazerace gaze eval --persons 16 --first-seed 101 --frontal-blocks 1 --nuisance \
        --posed-blocks 6 --engine litert --frames train.csv
    python3 scripts/gaze/two_views.py --nuisance 0.02,0.02,0.01,0.003 train.csv [tests …]

The weights are `fit_pose.py`'s and `fit_pose.py --eye`'s (least squares on the fitting
persons' held posed frames; with `--from-means`, the terms taken at each frame's intended
action's calibrated mean rather than at its measured features, which reads the single model
better and the two models worse). The eye view's spread per action is the nuisance spread
scaled, per feature, by how much more or less that action's compensated features spread on
the fitting persons' posed frames than all ten actions' do in the root mean square (the
median absolute deviation of each action's residuals from its calibrated mean, taken about
their median, as the residuals are heavy-tailed: `LandmarkFit::eye_nuisance_sd_by_action`;
`raise`'s row is fitted too, though the eye view never reads it). The nuisance
spread, one for both views as the classifier takes it, is the value of a small grid that
reads the fitting persons best (frontal % + posed %, per frame), unless `--nuisance` gives
it. It prints the Rust constants for `src/tuning/fits.rs`, then per file (the fitting persons
first) the per-frame accuracy frontal and posed, the share of held `raise` frames read
`raise`, and the frames read `raise` that were meant as another action, with the spread per
action and then without it (one spread for all, as before December 24). Held frames are those
`fit_pose.py` scores (0.35 s after the intent changed, eyes open); the temporal filter is not
modelled (`gazerace gaze eval` gives the filtered figures). Last, for candidates of
`LandmarkFit::closed_of_squint`, the share of the fitting persons' frames whose openness is
below that share of their calibrated squint's: of the blink frames (the rendered upper lid
under 0.3) and of the others, all and held far-right. Needs numpy and pandas.
"""
import itertools
import os
import sys

import numpy as np
import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fit_pose as fp  # noqa: E402

ACTIONS = fp.ACTIONS
RAISE = ACTIONS.index("raise")
REJECT_SD = 8.0  # ClassifierTuning::reject_distance_sd
AMBIGUITY_SD = 0.05  # ClassifierTuning::ambiguity_margin_sd
RAISE_MARGIN_SD = 0.5  # ClassifierTuning::raise_margin_sd
GRID = list(itertools.product([0.02, 0.03], [0.01, 0.015, 0.02], [0.01, 0.02], [0.003, 0.006, 0.01]))


def views(path):
    """A frames file in both views: (calibration, held) for the face-mesh view and the eye view."""
    return fp.load(path), fp.load(path, eye=True)


def distances(g, cal_p, w, nuisance):
    """Distances of frames `g` to each calibrated action, in the classifier's spreads
    (`nuisance`: one spread per feature, or one row per action in `ACTIONS` order)."""
    head0, stats = fp.profile(cal_p, w)
    pooled = np.maximum(np.sqrt(np.mean([s[1] ** 2 for s in stats.values()], axis=0)), fp.NOISE_FLOOR)
    scale = np.hypot(pooled, np.broadcast_to(nuisance, (len(ACTIONS), 4)))
    X = fp.compensate(g, head0, stats["center"][0], w)
    M = np.array([stats[a][0] for a in ACTIONS])
    return np.sqrt((((X[:, None, :] - M[None]) / scale[None]) ** 2).sum(-1))


def action_shape(cal, held, w):
    """Per action (rows in `ACTIONS` order) and feature, how much more or less its compensated
    features spread on the posed held frames than all actions' do: the median absolute
    deviation (about their median) of each action's residuals from its calibrated mean, over
    the root mean square of those."""
    resid = {a: [] for a in ACTIONS}
    for p, g in held[held.posed].groupby("person"):
        head0, stats = fp.profile(cal[cal.person == p], w)
        X = fp.compensate(g, head0, stats["center"][0], w)
        for a in ACTIONS:
            m = g.intent.values == a
            resid[a].append(X[m] - stats[a][0])
    mad = np.array([1.4826 * np.median(np.abs(r - np.median(r, 0)), 0)
                    for r in (np.vstack(resid[a]) for a in ACTIONS)])
    return mad / np.sqrt((mad ** 2).mean(0))


def read(mesh, eye):
    """Classifier::read on each frame's distances in the two views."""
    out = []
    for dm, de in zip(mesh, eye):
        o = np.argsort(dm)
        if o[0] == RAISE and dm[o[0]] <= REJECT_SD and dm[o[1]] - dm[o[0]] >= RAISE_MARGIN_SD:
            out.append("raise")
            continue
        de = de.copy()
        de[RAISE] = np.inf
        o = np.argsort(de)
        best = ACTIONS[o[0]]
        if de[o[0]] > REJECT_SD or (best != "center" and de[o[1]] - de[o[0]] < AMBIGUITY_SD):
            best = "center"
        out.append(best)
    return np.array(out)


def score(data, w_mesh, w_eye, nuisance, shape):
    """(frontal %, posed %, raise recall %, false raise frames) on one file's held frames, the
    eye view's spread per action `nuisance` × `shape`."""
    (cal_m, held_m), (cal_e, held_e) = data
    rows = []
    for p, g in held_m.groupby("person"):
        ge = held_e.loc[g.index]
        r = read(distances(g, cal_m[cal_m.person == p], w_mesh, nuisance),
                 distances(ge, cal_e[cal_e.person == p], w_eye, nuisance * shape))
        rows.append(pd.DataFrame({"ok": r == g.intent.values, "posed": g.posed.values,
                                  "read_raise": r == "raise", "meant_raise": g.intent.values == "raise"}))
    s = pd.concat(rows, ignore_index=True)
    recall = (s.read_raise & s.meant_raise).sum() / max(s.meant_raise.sum(), 1)
    return (100 * s[~s.posed].ok.mean(), 100 * s[s.posed].ok.mean(), 100 * recall,
            int((s.read_raise & ~s.meant_raise).sum()))


def closed_shares(path):
    """Per candidate share of the squint's openness: blink frames, open frames and open
    far-right frames flagged as closed."""
    d = pd.read_csv(path)
    cal = d[d.phase == "calibration"]
    squint = cal[cal.intent == "squint"].groupby("person").openness.apply(
        lambda s: s.dropna().tail(fp.FRAMES_PER_ACTION).mean())
    t = d[(d.phase != "calibration") & d.openness.notna()]
    share = t.openness / t.person.map(squint)
    blink = t.upper_lid < 0.3
    far_right = ~blink & (t.intent == "far-right")
    for c in [0.35, 0.4, 0.45, 0.5, 0.6, 0.7]:
        closed = share < c
        print(f"  {c:.2f}: blink {100 * closed[blink].mean():.0f} %, open {100 * closed[~blink].mean():.2f} %,"
              f" far-right {100 * closed[far_right].mean():.1f} %")


def main():
    args = sys.argv[1:]
    prefix, nuisance = "", None
    if "--prefix" in args:
        i = args.index("--prefix")
        prefix = args[i + 1]
        del args[i:i + 2]
    if "--nuisance" in args:
        i = args.index("--nuisance")
        nuisance = tuple(float(v) for v in args[i + 1].split(","))
        del args[i:i + 2]
    from_means = "--from-means" in args
    args = [a for a in args if a != "--from-means"]
    train = views(args[0])
    (cal_m, held_m), (cal_e, held_e) = train
    w_mesh, _ = fp.fit(cal_m, held_m, from_means=from_means)
    w_eye, _ = fp.fit(cal_e, held_e, from_means=from_means)
    shape = action_shape(cal_e, held_e, w_eye)
    if nuisance is None:
        nuisance = max(GRID, key=lambda n: sum(score(train, w_mesh, w_eye, np.array(n), shape)[:2]))
    for view, w in [("", w_mesh), ("EYE_", w_eye)]:
        for name, row in zip(["HORIZONTAL", "VERTICAL", "OPENNESS", "BROW"], w):
            print(f"const COEF_{prefix}{view}{name}: [f32; POSE_TERMS] = [{', '.join(f'{v:.4}' for v in row)}];")
    print(f"const {prefix}NUISANCE_SD: [f32; 4] = [{', '.join(str(v) for v in nuisance)}];")
    rows = ", ".join("[" + ", ".join(f"{v:.4}" for v in row) + "]" for row in np.array(nuisance) * shape)
    print(f"const {prefix}EYE_NUISANCE_SD_BY_ACTION: [[f32; 4]; 10] = [{rows}];")
    print("per frame: frontal %, posed %, raise read as raise %, false raise frames"
          " (with the spread per action; without it)")
    for path, data in [(args[0], train)] + [(a, views(a)) for a in args[1:]]:
        f, p, r, fr = score(data, w_mesh, w_eye, np.array(nuisance), shape)
        f0, p0, r0, fr0 = score(data, w_mesh, w_eye, np.array(nuisance), np.ones_like(shape))
        print(f"  {path}: {f:.1f} {p:.1f} {r:.0f} {fr}; {f0:.1f} {p0:.1f} {r0:.0f} {fr0}")
    print("closed below this share of the squint's openness (fitting persons):")
    closed_shares(args[0])


if __name__ == "__main__":
    main()
