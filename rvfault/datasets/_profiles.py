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

__all__ = ["parse_profiles", "SEGMENT_KEYS", "LOAD_KEYS", "MOTOR_KEYS", "load_extremes",
           "check_load_bounds", "PEAK_TORQUE_FACTOR", "MAX_INERTIA_RATIO"]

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
            if kind is None:
                c.fail(f"{where}.kind", "missing: every segment names its kind",
                       f"add kind = \"...\" with one of {', '.join(SEGMENT_KEYS)}, e.g. "
                       "{kind = \"dwell\", duration_s = 0.2}")
            if kind not in SEGMENT_KEYS:
                c.fail(f"{where}.kind", f"unknown kind {kind!r}",
                       f"use one of {', '.join(SEGMENT_KEYS)}")
            rest = {k: v for k, v in seg.items() if k != "kind"}
            kw = _values(c, rest, SEGMENT_KEYS[kind], f"{where}.", True)
            segs.append(_build(c, where, SEGMENT_KINDS[kind], kw, SEGMENT_KEYS[kind], rest))
        prof = _build(c, f"{pre}segments", Sequence, {"segments": tuple(segs), "repeat": repeat})
        out.append(JointMotion(prof, load_objs[lname], motor, pname))
    return tuple(out)


#: Largest peak joint torque of a profile, as a multiple of the reducer's rated output torque
#: [-]: the bound of the constant-speed grid (``operating.loads`` <= 3); the RV-E catalogue
#: allows 2.5x rated while starting and stopping and 5x momentarily (an emergency stop).
PEAK_TORQUE_FACTOR = 3.0
#: Largest ratio of the load inertia seen by the motor (link and payload inertia / i^2) to the
#: rotor inertia [-]: servo makers rate a speed loop for 10-30x; above it the loop's bandwidth
#: and the motor current are not what the [motor] table describes.
MAX_INERTIA_RATIO = 30.0


def load_extremes(motion, ratio: float) -> dict:
    """The largest joint torque and inertia ratio of a profile run.

    ``peak_joint_torque_Nm``: max over the profile of |T_L(t, θ, θ̇) + J(t) θ̈_out| [N·m],
    the torque the reducer's output carries (gravity, friction, inertia, payload);
    ``inertia_ratio``: max over t of ``J(t) / i²`` over the motor's rotor inertia [-].
    """
    import numpy as np

    from ..dynamics.drive.profiles import evaluate, pieces

    P = pieces(motion.profile)
    t = np.concatenate([np.linspace(0.0, P.end, 20001), P.t0])
    k = evaluate(motion.profile, t)
    from ..dynamics.drive.joint import COULOMB_SMOOTHING, GRAVITY

    L = motion.load
    on = t >= L.payload_time
    cos = np.cos(k.angle + L.angle_offset)
    parts = {                                  # scenario key -> its torque [N·m]
        "constant_Nm": np.full_like(t, L.constant),
        "mass_kg": L.mass * L.arm * GRAVITY * cos,
        "payload_kg": L.payload_mass * L.payload_arm * on * (GRAVITY * cos
                                                             + L.payload_arm * k.acceleration),
        "coulomb_Nm": L.coulomb * np.tanh(k.speed / COULOMB_SMOOTHING),
        "viscous_Nm_s_per_rad": L.viscous * k.speed,
        "link_inertia_kg_m2": L.link_inertia * k.acceleration,
    }
    torque = sum(parts.values())
    i = int(np.argmax(np.abs(torque)))
    return {"peak_joint_torque_Nm": float(abs(torque[i])),
            "peak_key": max(parts, key=lambda q: abs(parts[q][i])),
            "inertia_ratio": float(np.max(L.inertia(t)) / ratio ** 2
                                   / motion.motor.rotor_inertia)}


def check_load_bounds(c, motions, ratio: float, rated_input_torque: float,
                      allow: bool, load_names: dict) -> dict:
    """Refuse a profile whose joint load is beyond what the reducer and the motor are rated for
    (:data:`PEAK_TORQUE_FACTOR` x the rated output torque, :data:`MAX_INERTIA_RATIO`), naming
    the load key; ``allow`` (``operating.allow_overload = true``) accepts it. Returns the
    extremes of each profile (the card states them)."""
    rated_out = rated_input_torque * ratio
    out = {}
    for m in motions:
        x = load_extremes(m, ratio)
        out[m.name] = dict(x, rated_output_torque_Nm=rated_out)
        if allow:
            continue
        lname = load_names.get(m.name, "<name>")
        if x["inertia_ratio"] > MAX_INERTIA_RATIO:
            key = ("payload_kg" if m.load.payload_mass * m.load.payload_arm ** 2
                   > m.load.link_inertia else "link_inertia_kg_m2")
            c.fail(f"load.{lname}.{key}", f"profile {m.name}: the motor sees "
                   f"{x['inertia_ratio']:.4g} x its rotor inertia (J / i² over "
                   f"motor.rotor_inertia_kg_m2; at most {MAX_INERTIA_RATIO:g} x)",
                   f"lower link_inertia_kg_m2 + payload_kg·payload_arm_m² to at most "
                   f"{_floor4(MAX_INERTIA_RATIO * m.motor.rotor_inertia * ratio ** 2):g} "
                   "kg·m², "
                   "raise motor.rotor_inertia_kg_m2, or set operating.allow_overload = true to "
                   "simulate it anyway (the dataset card records it)")
        if x["peak_joint_torque_Nm"] > PEAK_TORQUE_FACTOR * rated_out:
            peak = x["peak_joint_torque_Nm"]
            c.fail(f"load.{lname}.{x['peak_key']}", f"profile {m.name} loads the joint with "
                   f"up to {peak:.4g} N·m, {peak / rated_out:.3g} x the reducer's rated "
                   f"{rated_out:.4g} N·m (at most {PEAK_TORQUE_FACTOR:g} x: the bound of "
                   "operating.loads)",
                   f"lower the load (mass_kg, arm_m, payload_kg, link_inertia_kg_m2, friction) "
                   f"or the profile's acceleration, or set operating.allow_overload = true to "
                   "simulate it anyway (the dataset card records it)")
    return out


def profile_facts(scenario) -> dict | None:
    """What the card says of each profile of a scenario (None at constant speed): duration,
    input speed range, reversals, whether it holds one constant speed, the peak joint torque
    against the rated one, the inertia ratio, and whether the scenario allows an overload."""
    import numpy as np

    from ..dynamics.drive.profiles import Constant, evaluate, pieces

    if not scenario.profiles:
        return None
    ratio = scenario.design().geometry.ratio
    rows = []
    for m in scenario.profiles:
        P = pieces(m.profile)
        t = np.concatenate([np.linspace(0.0, P.end, 20001), P.t0])
        t.sort()
        rpm = evaluate(m.profile, t).speed * ratio * 60 / (2 * math.pi)
        moving = rpm[np.abs(rpm) > 1e-6 * max(np.abs(rpm).max(), 1e-30)]
        segs = getattr(m.profile, "segments", ())
        constant = (bool(segs) and all(isinstance(g, Constant) for g in segs)
                    and len({g.speed for g in segs}) == 1)
        x = load_extremes(m, ratio)
        rows.append({"profile": m.name, "duration_s": float(P.end), "constant_speed": constant,
                     "input_rpm_min": float(np.abs(rpm).min()),
                     "input_rpm_max": float(np.abs(rpm).max()),
                     "reversals": int(np.count_nonzero(np.diff(np.sign(moving)) != 0)),
                     "peak_joint_torque_Nm": x["peak_joint_torque_Nm"],
                     "rated_output_torque_Nm": float(scenario.rated_torque * ratio),
                     "inertia_ratio": x["inertia_ratio"]})
    return {"allow_overload": bool(scenario.allow_overload), "profiles": rows}


def _floor4(x: float) -> float:
    """``x`` rounded down to 4 significant digits (a bound that, written back, still holds)."""
    if x <= 0:
        return x
    q = 10.0 ** (math.floor(math.log10(x)) - 3)
    return math.floor(x / q) * q


def peak_input_rpm(motion, ratio: float) -> float:
    """Largest commanded input speed of a profile [rpm]."""
    import numpy as np

    from ..dynamics.drive.profiles import evaluate, pieces

    P = pieces(motion.profile)
    t = np.linspace(0.0, P.end, 20001)
    t = np.concatenate([t, P.t0])
    return float(np.abs(evaluate(motion.profile, t).speed).max() * ratio * 60 / (2 * math.pi))
