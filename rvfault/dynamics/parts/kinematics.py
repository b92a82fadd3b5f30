"""Rigid-body kinematics and characteristic frequencies of a three-crank RV reducer.

Derivation (fixed pin housing, carrier = output, signs: carrier positive)
--------------------------------------------------------------------------
Let ω_s be the sun (input) speed, ω_H the carrier speed and φ̇ the crank (planet) speed
relative to the carrier, positive in the sense the sun drives it. The external involute mesh
gives, relative to the carrier, ``z1 (ω_s - ω_H) = z2 φ̇``. Each disc translates on a circle of
radius e; its orbit angle, absolute, is ``θ_H - φ`` (cranks turn backwards relative to a forward
carrier) and its own rotation equals the carrier's, ``ω_d = ω_H``. A disc of z_g = z_p - 1
lobes rolling in z_p fixed pins obeys ``z_g ω_d = -(ω_H - φ̇)``, hence ``φ̇ = z_p ω_H`` and

    ω_s = ω_H (1 + (z2/z1) z_p),      i = 1 + (z2/z1) z_p.

Frequencies [Hz], with f_H = f_in / i:

* crank relative to carrier ``f_cr = z_p f_H``; crank absolute ``|f_H - f_cr| = z_g f_H``;
* sun-planet mesh ``f_sp = z1 (f_in - f_H) = z2 f_cr``;
* cycloid-pin mesh ``f_cp = z_g f_cr = z_p z_g f_H``: the loaded zone is fixed to the orbit
  (eccentric) direction, which turns at ``f_cr`` relative to the disc, and z_g lobes pass it;
* planet passing at a fixed sensor ``f_pp = N f_H`` (N cranks carried by the carrier);
* small-period error (one crank revolution) ``f_cr``; large-period (one output revolution) ``f_H``;
* local faults: one sun tooth meets N planets per sun revolution relative to the carrier,
  ``N (f_in - f_H)``; one planet tooth meets the sun once per crank revolution, ``f_cr``; one
  lobe passes the loaded zone once per orbit revolution relative to the disc, ``f_cr``; one pin
  is loaded once per absolute orbit revolution, ``z_g f_H``;
* rolling bearings (rotating inner ring, fixed outer, n rollers of diameter d on pitch diameter
  D, contact angle α, r = d cos α / D): cage ``f_r (1 - r)/2``, outer race ``n f_r (1 - r)/2``,
  inner race ``n f_r (1 + r)/2``, roller spin ``f_r D (1 - r²)/(2 d)``. The crank bearing turns at
  ``f_cr`` relative to the carrier, the main bearing at ``f_H`` relative to the housing.

Examples
--------
>>> from rvfault.dynamics.parts.parameters import Geometry
>>> k = kinematics(Geometry(), input_speed=1515 * 2 * 3.141592653589793 / 60)
>>> round(k.ratio), round(k.output_hz, 4), round(k.crank_relative_hz, 2), round(k.cycloid_mesh_hz, 1)
(121, 0.2087, 8.35, 325.5)
"""

from __future__ import annotations

import math
import numbers
from dataclasses import asdict, dataclass

from ...errors import ParameterError
from ...units import rpm_to_rad_s
from .parameters import Geometry

__all__ = ["Kinematics", "kinematics", "bearing_frequencies", "planet_mesh_phases",
           "MAX_INPUT_SPEED_RPM"]

#: Highest input (motor) speed the model covers [rpm]: the scenario grid's upper bound, 6.6x the
#: paper's 1515 rpm (sun-planet mesh at 3.47 kHz there); the model has not been checked beyond
#: it, so faster speeds are refused.
MAX_INPUT_SPEED_RPM = 10_000.0


@dataclass(frozen=True)
class Kinematics:
    """Speeds [rad/s] and characteristic frequencies [Hz] at one input speed."""

    ratio: float
    input_speed: float
    output_speed: float
    crank_relative_speed: float
    input_hz: float
    output_hz: float
    crank_relative_hz: float
    crank_absolute_hz: float
    sun_planet_mesh_hz: float
    cycloid_mesh_hz: float
    planet_passing_hz: float
    small_period_error_hz: float
    large_period_error_hz: float
    sun_tooth_fault_hz: float
    planet_tooth_fault_hz: float
    cycloid_lobe_fault_hz: float
    pin_fault_hz: float
    crank_bearing_ftf_hz: float
    crank_bearing_bpfo_hz: float
    crank_bearing_bpfi_hz: float
    crank_bearing_bsf_hz: float
    main_bearing_ftf_hz: float
    main_bearing_bpfo_hz: float
    main_bearing_bpfi_hz: float
    main_bearing_bsf_hz: float

    def frequencies(self) -> dict:
        """All characteristic frequencies [Hz] (fields ending in ``_hz``) and the ratio."""
        return {k: v for k, v in asdict(self).items() if k.endswith("_hz") or k == "ratio"}


def bearing_frequencies(shaft_hz: float, bearing: tuple) -> dict:
    """Defect frequencies [Hz] of a rolling bearing with a rotating inner ring.

    Parameters
    ----------
    shaft_hz : float
        Speed of the inner ring relative to the outer ring [Hz].
    bearing : tuple
        ``(n_rollers, roller_diameter [m], pitch_diameter [m], contact_angle [rad])``.

    Returns
    -------
    dict
        ``ftf`` (cage), ``bpfo`` (outer race), ``bpfi`` (inner race), ``bsf`` (roller spin).

    Examples
    --------
    >>> f = bearing_frequencies(10.0, (10, 10e-3, 50e-3, 0.0))
    >>> round(f["bpfo"], 6), round(f["bpfi"], 6)
    (40.0, 60.0)
    """
    n, d, pitch, angle = bearing
    r = d * math.cos(angle) / pitch
    return {
        "ftf": 0.5 * shaft_hz * (1.0 - r),
        "bpfo": 0.5 * n * shaft_hz * (1.0 - r),
        "bpfi": 0.5 * n * shaft_hz * (1.0 + r),
        "bsf": shaft_hz * pitch / (2.0 * d) * (1.0 - r * r),
    }


def kinematics(geometry: Geometry, input_speed: float) -> Kinematics:
    """Rigid kinematics of the reducer at motor speed ``input_speed`` [rad/s].

    Parameters
    ----------
    geometry : Geometry
    input_speed : float
        Input (sun) speed [rad/s], ``0 < input_speed <= MAX_INPUT_SPEED_RPM · 2π/60``
        (10,000 rpm = 1047.2 rad/s, the range the model covers).

    Returns
    -------
    Kinematics
    """
    if not isinstance(geometry, Geometry):
        raise ParameterError("geometry", f"must be a Geometry, got {type(geometry).__name__}",
                             "pass e.g. rvfault.reducer_example().geometry")
    top = rpm_to_rad_s(MAX_INPUT_SPEED_RPM)
    if not (isinstance(input_speed, numbers.Real) and not isinstance(input_speed, bool)
            and math.isfinite(input_speed) and 0 < input_speed <= top):
        raise ParameterError("input_speed", f"must be a speed in (0, {top:.1f}] rad/s "
                             f"(0 < rpm <= {MAX_INPUT_SPEED_RPM:,.0f}), got {input_speed!r}",
                             "give the motor speed in rad/s (rpm · 2π/60) within the range "
                             "the model covers")
    g = geometry
    i = g.ratio
    f_in = input_speed / (2 * math.pi)
    f_h = f_in / i
    f_cr = g.n_pins * f_h
    crank = bearing_frequencies(f_cr, g.crank_bearing)
    main = bearing_frequencies(f_h, g.main_bearing)
    return Kinematics(
        ratio=i,
        input_speed=input_speed,
        output_speed=input_speed / i,
        crank_relative_speed=2 * math.pi * f_cr,
        input_hz=f_in,
        output_hz=f_h,
        crank_relative_hz=f_cr,
        crank_absolute_hz=abs(f_h - f_cr),
        sun_planet_mesh_hz=g.sun_teeth * (f_in - f_h),
        cycloid_mesh_hz=g.cycloid_teeth * f_cr,
        planet_passing_hz=g.n_cranks * f_h,
        small_period_error_hz=f_cr,
        large_period_error_hz=f_h,
        sun_tooth_fault_hz=g.n_cranks * (f_in - f_h),
        planet_tooth_fault_hz=f_cr,
        cycloid_lobe_fault_hz=f_cr,
        pin_fault_hz=g.cycloid_teeth * f_h,
        crank_bearing_ftf_hz=crank["ftf"],
        crank_bearing_bpfo_hz=crank["bpfo"],
        crank_bearing_bpfi_hz=crank["bpfi"],
        crank_bearing_bsf_hz=crank["bsf"],
        main_bearing_ftf_hz=main["ftf"],
        main_bearing_bpfo_hz=main["bpfo"],
        main_bearing_bpfi_hz=main["bpfi"],
        main_bearing_bsf_hz=main["bsf"],
    )


def planet_mesh_phases(geometry: Geometry) -> tuple:
    """Mesh phase of each planet relative to planet 0, as a fraction of a mesh period [-].

    Planet j sits at angle 2πj/N; the sun turns ``z1·j/N`` pitches to bring a tooth there, so
    its mesh lags by ``frac(z1·j/N)`` of a period (Parker & Lin 2004). With z2/z1 = 3 and
    equally spaced planets z1 must be a multiple of 3, so RV meshes are always in phase.

    Examples
    --------
    >>> planet_mesh_phases(Geometry())
    (0.0, 0.0, 0.0)
    """
    n = geometry.n_cranks
    return tuple((geometry.sun_teeth * j / n) % 1.0 for j in range(n))
