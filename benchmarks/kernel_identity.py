"""Bit-identity check of the compiled contact kernel: every output array of a varied batch.

Runs the contact solver on units that reach every branch of the kernel (part errors, a lift-off
unit, each local fault: worn and missing pin, lobe spall, crank and main bearing defects, sun
and planet tooth cracks; a speed and load profile whose load changes sign; the paper reducer and
rv81; rv81 with the preset's friction, at constant speed and under that profile; every channel
and the bench's force channels alone) and writes every output array, or
compares them with ``np.array_equal`` against a file written by another version of the code:

    PYTHONPATH=/old/tree python benchmarks/kernel_identity.py --save /tmp/old.npz
    PYTHONPATH=/new/tree python benchmarks/kernel_identity.py --compare /tmp/old.npz

Without an argument it prints one SHA-256 per case (what ``tests/dynamics/
test_kernel_identity.py`` stores). Bit-identity holds on one machine and numba version (fastmath
lets LLVM pick the vector width of the host CPU).
"""

from __future__ import annotations

import argparse
import hashlib
import sys

import numpy as np

from rvfault.dynamics.checks.timing import typical_unit
from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.contact.solver import CONTACT_CHANNELS, FORCE_CHANNELS, simulate_contact
from rvfault.dynamics.defects.local_faults import LocalFault
from rvfault.dynamics.defects.unit_errors import UnitErrors
from rvfault.dynamics.parts.parameters import paper_operating_point

FAULTS = (
    LocalFault("pin_missing", 1.0, index=7),
    LocalFault("pin_wear", 10.0, index=3, flank="drive"),
    LocalFault("lobe_spall", 1200.0, index=11, disc=1, position=1.5),
    LocalFault("crank_bearing_outer", 500.0, index=1, position=0.1, slip=0.015, phase=0.3,
               seed=4),
    LocalFault("crank_bearing_inner", 500.0, index=2, position=0.0, slip=0.01, phase=0.1,
               seed=3),
    LocalFault("main_bearing_outer", 800.0, position=0.2, slip=0.01, phase=0.05, seed=5),
    LocalFault("planet_tooth_crack", 0.4, index=1, position=5.0),
    LocalFault("sun_tooth_crack", 0.4, position=2.0),
)


def units(system, seed: int = 0):
    """(units, torques): 3 typical units, a lift-off unit at 25 % load, one per local fault on
    a typical unit, and a pin fault with a crack in one unit."""
    g = system.geometry
    rng = np.random.default_rng(seed)
    T = paper_operating_point().input_torque
    out = [typical_unit(g, rng) for _ in range(3)]
    torques = [T, 0.5 * T, T]
    # a 150 µm once-per-revolution pin pitch error at 25 % load: disc 1 lifts off the pins
    gam = 2 * np.pi * np.arange(g.n_pins) / g.n_pins
    out.append(UnitErrors.zero_for(g).replace(
        pin_tangential=150e-6 * np.sin(gam + 0.4) + rng.normal(0, 5e-6, g.n_pins)))
    torques.append(0.25 * T)
    for f in FAULTS:
        out.append(typical_unit(g, rng).replace(local_faults=(f,)))
        torques.append(T)
    out.append(typical_unit(g, rng).replace(local_faults=(FAULTS[0], FAULTS[6])))
    torques.append(0.7 * T)
    return out, np.array(torques)


def _profile_angle(w):
    def angle(t):
        t = np.asarray(t, dtype=float)
        return w * (t + 0.5 * 4.0 * t ** 2)

    angle.acceleration = lambda t: w * 4.0 + 0.0 * np.asarray(t, dtype=float)
    return angle


def cases(duration: float = 0.06):
    """Name -> result of every case (a dict of arrays)."""
    from rvfault.dynamics.presets import get_preset

    paper = contact_system()
    p81 = get_preset("rv81")
    rv81 = contact_system(p81.design, p81.stage)
    w = paper_operating_point().input_speed
    out = {}
    for name, system in (("paper", paper), ("rv81", rv81)):
        us, T = units(system)
        if name == "rv81":
            T = T * p81.rated_input_torque / paper_operating_point().input_torque
        out[f"{name}_all"] = simulate_contact(system=system, errors=us, input_torque=T,
                                              duration=duration, channels=CONTACT_CHANNELS)
        out[f"{name}_force"] = simulate_contact(system=system, errors=us, input_torque=T,
                                                duration=duration, channels=FORCE_CHANNELS)
        out[f"{name}_fine"] = simulate_contact(system=system, errors=us[3:8], input_torque=T[3:8],
                                               duration=duration / 3, substeps=8,
                                               channels=CONTACT_CHANNELS, period_correction=False)
    # friction (the rv81 preset's coefficients): every channel, and a profile whose load
    # changes sign (the friction signs turn)
    us, T = units(rv81)
    T = T * p81.rated_input_torque / paper_operating_point().input_torque
    out["rv81_friction_all"] = simulate_contact(system=rv81, errors=us, input_torque=T,
                                                duration=duration, channels=CONTACT_CHANNELS,
                                                friction=p81.friction)
    out["rv81_friction_profile"] = simulate_contact(
        system=rv81, errors=us[:6], input_torque=T[0], duration=duration,
        input_angle=_profile_angle(w), load_scale=lambda t: np.cos(2 * np.pi * 20.0 * t),
        channels=CONTACT_CHANNELS, dofs=("carrier", "disc1_radial", "input_shaft"),
        friction=p81.friction)
    us, T = units(paper)
    out["paper_profile"] = simulate_contact(
        system=paper, errors=us[:6], input_torque=T[0], duration=duration,
        input_angle=_profile_angle(w), load_scale=lambda t: np.cos(2 * np.pi * 20.0 * t),
        channels=CONTACT_CHANNELS, dofs=("carrier", "disc1_radial", "input_shaft"))
    return out


def arrays(result) -> dict:
    """Every array of a result: its channels, summaries and final state."""
    d = {}
    for k, v in vars(result).items():
        if isinstance(v, np.ndarray):
            d[k] = v
        elif k == "final_state" and v is not None:
            d["final_q"], d["final_v"] = v
    for k in ("newton_iterations_max", "newton_iterations_mean"):
        d[k] = np.array(result.meta[k])
    return d


def digest(result) -> str:
    h = hashlib.sha256()
    for k, v in sorted(arrays(result).items()):
        h.update(k.encode())
        h.update(np.ascontiguousarray(v).tobytes())
    return h.hexdigest()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--save")
    ap.add_argument("--compare")
    args = ap.parse_args(argv)
    res = cases()
    if args.save:
        np.savez(args.save, **{f"{c}:{k}": v for c, r in res.items()
                               for k, v in arrays(r).items()})
    if args.compare:
        ref = np.load(args.compare)
        bad = 0
        n = 0
        for c, r in res.items():
            for k, v in arrays(r).items():
                n += 1
                key = f"{c}:{k}"
                if key not in ref:
                    print("missing in reference:", key)
                    bad += 1
                elif not np.array_equal(ref[key], v):
                    a = ref[key]
                    diff = np.nanmax(np.abs(a - v)) / max(np.nanmax(np.abs(a)), 1e-300)
                    print(f"DIFFERENT {key}: max rel {diff:.3g}")
                    bad += 1
        print(f"{n - bad} of {n} arrays bit-identical")
        return 1 if bad else 0
    if not (args.save or args.compare):
        for c, r in res.items():
            print(c, digest(r))
    return 0


if __name__ == "__main__":
    sys.exit(main())
