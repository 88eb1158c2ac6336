#!/usr/bin/python3
"""Trains the gait recogniser: a linear softmax from the windowed expression cues of the actors' labelled
walks (relative to each dataset's neutral reference) to the six presets and Neutral.

    build/release/bin/eemc recogniser-features -o /tmp/recogniser.csv
    /usr/bin/python3 tools/train/train_recogniser.py /tmp/recogniser.csv -o models/recogniser.json \
        --report models/RECOGNISER.md

The training split is every emotional take and the neutral walks' odd takes (the even ones are the walks
whose edits `eemc evaluate-edits` judges). Every clip weighs the same within its class and every class the
same in total, so the many dataset-2 takes do not outvote the two takes of the dataset-1 emotions. The L2
strength is chosen by leave-one-clip-out over the training clips (a clip's reading is the mean of its
windows' probabilities, as the C++ recogniser reads it); that measure, per class, is the ceiling the
report and the model's meta carry. Needs numpy only.
"""
import argparse
import csv
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import eemc_export as ex  # noqa: E402

CLASSES = ["Neutral", "Sad", "Confident", "Tired", "Afraid", "Angry", "Happy"]
FIRST_CUE_COLUMN = 8
L2_CHOICES = [0.1, 0.3, 1.0]


def read_windows(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    if header[:FIRST_CUE_COLUMN] != ["clip", "dataset", "content", "class", "split", "window", "first_frame", "frames"]:
        sys.exit(f"{path}: not an `eemc recogniser-features` CSV (header {header[:FIRST_CUE_COLUMN]})")
    cues = header[FIRST_CUE_COLUMN:]
    x = np.array([[float(v) for v in r[FIRST_CUE_COLUMN:]] for r in body])
    y = np.array([CLASSES.index(r[3]) for r in body])
    clip = np.array([r[0] for r in body])
    train = np.array([r[4] == "train" for r in body])
    content = np.array([r[2] for r in body])
    return cues, x, y, clip, train, content


def balanced_weights(y, clip):
    """Each clip weighs the same within its class, each class the same in total."""
    w = np.zeros(len(y))
    for c in np.unique(y):
        clips = np.unique(clip[y == c])
        for k in clips:
            m = clip == k
            w[m] = 1.0 / (m.sum() * len(clips))
    return w / w.sum() * len(np.unique(y))


def fit_softmax(z, y, w, l2, iterations=40, start=None):
    """Newton's method on the weighted multinomial log-loss plus l2 * |W|^2 / 2 (bias free), from `start`
    (weights, bias) when given."""
    n, d = z.shape
    k = len(CLASSES)
    a = np.hstack([z, np.ones((n, 1))])
    theta = np.zeros((k, d + 1)) if start is None else np.hstack([start[0], start[1][:, None]])
    reg = np.full(d + 1, l2)
    reg[-1] = 1e-8
    for _ in range(iterations):
        logits = a @ theta.T
        logits -= logits.max(axis=1, keepdims=True)
        p = np.exp(logits)
        p /= p.sum(axis=1, keepdims=True)
        onehot = np.eye(k)[y]
        grad = ((p - onehot) * w[:, None]).T @ a + theta * reg
        s = w[:, None, None] * p[:, :, None] * (np.eye(k)[None, :, :] - p[:, None, :])
        hess = np.einsum("nij,na,nb->iajb", s, a, a, optimize=True).reshape(k * (d + 1), k * (d + 1))
        hess += np.diag(np.tile(reg, k))
        step = np.linalg.solve(hess + 1e-9 * np.eye(hess.shape[0]), grad.ravel())
        theta -= step.reshape(k, d + 1)
        if np.abs(step).max() < 1e-7:
            break
    return theta[:, :d], theta[:, d]


def clip_readings(z, clip, weights, bias):
    logits = z @ weights.T + bias
    logits -= logits.max(axis=1, keepdims=True)
    p = np.exp(logits)
    p /= p.sum(axis=1, keepdims=True)
    out = {}
    for k in np.unique(clip):
        out[k] = p[clip == k].mean(axis=0)
    return out


def per_class_accuracy(readings, truth):
    hits, totals = np.zeros(len(CLASSES)), np.zeros(len(CLASSES))
    for k, p in readings.items():
        totals[truth[k]] += 1
        hits[truth[k]] += int(np.argmax(p) == truth[k])
    return hits, totals


def leave_one_clip_out(z, y, clip, l2):
    """Each clip read by a fit without it (started from the fit with it: Newton then needs few steps)."""
    truth = {k: y[clip == k][0] for k in np.unique(clip)}
    full = fit_softmax(z, y, balanced_weights(y, clip), l2)
    readings = {}
    for k in np.unique(clip):
        m = clip != k
        wts, b = fit_softmax(z[m], y[m], balanced_weights(y[m], clip[m]), l2, start=full)
        readings.update(clip_readings(z[~m], clip[~m], wts, b))
    return per_class_accuracy(readings, truth)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("features", help="the CSV `eemc recogniser-features` wrote")
    ap.add_argument("-o", "--output", required=True, help="the recogniser to write (eemc-mlp JSON)")
    ap.add_argument("--report", help="write the training report (markdown) there")
    args = ap.parse_args()

    cues, x, y, clip, train, content = read_windows(args.features)
    xt, yt, ct = x[train], y[train], clip[train]
    mean = xt.mean(axis=0)
    std, _ = ex.guard_std(mean, xt.std(axis=0))
    zt = (xt - mean) / std

    scores = []
    for l2 in L2_CHOICES:
        hits, totals = leave_one_clip_out(zt, yt, ct, l2)
        scores.append((np.mean(hits / np.maximum(totals, 1)), l2, hits, totals))
        print(f"l2 {l2}: leave-one-clip-out mean class accuracy {scores[-1][0]:.3f}", file=sys.stderr)
    best = max(scores, key=lambda s: (s[0], s[1]))
    l2 = best[1]
    weights, bias = fit_softmax(zt, yt, balanced_weights(yt, ct), l2)

    zh = (x[~train] - mean) / std
    truth = {k: y[clip == k][0] for k in np.unique(clip[~train])}
    held = per_class_accuracy(clip_readings(zh, clip[~train], weights, bias), truth)

    meta = {"model": "eemc gait recogniser", "classes": CLASSES, "inputs": cues, "l2": l2,
            "training_clips": int(len(np.unique(ct))), "training_windows": int(len(yt)),
            "ceiling_hits": [int(v) for v in best[2]], "ceiling_clips": [int(v) for v in best[3]],
            "tool": "tools/train/train_recogniser.py"}
    ex.export_mlp_layers([(weights, bias, "identity")], args.output, input_mean=mean, input_std=std, meta=meta)

    lines = ["# The gait recogniser", "",
             "Written by `tools/train/train_recogniser.py` from `eemc recogniser-features` (docs/evaluation-notes.md, Legibility).",
             f"A linear softmax over {len(cues)} windowed expression cues relative to the dataset's neutral reference;",
             f"L2 {l2} chosen by leave-one-clip-out over the {len(np.unique(ct))} training clips ({len(yt)} windows): every",
             "emotional take and the neutral walks' odd takes. *Left out*: each training clip read by a recogniser trained",
             "without it (the ceiling evaluate-edits quotes); *held out*: the neutral walks' even takes, never trained on.",
             "", "| class | left out, named rightly | held out, named rightly |", "|---|---|---|"]
    for c, name in enumerate(CLASSES):
        h = f"{int(held[0][c])}/{int(held[1][c])}" if held[1][c] else "-"
        lines.append(f"| {name} | {int(best[2][c])}/{int(best[3][c])} | {h} |")
    lines.append("")
    text = "\n".join(lines)
    if args.report:
        with open(args.report, "w") as f:
            f.write(text)
    print(text)


if __name__ == "__main__":
    main()
