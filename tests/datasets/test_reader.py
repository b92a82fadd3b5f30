"""Reading datasets: checksums, arrays for scikit-learn, plain pandas/pyarrow access."""

import json
from pathlib import Path

import numpy as np
import pytest

from rvfault.datasets.generation import generate
from rvfault.datasets.reader import (estimate_load_bytes, iter_batches, load, read_runs,
                                     read_spectra)
from rvfault.errors import DatasetError, ResourceError


@pytest.fixture(scope="module")
def dataset(tiny_dataset):
    """The shared tiny dataset of conftest.py (8 runs: 2 conditions x 2 units x 2 loads)."""
    return tiny_dataset


def test_load_gives_arrays_labels_and_groups(dataset):
    d = load(dataset)
    n = 2 * 2 * 2                          # 2 fault conditions x 2 units x 2 loads
    assert d.signals.shape == (n, 3, int(0.25 * 8192)) and d.signals.dtype == np.float32
    assert d.channels == ("acc_housing_1", "transmission_error", "keyphase_input")
    assert d.units == ("m/s^2", "rad", "V") and d.fs == 8192.0
    assert sorted(set(d.labels)) == ["cycloid_runout", "healthy"]
    assert list(d.groups.columns) == ["run", "unit", "condition"]
    # each unit appears at both loads, so unit groups never split a unit across folds
    assert (d.groups.groupby("unit")["condition"].nunique() == 2).all()
    from sklearn.model_selection import GroupKFold

    for train, test in GroupKFold(2).split(d.signals, d.labels, groups=d.groups["unit"]):
        assert not set(d.groups["unit"][train]) & set(d.groups["unit"][test])
    one = load(dataset, channels=["transmission_error"], run_ids=[1, 3])
    np.testing.assert_array_equal(one.signals[:, 0], d.signals[[1, 3], 1])


def test_plain_pandas_and_pyarrow_read_the_tables(dataset):
    import pandas as pd
    import pyarrow.dataset as pds

    runs = pd.read_parquet(dataset / "runs")
    assert len(runs) == 8 and {"run_id", "unit_id", "label", "severity", "speed_rpm",
                                "input_torque_Nm", "snr_db", "root_seed",
                                "delta_cycloid_runout_disc1_m",
                                "phase_bearing_runout_disc2_rad"} <= set(runs.columns)
    sig = pds.dataset(dataset / "signals", format="parquet").to_table()
    assert sig.num_rows == 8 * 3
    f, A, ids = read_spectra(dataset, "acc_housing_1")
    assert A.shape[0] == 8 and f[-1] <= 1500.0 and f[1] == pytest.approx(1 / 0.25)
    card = (dataset / "README.md").read_text()
    assert "cycloid_runout" in card and "pd.read_parquet" in card and "rvfault.load" in card


def test_duckdb_reads_the_tables(dataset):
    duckdb = pytest.importorskip("duckdb")
    con = duckdb.connect()
    n, labels = con.execute(
        f"select count(*), count(distinct label) from read_parquet('{dataset}/runs/*.parquet')"
    ).fetchone()
    assert n == 8 and labels == 2
    rows, length = con.execute(
        "select count(*), min(len(values)) from "
        f"read_parquet('{dataset}/signals/*.parquet') where channel = 'acc_housing_1'"
    ).fetchone()
    assert rows == 8 and length == int(0.25 * 8192)


def test_corrupt_shard_is_refused_naming_the_file(dataset, tmp_path):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(dataset, copy)
    shard = sorted((copy / "signals").glob("*.parquet"))[0]
    data = bytearray(shard.read_bytes())
    data[len(data) // 2] ^= 0xFF
    shard.write_bytes(bytes(data))
    with pytest.raises(DatasetError, match=shard.name) as info:
        load(copy)
    assert "--resume" in str(info.value)
    # the documented fix works: delete the shard and resume
    shard.unlink()
    generate(_scenario_file(copy, tmp_path), copy,
             resume=True, progress=False)
    assert load(copy).signals.shape[0] == 8


def _scenario_file(ds: Path, tmp_path: Path) -> Path:
    m = json.loads((ds / "manifest.json").read_text())
    p = tmp_path / m["scenario_file"]
    p.write_text(m["scenario_text"], encoding="utf-8")
    return p


def test_missing_manifest(tmp_path):
    # an empty directory is not a dataset: the fix is not --resume (nothing to resume)
    with pytest.raises(DatasetError, match="manifest.json: missing") as info:
        load(tmp_path)
    assert "--resume" not in str(info.value)
    (tmp_path / "runs").mkdir()           # a table directory but no shard, no journal:
    with pytest.raises(DatasetError, match="wrote no shard") as info:   # resume refuses it
        load(tmp_path)
    assert "--resume" not in info.value.fix and "NEW_DIR" in info.value.fix
    from rvfault.datasets._journal import STATE_FILE

    (tmp_path / STATE_FILE).write_text("{}\n")   # an interrupted generation: resume is the fix
    with pytest.raises(DatasetError, match="did not finish.*--resume"):
        load(tmp_path)


def test_channel_and_run_selection_and_dtype(dataset):
    d = load(dataset)
    one = load(dataset, channels="transmission_error")       # a str is one channel name
    assert one.channels == ("transmission_error",) and one.units == ("rad",)
    np.testing.assert_array_equal(one.signals[:, 0], d.signals[:, 1])
    # run_ids in any order: the result is sorted by run_id, like the runs table
    sel = load(dataset, channels=["keyphase_input", "acc_housing_1"], run_ids=[6, 2])
    assert sel.runs["run_id"].tolist() == [2, 6]
    np.testing.assert_array_equal(sel.signals, d.signals[[2, 6]][:, [2, 0]])
    wide = load(dataset, dtype=np.float64)
    # float32 -> float64 is exact, so the values are equal bit for bit
    assert wide.signals.dtype == np.float64 and np.array_equal(wide.signals, d.signals)
    assert d.missing_runs == ()
    runs, manifest = read_runs(dataset)
    assert runs["run_id"].tolist() == list(range(8)) and manifest["n_runs"] == 8


def test_iter_batches_gives_the_records_of_load(dataset):
    d = load(dataset)
    parts = list(iter_batches(dataset, batch_runs=3, channels=["acc_housing_1"]))
    assert [len(p.runs) for p in parts] == [3, 3, 2]
    np.testing.assert_array_equal(np.concatenate([p.signals for p in parts]),
                                  d.signals[:, :1])
    assert [r for p in parts for r in p.runs["run_id"]] == list(range(8))
    assert all(p.labels.tolist() == d.labels[p.runs["run_id"]].tolist() for p in parts)


@pytest.fixture(scope="module")
def long_dataset(tmp_path_factory, tiny_scenario_text):
    """32 runs x 3 channels x 4096 samples in one shard of 96 records (row groups of 64 + 32)."""
    text = (tiny_scenario_text.replace("duration_s = 0.25", "duration_s = 0.5")
            .replace("units_per_cell = 2", "units_per_cell = 8")
            .replace("batch_runs = 3", "batch_runs = 32"))
    root = tmp_path_factory.mktemp("long")
    (root / "long.toml").write_text(text, encoding="utf-8")
    generate(root / "long.toml", root / "out", progress=False)
    return root / "out"


_MEASURE = """
import json, os, sys, tracemalloc
import pyarrow as pa
pool = pa.proxy_memory_pool(pa.default_memory_pool())    # counts Arrow's own allocations
pa.set_memory_pool(pool)
from rvfault.datasets.reader import iter_batches, load
root = sys.argv[1]
load(root, run_ids=[0], channels="acc_housing_1")       # imports and first-call caches
tracemalloc.start()                                     # numpy and Python allocations
d = load(root, verify_checksums=False)
out = {"py": tracemalloc.get_traced_memory()[1], "arrow": pool.max_memory(),
       "nbytes": d.signals.nbytes, "shape": d.signals.shape}
del d
tracemalloc.reset_peak()
for b in iter_batches(root, batch_runs=4, verify_checksums=False):
    out["batch"] = b.signals.nbytes
out["iter_py"] = tracemalloc.get_traced_memory()[1]
print(json.dumps(out), flush=True)
os._exit(0)       # Arrow buffers may outlive the proxy pool at interpreter exit
"""


def test_memory_of_load_and_iter_batches(long_dataset):
    import subprocess
    import sys

    # a fresh process: the Arrow pool's peak and tracemalloc see this load only
    res = subprocess.run([sys.executable, "-c", _MEASURE, str(long_dataset)],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    m = json.loads(res.stdout)
    R, C, N = m["shape"]
    assert (R, C, N) == (32, 3, 4096) and m["nbytes"] == R * C * N * 4
    # The result is allocated once and filled in place: numpy + Python peak is the array plus
    # the runs table and index (~50 kB here, 3%); one more copy of the array (the old loader
    # made two) would make this ratio >= 2.
    assert m["py"] / m["nbytes"] < 1.10, m
    # Arrow holds one row group at a time (64 records x 4096 float32 = 1 MiB decoded): its peak
    # is bounded by the 4·G·N·4 term of the documented estimate, not by the dataset.
    assert m["arrow"] <= 4 * 64 * N * 4, m
    # and the documented estimate is an upper bound of the two together
    assert m["py"] + m["arrow"] <= estimate_load_bytes(R, C, N), m
    # Iterating over all 8 batches of 4 runs: the batch being filled, the one the loop still
    # holds, and their pandas frames (~45 kB each): 2.5 batches measured, < 3.5 asserted, while
    # a loader that kept them would reach 8.
    assert m["batch"] == 4 * C * N * 4 and m["iter_py"] < 3.5 * m["batch"], m


def test_load_refuses_what_does_not_fit_in_memory(dataset, monkeypatch):
    from rvfault.datasets import reader

    need = estimate_load_bytes(8, 3, 2048, np.float32, rows_per_group=9)
    monkeypatch.setattr(reader, "_available_memory", lambda: need - 1)
    with pytest.raises(ResourceError, match=r"^load: needs about 0\.5 MiB \(8 runs x 3 channels "
                                            r"x 2048 samples x 4 B.*iter_batches") as info:
        load(dataset)
    assert "run_ids" in info.value.fix and "dtype=np.float32" in info.value.fix
    with pytest.raises(ResourceError, match="x 8 B"):       # float64: twice the array
        load(dataset, dtype=np.float64)
    # one channel fits (a third of the array)
    assert load(dataset, channels="acc_housing_1").signals.shape == (8, 1, 2048)
    monkeypatch.setattr(reader, "_available_memory", lambda: need)
    assert load(dataset).signals.shape == (8, 3, 2048)
    # the first estimate comes before the checksums: a corrupt shard is not even hashed
    monkeypatch.setattr(reader, "_available_memory", lambda: 1000)
    monkeypatch.setattr(reader, "verify", lambda *a: pytest.fail("hashed before the estimate"))
    with pytest.raises(ResourceError, match="^iter_batches: needs"):
        iter_batches(dataset, batch_runs=2)
