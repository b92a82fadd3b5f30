"""Regenerate every number of issue 22's closing note on the physics of this checkout.

Usage (from the repository root, the venv active)::

    python benchmarks/issue22_measure.py features DATASET [--base REF] [--repeats 10]
    python benchmarks/issue22_measure.py tasks DATASET [--base REF] [--timeseries all] [--full]

``features``: the feature-computation time of the windows of DATASET (every window of the
quickstart's three default channels of before, all four sets), before (the package at git
ref ``--base``, extracted with ``git archive`` into a temporary directory) and after (this
checkout), measured one after the other in fresh processes, alternating, ``--repeats`` times
each; process CPU time (the machine is shared: wall time swings with the other tenants), the
minimum of each process's repeats, then the median over processes. Prints the ratio.

``tasks``: ``rvfault features`` then the benchmark (``--quick`` unless ``--full``; splits
``run,unit``) on DATASET with this checkout (after), and with ``--base`` (before: its default
channels and feature sets, its baselines), into ``DATASET/issue22/``; prints per class the
cross-unit recall and fault-vs-healthy AUROC of the best baseline (by balanced accuracy on the
``unit`` split), the monitored-unit AUROCs (datasets with baseline twins), the time-series
baselines, and the feature table's time.

Every number printed is computed here; nothing is typed in.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_TIMER = r'''
import sys, time, numpy as np
from rvfault.features import table as T
from rvfault.datasets.reader import load, read_runs
from rvfault.features.envelope import envelope_bands
from rvfault.features.transformers import window_signal
path, reps = sys.argv[1], int(sys.argv[2])
runs, man = read_runs(path)
_, design = T.dataset_reducer(man)
fs = float(runs.fs_hz.iloc[0]); g = design.geometry
speeds = sorted(set(runs.speed_rpm))
spec = T.parse_window("0.5s")
n_win = {s: spec.samples(fs, s, g.ratio) for s in speeds}
bands = T._common_bands(g, n_win, fs); env = envelope_bands(g, n_win, fs)
chans = ["acc_housing_1", "acc_housing_2", "transmission_error"]
ds = load(path, channels=chans, verify_checksums=False)
groups = []
for s in speeds:
    sel = np.flatnonzero(ds.runs.speed_rpm.to_numpy() == s)
    for ci, ch in enumerate(chans):
        W = window_signal(ds.signals[sel, ci].astype(np.float64), n_win[s]).reshape(-1, n_win[s])
        groups.append((W, bands[s], env[s] if ch.startswith("acc") else None))
for W, b, e in groups:                              # warm-up (numba compile, caches)
    T._features_for_group(W[:2], fs, b, ("ci", "sb", "spec", "env"), None, e)
best = 1e9
for r in range(reps):
    t0 = time.process_time()
    for W, b, e in groups:
        T._features_for_group(W, fs, b, ("ci", "sb", "spec", "env"), None, e)
    best = min(best, time.process_time() - t0)
print(best, sum(len(W) for W, _, _ in groups))
'''


def _extract(ref: str) -> Path:
    d = Path(tempfile.mkdtemp(prefix="rvfault-base-"))
    arch = subprocess.run(["git", "archive", ref, "rvfault", "classifiers"], cwd=ROOT,
                          check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(d)], input=arch, check=True)
    return d


def _cwd(base: Path | None) -> str:
    """A working directory outside the checkout: ``python -c`` puts the working directory
    first on sys.path, which would import this checkout's rvfault as "before"."""
    return str(base) if base else tempfile.gettempdir()


def _env(base: Path | None) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
               NUMBA_NUM_THREADS="1")
    env["PYTHONPATH"] = str(base) if base else str(ROOT)
    return env


def features(args):
    base = _extract(args.base)
    times = {"before": [], "after": []}
    windows = None
    for _ in range(args.processes):
        for key, b in (("before", base), ("after", None)):
            out = subprocess.run([sys.executable, "-c", _TIMER, str(Path(args.dataset).resolve()),
                                  str(args.repeats)], env=_env(b), check=True,
                                 capture_output=True, text=True, cwd=_cwd(b)).stdout.split()
            times[key].append(float(out[0]))
            windows = int(out[1])
    med = {k: statistics.median(v) for k, v in times.items()}
    print(json.dumps({"dataset": args.dataset, "base": args.base, "windows x channels": windows,
                      "cpu_seconds": times, "median": med,
                      "speed_up": med["before"] / med["after"]}, indent=1))


def _bench(dataset: Path, out: Path, base: Path | None, quick: bool, timeseries: str):
    out.mkdir(parents=True, exist_ok=True)
    table = out / "features.parquet"
    code = ("import sys, json, time; from rvfault.features.table import featurize; "
            "t = time.perf_counter(); s = featurize(sys.argv[1], out=sys.argv[2], "
            "overwrite=True); print(json.dumps({'seconds': time.perf_counter() - t, "
            "'features': s.features, 'rows': s.rows}))")
    feat = json.loads(subprocess.run([sys.executable, "-c", code, str(dataset), str(table)],
                                     env=_env(base), check=True, capture_output=True,
                                     text=True, cwd=_cwd(base)).stdout.strip().splitlines()[-1])
    ts = ""
    if timeseries and base is None:
        sys.path.insert(0, str(ROOT))
        from rvfault.commands.benchmark import timeseries_names

        ts = (f", timeseries={tuple(timeseries_names(timeseries))!r}, "
              f"dataset={str(dataset)!r}")
    code = ("import sys, json; from rvfault.learn.benchmark import run_benchmark; "
            f"r = run_benchmark(sys.argv[1], report=sys.argv[2], splits='run,unit', "
            f"quick={quick}, overwrite=True, jobs=2, classifiers=sys.argv[3]{ts}); "
            "print(json.dumps(r.result.to_dict()))")
    classifiers = (base or ROOT) / "classifiers"
    res = subprocess.run([sys.executable, "-c", code, str(table), str(out / "report"),
                          str(classifiers)], env=_env(base), check=True, capture_output=True,
                         text=True, cwd=_cwd(base)).stdout.strip().splitlines()[-1]
    return feat, json.loads(res)


def _per_class(d: dict) -> dict:
    unit = [r for r in d["results"] if r["split"] == "unit"]
    key = "balanced_accuracy" if "balanced_accuracy" in unit[0]["summary"] else "accuracy"
    best = max(unit, key=lambda r: r["summary"][key]["mean"] or 0)
    rows = {}
    for c in d["classes"]:
        auc = ((best["summary"].get("detection_auroc") or {}).get(c) or {}).get("mean")
        rows[c] = {"recall": best["summary"]["recall"][c]["mean"], "auroc": auc}
    out = {"best_unit_baseline": best["baseline"], "by": key,
           key: best["summary"][key]["mean"], "classes": rows,
           "baselines_unit": {r["baseline"]: {
               "accuracy": r["summary"]["accuracy"]["mean"],
               "balanced_accuracy": (r["summary"].get("balanced_accuracy") or {}).get("mean"),
               "macro_f1": r["summary"]["macro_f1"]["mean"],
               "below_chance": (r.get("chance_level") or {}).get("at_or_below_chance")}
               for r in unit}}
    mon = d.get("monitoring") or {}
    if mon.get("classes"):
        out["monitored"] = {c: {"supervised": m["supervised"]["mean"],
                                "novelty": m["novelty"]["mean"],
                                "feature": m["best_feature"]["name"],
                                "feature_auroc": m["best_feature"]["auroc_either_direction"]}
                            for c, m in mon["classes"].items()}
    return out


def tasks(args):
    dataset = Path(args.dataset).resolve()
    res = {}
    for key, base in (("before", _extract(args.base)), ("after", None)):
        feat, d = _bench(dataset, dataset / "issue22" / key, base, not args.full,
                         args.timeseries)
        res[key] = {"features": feat, **_per_class(d)}
    print(json.dumps(res, indent=1))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(required=True)
    f = sub.add_parser("features")
    f.add_argument("dataset")
    f.add_argument("--base", default="c1a6242")
    f.add_argument("--repeats", type=int, default=10)
    f.add_argument("--processes", type=int, default=3)
    f.set_defaults(func=features)
    t = sub.add_parser("tasks")
    t.add_argument("dataset")
    t.add_argument("--base", default="c1a6242")
    t.add_argument("--timeseries", default="")
    t.add_argument("--full", action="store_true")
    t.set_defaults(func=tasks)
    a = p.parse_args()
    a.func(a)


if __name__ == "__main__":
    main()
