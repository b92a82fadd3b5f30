"""The benchmark report: Markdown, JSON of every number, CSV tables, confusion matrices.

:func:`write_report` turns a :class:`~rvfault.learn.evaluate.BenchmarkResult` into a report
directory:

* ``report.md``: the human-readable report (dataset, leakage check, results per split,
  per-class recall, accuracy against SNR);
* ``benchmark.json``: every number of the report, and the list of files of the report
  (``"files"``): the record of what rvfault wrote there;
* ``results.csv``, ``accuracy_vs_snr.csv``, ``confusion/<baseline>__<split>.csv``;
* with matplotlib, ``confusion/<baseline>__<split>.png``, ``recall_<split>.png`` (per-class
  recall of every baseline) and ``accuracy_vs_snr.png`` (:mod:`rvfault.plots`).

Nothing of the user's is removed: a new report replaces only the files the previous report
recorded in its ``benchmark.json``; any other file in the directory survives. A non-empty
directory without that record is refused. The files are written to a temporary sibling
directory first (created with the permissions of any other directory, never ``0700``) and
moved into place, ``benchmark.json`` last.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path, PurePosixPath

import numpy as np

from ..errors import DatasetError, RVFaultError

__all__ = ["RECORD_FILE", "kind_recall", "write_report", "check_report_destination", "recorded_files",
           "report_bytes"]

#: The file of a report that records every file of it.
RECORD_FILE = "benchmark.json"

_LEGACY = ("report.md", "results.csv", "accuracy_vs_snr.csv", "accuracy_vs_snr.png")


def _fmt(s, digits=3):
    if not s or s.get("mean") is None:
        return "n/a"
    return f"{s['mean']:.{digits}f} ± {s['std']:.{digits}f}"


def kind_recall(confusion: dict) -> dict:
    """Recall by kind of fault from a pooled confusion matrix (``labels``, ``matrix``).

    Kinds (:func:`rvfault.dynamics.defects.fault_classes.fault_kind` of a label's classes): ``healthy``,
    ``distributed`` (manufacturing errors), ``local`` (local damages), ``mixed``. For each kind
    present: ``exact``, the fraction of its windows given their own label; ``kind``, the
    fraction given a label of the same kind (a local fault called another local fault counts,
    one called healthy or distributed does not); ``windows``.

    Examples
    --------
    >>> kind_recall({"labels": ["healthy", "pin_hole", "pin_wear", "pin_missing"],
    ...              "matrix": [[4, 0, 0, 0], [1, 3, 0, 0], [0, 1, 2, 1], [0, 0, 2, 2]]})["local"]
    {'exact': 0.5, 'kind': 0.875, 'windows': 8}
    """
    from ..dynamics.defects.fault_classes import fault_kind

    labels = list(confusion["labels"])
    cm = np.asarray(confusion["matrix"], dtype=float)
    kinds = [fault_kind(tuple(c for c in lab.split("+") if c != "healthy")) for lab in labels]
    out = {}
    for k in ("healthy", "distributed", "local", "mixed"):
        rows = [i for i, x in enumerate(kinds) if x == k]
        n = cm[rows].sum() if rows else 0.0
        if n == 0:
            continue
        same = [j for j, x in enumerate(kinds) if x == k]
        out[k] = {"exact": float(sum(cm[i, i] for i in rows) / n),
                  "kind": float(cm[np.ix_(rows, same)].sum() / n), "windows": int(n)}
    return out


def _kind_table(d: dict, split: str) -> list:
    """Markdown rows: recall by kind (distributed vs local) of every baseline on a split."""
    res = [r for r in d["results"] if r["split"] == split]
    if not res:
        return []
    per = [(r["baseline"], kind_recall(r["confusion"])) for r in res]
    kinds = [k for k in ("healthy", "distributed", "local", "mixed") if any(k in p for _, p in per)]
    if len(kinds) < 2 or not any(k in ("local", "mixed") for k in kinds):
        return []
    L = ["Recall by kind of fault (pooled over folds; own label / a label of the same kind):", "",
         "| baseline | " + " | ".join(kinds) + " |", "|---|" + "---:|" * len(kinds)]
    for name, p in per:
        L.append(f"| {name} | " + " | ".join(
            f"{p[k]['exact']:.2f} / {p[k]['kind']:.2f}" if k in p else "n/a" for k in kinds)
            + " |")
    return L + [""]


def _plot_recall(d: dict, split: str):
    """Grouped bars: per-class recall (mean over folds) of every baseline on one split."""
    from matplotlib.figure import Figure

    res = [r for r in d["results"] if r["split"] == split]
    if not res:
        return None
    classes = list(d["classes"])
    fig = Figure(figsize=(max(6.4, 0.9 * len(classes) + 2), 3.8), layout="constrained")
    ax = fig.subplots()
    w = 0.8 / len(res)
    x = np.arange(len(classes))
    for i, r in enumerate(res):
        v = [(r["summary"]["recall"].get(c) or {}).get("mean") for c in classes]
        ax.bar(x + (i - (len(res) - 1) / 2) * w, [np.nan if a is None else a for a in v],
               width=w, label=r["baseline"])
    ax.set_xticks(x, classes, rotation=30, ha="right", fontsize=7)
    ax.set_ylim(0, 1.02)
    ax.set_ylabel("recall (mean over folds)")
    ax.axhline(1.0 / max(len(classes), 1), color="k", linestyle=":", lw=0.8,
               label="1/K (chance)")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=6, ncol=3)
    ax.set_title(f"per-class recall, split `{split}`", fontsize=9)
    return fig


def _monitoring_section(d: dict) -> list:
    """Markdown: cross-unit diagnosis and change detection on a monitored unit, per class."""
    mon = d.get("monitoring") or {}
    if not mon.get("classes"):
        return []
    unit = [r for r in d["results"] if r["split"] == "unit"]
    best = max(unit, key=lambda r: r["summary"]["balanced_accuracy"]["mean"] or 0.0,
               default=None)
    lk = mon["leakage_check"]
    L = ["## Two tasks side by side: cross-unit diagnosis and change on a monitored unit", "",
         f"Monitored units: {len(mon['units'])} (each with a baseline run and healthy "
         f"repeats). Change features against the unit's own baseline; folds grouped by unit "
         f"(leakage check {'PASSED' if lk['passed'] else 'FAILED'} on {lk['folds_checked']} "
         "folds). Cross-unit columns: the `unit` split's baseline with the best balanced "
         f"accuracy ({best['baseline'] if best else 'n/a'}): recall and fault-vs-healthy AUROC "
         "on units never seen in training. Monitored columns: AUROC of the class's faulted "
         "runs against the healthy repeats, supervised (logistic regression on the change "
         "features) and novelty (mean squared robust z against the training units' healthy "
         "repeats, no fault seen).", "",
         "| class | cross-unit recall | cross-unit AUROC | monitored AUROC (supervised) | "
         "monitored AUROC (novelty) | feature carrying the change (in-sample AUROC) |",
         "|---|---:|---:|---:|---:|---|"]

    def f(v):
        return "n/a" if v is None else f"{v:.2f}"

    for c, m in mon["classes"].items():
        rec = auc = None
        if best is not None:
            rec = (best["summary"]["recall"].get(c) or {}).get("mean")
            auc = ((best["summary"].get("detection_auroc") or {}).get(c) or {}).get("mean")
        bf = m["best_feature"]
        L.append(f"| {c} | {f(rec)} | {f(auc)} | {_fmt(m['supervised'], 2)} | "
                 f"{_fmt(m['novelty'], 2)} | `{bf['name']}` ({f(bf['auroc_either_direction'])})"
                 " |")
    return L + [""]


def _detection_table(d: dict, split: str) -> list:
    """Markdown rows: fault-vs-healthy AUROC per class (mean over folds) of every baseline."""
    res = [r for r in d["results"] if r["split"] == split
           and r["summary"].get("detection_auroc")]
    if not res:
        return []
    faults = [c for c in d["classes"] if c != "healthy"]
    L = ["Detection, fault vs healthy (AUROC of the score 1 - P(healthy) on the test rows of "
         "the class and of healthy; mean over the folds holding both; 0.5 = chance):", "",
         "| baseline | " + " | ".join(faults) + " |", "|---|" + "---:|" * len(faults)]
    for r in res:
        a = r["summary"]["detection_auroc"]
        L.append(f"| {r['baseline']} | " + " | ".join(
            "n/a" if (a.get(c) or {}).get("mean") is None else f"{a[c]['mean']:.2f}"
            for c in faults) + " |")
    return L + [""]


def _markdown(d: dict, files: dict, notes: list) -> str:
    ds = d["dataset"]
    L = ["# rvfault benchmark report", "",
         f"Feature table: `{ds['source']}`; rvfault {d['rvfault_version']}; seed "
         f"{d['settings']['seed']}; {'quick grids' if d['settings']['quick'] else 'full grids'}"
         f"; inner CV scoring {d['settings']['inner_scoring']}.", "",
         "## Dataset", "",
         f"{ds['rows']} windows, {ds['runs']} runs, {ds['units']} units, {ds['features']} "
         f"features ({', '.join(ds['feature_sets'])}); speeds {ds['speeds_rpm']} rpm, loads "
         f"{ds['loads']}, SNR {ds['snr_db']} dB, fs {ds['fs_hz']} Hz.", "",
         "| class | windows | runs | units |", "|---|---:|---:|---:|"]
    for c, v in ds["classes"].items():
        L.append(f"| {c} | {v['windows']} | {v['runs']} | {v['units']} |")
    lk = d["leakage_check"]
    L += ["", "## Leakage check", "",
          f"**{'PASSED' if lk['passed'] else 'FAILED'}** on {lk['folds_checked']} folds: "
          + lk["statement"] + ".", "",
          "| split | disjoint on | inner CV grouped by | folds | max shared units |",
          "|---|---|---|---:|---:|"]
    for s in d["splits"]:
        L.append(f"| {s['name']} | {', '.join(s['disjoint_on'])} | {s['inner_group']} | "
                 f"{len(s['folds'])} | {max(f['shared_units'] for f in s['folds'])} |")
    L.append("")
    for s in d["splits"]:
        L.append(f"- **{s['name']}**: {s['description']}.")
        for n in s["notes"]:
            L.append(f"  - note: {n}")
    for n, why in d["skipped_splits"].items():
        L.append(f"- **{n}** skipped: {why}.")
    L += ["", "## Results", "",
          "Mean ± sample standard deviation over folds. Chance: the same pipeline on labels "
          "permuted across runs (prior: the accuracy expected of a classifier that ignores "
          "the features).", ""]
    for s in d["splits"]:
        L += [f"### Split `{s['name']}`", "",
              "| baseline | accuracy | balanced accuracy | macro-F1 | chance accuracy | "
              "chance balanced | chance macro-F1 | prior | vs chance |",
              "|---|---|---|---|---|---|---|---:|---|"]
        for r in d["results"]:
            if r["split"] != s["name"]:
                continue
            ch = r.get("chance") or {}
            pr = ch.get("expected_accuracy")
            flag = r.get("chance_level") or {}
            L.append(f"| {r['baseline']} | {_fmt(r['summary']['accuracy'])} | "
                     f"{_fmt(r['summary'].get('balanced_accuracy'))} | "
                     f"{_fmt(r['summary']['macro_f1'])} | {_fmt(ch.get('accuracy'))} | "
                     f"{_fmt(ch.get('balanced_accuracy'))} | "
                     f"{_fmt(ch.get('macro_f1'))} | "
                     f"{'n/a' if pr is None else f'{pr:.3f}'} | "
                     f"{'**AT OR BELOW CHANCE**' if flag.get('at_or_below_chance') else 'above'}"
                     " |")
        flagged = [(r["baseline"], r["chance_level"]["why"]) for r in d["results"]
                   if r["split"] == s["name"] and (r.get("chance_level") or {}).get(
                       "at_or_below_chance")]
        if flagged:
            L += [""] + [f"- **{b}** is at or below chance: {'; '.join(w)}." for b, w in flagged]
        L += ["", "Per-class recall (mean over folds):", "",
              "| baseline | " + " | ".join(d["classes"]) + " |",
              "|---|" + "---:|" * len(d["classes"])]
        for r in d["results"]:
            if r["split"] == s["name"]:
                rec = r["summary"]["recall"]
                L.append(f"| {r['baseline']} | " + " | ".join(
                    "n/a" if rec[c]["mean"] is None else f"{rec[c]['mean']:.2f}"
                    for c in d["classes"]) + " |")
        L.append("")
        if f"recall_{s['name']}_png" in files:
            best = max((r for r in d["results"] if r["split"] == s["name"]),
                       key=lambda r: r["summary"]["balanced_accuracy"]["mean"] or 0.0)
            png = files[f"recall_{s['name']}_png"]
            L += [f"![per-class recall, split {s['name']}]({png})", "",
                  f"![confusion matrix of {best['baseline']}, split {s['name']}]"
                  f"(confusion/{best['baseline']}__{s['name']}.png)", ""]
        L += _detection_table(d, s["name"])
        L += _kind_table(d, s["name"])
    L += _monitoring_section(d)
    snr_rows = [r for r in d["results"] if r["split"] in ("run", "snr")]
    levels = list(snr_rows[0]["by_snr"]) if snr_rows else []
    if len(levels) > 1:
        L += ["## Accuracy against SNR", "",
              "Pooled over the test folds; `run` = trained at every SNR, `snr` = trained at "
              "the highest SNR only.", "",
              "| baseline | split | " + " | ".join(f"{v} dB" for v in levels) + " |",
              "|---|---|" + "---:|" * len(levels)]
        for r in snr_rows:
            cells = [r["by_snr"].get(v, {}).get("accuracy") for v in levels]
            L.append(f"| {r['baseline']} | {r['split']} | " + " | ".join(
                "n/a" if c is None else f"{c:.3f}" for c in cells) + " |")
        L.append("")
        if "accuracy_vs_snr_png" in files:
            L += [f"![accuracy against SNR]({files['accuracy_vs_snr_png']})", ""]
    L += ["## Files", "",
          "- `benchmark.json`: every number of this report (per fold, per class, per SNR, "
          "per severity, best hyperparameters, the leakage check).",
          "- `results.csv`: one row per baseline and split.",
          "- `confusion/<baseline>__<split>.csv` (and `.png`): confusion matrices pooled "
          "over folds (rows: true class, columns: predicted).", ""]
    for n in notes:
        L.append(f"- note: {n}")
    return "\n".join(L).rstrip() + "\n"


def recorded_files(out) -> list | None:
    """Files (relative POSIX paths) the report in ``out`` recorded; None if ``out`` holds no
    rvfault report.

    Reports written before the record existed are recognised by their ``benchmark.json``;
    their files are the fixed names and the confusion matrices of their results.
    """
    p = Path(out) / RECORD_FILE
    try:
        d = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(d, dict) or not str(d.get("schema", "")).startswith("rvfault.benchmark/"):
        return None
    files = d.get("files")
    if files is None:       # a report without the record: its names are known
        files = [RECORD_FILE, *_LEGACY]
        for r in d.get("results", []):
            stem = f"confusion/{r.get('baseline')}__{r.get('split')}"
            files += [f"{stem}.csv", f"{stem}.png"]
    safe = []
    for f in files:
        q = PurePosixPath(str(f))
        if not q.is_absolute() and ".." not in q.parts and q.parts:
            safe.append(q.as_posix())
    return safe


def report_bytes(n_results: int, plots: bool = True) -> int:
    """Upper bound of a report's size [B]: 0.1 MB per (baseline, split) with its figure,
    10 kB without, plus 1 MB for the JSON, Markdown and tables."""
    return int(n_results * (100_000 if plots else 10_000) + 1_000_000)


def check_report_destination(out, overwrite: bool = False, need_bytes: int = 0) -> list:
    """Refuse a report directory rvfault must not write, before any work.

    Returns
    -------
    list of str
        Files of an existing rvfault report that the new one replaces (empty if none).

    Raises
    ------
    rvfault.errors.DatasetError
        ``out`` is a file; cannot be written; holds a report and ``overwrite`` is False; is
        not empty and holds no rvfault report.
    rvfault.errors.ResourceError
        Less free disk than ``need_bytes``.
    """
    from .. import _checks
    from ..features.table import require_space

    out = Path(out)
    what = "--report"
    if out.exists() and not out.is_dir():
        raise DatasetError(f"{what} {out}", "exists and is not a directory", "pass --report DIR")
    require_space(_checks.check_destination(out, what=what), need_bytes, f"{what} {out}")
    if not out.exists() or not any(out.iterdir()):
        return []
    old = recorded_files(out)
    if old is None:
        raise DatasetError(f"{what} {out}", f"not empty and not an rvfault report (no "
                           f"{RECORD_FILE}), "
                           "refusing to write into it", "choose another --report directory")
    if not overwrite:
        raise DatasetError(f"{what} {out}", "a report already exists",
                           "pass --overwrite to replace it, or --report OTHER_DIR")
    return old


def write_report(result, out, overwrite: bool = False, plots: bool = True) -> dict:
    """Write the report of ``result`` (a :class:`~rvfault.learn.evaluate.BenchmarkResult`).

    An existing non-empty ``out`` is refused unless ``overwrite`` and it holds an rvfault
    report (:func:`check_report_destination`); then only the files that report recorded are
    replaced or removed.

    Returns
    -------
    dict
        Name -> path (relative to ``out``) of every file written, and ``"notes"``.
    """
    from .._io import os_error

    out = Path(out)
    old = check_report_destination(out, overwrite, report_bytes(len(result.results), plots))
    tmp = out.parent / f".{out.name}.tmp-{os.getpid()}"
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        shutil.rmtree(tmp, ignore_errors=True)     # left by a killed writer of this pid
        tmp.mkdir()                                # the umask's permissions, like any directory
        try:
            files, notes, written = _write_files(result, tmp, plots)
            if not out.exists():
                tmp.rename(out)
            else:
                _move_into(tmp, out, written, old)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    except OSError as exc:
        if isinstance(exc, RVFaultError):
            raise
        # a full disk or a permission lost while writing: one line, and the old report (if
        # any) complete, since the new files go to a temporary directory first
        raise os_error(out, exc) from None
    files["notes"] = notes
    return files


def _move_into(tmp: Path, out: Path, written: list, old: list) -> None:
    """Move the new files into ``out``, remove the old report's other files, record last."""
    for rel in written:
        if rel != RECORD_FILE:
            (out / rel).parent.mkdir(parents=True, exist_ok=True)
            os.replace(tmp / rel, out / rel)
    for rel in set(old) - set(written):
        (out / rel).unlink(missing_ok=True)
    for d in sorted({(out / rel).parent for rel in old}, key=lambda p: -len(p.parts)):
        if d != out and d.is_dir() and not any(d.iterdir()):
            d.rmdir()                          # a directory of the old report, now empty
    os.replace(tmp / RECORD_FILE, out / RECORD_FILE)


def _write_files(result, out, plots):
    import pandas as pd

    d = result.to_dict()
    files, notes, written = {}, [], []
    conf = out / "confusion"
    conf.mkdir()
    for r in d["results"]:
        stem = f"{r['baseline']}__{r['split']}"
        c = r["confusion"]
        pd.DataFrame(c["matrix"], index=pd.Index(c["labels"], name="true\\predicted"),
                     columns=c["labels"]).to_csv(conf / f"{stem}.csv")
        written.append(f"confusion/{stem}.csv")
    files["confusion_dir"] = "confusion"
    result.to_pandas().to_csv(out / "results.csv", index=False, float_format="%.6g")
    files["results_csv"] = "results.csv"
    rows = [{"baseline": r["baseline"], "split": r["split"], "snr_db": v["value"],
             "accuracy": v["accuracy"], "n": v["n"]}
            for r in d["results"] for v in r["by_snr"].values()]
    pd.DataFrame(rows).to_csv(out / "accuracy_vs_snr.csv", index=False, float_format="%.6g")
    files["accuracy_vs_snr_csv"] = "accuracy_vs_snr.csv"
    if plots:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            notes.append("matplotlib is not installed: PNG figures skipped (install the "
                         "`plot` extra: pip install 'rvfault[plot]')")
        else:
            from .. import plots as P

            for r in d["results"]:
                stem = f"{r['baseline']}__{r['split']}"
                P.save_figure(P.plot_confusion(np.array(r["confusion"]["matrix"]),
                                               r["confusion"]["labels"],
                                               title=f"{r['baseline']} / {r['split']}"),
                              conf / f"{stem}.png")
                written.append(f"confusion/{stem}.png")
            for split in dict.fromkeys(r["split"] for r in d["results"]):
                fig = _plot_recall(d, split)
                if fig is not None:
                    P.save_figure(fig, out / f"recall_{split}.png")
                    files[f"recall_{split}_png"] = f"recall_{split}.png"
            curves = {}
            for r in d["results"]:
                if r["split"] in ("run", "snr") and len(r["by_snr"]) > 1:
                    v = [x for x in r["by_snr"].values() if x["value"] is not None]
                    curves[f"{r['baseline']} ({r['split']})"] = (
                        [x["value"] for x in v], [x["accuracy"] for x in v])
            if curves:
                P.save_figure(P.plot_accuracy_vs_snr(curves), out / "accuracy_vs_snr.png")
                files["accuracy_vs_snr_png"] = "accuracy_vs_snr.png"
    (out / "report.md").write_text(_markdown(d, files, notes), encoding="utf-8")
    files["markdown"] = "report.md"
    files["json"] = RECORD_FILE
    written += [v for k, v in files.items() if k != "confusion_dir"]
    d["files"] = sorted(set(written))
    (out / RECORD_FILE).write_text(json.dumps(d, indent=1, allow_nan=False) + "\n",
                                   encoding="utf-8")
    return files, notes, d["files"]
