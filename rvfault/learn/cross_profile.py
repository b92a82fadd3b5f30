"""Cross-profile benchmark (issue 12): how much accuracy is lost when a classifier trained at
constant speed meets duty cycles (and the reverse), with time-domain versus order-domain
features.

For each direction (``constant -> cycles``, ``cycles -> constant``) and each feature group
(``time``: the ``ci`` and ``spec`` sets, in Hz and seconds; ``order``: the ``ord`` set, in
orders of the output angle measured by the encoder) the window accuracy is measured twice on
the same unit folds (:func:`rvfault.learn.splits.split_profile`, disjoint units):

* ``same``: trained and tested on the training profiles (the reference);
* ``cross``: trained on the training profiles, tested on the other ones;

``drop = same − cross``. The classifier is a random forest (300 trees, median imputation of
the NaN order features of windows that turn too little), seeded.

Examples
--------
Run on a profile dataset (``rvfault generate robot_cycle``)::

    from rvfault.features.angle_domain import profile_feature_table
    from rvfault.learn.cross_profile import cross_profile_benchmark, format_table
    df = profile_feature_table("datasets/robot_cycle")
    print(format_table(cross_profile_benchmark(df, constant=["cruise"])))
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError

__all__ = ["FEATURE_GROUPS", "cross_profile_benchmark", "format_table"]

#: Feature groups compared: name -> feature sets.
FEATURE_GROUPS = {"time": ("ci", "spec"), "order": ("ord",)}


def _model(seed: int):
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.impute import SimpleImputer
    from sklearn.pipeline import make_pipeline

    return make_pipeline(SimpleImputer(strategy="median", keep_empty_features=True),
                         RandomForestClassifier(n_estimators=300, random_state=seed,
                                                n_jobs=1))


def cross_profile_benchmark(df, constant, n_splits: int = 3, seed: int = 0,
                            groups=None) -> list:
    """Accuracies same-profile vs cross-profile per direction and feature group.

    Parameters
    ----------
    df : pandas.DataFrame
        A profile feature table (:func:`rvfault.features.angle_domain.profile_feature_table`).
    constant : sequence of str
        The constant-speed profiles; every other profile of the table is a duty cycle.
    n_splits : int
        Unit folds.
    seed : int
    groups : dict, optional
        Feature groups (default :data:`FEATURE_GROUPS`).

    Returns
    -------
    list of dict
        ``direction``, ``features``, ``n_features``, ``same``, ``cross``, ``drop`` (window
        accuracies, mean over the folds), ``cross_by_phase`` (cross-profile accuracy of the
        test windows of each profile phase, pooled over the folds), ``folds``.
    """
    from ..features.schema import select_feature_columns, validate_table
    from .splits import check_disjoint, row_profiles, split_profile

    df = validate_table(df, "<profile table>")
    groups = FEATURE_GROUPS if groups is None else groups
    profiles = sorted(set(row_profiles(df)))
    constant = sorted(set(constant))
    cycles = [p for p in profiles if p not in constant]
    if not cycles or not set(constant) <= set(profiles):
        raise ParameterError("constant", f"{constant} must be some, not all, of the table's "
                             f"profiles {profiles}", "name the constant-speed profiles")
    y = df["label"].to_numpy()
    rows = []
    for train, test in ((constant, cycles), (cycles, constant)):
        split, why = split_profile(df, train, test, n_splits, seed)
        if split is None:
            raise ParameterError("df", why, "give a table with two units per class or more")
        check_disjoint(df, split)                         # raises on any leakage
        prof = row_profiles(df)
        phase = df["condition"].astype(str).str.split("/", n=1).str[1].to_numpy(object)
        for gname, sets in groups.items():
            cols = select_feature_columns(df.columns, sets)
            if not cols:
                continue
            X = df[cols].to_numpy(dtype=float)
            same, cross = [], []
            hits = {}                                     # phase -> [correct, windows]
            for f in split.folds:
                model = _model(seed).fit(X[f.train], y[f.train])
                ok = model.predict(X[f.test]) == y[f.test]
                cross.append(float(np.mean(ok)))
                for ph, k in zip(phase[f.test], ok):
                    h = hits.setdefault(ph, [0, 0])
                    h[0] += int(k)
                    h[1] += 1
                # the reference: the held-out units on the training profiles
                units_test = np.unique(df["unit_id"].to_numpy()[f.test])
                ref = np.flatnonzero(np.isin(prof, train)
                                     & np.isin(df["unit_id"].to_numpy(), units_test))
                same.append(float(np.mean(model.predict(X[ref]) == y[ref])))
            rows.append({"direction": f"{'+'.join(train)} -> {'+'.join(test)}",
                         "features": gname, "n_features": len(cols),
                         "same": float(np.mean(same)), "cross": float(np.mean(cross)),
                         "drop": float(np.mean(same) - np.mean(cross)),
                         "cross_by_phase": {ph: h[0] / h[1] for ph, h in sorted(hits.items())},
                         "folds": len(split.folds)})
    return rows


def format_table(rows) -> str:
    """The benchmark rows as a Markdown table; a row with ``same_sd``, ``cross_sd`` and
    ``drop_sd`` (the spread over seeds of ``rvfault profile-benchmark --seeds``) gives each
    standard deviation in brackets.

    Examples
    --------
    >>> print(format_table([{"direction": "a -> b", "features": "time", "n_features": 3,
    ...                      "same": 0.8, "cross": 0.6, "drop": 0.2, "same_sd": 0.01,
    ...                      "cross_sd": 0.02, "drop_sd": 0.015}]).splitlines()[-1])
    | a -> b | time (3) | 0.800 (0.010) | 0.600 (0.020) | +0.200 (0.015) |
    """
    out = ["| train -> test | features | same-profile acc. | cross-profile acc. | drop |",
           "|---|---|---|---|---|"]

    def cell(r, k, fmt):
        sd = r.get(f"{k}_sd")
        return format(r[k], fmt) + (f" ({sd:.3f})" if sd is not None else "")

    for r in rows:
        out.append(f"| {r['direction']} | {r['features']} ({r['n_features']}) | "
                   f"{cell(r, 'same', '.3f')} | {cell(r, 'cross', '.3f')} | "
                   f"{cell(r, 'drop', '+.3f')} |")
    return "\n".join(out)
