#!/usr/bin/python3
"""Retrains every model of the bundle from a folder of your own labelled BVH clips, and writes the pack.

    /usr/bin/python3 tools/train/train_own.py CLIPS_DIR --out DIR [--labels CSV] [--eemc BUILD/bin/eemc]

The labels are a small CSV (default CLIPS_DIR/labels.csv), one clip a line, its path relative to
CLIPS_DIR (or absolute):

    file,label                      # an optional header; '#' starts a comment
    walks/idle_walk_01.bvh,neutral  # a label of `eemc labels`: its key or display name, any case
    walks/hurry_03.bvh,0.1,0.6,0.4  # or the clip's pleasure, arousal, dominance, each in [-1, 1]
    walks/round_02.bvh,Happy,turn   # an optional last field: walk (default), turn, run or dash

Every clip is checked before anything is trained; a bad line stops the run with the CSV's name and
line number. The clips then go through tools/train/train.py, the pipeline of the shipped models
(docs/training.md), unchanged: features by our own `eemc features`, augmentation, the held-out
evaluation, the search, the classifier, the generators, the expression layer (`eemc learn-expression`)
and the pack (`eemc pack`). train.py finds clips by the shared data's file names, so this script
links each clip under such a name in a staging folder (the map is written to DIR/own-data-clips.csv).

Runs with Debian's interpreter and packages only: python3-xgboost, python3-sklearn, python3-numpy.
"""
import argparse
import csv
import math
import os
import random
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import eemc_export as ex  # noqa: E402
import train  # noqa: E402

# The optional content field, as train.py's content names (a turn is a turning walk, not a straight one:
# the expression layer learns from straight walks only).
CONTENTS = {"walk": train.WALK, "turn": train.TURN, "run": "run", "dash": "dash"}
MIN_CLIPS = 4  # a held-out clip and a three-fold search need a few


class LabelError(Exception):
    pass


def label_table():
    """Accepted label names: every key and every display name (a display name shared by several keys,
    such as Happy, means its first key, the table's own order), lower case."""
    names = {}
    for key, display, styles, p, a, d in ex.emotion_labels():
        names.setdefault(key.lower(), (key, display, styles, (p, a, d)))
        names.setdefault(display.lower(), (key, display, styles, (p, a, d)))
    return names


def is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


def parse_pad(fields, where):
    pad = []
    for axis, text in zip(train.AXES, fields):
        try:
            v = float(text)
        except ValueError:
            raise LabelError(f"{where}: {axis} {text.strip()!r} is not a number (a PAD label is three numbers, e.g. 0.1,0.6,0.4)")
        if not math.isfinite(v) or not -1.0 <= v <= 1.0:
            raise LabelError(f"{where}: {axis} {text.strip()} is outside [-1, 1]")
        pad.append(v)
    return tuple(pad)


def read_labels(csv_path, clips_dir, eemc=None):
    """The CSV's clips: [{"file", "line", "label" (key), "display", "styles", "pad", "content", "by_pad"}]."""
    names = label_table()
    accepted = ", ".join(k for k, _, _, _, _, _ in ex.emotion_labels()) + " or a display name of `eemc labels`"
    shown = csv_path
    try:
        with open(csv_path, newline="") as f:
            lines = f.read().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise LabelError(f"{csv_path}: cannot read the labels: {e}")
    out, seen, header_allowed = [], {}, True
    for n, line in enumerate(lines, start=1):
        where = f"{shown}:{n}"
        text = line.split("#", 1)[0]  # a comment runs to the end of its line
        if not text.strip():
            continue
        fields = [c.strip() for c in next(csv.reader([text]))]
        if header_allowed and fields[0].lower() == "file":
            header_allowed = False
            continue
        header_allowed = False
        count = len(fields)
        content = "walk"
        if count in (3, 5) and is_number(fields[-1]):
            raise LabelError(f"{where}: expected file,label or file,P,A,D (and optionally a content), got {count} fields; "
                             "a PAD label is three numbers")
        if count in (3, 5):
            content = fields[-1].lower()
            if content not in CONTENTS:
                raise LabelError(f"{where}: content {fields[-1]!r} is not one of {', '.join(CONTENTS)}")
            fields = fields[:-1]
        if len(fields) not in (2, 4):
            raise LabelError(f"{where}: expected file,label or file,P,A,D (and optionally a content), got {count} field(s)")
        file = fields[0]
        if not file:
            raise LabelError(f"{where}: the file name is empty")
        path = file if os.path.isabs(file) else os.path.join(clips_dir, file)
        if not os.path.isfile(path):
            raise LabelError(f"{where}: {file}: no such file (paths are relative to {clips_dir})")
        if not file.lower().endswith(".bvh"):
            raise LabelError(f"{where}: {file}: not a .bvh file")
        real = os.path.realpath(path)
        if real in seen:
            raise LabelError(f"{where}: {file} is already labelled on line {seen[real]}")
        seen[real] = n
        if len(fields) == 4:
            pad = parse_pad(fields[1:], where)
            key, display, _ = train.nearest_label(pad)
            styles, by_pad = names[key.lower()][2], True
        else:
            entry = names.get(fields[1].lower())
            if entry is None:
                raise LabelError(f"{where}: unknown label {fields[1]!r}; accepted (any case): {accepted}, or P,A,D")
            key, display, styles, pad = entry
            by_pad = False
        if eemc is not None:  # a clip eemc cannot read is the line's error, not a failure mid-training
            r = subprocess.run([eemc, "info", path], capture_output=True, text=True)
            if r.returncode != 0:
                raise LabelError(f"{where}: {file}: " + r.stderr.strip().replace("eemc: error: ", "", 1))
        out.append({"file": file, "path": os.path.abspath(path), "line": n, "label": key, "display": display,
                    "styles": styles, "pad": pad, "content": CONTENTS[content], "by_pad": by_pad})
    if len(out) < MIN_CLIPS:
        raise LabelError(f"{csv_path}: {len(out)} labelled clip(s); the held-out evaluation and the search need at least {MIN_CLIPS}")
    if not any(c["label"] == "neutral" and not c["by_pad"] and c["content"] == train.WALK for c in out):
        raise LabelError(f"{csv_path}: no straight walk labelled neutral; the expression layer learns every label "
                         "as a change against the neutral walks")
    return out


def staged_name(dataset, content, style, index):
    return f"dataset-{dataset}_{content}_{style}_{index:03d}"


def split_style(style):
    ds, name = style.split("-", 1)
    return int(ds), name


def stage(clips, root):
    """Links every clip into ROOT/clips under the shared data's naming (train.py and `eemc variants` read
    the label from it; a PAD-labelled clip is named by its nearest label and keeps its own PAD), and the
    named-label clips into ROOT/expression for `eemc learn-expression`. That one learns each label against
    the neutral walks of the same dataset number, so every neutral walk is linked under each number the
    labels use. Returns train.py's clip records."""
    records, index = [], 0
    os.makedirs(os.path.join(root, "clips"))
    os.makedirs(os.path.join(root, "expression"))
    for c in clips:
        index += 1
        ds, style = split_style(c["styles"][0])
        name = staged_name(ds, c["content"], style, index)
        link = os.path.join(root, "clips", name + ".bvh")
        os.symlink(c["path"], link)
        records.append({"path": link, "name": name, "dataset": ds, "content": c["content"], "style": f"{ds}-{style}",
                        "label": c["label"], "display": c["display"], "pad": tuple(c["pad"]), "file": c["file"]})
    named = [c for c in clips if not c["by_pad"]]
    datasets = sorted({split_style(c["styles"][0])[0] for c in named if c["label"] != "neutral"}) or [1]
    for c in named:
        index += 1
        if c["label"] == "neutral":
            targets = [(ds, s) for ds, s in map(split_style, c["styles"]) if ds in datasets]
        else:
            targets = [split_style(c["styles"][0])]
        for ds, style in targets:
            os.symlink(c["path"], os.path.join(root, "expression", staged_name(ds, c["content"], style, index) + ".bvh"))
    return records


def unlisted(clips_dir, clips):
    listed = {os.path.realpath(c["path"]) for c in clips}
    count = 0
    for base, _, files in os.walk(clips_dir):
        count += sum(1 for f in files if f.lower().endswith(".bvh") and os.path.realpath(os.path.join(base, f)) not in listed)
    return count


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("clips", help="folder of your BVH clips")
    ap.add_argument("--labels", help="the labels CSV (default CLIPS/labels.csv)")
    ap.add_argument("--out", required=True, help="folder to write the models, REPORT.md and eemc-models.pack into")
    ap.add_argument("--eemc", default=os.path.join(train.ROOT, "build", "release", "bin", "eemc"))
    ap.add_argument("--provenance", default=None, help="what the manifest says the data is (default: the labels CSV's path)")
    ap.add_argument("--search-iterations", type=int, default=8, help="randomised-search candidates per forest (0: none)")
    ap.add_argument("--classifier-budget", default="250x6", help="each classifier axis within TREESxDEPTH")
    ap.add_argument("--epochs", type=int, default=512, help="autoencoder epochs")
    ap.add_argument("--augment", default="mirrored,reversed,tempo:0.85,tempo:1.15")
    ap.add_argument("--check", action="store_true", help="check the labels and clips, say what would be trained, and stop")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=20261212)
    return ap.parse_args(argv)


def main(argv=None):
    a = parse_args(argv)
    if not os.path.exists(a.eemc):
        raise SystemExit(f"train_own: {a.eemc} not found; build the eemc CLI first or pass --eemc")
    if not os.path.isdir(a.clips):
        raise SystemExit(f"train_own: {a.clips}: not a folder")
    ex.use_eemc(a.eemc)
    labels = a.labels or os.path.join(a.clips, "labels.csv")
    try:
        clips = read_labels(labels, a.clips, a.eemc)
    except LabelError as e:
        raise SystemExit(f"train_own: {e}")
    counts = {}
    for c in clips:
        name = c["label"] + (" (by PAD)" if c["by_pad"] else "")
        counts[name] = counts.get(name, 0) + 1
    print(f"train_own: {labels}: {len(clips)} clips ({sum(c['by_pad'] for c in clips)} labelled by PAD): "
          + ", ".join(f"{n} {k}" for k, n in counts.items()), flush=True)
    if a.check:
        return
    args = train.parse_args(["--eemc", a.eemc, "--out", a.out, "--search-iterations", str(a.search_iterations),
                             "--classifier-budget", a.classifier_budget, "--augment", a.augment, "--jobs", str(a.jobs),
                             "--seed", str(a.seed)])
    args.ae_epochs = a.epochs
    smallest = min(train.SEARCH_SPACE["n_estimators"]) * 2 ** min(train.SEARCH_SPACE["max_depth"])
    if a.search_iterations > 0 and args.budget[0] * 2 ** args.budget[1] < smallest:
        raise SystemExit(f"train_own: --classifier-budget {a.classifier_budget} is below the search's smallest candidate "
                         f"({smallest} = 150 trees x 2^4); raise it or pass --search-iterations 0")
    # The grouped search splits the clips left after the held-out ones (one or a fifth of each label's).
    held_out = len(train.stratified_clip_split(clips, 0.2, random.Random(a.seed))[1])
    args.folds = min(args.folds, len(clips) - held_out)
    if args.folds < 2:
        raise SystemExit(f"train_own: {labels}: {len(clips)} clips leave {len(clips) - held_out} to train on after the "
                         f"{held_out} held out; the search needs at least 2: label more clips")
    os.makedirs(a.out, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="eemc-own-data-") as root:
        args.own_clips = stage(clips, root)
        args.data = os.path.join(root, "clips")  # `eemc variants` reads the staged names
        args.expression_data = os.path.join(root, "expression")
        args.provenance_data = a.provenance or f"own clips labelled in {os.path.abspath(labels)}"
        args.skipped = {"not in the labels": unlisted(a.clips, clips)}
        with open(os.path.join(a.out, "own-data-clips.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["name", "file", "label", "pleasure", "arousal", "dominance", "content"])
            for r in args.own_clips:
                w.writerow([r["name"], r["file"], r["label"], *r["pad"], r["content"]])
        train.run(args)


if __name__ == "__main__":
    main()
