#!/usr/bin/env python3
"""Replays the gaze filter (`ActionFilter` in src/gaze/classify.rs) on virtual pilots' frames
under other rules: how `FilterTuning::vote_share` (0.4) and the rule that ambiguous frames do
not vote were chosen, and what they cost.

    gazerace gaze eval --persons 16 --first-seed 101 --frontal-blocks 1 --nuisance \
        --posed-blocks 6 --engine litert --frames train.csv
    gazerace gaze eval --persons 5 --nuisance --first-seed 1 --engine litert \
        --frames test1.csv   # and 6, 11, …
    python3 scripts/gaze/filter_trials.py train.csv test1.csv [test6.csv …]

The filter only sees each frame's raw reading (`raw`, `rejected`, `eyes_closed`, no face when
the features are empty), so it can be replayed exactly from a `--frames` file: the script
first checks that its replay of the rule as shipped gives the file's own `filtered` column on
every frame. Then, per file, it prints the filtered accuracy (frontal %, posed %) and the
unmeant raise onsets, scored as `gaze eval` scores them (held frames: 0.35 s after the intent
changed, 0.9 s for a raise; a raise onset within 0.3 s after a meant raise is meant), of:

- the majority vote the filter had before (more than half the window, ambiguous frames voting
  `center`);
- a lower share with ambiguous frames still voting `center`;
- the rule as shipped (more than 0.4 of the clear readings, ambiguous frames not voting,
  nobody winning when they are half the window or more);
- the same with a shorter and a longer window.

The training file chose the rule; the test files are persons it never saw. Needs numpy and
pandas.
"""
import os
import sys
from collections import deque

import numpy as np
import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fit_pose as fp  # noqa: E402

ACTIONS = ["up", "down", "left", "right", "far-left", "far-right", "wide", "squint", "center", "raise"]
SETTLE_S, RAISE_SETTLE_S, RAISE_GRACE_S = 0.35, 0.9, 0.3  # src/virtual_pilot/eval.rs
# FilterTuning::default(), with the two rules this script varies.
SHIPPED = dict(window_s=0.3, vote_share=0.4, ambiguous_votes=False, raise_hold_s=0.7, blink_max_s=0.4)
RULES = [
    ("majority, ambiguous votes center (before)", dict(SHIPPED, vote_share=0.5, ambiguous_votes=True)),
    ("share 0.4, ambiguous votes center", dict(SHIPPED, ambiguous_votes=True)),
    ("share 0.4, ambiguous does not vote (shipped)", SHIPPED),
    ("the same, window 0.25 s", dict(SHIPPED, window_s=0.25)),
    ("the same, window 0.35 s", dict(SHIPPED, window_s=0.35)),
]


def replay(g, window_s, vote_share, ambiguous_votes, raise_hold_s, blink_max_s):
    """`ActionFilter::update` over one person's frames in time order: the filtered actions
    (None: no face)."""
    out, window, since, raise_since, closed_since = "center", deque(), None, None, None
    flown = []
    face = g.horizontal.notna().values
    closed = g.eyes_closed.astype(bool).values
    for t, raw, rejected, has_face, shut in zip(g.t_s.values, g.raw.values, g.rejected.values, face, closed):
        if not has_face:
            out, since, raise_since, closed_since = "center", None, None, None
            window.clear()
            flown.append(None)
            continue
        if shut:
            closed_since = t if closed_since is None else closed_since
            if t - closed_since > blink_max_s:
                out, since, raise_since = "center", None, None
                window.clear()
            flown.append(out)
            continue
        closed_since = None
        votes = ambiguous_votes or rejected != "ambiguous"
        window.append((t, raw if votes else None))
        while window and t - window[0][0] >= window_s - 1e-9:
            window.popleft()
        since = t if since is None else since
        if t - since >= window_s / 2 - 1e-9:
            clear = [a for _, a in window if a is not None]
            vote = "center"
            if clear and 2 * len(clear) >= len(window):
                counts = {a: clear.count(a) for a in set(clear)}
                top = max(counts.values())
                best = next(a for a in [out, "center"] + ACTIONS if counts.get(a) == top)
                if top > vote_share * len(clear):
                    vote = best
            if vote == "raise":
                raise_since = t if raise_since is None else raise_since
                if t - raise_since >= raise_hold_s - 1e-9:
                    out = "raise"
            else:
                raise_since, out = None, vote
        flown.append(out)
    return flown


def test_frames(path):
    """A `--frames` file's frames after calibration, each with its time since its intent began."""
    d = pd.read_csv(path)
    d["age_s"] = d.t_s - fp.holds(d)[1]
    return d[d.phase != "calibration"].copy()


def filtered(d, rule):
    return pd.Series(sum((replay(g, **rule) for _, g in d.groupby("person", sort=False)), []), index=d.index)


def score(d, flown):
    """Filtered accuracy, frontal and posed (%), and unmeant raise onsets, as `gaze eval`."""
    # The eval's clock reaches a raise's 0.9 s just after its 27th frame (sums of 1/30 s).
    settle = np.where(d.intent == "raise", RAISE_SETTLE_S, SETTLE_S) + 1e-6
    held = (d.age_s >= settle) & flown.notna()
    right = flown == d.intent
    acc = [100 * right[held & (d.phase == p)].mean() for p in ["frontal", "posed"]]
    onsets = 0
    for _, g in d.assign(flown=flown).groupby("person", sort=False):
        last, meant = None, None
        for t, intent, a in zip(g.t_s, g.intent, g.flown):
            meant = t if intent == "raise" else meant
            if a == "raise" and last != "raise" and (meant is None or t - meant > RAISE_GRACE_S):
                onsets += 1
            last = a
    return acc[0], acc[1], onsets


def main():
    for path in sys.argv[1:]:
        d = test_frames(path)
        same = (filtered(d, SHIPPED).fillna("none") == d.filtered.fillna("none")).mean()
        print(f"{path}: the replay of the shipped rule agrees with the file's filtered action on {100 * same:.2f} % of frames")
        for name, rule in RULES:
            print("  %-46s frontal %5.1f %%  posed %5.1f %%  false raises %d" % ((name,) + score(d, filtered(d, rule))))


if __name__ == "__main__":
    main()
