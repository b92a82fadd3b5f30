"""Is a healthy unit pinched? Its pins' loads against the perfect unit's, statically.

A unit whose assembly interference is taken up by the pins instead of the discs' radial freedom
and the bearings carries a pin preload: its pins' force sum grows beyond the perfect unit's and
back-flank pins (arm against the load) are pressed. ``rvfault validate`` reports the median
ratio and the back-flank count of healthy units (``benchmarks/pin_preload.py`` the table).
"""

from __future__ import annotations

import numpy as np

from ..defects.tolerances import draw_part_errors, get_tolerances
from .grading import assembled_unit
from .model import ContactSystem
from .statics import static_sweep

__all__ = ["pin_preload"]


def pin_preload(system: ContactSystem, rated_input_torque: float, n_units: int = 8,
                loads=(0.25, 1.0), n_angles: int = 40, seed: int = 11,
                tolerances: str = "calibrated") -> dict:
    """Pin loads of healthy units against the perfect unit: is a healthy unit pinched?

    Static states at ``n_angles`` input angles over one pin-pass period (the disc turns by one
    pin pitch relative to the housing) for the perfect unit and for ``n_units`` healthy units
    drawn from ``tolerances`` (seeds ``seed, seed + 1, ...``) and assembled as the preset says
    (:func:`rvfault.dynamics.contact.grading.assembled_unit`). A unit whose assembly interference
    is taken up by the pins instead of the bearings carries a pin preload: its pins' force sum
    grows far beyond the perfect unit's, and back-flank pins (arm against the load) are pressed.

    Returns
    -------
    dict
        ``healthy_pin_force_ratio``: median over the healthy units of (sum of pin forces of both
        discs, mean over the angles) over the perfect unit's, at the first load;
        ``healthy_backflank_pins``: mean back-flank pins in contact per disc of the healthy
        units at the first load; ``rows``: per unit and load ``max`` [N], ``sum`` and
        ``radial`` per disc [N] (means over the angles), ``backflank`` per disc.
    """
    g = system.geometry
    # one pin pass: the disc's rotation relative to the housing advances by 2π/z_p; the
    # carrier (≈ disc) turns at Θ_in / i, so Θ_in advances by i·2π/z_p
    period = 2 * np.pi * g.ratio / g.n_pins
    angles = (np.arange(n_angles) + 0.5) / n_angles * period
    tol = get_tolerances(tolerances)
    units_ = [("perfect", None)] + [
        (f"healthy {seed + u}", assembled_unit(
            system, draw_part_errors(np.random.default_rng(seed + u), tol, g),
            rated_input_torque, tol)) for u in range(n_units)]
    rows = []
    sums = {}
    for name, unit in units_:
        sw = static_sweep(system, [f * rated_input_torque for f in loads], angles, unit)
        for i, f in enumerate(loads):
            rows.append({"unit": name, "load": f, "max": float(sw["pin_force_max"][i].max()),
                         "sum": sw["pin_force_sum"][i].mean(axis=0).tolist(),
                         "radial": sw["pin_resultant"][i].mean(axis=0).tolist(),
                         "backflank": sw["backflank_pins"][i].mean(axis=0).tolist()})
            sums[(name, i)] = float(sw["pin_force_sum"][i].sum(axis=-1).mean())
    healthy = [n for n, _ in units_[1:]]
    ratio = float(np.median([sums[(n, 0)] / sums[("perfect", 0)] for n in healthy]))
    back = float(np.mean([np.mean(r["backflank"]) for r in rows
                          if r["unit"] in healthy and r["load"] == loads[0]]))
    return {"healthy_pin_force_ratio": ratio, "healthy_backflank_pins": back, "rows": rows,
            "loads": list(loads), "n_units": n_units, "tolerances": tolerances}
