"""Accuracy of the contact solver's default step in lift-off episodes of a dataset's runs.

For each run id given, the run's unit is drawn again from the dataset's seeds (the runs table:
root seed, unit id, class, severity; reducer preset rv81 with the calibrated tolerances, as in
``scenarios/benchmark.toml``), the run is simulated for 4 s at its speed and load to find the
first step where a disc carries no pin, pre-rolled (4 substeps) to 4 ms before it, and then 10 ms
are integrated by the fast solver and by ``solve_ivp`` LSODA (rtol 1e-9) from that state, on the
dataset's 20,480 Hz contact grid. Printed per run: the fraction of the window a disc is free,
the relative rms error [%] of the dynamic parts of the sun-planet forces, the disc moments and
the TE for the default step (24.4 µs) full band and below 4096 Hz (as in
``benchmarks/contact_accuracy.py``) and for 16 substeps (3.05 µs), and the rms of the sun-planet
force's dynamic part [N].

Run: ``python benchmarks/liftoff_accuracy.py DATASET RUN_ID [RUN_ID ...]`` (about 40 s per run
on one core), e.g. on the benchmark dataset ``484 526 1071 71`` (healthy, cycloid pitch 3x,
carrier hole 6x, cycloid runout 3x, all at 25 % load: the classes whose discs lift off).
"""

import argparse
import glob
import os

import numpy as np
import pandas as pd

from contact_accuracy import FS, NAMES, errors
from rvfault.datasets.batch import unit_seed
from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.contact.solver import simulate_contact
from rvfault.dynamics.contact.reference import simulate_contact_reference
from rvfault.dynamics.presets import get_preset
from rvfault.dynamics.defects.tolerances import draw_part_errors, get_tolerances


def measure_run(system, preset, row, tol, window=0.01, lead=0.004, scan=4.0) -> dict | None:
    """Errors [%] in the first lift-off episode of one run (None if no disc lifts off)."""
    fault = row["label"]
    unit = draw_part_errors(np.random.default_rng(unit_seed(int(row["root_seed"]), int(row["unit_id"]))),
                     tol, preset.design.geometry, fault=fault,
                     severity=float(row["severity"]) if fault != "healthy" else 1.0)
    T, w = float(row["input_torque_Nm"]), float(row["input_speed_rad_s"])
    first = simulate_contact(system=system, errors=unit, input_torque=T, input_speed=w,
                             duration=scan, fs=FS, channels=("loaded_pins",))
    off = (first.loaded_pins[0] == 0).any(axis=0)
    if not off.any():
        return None
    t_lift = float(first.t[np.argmax(off)])
    pre = simulate_contact(system=system, errors=unit, input_torque=T, input_speed=w,
                           duration=max(t_lift - lead, 0.01), substeps=4, fs=FS,
                           channels=("transmission_error",))
    t0 = float(pre.t[-1])

    def angle(t):
        return w * (t0 + np.asarray(t, dtype=float))

    out = {"run_id": int(row["run_id"]), "fault": fault, "severity": float(row["severity"]),
           "speed_rpm": float(row["speed_rpm"]), "t_liftoff_s": t_lift}
    ref = None
    for sub in (2, 16):
        fast = simulate_contact(system=system, errors=unit, input_torque=T, duration=window,
                                input_angle=angle, initial_state=pre.final_state, fs=FS,
                                substeps=sub, channels=NAMES + ("loaded_pins",))
        if ref is None:
            ref, _ = simulate_contact_reference(system, T, unit, fast.t, method="LSODA",
                                                input_angle=angle,
                                                initial_state=pre.final_state)
            out["liftoff_fraction"] = float(fast.liftoff_fraction.max())
            m = ref.mesh_force[0]
            out["mesh_dynamic_rms_n"] = float(np.std(m - m.mean(axis=-1, keepdims=True)))
        out.update(errors(fast, ref, sub, band=sub == 2))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset")
    ap.add_argument("run_ids", type=int, nargs="+")
    args = ap.parse_args()
    files = sorted(glob.glob(os.path.join(args.dataset, "runs", "*.parquet")))
    if not files:
        raise SystemExit(f"error: {args.dataset}: no runs table (runs/*.parquet); "
                         "give a dataset directory made by rvfault generate")
    runs = pd.concat([pd.read_parquet(f) for f in files]).set_index("run_id", drop=False)
    p = get_preset("rv81")
    system = contact_system(p.design, p.stage)
    tol = get_tolerances("calibrated")
    print("columns: sun-planet force, disc moments, TE; errors [%] of the dynamic parts")
    for rid in args.run_ids:
        if rid not in runs.index:
            raise SystemExit(f"error: run {rid} is not in {args.dataset}; give one of its run ids")
        r = measure_run(system, p, runs.loc[rid], tol)
        if r is None:
            print(f"run {rid}: no disc lifts off in the first 4 s")
            continue
        print(f"run {rid:5d} {r['fault']:14s} {r['severity']:4.0f}x {r['speed_rpm']:5.0f} rpm "
              f"free {r['liftoff_fraction']:.3f} | 24 us "
              + " ".join(f"{r[f'{n}_2']:5.2f}" for n in NAMES) + " | <4.1 kHz "
              + " ".join(f"{r[f'{n}_2_band']:5.2f}" for n in NAMES) + " | 3 us "
              + " ".join(f"{r[f'{n}_16']:6.3f}" for n in NAMES)
              + f" | dynamic part {r['mesh_dynamic_rms_n']:.2f} N rms", flush=True)


if __name__ == "__main__":
    main()
