"""How much the pins' friction moves the reaction forces (issue 21: friction in the reactions).

For calibrated rv81 units at rated torque and speed (0.05 s with the preset's friction, the first
fifth dropped), from the kernel's own states: each disc's pin resultant on the housing, its
normal part (the numpy contact law on the same states) and the friction part (the rest); the
main bearing reaction with the pins' friction and without it (the pins' friction on both discs
subtracted), its mean magnitude, its dynamic rms, and the rms of the dynamic change.

    python benchmarks/friction_reactions.py [--seeds 1 2 3]
"""

from __future__ import annotations

import argparse

import numpy as np

from rvfault.dynamics.checks.timing import typical_unit
from rvfault.dynamics.contact.errors import pack_errors
from rvfault.dynamics.contact.model import contact_system, state_pin_loads
from rvfault.dynamics.contact.solver import simulate_contact
from rvfault.dynamics.presets import get_preset
from rvfault.units import rpm_to_rad_s


def _rms(x):
    x = x - x.mean()
    return float(np.sqrt(np.mean(np.abs(x) ** 2)))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    args = ap.parse_args(argv)
    p = get_preset("rv81")
    system = contact_system(p.design, p.stage)
    g = system.geometry
    torque, speed = p.rated_input_torque, rpm_to_rad_s(p.rated_input_speed_rpm)
    print("| unit seed | pin resultant per disc [N] | its friction part | main bearing |F| "
          "[N] | friction part of it [N] | dynamic rms without / with [N] | rms of the "
          "dynamic change [N] |")
    print("|---|---|---|---|---|---|---|")
    for seed in args.seeds:
        unit = typical_unit(g, np.random.default_rng(seed))
        r = simulate_contact(system=system, input_torque=torque, input_speed=speed,
                             errors=unit, duration=0.05, friction=p.friction,
                             channels=("angle", "velocity", "pin_force_resultant",
                                       "main_bearing_force"))
        f, _, normal = state_pin_loads(system, pack_errors(unit, g), speed * r.t,
                                       r.angle[0], r.velocity[0])
        on_discs = (np.moveaxis(f, 0, 1) * normal).sum(-1)          # normal forces (n_d, T)
        pr = r.pin_force_resultant[0, :, 0] + 1j * r.pin_force_resultant[0, :, 1]
        traction = -pr - on_discs                                     # friction on each disc
        mb = r.main_bearing_force[0, 0] + 1j * r.main_bearing_force[0, 1]
        i0 = len(r.t) // 5
        mb_without = mb - traction.sum(0)
        print(f"| {seed} | {np.abs(pr[:, i0:]).mean():.0f} | "
              f"{np.abs(traction[:, i0:]).mean() / np.abs(on_discs[:, i0:]).mean():.3f} | "
              f"{np.abs(mb_without[i0:]).mean():.0f} | {np.abs(traction.sum(0)[i0:]).mean():.1f} "
              f"| {_rms(mb_without[i0:]):.1f} / {_rms(mb[i0:]):.1f} | "
              f"{_rms(traction.sum(0)[i0:]):.1f} |")


if __name__ == "__main__":
    main()
