"""rvfault.pipeline.run (the Python form of ``rvfault run``), shipped scenarios, and a resume
that keeps everything the user made.

One small pipeline (the session's tiny scenario, 8 runs of 0.25 s, one baseline) is run once
per module and copied for each test that changes it.
"""

import json
import shutil

import pandas as pd
import pytest

from rvfault import pipeline
from rvfault.cli import main
from rvfault.errors import DatasetError, ScenarioError
from rvfault.features.table import table_record
from rvfault.learn.classifiers import default_classifier_dir

KNN = default_classifier_dir() / "knn.toml"
OPTIONS = dict(window="0.125s", classifiers=KNN, jobs=1)


@pytest.fixture(scope="module")
def done(tmp_path_factory, tiny_scenario_text):
    root = tmp_path_factory.mktemp("pipe")
    sc = root / "tiny.toml"
    sc.write_text(tiny_scenario_text, encoding="utf-8")
    return sc, root / "out", pipeline.run(sc, root / "out", **OPTIONS)


def _copy(done, tmp_path):
    sc, out, _ = done
    shutil.copytree(out, tmp_path / "out")
    return sc, tmp_path / "out"


def test_result_describes_what_was_written(done):
    sc, out, r = done
    assert isinstance(r, pipeline.PipelineResult)
    # 8 runs of 0.25 s cut into 0.125 s windows: 2 windows each
    assert (r.runs, r.failed_runs, r.windows) == (8, 0, 16)
    df = pd.read_parquet(r.features)
    assert df.shape[0] == r.windows and r.n_features == df.shape[1] - 10  # 10 meta columns
    assert r.leakage_check_passed and r.reused == ()
    assert r.headline["baseline"] == "knn" and 0.0 <= r.headline["accuracy_mean"] <= 1.0
    d = r.to_dict()
    json.dumps(d, allow_nan=False)
    assert d["dataset"] == str(out) and d["markdown"].endswith("report.md")
    assert set(d["seconds"]) == {"generate", "features", "benchmark", "total"}
    with pytest.raises(AttributeError):
        r.runs = 0          # frozen


def test_resume_of_a_complete_run_keeps_everything(done, tmp_path):
    sc, out = _copy(done, tmp_path)
    (out / "report" / "my_notes.txt").write_text("mine", encoding="utf-8")
    before = {p: p.read_bytes() for p in (out / "features.parquet", out / "report" / "report.md")}
    r = pipeline.run(sc, out, resume=True, **OPTIONS)
    assert r.reused == ("features", "report")
    assert all(p.read_bytes() == b for p, b in before.items())
    assert (out / "report" / "my_notes.txt").read_text(encoding="utf-8") == "mine"
    assert r.headline == done[2].headline


def test_resume_refuses_a_hand_made_feature_table_before_any_work(done, tmp_path, monkeypatch):
    sc, out = _copy(done, tmp_path)
    table = out / "features.parquet"
    pd.read_parquet(table).head(3).to_parquet(table)      # a table of the user's own
    assert table_record(table) is None
    mine = table.read_bytes()
    import rvfault.datasets.generation as G

    monkeypatch.setattr(G, "generate", lambda *a, **k: pytest.fail("generated anyway"))
    with pytest.raises(DatasetError, match="not written by rvfault"):
        pipeline.run(sc, out, resume=True, **OPTIONS)
    assert table.read_bytes() == mine
    assert main(["run", str(sc), "--out", str(out), "--resume", "--window", "0.125s"]) == 2


@pytest.mark.parametrize("option, fix", [({"window": "0.0625s"}, "--window 0.0625s"),
                                         ({"window": "0.125s:0.5"}, "--overlap"),
                                         ({"window": "0.125s", "channels": ["acc_housing_1"]},
                                          "channels")])
def test_resume_refuses_a_table_rvfault_made_with_other_options(done, tmp_path, monkeypatch,
                                                                option, fix):
    # issue 23 item 5: `run --resume` replaced a 0.25 s-window table of 96 windows with the
    # default one without a word; only what rvfault wrote with this run's options is replaced
    from rvfault.features.table import featurize

    sc, out = _copy(done, tmp_path)
    table = out / "features.parquet"
    from rvfault.features.table import parse_window

    option = dict(option)
    if ":" in option["window"]:
        length, overlap = option["window"].split(":")
        option["window"] = parse_window(length, float(overlap))
    featurize(out, overwrite=True, **option)
    mine = table.read_bytes()
    import rvfault.datasets.generation as G

    monkeypatch.setattr(G, "generate", lambda *a, **k: pytest.fail("generated anyway"))
    with pytest.raises(DatasetError, match=fix) as e:
        pipeline.run(sc, out, resume=True, **OPTIONS)
    assert str(table) in str(e.value) and "refusing to replace it" in str(e.value)
    assert table.read_bytes() == mine
    if fix.startswith("--window"):               # the fix, followed: the table is kept
        # (what pipeline.run checks before and after generating; the whole run with its
        # benchmark is test_resume_of_a_complete_run_keeps_everything's)
        from rvfault.datasets.scenario import load_scenario
        from rvfault.features.schema import FEATURE_SETS

        w = parse_window("0.0625s")
        pipeline._check_table_options(table, w, load_scenario(sc), FEATURE_SETS)
        assert pipeline._features_current(table, out, w, FEATURE_SETS)


def test_resume_replaces_a_stale_report_but_not_the_users_files(done, tmp_path):
    sc, out = _copy(done, tmp_path)
    rep = out / "report"
    (rep / "my_notes.txt").write_text("mine", encoding="utf-8")
    d = json.loads((rep / "benchmark.json").read_text(encoding="utf-8"))
    d["settings"]["quick"] = False                          # a report of other settings
    (rep / "benchmark.json").write_text(json.dumps(d), encoding="utf-8")
    r = pipeline.run(sc, out, resume=True, **OPTIONS)
    assert r.reused == ("features",)
    assert json.loads((rep / "benchmark.json").read_text())["settings"]["quick"] is True
    assert (rep / "my_notes.txt").read_text(encoding="utf-8") == "mine"
    probe = tmp_path / "probe"
    probe.mkdir()
    assert rep.stat().st_mode & 0o777 == probe.stat().st_mode & 0o777


def test_resume_refuses_a_foreign_report_directory(done, tmp_path):
    sc, out = _copy(done, tmp_path)
    shutil.rmtree(out / "report")
    (out / "report").mkdir()
    (out / "report" / "thesis.tex").write_text("mine", encoding="utf-8")
    with pytest.raises(DatasetError, match="not an rvfault report"):
        pipeline.run(sc, out, resume=True, **OPTIONS)
    assert sorted(p.name for p in (out / "report").iterdir()) == ["thesis.tex"]


def test_shipped_scenarios_and_bare_names(capsys):
    shipped = pipeline.shipped_scenarios()
    assert {"quickstart", "benchmark", "paper"} <= set(shipped)
    assert pipeline.resolve_scenario("quickstart") == shipped["quickstart"]
    assert pipeline.resolve_scenario("quickstart.toml") == shipped["quickstart"]
    with pytest.raises(ScenarioError, match="quickstart"):     # the fix lists the names
        pipeline.resolve_scenario("no_such_scenario")
    assert main(["scenarios", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["scenarios"]
    assert {r["name"] for r in rows} == set(shipped) and all(r["description"] for r in rows)
    assert main(["run", "no_such_scenario"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "quickstart" in err


@pytest.mark.parametrize("call, what", [
    (lambda: pipeline.run(None), "scenario"),
    (lambda: pipeline.run(5), "scenario"),
    (lambda: pipeline.run("quickstart", out=3.0), "out"),
])
def test_bad_arguments_name_themselves(call, what):
    from rvfault.errors import RVFaultError

    with pytest.raises(RVFaultError) as exc:
        call()
    assert exc.value.what == what
