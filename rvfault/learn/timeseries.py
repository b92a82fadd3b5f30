"""Time-series baselines of the field on raw windows: MiniRocket and a small 1D CNN (issue 22).

Both read the raw windows of the recorded channels (not the feature table) and run under the
same splits and scores as the feature baselines: the folds are those of
:func:`rvfault.learn.splits.make_splits` on the feature table, the windows matched row by row
on ``(run_id, window)``, and the metrics those of :mod:`rvfault.learn.evaluate` (accuracy,
balanced accuracy, macro-F1, per-class recall, fault-vs-healthy AUROC, the chance flag).

* :class:`MiniRocketClassifier`: MiniRocket features (Dempster, Schmidt and Webb, KDD 2021;
  sktime's ``MiniRocketMultivariate``) and a ridge classifier with its regularisation chosen
  by leave-one-out on the training rows (``RidgeClassifierCV``, the paper's pipeline). Extra
  ``minirocket``: ``pip install 'rvfault[minirocket]'`` (sktime 1.3, which installs beside
  rvfault's numpy 2.4, pandas 3.1, numba 0.68 and scikit-learn 1.9 without changing any of
  them; `pip install --dry-run aeon==1.6.0` would downgrade numpy to 2.3.5, pandas to
  3.0.6 and numba to 0.63.1).
* :class:`CNN1DClassifier`: a WDCNN-style network (Zhang et al., Sensors 17, 2017: a wide
  first kernel, then small ones), the kind the open deep-learning diagnosis benchmarks train
  (Zhao et al., ISA Transactions 107, 2020); PyTorch on the CPU, a fixed number of epochs
  (no early stopping: a validation split of training windows would share runs with them).
  Extra ``torch``.

Both estimators take 2-D ``X`` of shape ``(n_cases, n_channels * n_timepoints)`` (channel-
major), so that scikit-learn's estimator checks apply; ``n_channels`` reshapes it.

Examples
--------
>>> import numpy as np
>>> X = np.random.default_rng(0).standard_normal((4, 2 * 16))
>>> _as_panel(X, 2).shape
(4, 2, 16)
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted

from ..errors import ParameterError

__all__ = ["MiniRocketClassifier", "CNN1DClassifier", "TIMESERIES_BASELINES",
           "available_timeseries", "evaluate_timeseries"]

#: Minimum series length MiniRocket accepts (its dilated kernels have 9 taps).
_MIN_LENGTH = 9


def _validate(est, X, reset=True):
    from ..features.transformers import _validate as v

    return v(est, X, reset=reset)


def _validate_xy(est, X, y, reset=True):
    try:
        from sklearn.utils.validation import validate_data
    except ImportError:                                        # scikit-learn < 1.6
        return est._validate_data(X, y, reset=reset)
    return validate_data(est, X, y, reset=reset)


def _as_panel(X, n_channels):
    n_channels = int(n_channels)
    if n_channels < 1 or X.shape[1] % n_channels:
        raise ParameterError("n_channels", f"{X.shape[1]} columns are not {n_channels} "
                             "channels of equal length", "give X as (cases, channels * time)")
    P = X.reshape(X.shape[0], n_channels, -1)
    if P.shape[-1] < _MIN_LENGTH:                              # too short: zero-padded
        P = np.concatenate([P, np.zeros(P.shape[:2] + (_MIN_LENGTH - P.shape[-1],))], axis=-1)
    return P


class MiniRocketClassifier(ClassifierMixin, BaseEstimator):
    """MiniRocket features + ``RidgeClassifierCV`` (module docstring).

    Parameters
    ----------
    n_channels : int
        Channels of each case (X's columns are channel-major).
    num_kernels : int
        MiniRocket kernels (the paper's 10,000 by default).
    standardize : bool
        Scale each channel of each case by its own standard deviation first (the housing
        acceleration and the TE differ by orders of magnitude).
    random_state : int or None

    Attributes
    ----------
    classes_ : ndarray
    n_features_in_ : int
    """

    def __init__(self, n_channels=1, num_kernels=10_000, standardize=True, random_state=0):
        self.n_channels = n_channels
        self.num_kernels = num_kernels
        self.standardize = standardize
        self.random_state = random_state

    def _panel(self, X):
        P = _as_panel(X, self.n_channels).astype(np.float32)
        if self.standardize:
            sd = P.std(axis=-1, keepdims=True)
            P = (P - P.mean(axis=-1, keepdims=True)) / np.where(sd > 0, sd, 1.0)
        return P

    def fit(self, X, y):
        """Fit the kernels' biases and the ridge classifier on the training cases."""
        from sklearn.linear_model import RidgeClassifierCV
        from sklearn.preprocessing import StandardScaler

        from .._optional import require

        MiniRocket = require("sktime.transformations.panel.rocket", "minirocket").\
            MiniRocketMultivariate
        X, y = _validate_xy(self, X, y, reset=True)
        check_classification_targets(y)
        self.classes_ = np.unique(y)
        P = self._panel(X)
        self.transform_ = MiniRocket(num_kernels=int(self.num_kernels),
                                     random_state=self.random_state).fit(P)
        F = np.asarray(self.transform_.transform(P), dtype=float)
        self.scaler_ = StandardScaler().fit(F)
        self.ridge_ = RidgeClassifierCV(alphas=np.logspace(-3, 3, 10)).fit(
            self.scaler_.transform(F), y)
        return self

    def decision_function(self, X):
        check_is_fitted(self)
        X = _validate(self, X, reset=False)
        par = getattr(self.transform_, "parameters", None)
        if isinstance(par, tuple) and any(isinstance(a, np.ndarray) and not a.flags.writeable
                                          for a in par):
            # unpickled from a read-only memmap: sktime's numba kernel takes writable arrays
            self.transform_.parameters = tuple(np.array(a) if isinstance(a, np.ndarray)
                                               else a for a in par)
        F = np.asarray(self.transform_.transform(self._panel(X)), dtype=float)
        return self.ridge_.decision_function(self.scaler_.transform(F))

    def predict(self, X):
        d = self.decision_function(X)
        if d.ndim == 1:
            return self.ridge_.classes_[(d > 0).astype(int)]
        return self.ridge_.classes_[np.argmax(d, axis=1)]


class CNN1DClassifier(ClassifierMixin, BaseEstimator):
    """A small WDCNN-style 1D CNN on raw windows (module docstring).

    Layers: ``Conv1d(C, 16, 64, stride 8)`` - BN - ReLU - MaxPool(2), then three blocks
    ``Conv1d(k=3)`` - BN - ReLU - MaxPool(2) of 32, 64, 64 channels, a global average pool and a
    linear layer. Inputs are standardised per channel with the training cases' statistics.

    Parameters
    ----------
    n_channels : int
    epochs : int
        Passes over the training cases (fixed: no early stopping).
    batch_size : int
    lr : float
        Adam learning rate.
    random_state : int
    """

    def __init__(self, n_channels=1, epochs=30, batch_size=32, lr=1e-3, random_state=0):
        self.n_channels = n_channels
        self.epochs = epochs
        self.batch_size = batch_size
        self.lr = lr
        self.random_state = random_state

    def _net(self, c, k):
        import torch.nn as nn

        def block(i, o, kk, s=1):
            return [nn.Conv1d(i, o, kk, stride=s, padding=kk // 2), nn.BatchNorm1d(o),
                    nn.ReLU(), nn.MaxPool1d(2, ceil_mode=True)]

        return nn.Sequential(*block(c, 16, 64, 8), *block(16, 32, 3), *block(32, 64, 3),
                             *block(64, 64, 3), nn.AdaptiveAvgPool1d(1), nn.Flatten(),
                             nn.Linear(64, k))

    def _tensor(self, X):
        import torch

        P = _as_panel(X, self.n_channels)
        P = (P - self.mean_) / self.scale_
        return torch.as_tensor(P, dtype=torch.float32)

    def fit(self, X, y):
        """Train for ``epochs`` passes with Adam and cross-entropy."""
        from .._optional import require

        torch = require("torch", "torch")
        X, y = _validate_xy(self, X, y, reset=True)
        check_classification_targets(y)
        self.classes_, yi = np.unique(y, return_inverse=True)
        P = _as_panel(X, self.n_channels)
        self.mean_ = P.mean(axis=(0, 2), keepdims=True)[0]
        sd = P.std(axis=(0, 2), keepdims=True)[0]
        self.scale_ = np.where(sd > 0, sd, 1.0)
        g = torch.Generator().manual_seed(int(self.random_state or 0))
        torch.manual_seed(int(self.random_state or 0))
        net = self._net(P.shape[1], len(self.classes_))
        opt = torch.optim.Adam(net.parameters(), lr=float(self.lr))
        Xt = self._tensor(X)
        yt = torch.as_tensor(yi, dtype=torch.long)
        loss_f = torch.nn.CrossEntropyLoss()
        net.train()
        n = len(yt)
        for _ in range(int(self.epochs)):
            perm = torch.randperm(n, generator=g)
            for i in range(0, n, int(self.batch_size)):
                b = perm[i:i + int(self.batch_size)]
                if len(b) < 2:                    # BatchNorm needs two cases
                    continue
                opt.zero_grad()
                loss = loss_f(net(Xt[b]), yt[b])
                loss.backward()
                opt.step()
        net.eval()
        self.net_ = net
        return self

    def predict_proba(self, X):
        import torch

        check_is_fitted(self)
        X = _validate(self, X, reset=False)
        with torch.no_grad():
            out = []
            Xt = self._tensor(X)
            for i in range(0, len(Xt), 256):
                out.append(torch.softmax(self.net_(Xt[i:i + 256]), dim=1).numpy())
        return np.concatenate(out).astype(float)

    def predict(self, X):
        p = self.predict_proba(X)            # checks fitted first
        return self.classes_[np.argmax(p, axis=1)]

    def __sklearn_tags__(self):
        # a CNN on the 2-20 columns of scikit-learn's toy blobs is no time series: it may
        # score below the common checks' 0.83 there (it learns real windows: the tests)
        tags = super().__sklearn_tags__()
        tags.classifier_tags.poor_score = True
        return tags


#: Name -> (estimator factory taking n_channels, the extra that provides it).
TIMESERIES_BASELINES = {
    "minirocket": (lambda c: MiniRocketClassifier(n_channels=c), "minirocket"),
    "cnn1d": (lambda c: CNN1DClassifier(n_channels=c), "torch"),
}


def available_timeseries() -> list:
    """The time-series baselines whose extra is installed."""
    import importlib.util

    mods = {"minirocket": "sktime", "torch": "torch"}
    return [n for n, (_, extra) in TIMESERIES_BASELINES.items()
            if importlib.util.find_spec(mods[extra]) is not None]


class _Spec:
    """The little of a classifier spec that :func:`rvfault.learn.evaluate._collect` reads."""

    def __init__(self, name, channels, window):
        self.name = name
        self.channels = list(channels)
        self.window = window

    def to_dict(self):
        return {"name": self.name, "kind": "time series", "channels": self.channels,
                "window_s": self.window}


def evaluate_timeseries(dataset, table, names, splits, *, seed=0, n_splits=None, quick=False,
                        channels=None, progress=None, table_path=None) -> tuple:
    """Every time-series baseline of ``names`` on the splits of the feature table.

    Parameters
    ----------
    dataset : path-like
        The dataset directory (its raw windows).
    table : pandas.DataFrame
        The validated feature table (its rows give the windows, its splits the folds).
    names : sequence of str
        Among :data:`TIMESERIES_BASELINES`.
    splits : sequence of str
    channels : sequence of str, optional
        Default: the recorded analog channels the table's features read.
    table_path : path-like, optional
        The table's file (its window length); default ``dataset/features.parquet``.

    Returns
    -------
    (results, baselines): the per-(baseline, split) results in the layout of
    :class:`~rvfault.learn.evaluate.BenchmarkResult` ``results``, and their descriptions.
    """
    import time

    import pandas as pd

    from ..datasets.panel import to_numpy3d
    from ..features.schema import class_order, parse_feature
    from ..features.table import table_record
    from .evaluate import _class_scores, _collect
    from .splits import make_splits

    unknown = [n for n in names if n not in TIMESERIES_BASELINES]
    if unknown:
        raise ParameterError("--timeseries", f"unknown baseline(s) {unknown}",
                             f"choose from {', '.join(TIMESERIES_BASELINES)}")
    from pathlib import Path

    rec = table_record(Path(dataset) / "features.parquet" if table_path is None
                       else table_path) or {}
    win = rec.get("window") or {"length": 0.5, "unit": "s"}
    if win.get("unit") != "s" or float(win.get("overlap", 0.0)):
        raise ParameterError("--timeseries", "needs a feature table of windows in seconds "
                             "without overlap", "run rvfault features with --window 0.5s")
    if channels is None:
        from ..rig.sensors import ANALOG

        used = {parse_feature(c).channel for c in table.columns if parse_feature(c)}
        channels = [c for c in ANALOG if c in used]
    X, y, groups = to_numpy3d(dataset, window=float(win["length"]), channels=list(channels),
                              verify_checksums=False)
    key = pd.MultiIndex.from_frame(groups[["run_id", "window"]].astype("int64"))
    pos = key.get_indexer(pd.MultiIndex.from_frame(table[["run_id", "window"]]
                                                   .astype("int64")))
    if (pos < 0).any():
        raise ParameterError("--timeseries", "the feature table's windows are not the "
                             "dataset's", "recompute the feature table")
    X2 = X[pos].reshape(len(pos), -1)
    if n_splits is None:
        n_splits = 3 if quick else 5
    built, _ = make_splits(table, list(splits), n_splits, seed)
    classes = class_order(table["label"])
    y_true = table["label"].to_numpy()
    results, descr = [], []
    for name in names:
        make, _ = TIMESERIES_BASELINES[name]
        spec = _Spec(name, channels, float(win["length"]))
        descr.append(spec.to_dict())
        by_key = {}
        for s in built:
            for i, f in enumerate(s.folds):
                t0 = time.perf_counter()
                est = make(len(channels))
                if quick and name == "minirocket":
                    est.set_params(num_kernels=2_000)
                if quick and name == "cnn1d":
                    est.set_params(epochs=10)
                est.fit(X2[f.train], y_true[f.train])
                pred = est.predict(X2[f.test])
                by_key[(name, s.name, i, False)] = (pred, {
                    "best_params": {}, "inner_score": None, "inner_splits": 0,
                    "warnings": [], "fit_seconds": time.perf_counter() - t0,
                    "scores": _class_scores(est, X2[f.test])})
                if progress:
                    progress(f"{name} {s.name} fold {i + 1}/{len(s.folds)}: "
                             f"{time.perf_counter() - t0:.1f} s")
            results.append(_collect(table, spec, s, by_key, y_true, None, classes, False))
    return results, descr
