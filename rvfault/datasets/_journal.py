"""What a dataset directory holds and what is recorded about it: the journal of an unfinished
generation (``.rvfault-journal.jsonl``: a header with the scenario's sha256, then one fsynced
line per finished batch with its files' rows, bytes and sha256), the records of a complete
dataset (from ``manifest.json``), files at shard paths that no record lists, and recorded files
that are missing or damaged.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from .._io import sha256_bytes, sha256_file
from ..errors import DatasetError
from . import schema
from ._lock import LOCK_FILE

__all__ = ["DirectoryState", "read_journal", "STATE_FILE"]

#: The journal of an unfinished generation: one JSON header line, then one line per batch.
STATE_FILE = schema.JOURNAL_FILE
TABLES = schema.TABLES

_SHARD_NAME = re.compile(r"part-(\d{5,})\.(?:parquet|json)")


def _parse_batch(path: str) -> int:
    return int(Path(path).stem.split("-")[1])


def read_journal(path: Path) -> tuple:
    """``(header, {batch: record}, torn)`` of a journal; ``torn`` if the last line was cut."""
    try:
        lines = path.read_text(encoding="utf-8").split("\n")
    except UnicodeDecodeError:
        raise DatasetError(str(path), "not a journal of rvfault generate (not UTF-8)",
                           "move it away and run again") from None
    header, records, torn = None, {}, False
    body = lines[:-1] if lines and lines[-1] == "" else lines
    for i, line in enumerate(body):
        try:
            rec = json.loads(line)
        except ValueError:
            if i == len(body) - 1:
                torn = True                   # a crash while appending: that batch is redone
                continue
            raise DatasetError(str(path), f"line {i + 1} is corrupt",
                               "restore the file, or generate again into another --out") \
                from None
        if header is None:
            header = rec
        else:
            records[int(rec["batch"])] = rec
    if lines and lines[-1] != "":
        torn = True
    if not isinstance(header, dict) or "scenario_sha256" not in header:
        raise DatasetError(str(path), "not a journal of rvfault generate (no header)",
                           "move it away and run again")
    return header, records, torn


def _records_from_manifest(manifest: dict, scenario) -> dict:
    records = {}
    for t in TABLES:
        for s in manifest["shards"].get(t, []):
            b = _parse_batch(s["path"])
            records.setdefault(b, {"batch": b, "files": [], "failed": []})["files"].append(
                {k: s[k] for k in ("path", "rows", "bytes", "sha256")})
    failed = {}
    for f in manifest.get("failed_runs", []):
        i = int(f["run_id"])
        speed, rest = divmod(i, scenario.runs_per_speed)
        b = speed * scenario.batches_per_speed + rest // scenario.batch_runs
        failed.setdefault(b, []).append(f)
    for b, fl in failed.items():
        fl = sorted(fl, key=lambda f: f["run_id"])
        rec = records.setdefault(b, {"batch": b, "files": [], "failed": []})
        rec["failed"] = fl
        data = json.dumps(fl, indent=1, sort_keys=True).encode("utf-8")
        rec["files"].append({"path": schema.failed_path(b), "rows": len(fl), "bytes": len(data),
                             "sha256": sha256_bytes(data)})
    return records


def _file_ok(root: Path, rec: dict) -> bool:
    p = root / rec["path"]
    try:
        return p.stat().st_size == rec["bytes"] and sha256_file(p) == rec["sha256"]
    except OSError:
        return False


def _parquet_rows(p: Path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        return int(pq.read_metadata(p).num_rows)
    except (pa.ArrowException, OSError):
        return None


class DirectoryState:
    """What is already in the output directory and what is recorded about it."""

    def __init__(self, out: Path, scenario, resume: bool):
        self.out = out
        self.journal = out / STATE_FILE
        self.records = {}
        self.torn = False
        self.header = None
        self.from_manifest = False
        #: records whose rows were corrected from their verified files (by damaged())
        self.corrected = []
        #: the manifest found on resume (None if none)
        self.manifest = None
        mine = {LOCK_FILE, STATE_FILE}
        entries = sorted(p.name for p in out.iterdir()) if out.is_dir() else []
        committed = False
        if self.journal.exists():
            self.header, self.records, self.torn = read_journal(self.journal)
            committed = bool(self.records)
        manifest_path = out / schema.MANIFEST_FILE
        others = [e for e in entries if e not in mine]
        if not resume:
            if committed or manifest_path.exists():
                what = ("a complete dataset" if manifest_path.exists() and not committed
                        else f"an interrupted generation ({len(self.records)} batches done)")
                raise DatasetError(str(out), f"holds {what}",
                                   "add --resume to verify and finish it with the same "
                                   "scenario, or choose another --out")
            if others:
                raise DatasetError(str(out), "the directory is not empty (and not an rvfault "
                                   "dataset)", "choose a new or empty --out (--resume only "
                                   "finishes a generation rvfault started there)")
            self.records, self.header = {}, None
            return
        if self.header is not None:
            sha = self.header.get("scenario_sha256")
        elif manifest_path.exists():
            try:
                manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
                sha = manifest["scenario_sha256"]
                if manifest.get("format") != schema.FORMAT:
                    raise ValueError("format")
            except (OSError, ValueError, KeyError, TypeError, UnicodeDecodeError):
                raise DatasetError(str(manifest_path), "unreadable or not an rvfault manifest "
                                   "(the recorded checksums are lost)",
                                   "restore manifest.json from a backup, or generate again "
                                   "into another --out") from None
            if manifest.get("schema_version") != schema.SCHEMA_VERSION:
                raise DatasetError(str(manifest_path), f"schema {manifest.get('schema_version')}"
                                   f", this rvfault writes {schema.SCHEMA_VERSION}",
                                   "generate again into another --out")
            from .integrity import _check_structure

            _check_structure(manifest_path, manifest)     # a DatasetError naming the key
            self.records = _records_from_manifest(manifest, scenario)
            self.from_manifest = True
            self.manifest = manifest
        elif others:
            shards = [d for d in TABLES if (out / d).is_dir() and any((out / d).glob("part-*"))]
            if shards:
                raise DatasetError(str(out), f"holds shards ({', '.join(shards)}) but no "
                                   f"{schema.MANIFEST_FILE} nor {STATE_FILE}: their checksums "
                                   "are lost, so resume cannot verify them",
                                   f"restore {schema.MANIFEST_FILE} from a backup and run "
                                   "again, or generate into a new --out (this directory is "
                                   "left as it is)")
            raise DatasetError(str(out), f"not an rvfault dataset (no {schema.MANIFEST_FILE} "
                               f"nor {STATE_FILE}): nothing to resume",
                               "choose a new or empty --out, without --resume")
        else:
            return                                        # empty: a fresh start
        if sha != scenario.sha256:
            raise DatasetError(str(out), f"was generated from another scenario (sha256 "
                               f"{str(sha)[:12]}…, this one {scenario.sha256[:12]}…)",
                               "resume with the same scenario file (its text is in "
                               "manifest.json or the journal), or choose another --out")

    def unrecorded(self, n_batches: int) -> list:
        """Files at shard paths that no record lists."""
        known = {f["path"] for r in self.records.values() for f in r["files"]}
        found = []
        for d in (*TABLES, schema.FAILED_DIR):
            base = self.out / d
            if not base.is_dir():
                continue
            for p in sorted(base.iterdir()):
                rel = f"{d}/{p.name}"
                m = _SHARD_NAME.fullmatch(p.name)
                # only names a shard of this scenario takes: anything else is left alone
                if m and int(m.group(1)) < n_batches and rel not in known:
                    found.append(rel)
        return found

    def damaged(self) -> dict:
        """``{batch: [paths]}`` of recorded files that are missing or do not match.

        A file that matches its record's size and SHA-256 is the one that was recorded; a
        record whose ``rows`` disagree with that file's Parquet footer was edited, and is
        corrected from the file (listed in :attr:`corrected`).
        """
        bad = {}
        self.corrected = []
        for b, rec in sorted(self.records.items()):
            for f in rec["files"]:
                if not _file_ok(self.out, f):
                    bad.setdefault(b, []).append(f["path"])
                elif f["path"].endswith(".parquet"):
                    rows = _parquet_rows(self.out / f["path"])
                    if rows is not None and rows != f["rows"]:
                        self.corrected.append(f"{f['path']}: rows {f['rows']} -> {rows}")
                        f["rows"] = rows
        return bad
