"""Fault injection for ``rvfault generate`` (issue 9 items 1-5 and 7, generation side).

Every test injects one fault or bad input and checks what happens now and that nothing is lost:
damaged shards (bit flip, truncation), edited or broken manifests, a SIGKILLed parent (no
orphan writes), a full disk (injected ENOSPC), permission denied (injected: the tests run as
root, for whom chmod does not deny anything), kernel file systems, a file in the way, non-UTF-8
scenarios, bad dask addresses, Ctrl-C at start-up, stale and foreign locks, resources beyond
the machine, bad argument types.
"""

import errno
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rvfault.datasets import _lock, resources
from rvfault.datasets import generation as gen
from rvfault.datasets import schema
from rvfault.datasets.generation import LOCK_FILE, STATE_FILE, generate
from rvfault.errors import DatasetError, ParameterError, ResourceError

ROOT = Path(__file__).resolve().parents[1]

SCENARIO = """
name = "fi"
seed = 5
model = "paper-linear"
[faults]
classes = ["healthy", "pin_hole"]
severities = [4.0]
[operating]
speeds_rpm = [1515.0]
loads = [1.0]
[record]
units_per_cell = {units}
duration_s = {duration}
fs_hz = 8192.0
snr_db = 30.0
channels = ["acc_housing_1", "transmission_error", "keyphase_output"]
[generation]
batch_runs = {batch}
spectrum_max_hz = 1000.0
"""


def scenario(tmp_path, units=2, batch=1, duration=0.1, name="fi.toml"):
    p = tmp_path / name
    p.write_text(SCENARIO.format(units=units, batch=batch, duration=duration),
                 encoding="utf-8")
    return p


def tree(out: Path) -> dict:
    """Every file under ``out`` with its bytes."""
    return {p.relative_to(out).as_posix(): p.read_bytes() for p in sorted(out.rglob("*"))
            if p.is_file()}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """A complete dataset of 4 one-run batches, and its scenario (read only)."""
    d = tmp_path_factory.mktemp("fi_ref")
    sc = scenario(d)
    out = d / "ref"
    generate(sc, out)
    return sc, out


def copy_of(reference, tmp_path) -> Path:
    import shutil

    out = tmp_path / "ds"
    shutil.copytree(reference[1], out)
    return out


def cli(*args) -> tuple:
    from rvfault.cli import main

    return main([str(a) for a in args])


# --------------------------------------------------------------------------- item 1: resume

@pytest.mark.parametrize("damage", ["bit flip", "truncation", "deletion"])
def test_resume_restores_a_damaged_shard_to_its_recorded_bytes(reference, tmp_path, damage):
    sc, ref = reference
    out = copy_of(reference, tmp_path)
    shard = out / schema.shard_path("signals", 1)
    data = bytearray(shard.read_bytes())
    if damage == "bit flip":
        data[len(data) // 2] ^= 0x10
        shard.write_bytes(bytes(data))
    elif damage == "truncation":
        shard.write_bytes(bytes(data[: len(data) // 3]))
    else:
        shard.unlink()
    manifest_before = (out / "manifest.json").read_bytes()
    s = generate(sc, out, resume=True)
    assert s.resimulated == [schema.shard_path("signals", 1)] and s.n_new_runs == 0
    assert any("1 missing or damaged" in n for n in s.notes)
    # deterministic generation: every byte is back, the manifest is the same file content
    assert tree(out) == tree(ref)
    assert (out / "manifest.json").read_bytes() == manifest_before
    import rvfault

    assert rvfault.load(out).signals.shape[0] == 4


def test_a_record_that_regeneration_cannot_match_stops_resume_and_keeps_everything(
        reference, tmp_path):
    sc, _ = reference
    out = copy_of(reference, tmp_path)
    m = json.loads((out / "manifest.json").read_text())
    m["shards"]["runs"][2]["sha256"] = "0" * 64                    # an edited record
    (out / "manifest.json").write_text(json.dumps(m, indent=1, sort_keys=True) + "\n")
    before = tree(out)
    with pytest.raises(DatasetError, match=r"runs/part-00002\.parquet.*other bytes"):
        generate(sc, out, resume=True)
    assert tree(out) == before                     # nothing deleted, nothing rewritten


def test_a_shard_no_record_lists_is_never_overwritten(reference, tmp_path):
    sc, _ = reference
    out = copy_of(reference, tmp_path)
    m = json.loads((out / "manifest.json").read_text())
    for t in schema.TABLES:                          # drop the last batch from the manifest
        m["shards"][t] = m["shards"][t][:-1]
    (out / "manifest.json").write_text(json.dumps(m, indent=1, sort_keys=True) + "\n")
    before = tree(out)
    with pytest.raises(DatasetError, match=r"part-00003.*no record lists"):
        generate(sc, out, resume=True)
    assert tree(out) == before


def test_an_unreadable_manifest_is_never_replaced_by_a_guess(reference, tmp_path):
    sc, _ = reference
    out = copy_of(reference, tmp_path)
    text = (out / "manifest.json").read_text()
    (out / "manifest.json").write_text(text[: len(text) // 2])
    before = tree(out)
    with pytest.raises(DatasetError, match="unreadable") as err:
        generate(sc, out, resume=True)
    assert "restore manifest.json" in err.value.fix
    assert tree(out) == before


def test_a_directory_without_records_gives_a_fix_that_works(tmp_path):
    sc = scenario(tmp_path)
    out = tmp_path / "d"
    (out / "runs").mkdir(parents=True)
    (out / "runs" / "part-00000.parquet").write_bytes(b"not mine")
    with pytest.raises(DatasetError) as err:
        generate(sc, out, resume=True)
    assert "resume cannot verify" in err.value.problem and "--resume" not in err.value.fix
    (out / "runs" / "part-00000.parquet").rename(out / "runs" / "mine.bin")
    with pytest.raises(DatasetError) as err:
        generate(sc, out, resume=True)
    assert "nothing to resume" in err.value.problem and "without --resume" in err.value.fix
    (out / "runs" / "mine.bin").rename(out / "runs" / "part-00000.parquet")
    with pytest.raises(DatasetError, match="not empty") as err:
        generate(sc, out)
    assert "--resume" not in err.value.fix.split("(")[0]         # resume cannot help here
    assert (out / "runs" / "part-00000.parquet").read_bytes() == b"not mine"


def test_resume_refuses_another_scenario(reference, tmp_path):
    out = copy_of(reference, tmp_path)
    other = scenario(tmp_path, units=3, name="other.toml")
    before = tree(out)
    with pytest.raises(DatasetError, match="another scenario"):
        generate(other, out, resume=True)
    assert tree(out) == before


def test_a_torn_journal_line_is_dropped_and_that_batch_redone(reference, tmp_path):
    sc, ref = reference
    out = tmp_path / "ds"
    real = gen._commit
    calls = {"n": 0}

    def crash_after_two(*a, **k):
        if calls["n"] == 2:
            raise KeyboardInterrupt
        calls["n"] += 1
        return real(*a, **k)

    gen._commit, saved = crash_after_two, gen._commit
    try:
        with pytest.raises(KeyboardInterrupt):
            generate(sc, out)
    finally:
        gen._commit = saved
    with open(out / STATE_FILE, "a", encoding="utf-8") as f:
        f.write('{"batch": 2, "files": [')                     # a crash mid-append
    s = generate(sc, out, resume=True)
    assert s.n_new_runs == 2 and tree(out) == tree(ref)


# --------------------------------------------------------------------------- item 2: user files

def test_files_the_user_added_survive_a_resume(reference, tmp_path):
    sc, ref = reference
    out = copy_of(reference, tmp_path)
    (out / "notes.txt").write_text("mine")
    (out / "runs" / "README.txt").write_text("also mine")
    (out / "signals" / schema.shard_path("signals", 0).split("/")[1]).unlink()
    # a file in a table directory makes the reader (and pandas on runs/) refuse the dataset:
    # resume restores every shard, keeps the file, and says so instead of reporting success
    with pytest.raises(DatasetError, match=r"runs/README\.txt.*rvfault\.load refuses") as e:
        generate(sc, out, resume=True)
    assert "move them out" in e.value.fix
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "runs" / "README.txt").read_text() == "also mine"
    got = tree(out)
    assert {k: v for k, v in got.items() if k not in ("notes.txt", "runs/README.txt")} == tree(ref)
    # the fix, followed: the file moved out, the dataset loads and resume succeeds
    (out / "runs" / "README.txt").rename(tmp_path / "README.txt")
    import rvfault

    assert len(rvfault.load(out).runs) == 4
    assert generate(sc, out, resume=True).n_new_runs == 0


# --------------------------------------------------------------------------- issue 23 item 6

@pytest.mark.parametrize("key", ["rows", "bytes"])
def test_resume_corrects_an_edited_shard_record_so_that_load_accepts(reference, tmp_path, key):
    # before: resume printed "1005 runs" or "1 damaged shards restored", exit 0, and load
    # kept refusing the manifest it had left as it was
    import rvfault

    sc, ref = reference
    out = copy_of(reference, tmp_path)
    m = json.loads((out / "manifest.json").read_text())
    m["shards"]["runs"][1][key] += 1000
    if key == "rows":
        m["n_runs"] += 1000
    (out / "manifest.json").write_text(json.dumps(m, indent=1, sort_keys=True) + "\n")
    with pytest.raises(DatasetError):
        rvfault.load(out)
    s = generate(sc, out, resume=True)
    assert s.n_runs == 4
    assert tree(out) == tree(ref)                      # the manifest as generated, byte for byte
    assert rvfault.load(out).signals.shape[0] == 4
    if key == "rows":
        assert any("corrected (runs/part-00001.parquet: rows 1001 -> 1)" in n for n in s.notes)


def test_resume_with_a_stray_file_in_a_table_directory_exits_2(reference, tmp_path, capsys):
    sc, _ = reference
    out = copy_of(reference, tmp_path)
    (out / "signals" / "extra.parquet").write_bytes(b"not mine")
    assert cli("generate", sc, "--out", out, "--resume") == 2
    err = capsys.readouterr().err
    last = err.splitlines()[-1]                         # after the progress notes
    assert last.startswith("rvfault generate: error: ") and "move them out" in last
    assert "signals/extra.parquet" in last and "rvfault.load refuses" in last
    assert (out / "signals" / "extra.parquet").read_bytes() == b"not mine"


@pytest.mark.parametrize("edit", [{"signals": {"a": 1}}, {"signals": "x"}, {"runs": [3]}])
def test_resume_on_a_manifest_of_the_wrong_shape_is_one_line(reference, tmp_path, capsys, edit):
    # a non-list shards.signals gave a TypeError traceback
    sc, _ = reference
    out = copy_of(reference, tmp_path)
    m = json.loads((out / "manifest.json").read_text())
    m["shards"].update(edit)
    (out / "manifest.json").write_text(json.dumps(m))
    before = tree(out)
    assert cli("generate", sc, "--out", out, "--resume") == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "manifest.json: shards." in err
    assert tree(out) == before


# --------------------------------------------------------------------------- item 3: resources

def test_dry_run_prints_the_estimate_and_it_matches_the_result(reference, tmp_path, capsys):
    sc, ref = reference
    assert cli("generate", sc, "--out", tmp_path / "x", "--dry-run", "--json") == 0
    est = json.loads(capsys.readouterr().out)
    assert not (tmp_path / "x").exists()                          # no work, no directory
    assert est["n_runs"] == 4 and est["fits"] and est["run_seconds"] == pytest.approx(0.4)
    actual = sum(s["bytes"] for t in schema.TABLES
                 for s in json.loads((ref / "manifest.json").read_text())["shards"][t])
    # the disk estimate counts float32 samples and a small per-run overhead; for these short
    # records the Parquet metadata of each shard (~10 kB) dominates, so it may fall short
    # by up to that much per shard, never by an order of magnitude
    assert 0.2 * actual < est["disk_bytes"] < 3 * actual
    assert cli("generate", sc, "--out", tmp_path / "x", "--dry-run") == 0
    assert "run-seconds" in capsys.readouterr().out


def test_a_huge_scenario_is_refused_at_once_with_the_figures(tmp_path, capsys):
    text = SCENARIO.format(units=100000, batch=16, duration=600.0).replace(
        "speeds_rpm = [1515.0]", "speeds_rpm = [" + ", ".join(
            str(1000.0 + 50 * k) for k in range(30)) + "]").replace(
        "loads = [1.0]", "loads = [" + ", ".join(str(0.1 * k) for k in range(1, 31)) + "]")
    sc = tmp_path / "huge.toml"
    sc.write_text(text, encoding="utf-8")
    t0 = time.perf_counter()
    code = cli("generate", sc, "--out", tmp_path / "huge")
    seconds = time.perf_counter() - t0
    err = capsys.readouterr().err
    assert code == 2 and seconds < 20, seconds
    assert len(err.strip().splitlines()) == 1 and "GB" in err and "--dry-run" in err
    assert not (tmp_path / "huge").exists()
    # 30 speeds x 30 loads x 2 faults x 1e5 units = 1.8e8 runs, never expanded
    from rvfault.datasets.scenario import load_scenario

    assert load_scenario(sc).n_runs == 180_000_000


def test_a_batch_above_the_array_limit_is_refused_and_leaves_nothing(tmp_path, monkeypatch,
                                                                     capsys):
    sc = scenario(tmp_path)
    monkeypatch.setattr(resources, "MAX_ARRAY_BYTES", 1000)
    assert cli("generate", sc, "--out", tmp_path / "d") == 2
    err = capsys.readouterr().err
    assert "limit" in err and "Traceback" not in err
    assert not (tmp_path / "d").exists()
    monkeypatch.undo()
    assert cli("generate", sc, "--out", tmp_path / "d", "--quiet") == 0   # next attempt works


def test_jobs_above_the_cpu_count_are_capped_with_a_note(tmp_path, monkeypatch):
    from rvfault._checks import usable_cpus

    seen = []

    def inline(fn, tasks, jobs, backend, scheduler):       # no process start-up in this test
        seen.append(jobs)
        for t in tasks:
            yield fn(t)

    monkeypatch.setattr(gen, "_execute", inline)
    notes = []
    s = generate(scenario(tmp_path), tmp_path / "d", jobs=1000,
                 progress=lambda ev: ev.note and notes.append(ev.note))
    assert s.n_runs == 4 and seen == [usable_cpus()]
    assert any("capped" in n for n in notes) and s.notes == notes


# --------------------------------------------------------------------------- item 4: orphans, locks

def _children(pid: int) -> list:
    kids = []
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                stat = (p / "stat").read_text()
            except OSError:
                continue
            if int(stat.rpartition(")")[2].split()[1]) == pid:
                kids.append(int(p.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rpartition(")")[2].split()[0] != "Z"


@pytest.mark.slow
def test_sigkill_of_the_parent_stops_the_workers_and_nothing_more_is_written(reference,
                                                                             tmp_path):
    sc = scenario(tmp_path, units=12, batch=1, duration=0.25)
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "rvfault", "generate", str(sc), "--out", str(out), "--quiet",
           "--jobs", "2"]
    proc = subprocess.Popen(cmd, env={**os.environ, "PYTHONPATH": str(ROOT)},
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 90
    while time.time() < deadline and proc.poll() is None:
        if (out / "runs").exists() and len(list((out / "runs").glob("part-*"))) >= 2:
            break
        time.sleep(0.02)
    assert proc.poll() is None, "finished before it could be killed"
    workers = _children(proc.pid)
    assert workers, "no worker processes"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    after_kill = tree(out)
    t0 = time.perf_counter()
    while [w for w in workers if _alive(w)] and time.perf_counter() - t0 < 5.0:
        time.sleep(0.05)
    # the watchdog checks every 0.5 s; a worker inside a BLAS call exits when it returns
    assert [w for w in workers if _alive(w)] == [], "orphan workers still run after 5 s"
    time.sleep(1.0)
    assert tree(out) == after_kill, "something was written after the parent died"
    s = generate(sc, out, resume=True)                  # the stale lock is recognised
    assert s.n_runs == 24


def test_a_stale_lock_is_recognised_by_pid_start_time_and_boot_id(tmp_path):
    sc = scenario(tmp_path)
    me = _lock.identity()
    for stale in ({**me, "pid": 2**22 + 12345},                      # dead pid
                  {**me, "start_time": "1"},                         # pid reused
                  {**me, "pid": os.getppid(), "boot_id": "another-boot"}):  # before a reboot
        out = tmp_path / f"d{len(list(tmp_path.iterdir()))}"
        out.mkdir()
        (out / LOCK_FILE).write_text(json.dumps(stale))
        assert generate(sc, out).n_runs == 4
        assert not (out / LOCK_FILE).exists()


def test_a_live_or_foreign_lock_is_refused_naming_the_file(tmp_path):
    sc = scenario(tmp_path)
    out = tmp_path / "d"
    out.mkdir()
    parent = _lock.identity() | {"pid": os.getppid(), "start_time": _lock.start_time(os.getppid())}
    (out / LOCK_FILE).write_text(json.dumps(parent))
    with pytest.raises(DatasetError, match="another generator") as err:
        generate(sc, out)
    assert str(out / LOCK_FILE) in str(err.value)
    (out / LOCK_FILE).write_text(json.dumps({**parent, "host": "elsewhere"}))
    with pytest.raises(DatasetError, match="on host elsewhere") as err:
        generate(sc, out)
    assert f"delete {out / LOCK_FILE}" in err.value.fix
    assert sorted(p.name for p in out.iterdir()) == [LOCK_FILE]     # nothing else created


def test_a_read_only_file_system_is_named_as_such(tmp_path, monkeypatch, capsys):
    # issue 23 item 8: a read-only mount was reported as "fix its permissions"
    sc = scenario(tmp_path)
    real = os.statvfs

    class _RO:
        def __init__(self, st):
            self._st = st
            self.f_flag = st.f_flag | os.ST_RDONLY

        def __getattr__(self, name):
            return getattr(self._st, name)

    monkeypatch.setattr(os, "statvfs", lambda p: _RO(real(p)))
    monkeypatch.setattr(os, "access", lambda p, mode: False)  # what a read-only mount answers
    out = tmp_path / "ro" / "d"
    assert cli("generate", sc, "--out", out) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "read-only file system" in err
    assert "permissions" not in err and "writable file system" in err
    assert not out.exists()


def test_only_the_lock_holder_commits(tmp_path, monkeypatch):
    sc = scenario(tmp_path)
    out = tmp_path / "d"
    real = gen._commit

    def steal_lock(out_, lock, *a, **k):
        (out_ / LOCK_FILE).unlink()                       # someone removes the lock file
        return real(out_, lock, *a, **k)

    monkeypatch.setattr(gen, "_commit", steal_lock)
    with pytest.raises(DatasetError, match="lock was removed"):
        generate(sc, out)
    assert not (out / "runs").exists() or not list((out / "runs").iterdir())


# --------------------------------------------------------------------------- item 5: the OS

def test_disk_full_is_one_line_and_resume_continues(reference, tmp_path, monkeypatch, capsys):
    sc, ref = reference
    out = tmp_path / "full"
    import pathlib

    real = pathlib.Path.write_bytes
    state = {"n": 0}

    def enospc(self, data):
        state["n"] += 1
        if state["n"] > 4:                   # batch 0 (3 shards) and a journal rewrite fit
            raise OSError(errno.ENOSPC, "No space left on device", str(self))
        return real(self, data)

    monkeypatch.setattr(pathlib.Path, "write_bytes", enospc)
    assert cli("generate", sc, "--out", out, "--quiet") == 2
    err = capsys.readouterr().err.strip()
    monkeypatch.undo()
    assert len(err.splitlines()) == 1 and "disk full" in err and "GB more are needed" in err
    assert "--resume" in err
    assert not list(out.rglob(".tmp-*"))                 # no partial file left
    s = generate(sc, out, resume=True)
    assert s.n_runs == 4 and tree(out) == tree(ref)


def test_permission_denied_is_one_line(tmp_path, monkeypatch, capsys):
    # tests run as root, for whom chmod 000 denies nothing: inject EACCES at the mkdir
    import pathlib

    def denied(self, *a, **k):
        raise PermissionError(errno.EACCES, "Permission denied", str(self))

    monkeypatch.setattr(pathlib.Path, "mkdir", denied)
    assert cli("generate", scenario(tmp_path), "--out", tmp_path / "a" / "b", "--quiet") == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "permission denied" in err


@pytest.mark.parametrize("where", ["proc", "file"])
def test_out_under_proc_or_under_a_file_is_one_line(tmp_path, capsys, where):
    sc = scenario(tmp_path)
    if where == "proc":
        out = "/proc/rvfault-test"
    else:
        (tmp_path / "plain").write_text("x")
        out = tmp_path / "plain" / "d"
    assert cli("generate", sc, "--out", out, "--quiet") == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and ("kernel file system" in err or "regular file" in err)
    assert (tmp_path / "plain").read_text() == "x" if where == "file" else True


def test_a_non_utf8_scenario_is_one_line(tmp_path, capsys):
    p = tmp_path / "latin1.toml"
    p.write_bytes(scenario(tmp_path).read_bytes().replace(b'"fi"', b'"f\xe9"'))
    assert cli("generate", p, "--out", tmp_path / "d") == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "not UTF-8" in err and "line 2" in err


@pytest.mark.parametrize("address", ["tcp://no such host", "tcp://127.0.0.1:PORT"])
def test_a_bad_dask_scheduler_fails_fast(tmp_path, capsys, address):
    if "PORT" in address:
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        address = address.replace("PORT", str(s.getsockname()[1]))     # bound, not listening
        s.close()
    t0 = time.perf_counter()
    code = cli("generate", scenario(tmp_path), "--out", tmp_path / "d", "--backend", "dask",
               "--scheduler", address)
    assert code == 2 and time.perf_counter() - t0 < 10
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--scheduler" in err
    assert not (tmp_path / "d").exists()


@pytest.mark.slow
def test_ctrl_c_at_start_up_prints_no_traceback_and_leaves_no_state(tmp_path):
    sc = scenario(tmp_path, units=12, duration=0.25)
    out = tmp_path / "d"
    cmd = [sys.executable, "-m", "rvfault", "generate", str(sc), "--out", str(out), "--quiet",
           "--jobs", "2"]
    proc = subprocess.Popen(cmd, env={**os.environ, "PYTHONPATH": str(ROOT)},
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True)
    deadline = time.time() + 30
    while time.time() < deadline and not (out / LOCK_FILE).exists():
        time.sleep(0.005)
    time.sleep(0.05)                                     # the workers are starting
    os.killpg(proc.pid, signal.SIGINT)                   # what a terminal's Ctrl-C does
    _, err = proc.communicate(timeout=60)
    err = err.decode()
    assert proc.returncode in (130, 0), err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    if proc.returncode == 130 and not (out / STATE_FILE).exists():
        assert not out.exists() or not any(out.iterdir())  # a failed start leaves nothing
    # the next plain attempt works (or, if batches were kept or it finished, --resume does)
    args = ["generate", sc, "--out", out, "--quiet"]
    if (out / STATE_FILE).exists() or (out / "manifest.json").exists():
        args.append("--resume")
    assert cli(*args) == 0


# --------------------------------------------------------------------------- bad types

@pytest.mark.parametrize("kwargs, match", [
    (dict(scenario=123), "scenario"),
    (dict(jobs="2"), "jobs"),
    (dict(jobs=0), "jobs"),
    (dict(jobs=True), "jobs"),
    (dict(out=5), "out"),
    (dict(resume="yes"), "resume"),
    (dict(backend="threads"), "backend"),
    (dict(scheduler="tcp://127.0.0.1:1"), "scheduler"),
])
def test_bad_argument_types_raise_rvfault_errors(tmp_path, kwargs, match):
    args = {"scenario": scenario(tmp_path), "out": tmp_path / "d", **kwargs}
    with pytest.raises(ParameterError) as err:
        generate(**args)
    assert err.value.what == match and err.value.fix
    assert not (tmp_path / "d").exists()


def test_resource_error_is_exit_2_with_the_figures(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(resources, "available_memory", lambda: 10 * 2**20)
    assert cli("generate", scenario(tmp_path), "--out", tmp_path / "d") == 2
    err = capsys.readouterr().err
    assert "GB of memory" in err and "available" in err
    with pytest.raises(ResourceError):
        generate(scenario(tmp_path), tmp_path / "d")


def test_an_edited_dataset_card_is_kept_on_resume(reference, tmp_path):
    sc, ref = reference
    out = copy_of(reference, tmp_path)
    (out / "README.md").write_text("# my notes on this dataset\n")
    (out / schema.shard_path("runs", 0)).unlink()
    s = generate(sc, out, resume=True)
    assert (out / "README.md").read_text() == "# my notes on this dataset\n"
    assert any("README.md" in n and "kept" in n for n in s.notes)
    (out / "README.md").unlink()                    # a missing card is written again
    generate(sc, out, resume=True)
    assert (out / "README.md").read_bytes() == (ref / "README.md").read_bytes()


def test_a_held_lock_stops_a_second_generator_at_once(tmp_path):
    # flock conflicts between two opens even in one process: this is a second generator
    sc = scenario(tmp_path)
    out = tmp_path / "d"
    out.mkdir()
    holder = _lock.Lock(out)
    holder.acquire()
    try:
        with pytest.raises(DatasetError, match=f"another generator \\(pid {os.getpid()}\\)"):
            generate(sc, out)
        assert sorted(p.name for p in out.iterdir()) == [LOCK_FILE]
    finally:
        holder.release()
    assert generate(sc, out).n_runs == 4 and not (out / LOCK_FILE).exists()


def test_disk_full_at_the_manifest_keeps_every_shard_and_resume_finishes(reference, tmp_path,
                                                                          monkeypatch, capsys):
    sc, ref = reference
    out = tmp_path / "d"
    import rvfault._io as io

    real = io.write_text

    def full_at_manifest(path, text):
        if Path(path).name == "manifest.json":
            raise io.os_error(path, OSError(errno.ENOSPC, "No space left on device"))
        return real(path, text)

    monkeypatch.setattr(gen, "write_text", full_at_manifest)
    assert cli("generate", sc, "--out", out, "--quiet") == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "every shard is saved" in err and "--resume" in err
    monkeypatch.undo()
    s = generate(sc, out, resume=True)
    assert s.n_new_runs == 0 and tree(out) == tree(ref)


def test_shards_without_any_record_are_named_and_left_alone(reference, tmp_path):
    sc, _ = reference
    out = copy_of(reference, tmp_path)
    (out / "manifest.json").unlink()                        # the user deleted the manifest
    before = tree(out)
    with pytest.raises(DatasetError) as err:
        generate(sc, out, resume=True)
    assert "checksums are lost" in err.value.problem
    assert "restore manifest.json" in err.value.fix and "--resume" not in err.value.fix
    assert tree(out) == before


def test_a_refused_start_removes_nothing_the_user_made(tmp_path):
    sc = scenario(tmp_path)
    out = tmp_path / "d"
    (out / "runs").mkdir(parents=True)                      # the user's (empty) directories
    (out / "spectra").mkdir()
    (out / "todo.txt").write_text("x")
    with pytest.raises(DatasetError, match="not empty"):
        generate(sc, out)
    assert sorted(p.name for p in out.iterdir()) == ["runs", "spectra", "todo.txt"]


def test_only_our_temporary_files_are_cleaned_up(reference, tmp_path):
    sc, ref = reference
    out = copy_of(reference, tmp_path)
    (out / "signals" / ".tmp-part-00001.parquet-4242").write_bytes(b"half a shard")
    (out / ".tmp-my-notes").write_text("the user's")
    generate(sc, out, resume=True)
    assert not (out / "signals" / ".tmp-part-00001.parquet-4242").exists()
    assert (out / ".tmp-my-notes").read_text() == "the user's"


def test_dry_run_with_resume_counts_only_the_runs_left(reference, tmp_path, capsys):
    sc, _ = reference
    out = copy_of(reference, tmp_path)
    m = json.loads((out / "manifest.json").read_text())
    for t in schema.TABLES:                        # as if the last batch had never been done
        (out / m["shards"][t][-1]["path"]).unlink()
        m["shards"][t] = m["shards"][t][:-1]
    (out / "manifest.json").write_text(json.dumps(m, indent=1, sort_keys=True) + "\n")
    assert cli("generate", sc, "--out", out, "--resume", "--dry-run", "--json") == 0
    est = json.loads(capsys.readouterr().out)
    assert est["todo_runs"] == 1 and est["n_runs"] == 4
