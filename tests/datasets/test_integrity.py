"""Fix texts of the integrity checks that a user can follow (issue 23 item 8).

Each test puts a copy of the shared tiny dataset in a state a user meets (a generation running,
an interrupted one, a manifest deleted), reads it the way a user does, and then follows the fix
the message gives: the fix must work (never a ``--resume`` that the live lock or the missing
records refuse).
"""

import json
import shutil

import pytest

import rvfault
from rvfault.cli import main
from rvfault.datasets import schema
from rvfault.datasets._journal import STATE_FILE
from rvfault.datasets._lock import LOCK_FILE, identity
from rvfault.datasets.generation import generate
from rvfault.errors import DatasetError


@pytest.fixture
def ds(tiny_dataset, tmp_path):
    copy = tmp_path / "ds"
    shutil.copytree(tiny_dataset, copy)
    return copy


@pytest.fixture
def scenario_file(tmp_path, tiny_scenario_text):
    p = tmp_path / "tiny.toml"
    p.write_text(tiny_scenario_text, encoding="utf-8")
    return p


def _as_interrupted(ds, keep_batches=2):
    """Turn a complete dataset into the state an interrupted generation leaves: a journal of
    its first ``keep_batches`` batches, their shards, no manifest."""
    m = json.loads((ds / "manifest.json").read_text())
    header = {"journal": 1, "scenario_sha256": m["scenario_sha256"],
              "schema_version": m["schema_version"], "n_batches": m["n_batches"]}
    lines = [json.dumps(header, sort_keys=True)]
    for b in range(keep_batches):
        files = [s for t in schema.TABLES for s in m["shards"][t]
                 if s["path"] == schema.shard_path(t, b)]
        lines.append(json.dumps({"batch": b, "files": files, "failed": []}, sort_keys=True))
    (ds / STATE_FILE).write_text("\n".join(lines) + "\n")
    for t in schema.TABLES:
        for b in range(keep_batches, m["n_batches"]):
            (ds / schema.shard_path(t, b)).unlink()
    (ds / "manifest.json").unlink()


def _hold_lock(ds):
    """A child process that takes the directory's lock as a generator does and keeps it."""
    import subprocess
    import sys

    code = ("import sys, time; from pathlib import Path; "
            "from rvfault.datasets._lock import Lock; "
            "Lock(Path(sys.argv[1])).acquire(); print('held', flush=True); time.sleep(600)")
    proc = subprocess.Popen([sys.executable, "-c", code, str(ds)], stdout=subprocess.PIPE,
                            text=True)
    assert proc.stdout.readline().strip() == "held"
    return proc


def _err(capsys):
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "; fix: " in err
    return err


def test_a_dataset_being_generated_tells_the_reader_to_wait(ds, scenario_file, capsys):
    # before: "finish it with ... --resume", which the live lock refuses
    manifest = (ds / "manifest.json").read_bytes()
    _as_interrupted(ds)
    holder = _hold_lock(ds)                                   # a generator running now
    for argv in (["describe", str(ds)], ["plot", str(ds), "--run", "0"]):
        assert main(argv) == 2
        err = _err(capsys)
        assert "is being generated now" in err and "wait for" in err and "--resume" not in err
    with pytest.raises(DatasetError, match="wait for"):
        rvfault.load(ds)
    # the wall the old fix led into: resume is refused while the generator runs
    assert main(["generate", str(scenario_file), "--out", str(ds), "--resume"]) == 2
    assert "another generator" in capsys.readouterr().err
    # following the fix: the generation finishes (here: its holder ends, then it is resumed)
    holder.kill()
    holder.wait()
    assert generate(scenario_file, ds, resume=True, progress=False).n_runs == 8
    assert (ds / "manifest.json").read_bytes() == manifest
    assert len(rvfault.load(ds).runs) == 8


def test_describe_names_an_interrupted_generation_and_its_fix_works(ds, scenario_file,
                                                                    capsys):
    # before: "no manifest.json: not an rvfault dataset"
    _as_interrupted(ds)
    assert main(["describe", str(ds)]) == 2
    err = _err(capsys)
    assert "did not finish" in err and "not an rvfault dataset" not in err
    assert f"--out {ds} --resume" in err
    assert main(["generate", str(scenario_file), "--out", str(ds), "--resume", "--quiet"]) == 0
    capsys.readouterr()
    assert main(["describe", str(ds), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["n_runs"] == 8


def test_a_deleted_manifest_of_a_complete_dataset_gives_a_fix_that_works(ds, scenario_file,
                                                                         tmp_path, capsys):
    # before: load said --resume, which then refused (no records of the shards' checksums)
    backup = tmp_path / "manifest.json"
    shutil.copy(ds / "manifest.json", backup)
    (ds / "manifest.json").unlink()
    with pytest.raises(DatasetError) as e:
        rvfault.load(ds)
    assert "--resume" not in e.value.fix and "restore manifest.json" in e.value.fix
    assert "NEW_DIR" in e.value.fix
    assert main(["generate", str(scenario_file), "--out", str(ds), "--resume"]) == 2
    capsys.readouterr()
    # following the fix, either way: the manifest restored, or the scenario generated anew
    shutil.copy(backup, ds / "manifest.json")
    assert len(rvfault.load(ds).runs) == 8
    assert generate(scenario_file, tmp_path / "new", progress=False).n_runs == 8


def test_a_stale_lock_does_not_send_the_reader_waiting(ds):
    _as_interrupted(ds)
    (ds / LOCK_FILE).write_text(json.dumps({"pid": 2 ** 22 + 12345, "host": identity()["host"]}))
    with pytest.raises(DatasetError, match="did not finish") as e:
        rvfault.load(ds)
    assert "--resume" in e.value.fix and "wait" not in e.value.fix
