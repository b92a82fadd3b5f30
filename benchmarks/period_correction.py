"""Accuracy of the contact solver's default step against scipy, per period-correction limit.

For each reducer preset, two healthy units of its tolerance preset (``calibrated`` for rv81,
``paper`` for the paper's reducer) at 25 % and 100 % of the rated load, 1515 rpm: the fast solver
(Newmark, 25 µs, output 20 kHz) and ``solve_ivp`` LSODA (rtol 1e-9) integrate 20 ms from one
settled state of the run (:func:`rvfault.dynamics.checks.timing.settled_comparison`). Printed:
the relative rms error [%] of the dynamic parts of the sun-planet forces, the disc moments and
the TE, for period-correction limits ``ω h/2`` of 0.3, 0.57, 0.6 and 1.0, full band and in the band
below 4096 Hz (the anti-aliasing cutoff of a 10240 Hz dataset: what a dataset records; zero-phase
8th-order Butterworth applied to both solutions, the outer eighths of the window dropped).
This is how :attr:`rvfault.dynamics.presets.ReducerPreset.period_correction` was chosen.

Run: ``python benchmarks/period_correction.py [--preset rv81]`` (about 1 minute per preset).
"""

import argparse
import json

import numpy as np
import scipy.signal

from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.contact.solver import simulate_contact
from rvfault.dynamics.parts.parameters import paper_operating_point
from rvfault.dynamics.presets import get_preset, reducer_names
from rvfault.dynamics.checks.timing import dynamic_rel_error, settled_comparison
from rvfault.dynamics.defects.tolerances import draw_part_errors, get_tolerances

NAMES = ("mesh_force", "cycloid_moment", "transmission_error")
LIMITS = (0.3, 0.57, 0.6, 1.0)
BAND_HZ = 4096.0


def _band(x, fs):
    sos = scipy.signal.butter(8, BAND_HZ, fs=fs, output="sos")
    return scipy.signal.sosfiltfilt(sos, x, axis=-1)


def measure(preset_name: str, seeds=(5, 6), loads=(1.0, 0.25), duration=0.02) -> list:
    p = get_preset(preset_name)
    system = contact_system(p.design, p.stage)
    tol = get_tolerances("calibrated" if preset_name == "rv81" else "paper")
    w = paper_operating_point().input_speed
    rows = []
    for seed in seeds:
        unit = draw_part_errors(np.random.default_rng(seed), tol, p.design.geometry, fault="healthy")
        for load in loads:
            T = load * p.rated_input_torque
            c = settled_comparison(system, unit, T, duration)
            ref = c["reference"]
            pre = simulate_contact(system=system, errors=unit, input_torque=T, duration=0.05,
                                   substeps=4, channels=("transmission_error",))
            t0 = float(pre.t[-1])
            angle = lambda t, t0=t0: w * (t0 + np.asarray(t, dtype=float))  # noqa: E731
            for limit in LIMITS:
                fast = simulate_contact(system=system, errors=unit, input_torque=T,
                                        duration=duration, input_angle=angle,
                                        initial_state=pre.final_state, period_correction=limit)
                n = fast.t.size
                sl = slice(n // 8, n - n // 8)
                row = {"preset": preset_name, "seed": seed, "load": load, "limit": limit}
                for name in NAMES:
                    a, b = getattr(fast, name), getattr(ref, name)
                    row[name] = 100 * dynamic_rel_error(a, b)
                    row[name + "_in_band"] = 100 * dynamic_rel_error(
                        _band(a, fast.fs)[..., sl], _band(b, fast.fs)[..., sl])
                rows.append(row)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", choices=reducer_names(), action="append")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rows = [r for name in (args.preset or reducer_names()) for r in measure(name)]
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    print(f"{'preset':7s} {'seed':>4s} {'load':>5s} {'limit':>5s}  " + "  ".join(
        f"{n[:14]:>14s} {'<4.1kHz':>8s}" for n in NAMES) + "   [% rms of the dynamic part]")
    for r in rows:
        print(f"{r['preset']:7s} {r['seed']:4d} {r['load']:5.2f} {r['limit']:5.2f}  " + "  ".join(
            f"{r[n]:14.3f} {r[n + '_in_band']:8.3f}" for n in NAMES))


if __name__ == "__main__":
    main()
