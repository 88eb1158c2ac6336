#!/usr/bin/python3
"""Rebuilds every shipped EEMC model from the Bandai-Namco locomotion data, and writes the report.

    /usr/bin/python3 tools/train/train.py [--data DIR] [--eemc BUILD/bin/eemc] [--out models] [--quick]

Steps (docs/training.md): features by our own `eemc features` (never re-implemented here), labels by
docs/method.md (Emotion labels), a clip-level held-out evaluation (20 % of clips, stratified by label) with a grouped
randomised hyper-parameter search, a row-level split for comparison with the paper, the autoencoder,
the latent and direct generators, and finally the shipped models trained on every labelled clip with
the chosen hyper-parameters. Everything is seeded; models/REPORT.md and models/metrics.json are
written by this script only.

Runs with Debian's interpreter and packages only: python3-xgboost, python3-sklearn, python3-numpy.
"""
import argparse
import concurrent.futures
import datetime
import json
import os
import random
import re
import subprocess
import sys
import tempfile
import time
import types

import numpy as np
import xgboost as xgb
from sklearn.model_selection import GroupKFold

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import eemc_export as ex  # noqa: E402
from autoencoder import Autoencoder  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# A clip's content is its name's text before the first underscore after the dataset, as the C++ side
# parses it (parseDatasetClipName): a turning walk is content "walk-turn-left", its own content, and
# "walk" alone is a straight walk (what `eemc variants` counts as a walk and `eemc learn-expression` learns from).
CONTENTS = ("walk", "walk-turn-left", "run", "dash")
WALK, TURN = "walk", "walk-turn-left"
AXES = ("pleasure", "arousal", "dominance")
NAME_RE = re.compile(r"^dataset-(\d)_([a-z-]+)_([a-z-]+)_(\d+)\.bvh$")

# Randomised-search space for every forest (classifier axes); documented in docs/training.md.
SEARCH_SPACE = {
    "n_estimators": [150, 250, 400],
    "max_depth": [4, 5, 6, 7, 8],
    "learning_rate": [0.03, 0.05, 0.08, 0.12],
    "subsample": [0.6, 0.75, 0.9, 1.0],
    "colsample_bytree": [0.5, 0.7, 0.85, 1.0],
    "min_child_weight": [1, 3, 8, 16],
    "reg_lambda": [0.5, 1.0, 3.0, 10.0],
    "class_weight_power": [0.0, 0.5, 1.0],  # rows weighted by (clips of their label)^-power
}
DEFAULT_PARAMS = {"n_estimators": 400, "max_depth": 8, "learning_rate": 0.05, "subsample": 1.0,
                  "colsample_bytree": 1.0, "min_child_weight": 1, "reg_lambda": 1.0, "class_weight_power": 0.0}
GENERATOR_PARAMS = {"n_estimators": 200, "max_depth": 5, "learning_rate": 0.08, "subsample": 0.9,
                    "colsample_bytree": 1.0, "min_child_weight": 3, "reg_lambda": 1.0}
DIRECT_PARAMS = {"n_estimators": 120, "max_depth": 4, "learning_rate": 0.1, "subsample": 0.9,
                 "colsample_bytree": 1.0, "min_child_weight": 3, "reg_lambda": 1.0}
QUICK_PARAMS = {"n_estimators": 20, "max_depth": 3, "learning_rate": 0.3, "subsample": 1.0,
                "colsample_bytree": 1.0, "min_child_weight": 1, "reg_lambda": 1.0, "class_weight_power": 0.0}


def log(msg):
    print(f"[train {time.strftime('%H:%M:%S')}] {msg}", flush=True)


def style_to_label():
    table = {}
    for key, display, styles, p, a, d in ex.emotion_labels():
        for s in styles:
            table[s] = (key, display, (p, a, d))
    return table


def find_clips(data_dir):
    labels = style_to_label()
    clips, skipped = [], {}
    for ds in ("dataset-1", "dataset-2"):
        folder = os.path.join(data_dir, ds, "data")
        if not os.path.isdir(folder):
            raise SystemExit(f"train: {folder} not found (set --data or EEMC_DATA)")
        for name in sorted(os.listdir(folder)):
            m = NAME_RE.match(name)
            if not m or m.group(2) not in CONTENTS:
                continue
            style = f"{m.group(1)}-{m.group(3)}"
            if style not in labels:
                skipped[style] = skipped.get(style, 0) + 1
                continue
            key, display, pad = labels[style]
            clips.append({"path": os.path.join(folder, name), "name": name[:-4], "dataset": int(m.group(1)),
                          "content": m.group(2), "style": style, "label": key, "display": display, "pad": pad})
    return clips, skipped


def extract_features(eemc, clips, jobs, workdir):
    """Runs `eemc features` on every clip (a constructed variant's with --variant); returns per clip an
    (n, 25) float64 array."""
    def one(clip):
        variant = clip.get("variant", "original")
        out = os.path.join(workdir, clip["name"] + "." + re.sub(r"[^a-z0-9]", "_", variant) + ".csv")
        cmd = [eemc, "features", clip["path"], "-o", out] + ([] if variant == "original" else ["--variant", variant])
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"eemc features {clip['path']} failed: {r.stderr.strip()}")
        with open(out) as f:
            header = f.readline().strip().split(",")
        if header[2:] != ex.LMA_FEATURE_NAMES:
            raise RuntimeError(f"{out}: feature header does not match lma-v1")
        rows = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
        # The CSV's 9 digits name float32 values; train on exactly those floats, as eemc sees them at
        # run time. (Split thresholds sit on data values, so a 1e-8 difference can flip a branch.)
        return rows[:, 2:].astype(np.float32).astype(np.float64)
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(one, clips))


def stratified_clip_split(clips, fraction, rng):
    """Per label, `fraction` of its clips (at least one when it has two or more) go to the held-out set."""
    by_label = {}
    for i, c in enumerate(clips):
        by_label.setdefault(c["label"], []).append(i)
    test = []
    for label in sorted(by_label):
        idx = by_label[label][:]
        rng.shuffle(idx)
        k = int(round(fraction * len(idx)))
        if len(idx) >= 2:
            k = max(1, k)
        test += idx[:k]
    return sorted(set(range(len(clips))) - set(test)), sorted(test)


def row_weights(label_of_row, clips_per_label, power):
    if power == 0.0:
        return None
    w = np.array([clips_per_label[l] ** -power for l in label_of_row], dtype=np.float64)
    return w / w.mean()


def fit_forest(X, y, params, seed, weight=None, nthread=1):
    p = {k: v for k, v in params.items() if k != "class_weight_power"}
    booster_params = {"objective": "reg:squarederror", "max_depth": p["max_depth"], "eta": p["learning_rate"],
                      "subsample": p["subsample"], "colsample_bytree": p["colsample_bytree"],
                      "min_child_weight": p["min_child_weight"], "lambda": p["reg_lambda"], "seed": seed,
                      "nthread": nthread, "tree_method": "hist", "base_score": float(np.average(y, weights=weight))}
    d = xgb.DMatrix(X, label=y, weight=weight, nthread=nthread, feature_names=input_names(X.shape[1]))
    return xgb.train(booster_params, d, num_boost_round=p["n_estimators"])


def input_names(columns):
    """Classifier inputs: the 25 features of the window, then (with context) their mean over the last
    windows. Generator forests take PAD (3 columns) and are left unnamed."""
    if columns == 25:
        return ex.LMA_FEATURE_NAMES
    if columns == 50:
        return ex.LMA_FEATURE_NAMES + ["context_mean_" + n for n in ex.LMA_FEATURE_NAMES]
    return None


def context_means(feats, windows):
    """Per clip, the mean of each window's features over it and the windows - 1 before it (fewer at the
    start of a clip), as the runtime's FeatureContext computes it while streaming."""
    out = []
    for f in feats:
        c = np.cumsum(np.vstack([np.zeros((1, f.shape[1])), f]), axis=0)
        idx = np.arange(1, len(f) + 1)
        lo = np.maximum(0, idx - windows)
        out.append((c[idx] - c[lo]) / (idx - lo)[:, None])
    return out


def classifier_input(Z, ZC):
    return Z if ZC is None else np.hstack([Z, ZC]).astype(np.float32)


def predict(booster, X):
    return booster.predict(xgb.DMatrix(X, feature_names=booster.feature_names), validate_features=False)


CLIP_FINAL_WARMUP = 6  # the runtime's ClipFinalPad::kWarmupKeyframes


def clip_final(preds):
    """The clip-final rule (docs/method.md, Classifier) for one axis of one clip's window predictions,
    in keyframe order: past two seconds, the first second's keyframes are left out."""
    preds = np.asarray(preds, dtype=np.float64)
    if preds.size > 2 * CLIP_FINAL_WARMUP:
        preds = preds[CLIP_FINAL_WARMUP:]
    if preds.size == 0:
        return 0.0
    if preds.size == 1:
        return float(preds[0])
    order = np.argsort(-np.abs(preds), kind="stable")
    signs = np.where(preds >= 0, 1, -1)
    pos, neg = int((signs > 0).sum()), int((signs < 0).sum())
    majority = 1 if pos > neg else (-1 if neg > pos else 0)
    if majority != 0:
        for i in order[:3]:
            if signs[i] == majority:
                rest = np.delete(preds, i)
                return float(0.5 * preds[i] + 0.5 * rest.mean())
    return float(preds.mean())


def label_margin(pad):
    """How much nearer the reading is to its nearest display label than to the next one (the
    runtime's Classification::labelMargin)."""
    best = {}
    for _, display, _, p, a, d in ex.emotion_labels():
        dist = float(np.linalg.norm(np.asarray(pad) - np.array([p, a, d])))
        best[display] = min(best.get(display, dist), dist)
    first, second = sorted(best.values())[:2]
    return second - first


MARGIN_BINS = [0.0, 0.05, 0.1, 0.15, 0.2, 0.3, float("inf")]
MARGIN_THRESHOLDS = [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3]


def live_reliability(pred, clip_of_row, clips, window=10):
    """Every live reading of the held-out clips from their 10th keyframe on (the mean of the last 10
    keyframes' PAD, as the runtime streams it): its label margin and whether its nearest display
    label is the clip's. Returns the reliability table by margin and the precision above each
    threshold."""
    readings = []
    for ci in sorted(set(clip_of_row.tolist())):
        rows = pred[clip_of_row == ci]
        for k in range(window - 1, len(rows)):
            live = rows[k - window + 1:k + 1].mean(axis=0)
            readings.append((label_margin(live), nearest_label(live)[1] == clips[ci]["display"]))
    table = []
    for lo, hi in zip(MARGIN_BINS[:-1], MARGIN_BINS[1:]):
        sel = [r for m, r in readings if lo <= m < hi]
        table.append({"from": lo, "to": hi if np.isfinite(hi) else None, "readings": len(sel),
                      "right": float(np.mean(sel)) if sel else None})
    above = []
    for t in MARGIN_THRESHOLDS:
        sel = [r for m, r in readings if m >= t]
        above.append({"margin": t, "share_of_readings": len(sel) / max(1, len(readings)),
                      "right": float(np.mean(sel)) if sel else None})
    return {"readings": len(readings), "by_margin": table, "above": above}


def nearest_label(pad):
    best = None
    for key, display, _, p, a, d in ex.emotion_labels():
        dist = float(np.linalg.norm(np.asarray(pad) - np.array([p, a, d])))
        if best is None or dist < best[2]:
            best = (key, display, dist)
    return best


def search_axis(X, y, groups, labels, clips_per_label, n_iter, folds, seed, axis_name, scored, budget=None):
    """Randomised search with grouped K-fold (groups = clips; a variant is in its original's group),
    scored on the original clips' rows of each validation fold (`scored`). With `budget` = (trees,
    depth), every candidate stays within trees x 2^depth and the untuned baseline has that many trees
    of that depth. Returns (best params, cv MAE, all trials)."""
    rng = np.random.default_rng(seed)
    limit = None if budget is None else budget[0] * 2 ** budget[1]
    within_budget = lambda p: limit is None or p["n_estimators"] * 2 ** p["max_depth"] <= limit  # noqa: E731
    baseline = DEFAULT_PARAMS if within_budget(DEFAULT_PARAMS) else dict(DEFAULT_PARAMS, n_estimators=budget[0], max_depth=budget[1])
    candidates = [dict(baseline)]
    while len(candidates) < n_iter + 1:
        c = {k: v[int(rng.integers(len(v)))] for k, v in SEARCH_SPACE.items()}
        if within_budget(c):
            candidates.append(c)
    gkf = GroupKFold(n_splits=folds)
    trials = []
    for ci, params in enumerate(candidates):
        errs = []
        for tr, va in gkf.split(X, y, groups):
            w = row_weights(labels[tr], clips_per_label, params["class_weight_power"])
            b = fit_forest(X[tr], y[tr], params, seed, w)
            va = va[scored[va]]
            errs.append(float(np.mean(np.abs(predict(b, X[va]) - y[va]))))
        trials.append({"params": params, "cv_mae": float(np.mean(errs))})
        log(f"  search {axis_name} {ci + 1}/{len(candidates)}: cv MAE {np.mean(errs):.4f} {params}")
    # Prefer small models: the cheapest candidate (trees x 2^depth) within 2 % of the best CV error.
    best_mae = min(t["cv_mae"] for t in trials)
    good = [t for t in trials if t["cv_mae"] <= 1.02 * best_mae]
    best = min(good, key=lambda t: (t["params"]["n_estimators"] * 2 ** t["params"]["max_depth"], t["cv_mae"]))
    return best["params"], best["cv_mae"], trials


def evaluate_classifier(models, Xte, yte, clip_of_row, clips):
    pred = np.stack([predict(models[a], Xte) for a in range(3)], axis=1)
    mae = np.mean(np.abs(pred - yte), axis=0)
    row_octant = float(np.mean(np.all(np.sign(pred + 1e-12) == np.sign(yte + 1e-12), axis=1)))
    per_clip = []
    for ci in sorted(set(clip_of_row.tolist())):
        rows = clip_of_row == ci
        final = np.array([clip_final(pred[rows, a]) for a in range(3)])
        key, display, dist = nearest_label(final)
        truth = np.asarray(clips[ci]["pad"])
        per_clip.append({"clip": clips[ci]["name"], "content": clips[ci]["content"], "label": clips[ci]["label"],
                         "display": clips[ci]["display"], "final": final.tolist(), "predicted_label": key, "predicted_display": display,
                         "hit": display == clips[ci]["display"],
                         "octant_hit": bool(np.all(np.sign(final + 1e-12) == np.sign(truth + 1e-12)))})
    return pred, mae, row_octant, per_clip


def held_out_variants(models, CZ, group_of_row, variant_of_row, test_clips, checked, per_clip, clips):
    """For each checked variant, the held-out clips' clip-final readings of the variant against their
    originals': how often every axis stays within 0.1, and the nearest label's agreement."""
    by_name = {c["clip"]: c for c in per_clip}
    out = []
    test = set(test_clips)
    for v in checked:
        rows = np.isin(group_of_row, list(test)) & (variant_of_row == v)
        pred = np.stack([predict(models[a], CZ[rows]) for a in range(3)], axis=1)
        within, same, n, walks, walks_within, turns, turns_within = 0, 0, 0, 0, 0, 0, 0
        for src in sorted(set(group_of_row[rows].tolist())):
            sel = group_of_row[rows] == src
            final = np.array([clip_final(pred[sel, a]) for a in range(3)])
            original = by_name[clips[src]["name"]]
            d = float(np.max(np.abs(final - np.array(original["final"]))))
            within += d <= 0.1
            same += nearest_label(final)[1] == original["predicted_display"]
            n += 1
            if clips[src]["content"] == WALK:
                walks += 1
                walks_within += d <= 0.1
            elif clips[src]["content"] == TURN:
                turns += 1
                turns_within += d <= 0.1
        out.append({"name": v, "clips": n, "within_0.1": within / max(1, n), "same_label": same / max(1, n),
                    "walks": walks, "walks_within_0.1": walks_within / max(1, walks),
                    "turns": turns, "turns_within_0.1": turns_within / max(1, turns)})
    return out


def confusion(per_clip):
    names = sorted({d for _, d, *_ in ex.emotion_labels()})
    m = {t: {p: 0 for p in names} for t in names}
    for c in per_clip:
        m[c["display"]][c["predicted_display"]] += 1
    return names, m


def held_out_breakdown(per_clip, pred, yte, clip_of_row, clips):
    """The held-out clips' nearest-label accuracy (clip-final rule) and window MAE per content, for the
    neutral walks (straight and turning) and per label."""
    content_of_row = np.array([clips[ci]["content"] for ci in clip_of_row])
    label_of_row = np.array([clips[ci]["label"] for ci in clip_of_row])

    def group(name, content=None, label=None):
        cs = [c for c in per_clip if (content is None or c["content"] == content) and (label is None or c["label"] == label)]
        rows = np.ones(len(clip_of_row), dtype=bool)
        rows &= content_of_row == content if content else rows
        rows &= label_of_row == label if label else rows
        if not cs:
            return None
        g = {"name": name, "clips": len(cs), "hits": int(sum(c["hit"] for c in cs)),
             "mae": dict(zip(AXES, map(float, np.mean(np.abs(pred[rows] - yte[rows]), axis=0))))}
        turns = [c for c in cs if c["content"] == TURN]
        g["turns"], g["turn_hits"] = len(turns), int(sum(c["hit"] for c in turns))
        return g

    by_content = [group(c, content=c) for c in CONTENTS] + [group("neutral walks (straight)", content=WALK, label="neutral"),
                                                             group("neutral walks (turning)", content=TURN, label="neutral")]
    by_label = []
    for key, display, *_ in ex.emotion_labels():
        g = group(key, label=key)
        if g:
            by_label.append(dict(g, display=display))
    return {"by_content": [g for g in by_content if g], "by_label": by_label}


def generation_error(models, requests, generate, context):
    """Paper's metric: classify generated (standardised) features, MAE to the requested PAD. A generated
    vector stands for a steady motion, so with context it is also its own context mean."""
    z = generate(requests).astype(np.float32)
    x = classifier_input(z, z if context else None)
    got = np.stack([predict(models[a], x) for a in range(3)], axis=1)
    return np.mean(np.abs(got - requests), axis=0)


def slim_forest(src, dst):
    """XGBoost's JSON without what eemc never reads (gain, hessians, base weights, parents), thresholds
    and leaves written as the shortest decimal of their float32 value (which names the same float):
    about a third of the size, still parsed by eemc's loader. XGBoost itself keeps the full file."""
    with open(src) as f:
        model = json.load(f)
    for tree in model["learner"]["gradient_booster"]["model"]["trees"]:
        for field in ("loss_changes", "sum_hessian", "base_weights", "parents"):
            tree.pop(field, None)
        tree["split_conditions"] = [float(str(np.float32(v))) for v in tree["split_conditions"]]
    with open(dst, "w") as f:
        json.dump(model, f, separators=(",", ":"), allow_nan=False)


def export_forest(booster, path, role, slim=True):
    full = path + ".full.json"
    ex.export_xgboost(booster, full, role=role)
    if slim:
        slim_forest(full, path)
        os.remove(full)
    else:
        os.replace(full, path)


def train_generators(Xz_train, pad_train, ae_epochs, seed, quick, jobs):
    ae = Autoencoder(seed=seed)
    ae.fit(Xz_train, epochs=ae_epochs, batch=32)
    latent = ae.encode(Xz_train)
    gen_params = QUICK_PARAMS if quick else GENERATOR_PARAMS
    direct_params = QUICK_PARAMS if quick else DIRECT_PARAMS
    latent_models = [fit_forest(pad_train, latent[:, k], gen_params, seed + k, nthread=jobs) for k in range(latent.shape[1])]
    direct_models = [fit_forest(pad_train, Xz_train[:, j], direct_params, seed + 100 + j, nthread=jobs) for j in range(25)]
    return ae, latent_models, direct_models


def oof_predictions(X, y, groups, labels, clips_per_label, params_per_axis, seed, folds):
    out = np.zeros_like(y)
    for tr, va in GroupKFold(n_splits=folds).split(X, y, groups):
        for a in range(3):
            w = row_weights(labels[tr], clips_per_label, params_per_axis[a]["class_weight_power"])
            out[va, a] = predict(fit_forest(X[tr], y[tr, a], params_per_axis[a], seed + a, w), X[va])
    return out


def file_size(path):
    return os.path.getsize(path) if os.path.exists(path) else 0


PRESETS = [("Sad", (-0.6, -0.4, -0.3)), ("Confident", (0.3, 0.3, 0.9)), ("Tired", (0.1, -0.75, -0.25)),
           ("Afraid", (-0.6, 0.7, -0.8)), ("Angry", (-0.5, 0.8, 0.9)), ("Happy", (0.8, 0.5, 0.15)),
           ("Neutral", (0.05, -0.05, 0.0)), ("Proud", (0.4, 0.2, 0.35)), ("Active", (0.1, 0.6, 0.4))]


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default=os.environ.get("EEMC_DATA", os.path.join(ROOT, "..", "shared", "data", "bandai")))
    ap.add_argument("--eemc", default=os.path.join(ROOT, "build", "release", "bin", "eemc"))
    ap.add_argument("--out", default=os.path.join(ROOT, "models"))
    ap.add_argument("--quick", action="store_true", help="tiny subset and models, for CI")
    ap.add_argument("--search-iterations", type=int, default=None)
    # XGBoost's OpenMP threads spin-wait: with other work on the machine, 2 threads ran 4x slower than 1.
    ap.add_argument("--jobs", type=int, default=2, help="parallel feature extraction processes")
    ap.add_argument("--xgb-threads", type=int, default=1)
    ap.add_argument("--seed", type=int, default=20261212)
    ap.add_argument("--augment", default="mirrored,reversed,tempo:0.85,tempo:1.15",
                    help="constructed variants of every training clip added to the classifier's training rows "
                         "(eemc features --variant; comma-separated; empty for none)")
    ap.add_argument("--check-variants", default="mirrored,reversed,tempo:0.85,tempo:1.15,turning:0.6,delayed:2",
                    help="constructed variants of the held-out clips whose readings are compared with their originals'")
    ap.add_argument("--context-windows", type=int, default=10,
                    help="classifier also sees the mean features of the last N windows (0: the window alone)")
    # With augmentation the search prefers ever larger forests (400 trees of depth 8 per axis: 12 MB of
    # JSON); a classification walks every tree to its depth (docs/training.md compares budgets).
    ap.add_argument("--classifier-budget", default="250x6",
                    help="with augmentation, each classifier axis stays within TREESxDEPTH (trees x 2^depth)")
    args = ap.parse_args(argv)
    try:
        budget = tuple(int(v) for v in args.classifier_budget.split("x"))
        if len(budget) != 2 or min(budget) < 1:
            raise ValueError
    except ValueError:
        raise SystemExit(f"train: --classifier-budget {args.classifier_budget!r}: expected TREESxDEPTH, e.g. 400x6")
    args.budget = budget
    args.folds = 2 if args.quick else 3
    args.n_iter = 0 if args.quick else (args.search_iterations if args.search_iterations is not None else 8)
    args.base_params = QUICK_PARAMS if args.quick else DEFAULT_PARAMS
    args.ae_epochs = 8 if args.quick else 512
    return args


def select_clips(args):
    """The labelled clips of --data; with --quick two per label (one dataset-1 walk where there is one),
    enough to exercise every stage. tools/train/train_own.py gives its own clips (`own_clips`)."""
    if getattr(args, "own_clips", None) is not None:
        log(f"{len(args.own_clips)} labelled clips of your own; skipped: {args.skipped}")
        return args.own_clips, args.skipped
    clips, skipped = find_clips(args.data)
    if args.quick:
        chosen, per = [], {}
        for c in clips:
            if per.get(c["label"], 0) < 2 and c["content"] != "dash":
                chosen.append(c)
                per[c["label"]] = per.get(c["label"], 0) + 1
        clips = chosen
    log(f"{len(clips)} labelled clips; skipped unlabelled styles: {skipped}")
    return clips, skipped


def extract_rows(args, clips):
    """Every clip's feature rows and, after the originals, those of its constructed variants. The
    variants train the classifier only, and only where their original does (a variant of a held-out
    clip is never trained on); evaluation, the standardiser and the generators see original clips
    alone. Returns the rows and what each row belongs to."""
    variants = [v for v in args.augment.split(",") if v]
    checked = [v for v in args.check_variants.split(",") if v]
    n_orig = len(clips)
    extracted = variants + [v for v in checked if v not in variants]
    all_clips = clips + [dict(c, variant=v, source=i) for v in extracted for i, c in enumerate(clips)]
    with tempfile.TemporaryDirectory() as work:
        t_feat = time.time()
        feats = extract_features(args.eemc, all_clips, args.jobs, work)
        t_feat = time.time() - t_feat
    ctx = args.context_windows
    d = types.SimpleNamespace(clips=clips, variants=variants, checked=checked, ctx=ctx, t_feat=t_feat)
    d.X = np.concatenate(feats).astype(np.float64)
    d.XC = np.concatenate(context_means(feats, ctx)).astype(np.float32).astype(np.float64) if ctx > 0 else None
    d.clip_of_row = np.concatenate([np.full(len(f), i) for i, f in enumerate(feats)])
    d.group_of_row = np.array([all_clips[i].get("source", i) for i in d.clip_of_row])  # a variant is its original's group
    d.orig = d.clip_of_row < n_orig
    d.variant_of_row = np.array([all_clips[i].get("variant", "original") for i in d.clip_of_row])
    d.trains = d.orig | np.isin(d.variant_of_row, variants)  # rows the classifier may learn from
    d.y = np.array([all_clips[i]["pad"] for i in d.clip_of_row], dtype=np.float64)
    d.labels = np.array([all_clips[i]["label"] for i in d.clip_of_row])
    d.clips_per_label = {}
    for c in clips:
        d.clips_per_label[c["label"]] = d.clips_per_label.get(c["label"], 0) + 1
    log(f"features: {int(d.orig.sum())} rows from {len(clips)} clips, {int((~d.orig).sum())} from their variants {extracted}, "
        f"in {t_feat:.1f} s")
    return d


def standardised(d, rows):
    """The standardiser fitted on `rows`, and every row's standardised features and classifier input."""
    mean, std = ex.standardiser_from_rows(d.X[rows])
    Z = ex.standardise(d.X, mean, std)
    CZ = classifier_input(Z, ex.standardise(d.XC, mean, std) if d.ctx > 0 else None)
    return mean, std, Z, CZ


def fit_axes(d, CZ, rows, params, seed, nthread):
    """One forest per PAD axis on `rows`, each with its parameters' class weighting."""
    models = []
    for a in range(3):
        w = row_weights(d.labels[rows], d.clips_per_label, params[a]["class_weight_power"])
        models.append(fit_forest(CZ[rows], d.y[rows, a], params[a], seed + a, w, nthread=nthread))
    return models


def search_classifier(args, d, CZ, tr):
    """Each axis' parameters: the grouped randomised search on the training clips (within the budget
    when there is augmentation), or the base parameters without a search."""
    t_search = time.time()
    params, cv, trials = [], [], {}
    for a in range(3):
        if args.n_iter > 0:
            p, c, t = search_axis(CZ[tr], d.y[tr, a], d.group_of_row[tr], d.labels[tr], d.clips_per_label, args.n_iter, args.folds,
                                  args.seed + a, AXES[a], d.orig[tr], args.budget if d.variants else None)
        else:
            p, c, t = dict(args.base_params), None, []
        params.append(p)
        cv.append(c)
        trials[AXES[a]] = t
    t_search = time.time() - t_search
    log(f"chosen parameters: {params}")
    return params, cv, trials, t_search


def evaluate_held_out(args, d, CZ, tr, te, test_clips, params):
    """Models of the training clips with the chosen parameters, read on the held-out clips: MAE, the
    clip-final nearest label, the live readings' reliability and the variants' readings."""
    e = types.SimpleNamespace()
    e.models = fit_axes(d, CZ, tr, params, args.seed, args.xgb_threads)
    e.pred, e.clip_mae, e.row_octant, e.per_clip = evaluate_classifier(e.models, CZ[te], d.y[te], d.clip_of_row[te], d.clips)
    e.reliability = live_reliability(e.pred, d.clip_of_row[te], d.clips)  # the live estimate's 10 keyframes, whatever the context
    log(f"clip-level MAE {e.clip_mae}, label hits {sum(c['hit'] for c in e.per_clip)}/{len(e.per_clip)}")
    e.breakdown = held_out_breakdown(e.per_clip, e.pred, d.y[te], d.clip_of_row[te], d.clips)
    log(f"held-out label hits per content: {[(g['name'], g['hits'], g['clips']) for g in e.breakdown['by_content']]}")
    log(f"live readings right above each label margin: {[(a['margin'], a['right']) for a in e.reliability['above']]}")
    e.variants = held_out_variants(e.models, CZ, d.group_of_row, d.variant_of_row, test_clips, d.checked, e.per_clip, d.clips)
    log(f"held-out variants within 0.1: {[(v['name'], v['within_0.1']) for v in e.variants]}")
    return e


def generator_classifier_params(args, d, CZ, rows, params):
    """The parameters of the classifiers whose out-of-fold PAD feeds the generators: with augmentation
    their own search on original clips (so augmentation changes the classifier and nothing else)."""
    if not d.variants:
        return params
    gen_params = []
    for a in range(3):
        if args.n_iter > 0:
            p, _, _ = search_axis(CZ[rows], d.y[rows, a], d.group_of_row[rows], d.labels[rows], d.clips_per_label, args.n_iter,
                                  args.folds, args.seed + a, AXES[a] + " (generators' classifier)", np.ones(int(rows.sum()), dtype=bool))
        else:
            p = dict(args.base_params)
        gen_params.append(p)
    return gen_params


def evaluate_generators(args, d, Z, CZ, tr, te, params, eval_models):
    """Generators on the training split's original clips, fed the classifier's out-of-fold PAD
    (docs/method.md, Generator); their generation error on the held-out rows' labels and the presets."""
    gtr = tr & d.orig
    gen_params = generator_classifier_params(args, d, CZ, gtr, params)
    oof = oof_predictions(CZ[gtr], d.y[gtr], d.group_of_row[gtr], d.labels[gtr], d.clips_per_label, gen_params, args.seed, args.folds)
    ae, latent_models, direct_models = train_generators(Z[gtr], oof.astype(np.float32), args.ae_epochs, args.seed, args.quick,
                                                        args.xgb_threads)
    ae_recon = float(np.mean((ae.reconstruct(Z[te]) - Z[te]) ** 2))
    requests = d.y[te].astype(np.float32)

    def gen_ae(pads):
        lat = np.stack([predict(m, pads) for m in latent_models], axis=1)
        return ae.decode(lat)

    def gen_direct(pads):
        return np.stack([predict(m, pads) for m in direct_models], axis=1)

    presets = np.array([p for _, p in PRESETS], dtype=np.float32)
    context = d.ctx > 0
    gen = {"autoencoder": generation_error(eval_models, requests, gen_ae, context).tolist(),
           "direct": generation_error(eval_models, requests, gen_direct, context).tolist(),
           "autoencoder_presets": generation_error(eval_models, presets, gen_ae, context).tolist(),
           "direct_presets": generation_error(eval_models, presets, gen_direct, context).tolist()}
    log(f"generation error: {gen}")
    return gen_params, ae_recon, gen


def row_level_split(args, d, params, rng):
    """A random 80/20 split of the original rows (what the original code did); neighbouring windows of
    a clip leak across it. Returns the MAE per axis."""
    perm = rng.permutation(np.flatnonzero(d.orig))
    cut = int(0.8 * len(perm))
    rtr, rte = perm[:cut], perm[cut:]
    _, _, _, RZ = standardised(d, rtr)
    row_models = fit_axes(d, RZ, rtr, params, args.seed, args.xgb_threads)
    row_mae = np.mean(np.abs(np.stack([predict(row_models[a], RZ[rte]) for a in range(3)], axis=1) - d.y[rte]), axis=0)
    log(f"row-level MAE {row_mae}")
    return row_mae


def train_shipped(args, d, params, gen_params):
    """The shipped models: every labelled clip (the classifier also their variants), the chosen
    parameters, exported into --out."""
    t_final = time.time()
    s = types.SimpleNamespace()
    s.mean, s.std, s.FZ, s.FCZ = standardised(d, d.orig)
    s.classifier = fit_axes(d, s.FCZ, d.trains, params, args.seed, args.xgb_threads)
    foof = oof_predictions(s.FCZ[d.orig], d.y[d.orig], d.group_of_row[d.orig], d.labels[d.orig], d.clips_per_label, gen_params,
                           args.seed, args.folds)
    s.ae, s.latent, s.direct = train_generators(s.FZ[d.orig], foof.astype(np.float32), args.ae_epochs, args.seed, args.quick,
                                                args.xgb_threads)
    s.files = {}
    for a, name in enumerate(AXES):
        s.files[f"classifier_{name}"] = f"classifier_{name}.json"
        export_forest(s.classifier[a], os.path.join(args.out, s.files[f"classifier_{name}"]), ex.forest_role(f"classifier.{name}"))
    s.latent_files = []
    for k, m in enumerate(s.latent):
        s.latent_files.append(f"latent_{k}.json")
        export_forest(m, os.path.join(args.out, s.latent_files[-1]), ex.forest_role("generator.latent_forests", k))
    s.direct_files = []
    for j, m in enumerate(s.direct):
        s.direct_files.append(f"direct_{j:02d}.json")
        export_forest(m, os.path.join(args.out, s.direct_files[-1]), ex.forest_role("generator.direct_forests", j))
    ex.export_mlp_layers(s.ae.decoder_layers(), os.path.join(args.out, "decoder.json"),
                         meta={"maps": "latent(5) -> standardised lma-v1 features", "architecture": "docs/method.md, Generator"})
    s.t_final = time.time() - t_final
    return s


def write_parity(args, d, s):
    """Parity material for the C++ side (--quick): standardised rows and Python's own predictions."""
    sample = np.arange(0, len(s.FZ), max(1, len(s.FZ) // 400))
    np.savetxt(os.path.join(args.out, "parity_inputs.csv"), d.X[sample], delimiter=",", fmt="%.9g")
    if d.ctx > 0:
        np.savetxt(os.path.join(args.out, "parity_context.csv"), d.XC[sample], delimiter=",", fmt="%.9g")
    np.savetxt(os.path.join(args.out, "parity_standardised.csv"), s.FCZ[sample], delimiter=",", fmt="%.9g")
    for a, name in enumerate(AXES):
        np.savetxt(os.path.join(args.out, f"parity_{name}.csv"), predict(s.classifier[a], s.FCZ[sample]), fmt="%.9g")
    # The clip-final rule over the first n of those arousal predictions (as float32, what the
    # runtime's Pad holds), short clips and long ones, for the runtime's ClipFinalPad to match.
    arousal = predict(s.classifier[1], s.FCZ[sample]).astype(np.float32).astype(np.float64)
    lengths = [n for n in (1, 2, 5, 12, 13, 20, 60, len(arousal)) if n <= len(arousal)]
    np.savetxt(os.path.join(args.out, "parity_clip_final.csv"),
               np.array([[n, clip_final(arousal[:n])] for n in lengths]), delimiter=",", fmt="%.9g")
    presets = np.array([p for _, p in PRESETS], dtype=np.float32)
    lat = np.stack([predict(m, presets) for m in s.latent], axis=1)
    np.savetxt(os.path.join(args.out, "parity_decoder_inputs.csv"), lat, delimiter=",", fmt="%.9g")
    np.savetxt(os.path.join(args.out, "parity_decoder.csv"), s.ae.decode(lat), delimiter=",", fmt="%.9g")


def collect_metrics(args, d, skipped, split, search, e, gen, row_mae, s, times):
    """metrics.json's content (REPORT.md is written from it)."""
    (train_clips, test_clips), (params, cv, trials), (ae_recon, gen_errors) = split, search, gen
    per_clip = e.per_clip
    hits = sum(c["hit"] for c in per_clip)
    rare = {}
    for c in per_clip:
        if c["label"] in ("sad", "angry", "afraid", "proud"):
            r = rare.setdefault(c["label"], {"clips": 0, "hits": 0})
            r["clips"] += 1
            r["hits"] += int(c["hit"])
    sizes = {f: file_size(os.path.join(args.out, f)) for f in
             list(s.files.values()) + s.latent_files + s.direct_files + ["decoder.json"]}
    names, matrix = confusion(per_clip)
    orig, trains = d.orig, d.trains
    return {
        "mode": "quick" if args.quick else "full",
        "folds": args.folds, "context_windows": d.ctx,
        "data": {"clips": len(d.clips), "rows": int(orig.sum()), "augmented_rows": int((trains & ~orig).sum()), "augmentation": d.variants,
                 "clips_by_content": {c: sum(k["content"] == c for k in d.clips) for c in CONTENTS},
                 "skipped_unlabelled_clips": skipped,
                 "held_out_clips": len(test_clips), "train_clips": len(train_clips)},
        "classifier": {
            "params": dict(zip(AXES, params)), "cv_mae": dict(zip(AXES, cv)),
            "clip_split_mae": dict(zip(AXES, map(float, e.clip_mae))), "clip_split_mae_mean": float(np.mean(e.clip_mae)),
            "row_split_mae": dict(zip(AXES, map(float, row_mae))), "row_split_mae_mean": float(np.mean(row_mae)),
            "nearest_label_accuracy": hits / max(1, len(per_clip)),
            "clip_octant_accuracy": float(np.mean([c["octant_hit"] for c in per_clip])) if per_clip else 0.0,
            "row_octant_accuracy": e.row_octant, "rare_labels": rare, "live_reliability": e.reliability,
            "held_out_variants": e.variants, "held_out_by_content": e.breakdown["by_content"],
            "held_out_by_label": e.breakdown["by_label"],
            "trees_per_axis": [int(p["n_estimators"]) for p in params],
        },
        "generator": {"autoencoder_reconstruction_mse": ae_recon,
                      "generation_error": {k: dict(zip(AXES, v)) for k, v in gen_errors.items()},
                      "generation_error_mean": {k: float(np.mean(v)) for k, v in gen_errors.items()},
                      "autoencoder_epochs": args.ae_epochs},
        "sizes_bytes": sizes, "total_bytes": int(sum(sizes.values())),
        "times_s": times,
        "per_clip": per_clip, "confusion": {"labels": names, "matrix": matrix},
        "search_trials": trials,
    }


def learn_expression(args, metrics):
    """The expression layer, learned by our own C++ (`eemc learn-expression`), the same code that applies it."""
    t0 = time.time()
    with tempfile.TemporaryDirectory() as report_dir:
        expression_md = os.path.join(report_dir, "expression.md")
        r = subprocess.run([args.eemc, "learn-expression", "--data", getattr(args, "expression_data", None) or args.data,
                            "-o", os.path.join(args.out, "expression.json"), "--report", expression_md], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"eemc learn-expression failed: {r.stderr.strip()}")
        if getattr(args, "provenance_data", None):  # own data: the layer names it, not the shared data
            path = os.path.join(args.out, "expression.json")
            with open(path) as f:
                layer = json.load(f)
            layer["provenance"] = {"data": args.provenance_data, "tool": "eemc learn-expression (tools/train/train_own.py)"}
            with open(path, "w") as f:
                json.dump(layer, f, indent=1)
                f.write("\n")
        with open(expression_md) as f:
            metrics["expression_report"] = f.read()
    metrics["sizes_bytes"]["expression.json"] = os.path.getsize(os.path.join(args.out, "expression.json"))
    metrics["total_bytes"] = int(sum(metrics["sizes_bytes"].values()))
    metrics["times_s"]["expression"] = time.time() - t0
    log(f"expression layer in {metrics['times_s']['expression']:.1f} s")


def write_manifest(args, d, s, metrics):
    """models/eemc-models.json: the bundle's files, standardiser, provenance and headline metrics."""
    summary = {"classifier.clip_split_mae_mean": metrics["classifier"]["clip_split_mae_mean"],
               "classifier.row_split_mae_mean": metrics["classifier"]["row_split_mae_mean"],
               "classifier.nearest_label_accuracy": metrics["classifier"]["nearest_label_accuracy"],
               "generator.autoencoder_mean": metrics["generator"]["generation_error_mean"]["autoencoder"],
               "generator.direct_mean": metrics["generator"]["generation_error_mean"]["direct"]}
    rows, augmented = int(d.orig.sum()), int((d.trains & ~d.orig).sum())
    ex.write_bundle_manifest(
        os.path.join(args.out, "eemc-models.json"),
        expression="expression.json",
        classifier={n: s.files[f"classifier_{n}"] for n in AXES},
        standardiser=(s.mean, s.std),
        generator={"latent_forests": s.latent_files, "decoder": "decoder.json", "direct_forests": s.direct_files},
        classifier_context_windows=d.ctx,
        provenance={"data": (getattr(args, "provenance_data", None) or "Bandai-Namco-Research-Motiondataset 1+2, " + "/".join(CONTENTS)
                             + ", labelled styles") + f" ({len(d.clips)} clips, {rows} feature rows"
                            + (f", plus {augmented} of their variants {d.variants} for the classifier" if d.variants else "")
                            + ")" + ("" if getattr(args, "provenance_data", None) else "; CC BY-NC 4.0"),
                    "created": datetime.date.today().isoformat(),
                    "notes": ("quick CI models, not for use" if args.quick else
                              "models of your own clips" if getattr(args, "provenance_data", None) else "shipped models") +
                             f"; seed {args.seed}; tools/train/train.py",
                    "metrics": summary})


def eemc_variants(args, data):
    r = subprocess.run([args.eemc, "variants", "--data", data, "--models", args.out, "--json"] +
                       (["--limit", "20"] if args.quick else []), capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"eemc variants failed: {r.stderr.strip()}")
    return json.loads(r.stdout)


def pack_and_measure_variants(args, d, metrics):
    """The binary pack an engine loads (`eemc pack` checks it against the JSON bundle it comes from), and
    how the shipped classifier's readings move on constructed variants of the labelled clips: all of
    them, and the turning walks alone (`eemc variants` on a folder of links to them)."""
    r = subprocess.run([args.eemc, "pack", "--models", args.out, "-o", os.path.join(args.out, "eemc-models.pack")],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"eemc pack failed: {r.stderr.strip()}")
    log(r.stdout.strip())
    metrics["variants"] = eemc_variants(args, args.data)
    turns = [c["path"] for c in d.clips if c["content"] == TURN]
    if turns:
        with tempfile.TemporaryDirectory() as only_turns:
            for path in turns:
                os.symlink(os.path.abspath(path), os.path.join(only_turns, os.path.basename(path)))
            metrics["variants_turns"] = eemc_variants(args, only_turns)


def main():
    run(parse_args())


def run(args):
    t0 = time.time()
    if not os.path.exists(args.eemc):
        raise SystemExit(f"train: {args.eemc} not found; build the eemc CLI first or pass --eemc")
    ex.use_eemc(args.eemc)  # the label table comes from the same CLI as the features
    os.makedirs(args.out, exist_ok=True)
    rng = np.random.default_rng(args.seed)
    prng = random.Random(args.seed)

    clips, skipped = select_clips(args)
    d = extract_rows(args, clips)

    # Clip-level held-out evaluation: the standardiser and the search see the training clips only.
    train_clips, test_clips = stratified_clip_split(clips, 0.2, prng)
    tr = np.isin(d.group_of_row, train_clips) & d.trains
    te = np.isin(d.clip_of_row, test_clips)
    _, _, Z, CZ = standardised(d, tr & d.orig)
    params, cv, trials, t_search = search_classifier(args, d, CZ, tr)
    e = evaluate_held_out(args, d, CZ, tr, te, test_clips, params)
    gen_params, ae_recon, gen = evaluate_generators(args, d, Z, CZ, tr, te, params, e.models)
    row_mae = row_level_split(args, d, params, rng)

    s = train_shipped(args, d, params, gen_params)
    if args.quick:
        write_parity(args, d, s)
    wall = time.time() - t0
    times = {"features": d.t_feat, "search": t_search, "final_models": s.t_final, "total": wall}
    metrics = collect_metrics(args, d, skipped, (train_clips, test_clips), (params, cv, trials), e, (ae_recon, gen), row_mae, s, times)
    learn_expression(args, metrics)
    write_manifest(args, d, s, metrics)
    pack_and_measure_variants(args, d, metrics)
    with open(os.path.join(args.out, "metrics.json"), "w") as f:
        json.dump(metrics, f, indent=1, allow_nan=False)
        f.write("\n")
    write_report(os.path.join(args.out, "REPORT.md"), metrics)
    log(f"done in {wall:.0f} s; models in {args.out} ({metrics['total_bytes'] / 1e6:.2f} MB)")


def f3(d):
    return " / ".join(f"{d[a]:.4f}" for a in AXES)


def pct(hits, clips):
    return f"{100 * hits / clips:.1f} %" if clips else "—"


def report_header(m):
    counts = m["data"].get("clips_by_content", {})
    return [
        "# EEMC model report",
        "",
        f"Written by `tools/train/train.py` ({m['mode']} mode) — never edited by hand. "
        f"Data: {m['data']['clips']} labelled clips"
        + (" (" + ", ".join(f"{n} {c}" for c, n in counts.items()) + ")" if counts else "")
        + f", {m['data']['rows']} feature rows; skipped unlabelled clips: {m['data']['skipped_unlabelled_clips']}.",
        "",
    ]


def report_classifier(m):
    c = m["classifier"]
    return [
        "## Classifier (LMA features -> PAD), MAE P / A / D",
        "",
        "| protocol | P / A / D | mean | paper |",
        "|---|---|---|---|",
        f"| clip-level held-out ({m['data']['held_out_clips']} clips, stratified by label) | {f3(c['clip_split_mae'])} | "
        f"{c['clip_split_mae_mean']:.4f} | — |",
        f"| row-level random 80/20 (neighbouring windows leak) | {f3(c['row_split_mae'])} | {c['row_split_mae_mean']:.4f} | "
        "0.0216 / 0.0618 / 0.0344 |",
        "",
        f"Nearest display label (clip-final rule, docs/method.md) on held-out clips: **{100 * c['nearest_label_accuracy']:.1f} %**; "
        f"octant accuracy per clip {100 * c['clip_octant_accuracy']:.1f} %, per window {100 * c['row_octant_accuracy']:.1f} %.",
        "",
        "Rare dataset-1 labels on held-out clips: " +
        (", ".join(f"{k} {v['hits']}/{v['clips']}" for k, v in sorted(c["rare_labels"].items())) or "none held out") + ".",
        "",
        "Classifier input: the window's 25 features" +
        (f" and their mean over the last {m['context_windows']} windows (1.67 s)" if m["context_windows"] else "") + ".",
        "",
        "Training augmentation: " + (", ".join(m["data"].get("augmentation", [])) +
                                     f" variants of every training clip ({m['data'].get('augmented_rows', 0)} rows), "
                                     "for the classifier only" if m["data"].get("augmentation") else "none") + ".",
        "",
    ]


def report_held_out_breakdown(m):
    c = m["classifier"]
    if "held_out_by_content" not in c:
        return []
    return [
        "### Held-out clips by content and label",
        "",
        "Nearest display label (clip-final rule) of the held-out clips, and the MAE of their windows, per content "
        f"(`{WALK}`: straight walks, as `eemc variants` counts walks; `{TURN}`: turning walks), for the neutral walks, "
        "and per label.",
        "",
        "| clips | held out | nearest label right | MAE P / A / D |",
        "|---|---|---|---|",
    ] + [f"| {g['name']} | {g['clips']} | {pct(g['hits'], g['clips'])} | {f3(g['mae'])} |" for g in c["held_out_by_content"]] + [
        "",
        "| label | display label | held out | nearest label right | turns right |",
        "|---|---|---|---|---|",
    ] + [f"| {g['name']} | {g['display']} | {g['clips']} | {pct(g['hits'], g['clips'])} | "
         f"{str(g['turn_hits']) + '/' + str(g['turns']) if g['turns'] else '—'} |" for g in c["held_out_by_label"]] + [""]


def report_held_out_variants(m):
    c = m["classifier"]
    turns = any(v.get("turns") for v in c.get("held_out_variants", []))
    return [
        "### Constructed variants of the held-out clips",
        "",
        "The held-out clips' clip-final readings (models that never saw the clip nor its variants) of each variant against "
        "the clip's own: share of clips with every PAD axis within 0.1 (all, and the walks alone"
        + (", and the turning walks alone" if turns else "") + "), and with the same nearest label.",
        "",
        "| variant | clips | within 0.1 | walks within 0.1 | " + ("turns within 0.1 | " if turns else "") + "same label |",
        "|---|---|---|---|---|" + ("---|" if turns else ""),
    ] + [f"| {v['name']} | {v['clips']} | {100 * v['within_0.1']:.1f} % | {100 * v['walks_within_0.1']:.1f} % of {v['walks']} | "
         + (f"{100 * v['turns_within_0.1']:.1f} % of {v['turns']} | " if turns else "") +
         f"{100 * v['same_label']:.1f} % |" for v in c.get("held_out_variants", [])] + [""]


def report_live_readings(m):
    c = m["classifier"]
    return [
        "### Live readings and their label margin (held-out clips)",
        "",
        "A live reading (the mean of the last 10 keyframes' PAD, from the 10th keyframe on) with its label margin: "
        "how much nearer it is to its nearest display label than to the next (`Classification::labelMargin`). "
        f"{c['live_reliability']['readings']} readings.",
        "",
        "| label margin | readings | nearest label right |",
        "|---|---|---|",
    ] + [f"| {b['from']:.2f} - {'' if b['to'] is None else format(b['to'], '.2f')} | {b['readings']} | "
         f"{'—' if b['right'] is None else format(100 * b['right'], '.1f') + ' %'} |" for b in c["live_reliability"]["by_margin"]] + [
        "",
        "| margin at least | share of readings | nearest label right |",
        "|---|---|---|",
    ] + [f"| {a['margin']:.2f} | {100 * a['share_of_readings']:.1f} % | "
         f"{'—' if a['right'] is None else format(100 * a['right'], '.1f') + ' %'} |" for a in c["live_reliability"]["above"]] + [
        "",
        f"Chosen parameters per axis (grouped {m['folds']}-fold randomised search): "
        + "; ".join(f"{a}: {c['params'][a]}" for a in AXES),
        "",
    ]


def report_generator(m):
    g = m["generator"]
    return [
        "## Generator (PAD -> features), generation error (classify the generated features, MAE to the request)",
        "",
        "| mode | requests | P / A / D | mean | paper |",
        "|---|---|---|---|---|",
        f"| autoencoder | held-out rows' labels | {f3(g['generation_error']['autoencoder'])} | "
        f"{g['generation_error_mean']['autoencoder']:.4f} | 0.195 / 0.244 / 0.144 (0.194) |",
        f"| direct | held-out rows' labels | {f3(g['generation_error']['direct'])} | {g['generation_error_mean']['direct']:.4f} | 0.205 |",
        f"| autoencoder | the 9 presets | {f3(g['generation_error']['autoencoder_presets'])} | "
        f"{g['generation_error_mean']['autoencoder_presets']:.4f} | — |",
        f"| direct | the 9 presets | {f3(g['generation_error']['direct_presets'])} | {g['generation_error_mean']['direct_presets']:.4f} | — |",
        "",
        f"Autoencoder reconstruction MSE (standardised features, held-out clips): {g['autoencoder_reconstruction_mse']:.4f}; "
        f"{g['autoencoder_epochs']} epochs.",
        "",
    ]


def report_confusion(m):
    names, matrix = m["confusion"]["labels"], m["confusion"]["matrix"]
    return [
        "## Confusion matrix (held-out clips, display labels; rows = truth, columns = prediction)",
        "",
        "| truth \\ predicted | " + " | ".join(names) + " |",
        "|---|" + "---|" * len(names),
    ] + [f"| {t} | " + " | ".join(str(matrix[t][p]) for p in names) + " |" for t in names]


def report_variants(m):
    v = m.get("variants")
    if not v:
        return []
    turns = {t["name"]: t for t in m.get("variants_turns", {}).get("variants", [])}
    return [
        "",
        "## Constructed variants (`eemc variants`, the shipped models)",
        "",
        f"Each of {v['clips']} labelled clips beside the same motion mirrored, played backwards, retimed, walked along a "
        "circle, started two frames later, or read through another rig's joint choice or units. The shipped models "
        "learned every original clip" + (" and its " + ", ".join(m["data"]["augmentation"]) + " variants"
                                        if m["data"].get("augmentation") else "") +
        ", so this measures how much a reading moves, not held-out accuracy (the table above has that). "
        f"Within: every PAD axis within {v['tolerance']:.2f} of the original's clip-final reading"
        + (f"; walks: the {v['variants'][0]['walks']} straight walks (`eemc variants` counts content `{WALK}` as walks), "
           f"turns: the {m['variants_turns']['clips']} turning walks alone" if turns else "") + ".",
        "",
        "| variant | within | walks within | " + ("turns within | " if turns else "") +
        "median / mean / worst axis change | same label | right label |",
        "|---|---|---|---|---|---|" + ("---|" if turns else ""),
    ] + [f"| {t['name']} | {100 * t['within_tolerance']:.1f} % | {100 * t['walks_within_tolerance']:.1f} % | "
         + (f"{100 * turns[t['name']]['within_tolerance']:.1f} % | " if turns else "") +
         f"{t['median_max_axis_change']:.3f} / "
         f"{t['mean_max_axis_change']:.3f} / {t['worst_max_axis_change']:.3f} | {100 * t['same_label']:.1f} % | "
         f"{100 * t['right_label']:.1f} % |" for t in v["variants"]]


def report_tail(m):
    c = m["classifier"]
    return [
        "",
        "## Expression layer (the actors' change against the same dataset's neutral walks)",
        "",
        m.get("expression_report", "(not learned)").strip(),
        "",
        "## Size and time",
        "",
        f"Total model size {m['total_bytes'] / 1e6:.2f} MB ({len(m['sizes_bytes'])} files); classifier trees per axis "
        f"{c['trees_per_axis']} (the paper: 5,000 per axis).",
        f"Wall time {m['times_s']['total'] / 60:.1f} min (features {m['times_s']['features']:.0f} s, "
        f"search {m['times_s']['search']:.0f} s, final models {m['times_s']['final_models']:.0f} s).",
        "",
    ]


def write_report(path, m):
    lines = (report_header(m) + report_classifier(m) + report_held_out_breakdown(m) + report_held_out_variants(m) +
             report_live_readings(m) + report_generator(m) + report_confusion(m) + report_variants(m) + report_tail(m))
    with open(path, "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    main()
