"""The ``[profile.<name>]``, ``[load.<name>]`` and ``[motor]`` tables of a scenario (issue 12).

Called by :func:`rvfault.datasets.scenario.parse_scenario` when ``[operating] profiles`` is
given; every key is checked with the scenario's checker (one-line errors naming the key and
the fix). Angles and speeds are written in degrees of the joint (the reducer output), as a
robot program states them, and converted to SI here, once.

.. code-block:: toml

    [operating]
    profiles = ["cruise", "pick_place"]    # instead of speeds_rpm and loads

    [profile.pick_place]
    load = "arm"                           # a [load.<name>] table (optional if only one)
    repeat = 2                             # the segments form one cycle, run this many times
    segments = [                           # inline tables: one line each (TOML 1.0)
      {kind = "s_curve", angle_deg = 90.0, max_speed_deg_s = 60.0, ...},
      {kind = "dwell", duration_s = 0.15},
    ]

    [load.arm]                             # every key optional (default 0)
    mass_kg = 40.0                         # link: gravity torque m g l cos(θ_out + θ0)
    arm_m = 0.5
    angle_offset_deg = 10.0                # θ0
    link_inertia_kg_m2 = 3.0
    coulomb_Nm = 10.0                      # output friction
    viscous_Nm_s_per_rad = 5.0
    constant_Nm = 0.0
    payload_kg = 0.0                       # payload step at payload_time_s of the profile
    payload_arm_m = 0.0
    payload_time_s = 0.0

    [motor]                                # optional; defaults of rvfault.dynamics.drive.joint.Motor
    speed_bandwidth_hz = 30.0

Segment kinds and their keys: ``constant`` (speed_deg_s, duration_s), ``ramp``
(speed_start_deg_s, speed_end_deg_s, duration_s), ``dwell`` (duration_s), ``trapezoid``
(angle_deg, max_speed_deg_s, max_acceleration_deg_s2), ``s_curve`` (the same and
max_jerk_deg_s3), ``reversal`` (speed_deg_s, acceleration_deg_s2), ``sine`` (amplitude_deg,
frequency_hz, cycles).
"""

from __future__ import annotations

import math

from ..errors import ParameterError

__all__ = ["parse_profiles", "SEGMENT_KEYS", "LOAD_KEYS", "MOTOR_KEYS"]

_D = math.pi / 180.0
#: Keys of each segment kind: scenario key -> (constructor argument, factor to SI).
SEGMENT_KEYS = {
    "constant": {"speed_deg_s": ("speed", _D), "duration_s": ("duration", 1.0)},
    "ramp": {"speed_start_deg_s": ("speed_start", _D), "speed_end_deg_s": ("speed_end", _D),
             "duration_s": ("duration", 1.0)},
    "dwell": {"duration_s": ("duration", 1.0)},
    "trapezoid": {"angle_deg": ("distance", _D), "max_speed_deg_s": ("max_speed", _D),
                  "max_acceleration_deg_s2": ("max_acceleration", _D)},
    "s_curve": {"angle_deg": ("distance", _D), "max_speed_deg_s": ("max_speed", _D),
                "max_acceleration_deg_s2": ("max_acceleration", _D),
                "max_jerk_deg_s3": ("max_jerk", _D)},
    "reversal": {"speed_deg_s": ("speed", _D), "acceleration_deg_s2": ("acceleration", _D)},
    "sine": {"amplitude_deg": ("amplitude", _D), "frequency_hz": ("frequency", 1.0),
             "cycles": ("cycles", None)},
}
LOAD_KEYS = {"constant_Nm": ("constant", 1.0), "mass_kg": ("mass", 1.0), "arm_m": ("arm", 1.0),
             "angle_offset_deg": ("angle_offset", _D),
             "link_inertia_kg_m2": ("link_inertia", 1.0), "coulomb_Nm": ("coulomb", 1.0),
             "viscous_Nm_s_per_rad": ("viscous", 1.0), "payload_kg": ("payload_mass", 1.0),
             "payload_arm_m": ("payload_arm", 1.0), "payload_time_s": ("payload_time", 1.0)}
MOTOR_KEYS = {"speed_bandwidth_hz": ("speed_bandwidth_hz", 1.0),
              "feedforward": ("feedforward", 1.0),
              "rotor_inertia_kg_m2": ("rotor_inertia", 1.0),
              "torque_constant_Nm_per_A": ("torque_constant", 1.0),
              "pole_pairs": ("pole_pairs", None), "rated_current_A": ("rated_current", 1.0),
              "ripple_6th": ("ripple_6th", 1.0), "offset_current_A": ("offset_current", 1.0),
              "gain_mismatch": ("gain_mismatch", 1.0)}
_PROFILE_KEYS = {"segments", "repeat", "load"}


def _values(c, table, keys, prefix, required):
    c.strict(table, set(keys), prefix)
    out = {}
    for k, (arg, factor) in keys.items():
        if k not in table:
            if required:
                c.fail(f"{prefix}{k}", "missing", f"add {k} (keys: {', '.join(keys)})")
            continue
        if factor is None:
            out[arg] = c.get(table, k, "int", prefix, check=lambda v: v >= 1,
                             fix="give a whole number >= 1")
        else:
            out[arg] = c.get(table, k, "num", prefix) * factor
    return out


def _build(c, key, cls, kwargs, keys=None, table=None):
    """``cls(**kwargs)``; its error names the scenario key and the value as written there
    (``keys``: the key table that maps scenario keys to arguments, ``table`` the values)."""
    try:
        return cls(**kwargs)
    except ParameterError as exc:
        arg = exc.what.rsplit(".", 1)[-1]
        for k, (a, _) in (keys or {}).items():
            if a == arg and table is not None and k in table:
                c.fail(f"{key}.{k}", f"{exc.problem} in SI units ({k} = {table[k]!r})", exc.fix)
        c.fail(key, exc.problem, exc.fix)


def parse_profiles(c, doc: dict, names, ratio: float) -> tuple:
    """The :class:`rvfault.dynamics.drive.joint.JointMotion` of each name of ``[operating]
    profiles`` (in order), from the tables of ``doc``; ``c`` is the scenario's checker."""
    from ..dynamics.drive.joint import JointLoad, JointMotion, Motor
    from ..dynamics.drive.profiles import SEGMENT_KINDS, Sequence

    profiles = c.get(doc, "profile", "table", "", fix="add a [profile.<name>] table for each "
                     "name of operating.profiles")
    loads = c.get(doc, "load", "table", "", fix="add a [load.<name>] table (the joint load)")
    motor_tab = c.get(doc, "motor", "table", "", default={})
    motor = _build(c, "motor", Motor, _values(c, motor_tab, MOTOR_KEYS, "motor.", False),
                   MOTOR_KEYS, motor_tab)
    load_objs = {}
    for lname, tab in loads.items():
        if not isinstance(tab, dict):
            c.fail(f"load.{lname}", "must be a table", f"write it as [load.{lname}]")
        load_objs[lname] = _build(c, f"load.{lname}", JointLoad,
                                  _values(c, tab, LOAD_KEYS, f"load.{lname}.", False),
                                  LOAD_KEYS, tab)
    if not load_objs:
        c.fail("load", "has no [load.<name>] table", "add one, e.g. [load.arm] mass_kg = 40.0")
    for pname in profiles:
        if pname not in names:
            c.fail(f"profile.{pname}", "is not listed in operating.profiles",
                   f"add \"{pname}\" to operating.profiles or delete the table")
    out = []
    for pname in names:
        if pname not in profiles:
            c.fail("operating.profiles", f"names {pname!r} but there is no [profile.{pname}]",
                   f"add a [profile.{pname}] table")
        tab = profiles[pname]
        pre = f"profile.{pname}."
        if not isinstance(tab, dict):
            c.fail(f"profile.{pname}", "must be a table", f"write it as [profile.{pname}]")
        c.strict(tab, _PROFILE_KEYS, pre)
        lname = c.get(tab, "load", "str", pre, default=next(iter(load_objs)) if len(load_objs)
                      == 1 else ..., check=lambda s: s in load_objs,
                      fix=f"name one of the load tables: {', '.join(load_objs)}")
        repeat = c.get(tab, "repeat", "int", pre, default=1, check=lambda v: 1 <= v <= 1000,
                       fix="give how many times the cycle runs, 1 to 1000")
        segs_in = c.get(tab, "segments", "list", pre, fix="list the segments, e.g. "
                        "[{kind = \"dwell\", duration_s = 0.2}]")
        if not segs_in:
            c.fail(f"{pre}segments", "is empty", "list at least one segment")
        segs = []
        for n, seg in enumerate(segs_in):
            where = f"{pre}segments[{n}]"
            if not isinstance(seg, dict):
                c.fail(where, "must be an inline table", "write {kind = \"dwell\", ...}")
            kind = seg.get("kind")
            if kind not in SEGMENT_KEYS:
                c.fail(f"{where}.kind", f"unknown kind {kind!r}",
                       f"use one of {', '.join(SEGMENT_KEYS)}")
            rest = {k: v for k, v in seg.items() if k != "kind"}
            kw = _values(c, rest, SEGMENT_KEYS[kind], f"{where}.", True)
            segs.append(_build(c, where, SEGMENT_KINDS[kind], kw, SEGMENT_KEYS[kind], rest))
        prof = _build(c, f"{pre}segments", Sequence, {"segments": tuple(segs), "repeat": repeat})
        out.append(JointMotion(prof, load_objs[lname], motor, pname))
    return tuple(out)


def peak_input_rpm(motion, ratio: float) -> float:
    """Largest commanded input speed of a profile [rpm]."""
    import numpy as np

    from ..dynamics.drive.profiles import evaluate, pieces

    P = pieces(motion.profile)
    t = np.linspace(0.0, P.end, 20001)
    t = np.concatenate([t, P.t0])
    return float(np.abs(evaluate(motion.profile, t).speed).max() * ratio * 60 / (2 * math.pi))
