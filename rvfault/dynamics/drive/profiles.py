"""Motion profiles of a robot joint: pure kinematics, evaluated exactly and vectorised.

A profile is the commanded angle of one coordinate (rvfault uses the joint, i.e. the reducer
output) as a function of time, with its speed, acceleration and jerk. Every segment except
:class:`Sine` is a piecewise polynomial of degree <= 3 (piecewise-constant jerk, with
acceleration steps allowed for :class:`Ramp`, :class:`Trapezoid` and :class:`Reversal`), so
:func:`evaluate` integrates it in closed form: the angle is the exact integral of the speed,
with no quadrature error (the tests check it against a numerical integration).

Segments (all SI: rad, rad/s, rad/s², rad/s³, s; a sign of the angle or speed gives the
direction):

* :class:`Constant` ``(speed, duration)``: constant speed.
* :class:`Ramp` ``(speed_start, speed_end, duration)``: run-up or coast-down at constant
  acceleration.
* :class:`Dwell` ``(duration)``: at rest.
* :class:`Trapezoid` ``(distance, max_speed, max_acceleration)``: a rest-to-rest
  point-to-point move with bang-coast-bang acceleration; a triangle when ``max_speed`` is not
  reached.
* :class:`SCurve` ``(distance, max_speed, max_acceleration, max_jerk)``: a rest-to-rest move
  with the seven-phase jerk-limited profile (jerk ±J_max, acceleration ≤ A_max, speed ≤
  V_max). When the distance is too short for V_max the peak speed v solves
  ``v (v/A + A/J) = D`` (A reached) or ``2 v^{3/2} / √J = D`` (A not reached).
* :class:`Reversal` ``(speed, acceleration)``: from ``+speed`` to ``-speed`` at constant
  acceleration (crosses zero speed once: the flanks of the cycloid stage change over).
* :class:`Sine` ``(amplitude, frequency, cycles)``: ``θ = A (1 − cos 2πft)``, an oscillating
  joint that starts and ends at rest (an acceleration step ``A (2πf)²`` at both ends).
* :class:`Sequence` ``(segments, repeat)``: the segments one after the other (each starts
  where the previous ended), repeated; consecutive segments must meet at the same speed.

Examples
--------
>>> import numpy as np
>>> move = SCurve(distance=np.pi / 2, max_speed=1.0, max_acceleration=4.0, max_jerk=40.0)
>>> cycle = Sequence((move, Dwell(0.2), SCurve(-np.pi / 2, 1.0, 4.0, 40.0), Dwell(0.2)),
...                  repeat=2)
>>> k = evaluate(cycle, np.array([0.0, cycle.duration]))
>>> np.round(k.angle, 12).tolist(), np.round(k.speed, 12).tolist()
([0.0, 0.0], [0.0, 0.0])
>>> round(float(evaluate(move, [move.duration]).angle[0]), 12) == round(np.pi / 2, 12)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError

__all__ = ["Constant", "Ramp", "Dwell", "Trapezoid", "SCurve", "Reversal", "Sine", "Sequence",
           "ProfileState", "evaluate", "pieces", "scurve_peak", "segment_table",
           "SEGMENT_KINDS", "PHASES"]

#: Phase names of :func:`segment_table` (what a feature window is labelled with).
PHASES = ("dwell", "cruise", "accelerate", "decelerate", "oscillate")


def _finite(what, value, positive=False, nonzero=False):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
            or not math.isfinite(float(value)):
        raise ParameterError(what, f"must be a finite number, got {value!r}",
                             "give the value in SI units")
    v = float(value)
    if positive and not v > 0:
        raise ParameterError(what, f"must be > 0, got {v!r}", "give a positive value")
    if nonzero and v == 0:
        raise ParameterError(what, "must be non-zero", "give a non-zero value (its sign is the "
                             "direction)")
    return v


@dataclass(frozen=True)
class Constant:
    """Constant speed ``speed`` [rad/s] for ``duration`` [s]."""

    speed: float
    duration: float

    def __post_init__(self):
        _finite("profile.speed", self.speed)
        _finite("profile.duration", self.duration, positive=True)


@dataclass(frozen=True)
class Ramp:
    """Constant acceleration from ``speed_start`` to ``speed_end`` [rad/s] in ``duration`` [s]."""

    speed_start: float
    speed_end: float
    duration: float

    def __post_init__(self):
        _finite("profile.speed_start", self.speed_start)
        _finite("profile.speed_end", self.speed_end)
        _finite("profile.duration", self.duration, positive=True)


@dataclass(frozen=True)
class Dwell:
    """At rest for ``duration`` [s]."""

    duration: float

    def __post_init__(self):
        _finite("profile.duration", self.duration, positive=True)


@dataclass(frozen=True)
class Trapezoid:
    """Rest-to-rest move of ``distance`` [rad] with speed ≤ ``max_speed`` [rad/s] and
    acceleration ±``max_acceleration`` [rad/s²]."""

    distance: float
    max_speed: float
    max_acceleration: float

    def __post_init__(self):
        _finite("profile.distance", self.distance, nonzero=True)
        _finite("profile.max_speed", self.max_speed, positive=True)
        _finite("profile.max_acceleration", self.max_acceleration, positive=True)


@dataclass(frozen=True)
class SCurve:
    """Rest-to-rest jerk-limited move of ``distance`` [rad]: speed ≤ ``max_speed`` [rad/s],
    |acceleration| ≤ ``max_acceleration`` [rad/s²], |jerk| ≤ ``max_jerk`` [rad/s³]."""

    distance: float
    max_speed: float
    max_acceleration: float
    max_jerk: float

    def __post_init__(self):
        _finite("profile.distance", self.distance, nonzero=True)
        _finite("profile.max_speed", self.max_speed, positive=True)
        _finite("profile.max_acceleration", self.max_acceleration, positive=True)
        _finite("profile.max_jerk", self.max_jerk, positive=True)


@dataclass(frozen=True)
class Reversal:
    """From ``+speed`` to ``-speed`` [rad/s] at constant ``acceleration`` [rad/s²] (> 0)."""

    speed: float
    acceleration: float

    def __post_init__(self):
        _finite("profile.speed", self.speed, nonzero=True)
        _finite("profile.acceleration", self.acceleration, positive=True)


@dataclass(frozen=True)
class Sine:
    """``θ = A (1 − cos 2πft)`` for ``cycles`` whole cycles: ``amplitude`` A [rad] (half the
    swing), ``frequency`` f [Hz]."""

    amplitude: float
    frequency: float
    cycles: int = 1

    def __post_init__(self):
        _finite("profile.amplitude", self.amplitude, nonzero=True)
        _finite("profile.frequency", self.frequency, positive=True)
        if isinstance(self.cycles, bool) or not isinstance(self.cycles, int) or self.cycles < 1:
            raise ParameterError("profile.cycles", f"must be a whole number >= 1, got "
                                 f"{self.cycles!r}", "give the number of oscillation cycles")


@dataclass(frozen=True)
class Sequence:
    """``segments`` one after the other, the whole repeated ``repeat`` times (a duty cycle)."""

    segments: tuple
    repeat: int = 1

    def __post_init__(self):
        if not isinstance(self.segments, tuple) or not self.segments:
            raise ParameterError("profile.segments", "must be a non-empty tuple of segments",
                                 "list at least one segment")
        if isinstance(self.repeat, bool) or not isinstance(self.repeat, int) or self.repeat < 1:
            raise ParameterError("profile.repeat", f"must be a whole number >= 1, got "
                                 f"{self.repeat!r}", "give how many times the cycle runs")
        pieces(self)                                   # checks speed continuity

    @property
    def duration(self) -> float:
        return self.repeat * sum(s.duration for s in self.segments)


SEGMENT_KINDS = {"constant": Constant, "ramp": Ramp, "dwell": Dwell, "trapezoid": Trapezoid,
                 "s_curve": SCurve, "reversal": Reversal, "sine": Sine}


# --------------------------------------------------------------------------- piece tables

def _trapezoid_pieces(d, vmax, amax):
    s = math.copysign(1.0, d)
    D = abs(d)
    if vmax * vmax / amax >= D:                       # triangle
        ta, tc, v = math.sqrt(D / amax), 0.0, math.sqrt(D * amax)
    else:
        ta, v = vmax / amax, vmax
        tc = (D - v * ta) / v
    out = [(ta, s * amax, 0.0, "accelerate")]
    if tc > 0:
        out.append((tc, 0.0, 0.0, "cruise"))
    out.append((ta, -s * amax, 0.0, "decelerate"))
    return out


def scurve_peak(distance: float, max_speed: float, max_acceleration: float,
                max_jerk: float) -> tuple:
    """``(peak speed, peak acceleration)`` of a rest-to-rest jerk-limited move (module text).

    >>> scurve_peak(10.0, 1.0, 4.0, 40.0)
    (1.0, 4.0)
    """
    D, V, A, J = abs(distance), max_speed, max_acceleration, max_jerk

    def phase(v):                                      # accel-phase time, peak acceleration
        return (v / A + A / J, A) if v >= A * A / J else (2 * math.sqrt(v / J), math.sqrt(v * J))

    v = V
    if v * phase(v)[0] > D:                            # no cruise at V: lower the peak speed
        v = 0.5 * A * (-A / J + math.sqrt((A / J) ** 2 + 4 * D / A))
        if v < A * A / J:
            v = (D * math.sqrt(J) / 2) ** (2.0 / 3.0)
    return v, phase(v)[1]


def _scurve_pieces(d, vmax, amax, jmax):
    s = math.copysign(1.0, d)
    v, a = scurve_peak(d, vmax, amax, jmax)
    tj = a / jmax
    tca = max(v / a - tj, 0.0)                         # constant-acceleration time
    t_acc = 2 * tj + tca
    tv = max((abs(d) - v * t_acc) / v, 0.0)
    out = [(tj, 0.0, s * jmax, "accelerate")]
    if tca > 0:
        out.append((tca, s * a, 0.0, "accelerate"))
    out.append((tj, s * a, -s * jmax, "accelerate"))
    if tv > 0:
        out.append((tv, 0.0, 0.0, "cruise"))
    out.append((tj, 0.0, -s * jmax, "decelerate"))
    if tca > 0:
        out.append((tca, -s * a, 0.0, "decelerate"))
    out.append((tj, -s * a, s * jmax, "decelerate"))
    return out


def _segment_pieces(seg):
    """(duration, acceleration at start, jerk, phase) of each polynomial piece, and the
    entry speed and exit speed of the segment; Sine is one non-polynomial piece."""
    if isinstance(seg, Constant):
        return [(seg.duration, 0.0, 0.0, "cruise" if seg.speed else "dwell")], seg.speed, seg.speed
    if isinstance(seg, Dwell):
        return [(seg.duration, 0.0, 0.0, "dwell")], 0.0, 0.0
    if isinstance(seg, Ramp):
        a = (seg.speed_end - seg.speed_start) / seg.duration
        speeding = abs(seg.speed_end) > abs(seg.speed_start)
        return ([(seg.duration, a, 0.0, "accelerate" if speeding else "decelerate")],
                seg.speed_start, seg.speed_end)
    if isinstance(seg, Reversal):
        half = abs(seg.speed) / seg.acceleration
        a = -math.copysign(seg.acceleration, seg.speed)
        return [(half, a, 0.0, "decelerate"), (half, a, 0.0, "accelerate")], seg.speed, -seg.speed
    if isinstance(seg, Trapezoid):
        return _trapezoid_pieces(seg.distance, seg.max_speed, seg.max_acceleration), 0.0, 0.0
    if isinstance(seg, SCurve):
        return (_scurve_pieces(seg.distance, seg.max_speed, seg.max_acceleration, seg.max_jerk),
                0.0, 0.0)
    if isinstance(seg, Sine):
        return [(seg.cycles / seg.frequency, math.nan, 0.0, "oscillate")], 0.0, 0.0
    raise ParameterError("profile", f"unknown segment {seg!r}",
                         f"use one of {', '.join(c.__name__ for c in SEGMENT_KINDS.values())}")


for _cls in (Trapezoid, SCurve, Reversal, Sine):         # derived durations [s]
    _cls.duration = property(lambda self: sum(p[0] for p in _segment_pieces(self)[0]))


@dataclass(frozen=True, eq=False)
class _Pieces:
    t0: np.ndarray          # start time of each piece [s]
    p0: np.ndarray          # angle, speed, acceleration at the start; jerk
    v0: np.ndarray
    a0: np.ndarray
    j: np.ndarray
    sine: np.ndarray        # (amplitude, 2πf) for a Sine piece, nan otherwise
    phase: tuple
    segment: np.ndarray     # index of the segment in the sequence (cycle-local)
    cycle: np.ndarray
    end: float


def pieces(profile) -> _Pieces:
    """The profile as a table of exact polynomial pieces (module docstring)."""
    segs = profile.segments if isinstance(profile, Sequence) else (profile,)
    repeat = profile.repeat if isinstance(profile, Sequence) else 1
    rows = []
    t = p = 0.0
    v_prev = None
    for c in range(repeat):
        for k, seg in enumerate(segs):
            table, v_in, v_out = _segment_pieces(seg)
            if v_prev is not None and abs(v_in - v_prev) > 1e-9 * max(1.0, abs(v_prev)):
                raise ParameterError("profile.segments", f"segment {k + 1} ({type(seg).__name__}"
                                     f") starts at {v_in:g} rad/s after a segment that ends at "
                                     f"{v_prev:g} rad/s", "insert a ramp between them, or "
                                     "start and end each move at rest")
            v = v_in
            for dur, a, jerk, ph in table:
                if isinstance(seg, Sine):
                    w = 2 * math.pi * seg.frequency
                    rows.append((t, p, 0.0, seg.amplitude * w * w, 0.0, seg.amplitude, w, ph,
                                 k, c))
                    t += dur                                   # whole cycles: back where it began
                    continue
                rows.append((t, p, v, a, jerk, math.nan, math.nan, ph, k, c))
                p += v * dur + a * dur ** 2 / 2 + jerk * dur ** 3 / 6
                v += a * dur + jerk * dur ** 2 / 2
                t += dur
            v_prev = v_out
            if not isinstance(seg, Sine) and abs(v - v_out) > 1e-9 * max(1.0, abs(v_out)):
                raise AssertionError(f"segment pieces do not end at {v_out}: {v}")   # a bug
            v = v_out
    col = list(zip(*rows))
    arr = lambda i: np.asarray(col[i], dtype=float)   # noqa: E731
    return _Pieces(t0=arr(0), p0=arr(1), v0=arr(2), a0=arr(3), j=arr(4),
                   sine=np.stack([arr(5), arr(6)], axis=1), phase=tuple(col[7]),
                   segment=np.asarray(col[8], dtype=np.int64),
                   cycle=np.asarray(col[9], dtype=np.int64), end=t)


def _duration(profile) -> float:
    return pieces(profile).end


@dataclass(frozen=True, eq=False)
class ProfileState:
    """A profile evaluated at times ``t`` [s]: ``angle`` [rad], ``speed`` [rad/s],
    ``acceleration`` [rad/s²], ``jerk`` [rad/s³] (arrays of t's shape). Before 0 the profile
    holds its start (at its start speed), after its end its end state (at its end speed)."""

    angle: np.ndarray
    speed: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray


def evaluate(profile, t) -> ProfileState:
    """Angle, speed, acceleration and jerk of a profile at times t [s] (exact; vectorised).

    Examples
    --------
    >>> k = evaluate(Ramp(0.0, 2.0, 1.0), [0.5, 1.0, 2.0])
    >>> k.angle.tolist(), k.speed.tolist()
    ([0.25, 1.0, 3.0], [1.0, 2.0, 2.0])
    """
    P = pieces(profile)
    t = np.asarray(t, dtype=float)
    i = np.clip(np.searchsorted(P.t0, t, side="right") - 1, 0, P.t0.size - 1)
    # the state at the end (for t past it): the last piece run to its end
    tau = np.clip(t - P.t0[i], 0.0, None)
    before = t < 0
    last = i == P.t0.size - 1
    dur_last = P.end - P.t0[-1]
    after = last & (tau > dur_last)
    tau_eff = np.where(after, dur_last, tau)
    a0, j, v0 = P.a0[i], P.j[i], P.v0[i]
    poly = ~np.isfinite(P.sine[i, 0])
    ang = np.where(poly, P.p0[i] + v0 * tau_eff + a0 * tau_eff ** 2 / 2
                   + j * tau_eff ** 3 / 6, 0.0)
    spd = np.where(poly, v0 + a0 * tau_eff + j * tau_eff ** 2 / 2, 0.0)
    acc = np.where(poly, a0 + j * tau_eff, 0.0)
    jrk = np.where(poly, j, 0.0)
    if not poly.all():
        A, w = P.sine[i, 0], P.sine[i, 1]
        with np.errstate(invalid="ignore"):
            x = w * tau_eff
            ang = np.where(poly, ang, P.p0[i] + A * (1 - np.cos(x)))
            spd = np.where(poly, spd, A * w * np.sin(x))
            acc = np.where(poly, acc, A * w * w * np.cos(x))
            jrk = np.where(poly, jrk, -A * w ** 3 * np.sin(x))
    # outside the profile: hold the start/end speed, no acceleration
    v_start, v_end = float(P.v0[0]), float(spd[after][0]) if after.any() else 0.0
    if after.any():
        ang = np.where(after, ang + v_end * (tau - tau_eff), ang)
        acc = np.where(after, 0.0, acc)
        jrk = np.where(after, 0.0, jrk)
    if before.any():
        ang = np.where(before, P.p0[0] + v_start * t, ang)
        spd = np.where(before, v_start, spd)
        acc = np.where(before, 0.0, acc)
        jrk = np.where(before, 0.0, jrk)
    return ProfileState(angle=ang, speed=spd, acceleration=acc, jerk=jrk)


def segment_table(profile) -> dict:
    """Phases of a profile as arrays over its pieces, merged where neighbours share a phase.

    Returns
    -------
    dict
        ``start`` [s], ``end`` [s], ``phase`` (names of :data:`PHASES`), ``segment``
        (index within the cycle), ``cycle``.

    Examples
    --------
    >>> tab = segment_table(Trapezoid(1.0, 1.0, 4.0))
    >>> tab["phase"], [round(x, 3) for x in tab["end"]]
    (['accelerate', 'cruise', 'decelerate'], [0.25, 1.0, 1.25])
    """
    P = pieces(profile)
    ends = np.append(P.t0[1:], P.end)
    out = {"start": [], "end": [], "phase": [], "segment": [], "cycle": []}
    for k in range(P.t0.size):
        key = (P.phase[k], int(P.segment[k]), int(P.cycle[k]))
        if out["phase"] and (out["phase"][-1], out["segment"][-1], out["cycle"][-1]) == key:
            out["end"][-1] = float(ends[k])
            continue
        out["start"].append(float(P.t0[k]))
        out["end"].append(float(ends[k]))
        out["phase"].append(key[0])
        out["segment"].append(key[1])
        out["cycle"].append(key[2])
    return out

