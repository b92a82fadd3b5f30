"""Feature tables from generated datasets, and fault classes moving their predicted bands."""

import numpy as np
import pandas as pd
import pytest

from rvfault.features.schema import META_COLUMNS
from rvfault.cli import main
from rvfault.errors import DatasetError, ParameterError
from rvfault.features.table import featurize, parse_window
from rvfault.datasets.generation import generate

# the paper's linear model: the measured ratios of the sideband test below are of this model
# (the contact model, the default since issue 10, has its own tests in tests/rig, tests/dynamics)
SCENARIO = """
name = "feat"
seed = 11
model = "paper-linear"
[faults]
classes = ["healthy", "pin_hole", "cycloid_pitch", "carrier_hole"]
severities = [6.0]
[operating]
speeds_rpm = [3000.0]
loads = [1.0]
[record]
units_per_cell = 3
duration_s = 1.0
fs_hz = 8192.0
snr_db = 40.0
[generation]
batch_runs = 4
spectrum_max_hz = 2000.0
"""


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("feat")
    sc = root / "feat.toml"
    sc.write_text(SCENARIO, encoding="utf-8")
    generate(sc, root / "ds", jobs=1, progress=False)
    return root / "ds"


def test_table_layout(dataset, tmp_path):
    info = featurize(dataset, out=tmp_path / "f.parquet", window="0.25s")
    df = pd.read_parquet(tmp_path / "f.parquet")
    assert tuple(df.columns[:len(META_COLUMNS)]) == META_COLUMNS
    assert info.rows == len(df) == 12 * 4          # 12 runs × (1 s / 0.25 s) windows
    # windows stay inside their run: indices 0..3 once per run
    assert (df.groupby("run_id")["window"].apply(list) == pd.Series([[0, 1, 2, 3]] * 12,
            index=range(12))).all()
    feats = [c for c in df.columns if c not in META_COLUMNS]
    assert all(c.split("__")[0] in ("ci", "sb", "spec", "env", "tsa") for c in feats)
    # the envelope set reads the housing accelerometers only
    assert {c.split("__")[1] for c in feats if c.startswith("env__")} == {"acc_housing_1",
                                                                         "acc_housing_2"}
    # issue 22: every recorded analog channel, and the drive's band-limited torque
    from rvfault.features.channels import default_channels
    from rvfault.datasets.reader import read_manifest

    assert {c.split("__")[1] for c in feats} == set(default_channels(read_manifest(dataset)))
    assert {"acc_housing_1", "transmission_error", "drive_torque"} <= {
        c.split("__")[1] for c in feats}
    # metadata is constant within a run
    assert (df.groupby("run_id")[["label", "unit_id", "condition"]].nunique() == 1).all().all()


def test_overlap_adds_windows(dataset, tmp_path):
    info = featurize(dataset, out=tmp_path / "g.parquet", window="0.25s", sets=("ci",))
    info2 = featurize(dataset, out=tmp_path / "h.parquet",
                      window=parse_window("0.25s", overlap=0.5), sets=("ci",))
    # hop 0.125 s in a 1 s record: 7 windows per run instead of 4
    assert info2.rows == 12 * 7 and info.rows == 12 * 4


def test_small_period_faults_raise_crank_sidebands(dataset, tmp_path):
    # pin-hole and cycloid-pitch errors repeat once per crank revolution and act on the two
    # discs differently: the difference of the disc moments then moves at f_cr, and the housing
    # sees it through the odd angular orders of the pin forces, which turn with the eccentric at
    # z_g·f_H: a line at z_g·f_H + f_cr = 2·f_cr - f_H (z_p - z_g = 1), inside the 1 Hz bin of
    # the second crank harmonic in these 1 s windows (f_H = 0.41 Hz at 3000 rpm). 6× typical
    # against healthy units (0..1× typical, random phases), 3 units each: the fault mean must
    # exceed twice the healthy mean (measured 3.5× and 5.9×). Carrier-hole errors (once per
    # output revolution) must not raise it (measured 0.7×).
    featurize(dataset, out=tmp_path / "s.parquet", window="1s", sets=("sb",))
    df = pd.read_parquet(tmp_path / "s.parquet")
    cols = ["sb__acc_housing_1__small_period_error_h2_peak_amplitude"]
    level = df.groupby("label")[cols].mean().sum(axis=1)
    assert level["pin_hole"] > 2 * level["healthy"], level.to_dict()
    assert level["cycloid_pitch"] > 2 * level["healthy"], level.to_dict()
    assert level["carrier_hole"] < 2 * level["healthy"], level.to_dict()
    # and an unresolved sideband (output rotation: 0.41 Hz in a 1 Hz-resolution window) is
    # not reported under its own name
    # (the feature part of the name: the channel output_velocity is no sideband)
    names = [c.split("__", 2)[2] for c in df.columns if c.count("__") >= 2]
    assert not [c for c in names if "cycloid_mesh_h1" in c and "_output_" in c]


def test_refusals(dataset, tmp_path):
    featurize(dataset, out=tmp_path / "x.parquet", window="0.5s", sets=("ci",))
    with pytest.raises(DatasetError, match="overwrite"):
        featurize(dataset, out=tmp_path / "x.parquet", window="0.5s", sets=("ci",))
    with pytest.raises(ParameterError, match="--window"):
        featurize(dataset, out=tmp_path / "y.parquet", window="5s")
    with pytest.raises(ParameterError, match="--window"):
        parse_window("fast")
    assert main(["features", str(dataset), "--window=-1s"]) == 2
    assert main(["features", str(tmp_path / "missing")]) == 2
    assert not (tmp_path / "y.parquet").exists()


def test_cli_writes_default_file(dataset, capsys):
    assert main(["features", str(dataset), "--window", "0.5s", "--sets", "ci", "--json"]) == 0
    assert (dataset / "features.parquet").exists()
    assert np.isfinite(pd.read_parquet(dataset / "features.parquet")["ci__acc_housing_1__rms"]).all()


# worker processes: the table again with --jobs 2
@pytest.mark.slow
def test_table_independent_of_jobs(dataset, tmp_path):
    featurize(dataset, out=tmp_path / "j1.parquet", window="0.5s", sets=("ci", "spec"),
              chunk_runs=4, jobs=1)
    featurize(dataset, out=tmp_path / "j2.parquet", window="0.5s", sets=("ci", "spec"),
              chunk_runs=4, jobs=2)
    assert pd.read_parquet(tmp_path / "j1.parquet").equals(pd.read_parquet(tmp_path / "j2.parquet"))


def test_one_revolution_windows_add_gear_metrics(tmp_path):
    # at 7260 rpm one output revolution lasts 60·121/7260 = 1.0 s: a 1 s record holds one
    sc = tmp_path / "rev.toml"
    sc.write_text(SCENARIO.replace("speeds_rpm = [3000.0]", "speeds_rpm = [7260.0]")
                  .replace("units_per_cell = 3", "units_per_cell = 1")
                  .replace("snr_db = 40.0", "snr_db = 40.0\nmesh_harmonics = 1"),
                  encoding="utf-8")
    generate(sc, tmp_path / "ds", jobs=1, progress=False)
    info = featurize(tmp_path / "ds", window="1rev", sets=("ci",), channels=("acc_housing_1",))
    df = pd.read_parquet(info.path)
    assert info.window_samples == {"7260": 8192}
    for m in ("fm0", "fm4", "m6a", "m8a", "na4", "nb4", "energy_ratio", "sideband_level_factor"):
        col = f"ci__acc_housing_1__{m}"
        assert col in df.columns and np.isfinite(df[col]).all(), m


# ------------------------------------------------------------- the destination, checked first

@pytest.fixture
def no_compute(monkeypatch):
    """Fail the test if any feature is computed (the destination must be refused first)."""
    import rvfault.features.table as T

    monkeypatch.setattr(T, "_chunk_features", lambda *a, **k: pytest.fail("computed anyway"))


def _one_line_exit_2(capsys, argv, *needles):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for n in needles:
        assert n in err, err


def test_existing_directory_as_out_is_one_line(dataset, tmp_path, capsys, no_compute):
    # IsADirectoryError before: the destination is a directory, even with --overwrite
    _one_line_exit_2(capsys, ["features", str(dataset), "--out", str(tmp_path), "--overwrite"],
                     "is a directory")


def test_a_table_rvfault_did_not_write_is_never_replaced(dataset, tmp_path, capsys,
                                                         no_compute):
    mine = tmp_path / "mine.parquet"
    pd.DataFrame({"run_id": [0], "x": [1.0]}).to_parquet(mine)
    before = mine.read_bytes()
    _one_line_exit_2(capsys, ["features", str(dataset), "--out", str(mine), "--overwrite"],
                     "not written by rvfault")
    assert mine.read_bytes() == before


def test_unwritable_destinations_are_refused_first(dataset, tmp_path, capsys, no_compute,
                                                   monkeypatch):
    _one_line_exit_2(capsys, ["features", str(dataset), "--out", "/proc/rvfault.parquet"],
                     "/proc")
    regular = tmp_path / "file"
    regular.write_text("x")
    _one_line_exit_2(capsys, ["features", str(dataset), "--out", str(regular / "f.parquet")],
                     "regular file")
    # permission denied (the tests may run as root, who ignores modes: inject it)
    import os

    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, mode, *a, **k: False
                        if str(p).startswith(str(tmp_path)) else real_access(p, mode, *a, **k))
    _one_line_exit_2(capsys, ["features", str(dataset), "--out", str(tmp_path / "f.parquet")],
                     "permission denied")


def test_a_full_disk_is_refused_with_the_figures(dataset, tmp_path, capsys, no_compute,
                                                 monkeypatch):
    import os
    from types import SimpleNamespace

    monkeypatch.setattr(os, "statvfs", lambda p: SimpleNamespace(f_bavail=1, f_frsize=1000))
    _one_line_exit_2(capsys, ["features", str(dataset), "--out", str(tmp_path / "f.parquet")],
                     "MB free", "needs up to")
    assert not (tmp_path / "f.parquet").exists()


def test_the_table_records_its_provenance(dataset, tmp_path):
    from rvfault._io import sha256_file
    from rvfault.features.table import table_record

    info = featurize(dataset, out=tmp_path / "r.parquet", window="0.5s", sets=("ci",))
    rec = table_record(info.path)
    assert rec["dataset_manifest_sha256"] == sha256_file(dataset / "manifest.json")
    assert rec["window"] == {"length": 0.5, "unit": "s", "overlap": 0.0}
    assert rec["sets"] == ["ci"] and rec["reducer"] == "paper" == info.reducer
    # an rvfault table is replaced with overwrite (and only then)
    featurize(dataset, out=tmp_path / "r.parquet", window="0.25s", sets=("ci",),
              overwrite=True)
    assert table_record(tmp_path / "r.parquet")["window"]["length"] == 0.25


@pytest.mark.parametrize("manifest, name", [
    ({"reducer": "paper"}, "paper"),
    ({"scenario_text": 'name = "x"\nreducer = "paper"\n'}, "paper"),
    ({"scenario_text": 'name = "x"\n'}, "paper"),      # datasets older than the record
    ({}, "paper"),
])
def test_the_reducer_comes_from_the_manifest(manifest, name):
    from rvfault.dynamics.parts.parameters import reducer_example
    from rvfault.features.table import dataset_reducer

    got, design = dataset_reducer(manifest)
    assert got == name
    assert design.geometry == reducer_example().geometry


def test_an_unknown_reducer_preset_is_refused():
    from rvfault.features.table import dataset_reducer

    with pytest.raises(DatasetError, match="no_such_reducer"):
        dataset_reducer({"reducer": "no_such_reducer"})


def test_windows_and_bands_follow_the_datasets_reducer(tmp_path, tiny_scenario_text,
                                                       tiny_dataset):
    # the same scenario on the ratio-81 preset: a window given in output revolutions is
    # 81/121 as long as on the paper's reducer, exactly the preset's ratio (samples rounded)
    from rvfault.dynamics.presets import get_reducer

    sc = tmp_path / "rv81.toml"
    sc.write_text(tiny_scenario_text.replace('name = "tiny"', 'name = "tiny81"\nreducer = "rv81"'),
                  encoding="utf-8")
    generate(sc, tmp_path / "ds81", progress=None)
    a = featurize(tiny_dataset, out=tmp_path / "a.parquet", window="0.05rev", sets=("sb",))
    b = featurize(tmp_path / "ds81", out=tmp_path / "b.parquet", window="0.05rev", sets=("sb",))
    assert (a.reducer, b.reducer) == ("paper", "rv81")
    for info, name in ((a, "paper"), (b, "rv81")):
        ratio = get_reducer(name).geometry.ratio
        assert info.window_samples == {"1515": round(0.05 * 60 * ratio / 1515 * 8192)}
    # the bands are those of each reducer: the peak of the cycloid-mesh band sits on that
    # reducer's own cycloid mesh frequency (325.5 Hz vs 486.3 Hz at 1515 rpm), within one
    # frequency bin fs/n of the window (the median over windows: a strong sideband inside the
    # band may win in a few of them)
    from rvfault.dynamics.parts.kinematics import kinematics
    from rvfault.units import rpm_to_rad_s

    col = "sb__acc_housing_1__cycloid_mesh_h1_peak_frequency"
    for info, name in ((a, "paper"), (b, "rv81")):
        f_mesh = kinematics(get_reducer(name).geometry,
                            rpm_to_rad_s(1515.0)).frequencies()["cycloid_mesh_hz"]
        peak = pd.read_parquet(info.path)[col].median()
        assert peak == pytest.approx(f_mesh, abs=8192 / info.window_samples["1515"]), name


@pytest.mark.parametrize("kwargs, what", [
    (dict(path=None), "path"),
    (dict(out=5), "out"),
    (dict(window=0.5), "window"),
    (dict(channels="acc_housing_1"), "channels"),     # a str is not a list of channels
    (dict(sets="ci,sb"), "sets"),
    (dict(jobs=0), "jobs"),
    (dict(chunk_runs=0), "chunk_runs"),
])
def test_featurize_checks_its_arguments(tiny_dataset, kwargs, what):
    args = {"path": tiny_dataset, **kwargs}
    with pytest.raises(ParameterError) as exc:
        featurize(args.pop("path"), **args)
    assert exc.value.what == what


def test_a_disk_that_fills_up_while_writing_leaves_nothing(dataset, tmp_path, capsys,
                                                           monkeypatch):
    import errno

    import pyarrow.parquet as pq

    def full(table, where, *a, **k):
        with open(where, "wb") as f:       # half a file, then the disk is full
            f.write(b"PAR1")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(pq, "write_table", full)
    _one_line_exit_2(capsys, ["features", str(dataset), "--out", str(tmp_path / "f.parquet"),
                              "--sets", "ci", "--json"], "no space left")   # --json: no progress
    assert list(tmp_path.iterdir()) == []     # no table, no temporary file: a retry starts clean


def test_progress_counts_the_windows(dataset, tmp_path):
    # 12 runs of 1 s in 0.5 s windows = 24 windows, in chunks of 5 runs (10 windows): the
    # events count up to the total announced before any work
    events = []
    info = featurize(dataset, out=tmp_path / "p.parquet", window="0.5s", sets=("ci",),
                     chunk_runs=5, progress=events.append)
    assert [e.done for e in events] == [10, 20, 24]
    assert {e.total for e in events} == {info.rows} == {24}
    assert {e.unit for e in events} == {"window"}


def test_a_table_larger_than_the_memory_is_refused_before_any_feature(dataset, tmp_path,
                                                                     monkeypatch):
    # --overlap 0.9999 asked for 19.5 GiB on the benchmark; here the machine is made small
    # instead (1 kB available): refused from the window count alone, nothing written
    from rvfault.datasets import resources
    from rvfault.errors import ResourceError

    monkeypatch.setattr(resources, "available_memory", lambda: 1000)
    out = tmp_path / "big.parquet"
    with pytest.raises(ResourceError) as info:
        featurize(dataset, out=out, window=parse_window("0.25s", overlap=0.9), sets=("ci",))
    assert info.value.what == "--overlap" and "windows" in info.value.problem
    assert not out.exists()
