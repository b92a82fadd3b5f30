"""Selective assembly: the pin grade an assembler picks so that a unit's backlash is the design's.

Cycloid reducers are assembled by selective fit: the pins (or pin sleeves) come in diameter
grades, and the assembler picks the grade that brings the unit's backlash, measured as the lost
motion (the output rotation between ±3 % of the rated torque, input locked), to its target.
Without it a unit whose pin and lobe errors stack up beyond the profile modification's
clearance (a few µm against a 5 µm clearance in the ``calibrated`` tolerances) is assembled
pinched: its pins carry a preload several times the working load and back-flank pins are
pressed (``benchmarks/pin_preload.py``).

:func:`grade_pins` tries the grades ``0, −step, −2 step, ...`` (a uniform change of every pin's
radius, as a grade does) and returns the offset whose lost motion lies closest to the design's
own (the perfect unit's, :func:`design_lost_motion`), the first one past it or the last before
it. A unit is graded as assembled: its manufacturing errors (and a manufactured fault such as a
pin-hole or pitch error) are present, its local faults (wear, spalls, cracks, bearing defects)
are not: they develop in service, so the graded pins are those of its healthy build.
"""

from __future__ import annotations

import functools

import numpy as np

from ...errors import SolverError
from .model import ContactSystem
from .statics import _angles_over_mesh_period

__all__ = ["LOST_MOTION_FRACTION", "lost_motion", "design_lost_motion", "grade_pins",
           "assembled_unit"]

#: The catalogue definition of lost motion: within ±3 % of the rated torque.
LOST_MOTION_FRACTION = 0.03


def lost_motion(system: ContactSystem, rated_input_torque: float, errors=None,
                n_angles: int = 4) -> float:
    """Lost motion [rad]: the output rotation between ±3 % of the rated torque, input locked,
    mean over ``n_angles`` input angles over one cycloid-mesh period."""
    from .errors import ErrorArrays, pack_errors
    from .statics import static_coordinates

    T = LOST_MOTION_FRACTION * rated_input_torque
    err = errors if isinstance(errors, ErrorArrays) else pack_errors(errors, system.geometry)
    err = ErrorArrays(**{f: np.repeat(getattr(err, f), 2, axis=0)
                         for f in err.__dataclass_fields__})
    q = static_coordinates(system, np.array([-T, T]),
                           _angles_over_mesh_period(system, n_angles), err)
    w = -q[:, :, system.index("carrier")].mean(axis=1)          # output wind-up
    return float(w[1] - w[0])


@functools.lru_cache(maxsize=16)
def design_lost_motion(system: ContactSystem, rated_input_torque: float) -> float:
    """The perfect unit's lost motion [rad] (the grading target)."""
    return lost_motion(system, rated_input_torque)


def grade_pins(system: ContactSystem, unit, rated_input_torque: float, step: float,
               max_grades: int = 15) -> float:
    """The pin radius offset [m] (≤ 0) that selective assembly gives this unit.

    Parameters
    ----------
    unit : UnitErrors
        The unit as built (its local faults are left out: see the module docstring).
    step : float
        Grade step of the pin radius [m], > 0.
    max_grades : int
        The grades tried: ``0 .. −max_grades·step``.

    Examples
    --------
    >>> from rvfault.dynamics.contact.model import contact_system
    >>> from rvfault.dynamics.defects.unit_errors import UnitErrors
    >>> from rvfault.dynamics.presets import get_preset
    >>> p = get_preset("rv81")
    >>> s = contact_system(p.design, p.stage)
    >>> grade_pins(s, UnitErrors.zero_for(s.geometry), p.rated_input_torque, 1e-6)   # perfect
    0.0
    """
    base = unit.replace(local_faults=()) if unit.local_faults else unit
    target = design_lost_motion(system, rated_input_torque)
    prev = None                                  # (offset, lost motion) of the last grade
    for k in range(max_grades + 1):
        offset = -k * step
        try:
            lm = lost_motion(system, rated_input_torque,
                             base.replace(pin_radius=base.pin_radius + offset))
        except SolverError:                     # a free disc at ±3 %: no lost motion defined
            continue
        if lm >= target:
            if prev is not None and target - prev[1] < lm - target:
                return prev[0]
            return offset
        prev = (offset, lm)
    return prev[0] if prev is not None else 0.0


def assembled_unit(system: ContactSystem, unit, rated_input_torque: float, tolerances):
    """The unit as its assembly leaves it: with its pins' grade applied where the tolerance
    preset fits them selectively (``pin_grade_step`` > 0), else as drawn."""
    step = float(getattr(tolerances, "pin_grade_step", 0.0))
    if step <= 0:
        return unit
    offset = _cached_grade(system, unit, float(rated_input_torque), step)
    return unit.replace(pin_radius=unit.pin_radius + offset) if offset else unit


_GRADES = {}


def _cached_grade(system, unit, rated_input_torque, step):
    # a unit's grade is drawn again for every run of it: keep the last units' grades (by the
    # bytes of their part errors, not their identity)
    from ..defects.unit_errors import FIELD_UNITS

    parts = b"".join(np.ascontiguousarray(getattr(unit, f), dtype=float).tobytes()
                     for f in FIELD_UNITS)
    # the system itself, not its id: the key keeps it alive, so an evicted system's id cannot be
    # reused by another one (ContactSystem hashes by identity)
    key = (system, rated_input_torque, step, parts)
    if key not in _GRADES:
        if len(_GRADES) > 256:
            _GRADES.clear()
        _GRADES[key] = grade_pins(system, unit, rated_input_torque, step)
    return _GRADES[key]
