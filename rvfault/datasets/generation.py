"""Parallel, deterministic, resumable generation of a Parquet dataset from a scenario.

The scenario is parsed once, in the parent. Each batch (consecutive runs of one speed,
:meth:`Scenario.batch_runs_of`) becomes a :class:`~rvfault.datasets.batch.BatchTask` of plain,
picklable values (the run descriptions, the reducer design, the record settings); a worker
(:func:`rvfault.datasets.batch.run_batch`) draws the units' errors from their seeds, records the
batch on the rig (:func:`rvfault.rig.record.record_batch`), builds the three tables
(:mod:`rvfault.datasets.schema`) and returns their Parquet bytes. Only the parent
writes: it holds the lock (``.lock``), records each batch's checksums in the journal
(``.rvfault-journal.jsonl``, appended and fsynced) and then writes the shards atomically
(:func:`rvfault._io.write_bytes`). ``manifest.json`` is built from those records and written
last; the journal is then removed.

Determinism: the batches, the seeds (by run index, :mod:`rvfault.datasets.scenario`) and the
Parquet options are fixed, and no table holds a time stamp, host or job count, so the same
scenario gives byte-identical shards whatever the number of jobs or the backend.

Reliability
-----------
* Before any work, :func:`rvfault.datasets.resources.estimate` computes the runs, run-seconds,
  bytes on disk and peak memory per worker; :func:`generate` refuses (:class:`ResourceError`)
  work that exceeds the free disk, the available memory or ``MAX_ARRAY_BYTES``.
* ``resume=True`` verifies every shard already there against its record (journal or manifest,
  :mod:`rvfault.datasets._journal`) and the recorded scenario against the one given; a shard
  that does not match is simulated again and must come back with the recorded bytes, else
  generation stops naming it. A file at a shard path that no record lists is never
  overwritten. The old manifest is replaced only by a complete new one (atomic rename).
* The lock (:mod:`rvfault.datasets._lock`) recognises stale locks; shards are committed only
  while this process holds it.
* Workers (:mod:`rvfault.datasets._workers`) ignore Ctrl-C (the parent handles it) and exit
  within a second when their parent is gone; they never write.
* A failed start (refused estimate, full disk, Ctrl-C before the first batch) leaves nothing
  that makes the next attempt fail.
* Library code never prints: progress, notes and failed runs go to the ``progress`` callback.
"""

from __future__ import annotations

import json
import math
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

from .. import _checks
from .._io import TMP_PREFIX, append_line, os_error, sha256_bytes, write_bytes, write_text
from ..errors import DatasetError, ParameterError, ResourceError, RVFaultError
from . import schema
from ._journal import STATE_FILE, DirectoryState, read_journal
from ._lock import LOCK_FILE, Lock
from ._workers import check_backend, execute
from .batch import (BatchTask, RecordSettings, failed_line, release_memory, run_batch,
                    run_seed, simulate_batch, unit_metrics, unit_seed)
from .resources import MAX_ARRAY_BYTES, Estimate, estimate, free_bytes

__all__ = ["generate", "estimate", "simulate_batch", "run_batch", "GenerationSummary",
           "Estimate", "Progress", "RecordSettings", "BatchTask", "STATE_FILE", "LOCK_FILE",
           "MAX_ARRAY_BYTES", "TABLES", "unit_seed", "run_seed", "remaining_runs"]

TABLES = schema.TABLES


# --------------------------------------------------------------------------- values

@dataclass(frozen=True)
class Progress:
    """One progress event of :func:`generate`, for the ``progress`` callback.

    Attributes
    ----------
    done, total : int
        Runs finished (written or failed) and runs to do in this call.
    elapsed_s : float
        Wall time since the work started [s].
    note : str or None
        A message for the user (a capped ``--jobs``, a failed run), else None.
    unit : str
    """

    done: int
    total: int
    elapsed_s: float
    note: str | None = None
    unit: str = "run"

    @property
    def rate(self) -> float:
        """Runs per second [1/s]."""
        return self.done / self.elapsed_s if self.elapsed_s > 0 else 0.0

    @property
    def eta_s(self) -> float:
        """Estimated time to finish [s] (inf before the first batch)."""
        return (self.total - self.done) / self.rate if self.rate > 0 else math.inf


@dataclass
class GenerationSummary:
    """What :func:`generate` did.

    Attributes
    ----------
    out : str
    n_runs : int
        Runs in the dataset (written, this time or before).
    n_new_runs : int
        Runs simulated and written by this call.
    failed : list of dict
        Runs that diverged or gave non-finite values, with their parameters.
    bytes : int
        Size of the shards [B].
    seconds : float
        Wall time [s].
    run_seconds : float
        Simulated record time of the new runs [s].
    peak_rss_bytes : int
        Largest resident set of a worker [B] (0 when unknown).
    resimulated : list of str
        Shards found damaged on resume, simulated again and restored to their recorded bytes.
    notes : list of str
    estimate : dict
        :meth:`Estimate.to_dict` of the work, made before it started.
    """

    out: str
    n_runs: int
    n_new_runs: int
    failed: list = field(default_factory=list)
    bytes: int = 0
    seconds: float = 0.0
    run_seconds: float = 0.0
    peak_rss_bytes: int = 0
    resimulated: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    estimate: dict = field(default_factory=dict)

    @property
    def runs_per_second(self) -> float:
        return self.n_new_runs / self.seconds if self.seconds > 0 else 0.0

    @property
    def run_seconds_per_second(self) -> float:
        return self.run_seconds / self.seconds if self.seconds > 0 else 0.0

    def text(self) -> str:
        extra = (f", {len(self.resimulated)} damaged shards restored" if self.resimulated
                 else "")
        return (f"{self.n_runs} runs in {self.out} ({self.n_new_runs} new, "
                f"{len(self.failed)} failed{extra}), {self.bytes / 1e6:.1f} MB, "
                f"{self.seconds:.1f} s, {self.runs_per_second:.2f} runs/s, "
                f"{self.run_seconds_per_second:.1f} run-s/s, peak worker RSS "
                f"{self.peak_rss_bytes / 2**20:.0f} MiB")

    def failed_lines(self) -> list:
        """One line per failed run, with its parameters and the reason."""
        return [failed_line(f) for f in self.failed]

    def to_dict(self) -> dict:
        return {"out": self.out, "n_runs": self.n_runs, "n_new_runs": self.n_new_runs,
                "failed": self.failed, "bytes": self.bytes, "seconds": self.seconds,
                "runs_per_second": self.runs_per_second,
                "run_seconds_per_second": self.run_seconds_per_second,
                "peak_rss_bytes": self.peak_rss_bytes, "resimulated": self.resimulated,
                "notes": self.notes, "estimate": self.estimate}


# --------------------------------------------------------------------------- generate
def _report(progress, event: Progress):
    if callable(progress):
        progress(event)


def generate(scenario, out=None, jobs: int = 1, backend: str = "loky", scheduler=None,
             resume: bool = False, progress=None) -> GenerationSummary:
    """Generate (or verify and finish, with ``resume``) the dataset of ``scenario`` in ``out``.

    Parameters
    ----------
    scenario : Scenario or path
    out : path, optional
        Dataset directory; default ``datasets/<scenario name>``.
    jobs : int
        Parallel workers (loky processes, or dask workers of a local cluster); capped at the
        usable CPUs, with a note.
    backend : {"loky", "dask"}
    scheduler : str, optional
        Address of a running dask scheduler (``backend="dask"``); default a local cluster.
        Workers must see nothing of ``out``: they return bytes, the parent writes.
    resume : bool
        Verify what is there and finish an interrupted generation of the same scenario.
    progress : callable, optional
        Called with a :class:`Progress` after each batch and for each note (the CLI renders
        it). ``True``/``False`` are accepted and mean no callback.

    Returns
    -------
    GenerationSummary

    Raises
    ------
    ParameterError, ScenarioError
        Bad arguments or scenario.
    ResourceError
        The work would not fit (figures in the message), or the disk filled up.
    DatasetError
        The directory cannot be used (not empty, locked, another scenario, damaged beyond
        repair, permission denied, ...).
    """
    from .scenario import Scenario, load_scenario

    if isinstance(scenario, (str, os.PathLike)):
        scenario = load_scenario(scenario)
    elif not isinstance(scenario, Scenario):
        raise ParameterError("scenario", f"must be a Scenario or the path of a scenario file, "
                             f"got {type(scenario).__name__}",
                             "pass e.g. 'scenarios/quickstart.toml'")
    check_backend(backend, scheduler)
    jobs, note = _checks.check_jobs(jobs, "jobs")
    if not isinstance(resume, bool):
        raise ParameterError("resume", f"must be True or False, got {resume!r}",
                             "pass resume=True to finish an interrupted generation")
    if out is not None and not isinstance(out, (str, os.PathLike)):
        raise ParameterError("out", f"must be a path, got {type(out).__name__}",
                             "pass the dataset directory, e.g. 'datasets/quickstart'")
    notes = [note] if note else []
    out = Path(out) if out is not None else Path("datasets") / scenario.name
    t0 = time.perf_counter()
    for n in notes:
        _report(progress, Progress(0, 0, 0.0, note=n))
    _checks.check_destination(out, what="--out")
    if out.exists() and not out.is_dir():
        raise DatasetError(str(out), "exists and is not a directory", "choose another --out")
    created = []
    if not out.exists():
        anc = out
        while not anc.exists():
            created.append(anc)
            anc = anc.parent
        try:
            out.mkdir(parents=True)
        except OSError as exc:
            raise os_error(out, exc) from None
    existed = {d for d in (*TABLES, schema.FAILED_DIR) if (out / d).exists()}
    lock = Lock(out)
    try:
        lock.acquire()
    except BaseException:
        _remove_created(created)
        raise
    state = None
    try:
        state = DirectoryState(out, scenario, resume)
        summary = _generate(scenario, out, jobs, backend, scheduler, state, lock, progress,
                            notes, t0)
    except BaseException:
        if state is None or not state.records:
            # a failed start: leave nothing that makes the next plain attempt fail
            _forget(out, lock, created, state, existed)
        raise
    finally:
        lock.release()
    return summary


def remaining_runs(scenario, out) -> int:
    """Runs of ``scenario`` that a ``resume`` into ``out`` would still simulate (batches with
    no record; damaged shards, found only by reading them, are not counted). Reads only."""
    out = Path(out)
    if not out.is_dir():
        return scenario.n_runs
    records = DirectoryState(out, scenario, resume=True).records
    if not records:
        return scenario.n_runs
    return sum(len(scenario.batch_runs_of(b)) for b in range(scenario.n_batches)
               if b not in records)


#: Names of the temporary files of this module's atomic writes (``.tmp-<name>-<pid>``).
_OUR_TMP = re.compile(re.escape(TMP_PREFIX) + r"(?:part-\d{5,}\.(?:parquet|json)|manifest\.json|"
                      r"README\.md|\.rvfault-journal\.jsonl)-\d+")


def _remove_created(created):
    for p in created:                                         # deepest first
        try:
            p.rmdir()
        except OSError:
            break


def _forget(out: Path, lock: Lock, created, state, existed=frozenset()):
    """Undo a start that committed no batch: the empty journal, the table directories this call
    created (if still empty), the lock and the directories this call created."""
    j = out / STATE_FILE
    if j.exists() and (state is None or not state.from_manifest):
        try:
            _, recs, _ = read_journal(j)
        except DatasetError:
            recs = {"?": None}
        if not recs:
            j.unlink(missing_ok=True)
    for d in (*TABLES, schema.FAILED_DIR):
        if d in existed:
            continue                                         # not ours to remove
        try:
            (out / d).rmdir()                                # only if empty
        except OSError:
            pass
    lock.release()
    _remove_created(created)


def _generate(scenario, out: Path, jobs, backend, scheduler, state: DirectoryState, lock: Lock,
              progress, notes, t0) -> GenerationSummary:
    settings = RecordSettings.of(scenario)
    n_batches = scenario.n_batches
    bad_paths = state.unrecorded(n_batches)
    if bad_paths:
        raise DatasetError(str(out / bad_paths[0]), f"a file no record lists "
                           f"({len(bad_paths)} such files) is where a shard goes; rvfault "
                           "will not overwrite what it did not write",
                           "move it away (if rvfault wrote it, delete it: it will be "
                           "simulated again) and run again with --resume")
    for d in (out, *(out / t for t in (*TABLES, schema.FAILED_DIR))):
        if d.is_dir():                        # temporary files of a killed writer (ours only)
            for tmp in d.glob(f"{TMP_PREFIX}*"):
                if _OUR_TMP.fullmatch(tmp.name):
                    tmp.unlink(missing_ok=True)
    damaged = {}
    if state.records:
        t_check = time.perf_counter()
        damaged = state.damaged()
        n_files = sum(len(r["files"]) for r in state.records.values())
        n_bytes = sum(f["bytes"] for r in state.records.values() for f in r["files"])
        note = (f"verified {n_files} recorded files ({n_bytes / 1e6:.1f} MB) in "
                f"{time.perf_counter() - t_check:.1f} s: "
                + (f"{sum(map(len, damaged.values()))} missing or damaged, simulated again"
                   if damaged else "all match their records")
                + (f"; {len(state.corrected)} record(s) of manifest.json disagreed with their "
                   f"verified file and were corrected ({', '.join(state.corrected[:3])})"
                   if state.corrected else ""))
        notes.append(note)
        _report(progress, Progress(0, 0, 0.0, note=note))
    records = state.records
    todo_runs = sum(len(scenario.batch_runs_of(b)) for b in damaged) + \
        sum(len(scenario.batch_runs_of(b)) for b in range(n_batches) if b not in records) \
        if records else scenario.n_runs
    est = estimate(scenario, jobs, out, todo_runs=todo_runs,
                   local_workers=not (backend == "dask" and scheduler))
    if not est.fits:
        raise ResourceError(str(scenario.path), "; ".join(est.problems),
                            "generate fewer or shorter runs (or a smaller "
                            "generation.batch_runs), fewer --jobs, or free space; "
                            "rvfault generate --dry-run shows the estimate")
    # the journal: written fresh, or rewritten without a torn last line
    new_batches = len(records) < n_batches
    if new_batches and (state.from_manifest or state.torn or state.header is None):
        header = {"journal": 1, "scenario_sha256": scenario.sha256,
                  "schema_version": schema.SCHEMA_VERSION, "n_batches": n_batches}
        lines = [json.dumps(header, sort_keys=True)] + [
            json.dumps(records[b], sort_keys=True) for b in sorted(records)]
        write_text(state.journal, "\n".join(lines) + "\n")
        state.header = header
        state.from_manifest = False

    def tasks():
        for b in sorted(damaged):
            yield BatchTask(b, tuple(scenario.runs[i] for i in scenario.batch_runs_of(b)),
                            settings, os.getpid())
        for b in range(n_batches):
            if b not in records:
                yield BatchTask(b, tuple(scenario.runs[i] for i in scenario.batch_runs_of(b)),
                                settings, os.getpid())

    results, resimulated = [], []
    done = 0
    t_work = time.perf_counter()
    _report(progress, Progress(0, todo_runs, 0.0))
    try:
        for res in _execute(run_batch, tasks(), jobs, backend, scheduler):
            _commit(out, lock, res, records, damaged, state.journal, resimulated, est,
                    todo_runs - done)
            results.append(res)
            done += res["n_runs"] + len(res["failed"])
            for f in res["failed"]:
                _report(progress, Progress(done, todo_runs, time.perf_counter() - t_work,
                                           note=failed_line(f)))
            _report(progress, Progress(done, todo_runs, time.perf_counter() - t_work))
    except ResourceError as exc:
        if getattr(exc, "errno", None) is not None:            # disk full while writing
            need = int((todo_runs - done) * est.disk_bytes / max(todo_runs, 1))
            saved = sum(all((out / f["path"]).is_file() for f in r["files"])
                        for b, r in records.items() if b not in damaged)
            raise ResourceError(exc.what, f"disk full ({saved} of {n_batches} batches "
                                f"are saved; about {need / 1e9:.3g} GB more are needed, "
                                f"{free_bytes(out) / 1e9:.3g} GB free)",
                                "free disk space, then run the same command with --resume: "
                                "it continues where it stopped") from None
        raise
    finally:
        release_memory()                  # in-process batches (--jobs 1) leave nothing held
    failed = [f for b in sorted(records) for f in records[b].get("failed", [])]
    shards = {t: [] for t in TABLES}
    for b in sorted(records):
        for f in records[b]["files"]:
            t = f["path"].split("/")[0]
            if t in shards:
                shards[t].append(dict(f))
    from .. import __version__

    manifest = schema.build_manifest(
        rvfault_version=__version__, name=scenario.name,
        scenario_file=Path(scenario.path).name, scenario_sha256=scenario.sha256,
        scenario_text=scenario.text, root_seed=scenario.seed, n_runs_planned=scenario.n_runs,
        n_batches=n_batches, channels=scenario.channels, fs_hz=scenario.fs,
        failed_runs=failed, shards=shards, model=scenario.model, reducer=scenario.reducer,
        tolerances=(settings.tolerances.to_dict() if settings.tolerances is not None
                    else None),
        units=unit_metrics(settings, _one_run_per_unit(scenario)))
    card_note = _write_card(scenario, out, manifest, state.manifest)
    if card_note:
        notes.append(card_note)
        _report(progress, Progress(done, todo_runs, time.perf_counter() - t_work, note=card_note))
    if not lock.held():
        raise DatasetError(str(lock.path), "the lock was removed or replaced while generating",
                           "make sure only one generator writes this directory, then run "
                           "again with --resume")
    try:
        write_text(out / schema.MANIFEST_FILE, schema.manifest_text(manifest))
    except ResourceError as exc:
        raise ResourceError(exc.what, "disk full while writing the manifest (every shard is "
                            "saved)", "free a little disk space, then run the same command "
                            "with --resume: it verifies the shards and writes the manifest") \
            from None
    state.journal.unlink(missing_ok=True)
    _check_readable(out)
    return GenerationSummary(
        out=str(out), n_runs=manifest["n_runs"],
        n_new_runs=sum(r["n_runs"] for r in results if r["batch"] not in damaged),
        failed=manifest["failed_runs"],
        bytes=sum(s["bytes"] for t in TABLES for s in manifest["shards"][t]),
        seconds=time.perf_counter() - t0,
        run_seconds=sum(r["run_seconds"] for r in results),
        peak_rss_bytes=max([r["peak_rss"] for r in results] + [0]),
        resimulated=resimulated, notes=notes, estimate=est.to_dict())


def _check_readable(out: Path) -> None:
    """Refuse to report success on a dataset the reader would refuse (issue 23): the
    reader's counts and completeness checks on what was just written (every shard was
    verified or written from its recorded bytes)."""
    from .integrity import check_manifest

    try:
        check_manifest(out)
    except DatasetError as exc:
        raise DatasetError(exc.what, f"{exc.problem} (every shard is verified and "
                           "manifest.json is written, but rvfault.load refuses the dataset)",
                           exc.fix) from None


def _commit(out: Path, lock: Lock, res: dict, records: dict, damaged: dict, journal: Path,
            resimulated: list, est: Estimate, left: int):
    """Record and write one batch's files (parent only, while it holds the lock)."""
    b = res["batch"]
    if not lock.held():
        raise DatasetError(str(lock.path), "the lock was removed or replaced while generating",
                           "make sure only one generator writes this directory, then run "
                           "again with --resume")
    files = [{"path": p, "rows": rows, "bytes": len(data), "sha256": sha256_bytes(data)}
             for p, (data, rows) in sorted(res["files"].items())]
    if b in damaged:
        want = {f["path"]: f for f in records[b]["files"]}
        got = {f["path"]: f for f in files}
        for p, f in want.items():
            if p not in got or got[p]["sha256"] != f["sha256"]:
                raise DatasetError(str(out / p), "damaged (its checksum does not match the "
                                   "record) and simulating it again gives other bytes (the "
                                   "rvfault version or the libraries changed, or the record "
                                   "was edited)", "restore the shard from a backup, or "
                                   "generate the dataset again into another --out")
        # the bytes are those recorded (same SHA-256): their rows and size are authoritative,
        # so a record whose rows or bytes were edited is corrected
        records[b]["files"] = [dict(f, rows=got[f["path"]]["rows"],
                                    bytes=got[f["path"]]["bytes"]) for f in records[b]["files"]]
        for p, (data, _) in sorted(res["files"].items()):
            if p in damaged[b]:
                write_bytes(out / p, data)
                resimulated.append(p)
        return
    for f in files:
        if (out / f["path"]).exists():
            raise DatasetError(str(out / f["path"]), "appeared while generating (no record "
                               "lists it); rvfault will not overwrite it",
                               "move it away and run again with --resume")
    rec = {"batch": b, "files": files, "failed": res["failed"]}
    append_line(journal, json.dumps(rec, sort_keys=True))
    records[b] = rec
    for p, (data, _) in sorted(res["files"].items()):
        write_bytes(out / p, data)


def _one_run_per_unit(scenario):
    """One run description per unit (units repeat at every grid point: the first grid point
    holds them all)."""
    per_point = len(scenario.faults) * scenario.units_per_cell
    return [scenario.runs[i] for i in range(per_point)]


def _card(scenario, manifest: dict) -> str:
    return schema.scenario_card(scenario, manifest)


def _write_card(scenario, out: Path, manifest: dict, previous: dict | None) -> str | None:
    """Write the dataset card, unless a README.md that rvfault did not write is there (then
    keep it and return a note)."""
    path = out / schema.CARD_FILE
    text = _card(scenario, manifest)
    if path.exists():
        try:
            old = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError):
            old = None
        ours = old == text or (previous is not None and old == _card(scenario, previous))
        if not ours and old is not None and _is_described_card(out, old):
            # `rvfault describe --write-card`'s card of the dataset on disk: rvfault's own. Kept
            # while the dataset stays as it was; replaced when this run changed the manifest
            if manifest == previous:
                return None
            ours = True
        if not ours:
            return (f"{path} is not the card rvfault wrote (edited or someone else's): kept; "
                    "the card was not rewritten")
        if old == text:
            return None
    write_text(path, text)
    return None


def _is_described_card(out: Path, text: str) -> bool:
    """Whether ``text`` is a card of :func:`rvfault.datasets.describe.write_card`: one it sealed
    and nobody edited since (``rvfault describe --write-card`` adds what the feature sets
    assume, which this layer cannot recompute), or the card it writes of the dataset as it is
    now (that reads the runs table and a few keyphase records)."""
    from .describe import _is_sealed, card_for

    if _is_sealed(text):          # write_card's seal: its own card, unedited since
        return True
    try:
        return card_for(out) == text
    except (RVFaultError, OSError, ValueError):
        return False


#: The executor (a module attribute, so that tests can run the tasks inline).
_execute = execute
