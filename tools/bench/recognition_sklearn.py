#!/usr/bin/python3
"""palpa's recogniser (OpenCV cv::ml::RTrees) beside scikit-learn's RandomForestClassifier.

Both see the same feature vectors (`palpactl model features`: the scaled [ln mass, ln stiffness,
rigid, mu_s, mu_k] of every labelled trace, with their spreads) and the same hyperparameters
(n_trees -> n_estimators, max_depth -> max_depth, min_sample_count -> min_samples_split,
active_var_count -> max_features, bootstrap samples per tree). Each is cross-validated leave one
trial out with the same augmentation rules (palpa: each estimate becomes samples_per_estimate
samples with its object's spread; thesis: 10 samples with 20 % relative noise, and no mu_k, which
the thesis never measured: its column is 0, as recognizer.cpp's uses_feature has it), drawn here with
numpy instead of cv::RNG, so the two differ only by the forest implementation and the random draws.
The accuracies compared are those of the forest alone (the most voted object; palpa's open-set gate
is the same distance in both and is reported by palpactl).

    tools/bench/recognition_sklearn.py [--palpactl build/release/tools/palpactl/palpactl]
        [--traces tests/data/traces/recognition] [--seeds 1,2,3]

Prints per object and on average the accuracy and the mean probability of the true object, for
palpa's and the thesis's settings. Needs python3-sklearn (Debian). Figures only, nothing asserted.
"""

import argparse
import json
import os
import subprocess
import sys

import numpy as np

try:
    from sklearn.ensemble import RandomForestClassifier
except ImportError:  # pragma: no cover
    sys.exit("recognition_sklearn.py: needs scikit-learn (apt-get install python3-sklearn)")

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
LOG_MASS, LOG_STIFFNESS, RIGID, MU_S, MU_K = range(5)


def palpactl_json(palpactl, args):
    out = subprocess.run([palpactl] + args, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def class_stats(values, stds, rigid, cfg):
    """ClassStats::spread of recognizer.cpp: sqrt(trial_std^2 + estimate_std^2 + floor^2)."""
    n = len(values)
    mean = values.mean(axis=0)
    trial_std = values.std(axis=0, ddof=1) if n > 1 else np.zeros(5)
    estimate_std = np.sqrt((stds ** 2).mean(axis=0))
    floor = np.array([cfg["min_spread_log_mass"],
                      0.0 if rigid else cfg["min_spread_log_stiffness"], 0.0,
                      cfg["min_spread_mu"], cfg["min_spread_mu"]])
    return np.sqrt(trial_std ** 2 + estimate_std ** 2 + floor ** 2), mean


def augment(x, s, labels, cfg, rng):
    """The training set of recognizer.cpp's Recognizer::train for the method of `cfg`."""
    if cfg["method"] == "thesis":
        x = x.copy()
        x[:, MU_K] = 0.0  # recognizer.cpp's used_only: the thesis never measured mu_k
    classes = sorted(set(labels))
    spread = {}
    for c in classes:
        idx = [i for i, l in enumerate(labels) if l == c]
        spread[c], _ = class_stats(x[idx], s[idx], x[idx[0], RIGID] > 0.5, cfg)
    rows, y = [], []
    for i, label in enumerate(labels):
        rows.append(x[i])
        y.append(label)
        rigid = x[i, RIGID] > 0.5
        if cfg["method"] == "palpa":
            k = cfg["samples_per_estimate"] - 1
            rows.extend(x[i] + spread[label] * rng.standard_normal((k, 5)))
        else:
            k = cfg["thesis_samples_per_estimate"] - 1
            r = cfg["thesis_relative_noise"]
            noisy = np.repeat(x[i][None, :], k, axis=0)
            n = rng.standard_normal((k, 4))
            noisy[:, LOG_MASS] += np.log(np.maximum(1.0 + r * n[:, 0], 1e-3))
            if not rigid:
                noisy[:, LOG_STIFFNESS] += np.log(np.maximum(1.0 + r * n[:, 1], 1e-3))
            noisy[:, MU_S] *= 1.0 + r * n[:, 2]
            rows.extend(noisy)
        y.extend([label] * k)
    return np.array(rows, dtype=np.float32), np.array(y)


def leave_one_trial_out(x, s, labels, cfg, seed):
    classes = sorted(set(labels))
    right = {c: 0 for c in classes}
    tests = {c: 0 for c in classes}
    p_true = {c: 0.0 for c in classes}
    rng = np.random.default_rng(seed)
    for i in range(len(labels)):
        keep = [j for j in range(len(labels)) if j != i]
        xa, ya = augment(x[keep], s[keep], [labels[j] for j in keep], cfg, rng)
        forest = RandomForestClassifier(
            n_estimators=cfg["n_trees"], max_depth=cfg["max_depth"],
            min_samples_split=cfg["min_sample_count"], max_features=cfg["active_var_count"],
            bootstrap=True, random_state=int(rng.integers(2 ** 31)))
        forest.fit(xa, ya)
        xi = x[i:i + 1].copy()
        if cfg["method"] == "thesis":
            xi[:, MU_K] = 0.0
        p = forest.predict_proba(xi.astype(np.float32))[0]
        c = labels[i]
        tests[c] += 1
        right[c] += int(forest.classes_[int(np.argmax(p))] == c)
        p_true[c] += float(p[list(forest.classes_).index(c)]) if c in forest.classes_ else 0.0
    acc = {c: right[c] / tests[c] for c in classes}
    pt = {c: p_true[c] / tests[c] for c in classes}
    return acc, float(np.mean(list(acc.values()))), float(np.mean(list(pt.values())))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--palpactl", default=os.path.join(ROOT, "build", "release", "tools", "palpactl", "palpactl"))
    ap.add_argument("--traces", default=os.path.join(ROOT, "tests", "data", "traces", "recognition"))
    ap.add_argument("--seeds", default="1,2,3", help="scikit-learn runs (their mean is printed)")
    a = ap.parse_args()

    feats = palpactl_json(a.palpactl, ["model", "features", "--traces", a.traces])
    ev = palpactl_json(a.palpactl, ["model", "evaluate", "--traces", a.traces, "--method", "thesis", "--json"])
    rows = feats["explorations"]
    x = np.array([r["value"] for r in rows])
    s = np.array([r["std"] for r in rows])
    labels = [r["label"] for r in rows]
    classes = sorted(set(labels))
    seeds = [int(v) for v in a.seeds.split(",")]

    results = {}
    for method in ("palpa", "thesis"):
        cfg = feats[method]
        runs = [leave_one_trial_out(x, s, labels, cfg, seed) for seed in seeds]
        results[method] = (
            {c: float(np.mean([r[0][c] for r in runs])) for c in classes},
            float(np.mean([r[1] for r in runs])),
            float(np.mean([r[2] for r in runs])),
        )
    opencv = {"palpa": (ev["forest_accuracy"], ev["forest_mean_accuracy"], ev["mean_true_probability"]),
              "thesis": (ev["thesis"]["forest_accuracy"], ev["thesis"]["forest_mean_accuracy"],
                         ev["thesis"]["mean_true_probability"])}

    print(f"leave-one-trial-out, {len(rows)} explorations of {len(classes)} objects ({a.traces})")
    print(f"forest alone (most voted object); scikit-learn: mean of seeds {a.seeds}\n")
    for method in ("palpa", "thesis"):
        cfg = feats[method]
        print(f"{method}: n_trees {cfg['n_trees']}, max_depth {cfg['max_depth']}, "
              f"min_sample_count {cfg['min_sample_count']}, active_var_count {cfg['active_var_count']}, "
              f"samples/estimate {cfg['samples_per_estimate'] if method == 'palpa' else cfg['thesis_samples_per_estimate']}")
        print(f"  {'object':<14}{'OpenCV':>10}{'sklearn':>10}")
        for c in classes:
            print(f"  {c:<14}{100 * opencv[method][0][c]:>9.1f}%{100 * results[method][0][c]:>9.1f}%")
        print(f"  {'mean':<14}{100 * opencv[method][1]:>9.1f}%{100 * results[method][1]:>9.1f}%")
        print(f"  {'p(true)':<14}{100 * opencv[method][2]:>9.1f}%{100 * results[method][2]:>9.1f}%")
        diff = 100 * abs(opencv[method][1] - results[method][1])
        print(f"  difference of the mean accuracies: {diff:.1f} points\n")


if __name__ == "__main__":
    main()
