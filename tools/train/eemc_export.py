"""Exporters from Python-trained models to the files eemc loads (docs/model-format.md).

Shared by the parity-fixture generator (tools/fixtures/) and the training pipeline (tools/train/):
  * export_xgboost      - XGBoost Booster -> XGBoost's own JSON (Booster.save_model), checked for what eemc reads
  * export_mlp_layers   - dense layers (weights [out][in], bias, activation) -> "eemc-mlp" JSON
  * export_sklearn_mlp  - scikit-learn MLPRegressor (+ optional StandardScalers) -> "eemc-mlp" JSON
  * mlp_reference_predict - numpy forward pass of an eemc-mlp dict (the semantics eemc implements)
  * standardiser_from_rows / guard_std - mean/std with eemc's zero/noise-variance guard
  * write_bundle_manifest - the models/eemc-models.json manifest

Run with Debian's interpreter (/usr/bin/python3): it has python3-xgboost, python3-sklearn, python3-numpy.
"""
import datetime
import json
import math
import os

import numpy as np

FEATURE_SET_VERSION = "lma-v1"
# Must match include/eemc/core/lma_feature_set.hpp; the C++ bundle loader compares them.
LMA_FEATURE_NAMES = [
    "max_hand_distance", "avg_l_hand_hip_distance", "avg_r_hand_hip_distance", "max_stride_length",
    "avg_l_hand_chest_distance", "avg_r_hand_chest_distance", "avg_l_elbow_hip_distance",
    "avg_r_elbow_hip_distance", "avg_chest_pelvis_distance", "avg_neck_chest_distance",
    "avg_total_body_volume", "avg_lower_body_volume", "avg_upper_body_volume", "avg_area_hands_neck",
    "avg_area_feet_hip", "l_hand_speed", "r_hand_speed", "l_foot_speed", "r_foot_speed", "neck_speed",
    "l_hand_acceleration", "r_hand_acceleration", "l_foot_acceleration", "r_foot_acceleration",
    "neck_acceleration",
]

# The emotion labels (docs/method.md, Emotion labels) come from the C++ table (include/eemc/models/emotion_labels.hpp)
# through `eemc labels --json`, so trainer and runtime cannot disagree: (key, display, source styles, P, A, D).
_EEMC_CLI = os.environ.get("EEMC_CLI", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "build", "release", "bin", "eemc"))
_EMOTION_LABELS = None


def use_eemc(path):
    """The eemc CLI the label table is read from (train.py passes its --eemc)."""
    global _EEMC_CLI, _EMOTION_LABELS
    _EEMC_CLI, _EMOTION_LABELS = path, None


def emotion_labels():
    global _EMOTION_LABELS
    if _EMOTION_LABELS is None:
        import subprocess
        try:
            r = subprocess.run([_EEMC_CLI, "labels", "--json"], capture_output=True, text=True, check=True)
        except (OSError, subprocess.CalledProcessError) as e:
            raise SystemExit(f"eemc_export: cannot read the label table from '{_EEMC_CLI} labels --json' ({e}); build the CLI or set EEMC_CLI")
        _EMOTION_LABELS = [(l["key"], l["display"], list(l["source_styles"]), *[float(v) for v in l["pad"]]) for l in json.loads(r.stdout)]
    return _EMOTION_LABELS


IDENTITY_OBJECTIVES = ("reg:squarederror", "reg:absoluteerror", "reg:pseudohubererror")

# eemc's guard (include/eemc/models/feature_standardiser.hpp): a std this small relative to the mean is float
# noise or a constant feature, and dividing by it would amplify noise; such a feature is only centred.
STD_REL_TOL = 1e-6
STD_ABS_TOL = 1e-12


def guard_std(mean, std):
    mean = np.asarray(mean, dtype=np.float64)
    std = np.asarray(std, dtype=np.float64).copy()
    degenerate = std <= STD_REL_TOL * np.abs(mean) + STD_ABS_TOL
    std[degenerate] = 1.0
    return std, np.nonzero(degenerate)[0].tolist()


def standardiser_from_rows(rows):
    """Mean and raw (population) std per column, ignoring NaN. The std is stored unguarded in the manifest;
    eemc and standardise() below apply guard_std identically."""
    rows = np.asarray(rows, dtype=np.float64)
    return np.nanmean(rows, axis=0), np.nanstd(rows, axis=0)


def standardise(rows, mean, std):
    """What eemc does: (x - mean) / guarded std in double, then rounded to float32 (XGBoost's input type)."""
    scale, _ = guard_std(mean, std)
    return ((np.asarray(rows, dtype=np.float64) - mean) / scale).astype(np.float32)


def destandardise(z, mean, std):
    scale, _ = guard_std(mean, std)
    return np.asarray(z, dtype=np.float64) * scale + mean


def forest_role(field, index=None):
    """The role a bundle's forest records (learner.attributes.eemc_role): the manifest field that names it,
    e.g. forest_role("classifier.pleasure") or forest_role("generator.direct_forests", 7). eemc refuses a
    bundle whose files are named for another part than the one they were trained for."""
    return field if index is None else f"{field}[{index}]"


def export_xgboost(booster, path, feature_names=None, role=None):
    """Save an XGBoost regressor as JSON and check the parts eemc relies on. Returns the parsed JSON.
    role: the forest's part in a bundle (forest_role), kept in the file as learner.attributes.eemc_role."""
    if feature_names is not None:
        booster.feature_names = list(feature_names)
    if role is not None:
        booster.set_attr(eemc_role=role)
    if not str(path).endswith(".json"):
        raise ValueError("XGBoost picks the format from the extension: use .json")
    booster.save_model(str(path))
    with open(path) as f:
        model = json.load(f)
    learner = model["learner"]
    objective = learner["objective"]["name"]
    if objective not in IDENTITY_OBJECTIVES:
        raise ValueError(f"{path}: objective {objective} is not an identity-link regression objective")
    if learner["gradient_booster"]["name"] != "gbtree":
        raise ValueError(f"{path}: only gbtree boosters are supported")
    return model


def _finite_list(values, what):
    out = [float(v) for v in np.asarray(values, dtype=np.float64).ravel()]
    for i, v in enumerate(out):
        if not math.isfinite(v):
            raise ValueError(f"{what}[{i}] is not finite")
    return out


def mlp_dict(layers, input_mean=None, input_std=None, output_mean=None, output_std=None, meta=None):
    """layers: list of (weights [out][in], bias [out], activation). Returns the eemc-mlp JSON object."""
    if not layers:
        raise ValueError("an MLP needs at least one layer")
    input_size = int(np.asarray(layers[0][0]).shape[1])
    doc = {"format": "eemc-mlp", "format_version": 1, "input_size": input_size}
    if meta:
        doc["meta"] = meta
    width = input_size
    out_layers = []
    for i, (w, b, act) in enumerate(layers):
        w = np.asarray(w, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64).ravel()
        if w.ndim != 2 or w.shape[1] != width or b.shape[0] != w.shape[0]:
            raise ValueError(f"layer {i}: weights {w.shape} / bias {b.shape} do not chain from width {width}")
        out_layers.append({
            "activation": act,
            "bias": _finite_list(b, f"layers[{i}].bias"),
            "weights": [_finite_list(row, f"layers[{i}].weights[{r}]") for r, row in enumerate(w)],
        })
        width = w.shape[0]
    doc["layers"] = out_layers
    if input_mean is not None:
        doc["input_standardiser"] = {"mean": _finite_list(input_mean, "input mean"), "std": _finite_list(input_std, "input std")}
    if output_mean is not None:
        doc["output_destandardiser"] = {"mean": _finite_list(output_mean, "output mean"), "std": _finite_list(output_std, "output std")}
    return doc


def write_json(doc, path):
    # allow_nan=False: NaN is not JSON; better to fail here than to write a file eemc rejects.
    with open(path, "w") as f:
        json.dump(doc, f, separators=(",", ":"), allow_nan=False)
        f.write("\n")


def export_mlp_layers(layers, path, **kwargs):
    doc = mlp_dict(layers, **kwargs)
    write_json(doc, path)
    return doc


_SKLEARN_ACTIVATIONS = {"relu": "relu", "tanh": "tanh", "logistic": "sigmoid", "identity": "identity"}


def export_sklearn_mlp(mlp, path, input_scaler=None, output_scaler=None, meta=None):
    """MLPRegressor: coefs_[i] is [in][out], so each layer is transposed; hidden layers share one activation,
    the output layer is identity (MLPRegressor's out_activation_)."""
    hidden = _SKLEARN_ACTIVATIONS[mlp.activation]
    n = len(mlp.coefs_)
    layers = []
    for i, (w, b) in enumerate(zip(mlp.coefs_, mlp.intercepts_)):
        act = hidden if i < n - 1 else _SKLEARN_ACTIVATIONS[mlp.out_activation_]
        layers.append((np.asarray(w).T, b, act))
    kwargs = {}
    if input_scaler is not None:
        kwargs["input_mean"], kwargs["input_std"] = input_scaler.mean_, input_scaler.scale_
    if output_scaler is not None:
        kwargs["output_mean"], kwargs["output_std"] = output_scaler.mean_, output_scaler.scale_
    return export_mlp_layers(layers, path, meta=meta, **kwargs)


def mlp_reference_predict(doc, rows):
    """numpy forward pass with eemc-mlp semantics (float64)."""
    x = np.asarray(rows, dtype=np.float64)
    if "input_standardiser" in doc:
        s = doc["input_standardiser"]
        x = (x - np.asarray(s["mean"])) / np.asarray(s["std"])
    for layer in doc["layers"]:
        x = x @ np.asarray(layer["weights"]).T + np.asarray(layer["bias"])
        act = layer["activation"]
        if act == "relu":
            x = np.maximum(x, 0.0)
        elif act == "tanh":
            x = np.tanh(x)
        elif act in ("sigmoid", "logistic"):
            x = 1.0 / (1.0 + np.exp(-x))
    if "output_destandardiser" in doc:
        s = doc["output_destandardiser"]
        x = x * np.asarray(s["std"]) + np.asarray(s["mean"])
    return x


def label_table():
    return [{"key": k, "display": d, "source_styles": s, "pad": [p, a, dd]} for k, d, s, p, a, dd in emotion_labels()]


def write_bundle_manifest(path, classifier, standardiser, generator=None, provenance=None, classifier_context_windows=0,
                          expression=None):
    """Write models/eemc-models.json. classifier: {"pleasure": file, "arousal": file, "dominance": file};
    standardiser: (mean, raw std) over the 25 features (eemc applies guard_std on load); generator: {"latent_forests": [5 files],
    "decoder": file, "direct_forests": [25 files] (optional)}; file names are relative to the manifest.
    provenance: {"data": str, "created": ISO date (default today), "metrics": {name: number or nested}}.
    classifier_context_windows > 0: the classifier forests take 50 inputs, the 25 standardised features and
    the standardised mean of the last N windows' features ("context_mean_" + name). expression: the expression
    layer's file (format eemc-expression, written by `eemc learn-expression`), optional."""
    mean, std = standardiser
    prov = dict(provenance or {})
    prov.setdefault("created", datetime.date.today().isoformat())
    prov.setdefault("data", "unknown")
    doc = {
        "format": "eemc-models",
        "format_version": 1,
        "feature_set": {"version": FEATURE_SET_VERSION, "names": LMA_FEATURE_NAMES},
        "standardiser": {"mean": _finite_list(mean, "mean"), "std": _finite_list(std, "std")},
        "labels": label_table(),
        "classifier": dict(classifier),
        **({"classifier_context": {"windows": int(classifier_context_windows)}} if classifier_context_windows else {}),
        "provenance": prov,
    }
    if generator is not None:
        doc["generator"] = dict(generator)
        doc["generator"].setdefault("latent_size", len(generator["latent_forests"]))
    if expression is not None:
        doc["expression"] = expression
    base = os.path.dirname(os.path.abspath(path))
    for rel in list(classifier.values()) + list((generator or {}).get("latent_forests", [])) + \
            list((generator or {}).get("direct_forests", [])) + ([generator["decoder"]] if generator else []) + \
            ([expression] if expression else []):
        if not os.path.exists(os.path.join(base, rel)):
            raise FileNotFoundError(f"{path}: referenced model {rel} does not exist")
    with open(path, "w") as f:
        json.dump(doc, f, indent=1, allow_nan=False)
        f.write("\n")
    return doc
