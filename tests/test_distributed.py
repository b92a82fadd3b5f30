"""Features and the benchmark on a dask.distributed cluster (issue 24).

One ``LocalCluster`` of two worker *processes* (loopback TCP, as a real cluster talks) serves
every test of the module; the reference is the loky backend. What could fail: a feature
table or a cross-validation that depends on where it ran, a chunk lost or counted twice when
a worker dies, a dead scheduler address that hangs, a worker that cannot see the dataset
printing a traceback.
"""

import hashlib
import os
import signal
import socket
import time

import pytest

distributed = pytest.importorskip("dask.distributed")

from rvfault.cli import main  # noqa: E402
from rvfault.features.table import featurize  # noqa: E402

#: 0.05 s windows (410 samples): 4 windows per 0.25 s run (2048 samples) of the tiny
#: dataset, 32 rows
WINDOW = "0.05s"


def sha(path) -> str:
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  host="127.0.0.1", dashboard_address=None) as c:
        yield c


@pytest.fixture(scope="module")
def loky_table(tiny_dataset, tmp_path_factory):
    """The tiny dataset's table by the loky backend, in chunks of 1 run (8 chunks); in this
    process (``jobs=1``: the same bytes as loky worker processes, checked by the slow
    ``tests/features/test_table.py::test_table_independent_of_jobs``)."""
    out = tmp_path_factory.mktemp("loky") / "features.parquet"
    featurize(tiny_dataset, out=out, window=WINDOW, chunk_runs=1, jobs=1)
    return out


def test_features_on_a_cluster_equal_loky_byte_for_byte(tiny_dataset, cluster, loky_table,
                                                        tmp_path, capsys):
    out = tmp_path / "dask.parquet"
    assert main(["features", str(tiny_dataset), "--out", str(out), "--window", WINDOW,
                 "--backend", "dask", "--scheduler", cluster.scheduler_address,
                 "--json"]) == 0
    assert sha(out) == sha(loky_table)
    # and in chunks of 3 runs (a chunk spans two shards of 3 runs): the same bytes
    featurize(tiny_dataset, out=tmp_path / "c3.parquet", window=WINDOW, chunk_runs=3,
              backend="dask", scheduler=cluster.scheduler_address)
    assert sha(tmp_path / "c3.parquet") == sha(loky_table)


def test_the_cross_validation_on_a_cluster_equals_loky(cluster):
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent / "learn"))
    from test_benchmark import KNN, make_feature_table

    from rvfault.learn.evaluate import evaluate

    table = make_feature_table(classes=("healthy", "pin_hole", "carrier_hole"), windows=2)
    kw = dict(splits=["run", "unit"], quick=True, seed=3)
    loky = evaluate(table, [KNN], **kw).to_dict()          # jobs=1: see loky_table
    dask = evaluate(table, [KNN], backend="dask", scheduler=cluster.scheduler_address,
                    **kw).to_dict()
    for d in (loky, dask):
        d.pop("timing")                     # wall times: the only numbers allowed to differ
    assert dask == loky
    assert loky["results"][0]["summary"]["accuracy"]["mean"] > 0.5   # it did learn something


@pytest.mark.parametrize("command, kind", [("features", "refused"), ("features", "silent"),
                                           ("benchmark", "refused")])
def test_a_scheduler_that_does_not_answer_is_one_line_within_seconds(tiny_dataset, tmp_path,
                                                                     capsys, kind, command):
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    if kind == "silent":
        s.listen(1)                  # accepts the TCP connection, never says a word
    address = f"tcp://127.0.0.1:{s.getsockname()[1]}"
    try:
        t0 = time.perf_counter()
        code = main([command, str(tiny_dataset), "--backend", "dask", "--scheduler", address,
                     *(["--out", str(tmp_path / "f.parquet")] if command == "features" else
                       ["--report", str(tmp_path / "r")])])
        seconds = time.perf_counter() - t0
    finally:
        s.close()
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "--scheduler" in err, err
    assert seconds < 10, seconds     # refused: at once; silent: the 5 s answer deadline
    assert list(tmp_path.iterdir()) == []


def test_a_worker_that_cannot_see_the_dataset_is_one_line(tiny_dataset, tmp_path, capsys,
                                                          monkeypatch):
    # workers in threads of this process (so the test can blind them): each one checks the
    # dataset path before any chunk is submitted, and the line names the path and a worker
    import rvfault.features.table as T

    monkeypatch.setattr(T, "_sees", lambda path: f"cannot read {path}/manifest.json (No such "
                                                 "file or directory)")
    with distributed.LocalCluster(n_workers=2, processes=False, host="127.0.0.1",
                                  protocol="tcp", dashboard_address=None,
                                  worker_dashboard_address=None) as c:
        out = tmp_path / "f.parquet"
        assert main(["features", str(tiny_dataset), "--out", str(out), "--window", WINDOW,
                     "--backend", "dask", "--scheduler", c.scheduler_address]) == 2
        workers = list(c.scheduler_info["workers"])
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert str(tiny_dataset) in err and "cannot see the dataset" in err
    assert any(w in err for w in workers) and "1 more of 2 workers" in err, err
    assert not out.exists()


def test_dry_run_checks_against_the_cluster_workers(tiny_dataset, cluster, capsys):
    import json

    assert main(["features", str(tiny_dataset), "--window", WINDOW, "--dry-run", "--json",
                 "--backend", "dask", "--scheduler", cluster.scheduler_address]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["windows"] == 32 and d["runs"] == 8 and d["fits"]
    limits = [w["memory_limit"] for w in d["worker_limits"].values()]
    assert len(limits) == 2 and all(v > 0 for v in limits)
    assert {w["threads"] for w in d["worker_limits"].values()} == {1}
    assert d["worker_peak_bytes"] < min(limits)
    assert not (tiny_dataset / "features.parquet").exists()     # nothing computed


def test_a_worker_killed_mid_featurization_is_retried_without_loss(tiny_dataset, cluster,
                                                                   loky_table, tmp_path):
    # after the first chunk, the worker that holds a chunk is killed (SIGKILL: no goodbye);
    # the scheduler gives its chunk to the other worker, the nanny starts a new one, and the
    # table is still every window exactly once, in the same bytes
    client = distributed.Client(cluster.scheduler_address, timeout="10s")
    pids = client.run(os.getpid)
    killed = []

    def kill_a_busy_worker(ev):
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            killed.append(pids[busy[0]])
            os.kill(pids[busy[0]], signal.SIGKILL)

    out = tmp_path / "killed.parquet"
    try:
        featurize(tiny_dataset, out=out, window=WINDOW, chunk_runs=1, backend="dask",
                  scheduler=cluster.scheduler_address, progress=kill_a_busy_worker)
        assert killed, "no worker held a chunk after the first one: nothing was killed"
        with pytest.raises(ProcessLookupError):
            os.kill(killed[0], 0)                    # it is gone
        assert sha(out) == sha(loky_table)
    finally:
        client.close()


#: Ten times the quickstart's 88 runs (20 units per cell instead of 2), on the fast linear
#: model, 0.5 s records and three channels: 880 runs, 54 MB of float32 signal
TEN_QUICKSTARTS = """
name = "ten_quickstarts"
seed = 20240601
model = "paper-linear"
[faults]
classes = ["healthy", "pin_hole", "cycloid_pitch", "cycloid_runout", "carrier_hole",
           "bearing_runout"]
severities = [3.0, 6.0]
[operating]
speeds_rpm = [1000.0, 1500.0]
loads = [0.5, 1.0]
[record]
units_per_cell = 20
duration_s = 0.5
fs_hz = 10240.0
snr_db = 30.0
channels = ["acc_housing_1", "transmission_error", "keyphase_input"]
[generation]
batch_runs = 22
spectrum_max_hz = 2500.0
"""


def _peak_rss() -> int:
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) * 1024 for line in f if line.startswith("VmHWM"))


@pytest.mark.slow            # 880 runs to generate and featurize (about 60 s)
def test_worker_memory_stays_under_the_stated_bound(tmp_path):
    from rvfault.datasets.generation import generate
    from rvfault.features.schema import FEATURE_SETS
    from rvfault.features.table import (FEATURE_WORKER_BASE_BYTES, _plan, parse_window,
                                        worker_peak_bytes)

    sc = tmp_path / "ten.toml"
    sc.write_text(TEN_QUICKSTARTS, encoding="utf-8")
    ds = tmp_path / "ds"
    s = generate(sc, ds, jobs=2, progress=False)
    assert s.n_runs == 880
    plan = _plan(ds, parse_window("0.5s"), None, FEATURE_SETS, verify=False)
    bound = worker_peak_bytes(plan, 32)
    whole = 880 * len(plan.sources) * plan.n_record * 4
    # the test has teeth: a worker holding the whole dataset's records would exceed the bound
    assert FEATURE_WORKER_BASE_BYTES + whole > bound
    import dask

    from rvfault.datasets._workers import TRIM_KEY

    # the workers as rvfault starts them (glibc's own mmap threshold: the larger peak)
    with dask.config.set({TRIM_KEY: None}), \
            distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                     host="127.0.0.1", dashboard_address=None) as c, \
            distributed.Client(c) as client:
        t0 = time.perf_counter()
        info = featurize(ds, window="0.5s", backend="dask", scheduler=c.scheduler_address)
        print(f"featurized in {time.perf_counter() - t0:.1f} s")
        peaks = client.run(_peak_rss)
    print(f"generated in {s.seconds:.1f} s; worker peaks {sorted(peaks.values())} B, bound "
          f"{bound} B")
    assert info.rows == plan.n_rows and info.runs == 880
    assert len(peaks) == 2 and max(peaks.values()) < bound, (peaks, bound)


def test_workers_below_the_chunk_memory_are_refused_before_any_chunk(tiny_dataset, tmp_path,
                                                                     capsys):
    # one worker (a thread here) of 64 MiB and 2 threads: the dry run says no (exit 2), and
    # features stops in one line naming the worker and the figures, computing nothing
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  memory_limit="64MiB", host="127.0.0.1", protocol="tcp",
                                  worker_dashboard_address=None,
                                  dashboard_address=None) as c:
        argv = ["features", str(tiny_dataset), "--window", WINDOW, "--backend", "dask",
                "--scheduler", c.scheduler_address, "--out", str(tmp_path / "f.parquet")]
        assert main(argv + ["--dry-run"]) == 2
        dry = capsys.readouterr().out
        assert "refused: dask worker" in dry and "limit 64 MiB" in dry, dry
        assert main(argv) == 2
        worker = next(iter(c.scheduler_info["workers"]))
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and worker in err and "2 threads" in err, err
    assert "memory limit of 64 MiB" in err and "--memory-limit" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", ["features", "benchmark", "run"])
def test_a_scheduler_without_the_dask_backend_is_one_line(tiny_dataset, capsys, command):
    target = "quickstart" if command == "run" else str(tiny_dataset)
    assert main([command, target, "--scheduler", "tcp://127.0.0.1:8786"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--scheduler" in err and "--backend dask" in err


def _worker_logger_drops(message: str) -> bool:
    """In a worker: whether its ``distributed.worker`` logger drops an ERROR ``message``."""
    import logging

    log = logging.getLogger("distributed.worker")
    rec = log.makeRecord(log.name, logging.ERROR, __file__, 0, message, (), None)
    return not log.filter(rec)


def test_a_local_cluster_closes_without_a_heartbeat_traceback(monkeypatch):
    """dask/distributed#7105: a worker's heartbeat in flight while rvfault closes its own local
    cluster logs a CommClosedError traceback (seen once after the full-size benchmark table).
    The race is rare; what could fail is the quieting: installed on every worker process
    before the client closes, dropping only the heartbeat record, and not while the cluster
    works."""
    from rvfault.datasets import _workers

    heartbeat = "Failed to communicate with scheduler during heartbeat."
    seen = {}
    with _workers.dask_client(2) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        seen["working"] = client.run(_worker_logger_drops, heartbeat)
        real_close = client.close

        def close(*args, **kwargs):
            seen["heartbeat"] = client.run(_worker_logger_drops, heartbeat)
            seen["other"] = client.run(_worker_logger_drops, "Compute Failed")
            return real_close(*args, **kwargs)

        monkeypatch.setattr(client, "close", close)
    assert list(seen["working"].values()) == [False, False]     # a working cluster logs it
    assert list(seen["heartbeat"].values()) == [True, True]     # closing: both workers quiet
    assert list(seen["other"].values()) == [False, False]       # and nothing else is dropped
