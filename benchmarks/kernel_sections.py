"""Where the contact kernel's step spends its time, section by section (cycle counters).

numba compiles the step into one function, so a profiler sees one call. This script makes an
instrumented copy of the package in a temporary directory: around each section of
``rvfault/dynamics/contact/_kernel.py`` listed in :data:`SECTIONS` it reads the CPU's time-stamp
counter (``llvm.readcyclecounter``, a few tens of cycles) and adds the difference to that
section's total; the whole time loop is counted too. The copy is compiled once and run on the
workload below; each section's share is its count over the loop's. What no section covers (the
Newmark update, the mesh stiffness and Woodbury pieces, the bookkeeping) is the remainder. The
counters cost time themselves: the plain kernel runs beside the instrumented one (one core
each, so that a slow spell of the machine meets both) and both kernel times are printed; the
shares are of the instrumented loop.

The workloads (:data:`MODES`) are the benchmark scenario's setting (rv81 with the rig's drive
line, the solver channels and coordinates every sensor channel needs, a 20,480 Hz grid): 16
healthy units of the ``calibrated`` tolerances at rated torque and 1,500 rpm, with the preset's
friction (as the datasets) and without; and the batch ``rvfault bench`` times for
``contact_run_s_per_s`` (paper reducer, force channels, frictionless). Each share is the median
over ``--repeat`` batches.

    python benchmarks/kernel_sections.py [--repeat 3] [--duration 0.5] [--json F]

About 2 minutes (one compile of the kernel, then the batches).
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
KERNEL = Path("rvfault/dynamics/contact/_kernel.py")

#: (name, context, first line, last line): the section is the first ``first`` line after the
#: line ``context`` through the first ``last`` line after it (lines compared stripped).
SECTIONS = (
    ("pin geometry (once per step, shared by the runs)",
     "kmesh[j] = kk", "for k in range(nd):", "lobe[k, i] = jj"),
    ("the run's part errors and error forces",
     "# ---- errors of this run at this step",
     "mx = main_err[r, 0] * cH - main_err[r, 1] * sH",
     "eps_mesh[j] = (sx - hx - mx - px) * lx + (sy - hy - my - py) * ly"),
    ("pin gaps with the run's errors (flank profiles, local faults)",
     "eps_mesh[j] = (sx - hx - mx - px) * lx + (sy - hy - my - py) * ly",
     "for k in range(nd):", "sph[k, i], pin_gap, spall)"),
    ("load vector",
     "# load (its time history) and the rigid-body inertia load −Θ̈_in J ρ",
     "for i in range(n):", "F[orb_nz[j, k, p]] += wo * orb_vec[j, k, orb_nz[j, k, p]]"),
    ("friction condensation, once per step (friction only)",
     "_woodbury(kmesh, k_mean, Gaa, Gab, Gbb, Za, Zb, P, Pinv, Pwork, PG, W, H)", "if fon:",
     "_condense(P, f_Gae, f_Ze, Za, f_Gbe, f_BZa, PGe, Ve_s, Hc_s)"),
    ("friction weights (friction only)",
     "F[i] += f_fb[r, i]", "if m > 0:", "fwl[k, i] = sg_ * flq[k, i]"),
    ("linear predictor (dense n x n products)",
     "# ---- Newmark step: A q = F + M(4/h² q + 4/h v + a) + C(2/h q + v)",
     "for i in range(n):", "s[k] = s_old[r, k] + h * sd_old[r, k]"),
    ("pin loads, each Newton iteration",
     "it += 1", "for k in range(nd):", "dMs[k] += ck * 4.0 / (h * h)"),
    ("Newton residual, Jacobian and solve",
     "dMs[k] += ck * 4.0 / (h * h)", "scale = 0.0", "_solve_small(Jf, gv)"),
    ("contact-state check after the first Newton step",
     "# piecewise linear: the first step is exact if no pair changed state",
     "same = True", "break"),
    ("friction after the step: the pins (friction only)",
     "th_d = f_speed[m]", "p_pin = 0.0", "pf[nz + k] = g_c"),
    ("friction after the step: bearings and mesh (friction only)",
     "pf[nz + k] = g_c", "for j in range(nc):", "f_loss[r, 4] = Mb * tb * wb"),
    ("output samples (every substeps-th step)",
     "# ---- outputs", "o = m // substeps", "out_sun[r, 1, o] = syr"),
)


INTRINSIC = """

from numba.core import cgutils as _cgutils, types as _types  # noqa: E402
from numba.extending import intrinsic as _intrinsic  # noqa: E402
from llvmlite import ir as _ir  # noqa: E402


@_intrinsic
def _rdtsc(typingctx):
    def codegen(context, builder, signature, args):
        fn = _cgutils.get_or_insert_function(builder.module,
                                             _ir.FunctionType(_ir.IntType(64), []),
                                             "llvm.readcyclecounter")
        return builder.call(fn, [])
    return _types.int64(), codegen
"""


def _find(lines, text, start):
    for i in range(start, len(lines)):
        if lines[i].strip() == text:
            return i
    raise SystemExit(f"kernel_sections: no line {text!r} after line {start + 1} of {KERNEL}; "
                     f"fix: update SECTIONS to the kernel's current text")


def _block(lines, context, first, last):
    """Line indices (a, b) of a section and its indentation; checks it is whole statements."""
    c = _find(lines, context, 0)
    a = _find(lines, first, c + 1)
    b = _find(lines, last, a)
    ind = len(lines[a]) - len(lines[a].lstrip())
    for x in lines[a:b + 1]:
        if x.strip() and len(x) - len(x.lstrip()) < ind:
            raise SystemExit(f"kernel_sections: lines {a + 1}-{b + 1} of {KERNEL} are not one "
                             "block; fix: SECTIONS")
    nxt = next((x for x in lines[b + 1:] if x.strip() and not x.strip().startswith("#")), "")
    if len(nxt) - len(nxt.lstrip()) > ind:
        raise SystemExit(f"kernel_sections: the section ending at line {b + 1} of {KERNEL} "
                         "cuts a block; fix: SECTIONS")
    return a, b, ind


def instrumented_source(source: str, sections=SECTIONS) -> str:
    """The kernel's source with a cycle counter around each section and the time loop; the
    kernel prints the counts (``RVF_SECTION i cycles``, i = -1 the loop) when it returns."""
    lines = source.split("\n")
    blocks = sorted((_block(lines, *s[1:]) + (i,) for i, s in enumerate(sections)),
                    reverse=True)
    for (a, b, ind, i), (a2, b2, _, _) in zip(blocks, blocks[1:]):
        if a <= b2:
            raise SystemExit(f"kernel_sections: sections {sections[i][0]!r} and the one before "
                             "it overlap; fix: SECTIONS")
    for a, b, ind, i in blocks:                 # bottom up: the indices above stay valid
        pad = " " * ind
        lines[b + 1:b + 1] = [f"{pad}_acc[{i}] += _rdtsc() - _t{i}"]
        lines[a:a] = [f"{pad}_t{i} = _rdtsc()"]
    loop = "    for m in range(n_steps + 1):"
    k = lines.index(loop)
    end = lines.index("    out.stats[0] = it_max")
    lines[end:end] = ["    _acc[-1] += _rdtsc() - _tloop",
                      "    for _s in range(_acc.shape[0]):",
                      "        print('RVF_SECTION', _s if _s < _acc.shape[0] - 1 else -1,",
                      "              _acc[_s])"]
    lines[k:k] = [f"    _acc = np.zeros({len(sections) + 1}, dtype=np.int64)",
                  "    _tloop = _rdtsc()"]
    out = "\n".join(lines)
    anchor = "from numba import njit\n"
    out = out.replace(anchor, anchor + INTRINSIC, 1)
    ast.parse(out)
    return out


def _copy(dst: Path, source: str) -> Path:
    """The package copied to ``dst`` with ``source`` as its kernel."""
    shutil.copytree(ROOT / "rvfault", dst / "rvfault",
                    ignore=shutil.ignore_patterns("__pycache__"))
    (dst / KERNEL).write_text(source)
    return dst


#: Runs in each workload's batch.
RUNS = 16
#: The workloads, column by column: the benchmark scenario's setting without and with friction,
#: and ``rvfault bench``'s ``contact_run_s_per_s`` batch.
MODES = (("frictionless", "benchmark setting, frictionless"),
         ("friction", "benchmark setting, with friction"),
         ("bench", "rvfault bench (paper reducer)"))


def _workload(mode: str, duration: float):
    """``mode`` "frictionless" / "friction": the benchmark scenario's setting (rv81 with the
    rig's drive line, the solver channels and coordinates every sensor channel needs, a 20,480 Hz
    grid) for 16 healthy units of the ``calibrated`` tolerances at rated torque and 1,500 rpm;
    "bench": the batch of ``rvfault bench``'s ``contact_run_s_per_s`` (16 paper-reducer units
    with the typical 2 µm errors on the force channels, frictionless)."""
    import numpy as np

    if mode == "bench":
        from rvfault.dynamics.checks.timing import typical_unit
        from rvfault.dynamics.contact.model import contact_system
        from rvfault.dynamics.contact.solver import FORCE_CHANNELS

        system = contact_system()
        rng = np.random.default_rng(0)
        return dict(system=system, errors=[typical_unit(system.geometry, rng) for _ in range(RUNS)],
                    duration=duration, channels=FORCE_CHANNELS)

    from rvfault.dynamics.contact.model import contact_system
    from rvfault.dynamics.defects.tolerances import draw_part_errors, get_tolerances
    from rvfault.dynamics.drive.lines import drive_line_of
    from rvfault.dynamics.presets import get_preset
    from rvfault.rig.record import contact_groups, sensor_dofs
    from rvfault.rig.sensors import SENSOR_CHANNELS
    from rvfault.units import rpm_to_rad_s

    p = get_preset("rv81")
    line = drive_line_of(p, "rig")
    system = contact_system(p.design, p.stage, line)
    tol = get_tolerances("calibrated")
    units = [draw_part_errors(np.random.default_rng(i), tol, p.design.geometry)
             for i in range(RUNS)]
    return dict(system=system, errors=units, input_torque=p.rated_input_torque,
                input_speed=rpm_to_rad_s(1500.0), duration=duration, fs=20480.0,
                channels=contact_groups(SENSOR_CHANNELS, line),
                dofs=sensor_dofs(p.design.geometry.n_discs, line),
                friction=p.friction if mode == "friction" else None)


def _worker(mode: str, repeat: int, duration: float) -> None:
    """Run in the instrumented copy: the batches, their counts on stdout (one line each)."""
    from rvfault.dynamics.contact.solver import simulate_contact

    kw = _workload(mode, duration)
    simulate_contact(**{**kw, "errors": kw["errors"][:1], "duration": 0.002})  # compile / load
    print("RVF_BATCH", flush=True)
    for _ in range(repeat):
        r = simulate_contact(**kw)
        print("RVF_CPU", r.meta["kernel_cpu_s"], flush=True)
        print("RVF_STEPS", len(kw["errors"]) * round(kw["duration"] / r.meta["h"]), flush=True)
        print("RVF_BATCH", flush=True)


def _counts(text: str) -> list[dict]:
    """The counts of each batch from the worker's output (numba prints them from the kernel)."""
    batches, cur = [], {}
    for line in text.splitlines():
        parts = line.split()
        if parts[:1] == ["RVF_SECTION"]:
            cur[int(parts[1])] = float(parts[2])
        elif parts[:1] == ["RVF_CPU"]:
            cur["cpu"] = float(parts[1])
        elif parts[:1] == ["RVF_STEPS"]:
            cur["steps"] = float(parts[1])
        elif parts[:1] == ["RVF_BATCH"]:
            batches.append(cur)
            cur = {}
    return batches[1:]                          # the first is the warm-up's


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--duration", type=float, default=0.5)
    ap.add_argument("--json")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--cpu", type=int, default=-1, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        if args.cpu >= 0:
            os.sched_setaffinity(0, {args.cpu})
        _worker(args.worker, args.repeat, args.duration)
        return 0
    source = (ROOT / KERNEL).read_text()
    t0 = time.perf_counter()
    res = {"repeat": args.repeat, "duration_s": args.duration, "runs": RUNS, "modes": {}}
    with tempfile.TemporaryDirectory(prefix="rvfault-sections-") as tmp:
        tree = _copy(Path(tmp) / "tree", instrumented_source(source))
        cpus = sorted(os.sched_getaffinity(0))

        def start(path, mode, cpu):
            return subprocess.Popen([sys.executable, __file__, "--worker", mode, "--repeat",
                                     str(args.repeat), "--duration", str(args.duration),
                                     "--cpu", str(cpu)],
                                    env={**os.environ, "PYTHONPATH": str(path)}, cwd=path,
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

        def done(proc):
            out, err = proc.communicate()
            if proc.returncode != 0:
                raise SystemExit(f"kernel_sections: a worker failed: "
                                 f"{err.strip().splitlines()[-1:]}")
            return _counts(out)

        for mode, _ in MODES:
            # the instrumented and the plain kernel side by side, one core each (when there
            # are two), so that a slow spell of the machine meets both
            pi = start(tree, mode, cpus[0])
            pp = start(ROOT, mode, cpus[-1])
            batches, plain_b = done(pi), done(pp)
            plain = statistics.median(b["cpu"] for b in plain_b)
            shares, cycles = {}, {}
            for i, (name, *_) in enumerate(SECTIONS):
                vals = [b[i] / b[-1] for b in batches]
                # the friction sections only where friction runs (not in "bench" either)
                if mode == "friction" or "friction only" not in name:
                    shares[name] = statistics.median(vals)
                    cycles[name] = statistics.median(b[i] / b["steps"] for b in batches)
            inst = statistics.median(b["cpu"] for b in batches)
            res["modes"][mode] = {"shares": shares, "cycles_per_run_step": cycles,
                                  "loop_cycles_per_run_step": statistics.median(
                                      b[-1] / b["steps"] for b in batches),
                                  "rest": 1.0 - sum(shares.values()),
                                  "loop_cycles": [b[-1] for b in batches],
                                  "kernel_cpu_s_instrumented": inst,
                                  "kernel_cpu_s_plain": plain,
                                  "run_s_per_cpu_s_plain": RUNS * args.duration / plain}
    res["wall_s"] = time.perf_counter() - t0
    print("Share of the time loop (time-stamp counter cycles per run and step)")
    print()
    print("| section | " + " | ".join(label for _, label in MODES) + " |")
    print("|---|" + "---:|" * len(MODES))
    ms = [res["modes"][mode] for mode, _ in MODES]
    for name, *_ in SECTIONS:
        cells = [f"{100 * m['shares'][name]:.1f} % ({m['cycles_per_run_step'][name]:.0f})"
                 if name in m["shares"] else "–" for m in ms]
        print(f"| {name} | " + " | ".join(cells) + " |")
    print("| the rest (Newmark update, mesh stiffness, bookkeeping, the counters) | "
          + " | ".join(f"{100 * m['rest']:.1f} % ({m['rest'] * m['loop_cycles_per_run_step']:.0f})"
                       for m in ms) + " |")
    print("| the time loop | "
          + " | ".join(f"100 % ({m['loop_cycles_per_run_step']:.0f})" for m in ms) + " |")
    for mode, m in res["modes"].items():
        print(f"{mode}: kernel {m['kernel_cpu_s_plain']:.3f} s CPU for {RUNS} x {args.duration:g} s "
              f"({m['run_s_per_cpu_s_plain']:.1f} run-s per CPU-s), instrumented "
              f"{m['kernel_cpu_s_instrumented']:.3f} s (the counters' cost: "
              f"{100 * (m['kernel_cpu_s_instrumented'] / m['kernel_cpu_s_plain'] - 1):.0f} %)")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
