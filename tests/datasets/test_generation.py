"""Generation: determinism across jobs and backends, atomic shards, resume after SIGKILL,
refusal to overwrite, locking, failed runs, progress and the CLI."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from rvfault.errors import DatasetError
from rvfault.datasets.generation import LOCK_FILE, TABLES, generate

ROOT = Path(__file__).resolve().parents[2]

TINY = """
name = "tiny"
seed = 7
model = "paper-linear"
[faults]
classes = ["healthy", "pin_hole"]
severities = [4.0]
[operating]
speeds_rpm = [1515.0, 2000.0]
loads = [1.0]
[record]
units_per_cell = {units}
duration_s = 0.25
fs_hz = 8192.0
snr_db = 30.0
[generation]
batch_runs = {batch}
spectrum_max_hz = 2000.0
"""


def tiny(tmp_path, units=2, batch=2, name="tiny.toml"):
    p = tmp_path / name
    p.write_text(TINY.format(units=units, batch=batch), encoding="utf-8")
    return p


def shard_hashes(out: Path) -> dict:
    m = json.loads((out / "manifest.json").read_text())
    return {t: [(s["path"], s["rows"], s["sha256"]) for s in m["shards"][t]] for t in TABLES}


@pytest.mark.slow            # worker processes start (and compile the solver) in each test
def test_jobs_1_and_2_give_identical_bytes(tmp_path):
    sc = tiny(tmp_path)
    a = generate(sc, tmp_path / "a", jobs=1, progress=False)
    b = generate(sc, tmp_path / "b", jobs=2, progress=False)
    assert a.n_runs == b.n_runs == 8 and not a.failed
    assert shard_hashes(tmp_path / "a") == shard_hashes(tmp_path / "b")
    for t in TABLES:
        for f in sorted((tmp_path / "a" / t).iterdir()):
            assert f.read_bytes() == (tmp_path / "b" / t / f.name).read_bytes()
    m = json.loads((tmp_path / "a" / "manifest.json").read_text())
    assert m["root_seed"] == 7 and m["scenario_text"] == sc.read_text()
    assert m["schema_version"] and m["rvfault_version"]
    assert not (tmp_path / "a" / LOCK_FILE).exists()
    assert not list((tmp_path / "a").rglob(".tmp-*"))


def test_non_empty_directory_is_never_overwritten(tmp_path, capsys):
    sc = tiny(tmp_path, units=1, batch=4)
    out = tmp_path / "d"
    out.mkdir()
    (out / "mine.txt").write_text("keep")
    with pytest.raises(DatasetError, match="--resume"):
        generate(sc, out, progress=False)
    from rvfault.cli import main

    assert main(["generate", str(sc), "--out", str(out), "--quiet"]) == 2
    assert "not empty" in capsys.readouterr().err
    assert (out / "mine.txt").read_text() == "keep" and len(list(out.iterdir())) == 1
    with pytest.raises(DatasetError, match="not an rvfault dataset"):
        generate(sc, out, resume=True, progress=False)


def test_a_live_lock_stops_a_second_generator(tmp_path):
    sc = tiny(tmp_path, units=1, batch=4)
    out = tmp_path / "d"
    out.mkdir()
    (out / LOCK_FILE).write_text(f"{os.getpid()}\n")           # this process is alive
    with pytest.raises(DatasetError, match=f"pid {os.getpid()}"):
        generate(sc, out, resume=True, progress=False)


def test_resume_with_another_scenario_is_refused(tmp_path):
    out = tmp_path / "d"
    generate(tiny(tmp_path, units=1, batch=4), out, progress=False)
    other = tiny(tmp_path, units=2, batch=4, name="other.toml")
    with pytest.raises(DatasetError, match="another scenario"):
        generate(other, out, resume=True, progress=False)


@pytest.mark.slow            # worker processes start (and compile the solver) in each test
def test_resume_after_sigkill_equals_an_uninterrupted_run(tmp_path):
    sc = tiny(tmp_path, units=3, batch=1)                   # 12 one-run batches
    ref = tmp_path / "ref"
    generate(sc, ref, progress=False)
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "rvfault", "generate", str(sc), "--out", str(out), "--quiet"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 60
    while time.time() < deadline and proc.poll() is None:
        if len(list((out / "runs").glob("part-*.parquet"))) >= 3 if (out / "runs").exists() \
                else False:
            break
        time.sleep(0.01)
    assert proc.poll() is None, "the generator finished before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (out / "manifest.json").exists()
    with pytest.raises(DatasetError, match="--resume"):          # stale lock, no resume
        generate(sc, out, progress=False)
    s = generate(sc, out, resume=True, progress=False)
    assert 0 < s.n_new_runs < 12 and s.n_runs == 12
    assert shard_hashes(out) == shard_hashes(ref)
    # resuming a finished dataset is a no-op that keeps the bytes
    assert generate(sc, out, resume=True, progress=False).n_new_runs == 0
    assert shard_hashes(out) == shard_hashes(ref)


def test_a_diverging_run_is_reported_and_never_written(tmp_path, monkeypatch):
    import rvfault.datasets.batch as batch
    from rvfault.rig.record import Recording

    real = batch.record_batch

    def poisoned(settings, specs, errors):
        rec = real(settings, specs, errors)
        for i, s in enumerate(specs):
            if s.run_id == 2:
                rec.signals["acc_housing_1"][i, 5] = np.nan
        return Recording(rec.signals, rec.fs, rec.t_start_s, rec.solver_fs, rec.rate_error)

    monkeypatch.setattr(batch, "record_batch", poisoned)
    out = tmp_path / "d"
    notes = []
    s = generate(tiny(tmp_path), out, progress=lambda ev: ev.note and notes.append(ev.note))
    assert [f["run_id"] for f in s.failed] == [2] and s.n_runs == 7
    f = s.failed[0]
    assert f["label"] == "pin_hole" and f["speed_rpm"] == 1515.0 and "non-finite" in f["reason"]
    # the library prints nothing: the failed run reaches the caller through the callback
    assert any(n.startswith("run 2 not written") for n in notes)
    assert s.failed_lines()[0].startswith("run 2 not written: non-finite")
    import pandas as pd

    assert 2 not in set(pd.read_parquet(out / "runs")["run_id"])
    assert 2 not in set(pd.read_parquet(out / "signals", columns=["run_id"])["run_id"])
    assert json.loads((out / "manifest.json").read_text())["failed_runs"][0]["run_id"] == 2


def _poison(monkeypatch, which):
    """Make the runs ``which(spec)`` selects give non-finite signals (as a diverging solver
    does); generation records them as failed."""
    import rvfault.datasets.batch as batch
    from rvfault.rig.record import Recording

    real = batch.record_batch

    def poisoned(settings, specs, errors):
        rec = real(settings, specs, errors)
        for i, s in enumerate(specs):
            if which(s):
                for x in rec.signals.values():
                    x[i, 5] = np.nan
        return Recording(rec.signals, rec.fs, rec.t_start_s, rec.solver_fs, rec.rate_error)

    monkeypatch.setattr(batch, "record_batch", poisoned)


@pytest.mark.parametrize("which, n_failed", [(lambda s: s.fault.label == "healthy", 4),
                                             (lambda s: True, 8)])
def test_failed_runs_never_block_the_dataset_and_the_card_lists_them(tmp_path, monkeypatch,
                                                                     which, n_failed):
    # issue 23 item 3: a class (or every run) failing left no manifest: the card writer
    # raised (min() of an empty list), and every --resume repeated it
    _poison(monkeypatch, which)
    out = tmp_path / "d"
    s = generate(tiny(tmp_path), out, progress=False)
    assert len(s.failed) == n_failed and s.n_runs == 8 - n_failed
    m = json.loads((out / "manifest.json").read_text())
    assert len(m["failed_runs"]) == n_failed
    card = (out / "README.md").read_text()
    assert "## Failed runs" in card and f"{n_failed} of the 8 planned runs failed" in card
    for f in m["failed_runs"]:
        assert f"| {f['run_id']} | {f['unit_id']} | {f['label']} |" in card
    assert "non-finite signal values" in card
    # resuming the complete dataset is a no-op that succeeds
    assert generate(tiny(tmp_path), out, resume=True, progress=False).n_new_runs == 0
    if s.n_runs:
        import rvfault
        from rvfault.datasets.describe import describe, format_description

        assert len(rvfault.load(out).runs) == s.n_runs
        assert "## Failed runs" in format_description(describe(out))


def test_the_library_prints_nothing_and_the_cli_renders_progress(tmp_path, monkeypatch,
                                                                 capsys):
    import builtins

    from rvfault.commands.generate import make_reporter

    s = generate(tiny(tmp_path, units=1, batch=4), tmp_path / "quiet", progress=True)
    assert capsys.readouterr() == ("", "")
    real_import = builtins.__import__

    def no_tqdm(name, *a, **k):
        if name == "tqdm":
            raise ImportError(name)
        return real_import(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    s = generate(tiny(tmp_path, units=1, batch=4), tmp_path / "d", progress=make_reporter())
    err = capsys.readouterr().err
    assert "generate: 4/4 runs (100%)" in err and "ETA" in err and "runs/s" in err
    assert "4 runs" in s.text() and "run-s/s" in s.text() and s.bytes > 0


@pytest.mark.slow            # worker processes start (and compile the solver) in each test
def test_dask_local_cluster_gives_the_same_bytes(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    sc = tiny(tmp_path)
    generate(sc, tmp_path / "local", jobs=1, progress=False)
    # one worker process on loopback TCP (inproc transport, processes=False, takes no host)
    with distributed.LocalCluster(n_workers=1, processes=True, threads_per_worker=1,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        generate(sc, tmp_path / "dask", backend="dask", scheduler=cluster.scheduler_address,
                 progress=False)
    assert shard_hashes(tmp_path / "dask") == shard_hashes(tmp_path / "local")


def test_cli_json_summary_and_default_out(tmp_path, monkeypatch, capsys):
    from rvfault.cli import main

    sc = tiny(tmp_path, units=1, batch=4)
    monkeypatch.chdir(tmp_path)
    assert main(["generate", str(sc), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["n_runs"] == 4 and Path(payload["out"]) == Path("datasets") / "tiny"
    assert (tmp_path / "datasets" / "tiny" / "manifest.json").exists()
    assert main(["generate", str(sc), "--scheduler", "tcp://x:1"]) == 2
