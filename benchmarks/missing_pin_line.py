"""A missing pin's transmission-error line against a healthy unit's own line at the same order.

rv81, ``calibrated`` tolerances, quasi-static TE over one output revolution (1024 angles) at
25 % of the rated torque, of healthy units and of the same units with one pin missing
(``pin_missing`` at pin 7). A missing pin unloads once per pin passage of each disc; with z_p
even the two discs' patterns are in phase and the TE line sits at twice the lobe order,
``2 z_g`` (78 for rv81). Prints, per unit, that order's amplitude healthy and faulty, the
fault's own line (the amplitude of the TE difference at that order) over the healthy unit's
line, and the change of the mean output wind-up.

    python benchmarks/missing_pin_line.py [--units 4]
"""

from __future__ import annotations

import argparse

import numpy as np

from rvfault.dynamics.checks.calibration import order_amplitudes, te_over_revolution
from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.defects.local_faults import LocalFault
from rvfault.dynamics.defects.tolerances import draw_part_errors, get_tolerances
from rvfault.dynamics.presets import get_preset


def _assembled(system, unit, rated, tol):
    try:                                       # selective assembly where the version has it
        from rvfault.dynamics.contact.grading import assembled_unit
    except ImportError:
        return unit
    return assembled_unit(system, unit, rated, tol)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--units", type=int, default=4)
    args = ap.parse_args(argv)
    p = get_preset("rv81")
    s = contact_system(p.design, p.stage)
    g = s.geometry
    tol = get_tolerances("calibrated")
    T = 0.25 * p.rated_input_torque
    order = 2 * g.cycloid_teeth
    print(f"order {order}: healthy / missing pin / the fault's own line [arcsec]; own line over "
          "healthy; wind-up change [%]")
    ratios = []
    for u in range(args.units):
        healthy = _assembled(s, draw_part_errors(np.random.default_rng(11 + u), tol, g),
                             p.rated_input_torque, tol)
        faulty = healthy.replace(local_faults=(LocalFault("pin_missing", 1.0, index=7),))
        _, te_h = te_over_revolution(s, healthy, T)
        _, te_f = te_over_revolution(s, faulty, T)
        a_h = order_amplitudes(te_h, (order,))[order]
        a_f = order_amplitudes(te_f, (order,))[order]
        a_d = order_amplitudes(te_f - te_h, (order,))[order]
        wind = 100 * (te_f.mean() / te_h.mean() - 1)
        ratios.append(a_d / a_h)
        print(f"unit {11 + u}: {a_h:.3f} / {a_f:.3f} / {a_d:.3f}; {a_d / a_h:.3f}; "
              f"{wind:+.2f} %")
    print(f"median of the fault's line over the healthy line: {np.median(ratios):.3f}")


if __name__ == "__main__":
    main()
