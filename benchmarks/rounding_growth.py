"""How a rounding-level difference grows over a record: is the contact dynamics chaotic?

Bit-identity of the kernel holds for one CPU and numba version (fast math lets LLVM choose the
code for the host), so a dataset generated on another machine differs from ours in the last
bits from the first step on. What that does to a record depends on the dynamics: in a chaotic
system a difference of 1e-16 grows exponentially until the two records are unrelated in
detail; in a stable one it stays at the level of the rounding.

This script starts the datasets' reducer (rv81, four healthy units of the ``calibrated``
tolerances, the preset's friction, 1,000 rpm, the datasets' lightest load 25 % where the pins
lift off most) from a settled state, and again from the same state with every coordinate
multiplied by ``1 + 1e-15 ξ`` (ξ standard normal): a difference of the size a different CPU's
rounding makes. It prints, for windows at the start, the middle and the end of the record, the
largest difference of the two runs over the dynamic rms of the channel (TE, the discs' pin
moments, the sun-planet forces).

    python benchmarks/rounding_growth.py [--duration 12.15] [--load 0.25] [--json F]

The default duration is the benchmark dataset's record (2.5 output revolutions at 1,000 rpm).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.contact.solver import FORCE_CHANNELS, simulate_contact
from rvfault.dynamics.defects.tolerances import draw_part_errors, get_tolerances
from rvfault.dynamics.presets import get_preset
from rvfault.units import rpm_to_rad_s

CHANNELS = ("transmission_error", "cycloid_moment", "mesh_force")


def growth(duration: float = 12.15, load: float = 0.25, rel: float = 1e-15,
           windows: int = 5, seed: int = 0) -> dict:
    """Largest difference / dynamic rms per channel in ``windows`` windows of a tenth of the
    record, spread from its start to its end (see the module docstring)."""
    p = get_preset("rv81")
    system = contact_system(p.design, p.stage)
    tol = get_tolerances("calibrated")
    units = [draw_part_errors(np.random.default_rng(seed + i), tol, p.design.geometry)
             for i in range(4)]
    kw = dict(system=system, errors=units, input_torque=load * p.rated_input_torque,
              input_speed=rpm_to_rad_s(1000.0), channels=FORCE_CHANNELS, friction=p.friction)
    q0, v0 = simulate_contact(duration=0.05, **kw).final_state                 # settle
    xi = np.random.default_rng(seed + 99).standard_normal(q0.shape)
    a = simulate_contact(duration=duration, initial_state=(q0, v0), **kw)
    b = simulate_contact(duration=duration, initial_state=(q0 * (1.0 + rel * xi), v0), **kw)
    out = {"duration_s": duration, "load": load, "relative_perturbation": rel, "units": 4,
           "windows": []}
    n = a.transmission_error.shape[-1]
    w = n // 10
    for start in np.linspace(0, n - w, windows).astype(int):
        row = {"t_start_s": float(start / n * duration)}
        for name in CHANNELS:
            x = getattr(a, name)[..., start:start + w]
            y = getattr(b, name)[..., start:start + w]
            dyn = np.sqrt(np.mean((x - x.mean(axis=-1, keepdims=True)) ** 2))
            row[name] = float(np.max(np.abs(x - y)) / dyn)
        out["windows"].append(row)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=12.15)
    ap.add_argument("--load", type=float, default=0.25)
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    res = growth(args.duration, args.load)
    print(f"rv81, 4 calibrated healthy units, {100 * args.load:g} % load, 1000 rpm, friction; "
          f"start state x (1 + {res['relative_perturbation']:g} ξ): largest difference / "
          "dynamic rms")
    print("t [s]   " + "  ".join(f"{c:>20s}" for c in CHANNELS))
    for row in res["windows"]:
        print(f"{row['t_start_s']:6.2f}  " + "  ".join(f"{row[c]:20.2e}" for c in CHANNELS))
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
