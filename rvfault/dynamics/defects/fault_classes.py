"""Fault catalogue and manufactured units: the errors of each run of a dataset.

Every run is one manufactured unit. Healthy does not mean perfect: each unit draws each of the
eight tabulated error sources (:data:`rvfault.dynamics.defects.error_sources.ERROR_SOURCES`) with an
amplitude uniform in ``[0, tolerance]`` times the paper's typical δ and a phase uniform in
``[0, 2π)``. A fault raises the δ of its sources to ``severity`` times the typical value, so a
class is a shift of the distribution, and healthy and mildly faulty units overlap as real ones
do.

Fault classes and their sources
-------------------------------
==============  ==========================================================  =========
class           sources raised                                              period
==============  ==========================================================  =========
healthy         none                                                        --
pin_hole        pin_hole_circumferential, pin_hole_radial, pin_hole_cumul.  small+large
cycloid_pitch   cycloid_pitch, cycloid_cumulative                           small+large
cycloid_runout  cycloid_runout                                              large
carrier_hole    carrier_hole                                                large
bearing_runout  bearing_runout                                              large
==============  ==========================================================  =========

Local fault classes (contact model only)
---------------------------------------
``pin_wear``, ``pin_missing``, ``lobe_spall``, ``crank_bearing_outer``, ``crank_bearing_inner``,
``main_bearing_outer``, ``sun_tooth_crack`` and ``planet_tooth_crack`` (:data:`LOCAL_CLASSES`)
are local damages that act inside the
contact dynamics (:mod:`rvfault.dynamics.defects.local_faults`: their physics, sizes and characteristic
frequencies). They raise no paper source; their severity is a physical size
(:attr:`FaultSpec.sizes`), and the paper-linear model refuses them. :func:`fault_kind` sorts a
condition into healthy, distributed, local or mixed.

Phase relations between the two discs
-------------------------------------
The two discs sit on eccentrics 180° apart on every crank. Each source is of one of three kinds
(:data:`SHARING`):

* ``"anti"``: one housing or carrier feature seen by both discs half a crank revolution apart:
  same δ, ``φ_2 = φ_1 + π``. The small-period pin-hole errors (the pins engage disc 2 half a
  crank revolution after disc 1) and the carrier holes (a crank axis offset adds to one disc's
  eccentricity as it subtracts from the other's).
* ``"common"``: one feature seen by both discs at the same phase: same δ, ``φ_2 = φ_1``. The
  cumulative pin-hole error: both discs turn with the carrier past the same pin circle; the
  half-crank-revolution offset is ``π/z_p`` of an output revolution and is neglected.
* ``"disc"``: a feature of each disc or of its own eccentric bearing: δ and φ drawn for each disc
  independently. The cycloid pitch, cumulative pitch and runout, and the arm bearing runout. A
  fault of this kind is on disc 1 (the faulty disc); disc 2 keeps its healthy draw.

Anti-phase errors load one disc against the other (a large cycloid-moment fluctuation at the
error frequency); common-mode errors turn into transmission error with little load change.

Severity
--------
A multiple of the typical tolerance (``severity=3`` sets δ to three times the paper's typical
value). :func:`severity_mm` gives the δ in mm of each raised source. Combined faults
(``FaultSpec(("pin_hole", "carrier_hole"), 2.0)``) raise every source of every class.

Examples
--------
>>> import numpy as np
>>> spec = FaultSpec(("pin_hole",), 3.0)
>>> spec.label
'pin_hole'
>>> err = draw_equivalent_errors(np.random.default_rng(0), spec)
>>> round(err.amplitudes[0][0] * 1e3, 3), round(err.amplitudes[0][1] * 1e3, 3)
(0.078, 0.078)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from .local_faults import LOCAL_CLASSES, SIZE_RANGES, SIZE_UNITS
from .error_sources import ERROR_SOURCES, SOURCE_NAMES, ManufacturingErrors

__all__ = ["FAULT_CLASSES", "SHARING", "FaultSpec", "draw_equivalent_errors", "severity_mm",
           "max_severity", "SOURCE_NAMES", "CONTACT_MAX_SEVERITY", "LOCAL_CLASSES",
           "DISTRIBUTED_CLASSES", "fault_kind"]

#: Sources raised by each fault class (``healthy`` raises none).
FAULT_CLASSES: dict = {
    "healthy": (),
    "pin_hole": ("pin_hole_circumferential", "pin_hole_radial", "pin_hole_cumulative"),
    "cycloid_pitch": ("cycloid_pitch", "cycloid_cumulative"),
    "cycloid_runout": ("cycloid_runout",),
    "carrier_hole": ("carrier_hole",),
    "bearing_runout": ("bearing_runout",),
    # local faults (contact model only, :mod:`rvfault.dynamics.defects.local_faults`): no paper source
    **{c: () for c in LOCAL_CLASSES},
}
#: The distributed (manufacturing-error) classes: a severity is a multiple of a tolerance.
DISTRIBUTED_CLASSES = tuple(c for c in FAULT_CLASSES if c != "healthy" and c not in LOCAL_CLASSES)


def fault_kind(classes) -> str:
    """``"healthy"``, ``"distributed"``, ``"local"`` or ``"mixed"`` (local and distributed).

    >>> fault_kind(()), fault_kind(("pin_hole",)), fault_kind(("pin_wear", "pin_hole"))
    ('healthy', 'distributed', 'mixed')
    """
    loc = any(c in LOCAL_CLASSES for c in classes)
    dist = any(c in DISTRIBUTED_CLASSES for c in classes)
    return "mixed" if loc and dist else "local" if loc else "distributed" if dist else "healthy"

#: How each source relates the two discs: "anti" (φ2 = φ1 + π), "common" (φ2 = φ1), "disc".
SHARING: dict = {
    "pin_hole_circumferential": "anti",
    "pin_hole_radial": "anti",
    "cycloid_pitch": "disc",
    "pin_hole_cumulative": "common",
    "cycloid_cumulative": "disc",
    "cycloid_runout": "disc",
    "carrier_hole": "anti",
    "bearing_runout": "disc",
}

#: ManufacturingErrors refuses δ above 1 mm (not a tolerance any more).
_MAX_DELTA = 1e-3


@dataclass(frozen=True)
class FaultSpec:
    """A fault condition: classes (one, several for a combined fault, none for healthy).

    Attributes
    ----------
    classes : tuple of str
        Fault classes from :data:`FAULT_CLASSES`, without ``healthy``; empty for healthy.
    severity : float
        δ of every raised source as a multiple of its typical value [-]; 0 for healthy.
    model : str
        Whose meaning the severity has: ``"paper-linear"`` (a multiple of the paper's typical
        δ, at most the 1 mm bound :func:`max_severity`) or ``"contact"`` (a multiple of the
        tolerance preset's healthy part size, ``rvfault.dynamics.defects.tolerances.draw_part_errors``, in
        (0, 50]).
    sizes : tuple of (str, float)
        Contact model: the physical size of each local class among ``classes``
        (:data:`rvfault.dynamics.defects.local_faults.SIZE_UNITS`: µm, or 1 for a missing pin). A
        condition of local classes only has ``severity`` = the size of its first one; a mixed
        one keeps the multiple of its distributed classes.
    """

    classes: tuple = ()
    severity: float = 0.0
    model: str = "paper-linear"
    sizes: tuple = ()

    def __post_init__(self):
        classes = tuple(c for c in self.classes if c != "healthy")
        object.__setattr__(self, "classes", classes)
        for c in classes:
            if c not in FAULT_CLASSES:
                raise ParameterError("fault.classes", f"unknown fault class {c!r}",
                                     f"choose from {', '.join(FAULT_CLASSES)}")
        if len(set(classes)) != len(classes):
            raise ParameterError("fault.classes", f"class repeated in {classes}",
                                 "name each class of a combined fault once")
        if not classes:
            object.__setattr__(self, "severity", 0.0)
            object.__setattr__(self, "sizes", ())
            return
        local = [c for c in classes if c in LOCAL_CLASSES]
        sizes = tuple((str(c), float(v)) for c, v in self.sizes)
        if local or sizes:
            if self.model != "contact":
                raise ParameterError("fault.classes", f"local faults {local} need the contact "
                                     "model (they act on single pins, lobes and bearings)",
                                     "set model = \"contact\"")
            given = dict(sizes)
            if sorted(given) != sorted(local) or len(given) != len(sizes):
                raise ParameterError("fault.sizes", f"sizes {sizes} do not match the local "
                                     f"classes {local}", "give one size per local class")
            for c, v in sizes:
                lo, hi = SIZE_RANGES[c]
                if not (math.isfinite(v) and lo <= v <= hi):
                    raise ParameterError("fault.sizes", f"{c}: {v:g} outside [{lo:g}, {hi:g}] "
                                         f"{SIZE_UNITS[c]}", f"give the size in {SIZE_UNITS[c]}")
            sizes = tuple((c, given[c]) for c in local)       # in the order of the classes
            object.__setattr__(self, "sizes", sizes)
            if len(local) == len(classes):
                object.__setattr__(self, "severity", sizes[0][1])
                return
        s = self.severity
        if not (isinstance(s, (int, float)) and math.isfinite(s) and s > 0):
            raise ParameterError("fault.severity", f"must be a multiple > 0 of the typical "
                                 f"tolerance, got {s!r}", "give e.g. severity = 3.0")
        if self.model not in ("paper-linear", "contact"):
            raise ParameterError("fault.model", f"unknown model {self.model!r}",
                                 "use 'contact' or 'paper-linear'")
        if self.model == "contact":
            if s > CONTACT_MAX_SEVERITY:
                raise ParameterError("fault.severity", f"{s:g}× the healthy part size is "
                                     f"beyond the contact model's range (0, "
                                     f"{CONTACT_MAX_SEVERITY:g}]",
                                     f"use a severity <= {CONTACT_MAX_SEVERITY:g}")
            object.__setattr__(self, "severity", float(s))
            return
        top = max_severity(classes)
        if s > top:
            raise ParameterError("fault.severity",
                                 f"{s:g}× typical puts δ above 1 mm for {self.label}",
                                 f"use a severity <= {top:.2f}")
        object.__setattr__(self, "severity", float(s))

    @property
    def label(self) -> str:
        """Class label: ``healthy``, a class name, or classes joined by ``+``."""
        return "+".join(self.classes) if self.classes else "healthy"

    @property
    def kind(self) -> str:
        """``healthy``, ``distributed``, ``local`` or ``mixed`` (:func:`fault_kind`)."""
        return fault_kind(self.classes)

    @property
    def sources(self) -> tuple:
        """Names of the raised sources."""
        return tuple(s for c in self.classes for s in FAULT_CLASSES[c])


#: Largest severity of the contact model (a multiple of the tolerance preset's healthy part
#: size; the range of ``rvfault.dynamics.defects.tolerances.draw_part_errors``).
CONTACT_MAX_SEVERITY = 50.0


def max_severity(classes) -> float:
    """Largest severity that keeps every raised δ at or below 1 mm [-]."""
    typical = {s.name: s.typical for s in ERROR_SOURCES}
    raised = [typical[s] for c in classes for s in FAULT_CLASSES[c]]
    return _MAX_DELTA / max(raised) if raised else math.inf


def severity_mm(spec: FaultSpec) -> dict:
    """δ [mm] of each source the fault raises, by source name."""
    typical = {s.name: s.typical for s in ERROR_SOURCES}
    return {s: spec.severity * typical[s] * 1e3 for s in spec.sources}


def draw_equivalent_errors(rng: np.random.Generator, spec: FaultSpec = FaultSpec(),
                           n_discs: int = 2, tolerance: float = 1.0) -> ManufacturingErrors:
    """Draw the equivalent manufacturing errors of one unit for the paper's linear model.

    (The contact model's part errors are drawn by
    :func:`rvfault.dynamics.defects.tolerances.draw_part_errors`.)

    Parameters
    ----------
    rng : numpy.random.Generator
        The unit's generator (the same unit gives the same errors at every operating point).
    spec : FaultSpec
        Fault condition of the unit.
    n_discs : int
        Number of cycloid discs (phase relations are defined for 2; with another number every
        disc after the first follows the same rule as disc 2).
    tolerance : float
        Healthy amplitudes are uniform in ``[0, tolerance]`` times the typical δ [-].

    Returns
    -------
    ManufacturingErrors

    Notes
    -----
    The draws are made in a fixed order (amplitudes then phases, source by source, for every
    disc) whatever the fault, so a faulty unit and a healthy one from the same generator share
    their healthy sources.
    """
    if not isinstance(rng, np.random.Generator):
        raise ParameterError("rng", f"expected a numpy.random.Generator, got {type(rng).__name__}",
                             "pass numpy.random.default_rng(seed)")
    if not isinstance(spec, FaultSpec):
        raise ParameterError("spec", f"expected a FaultSpec, got {type(spec).__name__}",
                             "pass rvfault.dynamics.defects.fault_classes.FaultSpec(...)")
    if isinstance(n_discs, bool) or not isinstance(n_discs, (int, np.integer)) or n_discs < 1:
        raise ParameterError("n_discs", f"must be a whole number >= 1, got {n_discs!r}",
                             "pass e.g. n_discs=2")
    if (isinstance(tolerance, bool) or not isinstance(tolerance, (int, float, np.floating))
            or not (math.isfinite(tolerance) and 0 <= tolerance <= max_severity(["pin_hole"]))):
        raise ParameterError("tolerance", f"must lie in [0, {max_severity(['pin_hole']):.2f}], "
                             f"got {tolerance!r}", "give the healthy spread as a multiple of "
                             "the typical δ, e.g. 1.0")
    S = len(ERROR_SOURCES)
    typical = np.array([s.typical for s in ERROR_SOURCES])
    u = rng.random((S, n_discs))
    ph = rng.uniform(0.0, 2.0 * np.pi, (S, n_discs))
    amp = tolerance * typical[:, None] * u
    raised = set(spec.sources)
    for i, name in enumerate(SOURCE_NAMES):
        kind = SHARING[name]
        if name in raised:
            amp[i, 0] = spec.severity * typical[i]
            if kind != "disc":
                amp[i, 1:] = amp[i, 0]
        elif kind != "disc":
            amp[i, 1:] = amp[i, 0]
        if kind == "anti":
            ph[i, 1:] = (ph[i, 0] + np.pi) % (2.0 * np.pi)
        elif kind == "common":
            ph[i, 1:] = ph[i, 0]
    return ManufacturingErrors.from_arrays(amp, ph)
