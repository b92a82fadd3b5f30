"""The feature table's contract: metadata columns, feature names, feature sets, class order.

A feature table (``features.parquet``, written by :func:`rvfault.features.table.featurize`) has
one row per window. The first columns are :data:`META_COLUMNS` (their kinds in
:data:`META_KINDS`); every other column is a float feature named
``<set>__<channel>__<feature>``, where ``<set>`` is one of :data:`FEATURE_SETS`. The writer
(:mod:`rvfault.features.table`) and every reader (:mod:`rvfault.learn`) take the columns, the
grammar and the validation from this module only: :func:`format_feature` builds a name,
:func:`parse_feature` is the one parser, :func:`validate_table` the one check of a table.

Class names are those of the fault catalogue (:data:`rvfault.dynamics.defects.fault_classes.FAULT_CLASSES`);
:data:`CLASS_ORDER` is their report order.

Examples
--------
>>> format_feature("ci", "acc_housing_1", "rms")
'ci__acc_housing_1__rms'
>>> parse_feature("sb__transmission_error__cycloid_mesh_h1_peak_amplitude")
FeatureName(set='sb', channel='transmission_error', feature='cycloid_mesh_h1_peak_amplitude')
>>> parse_feature("run_id") is None
True
>>> feature_columns(["run_id", "ci__a__rms", "label", "x"])
['ci__a__rms']
>>> class_order(["pin_hole", "healthy", "pin_hole+carrier_hole"])
['healthy', 'pin_hole', 'pin_hole+carrier_hole']
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..errors import DatasetError, ParameterError
from ..dynamics.defects.fault_classes import FAULT_CLASSES

__all__ = ["META_COLUMNS", "META_KINDS", "RUN_CONSTANT", "FEATURE_SETS", "ORDER_SETS", "SEPARATOR",
           "CLASS_ORDER", "HEALTHY", "FeatureName", "format_feature", "parse_feature",
           "feature_columns", "feature_sets_of", "select_feature_columns", "check_sets",
           "class_order", "validate_table", "load_feature_table", "TABLE_FILE"]

#: Metadata columns of the feature table, in order; everything else is a feature.
META_COLUMNS = ("run_id", "window", "unit_id", "label", "severity", "speed_rpm", "load",
                "snr_db", "condition", "fs_hz")

#: Kind of each metadata column: ``int``, ``float`` or ``str``. Units: severity [multiple of
#: the typical tolerance], speed_rpm [rpm], load [fraction of the rated torque], snr_db [dB],
#: fs_hz [Hz]; ``condition`` is ``"<speed>rpm_<load>"``.
META_KINDS = {"run_id": "int", "window": "int", "unit_id": "int", "label": "str",
              "severity": "float", "speed_rpm": "float", "load": "float", "snr_db": "float",
              "condition": "str", "fs_hz": "float"}

#: Metadata columns that are constant within a run (a run is one unit at one condition).
RUN_CONSTANT = ("unit_id", "label", "severity", "speed_rpm", "load", "snr_db", "fs_hz")

#: Feature sets, the ``<set>`` of ``<set>__<channel>__<feature>``: condition indicators,
#: characteristic-band (sideband) metrics, log-binned amplitude spectrum, envelope-spectrum
#: lines of local damage in the housing acceleration (:mod:`rvfault.features.envelope`).
#: ``tsa``: shaft-synchronous averages of every shaft and their indicators
#: (:mod:`rvfault.features.synchronous`, issue 22).
FEATURE_SETS = ("ci", "sb", "spec", "env", "tsa")
#: Feature sets of profile runs only (:mod:`rvfault.features.angle_domain`): ``ord``, the
#: order-domain features on the output angle. Names parse and validate like the others.
ORDER_SETS = ("ord",)
_KNOWN_SETS = FEATURE_SETS + ORDER_SETS

#: Separator of the three parts of a feature name.
SEPARATOR = "__"

#: The label of fault-free units.
HEALTHY = "healthy"
#: Report order of the single fault classes (the catalogue's order); combinations and
#: unknown labels follow, sorted.
CLASS_ORDER = tuple(FAULT_CLASSES)

#: File name of the feature table inside a dataset directory.
TABLE_FILE = "features.parquet"


class FeatureName(NamedTuple):
    """The three parts of a feature column name."""

    set: str
    channel: str
    feature: str


def format_feature(set_: str, channel: str, feature: str) -> str:
    """The column name ``<set>__<channel>__<feature>`` (the feature may contain ``__``)."""
    if set_ not in _KNOWN_SETS:
        raise ParameterError("feature set", f"unknown set {set_!r}",
                             f"choose from {', '.join(_KNOWN_SETS)}")
    if not channel or SEPARATOR in channel:
        raise ParameterError("channel", f"{channel!r} is empty or contains {SEPARATOR!r}",
                             "name channels without a double underscore")
    return SEPARATOR.join((set_, channel, feature))


def parse_feature(name) -> FeatureName | None:
    """The parts of a feature column name; None for a metadata or foreign column."""
    name = str(name)
    if name in META_COLUMNS:
        return None
    parts = name.split(SEPARATOR, 2)
    if len(parts) < 3 or parts[0] not in _KNOWN_SETS or not parts[1] or not parts[2]:
        return None
    return FeatureName(*parts)


def feature_columns(columns) -> list:
    """Columns that are features, in table order."""
    return [c for c in columns if parse_feature(c) is not None]


def feature_sets_of(columns) -> list:
    """Sorted feature sets present among ``columns``."""
    return sorted({parse_feature(c).set for c in feature_columns(columns)})


def select_feature_columns(columns, sets=FEATURE_SETS, channels=()) -> list:
    """Feature columns whose set is in ``sets`` (and channel in ``channels``, if given).

    Examples
    --------
    >>> select_feature_columns(["run_id", "ci__acc__rms", "spec__acc__b001", "sb__enc__x"],
    ...                        ["ci", "sb"])
    ['ci__acc__rms', 'sb__enc__x']
    """
    out = []
    for c in columns:
        p = parse_feature(c)
        if p is None or p.set not in sets or (channels and p.channel not in channels):
            continue
        out.append(c)
    return out


def check_sets(sets, what: str = "--sets") -> tuple:
    """``sets`` as a tuple, or a ParameterError naming an unknown or missing set."""
    sets = (sets,) if isinstance(sets, str) else tuple(sets)
    bad = [s for s in sets if s not in FEATURE_SETS]
    if bad or not sets:
        raise ParameterError(what, f"unknown feature set(s) {bad}" if bad else "no feature set",
                             f"choose from {', '.join(FEATURE_SETS)}")
    return sets


def class_order(labels) -> list:
    """Labels in report order: :data:`CLASS_ORDER` first, then the rest sorted."""
    present = set(map(str, labels))
    return [c for c in CLASS_ORDER if c in present] + sorted(present - set(CLASS_ORDER))


def validate_table(df, source: str = "<table>"):
    """Check the schema and the grouping; return a clean copy sorted by run and window.

    Non-finite feature values become NaN (the classifier pipelines impute them).

    Raises
    ------
    rvfault.errors.DatasetError
        A missing metadata column, no feature column, no row, missing metadata values, a
        duplicate window, a run mixing units or operating points, a single class, or a
        sampling rate that differs between classes (a classifier could learn the rate).
    """
    import pandas as pd

    regen = "regenerate the table with `rvfault features`"
    missing = [c for c in META_COLUMNS if c not in df.columns]
    if missing:
        raise DatasetError(source, f"missing metadata column(s) {missing}", regen)
    feats = feature_columns(df.columns)
    if not feats:
        raise DatasetError(source, "no feature columns named <set>__<channel>__<feature>", regen)
    if len(df) == 0:
        raise DatasetError(source, "the table has no rows", "generate a dataset first")
    out = pd.DataFrame(index=range(len(df)))
    for c in META_COLUMNS:
        col = df[c].reset_index(drop=True)
        if META_KINDS[c] == "str":
            if col.isna().any():
                raise DatasetError(source, f"column {c!r} has missing values", regen)
            out[c] = col.astype(str)
            continue
        num = pd.to_numeric(col, errors="coerce")
        if num.isna().any():  # snr_db may be +inf (noiseless), never NaN
            raise DatasetError(source, f"column {c!r} must be numeric without missing values",
                               regen)
        out[c] = num.astype("int64") if META_KINDS[c] == "int" else num.astype("float64")
    X = df[feats].reset_index(drop=True).apply(pd.to_numeric, errors="coerce")
    X = X.astype("float64").replace([np.inf, -np.inf], np.nan)
    out = pd.concat([out, X], axis=1)
    dups = out.duplicated(["run_id", "window"])
    if dups.any():
        dup = out.loc[dups, ["run_id", "window"]].iloc[0]
        raise DatasetError(source, f"duplicate window (run_id={dup.run_id}, "
                           f"window={dup.window})", regen)
    per_run = out.groupby("run_id")[list(RUN_CONSTANT)].nunique(dropna=False)
    mixed = per_run.columns[(per_run > 1).any()].tolist()
    if mixed:
        run = int(per_run.index[(per_run[mixed[0]] > 1).to_numpy()][0])
        raise DatasetError(source, f"run {run} mixes several values of {mixed}; a run must be "
                           "one unit at one operating point", "give each recording its own run_id")
    if out["label"].nunique() < 2:
        raise DatasetError(source, f"only one class ({out['label'].iloc[0]!r})",
                           "generate at least two fault classes")
    fs = out.groupby("label")["fs_hz"].unique()
    levels = set(out["fs_hz"].unique())
    uneven = [lab for lab, v in fs.items() if set(v) != levels]
    if len(levels) > 1 and uneven:
        raise DatasetError(source, f"sampling rate differs between classes ({uneven} lack some "
                           f"of {sorted(levels)} Hz): a classifier could learn the rate instead "
                           "of the fault", "record every class at every rate, or resample to "
                           "one rate")
    return out.sort_values(["run_id", "window"], kind="stable").reset_index(drop=True)


def load_feature_table(path):
    """Read and validate a feature table (``DIR`` or ``DIR/features.parquet``).

    Raises
    ------
    rvfault.errors.DatasetError
        Missing or unreadable file, or a table that fails :func:`validate_table`.
    """
    import pandas as pd

    path = Path(path)
    if path.is_dir():
        path = path / TABLE_FILE
    if not path.is_file():
        raise DatasetError(str(path), "feature table not found",
                           f"run `rvfault features {path.parent}` first, or pass the directory "
                           f"that holds {TABLE_FILE}")
    try:
        df = pd.read_parquet(path)
    except Exception as exc:  # pyarrow raises several types for a corrupt file
        raise DatasetError(str(path), f"cannot read the feature table ({type(exc).__name__}: "
                           f"{exc})", "regenerate it with `rvfault features`") from None
    return validate_table(df, source=str(path))
