"""Regenerate the tables the README quotes from runs of HEAD, so that they cannot drift (issue 23).

Each block of the README between ``<!-- readme_tables: NAME -->`` and ``<!-- /readme_tables -->``
is what this script prints for NAME, numbers in the prose around a table included: the script
renders the whole block from one computation. ``--check`` compares instead of writing and exits
with 1 naming the blocks that differ (CI can run it after generating the datasets).

Blocks:

* ``cross_profile``: ``rvfault profile-benchmark`` of the ``robot_cycle`` dataset, seeds 0 1 2
  (mean and standard deviation over the seeds), its by-phase table and the sentences quoting
  them.

Usage::

    python benchmarks/readme_tables.py                       # generates robot_cycle in a temp dir
    python benchmarks/readme_tables.py --dataset datasets/robot_cycle --check

About 1 minute to generate ``robot_cycle`` and 30 s for the three seeds on 2 free cores.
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
             f"the training profiles; trained on duty cycles, they lose {o_bw['drop']:.2f} at "
             f"constant speed against {t_bw['drop']:.2f}. By the phase of the duty-cycle test "
             f"windows (trained on `cruise`, same seeds):", "",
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


BLOCKS = {"cross_profile": cross_profile}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dataset", type=Path, default=None,
                    help="the robot_cycle dataset (default: generate it in a temp dir)")
    ap.add_argument("--readme", type=Path, default=ROOT / "README.md")
    ap.add_argument("--check", action="store_true", help="compare, do not write")
    args = ap.parse_args(argv)
    text = args.readme.read_text(encoding="utf-8")
    names = [m.group(2) for m in BLOCK.finditer(text)]
    unknown = [n for n in names if n not in BLOCKS]
    if unknown:
        raise SystemExit(f"{args.readme}: unknown block(s) {unknown}; known: {list(BLOCKS)}")
    with tempfile.TemporaryDirectory() as tmp:
        dataset = args.dataset
        if dataset is None:
            from rvfault.datasets.generation import generate
            from rvfault.pipeline import resolve_scenario

            dataset = Path(tmp) / "robot_cycle"
            generate(resolve_scenario("robot_cycle"), dataset, jobs=2)
        new = {n: BLOCKS[n](dataset) for n in names}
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
