"""Accuracy of the contact solver's default step over the benchmark's kinds of unit.

``rvfault bench`` measures the solver against scipy on one healthy unit per preset; this script
measures it where the benchmark dataset (``scenarios/benchmark.toml``) lives: rv81 units of the
``calibrated`` tolerance preset, every class, healthy and at 3x and 10x, at 25 % and 100 % of the
rated load, 1515 rpm. For each unit the run is pre-rolled 50 ms (4 substeps), then the fast
solver and ``solve_ivp`` LSODA (rtol 1e-9, :func:`rvfault.dynamics.contact.solver.
simulate_contact_reference`) integrate 10 ms from that state. Printed per unit: the fewest
loaded pins of a disc and its lift-off fraction, and the relative rms error [%] of the dynamic
parts of the sun-planet forces, the disc moments and the TE, on the benchmark dataset's contact
grid (20,480 Hz: ``CONTACT_GRID_FACTOR`` times its 10,240 Hz) for the default step (2 substeps:
24.4 µs) full band and below 4096 Hz (zero-phase 8th-order Butterworth on both solutions, the
outer eighths dropped: what a 10,240 Hz dataset records), and for 8 substeps (6.1 µs) full band.
The last lines give the largest of each column.

Run: ``python benchmarks/contact_accuracy.py [--json FILE]`` (about 4 minutes on one core).
"""

import argparse
import json

import numpy as np
import scipy.signal

from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.contact.solver import simulate_contact
from rvfault.dynamics.contact.reference import simulate_contact_reference
from rvfault.dynamics.parts.parameters import paper_operating_point
from rvfault.dynamics.presets import get_preset
from rvfault.dynamics.checks.timing import dynamic_rel_error
from rvfault.dynamics.defects.tolerances import draw_part_errors, get_tolerances

NAMES = ("mesh_force", "cycloid_moment", "transmission_error")
CLASSES = ("healthy", "pin_hole", "cycloid_pitch", "cycloid_runout", "carrier_hole",
           "bearing_runout")
BAND_HZ = 4096.0
FS = 20480.0


def _band(x, fs):
    sos = scipy.signal.butter(8, BAND_HZ, fs=fs, output="sos")
    return scipy.signal.sosfiltfilt(sos, x, axis=-1)


def measure_unit(system, unit, input_torque, speed, duration=0.01, settle=0.05) -> dict:
    """Errors [%] of one unit's run against the reference, default step and 8 substeps."""
    pre = simulate_contact(system=system, errors=unit, input_torque=input_torque,
                           duration=settle, substeps=4, channels=("transmission_error",),
                           fs=FS)
    t0 = float(pre.t[-1])

    def angle(t):
        return speed * (t0 + np.asarray(t, dtype=float))

    out = {}
    ref = None
    for sub in (2, 8):
        fast = simulate_contact(system=system, errors=unit, input_torque=input_torque,
                                duration=duration, input_angle=angle, fs=FS,
                                initial_state=pre.final_state, substeps=sub,
                                channels=NAMES + ("loaded_pins",))
        if ref is None:
            ref, _ = simulate_contact_reference(system, input_torque, unit, fast.t,
                                                method="LSODA", input_angle=angle,
                                                initial_state=pre.final_state)
            out["loaded_pins_min"] = float(fast.loaded_pins_min.min())
            out["liftoff_fraction"] = float(fast.liftoff_fraction.max())
        out.update(errors(fast, ref, sub, band=sub == 2))
    return out


def errors(fast, ref, sub: int, band: bool) -> dict:
    """Relative rms errors [%] of the dynamic parts of NAMES, keys ``name_sub`` (and, with
    ``band``, ``name_sub_band``: both solutions low-passed below BAND_HZ, outer eighths dropped)."""
    n = fast.t.size
    keep = slice(n // 8, n - n // 8)
    out = {}
    for name in NAMES:
        a, b = getattr(fast, name), getattr(ref, name)
        out[f"{name}_{sub}"] = 100 * dynamic_rel_error(a, b)
        if band:
            out[f"{name}_{sub}_band"] = 100 * dynamic_rel_error(_band(a, fast.fs)[..., keep],
                                                                _band(b, fast.fs)[..., keep])
    return out


def measure(seed: int = 11, severities=(3.0, 10.0), loads=(0.25, 1.0)):
    """Yield one row per unit and load (:func:`measure_unit` plus fault, severity, load)."""
    p = get_preset("rv81")
    system = contact_system(p.design, p.stage)
    tol = get_tolerances("calibrated")
    speed = paper_operating_point().input_speed
    for fault in CLASSES:
        for sev in ((1.0,) if fault == "healthy" else severities):
            unit = draw_part_errors(np.random.default_rng(seed), tol, p.design.geometry, fault=fault,
                             severity=sev)
            for load in loads:
                row = {"fault": fault, "severity": sev, "load": load}
                row.update(measure_unit(system, unit, load * p.rated_input_torque, speed))
                yield row


def _line(r) -> str:
    return (f"{r['fault']:15s} {r['severity']:4.0f}x {r['load']:4.2f} "
            f"pins>={r['loaded_pins_min']:2.0f} lift {r['liftoff_fraction']:.3f} | "
            + " ".join(f"{r[f'{n}_2']:6.2f}" for n in NAMES) + " | "
            + " ".join(f"{r[f'{n}_2_band']:6.2f}" for n in NAMES) + " | "
            + " ".join(f"{r[f'{n}_8']:6.2f}" for n in NAMES))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="also write the rows to this file")
    ap.add_argument("--seed", type=int, default=11)
    args = ap.parse_args()
    print("columns: sun-planet force, disc moments, TE; errors [%] of the dynamic parts")
    print(f"{'unit':15s} {'sev':>5s} {'load':>4s} {'':22s} | 24 us, full band     "
          f"| 24 us, below 4.1 kHz | 6.1 us, full band")
    rows = []
    for r in measure(args.seed):
        rows.append(r)
        print(_line(r), flush=True)
    for col in ("2", "2_band", "8"):
        worst = {n: max(r[f"{n}_{col}"] for r in rows) for n in NAMES}
        over = sum(any(r[f"{n}_{col}"] > 1.0 for n in NAMES) for r in rows)
        print(f"largest ({col}): " + ", ".join(f"{n} {v:.2f} %" for n, v in worst.items())
              + f"; units over 1 %: {over} of {len(rows)}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
