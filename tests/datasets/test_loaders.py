"""Loaders for the tools users already have: Hugging Face ``datasets``, PyTorch, aeon.

Each reads the tiny dataset back exactly: the same float32 values as ``rvfault.load`` (the
stored precision, so equality, not a tolerance), the labels as the catalogue's class indices,
the unit and run of every item.
"""

import multiprocessing
import pickle

import numpy as np
import pandas as pd
import pytest

import rvfault
from rvfault.datasets.panel import to_numpy3d
from rvfault.datasets.torch import WindowDataset, torch_available, window_grid
from rvfault.errors import ParameterError
from rvfault.features.transformers import window_signal

WINDOW_S, OVERLAP = 0.1, 0.5        # 819 samples of 2048, hop 410: 3 windows a run


@pytest.fixture(scope="module")
def full(tiny_dataset):
    return rvfault.load(tiny_dataset)


@pytest.fixture(scope="module")
def windows(tiny_dataset):
    return WindowDataset(tiny_dataset, window=WINDOW_S, overlap=OVERLAP, tensors=False)


# --------------------------------------------------------------------------- Hugging Face

def test_hugging_face_reads_each_table_by_its_config(tiny_dataset, full, tmp_path):
    hf = pytest.importorskip("datasets")
    cache = str(tmp_path / "hf")
    runs = hf.load_dataset(str(tiny_dataset), "runs", split="train", cache_dir=cache)
    names = runs.features["label"].names
    assert names == ["healthy", "cycloid_runout"]            # the catalogue's order
    ref = pd.read_parquet(tiny_dataset / "runs").sort_values("run_id")
    got = runs.to_pandas().sort_values("run_id")
    assert [names[i] for i in got["label"]] == ref["label"].tolist()
    assert got["unit_id"].tolist() == ref["unit_id"].tolist()
    np.testing.assert_array_equal(got["severity"], ref["severity"])
    sig = hf.load_dataset(str(tiny_dataset), "signals", split="train", cache_dir=cache)
    assert sig.num_rows == 8 * 3
    for row in sig:
        r = full.runs.index[full.runs["run_id"] == row["run_id"]][0]
        j = full.channel_index(row["channel"])
        np.testing.assert_array_equal(np.asarray(row["values"], np.float32),
                                      full.signals[r, j])
    spec = hf.load_dataset(str(tiny_dataset), "spectra", split="train", cache_dir=cache)
    assert spec.num_rows == 8 * 2 and set(spec["channel"]) == {"acc_housing_1",
                                                               "transmission_error"}
    # no config named: the signals
    assert hf.load_dataset(str(tiny_dataset), split="train", cache_dir=cache).num_rows == 24


def test_hugging_face_reads_the_feature_table_after_the_card_is_rewritten(tiny_dataset,
                                                                          tmp_path):
    import shutil

    from rvfault.datasets.describe import write_card
    from rvfault.features.table import featurize

    hf = pytest.importorskip("datasets")
    copy = tmp_path / "tiny"
    shutil.copytree(tiny_dataset, copy)
    featurize(copy, window="0.1s", sets=("ci",))
    write_card(copy)
    feats = hf.load_dataset(str(copy), "features", split="train", cache_dir=str(tmp_path / "hf"))
    ref = pd.read_parquet(copy / "features.parquet")
    names = feats.features["label"].names
    assert names == ["healthy", "cycloid_runout"]
    got = feats.to_pandas()
    assert [names[i] for i in got["label"]] == ref["label"].tolist()
    col = next(c for c in ref.columns if c.startswith("ci__"))
    np.testing.assert_array_equal(got[col], ref[col])


# --------------------------------------------------------------------------- windows

def test_every_window_is_the_feature_tables_window(windows, full):
    L, hop, W = window_grid(2048, 8192.0, WINDOW_S, OVERLAP)
    assert (windows.window_samples, windows.hop, windows.windows_per_run) == (L, hop, W) \
        == (819, 410, 3)
    assert len(windows) == 8 * W
    assert repr(windows).endswith(": 24 windows of 819 samples x 3 channels from 8 runs, "
                                  "2 classes)")
    ref = np.stack([window_signal(full.signals[:, j], L, hop) for j in range(3)], axis=2)
    for i in range(len(windows)):                           # ref: (runs, windows, channels, L)
        x, y = windows[i]
        assert isinstance(x, np.ndarray) and x.dtype == np.float32
        np.testing.assert_array_equal(x, ref[i // W, i % W])
        assert windows.class_names[y] == full.labels[i // W]
    g = windows.groups
    np.testing.assert_array_equal(g["unit_id"], np.repeat(full.groups["unit"], W))
    np.testing.assert_array_equal(g["run_id"], np.repeat(full.groups["run"], W))
    np.testing.assert_array_equal(windows.frame["window"], np.tile(np.arange(W), 8))
    # the feature table's condition names: 1515 rpm at half and full load
    assert set(windows.frame["condition"]) == {"1515rpm_0.50", "1515rpm_1.00"}


def test_items_with_groups_and_a_channel_subset(tiny_dataset, full):
    ds = WindowDataset(tiny_dataset, channels=["transmission_error"], run_ids=[6, 1],
                       return_groups=True, tensors=False, cache_groups=1)
    assert len(ds) == 2 and ds.windows_per_run == 1 and ds.units == ("rad",)
    x, y, g = ds[1]
    r = int(np.flatnonzero(full.runs["run_id"] == 6)[0])
    np.testing.assert_array_equal(x[0], full.signals[r, full.channel_index("transmission_error")])
    assert g == {"run_id": 6, "unit_id": int(full.runs["unit_id"].iat[r]),
                 "condition_id": int(full.runs["condition_id"].iat[r]), "window": 0}
    assert ds.class_names[y] == full.labels[r]


def test_random_access_through_a_one_group_cache(tiny_dataset, windows):
    # shuffled order, one decoded row group kept: every read evicts, values must not mix up
    ds = WindowDataset(tiny_dataset, window=WINDOW_S, overlap=OVERLAP, tensors=False,
                       cache_groups=1)
    for i in np.random.default_rng(0).permutation(len(ds)):
        np.testing.assert_array_equal(ds[i][0], windows[i][0])
        assert len(ds._cache) == 1


def test_unit_split_subsets_are_leakage_free(windows):
    from rvfault.learn.splits import check_disjoint, make_splits

    (split,), _ = make_splits(windows.frame, ["unit"], n_splits=2)
    check_disjoint(windows.frame, split)                    # raises on a shared unit or run
    fold = split.folds[0]
    train, test = windows.subset(fold.train), windows.subset(fold.test)
    assert len(train) + len(test) == len(windows)
    assert not set(train.groups["unit_id"]) & set(test.groups["unit_id"])
    np.testing.assert_array_equal(test[0][0], windows[int(fold.test[0])][0])
    assert set(train.frame["label"]) == set(test.frame["label"]) == {"healthy",
                                                                     "cycloid_runout"}


def _read_in_worker(ds, i):
    return ds[i][0]


def test_pickled_to_a_worker_process_reads_its_own_files(windows):
    # what DataLoader(num_workers>0) does: the dataset is pickled to a fresh process (spawn:
    # no state inherited), which must open the shards itself
    ds = pickle.loads(pickle.dumps(windows))
    assert ds._cache == {}
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        x = pool.apply(_read_in_worker, (windows, 7))
    np.testing.assert_array_equal(x, windows[7][0])


def test_bad_arguments_are_one_line_errors(tiny_dataset):
    with pytest.raises(ParameterError, match="^window: 1 s is 8192 samples"):
        WindowDataset(tiny_dataset, window=1.0)
    with pytest.raises(ParameterError, match="^overlap"):
        WindowDataset(tiny_dataset, window=0.1, overlap=1.0)
    with pytest.raises(ParameterError, match="^run_ids: run 99"):
        WindowDataset(tiny_dataset, run_ids=[99])
    with pytest.raises(ParameterError, match="^channels"):
        WindowDataset(tiny_dataset, channels=["nope"])
    if not torch_available():
        with pytest.raises(ParameterError, match="^tensors: True needs torch"):
            WindowDataset(tiny_dataset, tensors=True)


def test_a_window_under_two_samples_names_the_lengths_that_work(tiny_dataset):
    # issue 23 item 8: window=1e-9 was told "at most 0.25 s", which 1e-9 already is
    from rvfault.datasets.panel import to_numpy3d

    with pytest.raises(ParameterError, match="^window: 1e-09 s is 0 sample") as e:
        to_numpy3d(tiny_dataset, window=1e-9, channels=["acc_housing_1"])
    assert "at least 0.000244 s" in e.value.fix
    X, y, groups = to_numpy3d(tiny_dataset, window=0.000244, channels=["acc_housing_1"])
    assert X.shape[-1] == 2


def test_torch_tensors_and_a_dataloader_with_workers(tiny_dataset, windows):
    torch = pytest.importorskip("torch")
    ds = WindowDataset(tiny_dataset, window=WINDOW_S, overlap=OVERLAP, tensors=True)
    x, y = ds[4]
    assert isinstance(x, torch.Tensor) and x.dtype == torch.float32
    np.testing.assert_array_equal(x.numpy(), windows[4][0])
    loader = torch.utils.data.DataLoader(ds, batch_size=5, num_workers=2)
    xs, ys = zip(*loader)
    np.testing.assert_array_equal(torch.cat(ys).numpy(), windows.y)
    assert torch.cat(xs).shape == (len(ds), 3, 819)


# --------------------------------------------------------------------------- aeon panel

def test_numpy3d_panel(tiny_dataset, windows, full):
    X, y, groups = to_numpy3d(tiny_dataset, window=WINDOW_S, overlap=OVERLAP)
    assert X.shape == (24, 3, 819) and X.dtype == np.float32   # (cases, channels, timepoints)
    for i in range(len(X)):
        np.testing.assert_array_equal(X[i], windows[i][0])
    np.testing.assert_array_equal(y, np.repeat(full.labels, 3))
    pd.testing.assert_frame_equal(groups, windows.frame)
    whole = to_numpy3d(tiny_dataset, channels=["acc_housing_1"], dtype=np.float64)
    np.testing.assert_array_equal(whole.X[:, 0], full.signals[:, 0].astype(np.float64))


# --------------------------------------------------------------------------- README

def test_the_readme_loading_snippets_run(tiny_dataset, monkeypatch, tmp_path):
    # the Python blocks of README "## Loading the data", on the tiny dataset: its path for
    # datasets/quickstart, and 0.1 s windows for the 0.5 s of the quickstart (tiny records are
    # 0.25 s); the Hugging Face block needs `datasets` (the dev extra)
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Loading the data", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 5
    monkeypatch.setenv("HF_DATASETS_CACHE", str(tmp_path / "hf"))
    scope, after = {}, []
    for code in blocks:
        if "import datasets" in code:
            pytest.importorskip("datasets")
        exec(code.replace("datasets/quickstart", str(tiny_dataset))
             .replace("window=0.5", "window=0.1"), scope)
        after.append(dict(scope))                     # what each block left
    pandas_, hf, torch_, split, aeon = after
    assert len(pandas_["runs"]) == 8 and pandas_["acc"]["channel"].eq("acc_housing_1").all()
    assert len(pandas_["acc"]) == 8
    assert hf["names"] == ["healthy", "cycloid_runout"] and hf["runs"].num_rows == 8
    assert torch_["x"].shape == (1, 819) and torch_["ds"].class_names[torch_["y"]] == "healthy"
    assert not set(split["train"].groups["unit_id"]) & set(split["test"].groups["unit_id"])
    assert aeon["X"].shape == (8 * 2, 1, 819) and len(aeon["y"]) == 16
    assert aeon["train"].sum() == 8                   # units 0..3, two even: half the cases
