"""The benchmark: splits without leakage, nested CV, chance level, report and CLI.

(Modules: rvfault.learn.splits, .evaluate, .report, .benchmark; the table contract
rvfault.features.schema.)

Every test runs on a small synthetic feature table (:func:`make_feature_table`) with the
schema of ``rvfault features`` and class-dependent features, so nothing here needs the
generator.
"""

import json
import math
import time

import numpy as np
import pandas as pd
import pytest

from rvfault.errors import DatasetError, ParameterError, ScenarioError
from rvfault.features import schema
from rvfault.features.schema import META_COLUMNS, load_feature_table, validate_table
from rvfault.learn import evaluate as E
from rvfault.learn import report as R
from rvfault.learn import splits as S
from rvfault.learn.classifiers import parse_spec

CLASSES = ("healthy", "pin_hole", "cycloid_pitch", "cycloid_runout", "carrier_hole",
           "bearing_runout")


def make_feature_table(classes=CLASSES, units=2, severities=(1.0, 2.0), speeds=(900.0, 1515.0),
                       loads=(0.5, 1.0), snrs=(10.0, 30.0), windows=3, n_ci=8, n_sb=12,
                       n_spec=40, separation=1.0, unit_sigma=0.3, run_sigma=0.0,
                       noise_sigma=0.5, seed=0):
    """A feature table with the schema of ``rvfault features``.

    One unit per (class, severity, index) (healthy: severity 0, as many units as a faulty
    class has); every unit runs at every (speed, load) condition, one run each, the SNR taken
    cyclically over runs; ``windows`` rows per run. A feature is
    ``severity * separation * mu[class] + speed effect + unit offset + run offset + noise``,
    with noise scaled by ``10 ** (-snr / 20)`` relative to 20 dB, so classes separate better
    at larger severity and higher SNR. ``run_sigma`` >> ``separation`` makes runs
    recognisable: the leakage test uses it.
    """
    rng = np.random.default_rng(seed)
    names = ([f"ci__acc1__f{i}" for i in range(n_ci)] + [f"sb__acc1__s{i}" for i in range(n_sb)]
             + [f"spec__acc1__b{i:03d}" for i in range(n_spec)])
    d = len(names)
    mu = {c: (np.zeros(d) if c == "healthy" else rng.normal(0, 1, d)) for c in classes}
    speed_effect = rng.normal(0, 0.3, d)
    rows, X = [], []
    run = unit = 0
    for c in classes:
        levels = (0.0,) * len(severities) if c == "healthy" else severities
        for s in levels:
            for _ in range(units):
                u_off = rng.normal(0, unit_sigma, d)
                for ci, (sp, ld) in enumerate((a, b) for a in speeds for b in loads):
                    if True:
                        snr = snrs[(unit + ci) % len(snrs)]  # independent of speed and load
                        r_off = rng.normal(0, run_sigma, d) if run_sigma else 0.0
                        sigma = noise_sigma * 10 ** (-(snr - 20) / 20)
                        for w in range(windows):
                            X.append(max(s, 0.0) * separation * mu[c]
                                     + (sp - 1200) / 600 * speed_effect
                                     + u_off + r_off + rng.normal(0, sigma, d))
                            rows.append((run, w, unit, c, s, sp, ld, snr,
                                         f"{sp:g}rpm_{ld:.2f}", 25600.0))
                        run += 1
                unit += 1
    meta = pd.DataFrame(rows, columns=list(META_COLUMNS)).astype(
        {"run_id": "int64", "window": "int32", "unit_id": "int64", "severity": "float64"})
    return pd.concat([meta, pd.DataFrame(np.array(X), columns=names)], axis=1)


KNN = parse_spec('features = ["ci", "sb"]\n[estimator]\nclass = "KNeighborsClassifier"\n'
                 '[grid]\nn_neighbors = [1, 5]\n', name="knn")
LOGREG = parse_spec('features = ["ci", "sb", "spec"]\n[estimator]\nclass = "LogisticRegression"\n'
                    'params = { random_state = 0, max_iter = 500 }\n[grid]\nC = [0.1, 1.0]\n',
                    name="logreg")


@pytest.fixture(scope="module")
def table():
    return make_feature_table()


@pytest.fixture(scope="module")
def quick_result(table):
    return E.evaluate(table, [KNN], ["run", "unit", "severity", "snr"], quick=False, seed=0)


# ------------------------------------------------------------------ schema and validation

def test_meta_columns_constant():
    assert META_COLUMNS == ("run_id", "window", "unit_id", "label", "severity", "speed_rpm",
                              "load", "snr_db", "condition", "fs_hz")
    assert schema.feature_columns(["run_id", "ci__a__rms", "label", "x"]) == ["ci__a__rms"]


def test_validate_sorts_and_cleans(table):
    shuffled = table.sample(frac=1.0, random_state=1)
    shuffled.loc[shuffled.index[0], "ci__acc1__f0"] = np.inf
    out = validate_table(shuffled)
    assert out[["run_id", "window"]].equals(
        out[["run_id", "window"]].sort_values(["run_id", "window"]).reset_index(drop=True))
    assert not np.isinf(out["ci__acc1__f0"]).any() and out["ci__acc1__f0"].isna().sum() == 1


@pytest.mark.parametrize("mutate, match", [
    (lambda d: d.drop(columns="unit_id"), "unit_id"),
    (lambda d: d[list(META_COLUMNS)], "no feature columns"),
    (lambda d: d.assign(label=np.where(d.window == 0, "healthy", d.label)), "mixes"),
    (lambda d: d.assign(fs_hz=np.where(d.label == "healthy", 12800.0, 25600.0)),
     "sampling rate"),
    (lambda d: pd.concat([d, d.iloc[:1]]), "duplicate window"),
    (lambda d: d.assign(label="healthy"), "only one class"),
])
def test_validate_rejects(table, mutate, match):
    with pytest.raises(DatasetError, match=match):
        validate_table(mutate(table.copy()))


def test_load_missing_and_corrupt(tmp_path):
    with pytest.raises(DatasetError, match="rvfault features"):
        load_feature_table(tmp_path)
    (tmp_path / "features.parquet").write_bytes(b"not parquet")
    with pytest.raises(DatasetError, match="cannot read"):
        load_feature_table(tmp_path)


# ------------------------------------------------------------------ splits

def _sides(df, fold, col):
    return set(df[col].to_numpy()[fold.train]), set(df[col].to_numpy()[fold.test])


def test_every_split_is_disjoint(table):
    df = validate_table(table)
    splits, skipped = S.make_splits(df, S.SPLITS, n_splits=3, seed=0)
    assert [s.name for s in splits] == list(S.SPLITS) and not skipped
    for s in splits:
        report = S.check_disjoint(df, s)
        assert all(not v["intersection"] for f in report for v in f["keys"].values())
        for f in s.folds:
            tr, te = _sides(df, f, "run_id")
            assert not tr & te, f"{s.name}/{f.name}: a run on both sides"
            assert len(f.train) and len(f.test)
    by = {s.name: s for s in splits}
    for f in by["unit"].folds:
        tr, te = _sides(df, f, "unit_id")
        assert not tr & te
    for name, col in (("speed", "speed_rpm"), ("load", "load")):
        for f in by[name].folds:
            tr, te = _sides(df, f, col)
            assert len(te) == 1 and not tr & te
            # cross-condition test units are never seen in training, at any condition
            tr_u, te_u = _sides(df, f, "unit_id")
            assert te_u and not tr_u & te_u
    for f in by["severity"].folds:
        d_tr, d_te = df.iloc[f.train], df.iloc[f.test]
        for lab in CLASSES[1:]:  # every test fault is smaller than every training fault
            assert d_te[d_te.label == lab].severity.max() < d_tr[d_tr.label == lab].severity.min()
        h_tr, h_te = (set(d.unit_id[d.label == "healthy"]) for d in (d_tr, d_te))
        assert h_tr and h_te and not h_tr & h_te
    for f in by["snr"].folds:
        assert set(df.snr_db.to_numpy()[f.train]) == {30.0}
        assert set(df.snr_db.to_numpy()[f.test]) == {10.0, 30.0}


def test_single_level_splits_are_skipped(table):
    df = validate_table(table[table.speed_rpm == 900.0])
    splits, skipped = S.make_splits(df, ["run", "speed"])
    assert [s.name for s in splits] == ["run"] and "single" in skipped["speed"]
    with pytest.raises(ParameterError, match="unknown split"):
        S.make_splits(df, ["runs"])


def test_check_disjoint_raises_on_leak(table):
    df = validate_table(table)
    idx = np.arange(len(df))
    leaky = S.Split("leaky", "windows at random", ("run_id",), "run_id",
                    (S.Fold("f", idx[::2], idx[1::2]),))
    with pytest.raises(S.LeakageError, match="run_id"):
        S.check_disjoint(df, leaky)


def test_permute_labels_keeps_runs_whole(table):
    df = validate_table(table)
    y = E.permute_labels(df, seed=3)
    per_run = pd.Series(y).groupby(df.run_id).nunique()
    assert (per_run == 1).all()
    first = df.groupby("run_id").head(1).index
    assert sorted(y[first]) == sorted(df.label[first])  # same multiset of run labels
    assert np.mean(y != df.label.to_numpy()) > 0.5
    assert np.array_equal(y, E.permute_labels(df, seed=3))


# ------------------------------------------------------------------ truth

def test_leaky_split_scores_higher_than_grouped():
    """Runs with a strong run-specific offset and a weak class signal.

    Random windows (KFold shuffled) put windows of the same run on both sides: the
    1-nearest neighbour of a test window is a window of its own run, whose label it copies.
    Grouped by run, the offset is new at test time and only the weak class signal is left.
    """
    from sklearn.model_selection import KFold

    df = validate_table(make_feature_table(separation=0.15, run_sigma=2.0, unit_sigma=0.0,
                                             noise_sigma=0.05, windows=4, seed=1))
    X = df[KNN.select_columns(df.columns)].to_numpy()
    y = df.label.to_numpy()
    pipe = KNN.build_pipeline().set_params(clf__n_neighbors=1)

    def score(folds):
        return np.mean([np.mean(pipe.fit(X[tr], y[tr]).predict(X[te]) == y[te])
                        for tr, te in folds])

    leaky = score(KFold(5, shuffle=True, random_state=0).split(X))
    grouped_split, _ = S.split_by_group(df, "run_id", 5, seed=0)
    grouped = score((f.train, f.test) for f in grouped_split.folds)
    # leaky: every test window has 3 siblings in training, ~1.0; grouped: near chance (1/6)
    assert leaky > 0.95
    assert grouped < 0.5
    assert leaky > grouped + 0.4


# 15-25 s: a full benchmark on permuted labels; test_permute_labels_keeps_runs_whole checks
# the permutation quickly
@pytest.mark.slow
def test_permuted_labels_score_at_chance(table):
    """Chance level on labels permuted across runs, within a binomial tolerance.

    Windows of a run share their (permuted) label and nearly the same features, so they are
    predicted alike: the independent trials are the runs, not the windows. With K = 6
    balanced classes, a classifier that ignores the features is right with p = 1/6 per run;
    over n = 96 test runs (every run is tested once) the pooled accuracy has standard
    deviation sqrt(p (1 - p) / n) = 0.038, and we allow 3.5 of them (two-sided p ~ 5e-4).
    """
    df = validate_table(table)
    res = E.evaluate(df, [LOGREG], ["run"], seed=0, chance=True)
    r = res.results[0]
    n_runs = df.run_id.nunique()
    p = 1 / len(CLASSES)
    sd = math.sqrt(p * (1 - p) / n_runs)
    chance_mean = r["chance"]["accuracy"]["mean"]
    assert abs(chance_mean - p) < 3.5 * sd, (chance_mean, p, sd)
    assert r["chance"]["expected_accuracy"] == pytest.approx(p, abs=0.03)
    assert r["summary"]["accuracy"]["mean"] > 0.8  # the real labels are learnable


# ------------------------------------------------------------------ evaluation and report

def test_result_structure(quick_result, table):
    d = quick_result.to_dict()
    assert d["leakage_check"]["passed"] and d["leakage_check"]["folds_checked"] > 0
    assert {r["split"] for r in d["results"]} == {"run", "unit", "severity", "snr"}
    r = next(r for r in d["results"] if r["split"] == "run")
    assert set(r["summary"]["recall"]) == set(CLASSES)
    cm = np.array(r["confusion"]["matrix"])
    assert cm.sum() == len(table)  # every window tested exactly once in the run split
    assert set(r["by_snr"]) == {"10", "30"}
    assert r["by_snr"]["30"]["accuracy"] >= r["by_snr"]["10"]["accuracy"] - 0.05
    for f in r["folds"]:
        assert f["best_params"]["n_neighbors"] in (1, 5) and f["inner_splits"] == 3
    json.dumps(d, allow_nan=False)


# worker processes: a second benchmark with --jobs 2
@pytest.mark.slow
def test_deterministic_and_independent_of_jobs(table):
    a = E.evaluate(table, [KNN], ["run", "speed"], seed=4, quick=True).to_dict()
    b = E.evaluate(table, [KNN], ["run", "speed"], seed=4, quick=True, jobs=2).to_dict()
    c = E.evaluate(table, [KNN], ["run", "speed"], seed=5, quick=True).to_dict()
    for d in (a, b, c):
        d.pop("timing")
    assert a == b
    assert a["splits"] != c["splits"]  # the seed moves the folds


def test_write_report_and_refuse_overwrite(quick_result, tmp_path):
    out = tmp_path / "report"
    files = R.write_report(quick_result, out, plots=False)
    for key in ("json", "markdown", "results_csv", "accuracy_vs_snr_csv"):
        assert (out / files[key]).is_file()
    d = json.loads((out / "benchmark.json").read_text())
    assert d["schema"] == E.SCHEMA and d["leakage_check"]["passed"]
    assert (out / "confusion" / "knn__run.csv").is_file()
    md = (out / "report.md").read_text()
    assert "Leakage check" in md and "PASSED" in md and "| knn |" in md
    with pytest.raises(DatasetError, match="--overwrite"):
        R.write_report(quick_result, out)
    # a file the user added survives --overwrite; a file of the old report that the new one
    # does not write is removed (only what rvfault recorded in benchmark.json is touched)
    (out / "my_notes.txt").write_text("mine")
    (out / "confusion" / "mine.csv").write_text("mine")
    d["files"].append("confusion/knn__gone.csv")
    (out / "benchmark.json").write_text(json.dumps(d))
    (out / "confusion" / "knn__gone.csv").write_text("old")
    R.write_report(quick_result, out, overwrite=True, plots=False)
    assert (out / "my_notes.txt").read_text() == "mine"
    assert (out / "confusion" / "mine.csv").read_text() == "mine"
    assert not (out / "confusion" / "knn__gone.csv").exists()
    assert "my_notes.txt" not in json.loads((out / "benchmark.json").read_text())["files"]
    # the report directory has the permissions of any new directory (not 0700)
    probe = tmp_path / "probe"
    probe.mkdir()
    assert (out.stat().st_mode & 0o777) == (probe.stat().st_mode & 0o777)
    other = tmp_path / "mine"
    other.mkdir()
    (other / "thesis.tex").write_text("x")
    with pytest.raises(DatasetError, match="not an rvfault report"):
        R.write_report(quick_result, other, overwrite=True)
    assert (other / "thesis.tex").exists()


def test_report_without_matplotlib(quick_result, tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import raises ImportError
    files = R.write_report(quick_result, tmp_path / "r")
    assert any("matplotlib" in n for n in files["notes"])
    assert not list((tmp_path / "r").rglob("*.png"))


def test_report_with_plots(quick_result, tmp_path):
    pytest.importorskip("matplotlib")
    files = R.write_report(quick_result, tmp_path / "r")
    assert (tmp_path / "r" / "confusion" / "knn__unit.png").stat().st_size > 1000
    assert (tmp_path / "r" / files["accuracy_vs_snr_png"]).is_file()


def test_spec_selecting_nothing_is_an_error(table):
    spec = parse_spec('features = ["spec"]\n[estimator]\nclass = "GaussianNB"\n'
                      '[grid]\nvar_smoothing = [1e-9]\n', name="nb", source="nb.toml")
    with pytest.raises(ScenarioError, match="nb.toml: features"):
        E.evaluate(table.drop(columns=[c for c in table if c.startswith("spec__")]),
                   [spec], ["run"])


# ------------------------------------------------------------------ command line

def test_cli_benchmark_shipped_specs(tmp_path, capsys):
    """Every shipped baseline end to end through the CLI on a tiny table (quick grids)."""
    from rvfault.cli import main

    make_feature_table(units=1, windows=2, speeds=(900.0,), loads=(1.0,)).to_parquet(
        tmp_path / "features.parquet")
    t0 = time.perf_counter()
    assert main(["benchmark", str(tmp_path), "--quick", "--splits", "run,severity",
                 "--no-chance", "--no-plots", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert time.perf_counter() - t0 < 30
    assert out["leakage_check_passed"] and out["report"] == str(tmp_path / "report")
    assert {r["baseline"] for r in out["results"]} >= {
        "knn", "svm_rbf", "random_forest", "hist_gradient_boosting", "logistic_regression",
        "mlp_spectrum"}
    assert (tmp_path / "report" / "report.md").is_file()
    # a second run refuses to overwrite, one line, exit 2
    assert main(["benchmark", str(tmp_path), "--quick", "--splits", "run"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--overwrite" in err


def test_cli_errors(tmp_path, capsys):
    from rvfault.cli import main

    assert main(["benchmark", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "features.parquet" in err
    assert main(["benchmark", str(tmp_path), "--splits", "run,bogus"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bogus" in err and "severity" in err


# ------------------------------------------------------------------ destination first

@pytest.fixture
def small_table(tmp_path):
    make_feature_table(units=1, windows=2, speeds=(900.0,), loads=(1.0,)).to_parquet(
        tmp_path / "features.parquet")
    return tmp_path


@pytest.fixture
def no_fit(monkeypatch):
    """Fail the test if anything is fitted (the report destination must be refused first)."""
    import rvfault.learn.evaluate as ev

    monkeypatch.setattr(ev, "evaluate", lambda *a, **k: pytest.fail("fitted anyway"))


def _one_line_exit_2(capsys, argv, *needles):
    from rvfault.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for n in needles:
        assert n in err, err


@pytest.mark.parametrize("report, needle", [("/proc/rvfault-report", "/proc"),
                                            ("FILE/report", "regular file"),
                                            ("FILE", "not a directory")])
def test_benchmark_refuses_an_unwritable_report_before_fitting(small_table, capsys, no_fit,
                                                               report, needle):
    (small_table / "FILE").write_text("x")
    report = report.replace("FILE", str(small_table / "FILE"))
    _one_line_exit_2(capsys, ["benchmark", str(small_table), "--report", report,
                              "--baselines", "knn"], needle)


def test_benchmark_refuses_a_full_disk_before_fitting(small_table, capsys, no_fit,
                                                      monkeypatch):
    import os
    from types import SimpleNamespace

    monkeypatch.setattr(os, "statvfs", lambda p: SimpleNamespace(f_bavail=1, f_frsize=1000))
    _one_line_exit_2(capsys, ["benchmark", str(small_table), "--baselines", "knn"],
                     "MB free")
    assert not (small_table / "report").exists()


def test_benchmark_refuses_a_foreign_directory_even_with_overwrite(small_table, capsys,
                                                                   no_fit):
    (small_table / "report").mkdir()
    (small_table / "report" / "thesis.tex").write_text("mine")
    _one_line_exit_2(capsys, ["benchmark", str(small_table), "--overwrite", "--baselines",
                              "knn"], "not an rvfault report")
    assert [p.name for p in (small_table / "report").iterdir()] == ["thesis.tex"]


def test_run_benchmark_returns_a_report_object(small_table):
    from rvfault.learn.benchmark import BenchmarkReport, run_benchmark

    rep = run_benchmark(small_table, splits="run", quick=True, chance=False,
                        baselines=["knn"], plots=False)
    assert isinstance(rep, BenchmarkReport) and rep.markdown.is_file()
    assert rep.headline("run")["baseline"] == "knn" and rep.headline("unit") is None
    d = rep.to_dict()
    json.dumps(d, allow_nan=False)
    assert d["leakage_check_passed"] and [r["split"] for r in d["results"]] == ["run"]
    assert rep.to_pandas().shape[0] == 1


def test_a_disk_that_fills_up_while_writing_keeps_the_old_report(quick_result, tmp_path,
                                                                  monkeypatch):
    import errno

    from rvfault.errors import ResourceError

    out = tmp_path / "report"
    R.write_report(quick_result, out, plots=False)
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}

    def full(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(pd.DataFrame, "to_csv", full)
    with pytest.raises(ResourceError, match="no space left"):
        R.write_report(quick_result, out, overwrite=True, plots=False)
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before                                  # the old report, untouched
    assert [p.name for p in tmp_path.iterdir()] == ["report"]   # no temporary directory left


@pytest.mark.parametrize("kwargs, what", [
    (dict(path=None), "path"), (dict(report=1), "report"), (dict(splits="run,x"), "splits"),
    (dict(jobs=0), "jobs")])
def test_run_benchmark_checks_its_arguments(small_table, kwargs, what):
    from rvfault.errors import RVFaultError
    from rvfault.learn.benchmark import run_benchmark

    args = {"path": small_table, **kwargs}
    with pytest.raises(RVFaultError) as exc:
        run_benchmark(args.pop("path"), **args)
    assert exc.value.what == what


def test_a_report_of_before_the_record_is_recognised(quick_result, tmp_path):
    # reports written before benchmark.json listed its files: their names are known, so they
    # are replaced and the user's files kept all the same
    out = tmp_path / "report"
    R.write_report(quick_result, out, plots=False)
    d = json.loads((out / "benchmark.json").read_text())
    del d["files"]
    (out / "benchmark.json").write_text(json.dumps(d))
    assert "confusion/knn__run.csv" in R.recorded_files(out)
    (out / "mine.md").write_text("mine")
    R.write_report(quick_result, out, overwrite=True, plots=False)
    assert (out / "mine.md").read_text() == "mine"
    assert "files" in json.loads((out / "benchmark.json").read_text())
    # a benchmark.json of another program is no rvfault report
    (out / "benchmark.json").write_text('{"schema": "other/1"}')
    assert R.recorded_files(out) is None
