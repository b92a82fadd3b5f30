"""Integrity of a dataset directory: its manifest, the shard checksums, the counts, completeness.

The checks :mod:`rvfault.datasets.reader` makes before it returns a value (its module docstring
lists them): :func:`read_manifest` (structure), :func:`verify` (sizes and SHA-256 of the shards)
and :func:`check_manifest` (rows and counts as recorded, runs planned vs present, an
:class:`Inventory` of what the dataset holds). They read Parquet footers and small columns only,
never a signal. Every problem is a :class:`~rvfault.errors.DatasetError` whose ``what`` names the
shard or the manifest key.

Examples
--------
A sketch (a dataset must exist)::

    from rvfault.datasets.integrity import check_manifest
    inv = check_manifest("datasets/quickstart", partial=True)
    inv.complete, inv.missing_runs, inv.unlisted_shards
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import DatasetError, ParameterError, RVFaultError
from .schema import FORMAT, MANIFEST_FILE, MANIFEST_KEYS, SCHEMA_VERSION, TABLES, shard_path

__all__ = ["read_manifest", "verify", "check_manifest", "Inventory"]

#: Fix of every error that means the files on disk no longer are what the generator wrote.
_FIX_REGENERATE = ("restore the dataset from a copy, or regenerate it: rvfault generate "
                   "SCENARIO --out NEW_DIR (the scenario text is in manifest.json)")


# --------------------------------------------------------------------------- paths

def _root(path) -> Path:
    """The dataset directory of a ``path`` argument (ParameterError / DatasetError)."""
    if isinstance(path, bool) or not isinstance(path, (str, os.PathLike)):
        raise ParameterError("path", f"must be a dataset directory (str or os.PathLike), got "
                             f"{path!r}", "pass the directory written by rvfault generate, "
                             "e.g. rvfault.load('datasets/quickstart')")
    root = Path(path)
    if not root.exists():
        raise DatasetError(str(root), "does not exist",
                           "give the directory written by rvfault generate (it holds "
                           f"{MANIFEST_FILE})")
    if not root.is_dir():
        raise DatasetError(str(root), "is not a directory",
                           f"give the dataset directory, not a file in it (it holds "
                           f"{MANIFEST_FILE})")
    return root


# --------------------------------------------------------------------------- manifest

def _shard_fix(root: Path) -> str:
    """Fix of a damaged shard: generation is deterministic, so resume re-creates its bytes
    (unless a generator is writing the directory now: then waiting is the fix)."""
    return _wait_fix(root, "restore it from a copy, or re-create it with rvfault generate "
                     f"SCENARIO --out {root} --resume (scenario text in manifest.json; "
                     "generation is deterministic, so the shard comes back with its recorded "
                     "checksum)")


def _manifest_error(p: Path, key: str, problem: str) -> DatasetError:
    return DatasetError(f"{p}: {key}", problem, _FIX_REGENERATE)


def read_manifest(path) -> dict:
    """The manifest of a dataset directory, its structure checked.

    Raises
    ------
    DatasetError
        Missing (with the fix that applies: finish an interrupted generation, or give a dataset
        directory), unreadable, of another format or schema version, or a key missing or of the
        wrong type.
    """
    root = _root(path)
    p = root / MANIFEST_FILE
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise _no_manifest(root, p) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DatasetError(str(p), f"unreadable ({exc})", _FIX_REGENERATE) from None
    try:
        m = json.loads(text)
    except ValueError as exc:
        raise DatasetError(str(p), f"not valid JSON ({exc})", _FIX_REGENERATE) from None
    _check_structure(p, m)
    return m


def _live_generator(root: Path):
    """The pid of a generator that holds the directory's lock and still runs (None if none:
    no lock, or the lock of a process that is gone)."""
    from ._lock import Lock, lock_owner_alive

    lock = Lock(root)
    if not lock.path.exists():
        return None
    info = lock.read()
    return info.get("pid", "?") if info and lock_owner_alive(info) is not False else None


def _wait_fix(root: Path, fix: str) -> str:
    """``fix``, or waiting for the generator when one is writing ``root`` now (its lock
    refuses --resume until it ends)."""
    pid = _live_generator(root)
    if pid is None:
        return fix
    return (f"wait for the rvfault generate writing it now (pid {pid}) to finish, then read it "
            f"again; if that process is not rvfault, delete {root / '.lock'}")


def _no_manifest(root: Path, p: Path) -> DatasetError:
    """Why a directory has no manifest.json, with the fix that works in that case."""
    from .schema import JOURNAL_FILE as STATE_FILE

    pid = _live_generator(root)
    if pid is not None:
        return DatasetError(str(root), f"is being generated now (pid {pid}): {MANIFEST_FILE} "
                            "is written when the generation finishes", _wait_fix(root, ""))
    if (root / STATE_FILE).is_file():
        return DatasetError(str(p), "missing: the generation of this dataset did not finish",
                            f"finish it with rvfault generate SCENARIO --out {root} --resume, "
                            "with the scenario it was started with")
    shards = [t for t in TABLES if (root / t).is_dir() and any((root / t).glob("part-*"))]
    if shards:
        return DatasetError(str(p), f"missing, and no generation journal either: the shards "
                            f"({', '.join(shards)}) cannot be verified without it (it holds "
                            "their checksums)", f"restore {MANIFEST_FILE} from a copy of the "
                            "dataset; else generate the scenario again into a new directory: "
                            "rvfault generate SCENARIO --out NEW_DIR (README.md names the "
                            "scenario file and its SHA-256)")
    if any((root / t).is_dir() for t in TABLES):
        return DatasetError(str(p), "missing: a generation started here and wrote no shard",
                            "generate into a new directory: rvfault generate SCENARIO --out "
                            "NEW_DIR (this one holds no shard: removing it loses no data)")
    return DatasetError(str(p), "missing: this is not an rvfault dataset directory",
                        "give the directory written by rvfault generate SCENARIO --out DIR")


def _check_structure(p: Path, m) -> None:
    if not isinstance(m, dict) or m.get("format") != FORMAT:
        raise DatasetError(str(p), f"not an rvfault dataset manifest (format is not {FORMAT!r})",
                           "give the directory written by rvfault generate")
    if m.get("schema_version") != SCHEMA_VERSION:
        raise DatasetError(f"{p}: schema_version", f"is {m.get('schema_version')!r}, this "
                           f"rvfault reads {SCHEMA_VERSION!r}",
                           "read it with the rvfault version that wrote it (rvfault_version in "
                           "the manifest), or regenerate it with this one")
    missing = [k for k in MANIFEST_KEYS if k not in m]
    if missing:
        raise _manifest_error(p, missing[0], "missing")
    for key in ("n_runs", "n_runs_planned", "n_batches"):
        v = m[key]
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise _manifest_error(p, key, f"must be a whole number >= 0, got {v!r}")
    ch = m["channels"]
    if (not isinstance(ch, list) or not ch or not all(isinstance(c, str) for c in ch)
            or len(set(ch)) != len(ch)):
        raise _manifest_error(p, "channels", f"must be a non-empty list of distinct channel "
                              f"names, got {ch!r}")
    if not isinstance(m["scenario_text"], str) or not isinstance(m["scenario_sha256"], str):
        raise _manifest_error(p, "scenario_text", "scenario_text and scenario_sha256 must be "
                              "strings")
    fr = m["failed_runs"]
    if not isinstance(fr, list) or not all(isinstance(f, dict) and isinstance(
            f.get("run_id"), int) for f in fr):
        raise _manifest_error(p, "failed_runs", "must be a list of records with a run_id")
    sh = m["shards"]
    if not isinstance(sh, dict) or set(sh) != set(TABLES):
        raise _manifest_error(p, "shards", f"must map exactly the tables {', '.join(TABLES)}")
    valid = {t: {shard_path(t, b): b for b in range(m["n_batches"])} for t in TABLES}
    for t in TABLES:
        if not isinstance(sh[t], list):
            raise _manifest_error(p, f"shards.{t}", "must be a list")
        seen = set()
        for i, s in enumerate(sh[t]):
            ok = (isinstance(s, dict) and isinstance(s.get("path"), str)
                  and all(isinstance(s.get(k), int) and not isinstance(s.get(k), bool)
                          and s.get(k) >= 0 for k in ("rows", "bytes"))
                  and isinstance(s.get("sha256"), str) and len(s["sha256"]) == 64)
            if not ok:
                raise _manifest_error(p, f"shards.{t}[{i}]", "needs path, rows, bytes and sha256")
            if s["path"] not in valid[t] or s["path"] in seen:
                raise _manifest_error(p, f"shards.{t}[{i}]", f"path {s['path']!r} is not a shard "
                                      f"of one of the {m['n_batches']} batches, or is repeated")
            seen.add(s["path"])


def verify(path, manifest: dict | None = None, paths=None) -> dict:
    """Check every listed shard's size and SHA-256 against the manifest; return the manifest.

    ``paths`` (shard paths relative to the dataset, e.g. ``"signals/part-00001.parquet"``)
    limits the check to the shards a reader is about to read (default: every listed shard).

    Raises
    ------
    DatasetError
        A shard missing, of another size (truncated or extended) or of another SHA-256 (a flipped
        bit): the message names the shard.
    """
    from .._io import sha256_file

    root = _root(path)
    manifest = read_manifest(root) if manifest is None else manifest
    fix = _shard_fix(root)
    only = None if paths is None else set(paths)
    for table in TABLES:
        for s in manifest["shards"][table]:
            if only is not None and s["path"] not in only:
                continue
            p = root / s["path"]
            try:
                size = p.stat().st_size
            except FileNotFoundError:
                raise DatasetError(str(p), f"missing shard of table {table}", fix) from None
            if size != s["bytes"]:
                raise DatasetError(str(p), f"is {size} B, manifest.json records {s['bytes']} B "
                                   "(truncated or modified)", fix)
            try:
                digest = sha256_file(p)
            except OSError as exc:
                raise DatasetError(str(p), f"unreadable ({exc.strerror})", fix) from None
            if digest != s["sha256"]:
                raise DatasetError(str(p), "checksum mismatch (corrupt or modified)", fix)
    return manifest


# --------------------------------------------------------------------------- cross-check

@dataclass(frozen=True)
class Inventory:
    """What a dataset holds, cross-checked against its manifest (:func:`check_manifest`).

    Attributes
    ----------
    run_ids : ndarray of int64
        Runs present, sorted.
    batch_of_run : dict
        run_id -> batch index (its shards are ``shard_path(table, batch)``).
    batches : tuple of int
        Batches with shards, sorted.
    missing_runs : tuple of int
        Planned runs neither present nor recorded as failed.
    missing_shards : tuple of str
        Shard paths of those runs' batches that the manifest does not list.
    unlisted_shards : tuple of str
        Shard files on disk that the manifest does not list (they are never read).
    """

    run_ids: np.ndarray
    batch_of_run: dict
    batches: tuple
    missing_runs: tuple = ()
    missing_shards: tuple = ()
    unlisted_shards: tuple = field(default=())

    @property
    def complete(self) -> bool:
        return not (self.missing_runs or self.unlisted_shards)


def _parquet(p: Path):
    """An open :class:`pyarrow.parquet.ParquetFile` (DatasetError naming the shard)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        return pq.ParquetFile(p)
    except (pa.ArrowException, OSError) as exc:
        if isinstance(exc, RVFaultError):
            raise
        raise DatasetError(str(p), f"not a readable Parquet file ({exc})",
                           _shard_fix(p.parent.parent)) from None


def _read_columns(p: Path, columns, pf=None):
    import pyarrow as pa

    try:
        return (pf or _parquet(p)).read(columns=columns)
    except (pa.ArrowException, OSError) as exc:
        if isinstance(exc, RVFaultError):
            raise
        raise DatasetError(str(p), f"unreadable ({exc})", _shard_fix(p.parent.parent)) \
            from None


def _planned(manifest: dict):
    """The scenario of the manifest's text (its plan: n_runs, n_batches, batch_runs_of), or
    None when this version cannot parse it (then the manifest's counts are the plan)."""
    from ..errors import ScenarioError
    from .scenario import parse_scenario

    try:
        return parse_scenario(manifest["scenario_text"], manifest["scenario_file"])
    except (ScenarioError, ParameterError, ValueError, TypeError, KeyError):
        return None


def _span(ids) -> str:
    ids = sorted(ids)
    parts, start = [], None
    for i, r in enumerate(ids):
        if start is None:
            start = r
        if i + 1 == len(ids) or ids[i + 1] != r + 1:
            parts.append(f"{start}" if start == r else f"{start}-{r}")
            start = None
    text = ", ".join(parts[:6])
    return text + (", ..." if len(parts) > 6 else "")


def check_manifest(path, manifest: dict | None = None, partial: bool = False) -> Inventory:
    """Cross-check the shards against the manifest and the planned runs; what the dataset holds.

    Reads only Parquet footers and the ``run_id`` column of the runs shards (no signal).

    Parameters
    ----------
    path : path
        Dataset directory.
    manifest : dict, optional
        Its manifest (read if not given).
    partial : bool
        Accept an incomplete dataset (planned runs missing): the inventory lists them.

    Raises
    ------
    DatasetError
        Counts that disagree (a shard's rows, ``n_runs``, signals rows per run and channel, a
        run twice, a batch without all of its shards, the scenario text and its SHA-256), or an
        incomplete dataset unless ``partial``.
    """
    root = _root(path)
    m = read_manifest(root) if manifest is None else manifest
    mp = root / MANIFEST_FILE
    if hashlib.sha256(m["scenario_text"].encode("utf-8")).hexdigest() != m["scenario_sha256"]:
        raise _manifest_error(mp, "scenario_text", "does not match scenario_sha256 (edited)")
    planned = m["n_runs_planned"]
    plan = _planned(m)
    if plan is not None and (plan.n_runs != planned or plan.n_batches != m["n_batches"]):
        raise _manifest_error(mp, "n_runs_planned", f"records {planned} runs in "
                              f"{m['n_batches']} batches, its scenario plans "
                              f"{plan.n_runs} in {plan.n_batches}")
    failed = {f["run_id"] for f in m["failed_runs"]}
    rows, listed = {}, {}
    batch_of = {shard_path(t, b): b for t in TABLES for b in range(m["n_batches"])}
    for t in TABLES:
        for s in m["shards"][t]:
            b = batch_of[s["path"]]              # _check_structure: every path is one of them
            n = _parquet(root / s["path"]).metadata.num_rows
            if n != s["rows"]:
                raise DatasetError(str(root / s["path"]), f"holds {n} rows, manifest.json "
                                   f"records {s['rows']}", _FIX_REGENERATE)
            rows[t, b] = n
            listed.setdefault(t, set()).add(b)
    batches = sorted(listed.get("runs", set()))
    for t in TABLES[1:]:
        odd = listed.get(t, set()) ^ set(batches)
        if odd:
            b = min(odd)
            raise _manifest_error(mp, f"shards.{t}", f"batch {b} has a shard in "
                                  f"{'runs' if b in batches else t} but not in "
                                  f"{t if b in batches else 'runs'}")
    batch_of_run, ids = {}, []
    n_ch = len(m["channels"])
    for b in batches:
        p = root / shard_path("runs", b)
        got = _read_columns(p, ["run_id"]).column("run_id").to_numpy().astype(np.int64)
        sp = root / shard_path("signals", b)
        if rows["signals", b] != n_ch * len(got):
            raise DatasetError(str(sp), _channel_problem(sp, len(got), m["channels"]),
                               _FIX_REGENERATE)
        if plan is not None and not set(got.tolist()) <= set(plan.batch_runs_of(b)):
            raise DatasetError(str(p), f"holds runs {_span(got)}, batch {b} of the scenario "
                               f"is runs {_span(plan.batch_runs_of(b))}", _FIX_REGENERATE)
        for r in got.tolist():
            if r in batch_of_run or r in failed or not 0 <= r < planned:
                why = ("twice" if r in batch_of_run else "although recorded as failed"
                       if r in failed else f"outside the {planned} planned runs")
                raise DatasetError(str(p), f"holds run {r} {why}", _FIX_REGENERATE)
            batch_of_run[r] = b
        ids.append(got)
    run_ids = np.sort(np.concatenate(ids)) if ids else np.zeros(0, np.int64)
    if plan is not None:           # after the counts, whose messages say more of an edit
        _check_against_plan(mp, m, plan)
    if m["n_runs"] != len(run_ids):
        lost = sorted(set(range(m["n_batches"])) - set(batches))
        raise _manifest_error(mp, "n_runs", f"records {m['n_runs']} runs, the shards it lists "
                              f"hold {len(run_ids)}" + (f" (no shards listed for batch(es) "
                                                         f"{_span(lost)})" if lost else ""))
    missing = sorted(set(range(planned)) - set(batch_of_run) - failed)
    missing_batches = set(range(m["n_batches"])) - set(batches)
    if plan is not None:
        missing_batches = {b for b in missing_batches if set(plan.batch_runs_of(b)) - failed}
    elif not missing:
        missing_batches = set()
    missing_shards = tuple(shard_path(t, b) for b in sorted(missing_batches) for t in TABLES)
    unlisted = []                    # any file in a table directory but writers' hidden temps
    for t in TABLES:
        names = {s["path"] for s in m["shards"][t]}
        d = root / t
        if d.is_dir():
            unlisted += [f"{t}/{q.name}" for q in sorted(d.iterdir())
                         if q.is_file() and not q.name.startswith(".")
                         and f"{t}/{q.name}" not in names]
    inv = Inventory(run_ids, batch_of_run, tuple(batches), tuple(missing), missing_shards,
                    tuple(unlisted))
    if not inv.complete and not partial:
        if not missing:            # every planned run is there, and files besides them
            raise DatasetError(str(root), f"holds {len(unlisted)} shard file(s) that "
                               f"manifest.json does not list ({', '.join(unlisted[:3])}"
                               f"{', ...' if len(unlisted) > 3 else ''}): not written by the "
                               "generation that wrote the manifest",
                               "move them out of the dataset directory (they are never read), "
                               "or in Python pass partial=True to load the listed runs")
        raise DatasetError(str(root), _incomplete_problem(inv, planned),
                           _wait_fix(root, f"finish it with rvfault generate SCENARIO --out "
                                     f"{root} --resume (scenario text in manifest.json), or "
                                     f"in Python pass partial=True to load the "
                                     f"{len(run_ids)} runs that are there"))
    return inv


def _check_against_plan(mp: Path, m: dict, plan) -> None:
    """The manifest's copies of scenario values (sampling rate, channels, name, seed, model,
    reducer) are those of its scenario text (which its SHA-256 protects): an edited copy
    would make every reader describe records that are not there."""
    fields = (("fs_hz", float(plan.fs), lambda v: float(v)),
              ("channels", list(plan.channels), list),
              ("name", plan.name, str), ("root_seed", plan.seed, lambda v: v),
              ("model", plan.model, str), ("reducer", plan.reducer, str))
    for key, want, conv in fields:
        if key not in m:
            continue
        try:
            got = conv(m[key])
        except (TypeError, ValueError):
            got = m[key]
        if got != want:
            raise _manifest_error(mp, key, f"is {m[key]!r}, its scenario text says {want!r} "
                                  "(manifest.json was edited)")


def _channel_problem(sp: Path, n_runs: int, channels) -> str:
    try:
        there = sorted(set(_read_columns(sp, ["channel"]).column("channel").to_pylist()))
    except DatasetError:
        there = []
    extra = [c for c in channels if c not in there]
    unlisted = [c for c in there if c not in channels]
    detail = (f"; manifest.json lists {', '.join(extra)} which it does not hold" if extra else "")
    detail += (f"; it holds {', '.join(unlisted)} which manifest.json does not list"
               if unlisted else "")
    return (f"does not hold one row per run and channel ({n_runs} runs x {len(channels)} "
            f"channels of manifest.json){detail}")


def _incomplete_problem(inv: Inventory, planned: int) -> str:
    parts = [f"incomplete: {len(inv.run_ids)} of {planned} planned runs present"]
    if inv.missing_runs:
        parts.append(f"runs {_span(inv.missing_runs)} missing")
    absent = [s for s in inv.missing_shards if s not in inv.unlisted_shards]
    for label, paths in (("shards absent", absent),
                         ("shards on disk but not in manifest.json (not read)",
                          inv.unlisted_shards)):
        if paths:
            parts.append(f"{len(paths)} {label}: {', '.join(paths[:3])}"
                         f"{', ...' if len(paths) > 3 else ''}")
    return "; ".join(parts)
