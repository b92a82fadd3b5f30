"""Regenerate the tables the README quotes from runs of HEAD, so that they cannot drift (issue 23).

Each block of the README between ``<!-- readme_tables: NAME -->`` and ``<!-- /readme_tables -->``
is what this script prints for NAME, numbers in the prose around a table included: the script
renders the whole block from one computation. ``--check`` compares instead of writing and exits
with 1 naming the blocks that differ (CI can run it after generating the datasets).

Blocks:

* ``cross_profile``: ``rvfault profile-benchmark`` of the ``robot_cycle`` dataset, seeds 0 1 2
  (mean and standard deviation over the seeds), its by-phase table and the sentences quoting
  them.
* ``quickstart_pin_hole``: the quickstart dataset's pin-pass lines in the transmission error,
  pin_hole against healthy at 1000 rpm (the difference of the class means at each harmonic of
  ``z_g f_H``), and the figure ``docs/img/quickstart_healthy_vs_pin_hole.png`` drawn by the
  README's ``rvfault plot`` command (written, not compared: PNG bytes follow matplotlib).

Usage::

    python benchmarks/readme_tables.py                       # generates robot_cycle in a temp dir
    python benchmarks/readme_tables.py --dataset datasets/robot_cycle \
        --quickstart datasets/quickstart --check

About 1 minute to generate ``robot_cycle``, 30 s for the three seeds and 40 s to generate the
quickstart dataset on 2 free cores.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import re
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SEEDS = (0, 1, 2)
BLOCK = re.compile(r"(<!-- readme_tables: (\w+) -->\n)(.*?)(<!-- /readme_tables -->)", re.S)


def _profile_benchmark(dataset: Path) -> dict:
    from rvfault.cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        rc = main(["profile-benchmark", str(dataset), "--seeds", *map(str, SEEDS), "--json"])
    if rc != 0:
        raise SystemExit(f"profile-benchmark exited with {rc}")
    return json.loads(out.getvalue())


def cross_profile(dataset: Path) -> str:
    """The README's cross-profile block: the table, the sentences, the by-phase table."""
    from rvfault.learn.cross_profile import format_table

    d = _profile_benchmark(dataset)
    rows = {(r["direction"].split(" -> ")[0] == "cruise", r["features"]): r for r in d["rows"]}
    t_fw, o_fw = rows[True, "time"], rows[True, "order"]
    t_bw, o_bw = rows[False, "time"], rows[False, "order"]
    phases = [("cruise", "cruise windows"), ("accelerate", "accelerate"),
              ("decelerate", "decelerate")]
    lines = [format_table(d["rows"]), "",
             f"Order-domain features lose {o_fw['drop']:.2f} accuracy against "
             f"{t_fw['drop']:.2f} for the time-domain ones when a classifier trained at constant "
             f"speed meets duty cycles, and end at {o_fw['cross']:.2f} against "
             f"{t_fw['cross']:.2f} there from {o_fw['same']:.2f} against {t_fw['same']:.2f} on "
             f"the training profiles; trained on duty cycles, their drop at constant speed is "
             f"{o_bw['drop']:+.2f} against {t_bw['drop']:+.2f}. By the phase of the duty-cycle "
             f"test windows (trained on `cruise`, same seeds):", "",
             "| features | " + " | ".join(h for _, h in phases) + " |",
             "|---|" + "---|" * len(phases)]
    for r in (t_fw, o_fw):
        lines.append(f"| {r['features']} | " + " | ".join(
            f"{r['cross_by_phase'][p]:.3f}" for p, _ in phases) + " |")
    lines += ["", f"Time-domain features trained at constant speed score "
              f"{t_fw['cross_by_phase']['accelerate']:.2f} on accelerating windows (chance "
              f"0.25), where every line has moved in frequency; the order-domain ones keep "
              f"{o_fw['cross_by_phase']['accelerate']:.2f} there and "
              f"{o_fw['cross_by_phase']['decelerate']:.2f} while decelerating "
              f"({len(d['rows'])} rows, {d['windows']} windows, seeds "
              f"{' '.join(map(str, SEEDS))}; `benchmarks/readme_tables.py` writes this block)."]
    return "\n".join(lines) + "\n"


def quickstart_pin_hole(dataset: Path, write_figure: bool = True) -> str:
    """The README's sentence on the pin-hole lines of the quickstart dataset, and its figure."""
    import numpy as np

    from rvfault.datasets.reader import read_runs, read_spectra
    from rvfault.dynamics.parts.kinematics import kinematics
    from rvfault.dynamics.presets import get_preset
    from rvfault.units import rpm_to_rad_s

    speed, start, top = 1000.0, 32.0, 400.0
    runs, manifest = read_runs(dataset)
    f, A, ids = read_spectra(dataset, "transmission_error")
    r = runs.set_index("run_id").loc[ids]

    def mean(c):
        return A[((r["label"] == c) & (r["speed_rpm"] == speed)).to_numpy()].mean(axis=0)

    d = 20 * np.log10(mean("pin_hole") / mean("healthy"))
    fp = kinematics(get_preset(manifest["reducer"]).design.geometry,
                    rpm_to_rad_s(speed)).pin_fault_hz
    at = []                                 # the largest difference within a line of each h·f_p
    for h in range(1, int(top // fp) + 1):
        i = int(np.argmin(np.abs(f - h * fp)))
        if h * fp >= start:
            at.append(float(d[max(i - 1, 0):i + 2].max()))
    if write_figure:
        from rvfault.cli import main

        out = ROOT / "docs" / "img" / "quickstart_healthy_vs_pin_hole.png"
        with contextlib.redirect_stdout(io.StringIO()):
            main(["plot", str(dataset), "--compare", "healthy", "pin_hole", "--channel",
                  "transmission_error", "--fmax", f"{top:g}", "--out", str(out), "--overwrite"])
    return ("The pin-hole units' transmission error carries a line at every multiple of the "
            f"pin-pass rate `z_g f_H` ({fp:.1f} Hz at {speed:g} rpm), {min(at):.0f}–"
            f"{max(at):.0f} dB above the healthy units' from {start:g} Hz up to {top:g} Hz "
            "(`benchmarks/readme_tables.py` writes this sentence and draws the figure with "
            "`rvfault plot datasets/quickstart --compare healthy pin_hole --channel "
            f"transmission_error --fmax {top:g}`):\n\n"
            f"![mean TE spectra of healthy and pin_hole units at {speed:g} rpm, and their "
            "difference](docs/img/quickstart_healthy_vs_pin_hole.png)\n")


BLOCKS = {"cross_profile": cross_profile, "quickstart_pin_hole": quickstart_pin_hole}
#: The dataset each block reads: (argument, scenario generated when it is not given).
SOURCES = {"cross_profile": ("dataset", "robot_cycle"),
           "quickstart_pin_hole": ("quickstart", "quickstart")}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dataset", type=Path, default=None,
                    help="the robot_cycle dataset (default: generate it in a temp dir)")
    ap.add_argument("--quickstart", type=Path, default=None,
                    help="the quickstart dataset (default: generate it in a temp dir)")
    ap.add_argument("--readme", type=Path, default=ROOT / "README.md")
    ap.add_argument("--check", action="store_true", help="compare, do not write")
    args = ap.parse_args(argv)
    text = args.readme.read_text(encoding="utf-8")
    names = [m.group(2) for m in BLOCK.finditer(text)]
    unknown = [n for n in names if n not in BLOCKS]
    if unknown:
        raise SystemExit(f"{args.readme}: unknown block(s) {unknown}; known: {list(BLOCKS)}")
    with tempfile.TemporaryDirectory() as tmp:
        datasets = {}
        for n in names:
            arg, scenario = SOURCES[n]
            if getattr(args, arg) is None and scenario not in datasets:
                from rvfault.datasets.generation import generate
                from rvfault.pipeline import resolve_scenario

                datasets[scenario] = Path(tmp) / scenario
                generate(resolve_scenario(scenario), datasets[scenario], jobs=2)
            datasets.setdefault(scenario, getattr(args, arg))
        new = {}
        for n in names:
            kw = {"write_figure": False} if args.check and n == "quickstart_pin_hole" else {}
            new[n] = BLOCKS[n](datasets[SOURCES[n][1]], **kw)
    out = BLOCK.sub(lambda m: m.group(1) + new[m.group(2)] + m.group(4), text)
    differ = [n for n in names if n in new and f"<!-- readme_tables: {n} -->\n{new[n]}<!--"
              not in text]
    if args.check:
        if differ:
            print(f"{args.readme}: block(s) {', '.join(differ)} differ from HEAD's runs; "
                  "run python benchmarks/readme_tables.py", file=sys.stderr)
            return 1
        print(f"{args.readme}: {len(names)} block(s) as HEAD produces them")
        return 0
    args.readme.write_text(out, encoding="utf-8")
    print(f"{args.readme}: {len(names)} block(s) written ({', '.join(differ) or 'unchanged'})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
