"""``rvfault describe DIR``: what a user should know about a dataset before using it.

:func:`describe` reads the manifest, the runs table and the shards' metadata (and, in a small
dataset, the keyphase records) and returns the summary of :func:`rvfault.datasets.hub.summarize`
— classes × severities × conditions with counts, channels, what a record resolves, lift-off
and loaded pins, size on disk, scenario hash — plus the dataset's ``path``. The dataset card is
rendered from the same summary (:func:`rvfault.datasets.schema.card_text`); :func:`write_card`
rewrites ``README.md`` from it, so that the card also carries the contact statistics and, after
``rvfault features``, a ``features`` config.

Examples
--------
A sketch (a dataset must exist)::

    from rvfault.datasets.describe import describe, format_description
    s = describe("datasets/quickstart")
    s["cells"][0]            # {'label': 'healthy', 'severity': 0.0, 'speed_rpm': 1000.0, ...}
    print(format_description(s))
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import DatasetError
from . import hub
from .schema import CARD_FILE, TABLES, card_text

__all__ = ["describe", "format_description", "write_card", "card_for", "KEYPHASE_SCAN_BYTES",
           "FEATURE_TABLE"]

#: Largest signals table [B] whose keyphase records :func:`describe` reads by default (reading
#: them takes about a second per 100 MB on one core).
KEYPHASE_SCAN_BYTES = 512 * 2**20
#: File name of the feature table in a dataset directory (written by ``rvfault features``).
FEATURE_TABLE = "features.parquet"
#: Folder of the figures ``rvfault plot`` writes into a dataset by default (not counted in its
#: size: the card states the data).
PLOTS_DIR = "plots"


def _disk_bytes(root: Path) -> dict:
    """Bytes on disk per table directory, the feature table and the rest [B] (not counting the
    card itself, which states them, nor a running generator's lock and journal, nor the
    figures of ``plots/``: the figure is then the same whoever looks, and a rewritten card
    states what the last one did)."""
    from ._journal import STATE_FILE
    from ._lock import LOCK_FILE

    out = {t: 0 for t in TABLES}
    other = 0
    for dirpath, _, files in os.walk(root):
        rel = Path(dirpath).relative_to(root).parts
        if rel and rel[0] == PLOTS_DIR:             # figures of the data (rvfault plot)
            continue
        for f in files:
            if not rel and f in (LOCK_FILE, STATE_FILE, CARD_FILE):
                continue
            try:
                n = (Path(dirpath) / f).stat().st_size
            except FileNotFoundError:                  # removed while we looked
                continue
            if rel and rel[0] in out:
                out[rel[0]] += n
            elif not rel and f == FEATURE_TABLE:
                out["features"] = n
            else:
                other += n
    out["other"] = other
    return out


def _keyphase_scan(root: Path, channels, run_ids, verify_checksums: bool = True) -> dict:
    """Per keyphase channel: records, and records with at least one rising edge."""
    from ..rig.sensors import pulse_times
    from .reader import iter_batches

    out = {c: {"records": 0, "records_with_pulse": 0} for c in channels}
    # verify_checksums: every shard the scan reads is hashed (describe hashed the others)
    for b in iter_batches(root, batch_runs=64, channels=list(channels), run_ids=run_ids,
                          verify_checksums=verify_checksums):
        for j, c in enumerate(b.channels):
            for x in b.signals[:, j]:
                out[c]["records"] += 1
                out[c]["records_with_pulse"] += int(len(pulse_times(x, b.fs)) > 0)
    return out


def describe(path, *, scan_keyphase: bool | None = None,
             verify_checksums: bool = True) -> dict:
    """The summary of a dataset directory (see :func:`rvfault.datasets.hub.summarize`).

    Parameters
    ----------
    path : path-like
        A dataset directory written by ``rvfault generate``.
    scan_keyphase : bool, optional
        Read the keyphase records and count those holding a pulse (``keyphase_scan`` of the
        summary). Default: when the signals table is at most :data:`KEYPHASE_SCAN_BYTES`.
    verify_checksums : bool
        Hash the shards it reads first, as :func:`rvfault.load` does (the runs shards, the
        first signals and spectra shards, and the signals shards of a keyphase scan); the
        counts of the manifest and its copies of the scenario's values (``fs_hz``,
        ``channels``) are checked always. False trusts the shards (a caller that has just
        verified them).

    Returns
    -------
    dict
        The summary, plus ``path`` and ``runs_fields`` (every column of the runs table with
        its type, from the shard).

    Raises
    ------
    rvfault.errors.DatasetError
        Not a dataset, or one that fails the reader's checks.
    """
    import pyarrow.parquet as pq

    from ..rig.sensors import CHANNEL_UNITS
    from .reader import read_runs

    root = Path(path)
    from .integrity import verify
    from .reader import read_manifest

    manifest = read_manifest(root)
    first = {t: root / manifest["shards"][t][0]["path"] for t in TABLES
             if manifest["shards"].get(t)}
    if verify_checksums:
        verify(root, manifest, paths=[s["path"] for s in manifest["shards"]["runs"]]
               + [str(p.relative_to(root).as_posix()) for t, p in first.items() if t != "runs"])
    runs, manifest = read_runs(root, verify_checksums=False)
    stats = hub.runs_statistics(runs)
    units = dict(CHANNEL_UNITS)
    if "signals" in first:
        tab = pq.read_table(first["signals"], columns=["channel", "unit"])
        units.update(zip(tab.column("channel").to_pylist(), tab.column("unit").to_pylist()))
    spectra = None
    if "spectra" in first:
        spectra = sorted(set(pq.read_table(first["spectra"], columns=["channel"])
                             .column("channel").to_pylist()))
    feature_table = None
    ft = root / FEATURE_TABLE
    if ft.is_file():
        try:
            md = pq.read_metadata(ft)
            feature_table = {"path": FEATURE_TABLE, "rows": int(md.num_rows),
                             "columns": int(md.num_columns)}
            cols = [(f.name, str(f.type)) for f in md.schema.to_arrow_schema()]
            labelled = ("label", "large_string") in cols or ("label", "string") in cols
            if labelled and all(t in hub.HF_DTYPES for _, t in cols):
                feature_table["fields"] = cols       # the card declares label a ClassLabel
        except Exception:  # a foreign or damaged file: not described, not an error here
            feature_table = None
    durations = np.unique(runs["duration_s"].to_numpy(float))
    summary = hub.summarize(manifest, stats["cells"], duration_s=float(durations[0]),
                            channel_units=units, table_bytes=_disk_bytes(root),
                            physics=stats["physics"], spectra_channels=spectra,
                            feature_table=feature_table,
                            description=_description(manifest))
    kp = [c for c in manifest["channels"] if c in hub.KEYPHASE_SHAFTS]
    if scan_keyphase is None:
        scan_keyphase = summary["bytes"].get("signals", 0) <= KEYPHASE_SCAN_BYTES
    summary["keyphase_scan"] = (_keyphase_scan(root, kp, runs["run_id"].tolist(),
                                               verify_checksums)
                                if kp and scan_keyphase else {})
    summary["path"] = str(root)
    if "runs" in first:
        from .schema import _dtype_name

        summary["runs_fields"] = [(f.name, _dtype_name(f.type))
                                  for f in pq.read_schema(first["runs"])]
    return summary


def _description(manifest: dict) -> str:
    import tomllib

    try:
        d = tomllib.loads(manifest.get("scenario_text") or "").get("description", "")
    except tomllib.TOMLDecodeError:
        d = ""
    return d if isinstance(d, str) else ""


def format_description(summary: dict) -> str:
    """The text of ``rvfault describe``: a headline, then the card's sections."""
    s = summary
    head = (f"dataset {s['name']!r} at {s.get('path', '?')}: {s['n_runs']} runs, "
            f"{len(s['class_names'])} classes, {len(s['conditions'])} conditions, "
            f"{len(s['channels'])} channels; model {s['model']} on {s['reducer']}"
            + (f" ({s['tolerances']} tolerances)" if s.get("tolerances") else ""))
    return head + "\n\n" + hub.summary_markdown(s)


#: The last line of a card :func:`write_card` wrote: the SHA-256 of the text above it, by
#: which rvfault recognises its own card (an edited card no longer matches it).
_CARD_SEAL = "<!-- written by rvfault describe --write-card; sha256 of the text above: {} -->"


def _sealed(text: str) -> str:
    import hashlib

    body = text if text.endswith("\n") else text + "\n"
    return body + _CARD_SEAL.format(hashlib.sha256(body.encode("utf-8")).hexdigest()) + "\n"


def _is_sealed(text: str) -> bool:
    """Whether ``text`` is a card :func:`write_card` wrote, unedited since."""
    body, _, last = text.rstrip("\n").rpartition("\n")
    return bool(body) and _sealed(body + "\n") == text


def card_for(path, summary: dict | None = None) -> str:
    """The dataset card of ``path`` as :func:`write_card` writes it (text, nothing written)."""
    from .reader import read_manifest

    root = Path(path)
    s = describe(root) if summary is None else summary
    return _sealed(card_text(read_manifest(root), description=s["description"],
                             duration_s=s["record"]["duration_s"], speeds_rpm=(),
                             input_torques_Nm=(), units_per_cell=0, channel_units={},
                             counts={}, summary=s))


def _generated_card(root: Path) -> str | None:
    """The card ``rvfault generate`` writes of the dataset's manifest (None if this rvfault
    cannot parse its scenario)."""
    from .integrity import _planned
    from .reader import read_manifest
    from .schema import scenario_card

    manifest = read_manifest(root)
    plan = _planned(manifest)
    return None if plan is None else scenario_card(plan, manifest)


def write_card(path, summary: dict | None = None, *, overwrite: bool = False) -> Path:
    """Rewrite the dataset card ``README.md`` of ``path`` from :func:`describe`.

    The card then holds the contact statistics of the runs table and, when a feature table is
    present, a ``features`` config. ``rvfault generate --resume`` recognises this card as
    rvfault's own while it describes the dataset as it is (it keeps it); a card someone edited
    it keeps too, with a note.

    A ``README.md`` rvfault did not write, or one edited since (neither the card of
    ``rvfault generate`` nor an unedited card of this function, which ends with a line
    holding its SHA-256), is refused unless ``overwrite``.

    Raises
    ------
    rvfault.errors.DatasetError
        ``README.md`` is not rvfault's own card and ``overwrite`` is False.
    """
    from .._io import write_text
    from .reader import _flag

    overwrite = _flag("overwrite", overwrite)
    root = Path(path)
    text = card_for(root, summary)
    dest = root / CARD_FILE
    if not overwrite and (dest.exists() or dest.is_symlink()):
        try:
            old = dest.read_text(encoding="utf-8") if dest.is_file() else None
        except (OSError, UnicodeDecodeError):
            old = None
        ours = old is not None and (old == text or _is_sealed(old)
                                    or old == _generated_card(root))
        if not ours:
            raise DatasetError(str(dest), "is not a card rvfault wrote (edited since, or "
                               "someone else's); refusing to replace it",
                               "move it away (or keep it and skip --write-card), or pass "
                               "--overwrite to replace it")
    write_text(dest, text)
    return dest
