#!/usr/bin/python3
"""Leave one actor out: the classifier trained on one dataset's actor, read on the other's clips, raw and
calibrated to that actor's neutral walk; writes models/CALIBRATION.md.

    /usr/bin/python3 tools/train/leave_one_actor_out.py [--data DIR] [--eemc BUILD/bin/eemc] [--models models]
                                                        [-o models/CALIBRATION.md] [--quick]

For each held-out dataset H (1, then 2): the three PAD forests are trained on the other dataset's clips
alone, with the shipped classifier's inputs, augmentation and parameters (models/metrics.json), and every
labelled clip of H is read by the clip-final rule. Readings compared (docs/training.md, Leave one actor out):
  * raw;
  * PAD shift: one neutral walk of H (dataset-H_walk_normal_001, then left out of the scores) read raw as
    n, every reading r becomes clamp(r + (N - n), -1, 1), N the Neutral label's PAD (what
    `eemc classify --neutral` does);
  * feature shift: every raw LMA feature of H's clips (window and context mean alike) moved by the
    training actor's neutral straight walks' mean minus the calibration walk's, before the forests;
  * both: the feature shift, then the PAD shift of the shifted calibration walk's reading.
Nothing is tuned on the held-out dataset. Features come from our own `eemc features`, once per run,
through train.py's own steps; so do the forests, the clip-final rule and the nearest label.
"""
import argparse
import json
import os
import shlex
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import eemc_export as ex  # noqa: E402
import train  # noqa: E402

MODES = ("raw", "pad", "feature", "both")
MODE_NAMES = {"raw": "raw", "pad": "PAD shift", "feature": "feature shift", "both": "feature + PAD shift"}
LIVE_WINDOW = 10  # the runtime's LivePadEstimate::kWindow


def log(msg):
    print(f"[loao {time.strftime('%H:%M:%S')}] {msg}", flush=True)


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default=os.environ.get("EEMC_DATA", os.path.join(train.ROOT, "..", "shared", "data", "bandai")))
    ap.add_argument("--eemc", default=os.path.join(train.ROOT, "build", "release", "bin", "eemc"))
    ap.add_argument("--models", default=os.path.join(train.ROOT, "models"),
                    help="the shipped models' folder: its metrics.json gives parameters, augmentation and context")
    ap.add_argument("-o", "--output", default=None, help="the report (default MODELS/CALIBRATION.md)")
    ap.add_argument("--jobs", type=int, default=2, help="parallel feature extraction processes")
    ap.add_argument("--xgb-threads", type=int, default=1)
    ap.add_argument("--quick", action="store_true",
                    help="smoke test: a few clips per label and content, tiny forests (the report says so)")
    args = ap.parse_args(argv)
    args.output = args.output or os.path.join(args.models, "CALIBRATION.md")
    return args


def shipped_setup(args):
    """The shipped classifier's parameters per axis, augmentation and context windows (models/metrics.json),
    and train.py's own arguments for them (its seed and budget defaults)."""
    path = os.path.join(args.models, "metrics.json")
    with open(path) as f:
        m = json.load(f)
    try:
        params = [dict(m["classifier"]["params"][a]) for a in train.AXES]
        augment, ctx = list(m["data"]["augmentation"]), int(m["context_windows"])
    except (KeyError, TypeError) as e:
        raise SystemExit(f"leave_one_actor_out: {path}: missing field {e}")
    targs = train.parse_args(["--data", args.data, "--eemc", args.eemc, "--jobs", str(args.jobs), "--xgb-threads",
                              str(args.xgb_threads), "--augment", ",".join(augment), "--check-variants", "",
                              "--context-windows", str(ctx)])
    if args.quick:
        params = [dict(train.QUICK_PARAMS) for _ in train.AXES]
    # train.py's search starts from this candidate: the defaults within the budget, tuned on nothing.
    baseline = dict(train.DEFAULT_PARAMS)
    if baseline["n_estimators"] * 2 ** baseline["max_depth"] > targs.budget[0] * 2 ** targs.budget[1]:
        baseline.update(n_estimators=targs.budget[0], max_depth=targs.budget[1])
    untuned = all(p == baseline for p in params)
    return params, augment, ctx, targs, untuned


def calibration_name(h):
    return f"dataset-{h}_walk_normal_001"


def select(clips, quick):
    """Every labelled clip; with --quick three per dataset, content and label (the calibration walks kept)."""
    if not quick:
        return clips
    keep, per = [], {}
    for c in clips:
        k = (c["dataset"], c["content"], c["label"])
        if c["name"] == calibration_name(c["dataset"]) or per.get(k, 0) < 3:
            keep.append(c)
            per[k] = per.get(k, 0) + 1
    return keep


def neutral_pad():
    for key, _, _, p, a, d in ex.emotion_labels():
        if key == "neutral":
            return np.array([p, a, d])
    raise SystemExit("leave_one_actor_out: the label table has no 'neutral' label")


def predict_axes(models, X):
    return np.stack([train.predict(models[a], X) for a in range(3)], axis=1).astype(np.float64)


def clip_final3(pred):
    return np.array([train.clip_final(pred[:, a]) for a in range(3)])


def live_readings(pred):
    """The live estimates from the LIVE_WINDOW-th keyframe on (the mean of the last LIVE_WINDOW
    predictions), as train.py's live report reads them."""
    if len(pred) < LIVE_WINDOW:
        return np.zeros((0, 3))
    c = np.cumsum(np.vstack([np.zeros((1, 3)), pred]), axis=0)
    return (c[LIVE_WINDOW:] - c[:-LIVE_WINDOW]) / LIVE_WINDOW


def shift(readings, offset):
    return np.clip(readings + offset, -1.0, 1.0)


def hold_out(d, h, params, targs, big_n):
    """Forests of the other dataset's clips (and their variants); every clip of dataset h read raw and
    calibrated to its calibration walk. Also, for the sensitivity check, the accuracy with each of h's
    neutral straight walks in turn as the calibration walk. Returns the per-clip readings and what the
    calibration used."""
    t0 = time.time()
    ds_of_row = np.array([d.clips[g]["dataset"] for g in d.group_of_row])
    train_rows = d.trains & (ds_of_row != h)
    mean, std, _, CZ = train.standardised(d, d.orig & (ds_of_row != h))
    models = train.fit_axes(d, CZ, train_rows, params, targs.seed, targs.xgb_threads)
    t_fit = time.time() - t0

    held = [i for i, c in enumerate(d.clips) if c["dataset"] == h]
    calib = [i for i in held if d.clips[i]["name"] == calibration_name(h)]
    if not calib:
        raise SystemExit(f"leave_one_actor_out: {calibration_name(h)}.bvh not among the labelled clips")
    calib = calib[0]
    neutral_walks = [i for i, c in enumerate(d.clips) if c["dataset"] != h and c["content"] == train.WALK and c["label"] == "neutral"]
    reference = np.nanmean(d.X[d.orig & np.isin(d.clip_of_row, neutral_walks)], axis=0)
    rows_h = d.orig & np.isin(d.clip_of_row, held)
    clip_h = d.clip_of_row[rows_h]

    def predictions(offset):
        Z = ex.standardise(d.X[rows_h] + offset, mean, std)
        ZC = ex.standardise(d.XC[rows_h] + offset, mean, std) if d.ctx > 0 else None
        pred = predict_axes(models, train.classifier_input(Z, ZC))
        return {i: pred[clip_h == i] for i in held}

    raw = predictions(0.0)

    def readings(c, live=True):
        """Every held-out clip's readings (clip-final, live) per mode, calibrated to clip c."""
        delta = reference - np.nanmean(d.X[d.orig & (d.clip_of_row == c)], axis=0)
        base = {"raw": raw, "feature": predictions(delta)}
        per_clip = {i: {m: (clip_final3(base[m][i]), live_readings(base[m][i]) if live else np.zeros((0, 3)))
                        for m in base} for i in held}
        offsets = {"pad": big_n - per_clip[c]["raw"][0], "both": big_n - per_clip[c]["feature"][0]}
        for i in held:
            for m, b in (("pad", "raw"), ("both", "feature")):
                final, lv = per_clip[i][b]
                per_clip[i][m] = (shift(final, offsets[m]), shift(lv, offsets[m]))
        return per_clip, offsets, delta

    per_clip, offsets, delta = readings(calib)
    sensitivity = []
    for c in held:
        if d.clips[c]["content"] == train.WALK and d.clips[c]["label"] == "neutral":
            pc = per_clip if c == calib else readings(c, live=False)[0]
            scored = [i for i in held if i != c]
            sensitivity.append({"clip": c, "reading": pc[c]["raw"][0], "clips": len(scored),
                                "hits": {m: sum(train.nearest_label(pc[i][m][0])[1] == d.clips[i]["display"] for i in scored)
                                         for m in MODES}})
    trained_displays = {c["display"] for c in d.clips if c["dataset"] != h}
    log(f"held out dataset-{h}: trained on {int(train_rows.sum())} rows in {t_fit:.0f} s; calibration reading "
        f"{per_clip[calib]['raw'][0].round(3).tolist()}, PAD offset {offsets['pad'].round(3).tolist()}")
    return {"h": h, "models_rows": int(train_rows.sum()), "train_orig_rows": int((d.orig & (ds_of_row != h)).sum()),
            "train_clips": sum(c["dataset"] != h for c in d.clips), "scored": [i for i in held if i != calib],
            "calib": calib, "calib_raw": per_clip[calib]["raw"][0], "calib_feature": per_clip[calib]["feature"][0],
            "offsets": offsets, "delta_in_std": delta / ex.guard_std(mean, std)[0], "neutral_walks": len(neutral_walks),
            "per_clip": per_clip, "trained_displays": trained_displays, "sensitivity": sensitivity,
            "t_fit": t_fit, "t_total": time.time() - t0}


def score(d, r, clips):
    """Per mode: nearest display label hits, mean absolute clip-final PAD error per axis, live readings right."""
    out = {"clips": len(clips)}
    for m in MODES:
        hits, errs, live_right, live_n = 0, [], 0, 0
        for i in clips:
            final, live = r["per_clip"][i][m]
            truth = d.clips[i]
            hits += train.nearest_label(final)[1] == truth["display"]
            errs.append(np.abs(final - np.asarray(truth["pad"])))
            live_right += sum(train.nearest_label(x)[1] == truth["display"] for x in live)
            live_n += len(live)
        out[m] = {"hits": hits, "mae": np.mean(errs, axis=0) if errs else np.full(3, np.nan),
                  "live_right": live_right, "live": live_n}
    return out


def pct(n, k):
    return f"{100 * n / k:.1f} %" if k else "—"


def acc_cells(s):
    return " | ".join(pct(s[m]["hits"], s["clips"]) for m in MODES)


def groups(d, r):
    """(name, clips) of the scored clips: overall, the labels the training actor shares, per content, the
    neutral walks, per label."""
    scored = r["scored"]
    shared = [i for i in scored if d.clips[i]["display"] in r["trained_displays"]]
    out = [("all", scored)]
    if len(shared) != len(scored):
        out.append(("labels the training actor shares", shared))
    by_content = [(c, [i for i in scored if d.clips[i]["content"] == c]) for c in train.CONTENTS]
    neutral = [(f"neutral {'straight' if c == train.WALK else 'turning'} walks",
                [i for i in scored if d.clips[i]["content"] == c and d.clips[i]["label"] == "neutral"]) for c in (train.WALK, train.TURN)]
    by_label = [(key, [i for i in scored if d.clips[i]["label"] == key]) for key, *_ in ex.emotion_labels()]
    keep = lambda gs: [(n, cs) for n, cs in gs if cs]  # noqa: E731
    return keep(out), keep(by_content + neutral), keep(by_label)


def section(d, r):
    h, other = r["h"], 3 - r["h"]
    overall, by_content, by_label = groups(d, r)
    calib = d.clips[r["calib"]]["name"]
    unshared = sorted({d.clips[i]["display"] for i in r["scored"]} - r["trained_displays"])
    big = np.argsort(-np.abs(r["delta_in_std"]))[:3]
    lines = [
        f"## Held out: dataset-{h} (trained on dataset-{other})",
        "",
        f"Forests trained on dataset-{other}'s {r['train_clips']} clips ({r['train_orig_rows']} feature rows, "
        f"{r['models_rows']} with their variants) in {r['t_fit']:.0f} s; {len(r['scored'])} clips of dataset-{h} scored. "
        f"Calibration walk `{calib}` (left out of the scores): raw reading P / A / D "
        + " / ".join(f"{v:+.3f}" for v in r["calib_raw"]) + ", so the PAD shift adds "
        + " / ".join(f"{v:+.3f}" for v in r["offsets"]["pad"]) + "; after the feature shift it reads "
        + " / ".join(f"{v:+.3f}" for v in r["calib_feature"]) + f". The feature shift (dataset-{other}'s "
        f"{r['neutral_walks']} neutral straight walks' mean minus the calibration walk's) moves the features by "
        f"{np.mean(np.abs(r['delta_in_std'])):.2f} training standard deviations on average, most "
        + ", ".join(f"`{ex.LMA_FEATURE_NAMES[j]}` {r['delta_in_std'][j]:+.2f}" for j in big) + ".",
        "",
    ]
    if unshared:
        lines += [f"dataset-{other} has no clip labelled " + ", ".join(unshared) + ": a model trained on it alone has never "
                  "seen those labels, so the row \"labels the training actor shares\" leaves their clips out.", ""]
    head = "| which clips | scored | " + " | ".join(MODE_NAMES[m] for m in MODES) + " |"
    rule = "|---|---|" + "---|" * len(MODES)
    lines += ["Nearest display label (clip-final rule) right:", "", head, rule]
    for name, cs in overall + by_content:
        lines.append(f"| {name} | {len(cs)} | {acc_cells(score(d, r, cs))} |")
    lines += ["", "| label | display label | scored | " + " | ".join(MODE_NAMES[m] for m in MODES) + " |", rule + "---|"]
    displays = {key: display for key, display, *_ in ex.emotion_labels()}
    for name, cs in by_label:
        seen = "" if displays[name] in r["trained_displays"] else " (unseen)"
        lines.append(f"| {name} | {displays[name]}{seen} | {len(cs)} | {acc_cells(score(d, r, cs))} |")
    s = score(d, r, r["scored"])
    lines += ["", "Clip-final PAD error (mean absolute, all scored clips) and live readings (the mean of the last "
              f"{LIVE_WINDOW} keyframes, from the {LIVE_WINDOW}th on) whose nearest display label is right:", "",
              "| reading | MAE P / A / D | mean | live readings right |", "|---|---|---|---|"]
    for m in MODES:
        e = s[m]["mae"]
        lines.append(f"| {MODE_NAMES[m]} | {' / '.join(f'{v:.3f}' for v in e)} | {np.mean(e):.3f} | "
                     f"{pct(s[m]['live_right'], s[m]['live'])} of {s[m]['live']} |")
    lines.append("")
    lines += sensitivity_lines(d, r)
    if len(r["scored"]) <= 60:
        lines += ["Every scored clip: truth, then each reading's nearest display label and its P / A / D.", "",
                  "| clip | truth | " + " | ".join(MODE_NAMES[m] for m in MODES) + " |", "|---|---|" + "---|" * len(MODES)]
        for i in r["scored"]:
            cells = []
            for m in MODES:
                f = r["per_clip"][i][m][0]
                label = train.nearest_label(f)[1]
                mark = "**" if label == d.clips[i]["display"] else ""
                cells.append(f"{mark}{label}{mark} " + " / ".join(f"{v:+.2f}" for v in f))
            lines.append(f"| {d.clips[i]['name']} | {d.clips[i]['display']} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def sensitivity_lines(d, r):
    """Accuracy with each neutral straight walk of the held-out actor in turn as the calibration walk."""
    sens = r["sensitivity"]
    if len(sens) < 2:
        return []
    lines = [f"Sensitivity to the calibration walk (a check, not a choice: the measurement above uses "
             f"`{d.clips[r['calib']]['name']}`): each of dataset-{r['h']}'s {len(sens)} neutral straight walks in turn as the "
             "calibration walk, nearest display label right on every other clip of the actor.", ""]
    head = " | ".join(MODE_NAMES[m] for m in MODES)
    if len(sens) <= 6:
        lines += [f"| calibration walk | its raw reading P / A / D | {head} |", "|---|---|" + "---|" * len(MODES)]
        for e in sens:
            lines.append(f"| {d.clips[e['clip']]['name']} | " + " / ".join(f"{v:+.2f}" for v in e["reading"]) + " | "
                         + " | ".join(pct(e["hits"][m], e["clips"]) for m in MODES) + " |")
    else:
        readings = np.array([e["reading"] for e in sens])
        lines += [f"| over the {len(sens)} walks | {head} |", "|---|" + "---|" * len(MODES)]
        for name, fn in (("lowest", np.min), ("median", np.median), ("highest", np.max)):
            lines.append(f"| {name} | " + " | ".join(pct(fn([e["hits"][m] / e["clips"] for e in sens]) * 100, 100)
                                                   for m in MODES) + " |")
        lines += ["", "Their raw readings range over " + ", ".join(
            f"{ax} {lo:+.2f} to {hi:+.2f}" for ax, lo, hi in zip("PAD", readings.min(axis=0), readings.max(axis=0))) + "."]
    lines.append("")
    return lines


def write_report(path, args, d, results, params, augment, ctx, untuned, times):
    by_ds = {h: [c for c in d.clips if c["dataset"] == h] for h in (1, 2)}
    counts = "; ".join(f"dataset-{h}: {len(cs)} (" + ", ".join(f"{sum(c['content'] == k for c in cs)} {k}" for k in train.CONTENTS
                                                              if any(c['content'] == k for c in cs)) + ")" for h, cs in by_ds.items())
    p = params[0] if all(q == params[0] for q in params) else None
    param_text = (", ".join(f"{k} {v}" for k, v in p.items()) + " on every axis") if p else \
        "; ".join(f"{a}: {q}" for a, q in zip(train.AXES, params))
    command = "/usr/bin/python3 tools/train/leave_one_actor_out.py" + "".join(" " + shlex.quote(a) for a in sys.argv[1:])
    lines = [
        "# Leave one actor out: raw and calibrated readings",
        "",
        f"Written by `tools/train/leave_one_actor_out.py`{' (QUICK smoke test: a few clips, tiny forests; not a measurement)' if args.quick else ''}"
        f" — never edited by hand. Command: `{command}`. Wall time {times['total'] / 60:.1f} min (features "
        f"{times['features']:.0f} s, forests and readings " + ", ".join(f"dataset-{r['h']} held out {r['t_total']:.0f} s" for r in results)
        + ") with XGBoost on one thread.",
        "",
        f"Data: {len(d.clips)} labelled clips ({counts}), {int(d.orig.sum())} feature rows by `eemc features`; training "
        f"clips also contribute their {', '.join(augment) or 'no'} variants. Classifier input: the window's 25 features"
        + (f" and their mean over the last {ctx} windows" if ctx else "") + ", standardised on the training actor's rows. "
        f"Parameters (no search): the shipped classifier's from `models/metrics.json`, {param_text}"
        + ("; they are train.py's untuned starting candidate (its defaults within the classifier budget), which its search "
           "on both actors' clips kept; nothing is searched here" if untuned and not args.quick else "") + ".",
        "",
        "Each held-out dataset is one actor. Readings: **raw**; **PAD shift**: the calibration walk's raw clip-final "
        "reading n, then every clip-final reading r becomes clamp(r + (N − n), −1, 1) per axis, N the Neutral label's PAD "
        "(" + ", ".join(f"{v:.2f}" for v in neutral_pad()) + "), as `eemc classify --neutral` applies it; **feature shift**: "
        "every raw LMA feature of the held-out clips (window and context mean alike) moved by the training actor's neutral "
        "straight walks' mean minus the calibration walk's, before the forests; **feature + PAD shift**: both, n read "
        "after the feature shift. Accuracy is the clip-final reading's nearest display label (labels sharing a display "
        "name count as one), as in `models/REPORT.md`. Nothing is tuned on the held-out actor.",
        "",
        "## Summary",
        "",
        "| held out | trained on | which clips | scored | " + " | ".join(MODE_NAMES[m] for m in MODES) + " | PAD shift − raw | MAE raw → PAD shift |",
        "|---|---|---|---|" + "---|" * len(MODES) + "---|---|",
    ]
    for r in results:
        for name, cs in groups(d, r)[0]:
            s = score(d, r, cs)
            gain = 100 * (s["pad"]["hits"] - s["raw"]["hits"]) / max(1, s["clips"])
            lines.append(f"| dataset-{r['h']} | dataset-{3 - r['h']} | {name} | {len(cs)} | {acc_cells(s)} | {gain:+.1f} points | "
                         f"{np.mean(s['raw']['mae']):.3f} → {np.mean(s['pad']['mae']):.3f} |")
    lines.append("")
    for r in results:
        lines += section(d, r)
    with open(path, "w") as f:
        f.write("\n".join(lines))


def main():
    args = parse_args()
    t0 = time.time()
    if not os.path.exists(args.eemc):
        raise SystemExit(f"leave_one_actor_out: {args.eemc} not found; build the eemc CLI first or pass --eemc")
    ex.use_eemc(args.eemc)
    params, augment, ctx, targs, untuned = shipped_setup(args)
    clips, _ = train.find_clips(args.data)
    clips = select(clips, args.quick)
    log(f"{len(clips)} labelled clips; parameters {params[0]}{' (untuned baseline)' if untuned else ''}")
    d = train.extract_rows(targs, clips)
    big_n = neutral_pad()
    results = [hold_out(d, h, params, targs, big_n) for h in (1, 2)]
    for r in results:
        s = score(d, r, r["scored"])
        log(f"dataset-{r['h']} held out: " + ", ".join(f"{m} {s[m]['hits']}/{s['clips']}" for m in MODES))
    times = {"features": d.t_feat, "total": time.time() - t0}
    write_report(args.output, args, d, results, params, augment, ctx, untuned, times)
    log(f"wrote {args.output} in {times['total']:.0f} s")


if __name__ == "__main__":
    main()
