"""Windows of a dataset as a map-style PyTorch ``Dataset``, read lazily (torch optional).

:class:`WindowDataset` indexes every (run, window) pair of a dataset: item ``i`` is the window
``x`` (n_channels, n_samples) of one run and its integer class ``y`` (the index of the run's
label in :attr:`WindowDataset.class_names`, the fault catalogue's order:
:func:`rvfault.datasets.hub.label_names`). Windows are those of the feature table
(:mod:`rvfault.features.table`, ``--window 0.5s``): ``L = round(window · fs)`` samples, hop
``max(1, round(L (1 - overlap)))``, ``(N - L) // hop + 1`` windows per record of ``N`` samples,
never across two runs; window ``w`` starts at sample ``w · hop``, so ``(run_id, window)`` names
the same rows as the feature table.

No torch is needed to build or use the class: ``len`` and indexing are all a
``torch.utils.data.DataLoader`` asks of a map-style dataset, and items are numpy arrays, turned
into tensors (``torch.from_numpy``) when torch is importable (``tensors=None``) or asked for
(``tensors=True``).

Memory and workers
------------------
Only the manifest, the runs table and the location of every (run, channel) record (shard, row
group, row) are held. An item reads the Parquet row group that holds its records (the
``values`` column only) and keeps the last ``cache_groups`` groups decoded: at most
``cache_groups · G · N · 4`` bytes per process (G <= 64 records per row group; the quickstart:
4 · 64 · 15,360 · 4 B = 15.7 MB), whatever the size of the dataset. Files are opened where an
item is read and the cache is dropped on pickling, so the object is sent to
``DataLoader(num_workers > 0)`` workers as a few arrays and each worker opens its own files.
Shuffling across runs re-reads groups; a sampler that visits the windows of a run together
(``frame`` groups them) reads each group once.

Leakage-free subsets
--------------------
:attr:`WindowDataset.frame` has one row per item with the columns the benchmark's splits read
(``run_id``, ``window``, ``unit_id``, ``label``, ``severity``, ``speed_rpm``, ``load``,
``snr_db``), so :func:`rvfault.learn.splits.make_splits` and
:func:`~rvfault.learn.splits.check_disjoint` take it as they take a feature table, and
:meth:`WindowDataset.subset` keeps the items of a fold::

    from rvfault.learn.splits import make_splits
    (split,), _ = make_splits(ds.frame, ["unit"])        # every unit on one side
    train, test = ds.subset(split.folds[0].train), ds.subset(split.folds[0].test)

Examples
--------
A sketch (a dataset must exist)::

    from torch.utils.data import DataLoader
    ds = WindowDataset("datasets/quickstart", window=0.5, channels=["acc_housing_1"])
    for x, y in DataLoader(ds, batch_size=32, shuffle=True, num_workers=2):
        ...                                   # x: (32, 1, 5120) float32, y: (32,) int64
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import DatasetError, ParameterError
from . import hub

__all__ = ["WindowDataset", "window_grid", "torch_available"]


def torch_available() -> bool:
    """Whether ``import torch`` works (never imports it twice)."""
    import importlib.util

    return importlib.util.find_spec("torch") is not None


def window_grid(n_record: int, fs: float, window: float | None, overlap: float = 0.0):
    """``(L, hop, n_windows)`` of records of ``n_record`` samples at ``fs`` [Hz].

    ``window`` [s] (None: the whole record, one window); the grid of the feature table.

    Examples
    --------
    >>> window_grid(15360, 10240.0, 0.5)
    (5120, 5120, 3)
    >>> window_grid(15360, 10240.0, 0.5, overlap=0.5)
    (5120, 2560, 5)
    """
    if not (isinstance(overlap, (int, float)) and 0.0 <= overlap < 1.0):
        raise ParameterError("overlap", f"must lie in [0, 1), got {overlap!r}",
                             "give the overlap as a fraction, e.g. 0.5")
    if window is None:
        return n_record, n_record, 1
    if isinstance(window, bool) or not isinstance(window, (int, float)) or not window > 0:
        raise ParameterError("window", f"must be a length in seconds > 0, got {window!r}",
                             "pass e.g. window=0.5, or None for whole records")
    L = int(round(window * fs))
    if L < 2:
        raise ParameterError("window", f"{window:g} s is {L} sample(s) at {fs:g} Hz",
                             f"use a window of at least {2 / fs:.3g} s (two samples) and at "
                             f"most {n_record / fs:.3g} s, e.g. window=0.5")
    if L > n_record:
        raise ParameterError("window", f"{window:g} s is {L} samples, the records have "
                             f"{n_record}", f"use a window of at most {n_record / fs:.3g} s")
    hop = max(1, int(round(L * (1 - overlap))))
    return L, hop, (n_record - L) // hop + 1


class WindowDataset:
    """Map-style dataset of the windows of a dataset's runs (see the module docstring).

    Parameters
    ----------
    path : path-like
        Dataset directory written by ``rvfault generate``.
    window : float, optional
        Window length [s]; None (default) gives one window per run, the whole record.
    overlap : float
        Overlap fraction of consecutive windows of one run, in [0, 1).
    channels : sequence of str, optional
        Channels, in the order of axis 0 of ``x`` (default: every channel of the manifest).
    run_ids : sequence of int, optional
        Runs to index (default all).
    dtype : numpy.float32 or numpy.float64
        Type of ``x``.
    tensors : bool, optional
        Items as torch tensors: None (default) when torch is importable, True (torch
        required), False (numpy arrays).
    return_groups : bool
        Items ``(x, y, g)`` with ``g = {"run_id", "unit_id", "condition_id", "window"}``
        (ints) instead of ``(x, y)``.
    cache_groups : int
        Decoded Parquet row groups kept per process (the memory bound).
    verify_checksums : bool
        Hash every shard once, at construction.

    Attributes
    ----------
    class_names : list of str
        ``y`` is the index of a run's label in this list.
    channels : tuple of str
    units : tuple of str
        Unit of each channel.
    fs : float
        Sampling rate [Hz].
    window_samples, hop, windows_per_run : int
    runs : pandas.DataFrame
        The runs table of the indexed runs, by ``run_id``.
    """

    def __init__(self, path, *, window: float | None = None, overlap: float = 0.0,
                 channels=None, run_ids=None, dtype=np.float32, tensors: bool | None = None,
                 return_groups: bool = False, cache_groups: int = 4,
                 verify_checksums: bool = True):
        import pyarrow.parquet as pq

        from .._checks import positive
        from .reader import _channels_arg, _dtype_arg, _run_ids_arg, read_runs

        positive("cache_groups", cache_groups, integer=True,
                 fix="pass cache_groups=1, 2, ... (decoded row groups kept)")
        if tensors not in (None, True, False):
            raise ParameterError("tensors", f"must be None, True or False, got {tensors!r}",
                                 "pass tensors=False for numpy arrays")
        if tensors and not torch_available():
            raise ParameterError("tensors", "True needs torch, which is not installed",
                                 "install torch, or pass tensors=False for numpy arrays")
        self.tensors = torch_available() if tensors is None else bool(tensors)
        self.return_groups = bool(return_groups)
        self.cache_groups = int(cache_groups)
        self.dtype = _dtype_arg(dtype)
        self.path = Path(path)
        runs, manifest = read_runs(self.path, verify_checksums=verify_checksums)
        self.channels = _channels_arg(channels, tuple(manifest["channels"]))
        ids = _run_ids_arg(run_ids)
        if ids is not None:
            unknown = sorted(set(ids.tolist()) - set(runs["run_id"].tolist()))
            if unknown:
                raise ParameterError("run_ids", f"run {unknown[0]} is not in the dataset",
                                     "pass run_id values of the runs table")
            runs = runs[runs["run_id"].isin(ids)]
        self.runs = runs.sort_values("run_id").reset_index(drop=True)
        self.class_names = hub.label_names(self.runs["label"])
        self.fs = float(manifest["fs_hz"])
        # where each (run, channel) record is: shard, row group, row within the group
        pos_run = {int(r): i for i, r in enumerate(self.runs["run_id"])}
        pos_ch = {c: j for j, c in enumerate(self.channels)}
        loc = np.full((len(self.runs), len(self.channels), 3), -1, np.int64)
        self._shards, units, n = [], {}, set()
        for s, entry in enumerate(manifest["shards"]["signals"]):
            p = self.path / entry["path"]
            pf = pq.ParquetFile(p)
            tab = pf.read(columns=["run_id", "channel", "unit", "n_samples"])
            sizes = [pf.metadata.row_group(g).num_rows for g in range(pf.metadata.num_row_groups)]
            group = np.repeat(np.arange(len(sizes)), sizes)
            row = np.concatenate([np.arange(k) for k in sizes]) if sizes else group
            for i, (r, c, u, m) in enumerate(zip(*(tab.column(k).to_pylist()
                                                   for k in ("run_id", "channel", "unit",
                                                             "n_samples")))):
                if r in pos_run and c in pos_ch:
                    loc[pos_run[r], pos_ch[c]] = (s, group[i], row[i])
                    units[c] = u
                    n.add(m)
            self._shards.append(entry["path"])
        if (loc < 0).any() or len(n) != 1:
            raise DatasetError(str(self.path / "signals"), "does not hold one record of equal "
                               "length per run and channel", "regenerate the dataset")
        self._loc = loc
        self.units = tuple(units[c] for c in self.channels)
        self.n_record = n.pop()
        self.window_samples, self.hop, self.windows_per_run = window_grid(
            self.n_record, self.fs, window, overlap)
        R, W = len(self.runs), self.windows_per_run
        self._item_run = np.repeat(np.arange(R), W)
        self._item_window = np.tile(np.arange(W), R)
        labels = self.runs["label"].astype(str).to_numpy()
        self._y = np.array([self.class_names.index(lab) for lab in labels], np.int64)
        self._cache = {}
        self._pid = os.getpid()

    def __repr__(self) -> str:
        return (f"WindowDataset({str(self.path)!r}: {len(self)} windows of "
                f"{self.window_samples} samples x {len(self.channels)} channels from "
                f"{len(self.runs)} runs, {len(self.class_names)} classes)")

    # ------------------------------------------------------------------ map-style protocol
    def __len__(self) -> int:
        return len(self._item_run)

    def __getitem__(self, i):
        if isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)):
            raise ParameterError("index", f"must be an int, got {i!r}",
                                 "index one item; use subset(indices) for several")
        n = len(self)
        if not -n <= i < n:
            raise IndexError(f"index {i} out of range for {n} windows")
        i = int(i) % n
        r, w = self._item_run[i], self._item_window[i]
        a = w * self.hop
        x = np.empty((len(self.channels), self.window_samples), self.dtype)
        for j in range(len(self.channels)):
            s, g, row = self._loc[r, j]
            x[j] = self._group(s, g)[row, a:a + self.window_samples]
        y = self._y[r]
        if self.tensors:
            import torch

            x, y = torch.from_numpy(x), torch.tensor(int(y))
        else:
            y = np.int64(y)
        if self.return_groups:
            return x, y, {"run_id": int(self.runs["run_id"].iat[r]),
                          "unit_id": int(self.runs["unit_id"].iat[r]),
                          "condition_id": int(self.runs["condition_id"].iat[r]),
                          "window": int(w)}
        return x, y

    def _group(self, s: int, g: int) -> np.ndarray:
        """Decoded records (rows, N) float32 of row group g of signals shard s (cached)."""
        import pyarrow.compute as pc
        import pyarrow.parquet as pq

        if os.getpid() != self._pid:            # a forked worker: its own files and cache
            self._cache, self._pid = {}, os.getpid()
        key = (int(s), int(g))
        hit = self._cache.pop(key, None)
        if hit is None:
            pf = pq.ParquetFile(self.path / self._shards[s])
            col = pf.read_row_group(int(g), columns=["values"]).column("values")
            hit = pc.list_flatten(col).to_numpy().reshape(-1, self.n_record)
            while len(self._cache) >= self.cache_groups:
                self._cache.pop(next(iter(self._cache)))      # least recently used
        self._cache[key] = hit
        return hit

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_cache"] = {}                    # workers read their own row groups
        return state

    # ------------------------------------------------------------------ groups and subsets
    @property
    def y(self) -> np.ndarray:
        """Integer class of every item (n_items,) int64."""
        return self._y[self._item_run]

    @property
    def groups(self) -> dict:
        """Group ids of every item: ``run_id``, ``unit_id``, ``condition_id`` (int64 arrays)."""
        return {k: self.runs[k].to_numpy(np.int64)[self._item_run]
                for k in ("run_id", "unit_id", "condition_id")}

    @property
    def frame(self):
        """One row per item: ``run_id``, ``window``, ``unit_id``, ``condition_id``, ``label``,
        ``severity``, ``speed_rpm``, ``load`` (load fraction), ``snr_db`` (+inf for a noiseless
        record, as in the feature table), ``condition`` (``<speed>rpm_<load>`` as in the
        feature table, or the run's operating profile in a dataset of profiles, which
        :func:`rvfault.learn.splits.split_profile` reads) and ``y``: what the benchmark's
        splits read."""
        import pandas as pd

        r = self.runs.iloc[self._item_run].reset_index(drop=True)
        if "profile" in r.columns:
            condition = r["profile"].astype(str).to_numpy()
        else:
            condition = np.array([f"{s:g}rpm_{lf:.2f}" for s, lf in
                                  zip(r["speed_rpm"], r["load_fraction"])], dtype=object)
        return pd.DataFrame({
            "run_id": r["run_id"].to_numpy(np.int64), "window": self._item_window.astype(np.int64),
            "unit_id": r["unit_id"].to_numpy(np.int64),
            "condition_id": r["condition_id"].to_numpy(np.int64),
            "label": r["label"].astype(str).to_numpy(),
            "severity": r["severity"].to_numpy(np.float64),
            "speed_rpm": r["speed_rpm"].to_numpy(np.float64),
            "load": r["load_fraction"].to_numpy(np.float64),
            "snr_db": r["snr_db"].astype("float64").fillna(np.inf).to_numpy(),
            "condition": condition, "y": self.y})

    def subset(self, indices) -> "WindowSubset":
        """The items ``indices`` (e.g. a fold's ``train``) as a dataset of their own."""
        idx = np.asarray(indices)
        if idx.ndim != 1 or (idx.size and not np.issubdtype(idx.dtype, np.integer)):
            raise ParameterError("indices", "must be a 1-D array of item indices",
                                 "pass e.g. fold.train of make_splits(ds.frame, ...)")
        if idx.size and (idx.min() < 0 or idx.max() >= len(self)):
            raise ParameterError("indices", f"must lie in [0, {len(self)})",
                                 "pass indices of this dataset's items")
        return WindowSubset(self, idx.astype(np.int64))


class WindowSubset:
    """Some items of a :class:`WindowDataset` (``subset``); ``frame``, ``y`` and ``groups``
    restricted to them."""

    def __init__(self, dataset: WindowDataset, indices: np.ndarray):
        self.dataset = dataset
        self.indices = indices

    def __len__(self) -> int:
        return len(self.indices)

    def __getitem__(self, i):
        return self.dataset[int(self.indices[i])]

    @property
    def class_names(self) -> list:
        return self.dataset.class_names

    @property
    def y(self) -> np.ndarray:
        return self.dataset.y[self.indices]

    @property
    def groups(self) -> dict:
        return {k: v[self.indices] for k, v in self.dataset.groups.items()}

    @property
    def frame(self):
        return self.dataset.frame.iloc[self.indices].reset_index(drop=True)
