"""Issue 22 end to end on generated data: baseline twins -> features -> the monitored-unit
task in the report; the time-series baseline under the benchmark's splits."""

import importlib.util
import shutil

import pytest


@pytest.fixture(scope="module")
def twin_dataset(tmp_path_factory):
    from tests.conftest import TINY_SCENARIO

    from rvfault.datasets.generation import generate

    root = tmp_path_factory.mktemp("twins")
    text = TINY_SCENARIO.replace('severities = [3.0]', 'severities = [3.0]\nbaselines = 2')
    (root / "t.toml").write_text(text, encoding="utf-8")
    generate(root / "t.toml", root / "ds", progress=False)
    return root / "ds"


def test_twins_feature_table_and_monitored_task(twin_dataset, tmp_path):
    import pandas as pd

    from rvfault.features.table import featurize
    from rvfault.learn.benchmark import run_benchmark
    from rvfault.learn.monitoring import monitored_units, roles

    featurize(twin_dataset, out=tmp_path / "features.parquet", window="0.125s")
    t = pd.read_parquet(tmp_path / "features.parquet")
    # 2 faulted units, each with a baseline and a repeat at both loads: 8 + 8 runs
    assert t["run_id"].nunique() == 16
    assert sorted(monitored_units(t)) == sorted(t.loc[t.label != "healthy", "unit_id"].unique())
    assert set(roles(t)) == {"", "baseline", "repeat", "changed"}
    rep = run_benchmark(tmp_path / "features.parquet", report=tmp_path / "report",
                        splits="run", quick=True, chance=False, baselines=["knn"], plots=False)
    mon = rep.result.monitoring
    assert mon["leakage_check"]["passed"] and "cycloid_runout" in mon["classes"]
    md = rep.markdown.read_text()
    assert "cross-unit diagnosis and change on a monitored unit" in md
    assert "balanced accuracy" in md and "Detection, fault vs healthy" in md


@pytest.mark.skipif(importlib.util.find_spec("sktime") is None,
                    reason="extra minirocket (sktime) not installed")
def test_minirocket_under_the_benchmark_splits(tiny_dataset, tmp_path):
    from rvfault.features.table import featurize
    from rvfault.learn.benchmark import run_benchmark

    ds = tmp_path / "ds"
    shutil.copytree(tiny_dataset, ds)
    featurize(ds, window="0.125s")
    rep = run_benchmark(ds, splits="run", quick=True, chance=False, baselines=["knn"],
                        plots=False, timeseries=("minirocket",))
    rows = rep.to_pandas()
    assert set(rows["baseline"]) == {"knn", "minirocket"}
    mr = next(r for r in rep.result.results if r["baseline"] == "minirocket")
    knn = next(r for r in rep.result.results if r["baseline"] == "knn")
    # the same folds: the same test rows in every fold
    assert [f["n_test"] for f in mr["folds"]] == [f["n_test"] for f in knn["folds"]]
    assert "balanced_accuracy" in mr["summary"] and "detection_auroc" in mr["summary"]
