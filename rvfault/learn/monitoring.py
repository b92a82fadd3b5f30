"""The monitored-unit task: change detection against a unit's own healthy baseline (issue 22).

A reducer in a robot is watched against itself: recorded healthy when installed, then again
and again. A scenario with ``[faults] baselines = 2`` (:mod:`rvfault.datasets.scenario`) holds,
for every faulted unit, the same unit (the same part errors) healthy at the same conditions
twice. In the feature table these are the healthy runs of a unit id that also has faulted
runs. Per unit and condition, the first healthy run (lowest run id) is the **baseline**, the
other healthy runs are **healthy repeats**, the faulted runs the **changed** unit.

Change features: every feature of a window against the mean of the baseline run's windows,
``log(f) - log(mean_baseline)`` for a feature positive over the whole table (amplitudes,
powers, ratios: a change in dB / 20 ln 10), ``f - mean_baseline`` otherwise. The baseline run
itself is never scored.

Two detectors per fault class, AUROC of healthy repeats (negatives) against the class's
changed runs (positives), both on folds grouped by unit (:class:`StratifiedGroupKFold` on
``unit_id``; a unit's baseline, repeats and faulted runs are all on one side, checked per fold
and listed in the JSON):

* ``supervised``: L2 logistic regression (standardised, median-imputed, C = 0.1) trained on the
  change features of the training units' repeats and changed runs, scored on the test units;
* ``novelty``: no fault example at all, as a monitoring system starts: the mean squared
  z-score of the change features, z by the median and the IQR/1.349 of the training units'
  healthy repeats (robust: a few features with heavy tails do not dominate).

And, descriptively, the single change feature that separates the class best (AUROC over all
units, no fold: it names the channel and feature that carry the change; it is not a score).

Examples
--------
>>> import numpy as np, pandas as pd
>>> t = pd.DataFrame({"run_id": [0, 1, 2], "unit_id": [5, 5, 5],
...                   "label": ["healthy", "healthy", "pin_missing"],
...                   "condition": ["c"] * 3})
>>> roles(t).tolist()
['baseline', 'repeat', 'changed']
"""

from __future__ import annotations

import numpy as np

from ..features.schema import HEALTHY, class_order, feature_columns

__all__ = ["roles", "change_features", "monitored_units", "evaluate_monitoring"]


def roles(df):
    """Per row: ``baseline``, ``repeat``, ``changed`` (a monitored unit's), or ``""`` (a unit
    without both healthy and faulted runs at the row's condition)."""
    import pandas as pd

    out = pd.Series("", index=df.index, dtype=object)
    for (_, _), g in df.groupby(["unit_id", "condition"], sort=False):
        healthy = g["label"] == HEALTHY
        if not healthy.any() or healthy.all():
            continue
        runs = sorted(g.loc[healthy, "run_id"].unique())
        out[g.index[(g["run_id"] == runs[0]).to_numpy()]] = "baseline"
        out[g.index[healthy.to_numpy() & (g["run_id"] != runs[0]).to_numpy()]] = "repeat"
        out[g.index[~healthy.to_numpy()]] = "changed"
    return out


def monitored_units(df) -> list:
    """Unit ids with a baseline, at least one healthy repeat and faulted runs."""
    r = roles(df)
    units = []
    for u, g in df.groupby("unit_id"):
        rr = set(r[g.index])
        if {"baseline", "repeat", "changed"} <= rr:
            units.append(int(u))
    return units


def change_features(df, columns=None):
    """``(rows, X)``: the scored rows (repeats and changed runs of monitored units) and their
    change features against the baseline (module docstring)."""
    cols = feature_columns(df.columns) if columns is None else list(columns)
    r = roles(df)
    F = df[cols].to_numpy(dtype=float)
    positive = np.nanmin(np.where(np.isfinite(F), F, np.nan), axis=0) > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        G = np.where(positive, np.log(np.where(F > 0, F, np.nan)), F)
    out_rows, out = [], []
    base_mask = (r == "baseline").to_numpy()
    scored = ((r == "repeat") | (r == "changed")).to_numpy()
    keys = df["unit_id"].astype(str) + "|" + df["condition"].astype(str)
    ref = {}
    for k in np.unique(keys[base_mask]):
        m = base_mask & (keys == k).to_numpy()
        with np.errstate(all="ignore"):
            ref[k] = np.nanmean(G[m], axis=0)
    for i in np.flatnonzero(scored):
        k = keys.iloc[i]
        if k in ref:
            out_rows.append(i)
            out.append(G[i] - ref[k])
    X = np.array(out) if out else np.empty((0, len(cols)))
    return np.asarray(out_rows, dtype=int), X


def _auroc(y, s):
    from sklearn.metrics import roc_auc_score

    ok = np.isfinite(s)
    y, s = y[ok], s[ok]
    if y.all() or not y.any():
        return None
    return float(roc_auc_score(y, s))


def _novelty(Xtr_healthy, Xte):
    med = np.nanmedian(Xtr_healthy, axis=0)
    q75, q25 = np.nanpercentile(Xtr_healthy, [75, 25], axis=0)
    scale = (q75 - q25) / 1.349
    good = np.isfinite(scale) & (scale > 0) & np.isfinite(med)
    with np.errstate(all="ignore"):
        z = (Xte[:, good] - med[good]) / scale[good]
    z = np.where(np.isfinite(z), z, 0.0)
    return np.mean(z * z, axis=1)


def evaluate_monitoring(df, n_splits: int = 4, seed: int = 0, columns=None) -> dict | None:
    """The monitored-unit task on a validated feature table; None when it has no monitored
    unit with a baseline and a healthy repeat (module docstring).

    Returns
    -------
    dict
        ``units``, ``classes`` -> per class ``supervised`` / ``novelty`` (AUROC per fold,
        mean, std), ``best_feature`` (name, AUROC), ``runs`` (repeat and changed runs
        scored), and ``folds`` (test units, the leakage check).
    """
    import warnings

    from sklearn.impute import SimpleImputer
    from sklearn.linear_model import LogisticRegression
    from sklearn.model_selection import StratifiedGroupKFold
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    from .splits import derive_seed

    units = monitored_units(df)
    if len(units) < 2:
        return None
    sub = df[df["unit_id"].isin(units)].reset_index(drop=True)
    cols = feature_columns(sub.columns) if columns is None else list(columns)
    rows, X = change_features(sub, cols)
    if not len(rows):
        return None
    lab = sub["label"].to_numpy()[rows]
    unit = sub["unit_id"].to_numpy()[rows]
    run = sub["run_id"].to_numpy()[rows]
    out = {"units": units, "n_features": len(cols), "classes": {},
           "method": "change features against the unit's baseline run; AUROC of healthy "
                     "repeats vs the class's faulted runs on folds grouped by unit",
           "leakage_check": {"passed": True, "folds_checked": 0}}
    faults = [c for c in class_order(lab) if c != HEALTHY]
    for c in faults:
        # the units of this class (its changed runs and their repeats) and every other
        # monitored unit's repeats
        m = (lab == c) | (lab == HEALTHY)
        y = (lab[m] == c)
        g = unit[m]
        Xc = X[m]
        n_groups = len(np.unique(g[y]))
        k = min(n_splits, n_groups)
        res = {"supervised": [], "novelty": [],
               "runs": {"repeats": int(len(np.unique(run[m][~y]))),
                        "changed": int(len(np.unique(run[m][y])))}}
        if k >= 2:
            cv = StratifiedGroupKFold(n_splits=k, shuffle=True,
                                      random_state=derive_seed(seed, "monitor", c) % 2**31)
            for tr, te in cv.split(Xc, y, g):
                out["leakage_check"]["folds_checked"] += 1
                if set(g[tr]) & set(g[te]):
                    out["leakage_check"]["passed"] = False
                if y[tr].all() or not y[tr].any():
                    continue
                clf = make_pipeline(SimpleImputer(strategy="median", keep_empty_features=True),
                                    StandardScaler(),
                                    LogisticRegression(C=0.1, max_iter=2000))
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    clf.fit(np.nan_to_num(Xc[tr], nan=np.nan), y[tr])
                    s = clf.decision_function(Xc[te])
                a = _auroc(y[te], s)
                if a is not None:
                    res["supervised"].append(a)
                a = _auroc(y[te], _novelty(Xc[tr][~y[tr]], Xc[te]))
                if a is not None:
                    res["novelty"].append(a)
        for key in ("supervised", "novelty"):
            v = res[key]
            res[key] = {"folds": v, "mean": float(np.mean(v)) if v else None,
                        "std": float(np.std(v, ddof=1)) if len(v) > 1 else (0.0 if v else None)}
        best = (None, None)
        for j, name in enumerate(cols):
            a = _auroc(y, Xc[:, j])
            if a is not None:
                a = max(a, 1 - a)                 # a change either way
                if best[1] is None or a > best[1]:
                    best = (name, a)
        res["best_feature"] = {"name": best[0], "auroc_either_direction": best[1],
                               "note": "in-sample over every unit: names what carries the "
                                       "change, not a score"}
        out["classes"][c] = res
    return out
