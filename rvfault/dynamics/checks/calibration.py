"""Healthy transmission error over one output revolution, its order spectrum, and the calibration
of the ``calibrated`` tolerance preset against a measured reducer.

The fault response of the reducer is quasi-static (issue 10: a static solve ``K̄θ = F(t)``
reproduces the dynamic fault response to 3-5e-4), so the transmission error (TE) of a unit over
one output revolution is computed with the pin-resolved static solver
(:func:`rvfault.dynamics.contact.statics.static_sweep`) at input angles spread uniformly over
``i`` input turns. Checked against the dynamic contact solver at the measured 1500 rpm
(``tests/dynamics/test_calibration.py``): rms and lines agree within 1 % (the lowest mode of rv81,
1.66 kHz, is 66 times above order 81). The record is exactly one period of every geometric pattern, so the order
spectrum needs no window: order n is the FFT bin n, amplitude ``2|X_n|/N`` [arcsec].

Measured reference (:data:`MEASURED`)
-------------------------------------
A public test-rig measurement of a precision ratio-81 RV reducer (encoders on both sides,
1500 rpm input, no load, one output revolution): 44 arcsec rms, 148 arcsec peak-to-peak,
dominated by order 1 (62 arcsec amplitude); cycloid-stage orders 39, 40 and harmonics 78, 120,
156 at 1.6-2.9 arcsec each; orders 81 and 162 at 1.0-2.9 arcsec.

What the geometry can produce
-----------------------------
To first order every part error maps to a fixed family of orders: a pattern fixed in the housing
(the pins) is seen by the orbiting discs at multiples of z_g = 39, a pattern in a disc, crank or
the carrier at multiples of z_p = 40 (the eccentric turns at z_p relative to them), a pattern on
the sun at multiples of i - 1 = 80. With two discs on eccentrics 180° apart the odd multiples of a
pattern both discs share (the pins; pack-ground lobes) cancel in the output angle, which is why
the measured 39 and 40 lines are small. Other orders, order 1 among them, only arise from the
contact non-linearity (which pins carry the light load depends on the sum of pin and lobe errors):
combination tones ``m·39 + n·40``, e.g. 1 = 40 - 39, 81 = 3·40 - 39, 162, 120 = 3·40 and 156 =
4·39. In the pin-resolved model these are weak: a 20 µm pin-circle offset together with a 20 µm
offset of both discs' profiles gives an order-1 line of 4-7 arcsec (the discs' orbit coordinate
yields to the offset through the eccentric bearings instead of forcing the pins), and cumulative
pitch errors of 60 µm on pins and pack-ground discs (six times the calibrated ones) still give
only 6-9 arcsec: the beat is bounded by the clearance, a few µm over a 50 mm force arm. The measured
62 arcsec order-1 line is 97 % of the measured variance (62²/2 of 44²); the rest of the measured
TE has an rms of √(44² - 62²/2) = 3.7 arcsec. rvfault therefore calibrates the part tolerances on
the cycloid-stage lines, the part the geometry produces, and reports the whole-TE rms and
peak-to-peak against the measurement as they come out (:func:`compare_with_measurement`): the
order-1 line of the measurement needs an error source outside the reducer's gear geometry (the
likely candidates are the output encoder's and the rig coupling's eccentricity, once per output
revolution by construction, and main-bearing tilt), which a torsional model does not contain.

Calibration
-----------
The *shape* of the ``calibrated`` preset (the ratio of its part tolerances) is set by engineering
judgement at the scale of precision RV parts (module docstring of
:mod:`rvfault.dynamics.defects.tolerances`); one *scale* factor multiplies every deviation and is fitted
(:func:`fit_scale`) so that the geometric mean over units of the orders 39 and 40 equals the
measured geometric mean ``√(1.6 · 2.9)`` = 2.15 arcsec (the geometric mean of the two orders'
means over the units). ``benchmarks/calibrate_tolerances.py``
runs the fit and prints the statistics over 20 units.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ... import units
from ...errors import ParameterError

__all__ = ["MeasuredTE", "MEASURED", "REPORTED_ORDERS", "te_over_revolution", "order_amplitudes",
           "te_summary", "healthy_te_statistics", "compare_with_measurement", "fit_scale",
           "LIGHT_LOAD_FRACTION", "RIG_ENCODER_ECCENTRICITY_RATIO", "RIG_ENCODER_RADIUS",
           "encoder_reading_error"]

#: Light load of the "no load" measurement, as a fraction of the rated input torque [-]. A rig
#: without load still transmits the reducer's own drag (no-load running torque), a few per cent of
#: the rated torque; the static contact needs a non-zero load to be determined.
LIGHT_LOAD_FRACTION = 0.05

#: Orders reported in every summary (per output revolution).
REPORTED_ORDERS = (1, 2, 39, 40, 78, 80, 81, 117, 120, 156, 160, 162)


@dataclass(frozen=True)
class MeasuredTE:
    """A measured transmission error over one output revolution [arcsec].

    Attributes
    ----------
    rms, pp : float
        Rms and peak-to-peak of the TE.
    order1 : float
        Amplitude of order 1.
    cycloid_orders : tuple of int
        The cycloid-stage orders measured, whose amplitudes lie in ``cycloid_range``.
    cycloid_range : tuple of float
    input_orders : tuple of int
        Input-shaft orders, amplitudes in ``input_range``.
    input_range : tuple of float
    input_rpm : float
    source : str
    """

    rms: float
    pp: float
    order1: float
    cycloid_orders: tuple
    cycloid_range: tuple
    input_orders: tuple
    input_range: tuple
    input_rpm: float
    source: str

    @property
    def rms_without_order1(self) -> float:
        """√(rms² - order1²/2): the rms of everything but the order-1 line [arcsec].

        Examples
        --------
        >>> round(MEASURED.rms_without_order1, 2)
        3.74
        """
        return math.sqrt(max(self.rms ** 2 - 0.5 * self.order1 ** 2, 0.0))

    @property
    def line_target(self) -> float:
        """Geometric mean of the cycloid-line range [arcsec], the calibration target."""
        return math.sqrt(self.cycloid_range[0] * self.cycloid_range[1])


#: The measured reference of issue 10 (ratio-81 precision RV reducer, 1500 rpm, no load).
MEASURED = MeasuredTE(rms=44.0, pp=148.0, order1=62.0, cycloid_orders=(39, 40, 78, 120, 156),
                      cycloid_range=(1.6, 2.9), input_orders=(81, 162), input_range=(1.0, 2.9),
                      input_rpm=1500.0,
                      source="public test-rig measurement of a precision ratio-81 RV reducer, "
                             "encoders on both sides, 1500 rpm input, no load (issue 10)")


#: The measuring rig's output-encoder eccentricity as a ratio e/R [rad]: the order-1 line that a
#: single-readhead ring encoder whose scale is mounted e off the rotation axis adds to the angle
#: it reads, ``(e/R) sin(θ_out + φ)``, set to the measured order-1 amplitude (62 arcsec:
#: e = 15 µm on a 50 mm scale radius). It is a property of the measuring rig, not of the reducer:
#: rvfault's geometry produces an order-1 line of only 4-7 arcsec (module docstring), and the
#: rig of :mod:`rvfault.rig.sensors` carries the same encoder (``SensorSetup.
#: output_encoder_eccentricity``), so that the TE a dataset records is the TE such a rig reads.
RIG_ENCODER_ECCENTRICITY_RATIO = math.radians(MEASURED.order1 / 3600.0)
#: Scale radius of the measuring rig's output encoder [m] (a ring encoder of the output
#: flange's size); with it the eccentricity is ``RIG_ENCODER_ECCENTRICITY_RATIO`` × this.
RIG_ENCODER_RADIUS = 0.05


def encoder_reading_error(output_angle, eccentricity_ratio: float, phase: float = 0.0):
    """Angle error [rad] of a single-readhead ring encoder with an eccentric scale.

    A scale whose centre is ``e`` off the rotation axis passes the readhead displaced by
    ``e sin(θ + φ)`` along its circumference: the reading is off by ``(e/R) sin(θ + φ)``.

    Examples
    --------
    >>> e = encoder_reading_error(np.array([0.0, np.pi / 2]), 3e-4)
    >>> e.round(6).tolist()
    [0.0, 0.0003]
    """
    return float(eccentricity_ratio) * np.sin(np.asarray(output_angle, dtype=float) + phase)


def te_over_revolution(system, errors, input_torque: float, n_angles: int = 1024):
    """Quasi-static TE of one unit over one output revolution.

    Parameters
    ----------
    system : ContactSystem
        From :func:`rvfault.dynamics.contact.model.contact_system`.
    errors : UnitErrors or None
        The unit (None: a perfect unit).
    input_torque : float
        T_in [N·m], non-zero.
    n_angles : int
        Samples over the revolution (orders up to n_angles/2 are resolved).

    Returns
    -------
    carrier_angle, te : ndarray (n_angles,)
        Carrier angle [rad] and TE (carrier deviation) [rad].
    """
    from ..contact.errors import ErrorArrays, pack_errors
    from ..contact.statics import static_coordinates

    if isinstance(n_angles, bool) or not isinstance(n_angles, int) or n_angles < 64:
        raise ParameterError("n_angles", f"must be an integer >= 64, got {n_angles!r}",
                             "give e.g. 1024 samples per output revolution")
    ratio = system.geometry.ratio
    carrier = 2.0 * np.pi * np.arange(n_angles) / n_angles
    err = errors if isinstance(errors, ErrorArrays) else pack_errors(errors, system.geometry)
    # every angle's static state at once (the batch Newton of the dynamic solver's start)
    q = static_coordinates(system, np.array([float(input_torque)]), ratio * carrier, err)
    return carrier, q[0, :, system.index("carrier")]


def order_amplitudes(te, orders=REPORTED_ORDERS) -> dict:
    """Amplitude [arcsec] of each order of a TE [rad] sampled uniformly over one revolution.

    Examples
    --------
    >>> th = 2 * np.pi * np.arange(256) / 256
    >>> a = order_amplitudes(np.radians(3.0 / 3600) * np.cos(40 * th), (39, 40))
    >>> round(a[39], 9), round(a[40], 9)
    (0.0, 3.0)
    """
    x = units.rad_to_arcmin(np.asarray(te, dtype=float)) * 60.0
    spectrum = np.abs(np.fft.rfft(x - x.mean())) * 2.0 / x.size
    out = {}
    for n in orders:
        if not 0 < n < spectrum.size - 1:
            raise ParameterError("orders", f"order {n} is not resolved by {x.size} samples",
                                 f"use orders below {x.size // 2}")
        out[int(n)] = float(spectrum[n])
    return out


def te_summary(te, orders=None) -> dict:
    """``rms``, ``pp`` [arcsec] and ``order_<n>`` amplitudes [arcsec] of a TE [rad].

    ``orders`` defaults to the :data:`REPORTED_ORDERS` that the record resolves (below half its
    length).
    """
    x = units.rad_to_arcmin(np.asarray(te, dtype=float)) * 60.0
    if orders is None:
        orders = [n for n in REPORTED_ORDERS if n < x.size // 2]
    out = {"rms": float(np.sqrt(np.mean((x - x.mean()) ** 2))), "pp": float(np.ptp(x))}
    out.update({f"order_{n}": a for n, a in order_amplitudes(te, orders).items()})
    return out


@functools.lru_cache(maxsize=8)
def _unit_tes(reducer, tol, n_units, seed, load_fraction, n_angles, fault, severity) -> tuple:
    """(carrier angle, TE) over one output revolution of each unit (cached: a rig's reading
    and the reducer's own TE of the same units share their static solves)."""
    from ..contact.grading import assembled_unit
    from ..contact.model import contact_system
    from ..defects.tolerances import draw_part_errors
    from ..presets import get_preset

    preset = get_preset(reducer)
    system = contact_system(preset.design, preset.stage)
    torque = load_fraction * preset.rated_input_torque
    out = []
    for child in np.random.SeedSequence(seed).spawn(n_units):
        unit = assembled_unit(system, draw_part_errors(
            np.random.default_rng(child), tol, preset.design.geometry, fault=fault,
            severity=severity), preset.rated_input_torque, tol)
        carrier, te = te_over_revolution(system, unit, torque, n_angles)
        carrier.setflags(write=False)
        te.setflags(write=False)
        out.append((carrier, te))
    return tuple(out)


def healthy_te_statistics(reducer: str = "rv81", tolerances="calibrated", n_units: int = 20,
                          seed: int = 20261213, load_fraction: float = LIGHT_LOAD_FRACTION,
                          n_angles: int = 1024, fault="healthy", severity: float = 1.0,
                          encoder_ratio: float = 0.0) -> dict:
    """TE summaries of ``n_units`` units drawn from a tolerance preset.

    Unit u is drawn with ``numpy.random.default_rng(SeedSequence(seed).spawn(n_units)[u])``.
    ``encoder_ratio``: the TE as a rig reads it whose output encoder has this eccentricity ratio
    (:data:`RIG_ENCODER_ECCENTRICITY_RATIO` for the measuring rig; default 0, the reducer's own TE).

    Returns
    -------
    dict
        ``units`` (one :func:`te_summary` per unit), ``mean`` and ``sd`` of every key, and the
        settings (reducer, tolerances, load_fraction, input_torque, n_angles, loaded_pins_mean).
    """
    from ..defects.tolerances import get_tolerances
    from ..presets import get_preset

    if isinstance(n_units, bool) or not isinstance(n_units, int) or n_units < 1:
        raise ParameterError("n_units", f"must be an integer >= 1, got {n_units!r}",
                             "give e.g. 20")
    if not (isinstance(load_fraction, (int, float)) and 0 < abs(load_fraction) <= 2):
        raise ParameterError("load_fraction", f"must be non-zero, |x| <= 2, got {load_fraction!r}",
                             "give e.g. 0.05 of the rated torque")
    preset = get_preset(reducer)
    tol = get_tolerances(tolerances)
    torque = load_fraction * preset.rated_input_torque
    rows = [te_summary(te + encoder_reading_error(carrier, encoder_ratio))
            for carrier, te in _unit_tes(reducer, tol, n_units, seed, float(load_fraction),
                                         n_angles, fault, float(severity))]
    keys = list(rows[0])
    table = np.array([[r[k] for k in keys] for r in rows])
    return {"reducer": reducer, "tolerances": tol.name, "load_fraction": float(load_fraction),
            "input_torque": float(torque), "n_angles": n_angles, "seed": seed,
            "units": rows, "mean": dict(zip(keys, table.mean(axis=0).tolist())),
            "sd": dict(zip(keys, table.std(axis=0).tolist())),
            "geomean_39_40": float(np.sqrt(table[:, keys.index("order_39")].mean()
                                           * table[:, keys.index("order_40")].mean()))}


def compare_with_measurement(stats: dict, measured: MeasuredTE = MEASURED) -> list:
    """Rows (quantity, model mean, model sd, measured, ratio, allowed factor, ok).

    rms and pp must lie within a factor 1.5 of the measurement, each cycloid order (39, 40)
    within a factor 2 of the measured range, the other lines are reported without a verdict.
    """
    mean, sd = stats["mean"], stats["sd"]
    missing = [n for n in measured.cycloid_orders + measured.input_orders if f"order_{n}" not in mean]
    if missing:
        raise ParameterError("stats", f"orders {missing} not resolved by the record",
                             "compute the statistics with n_angles >= 512")
    rows = []

    def add(name, key, value, factor, lo=None, hi=None):
        lo = value if lo is None else lo
        hi = value if hi is None else hi
        m = mean[key]
        ratio = m / value if value else float("nan")
        ok = None if factor is None else bool(lo / factor <= m <= hi * factor)
        rows.append({"quantity": name, "model_mean": m, "model_sd": sd[key], "measured": value,
                     "measured_range": (lo, hi), "ratio": ratio, "factor": factor, "ok": ok})

    add("rms [arcsec]", "rms", measured.rms, 1.5)
    add("peak-to-peak [arcsec]", "pp", measured.pp, 1.5)
    add("order 1 [arcsec]", "order_1", measured.order1, None)
    lo, hi = measured.cycloid_range
    for n in measured.cycloid_orders:
        add(f"order {n} [arcsec]", f"order_{n}", math.sqrt(lo * hi), 2.0 if n in (39, 40) else None,
            lo, hi)
    lo, hi = measured.input_range
    for n in measured.input_orders:
        add(f"order {n} [arcsec]", f"order_{n}", math.sqrt(lo * hi), None, lo, hi)
    return rows


def fit_scale(shape, target: float = MEASURED.line_target, n_units: int = 10,
              bracket=(0.3, 3.0), tol: float = 0.02, **kw) -> tuple:
    """Scale factor of a tolerance preset that puts the 39/40 geometric mean on ``target``.

    Secant iteration on log(scale) → log(line): the lines grow about linearly with the error
    scale at a fixed light load, so a few iterations suffice.

    Returns
    -------
    scale, stats : float, dict
        The factor and :func:`healthy_te_statistics` of the scaled preset.
    """
    from ..defects.tolerances import get_tolerances

    shape = get_tolerances(shape)

    def line(s):
        st = healthy_te_statistics(tolerances=shape.scaled(s, name=f"{shape.name}x{s:.4g}"),
                                   n_units=n_units, **kw)
        return st["geomean_39_40"], st

    x0, x1 = math.log(bracket[0]), math.log(bracket[1])
    y0, _ = line(math.exp(x0))
    y1, st = line(math.exp(x1))
    f0, f1 = math.log(y0 / target), math.log(y1 / target)
    for _ in range(8):
        if abs(f1) < tol or f1 == f0:
            break
        x0, x1, f0 = x1, x1 - f1 * (x1 - x0) / (f1 - f0), f1
        y1, st = line(math.exp(x1))
        f1 = math.log(y1 / target)
    return math.exp(x1), st
