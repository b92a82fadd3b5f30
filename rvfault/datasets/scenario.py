"""Scenarios: the TOML description of a dataset, loaded strictly.

A scenario names a reducer preset, the fault conditions, the operating grid, the record and
the root seed. Every key is checked: an unknown key, a wrong type, an impossible value or a
sampling rate too low for the requested mesh harmonics raises :class:`ScenarioError` naming the
file, the key and the fix.

Format
------
.. code-block:: toml

    name = "quickstart"            # dataset name, [A-Za-z0-9_-]; default output datasets/<name>/
    description = "..."            # optional
    model = "contact"              # optional: "contact" (default) or "paper-linear"
    reducer = "rv81"               # reducer preset (rvfault.dynamics.presets: paper, rv81)
    seed = 20240601                # root seed (int >= 0)

    [faults]
    classes = ["healthy", "pin_hole", "cycloid_pitch", "cycloid_runout",
               "carrier_hole", "bearing_runout"]
    severities = [3.0, 6.0]        # size of the faulty part (not for healthy): see below
    combined = [["pin_hole", "carrier_hole"]]   # optional combined faults, same severities
    tolerances = "calibrated"      # contact model only: "paper" or "calibrated"; default
                                   # "paper" for reducer "paper", "calibrated" otherwise
    healthy_tolerance = 1.0        # optional, see below
    balance_healthy = false        # optional: as many healthy units as each fault class
    baselines = 2                  # optional: healthy twins of every faulted unit, see below

    [operating]
    speeds_rpm = [1000.0, 1500.0]  # input (motor) speeds [rpm]
    loads = [0.5, 1.0]             # fraction of rated input torque (or loads_Nm = [...] [N·m]);
                                   # contact model: a negative load is a reverse run
    rated_torque_Nm = 5.086        # optional; default the preset's rated input torque

    [record]
    units_per_cell = 2             # units per fault condition, each run at every grid point
    output_revolutions = 1.0       # record length in output revolutions at the lowest speed
    # duration_s = 2.0             # ... or in seconds (exactly one of the two)
    fs_hz = 20480.0                # sensor sampling rate [Hz]
    mesh_harmonics = 3             # mesh harmonics the anti-aliasing band must hold
    channels = ["acc_housing_1", ...]   # optional, default every channel
    snr_db = 30.0                  # optional, default no noise
    solver_max_step_us = 12.5      # optional, contact model: largest Newmark step (default 25)
    liftoff_substeps = 16          # optional, contact model: runs in which a disc lifts off
                                   # integrated again with this many steps per grid sample
    drive_line = "rig"             # optional, contact model: "prescribed" (default: the input
                                   # angle is prescribed), "rig" (motor, couplings, torque
                                   # transducer) or "joint" (the motor's shaft on the input)
    friction = "preset"            # optional, contact model: "off" (default: frictionless) or
                                   # "preset" (the reducer preset's FrictionModel: pins,
                                   # bearings and meshes in the equations of motion)

    [generation]                   # optional
    batch_runs = 16                # runs per batch (= per shard), one speed per batch
    spectrum_max_hz = 5000.0       # spectra stored up to this frequency (default fs/2)

Models and severities
---------------------
``model = "contact"`` (the default) simulates the pin-resolved, one-sided cycloid contact
(:func:`rvfault.dynamics.contact.solver.simulate_contact`) with the part errors of
:func:`rvfault.dynamics.defects.tolerances.draw_part_errors` drawn from the ``[faults] tolerances`` preset
(:func:`rvfault.dynamics.defects.tolerances.get_tolerances`). A severity is then the size of the raised
part (realised rms of a scatter or series, magnitude of an offset) as a multiple of its
expected healthy size, in (0, 50]; ``healthy_tolerance = x`` scales every healthy part of the
preset by x (``TolerancePreset.scaled``), in (0, 50].

Local faults (``pin_wear``, ``pin_missing``, ``lobe_spall``, ``crank_bearing_outer``,
``crank_bearing_inner``, ``main_bearing_outer``; contact model only,
:mod:`rvfault.dynamics.defects.local_faults`) have a physical size instead of a multiple:
``local_sizes = { pin_wear = [10.0, 20.0], lobe_spall = [800.0] }`` in ``[faults]`` gives the
sizes of each (µm; 1 for a missing pin), one fault condition per size; a combination with
distributed classes runs every severity with every size of its local classes. The severity of a
local-only condition is its size.

``model = "paper-linear"`` is the paper's linear equivalent model
(:mod:`rvfault.dynamics.linear.solver`) with the eight equivalent errors of
:func:`rvfault.dynamics.defects.fault_classes.draw_equivalent_errors`: a severity is a multiple of the paper's typical δ (at most
δ = 1 mm), healthy units draw δ uniform in [0, healthy_tolerance]·typical, and the key
``tolerances`` does not apply (an error). Its datasets are byte-for-byte those of before the
contact model (signals and spectra shards).

Reverse runs (issue 21): with the contact model a load may be negative (``loads`` in [-3, 3],
``loads_Nm`` within ±3 rated): the input torque then acts against the positive sense, as in a
braking run at the (positive) speed of the grid, and the lobes' coast flanks carry it, so the
unit meets its coast-flank profile errors (:mod:`rvfault.dynamics.defects.unit_errors`). The
frictionless contact's loads do not depend on the sense of rotation, only on that of the
torque, so this is also the flank contact of a backward run; with friction the two differ (the
pins' friction follows the sliding, i.e. the rotation: ``tests/dynamics/test_flanks.py``). The
constant-speed grid runs forwards; a backward run is a profile segment of negative speed
(``constant`` with ``speed_deg_s < 0``, ``reversal``), its flank that of its torque. The runs
table's ``direction``
column says which flank carried each run (a profile whose load changes sign: ``reversing``).
The paper-linear model has one flank: its loads stay >= 0.

The key ``pin_ripple`` (any table) was removed in issue 10 and is refused by name.

Runs and units
--------------
A *unit* is one manufactured reducer of one fault condition; it is run at every grid point
(speed, load), as a rig tests one specimen over its operating range. Runs are ordered by speed,
load, fault condition and unit; run i takes the seed ``SeedSequence(seed).spawn(n_runs)[i]``
(noise), unit u the seed ``SeedSequence(seed, spawn_key=(UNIT_STREAM, u))`` (its errors), so
neither depends on which worker ran what.

Balanced classes and baseline twins (issue 22)
----------------------------------------------
``balance_healthy = true`` repeats the healthy condition as many times as the fault class
with the most conditions has (severities x sizes), each with its own units: as many healthy
runs as each such class. ``baselines = true`` appends, after every condition, one *baseline
twin* per faulted condition (``baselines = k``: k of them; ``true`` is 1): its units (the same
unit ids, hence the same unit seeds and, by :func:`rvfault.dynamics.defects.tolerances.draw_unit`'s
fixed draw order, the same part errors) run healthy at every grid point, with their own run
seeds (noise). The monitored-unit task takes the first twin as the unit's baseline and the
others as healthy repeats (the records of the unit before any fault), so it needs k >= 2. A unit id then holds the healthy
baseline and the faulted runs of one reducer: the monitored-unit task
(:mod:`rvfault.learn.monitoring`) compares them; every split by unit keeps both on one side.
"""

from __future__ import annotations

import hashlib
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..errors import ParameterError, ScenarioError

__all__ = ["Scenario", "RunSpec", "Runs", "load_scenario", "parse_scenario", "UNIT_STREAM",
           "REDUCER_PRESETS", "MODELS"]

_PIN_RIPPLE_GONE = ("was removed in issue 10 (the pin contact now acts in the equations of "
                    "motion; the housing accelerometers see its real forces)")

#: First spawn-key element of the unit seeds (runs use spawn keys of length 1).
UNIT_STREAM = 0x756E6974          # "unit"




class _Presets:
    """The reducer preset names (``rvfault.dynamics.presets``), read when first used."""

    def _names(self):
        from ..dynamics.presets import reducer_names

        return reducer_names()

    def __contains__(self, name) -> bool:
        return name in self._names()

    def __iter__(self):
        return iter(self._names())

    def __getitem__(self, name):
        from ..dynamics.presets import get_reducer

        return lambda: get_reducer(name)


#: Reducer presets by name (``REDUCER_PRESETS[name]()`` is the design).
REDUCER_PRESETS = _Presets()

#: Dynamic models a scenario can ask for (``model = ...``).
MODELS = ("contact", "paper-linear")

_TOP = {"name", "description", "model", "reducer", "seed", "faults", "operating", "record",
        "generation", "profile", "load", "motor"}
_TABLES = {
    "faults": {"classes", "severities", "combined", "healthy_tolerance", "tolerances",
               "local_sizes", "balance_healthy", "baselines"},
    "operating": {"speeds_rpm", "loads", "loads_Nm", "rated_torque_Nm", "profiles",
                  "allow_overload"},
    "record": {"units_per_cell", "output_revolutions", "duration_s", "fs_hz", "mesh_harmonics",
               "channels", "snr_db", "solver_max_step_us", "liftoff_substeps", "drive_line",
               "friction"},
    "generation": {"batch_runs", "spectrum_max_hz"},
}


@dataclass(frozen=True)
class RunSpec:
    """One run of a scenario.

    Attributes
    ----------
    run_id, unit_id, condition_id, fault_id : int
        Run index, unit index, grid-point index, fault-condition index.
    fault : FaultSpec
    speed_rpm : float
        Input speed [rpm].
    input_torque : float
        Mean input torque [N·m].
    load_fraction : float
        input_torque / rated torque [-].
    model, reducer, tolerances : str
        Dynamic model, reducer preset and tolerance preset name (``""`` for paper-linear).
    profile : JointMotion or None
        The operating profile of the run (:mod:`rvfault.datasets._profiles`); None at
        constant speed. ``speed_rpm`` is then its peak commanded input speed and
        ``input_torque`` the rated torque, the reference of its load history.
    """

    run_id: int
    unit_id: int
    condition_id: int
    fault_id: int
    fault: object
    speed_rpm: float
    input_torque: float
    load_fraction: float
    model: str = "contact"
    reducer: str = "rv81"
    tolerances: str = ""
    profile: object = None


class Runs:
    """The runs of a scenario as a lazy sequence: run i is computed from i.

    Runs are ordered by speed, load, fault condition and unit (the unit index runs fastest).
    """

    def __init__(self, speeds, torques, rated, faults, units, model="contact", reducer="rv81",
                 tolerances="", profiles=(), unit_blocks=()):
        self._speeds, self._torques, self._rated = speeds, torques, rated
        self._faults, self._units = faults, units
        # fault condition -> the condition whose units it runs (a baseline twin: another's)
        self._blocks = tuple(unit_blocks) or tuple(range(len(faults)))
        self._model, self._reducer, self._tol = model, reducer, tolerances
        self._profiles = tuple(profiles)
        self._n = len(speeds) * len(torques) * len(faults) * units

    def __len__(self) -> int:
        return self._n

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(self._n))]
        i = int(i)
        if i < 0:
            i += self._n
        if not 0 <= i < self._n:
            raise IndexError(f"run {i} out of range(0, {self._n})")
        rest, u = divmod(i, self._units)
        rest, fi = divmod(rest, len(self._faults))
        si, li = divmod(rest, len(self._torques))
        tq = self._torques[li]
        return RunSpec(run_id=i, unit_id=self._blocks[fi] * self._units + u,
                       condition_id=si * len(self._torques) + li, fault_id=fi,
                       fault=self._faults[fi], speed_rpm=self._speeds[si], input_torque=tq,
                       load_fraction=tq / self._rated, model=self._model,
                       reducer=self._reducer, tolerances=self._tol,
                       profile=self._profiles[si] if self._profiles else None)

    def __iter__(self):
        for i in range(self._n):
            yield self[i]


@dataclass(frozen=True, eq=False)
class Scenario:
    """A loaded scenario (see the module docstring for the keys)."""

    name: str
    text: str
    path: str
    reducer: str
    seed: int
    faults: tuple
    healthy_tolerance: float
    speeds_rpm: tuple
    input_torques: tuple
    rated_torque: float
    units_per_cell: int
    duration: float
    fs: float
    mesh_harmonics: int
    channels: tuple
    snr_db: float | None
    batch_runs: int
    spectrum_max_hz: float
    description: str = ""
    model: str = "contact"
    tolerances: str = ""
    solver_max_step: float | None = None
    profiles: tuple = ()
    liftoff_substeps: int | None = None
    allow_overload: bool = False
    #: ``"prescribed"``, ``"rig"`` or ``"joint"``
    #: (:func:`rvfault.dynamics.drive.lines.drive_line_of`).
    drive_line: str = "prescribed"
    #: ``"off"`` (frictionless) or ``"preset"`` (``ReducerPreset.friction``).
    friction: str = "off"
    #: Per fault condition, the condition whose units it runs (``()``: its own). A baseline
    #: twin (``[faults] baselines = true``) runs the units of a faulted condition, healthy.
    unit_blocks: tuple = ()

    @property
    def sha256(self) -> str:
        """Hex SHA-256 of the scenario text (UTF-8)."""
        return hashlib.sha256(self.text.encode("utf-8")).hexdigest()

    @property
    def runs(self) -> "Runs":
        """Every run, as a lazy sequence (``len``, index, slice, iteration): nothing is
        expanded, so a scenario of 1e9 runs costs no memory."""
        return Runs(self.speeds_rpm, self.input_torques, self.rated_torque, self.faults,
                    self.units_per_cell, self.model, self.reducer, self.tolerances,
                    self.profiles, self.unit_blocks)

    @property
    def n_runs(self) -> int:
        return (len(self.speeds_rpm) * len(self.input_torques) * len(self.faults)
                * self.units_per_cell)

    @property
    def runs_per_speed(self) -> int:
        return self.n_runs // len(self.speeds_rpm)

    @property
    def batches_per_speed(self) -> int:
        return -(-self.runs_per_speed // self.batch_runs)

    @property
    def n_batches(self) -> int:
        return len(self.speeds_rpm) * self.batches_per_speed

    def batch_runs_of(self, b: int) -> range:
        """Run indices of batch ``b``: consecutive runs of one speed, at most batch_runs."""
        if not 0 <= b < self.n_batches:
            raise IndexError(f"batch {b} out of range(0, {self.n_batches})")
        speed, k = divmod(b, self.batches_per_speed)
        start = speed * self.runs_per_speed + k * self.batch_runs
        return range(start, min(start + self.batch_runs, (speed + 1) * self.runs_per_speed))

    def iter_batches(self):
        """``(b, run index range)`` of every batch, lazily, in order."""
        for b in range(self.n_batches):
            yield b, self.batch_runs_of(b)

    def batches(self) -> list:
        """Run indices (tuples) of every batch (expanded: prefer :meth:`iter_batches`)."""
        return [tuple(r) for _, r in self.iter_batches()]

    def design(self):
        """The reducer design of the preset (:data:`REDUCER_PRESETS`)."""
        return REDUCER_PRESETS[self.reducer]()

    def tolerance_preset(self):
        """The contact model's tolerance preset (scaled by ``healthy_tolerance``), or None
        for the paper-linear model."""
        if self.model != "contact":
            return None
        from ..dynamics.defects.tolerances import get_tolerances

        tol = get_tolerances(self.tolerances)
        return tol if self.healthy_tolerance == 1.0 else tol.scaled(self.healthy_tolerance)

    def sensor_setup(self):
        from ..rig.sensors import SensorSetup

        return SensorSetup(fs=self.fs, snr_db=self.snr_db, drive_line=self.drive_line_model(),
                           friction=self.friction_model())

    def drive_line_model(self):
        """The :class:`~rvfault.dynamics.parts.drive_line.DriveLine` of ``[record] drive_line``
        for the scenario's reducer, or None (the input angle prescribed)."""
        motor = self.profiles[0].motor if self.profiles else None
        return drive_line_model(self.reducer, self.drive_line, motor)

    def friction_model(self):
        """The :class:`~rvfault.dynamics.parts.friction.FrictionModel` of ``[record] friction``
        for the scenario's reducer, or None (frictionless)."""
        return friction_model(self.reducer, self.friction)


def friction_model(reducer: str, kind: str):
    """``ReducerPreset.friction`` of preset ``reducer`` for ``"preset"`` (None if the preset has
    none), None for ``"off"``."""
    if kind == "off":
        return None
    from ..dynamics.presets import get_preset

    return get_preset(reducer).friction


def drive_line_model(reducer: str, kind: str, motor=None):
    """The drive line ``kind`` of reducer preset ``reducer`` (None for ``"prescribed"``).

    ``motor`` (a profile scenario's :class:`~rvfault.dynamics.drive.joint.Motor`, its
    ``[motor]`` table) gives the line's rotor inertia and speed-loop crossover, so that the
    profile's rigid drive and the elastic line are one motor.
    """
    if kind == "prescribed":
        return None
    import dataclasses

    from ..dynamics.drive.lines import drive_line_of
    from ..dynamics.presets import get_preset

    line = drive_line_of(get_preset(reducer), kind)
    if motor is None:
        return line
    return dataclasses.replace(line, inertias=(float(motor.rotor_inertia),) + line.inertias[1:],
                               speed_bandwidth_hz=float(motor.speed_bandwidth_hz))


def load_scenario(path) -> Scenario:
    """Load and check a scenario file.

    Raises
    ------
    ScenarioError
        Unreadable file, TOML syntax error, unknown key, wrong type or impossible value.
    """
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise ScenarioError(str(p), f"cannot read the scenario ({exc.strerror})",
                            "give the path of a .toml file, e.g. scenarios/quickstart.toml") \
            from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise ScenarioError(str(p), f"not UTF-8 text (byte 0x{data[exc.start]:02x} on line "
                            f"{line})", "save the scenario as UTF-8 (TOML files are UTF-8)") \
            from None
    return parse_scenario(text, str(p))


class _Checker:
    def __init__(self, where: str):
        self.where = where

    def fail(self, key: str, problem: str, fix: str):
        raise ScenarioError(f"{self.where}: {key}", problem, fix)

    def strict(self, table: dict, allowed: set, prefix: str):
        for k in table:
            if k not in allowed:
                self.fail(f"{prefix}{k}", "unknown key",
                          f"remove it or use one of {', '.join(sorted(allowed))}")

    def get(self, table, key, kind, prefix, default=..., check=None, fix=""):
        full = f"{prefix}{key}"
        if key not in table:
            if default is ...:
                self.fail(full, "missing", fix or "add it (see scenarios/quickstart.toml)")
            return default
        v = table[key]
        ok = {
            "str": isinstance(v, str),
            "int": isinstance(v, int) and not isinstance(v, bool),
            "num": isinstance(v, (int, float)) and not isinstance(v, bool),
            "list": isinstance(v, list),
            "table": isinstance(v, dict),
            "bool": isinstance(v, bool),
        }[kind]
        if not ok:
            names = {"str": "a string", "int": "an integer", "num": "a number", "list": "a list",
                     "table": "a table", "bool": "true or false"}
            self.fail(full, f"must be {names[kind]}, got {type(v).__name__} {v!r}",
                      fix or f"write {full} as {names[kind]}")
        if kind == "num":
            v = float(v)
            if not math.isfinite(v):
                self.fail(full, f"must be finite, got {v}", fix or "give a finite number")
        if check is not None and not check(v):
            self.fail(full, f"impossible value {v!r}", fix)
        return v

    def numbers(self, table, key, prefix, check, fix, default=...):
        v = self.get(table, key, "list", prefix, default=default, fix=fix)
        if v is None or v is default:
            return v
        if not v:
            self.fail(f"{prefix}{key}", "is empty", fix)
        out = []
        for x in v:
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                self.fail(f"{prefix}{key}", f"must hold finite numbers, got {x!r}", fix)
            if not check(float(x)):
                self.fail(f"{prefix}{key}", f"impossible value {x!r}", fix)
            out.append(float(x))
        if len(set(out)) != len(out):
            self.fail(f"{prefix}{key}", "has repeated values", "list each value once")
        return tuple(out)


def parse_scenario(text: str, where: str = "<scenario>") -> Scenario:
    """Parse and check scenario text; ``where`` names the file in errors."""
    from ..dynamics.defects.fault_classes import CONTACT_MAX_SEVERITY, FAULT_CLASSES, FaultSpec, max_severity
    from ..dynamics.parts.kinematics import kinematics
    from ..rig.sensors import CHANNEL_UNITS, SensorSetup, minimum_fs
    from ..units import rpm_to_rad_s

    c = _Checker(where)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(where, f"TOML syntax error ({exc})",
                            "correct the file (see scenarios/quickstart.toml)") from None
    if "pin_ripple" in doc:
        c.fail("pin_ripple", _PIN_RIPPLE_GONE, "delete the key")
    c.strict(doc, _TOP, "")
    name = c.get(doc, "name", "str", "", check=lambda s: re.fullmatch(r"[A-Za-z0-9_-]{1,64}", s),
                 fix="use 1-64 letters, digits, '_' or '-'")
    description = c.get(doc, "description", "str", "", default="")
    model = c.get(doc, "model", "str", "", default="contact", check=lambda s: s in MODELS,
                  fix=f"use one of {', '.join(repr(m) for m in MODELS)}")
    reducer = c.get(doc, "reducer", "str", "", default="paper",
                    check=lambda s: s in REDUCER_PRESETS,
                    fix=f"use one of {', '.join(REDUCER_PRESETS)}")
    seed = c.get(doc, "seed", "int", "", check=lambda s: 0 <= s < 2**63,
                 fix="give an integer root seed >= 0, e.g. seed = 12345")
    tables = {}
    for t in _TABLES:
        required = t in ("faults", "operating", "record")
        tab = c.get(doc, t, "table", "", default=... if required else {},
                    fix=f"add a [{t}] table (see scenarios/quickstart.toml)")
        if "pin_ripple" in tab:
            c.fail(f"{t}.pin_ripple", _PIN_RIPPLE_GONE, "delete the key")
        c.strict(tab, _TABLES[t], f"{t}.")
        tables[t] = tab

    f = tables["faults"]
    classes = c.get(f, "classes", "list", "faults.", fix="list fault classes, e.g. "
                    "[\"healthy\", \"pin_hole\"]")
    if not classes:
        c.fail("faults.classes", "is empty", "list at least one class")
    for x in classes:
        if x not in FAULT_CLASSES:
            c.fail("faults.classes", f"unknown class {x!r}",
                   f"choose from {', '.join(FAULT_CLASSES)}")
    if len(set(classes)) != len(classes):
        c.fail("faults.classes", "has repeated classes", "list each class once")
    faulty = [x for x in classes if x != "healthy"]
    combined = c.get(f, "combined", "list", "faults.", default=[])
    combos = []
    for combo in combined:
        if (not isinstance(combo, list) or len(combo) < 2
                or any(x not in FAULT_CLASSES or x == "healthy" for x in combo)
                or len(set(combo)) != len(combo)):
            c.fail("faults.combined", f"bad combination {combo!r}",
                   "give lists of two or more distinct fault classes (not healthy)")
        combos.append(tuple(combo))
    # local faults (issue 11): sizes per class, physical units (rvfault.dynamics.defects.local_faults)
    from ..dynamics.defects.local_faults import LOCAL_CLASSES, SIZE_RANGES, SIZE_UNITS

    used_local = sorted({x for g in [(x,) for x in faulty] + combos for x in g
                         if x in LOCAL_CLASSES})
    distributed = any(x not in LOCAL_CLASSES for g in [(x,) for x in faulty] + combos
                      for x in g)
    sizes_tab = c.get(f, "local_sizes", "table", "faults.", default={})
    c.strict(sizes_tab, set(used_local), "faults.local_sizes.")
    if used_local and model != "contact":
        c.fail("faults.classes", f"local faults {used_local} need model = \"contact\"",
               "set model = \"contact\" or remove them")
    local_sizes = {x: c.numbers(sizes_tab, x, "faults.local_sizes.",
                                lambda v, x=x: SIZE_RANGES[x][0] <= v <= SIZE_RANGES[x][1],
                                f"give sizes in {SIZE_UNITS[x]} within "
                                f"[{SIZE_RANGES[x][0]:g}, {SIZE_RANGES[x][1]:g}]")
                   for x in used_local}
    if model == "contact":
        sev_fix = (f"give multiples in (0, {CONTACT_MAX_SEVERITY:g}] of the tolerance "
                   "preset's healthy part size, e.g. [3.0, 6.0]")
        severities = c.numbers(f, "severities", "faults.",
                               lambda s: 0 < s <= CONTACT_MAX_SEVERITY, sev_fix,
                               default=None if not distributed else ...)
        tol = c.get(f, "healthy_tolerance", "num", "faults.", default=1.0,
                    check=lambda v: 0 < v <= CONTACT_MAX_SEVERITY,
                    fix=f"give a factor in (0, {CONTACT_MAX_SEVERITY:g}] of every healthy "
                    "part size of the tolerance preset (1.0 = the preset)")
        from ..dynamics.defects.tolerances import tolerance_names

        tol_names = tolerance_names()
        tolerances = c.get(f, "tolerances", "str", "faults.",
                           default="paper" if reducer == "paper" else "calibrated",
                           check=lambda s: s in tol_names,
                           fix=f"use one of {', '.join(repr(n) for n in tol_names)}")
    else:
        if "tolerances" in f:
            c.fail("faults.tolerances", "applies to model = \"contact\" only (the "
                   "paper-linear model draws the paper's eight equivalent errors)",
                   "delete the key, or set model = \"contact\"")
        tolerances = ""
        sev_fix = "give multiples of the typical tolerance > 0, e.g. [2.0, 4.0]"
        severities = c.numbers(f, "severities", "faults.", lambda s: s > 0, sev_fix,
                               default=None if not (faulty or combos) else ...)
        tol = c.get(f, "healthy_tolerance", "num", "faults.", default=1.0,
                    check=lambda v: 0 <= v <= max_severity(["pin_hole"]),
                    fix=f"give a multiple of the typical δ in [0, "
                    f"{max_severity(['pin_hole']):.2f}]")
    specs = []
    if "healthy" in classes:
        specs.append(FaultSpec(model=model))
    import itertools

    for group in [(x,) for x in faulty] + combos:
        loc = [x for x in group if x in LOCAL_CLASSES]
        sevs = severities if len(loc) < len(group) else (0.0,)
        for s in sevs:
            for size in itertools.product(*(local_sizes[x] for x in loc)):
                try:
                    specs.append(FaultSpec(group, s, model=model, sizes=tuple(zip(loc, size))))
                except ParameterError as exc:
                    c.fail("faults.severities", f"{'+'.join(group)}: {exc.problem}", exc.fix)

    # issue 22: as many healthy units as each fault class has; a healthy twin of every faulted
    # unit (the same unit seed, so the same part errors, without the fault)
    balance = c.get(f, "balance_healthy", "bool", "faults.", default=False)
    if balance and "healthy" in classes:
        per_class = {}
        for sp in specs[1:]:
            per_class[sp.label] = per_class.get(sp.label, 0) + 1
        specs[1:1] = [specs[0]] * (max(per_class.values(), default=1) - 1)
    blocks = tuple(range(len(specs)))
    n_twins = f.get("baselines", False)
    if not (isinstance(n_twins, bool) or (isinstance(n_twins, int) and 0 <= n_twins <= 10)):
        c.fail("faults.baselines", f"must be true, false or a count 0..10, got {n_twins!r}",
               "write baselines = 2 (a baseline and a healthy repeat of every faulted unit)")
    n_twins = int(n_twins)
    if n_twins:
        twins = [i for i, sp in enumerate(specs) if sp.classes]
        if not twins:
            c.fail("faults.baselines", "needs at least one fault class",
                   "add a fault class, or drop the key")
        for _ in range(n_twins):
            blocks += tuple(twins)
            specs += [FaultSpec(model=model)] * len(twins)

    o = tables["operating"]
    motions = ()
    for t in ("profile", "load", "motor"):
        if t in doc and "profiles" not in o:
            c.fail(t, "applies to operating profiles only", "list the profiles in "
                   "operating.profiles, or delete the table")
    if "profiles" in o:                 # issue 12: operating profiles (datasets/_profiles.py)
        from ._profiles import parse_profiles, peak_input_rpm

        for k in ("speeds_rpm", "loads", "loads_Nm"):
            if k in o:
                c.fail(f"operating.{k}", "does not apply with operating.profiles (the "
                       "profiles give the speeds, their [load.<name>] tables the loads)",
                       "delete the key")
        if model != "contact":
            c.fail("operating.profiles", "needs model = \"contact\"", "set model = \"contact\"")
        names = c.get(o, "profiles", "list", "operating.")
        if not names or not all(isinstance(x, str) for x in names) or \
                len(set(names)) != len(names):
            c.fail("operating.profiles", "must list distinct profile names",
                   "e.g. profiles = [\"cruise\", \"pick_place\"]")
        ratio = REDUCER_PRESETS[reducer]().geometry.ratio
        motions = parse_profiles(c, doc, names, ratio)
        speeds = tuple(round(peak_input_rpm(m, ratio), 6) for m in motions)
        for nm, v in zip(names, speeds):
            if not 10.0 <= v <= 10000.0:
                c.fail(f"profile.{nm}", f"peaks at {v:.1f} rpm at the motor",
                       "keep the peak speed within [10, 10000] rpm at the input")
    else:
        speeds = c.numbers(o, "speeds_rpm", "operating.", lambda v: 10.0 <= v <= 10000.0,
                           "give motor speeds in rpm within [10, 10000]")
    from ..dynamics.presets import get_preset

    rated = c.get(o, "rated_torque_Nm", "num", "operating.",
                  default=float(get_preset(reducer).rated_input_torque),
                  check=lambda v: v > 0, fix="give the rated input torque in N·m (> 0)")
    overload = c.get(o, "allow_overload", "bool", "operating.", default=False)
    if "allow_overload" in o and not motions:
        c.fail("operating.allow_overload", "applies to operating profiles only (loads bounds "
               "the constant-speed grid)", "delete the key")
    if motions:
        from ._profiles import check_load_bounds

        check_load_bounds(c, motions, ratio, rated, overload, _load_names(doc, names))
        torques = (rated,)               # the reference of the profiles' load histories
    elif ("loads" in o) == ("loads_Nm" in o):
        c.fail("operating.loads", "give exactly one of loads (fraction of rated) and loads_Nm",
               "keep one of the two keys")
    elif "loads" in o:
        # a reverse run (negative load) needs the contact model's two flanks
        low, span = (-3.0, "[-3, 3]") if model == "contact" else (0.0, "[0, 3] (paper-linear)")
        fr = c.numbers(o, "loads", "operating.", lambda v: low <= v <= 3.0,
                       f"give fractions of the rated torque in {span}, e.g. [0.5, 1.0]")
        torques = tuple(x * rated for x in fr)
    else:
        low = -3.0 * rated if model == "contact" else 0.0
        torques = c.numbers(o, "loads_Nm", "operating.", lambda v: low <= v <= 3.0 * rated,
                            f"give input torques in N·m within [{low:.1f}, {3 * rated:.1f}]")

    r = tables["record"]
    units = c.get(r, "units_per_cell", "int", "record.", check=lambda v: 1 <= v <= 100000,
                  fix="give a whole number of units in [1, 100000]")
    if motions and "output_revolutions" in r:
        c.fail("record.output_revolutions", "does not apply to operating profiles",
               "give record.duration_s, or leave it out for the longest profile")
    if motions and "duration_s" not in r:
        r = {**r, "duration_s": max(m.duration for m in motions)}
    if ("duration_s" in r) == ("output_revolutions" in r):
        c.fail("record.duration_s", "give exactly one of duration_s and output_revolutions",
               "keep one of the two keys")
    if "duration_s" in r:
        duration = c.get(r, "duration_s", "num", "record.", check=lambda v: 0 < v <= 3600,
                         fix="give the record length in seconds, in (0, 3600]")
    else:
        revs = c.get(r, "output_revolutions", "num", "record.", check=lambda v: 0 < v <= 100,
                     fix="give the record length in output revolutions, in (0, 100]")
        ratio = REDUCER_PRESETS[reducer]().geometry.ratio
        f_h_min = rpm_to_rad_s(min(speeds)) / (2 * math.pi) / ratio
        duration = revs / f_h_min
    fs = c.get(r, "fs_hz", "num", "record.", check=lambda v: 1000 <= v <= 1e6,
               fix="give the sensor sampling rate in Hz, e.g. 20480")
    n_h = c.get(r, "mesh_harmonics", "int", "record.", default=2, check=lambda v: 1 <= v <= 20,
                fix="give how many mesh harmonics the record must hold, 1 to 20")
    from ..rig.sensors import PROFILE_CHANNELS

    channels = c.get(r, "channels", "list", "record.", default=[
        ch for ch in CHANNEL_UNITS if motions or ch not in PROFILE_CHANNELS])
    for ch in channels:
        if ch not in CHANNEL_UNITS:
            c.fail("record.channels", f"unknown channel {ch!r}",
                   f"choose from {', '.join(CHANNEL_UNITS)}")
    if not channels or len(set(channels)) != len(channels):
        c.fail("record.channels", "must list distinct channels", "list each channel once")
    snr = c.get(r, "snr_db", "num", "record.", default=None, check=lambda v: -20 <= v <= 200,
                fix="give the SNR in dB within [-20, 200], or omit it for no noise")
    # the contact solver's largest Newmark step: 25 µs by default (rig.record), finer for a
    # stiff stage (rv81's disc moments: 4-10 % off scipy at 25 µs, 0.6-1.9 % at 12.5 µs)
    step_us = c.get(r, "solver_max_step_us", "num", "record.", default=None,
                    check=lambda v: 1 <= v <= 50,
                    fix="give the contact solver's largest step in µs, 1 to 50 (default 25)")
    if step_us is not None and model != "contact":
        c.fail("record.solver_max_step_us", "only applies to model = \"contact\"",
               "drop the key, or set model = \"contact\"")
    # a free disc rings in its 5-11 kHz modes, which the default step follows to ~6 % of the
    # sun-planet force's small dynamic part; 16 substeps per grid sample: 0.3 % (contact_solver)
    lift_sub = c.get(r, "liftoff_substeps", "int", "record.", default=None,
                     check=lambda v: 4 <= v <= 64,
                     fix="give the steps per solver-grid sample for lift-off runs, 4 to 64 "
                         "(16 follows the sun-planet force to 0.3 %), or omit it")
    if lift_sub is not None and model != "contact":
        c.fail("record.liftoff_substeps", "only applies to model = \"contact\"",
               "drop the key, or set model = \"contact\"")
    line = c.get(r, "drive_line", "str", "record.", default="prescribed",
                 check=lambda v: v in ("prescribed", "rig", "joint"),
                 fix="use \"prescribed\", \"rig\" or \"joint\"")
    if line != "prescribed" and model != "contact":
        c.fail("record.drive_line", "only applies to model = \"contact\"",
               "drop the key, or set model = \"contact\"")
    fric = c.get(r, "friction", "str", "record.", default="off",
                 check=lambda v: v in ("off", "preset"),
                 fix="use \"off\" (frictionless) or \"preset\" (the reducer preset's friction)")
    if fric != "off" and model != "contact":
        c.fail("record.friction", "only applies to model = \"contact\"",
               "drop the key, or set model = \"contact\"")
    design = REDUCER_PRESETS[reducer]()
    setup = SensorSetup(fs=fs)
    for v in speeds:
        k = kinematics(design.geometry, rpm_to_rad_s(v))
        need = minimum_fs(k, n_h, setup)
        if fs < need:
            c.fail("record.fs_hz", f"{fs:g} Hz cannot hold {n_h} mesh harmonics at {v:g} rpm "
                   f"(anti-aliasing cutoff {setup.aa_fraction:g}·fs must exceed "
                   f"{need * setup.aa_fraction:.0f} Hz)",
                   f"use fs_hz >= {math.ceil(need)} or fewer mesh_harmonics or lower speeds")
    g = tables["generation"]
    batch = c.get(g, "batch_runs", "int", "generation.", default=16,
                  check=lambda v: 1 <= v <= 4096, fix="give the runs per batch, 1 to 4096")
    smax = c.get(g, "spectrum_max_hz", "num", "generation.", default=fs / 2,
                 check=lambda v: 0 < v <= fs / 2,
                 fix=f"give a frequency in (0, {fs / 2:g}] Hz (at most the Nyquist rate)")

    return Scenario(name=name, text=text, path=where, reducer=reducer, seed=seed,
                    faults=tuple(specs), healthy_tolerance=tol, speeds_rpm=speeds,
                    input_torques=torques, rated_torque=rated, units_per_cell=units,
                    duration=duration, fs=fs, mesh_harmonics=n_h, channels=tuple(channels),
                    snr_db=snr, batch_runs=batch, spectrum_max_hz=smax,
                    description=description, model=model, tolerances=tolerances,
                    solver_max_step=None if step_us is None else step_us * 1e-6,
                    profiles=motions, liftoff_substeps=lift_sub, allow_overload=overload,
                    drive_line=line, friction=fric,
                    unit_blocks=blocks)


def _load_names(doc: dict, names) -> dict:
    """Profile name -> the name of its [load.<name>] table (checked by parse_profiles)."""
    loads = list(doc.get("load", {}))
    return {n: (doc["profile"][n].get("load") or loads[0]) for n in names}
