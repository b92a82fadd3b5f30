"""Composite transmission error e(t) of the cycloid stage from manufacturing errors.

The paper's two tables give eight error sources, each a length δ [m] turned into an angle at
the disc [rad] by one of two formulas (K1 = e z_p / R_p the shortening coefficient, e the
eccentricity, z_g the number of lobes):

=========================  ======  ===============================  ============
source                     period  angle [rad]                      typical δ
=========================  ======  ===============================  ============
pin_hole_circumferential   small   Δφ_s1 = K1 δ_t1 / (e z_g)        0.026 mm
pin_hole_radial            small   Δφ_s2 = δ_t2 / (2 e z_g)         0.020 mm
cycloid_pitch              small   Δφ_sA = K1 δ_fpt / (e z_g)       0.075 mm
pin_hole_cumulative        large   Δφ_B1 = K1 δ_Fp1 / (e z_g)       0.115 mm
cycloid_cumulative         large   Δφ_B2 = K1 δ_Fp / (e z_g)        0.100 mm
cycloid_runout             large   Δφ_B3 = δ_Ft1 / (2 e z_g)        0.038 mm
carrier_hole               large   Δφ_B4 = Δ_1 / (2 e z_g)          0.020 mm
bearing_runout             large   Δφ_B5 = Δ_2 / (2 e z_g)          0.030 mm
=========================  ======  ===============================  ============

A small-period error repeats once per crank revolution relative to the carrier (angular
frequency ω_cr = z_p ω_H), a large-period error once per output revolution (ω_H). Each source s
acts on disc k as ``Δφ_sk sin(Ω_s t + φ_sk)``; the composite error of disc k is their sum,

    e_k(t) = Σ_s Δφ_sk sin(Ω_s t + φ_sk),

which enters the cycloid mesh deformation ``δ_ck = (ψ_k - θ_H)/z_g - θ_dk - e_k(t)``
(:mod:`rvfault.dynamics.assembly.matrices`). The paper writes a single ``E sin(ωt + φ)``; the sum keeps each
source's own period, amplitude and phase so that faults can be told apart.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ..parts.parameters import Geometry

__all__ = ["ErrorSource", "ERROR_SOURCES", "ManufacturingErrors", "source_gains", "composite_error",
           "error_angular_frequencies", "complex_amplitudes", "error_frequencies_hz"]


@dataclass(frozen=True)
class ErrorSource:
    """One tabulated error source.

    Attributes
    ----------
    name : str
    period : {"small", "large"}
        Small: once per crank revolution; large: once per output revolution.
    uses_k1 : bool
        True for ``K1 δ/(e z_g)``, False for ``δ/(2 e z_g)``.
    typical : float
        The paper's typical value of δ [m].
    symbol : str
        The paper's symbol of the angle.
    """

    name: str
    period: str
    uses_k1: bool
    typical: float
    symbol: str


ERROR_SOURCES: tuple[ErrorSource, ...] = (
    ErrorSource("pin_hole_circumferential", "small", True, 0.026e-3, "Δφ_s1"),
    ErrorSource("pin_hole_radial", "small", False, 0.020e-3, "Δφ_s2"),
    ErrorSource("cycloid_pitch", "small", True, 0.075e-3, "Δφ_sA"),
    ErrorSource("pin_hole_cumulative", "large", True, 0.115e-3, "Δφ_B1"),
    ErrorSource("cycloid_cumulative", "large", True, 0.100e-3, "Δφ_B2"),
    ErrorSource("cycloid_runout", "large", False, 0.038e-3, "Δφ_B3"),
    ErrorSource("carrier_hole", "large", False, 0.020e-3, "Δφ_B4"),
    ErrorSource("bearing_runout", "large", False, 0.030e-3, "Δφ_B5"),
)

SOURCE_NAMES = tuple(s.name for s in ERROR_SOURCES)


def source_gains(geometry: Geometry) -> np.ndarray:
    """Angle per unit length error of each source, Δφ/δ [rad/m], in ``ERROR_SOURCES`` order.

    Examples
    --------
    >>> g = source_gains(Geometry())
    >>> round(float(g[0] * 0.026e-3), 7)    # pin-hole circumferential at its typical value
    0.0002963
    """
    e, zg, k1 = geometry.eccentricity, geometry.cycloid_teeth, geometry.shortening_coefficient
    return np.array([k1 / (e * zg) if s.uses_k1 else 1.0 / (2.0 * e * zg) for s in ERROR_SOURCES])


@dataclass(frozen=True)
class ManufacturingErrors:
    """Manufacturing errors of one unit: δ amplitudes [m] and phases [rad] per source and disc.

    Attributes
    ----------
    amplitudes : tuple of tuple of float
        ``amplitudes[s][k]`` is δ of source s (``ERROR_SOURCES`` order) on disc k [m], >= 0.
    phases : tuple of tuple of float
        ``phases[s][k]`` is φ_sk [rad].
    """

    amplitudes: tuple
    phases: tuple

    def __post_init__(self):
        try:
            a = np.asarray(self.amplitudes, dtype=float)
            p = np.asarray(self.phases, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError("errors.amplitudes", "amplitudes and phases must be arrays of "
                                 f"numbers, got {self.amplitudes!r} and {self.phases!r}",
                                 "build errors with ManufacturingErrors.typical(...) or "
                                 ".from_arrays(...)") from None
        if a.ndim != 2 or a.shape[0] != len(ERROR_SOURCES) or a.shape != p.shape:
            raise ParameterError(
                "errors.amplitudes",
                f"needs shape ({len(ERROR_SOURCES)}, n_discs) for amplitudes and phases, got "
                f"{a.shape} and {p.shape}",
                "build errors with ManufacturingErrors.typical(...) or .from_arrays(...)")
        if not np.all(np.isfinite(a)) or np.any(a < 0):
            raise ParameterError("errors.amplitudes", "must be finite and >= 0 [m]",
                                 "give error magnitudes δ in metres (0.026 mm = 0.026e-3)")
        if np.any(a > 1e-3):
            raise ParameterError("errors.amplitudes", "an error above 1 mm is not a tolerance",
                                 "give δ in metres, e.g. 0.026e-3 for 0.026 mm")
        if not np.all(np.isfinite(p)):
            raise ParameterError("errors.phases", "must be finite [rad]", "give phases in rad")

    @property
    def n_discs(self) -> int:
        return len(self.amplitudes[0])

    @classmethod
    def from_arrays(cls, amplitudes, phases) -> "ManufacturingErrors":
        """From arrays of shape (n_sources, n_discs) [m] and [rad]."""
        a = np.asarray(amplitudes, dtype=float)
        p = np.asarray(phases, dtype=float)
        return cls(tuple(map(tuple, a.tolist())), tuple(map(tuple, p.tolist())))

    @classmethod
    def typical(cls, n_discs: int = 2, scale: float = 1.0) -> "ManufacturingErrors":
        """Every source at ``scale`` times the paper's typical value, all phases zero.

        Zero phases reproduce the paper's single ``E sin(ωt)`` form.

        Examples
        --------
        >>> ManufacturingErrors.typical().amplitudes[0]
        (2.6e-05, 2.6e-05)
        """
        if not isinstance(n_discs, int) or isinstance(n_discs, bool) or n_discs < 1:
            raise ParameterError("n_discs", f"must be a whole number >= 1, got {n_discs!r}",
                                 "pass the geometry's n_discs, e.g. 2")
        a = np.repeat([[s.typical * scale] for s in ERROR_SOURCES], n_discs, axis=1)
        return cls.from_arrays(a, np.zeros_like(a))

    @classmethod
    def zero(cls, n_discs: int = 2) -> "ManufacturingErrors":
        """A perfect unit (no error)."""
        return cls.typical(n_discs, scale=0.0)

    def angles(self, geometry: Geometry) -> np.ndarray:
        """Error amplitudes Δφ [rad], shape (n_sources, n_discs)."""
        if self.n_discs != geometry.n_discs:
            raise ParameterError("errors.amplitudes",
                                 f"given for {self.n_discs} discs, the reducer has {geometry.n_discs}",
                                 "give one column per disc")
        return source_gains(geometry)[:, None] * np.asarray(self.amplitudes)


def composite_error(errors, geometry: Geometry, output_speed: float, t: np.ndarray):
    """Composite error e_k(t) [rad] and its rate ė_k(t) [rad/s] of every disc.

    Parameters
    ----------
    errors : ManufacturingErrors or sequence of them
        One unit, or one per run.
    geometry : Geometry
    output_speed : float
        Carrier speed ω_H [rad/s].
    t : ndarray
        Times [s], shape (n_t,).

    Returns
    -------
    e, e_dot : ndarray
        Shape (n_runs, n_discs, n_t) (n_runs = 1 for a single unit).

    Examples
    --------
    >>> import numpy as np
    >>> e, _ = composite_error(ManufacturingErrors.zero(), Geometry(), 1.3, np.linspace(0, 1, 5))
    >>> float(abs(e).max())
    0.0
    """
    units = [errors] if isinstance(errors, ManufacturingErrors) else list(errors)
    omega = np.array([geometry.n_pins * output_speed if s.period == "small" else output_speed
                      for s in ERROR_SOURCES])
    amp = np.stack([u.angles(geometry) for u in units])            # (R, S, D)
    ph = np.stack([np.asarray(u.phases, dtype=float) for u in units])
    t = np.asarray(t, dtype=float)
    arg = omega[None, :, None, None] * t + ph[..., None]             # (R, S, D, T)
    e = np.einsum("rsd,rsdt->rdt", amp, np.sin(arg))
    e_dot = np.einsum("rsd,rsdt->rdt", amp * omega[None, :, None], np.cos(arg))
    return e, e_dot


def error_frequencies_hz(geometry: Geometry, output_speed: float) -> dict:
    """Frequency [Hz] at which each source repeats, by source name."""
    f_h = output_speed / (2.0 * math.pi)
    return {s.name: (geometry.n_pins * f_h if s.period == "small" else f_h) for s in ERROR_SOURCES}


def error_angular_frequencies(geometry: Geometry, output_speed: float) -> np.ndarray:
    """The two error angular frequencies [rad/s]: crank revolution (small), output (large)."""
    return np.array([geometry.n_pins * output_speed, output_speed])


def complex_amplitudes(errors, geometry: Geometry) -> np.ndarray:
    """Phasors E (n_runs, n_discs, 2) with ``e_k(t) = Σ_f Re(E_kf e^{iΩ_f t})`` [rad].

    Frequency index 0 is the crank revolution, 1 the output revolution
    (:func:`error_angular_frequencies`); ``sin(Ωt + φ) = Re(-i e^{i(Ωt + φ)})``.
    """
    units = [errors] if isinstance(errors, ManufacturingErrors) else list(errors)
    which = np.array([0 if s.period == "small" else 1 for s in ERROR_SOURCES])
    out = np.zeros((len(units), geometry.n_discs, 2), dtype=complex)
    for r, u in enumerate(units):
        ph = -1j * u.angles(geometry) * np.exp(1j * np.asarray(u.phases, dtype=float))  # (S, D)
        for f in (0, 1):
            out[r, :, f] = ph[which == f].sum(axis=0)
    return out
