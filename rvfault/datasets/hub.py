"""What a dataset holds, as one summary: the dataset card, ``rvfault describe`` and Hugging Face.

One summary dict (:func:`summarize`) feeds both the dataset card (``README.md``, written by
:func:`rvfault.datasets.schema.card_text`) and ``rvfault describe DIR``
(:func:`rvfault.datasets.describe.describe`); :func:`summary_markdown` renders its sections.
This module reads no file: its callers pass the manifest and, when they have it, the runs table,
so that the format's owner (:mod:`rvfault.datasets.schema`) can import it.

The summary says what a user should know before using a dataset:

* **classes × severities × operating conditions**, with the runs and units of each cell;
* **channels** with units, sampling rate and record length;
* **what a record resolves**: the line spacing ``df = 1 / T`` of a record of ``T`` seconds
  against the characteristic frequencies at each speed (:func:`record_resolution`): which
  sidebands of the cycloid mesh lie outside the carrier's band (the criterion of the feature
  table's sideband metrics), how many lines separate the pin and lobe families (``f_H``
  apart), and how many pulses a keyphase channel gives per record (``keyphase_output`` fires
  once per output revolution: a record shorter than ``1 / f_H`` holds at most one pulse, and
  none when every record starts at the same output angle);
* **contact physics** from the runs table (:func:`runs_statistics`): the fraction of runs in
  which a disc lifts off, and the loaded pins per disc;
* **size on disk** and the **scenario hash**.

Hugging Face
------------
:func:`front_matter` writes the card's YAML header: one ``configs`` entry per table (``runs``,
``signals``, ``spectra``, and ``features`` when a feature table is present), so that
``datasets.load_dataset(DIR, "signals")`` reads one table, and the ``label`` column of ``runs``
declared as a ``ClassLabel`` whose names are :func:`label_names` (the class order of the fault
catalogue, :data:`rvfault.dynamics.defects.fault_classes.FAULT_CLASSES`, then combinations).

Examples
--------
>>> label_names(["pin_hole", "healthy", "pin_hole+carrier_hole", "healthy"])
['healthy', 'pin_hole', 'pin_hole+carrier_hole']
>>> r = record_resolution("rv81", [1000.0], duration_s=1.5, fs_hz=10240.0)[0]
>>> round(r["output_hz"], 4), round(r["output_revolutions"], 3)
(0.2058, 0.309)
>>> r["sidebands_resolved"]["crank"], r["sidebands_resolved"]["output"]
(True, False)
"""

from __future__ import annotations

import numpy as np

__all__ = ["label_names", "severity_units", "record_resolution", "runs_statistics", "summarize",
           "summary_markdown", "features_markdown", "front_matter", "HF_DTYPES", "KEYPHASE_SHAFTS"]

#: Hugging Face ``datasets`` dtype of each column type of :mod:`rvfault.datasets.schema` and
#: of the Arrow types of the feature table (``double``, ``large_string``).
HF_DTYPES = {"int32": "int32", "int64": "int64", "uint64": "uint64", "float64": "float64",
             "string": "string", "large_list<float32>": "large_list<float32>",
             "double": "float64", "large_string": "large_string"}

#: Keyphase channel -> the field of :class:`rvfault.dynamics.parts.kinematics.Kinematics` giving the
#: rate of its shaft [Hz] (one pulse per revolution).
KEYPHASE_SHAFTS = {"keyphase_input": "input_hz", "keyphase_output": "output_hz"}

#: Failed runs listed one a row in the card (the others are counted).
FAILED_ROWS = 20


def label_names(labels) -> list:
    """Labels in class order: those of :data:`rvfault.dynamics.defects.fault_classes.FAULT_CLASSES` present, in
    its order, then the others (combinations such as ``pin_hole+carrier_hole``) sorted.

    The index of a label in this list is its integer class (the ``ClassLabel`` of the card,
    ``y`` of the window datasets).
    """
    from ..dynamics.defects.fault_classes import FAULT_CLASSES

    present = {str(x) for x in labels}
    return [c for c in FAULT_CLASSES if c in present] + sorted(present - set(FAULT_CLASSES))


def record_resolution(reducer: str, speeds_rpm, duration_s: float, fs_hz: float) -> list:
    """What a record of ``duration_s`` seconds resolves at each input speed.

    Returns one dict per speed: ``speed_rpm``, ``df_hz`` (line spacing ``1 / T``), the
    frequencies ``output_hz`` (f_H), ``crank_hz`` (f_cr = z_p f_H), ``pin_pass_hz``
    (z_g f_H), ``planet_pass_hz``, ``cycloid_mesh_hz``, ``sun_mesh_hz``, ``input_hz``;
    ``output_revolutions`` (``T f_H``); ``sidebands_resolved``: modulator -> whether the first
    sideband ``f_cp ± f_mod`` of the cycloid mesh lies outside the band of its carrier
    (half-width :func:`rvfault.signal.bands.band_half_width` of a full-record Hann spectrum:
    1 % of the frequency + 2 lines), the test by which the feature table keeps a sideband;
    ``pin_lobe_gap_lines`` (``T f_H``: lines between the pin family ``z_g f_H`` and the lobe
    family ``z_p f_H``); ``keyphase_pulses``: keyphase channel -> pulses per record ``T f``.
    """
    from ..dynamics.parts.kinematics import kinematics
    from ..dynamics.presets import get_reducer
    from ..signal.bands import MODULATORS, band_half_width
    from ..units import rpm_to_rad_s

    geometry = get_reducer(reducer).geometry
    n = int(round(duration_s * fs_hz))
    out = []
    for rpm in sorted(set(float(s) for s in speeds_rpm)):
        k = kinematics(geometry, rpm_to_rad_s(rpm))
        resolved = {}
        for mod, fieldname in MODULATORS.items():
            f_mod = getattr(k, fieldname)
            hw = band_half_width(k.cycloid_mesh_hz + f_mod, 0.01, fs=fs_hz, n=n)
            resolved[mod] = bool(f_mod > hw)
        out.append({
            "speed_rpm": rpm, "df_hz": 1.0 / duration_s,
            "output_hz": k.output_hz, "crank_hz": k.crank_relative_hz,
            "pin_pass_hz": k.pin_fault_hz, "planet_pass_hz": k.planet_passing_hz,
            "cycloid_mesh_hz": k.cycloid_mesh_hz, "sun_mesh_hz": k.sun_planet_mesh_hz,
            "input_hz": k.input_hz,
            "output_revolutions": duration_s * k.output_hz,
            "sidebands_resolved": resolved,
            "pin_lobe_gap_lines": duration_s * k.output_hz,
            "keyphase_pulses": {ch: duration_s * getattr(k, f)
                                for ch, f in KEYPHASE_SHAFTS.items()},
        })
    return out


def _nanstat(x, fn):
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    return float(fn(x)) if x.size else None


def runs_statistics(runs) -> dict:
    """Counts and contact physics from the runs table (a pandas DataFrame).

    Returns ``{"cells": [...], "physics": {...} or None}``: one cell per (label, severity,
    speed, load, and operating profile in a dataset of profiles) with its runs and units; physics (None when no run records contact
    statistics, e.g. the paper-linear model): ``liftoff_runs_fraction`` (runs in which a disc
    lifts off at all), ``liftoff_max`` and ``liftoff_mean`` (fraction of a run's solver steps
    with no pin in contact on a disc, over runs and discs), ``liftoff_by_class`` (fraction of
    each class's runs lifting off), ``loaded_pins_min`` (fewest pins in contact on a disc in any
    run), ``loaded_pins_mean_range`` (the range of the runs' mean pins per disc),
    ``by_load``: load fraction -> fraction of runs lifting off.
    """
    cells = []
    keys = ["label", "severity", "speed_rpm", "load_fraction"]
    profiles = "profile" in runs.columns
    for key, g in runs.groupby(keys + (["profile"] if profiles else []), sort=True):
        cells.append({"label": str(key[0]), "severity": float(key[1]),
                      "speed_rpm": float(key[2]), "load_fraction": float(key[3]),
                      "profile": str(key[4]) if profiles else None,
                      "input_torque_Nm": float(g["input_torque_Nm"].iloc[0]),
                      "runs": int(len(g)), "units": int(g["unit_id"].nunique())})
    lift = [c for c in runs.columns if c.startswith("liftoff_disc")]
    pmin = [c for c in runs.columns if c.startswith("loaded_pins_min_disc")]
    pmean = [c for c in runs.columns if c.startswith("loaded_pins_mean_disc")]
    physics = None
    L = runs[lift].to_numpy(float) if lift else np.empty((len(runs), 0))
    if L.size and np.isfinite(L).any():
        lifts = np.nanmax(L, axis=1) > 0
        physics = {
            "liftoff_runs_fraction": float(lifts.mean()),
            "liftoff_max": _nanstat(L, np.max), "liftoff_mean": _nanstat(L, np.mean),
            "liftoff_by_class": {lab: float(lifts[(runs["label"] == lab).to_numpy()].mean())
                                 for lab in label_names(runs["label"])},
            "by_load": {f"{lf:g}": float(lifts[(runs["load_fraction"] == lf).to_numpy()].mean())
                        for lf in sorted(runs["load_fraction"].unique())},
            # profile runs share the reference load_fraction 1: their loads are the profiles'
            "by_profile": ({str(pr): float(lifts[(runs["profile"] == pr).to_numpy()].mean())
                            for pr in sorted(runs["profile"].unique())} if profiles else None),
            "loaded_pins_min": _nanstat(runs[pmin].to_numpy(float), np.min) if pmin else None,
            "loaded_pins_mean_range": ([_nanstat(runs[pmean].to_numpy(float), np.min),
                                        _nanstat(runs[pmean].to_numpy(float), np.max)]
                                       if pmean else None),
        }
    return {"cells": cells, "physics": physics}


def summarize(manifest: dict, cells, *, duration_s: float, channel_units: dict,
              table_bytes: dict, physics=None, spectra_channels=None, feature_table=None,
              description: str = "", runs_read: bool = True) -> dict:
    """The summary of a dataset (see the module docstring), JSON-serialisable.

    Parameters
    ----------
    manifest : dict
        The dataset's manifest (:func:`rvfault.datasets.schema.build_manifest`).
    cells : list of dict
        One per (label, severity, speed_rpm, load_fraction, profile): ``runs``, ``units`` and
        ``input_torque_Nm`` (:func:`runs_statistics`, or the scenario's plan); ``profile`` is
        the operating profile (None at constant speed; the speed is then the profile's peak).
    duration_s : float
        Record length [s].
    channel_units : dict
        Channel -> unit.
    table_bytes : dict
        Table (or file) -> bytes on disk [B].
    physics : dict, optional
        ``runs_statistics(...)["physics"]``.
    spectra_channels : sequence of str, optional
        Channels of the spectra table (the analog ones).
    feature_table : dict, optional
        ``{"path", "rows", "columns"}`` of the feature table when there is one.
    description : str
        The scenario's description.
    runs_read : bool
        Whether ``cells`` and ``physics`` come from the runs table (False: from the plan).
    """
    fs = float(manifest["fs_hz"])
    labels = label_names({c["label"] for c in cells})
    conditions = sorted({_condition(c) for c in cells}, key=lambda k: (k[2] or "", k[:2]))
    speeds = sorted({s for s, _, _ in conditions})
    profiles = _profile_facts(manifest)
    if profiles is not None:    # a record resolves lines at one speed: the constant profiles'
        steady = {r["profile"] for r in profiles["profiles"] if r["constant_speed"]}
        speeds = sorted({s for s, _, p in conditions if p in steady})
    reducer = manifest.get("reducer", "paper")
    tol = manifest.get("tolerances")
    return {
        "name": manifest["name"], "description": description,
        "rvfault_version": manifest["rvfault_version"],
        "schema_version": manifest["schema_version"],
        "scenario_file": manifest["scenario_file"],
        "scenario_sha256": manifest["scenario_sha256"], "root_seed": manifest["root_seed"],
        "model": manifest.get("model", "paper-linear"), "reducer": reducer,
        "tolerances": tol["name"] if tol else None,
        "n_runs": int(manifest["n_runs"]), "n_runs_planned": int(manifest["n_runs_planned"]),
        "failed_runs": len(manifest.get("failed_runs", [])),
        "failed": [_failed_record(f) for f in manifest.get("failed_runs", [])],
        "class_names": labels,
        "severity_units": severity_units(labels, manifest.get("model", "paper-linear")),
        "conditions": [{"speed_rpm": s, "load_fraction": lf, "profile": p}
                       for s, lf, p in conditions],
        "cells": sorted(cells, key=lambda c: (labels.index(c["label"]), c["severity"],
                                              conditions.index(_condition(c)))),
        "record": {"duration_s": float(duration_s), "fs_hz": fs,
                   "n_samples": int(round(duration_s * fs))},
        "channels": [{"name": c, "unit": channel_units.get(c, ""), "fs_hz": fs,
                      "spectra": (c in spectra_channels) if spectra_channels is not None
                      else None} for c in manifest["channels"]],
        "resolution": record_resolution(reducer, speeds, duration_s, fs),
        "profiles": profiles,
        "physics": physics, "runs_read": bool(runs_read),
        "bytes": {k: int(v) for k, v in table_bytes.items()},
        "bytes_total": int(sum(table_bytes.values())),
        "feature_table": feature_table,
    }


def _profile_facts(manifest: dict):
    """:func:`rvfault.datasets._profiles.profile_facts` of the manifest's scenario (None at
    constant speed, or when this version cannot parse the scenario)."""
    from ..errors import RVFaultError
    from ._profiles import profile_facts
    from .scenario import parse_scenario

    text = manifest.get("scenario_text")
    if not isinstance(text, str) or "profiles" not in text:
        return None
    try:
        return profile_facts(parse_scenario(text, manifest.get("scenario_file", "")))
    except (RVFaultError, ValueError, TypeError, KeyError):
        return None


def _failed_record(f: dict) -> dict:
    """A failed run of the manifest as the card lists it (its condition and the reason)."""
    def num(k):
        v = f.get(k)
        return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None

    sp, tq = num("speed_rpm"), num("input_torque_Nm")
    cond = ", ".join(x for x in (
        f"profile {f['profile']}" if f.get("profile") else None,
        f"{sp:g} rpm" + (" peak" if f.get("profile") else "") if sp is not None else None,
        f"{tq:.3f} N·m" if tq is not None else None) if x)
    reason = str(f.get("reason", "")).replace("|", "/").replace("\n", " ")
    return {"run_id": int(f["run_id"]), "unit_id": f.get("unit_id", ""),
            "label": str(f.get("label", "")), "severity": num("severity") or 0.0,
            "condition": cond or "-", "reason": reason}


def severity_units(labels, model: str) -> dict:
    """What the ``severity`` of each label measures: a local fault's physical size
    (:data:`rvfault.dynamics.defects.local_faults.SIZE_UNITS`), else a multiple of the healthy part
    size (contact model) or of the paper's typical error (paper-linear); combinations list
    their classes' units."""
    from ..dynamics.defects.local_faults import SIZE_UNITS

    multiple = "× healthy part size" if model == "contact" else "× typical δ"
    out = {}
    for lab in labels:
        if lab == "healthy":
            out[lab] = "-"
            continue
        parts = [SIZE_UNITS.get(c, multiple) for c in lab.split("+")]
        out[lab] = parts[0] if len(set(parts)) == 1 else "; ".join(
            f"{c}: {u}" for c, u in zip(lab.split("+"), parts))
    return out


def _condition(c: dict) -> tuple:
    """(speed, load, profile) of a cell or condition; profile None at constant speed."""
    return (c["speed_rpm"], c["load_fraction"], c.get("profile"))


def _pct(x) -> str:
    return "n/a" if x is None else f"{100 * x:.1f} %"


def _size(n: int) -> str:
    if n >= 1e9:
        return f"{n / 1e9:.2f} GB"
    return f"{n / 1e6:.1f} MB" if n >= 1e6 else f"{n / 1e3:.1f} kB"


def summary_markdown(s: dict) -> str:
    """The sections of a summary as Markdown (the body of the card and of ``rvfault describe``).

    Every number is taken from the summary.
    """
    conds = [_condition(c) for c in s["conditions"]]
    loads = len({lf for _, lf, _ in conds}) > 1
    head = [(f"{p} ({sp:g} rpm peak" + (f", {100 * lf:g} %)" if loads else ")")) if p
            else f"{sp:g} rpm, {100 * lf:g} %" for sp, lf, p in conds]
    lines = ["## Classes, severities and conditions", "",
             "Runs per (class, severity) and operating condition ("
             + ("operating profile, its peak input speed" if any(p for *_, p in conds) else
                "input speed, load as a fraction of the rated torque")
             + f"); {s['n_runs']} runs in all"
             + (f", {s['failed_runs']} failed and absent" if s["failed_runs"] else "")
             + ". Every unit is run at every condition: split by `unit_id` to test on units "
             "never seen in training.", "",
             "| label | severity | " + " | ".join(head) + " | runs | units | severity unit |",
             "|---|---|" + "---:|" * (len(head) + 2) + "---|"]
    rows = {}
    for c in s["cells"]:
        rows.setdefault((c["label"], c["severity"]), {})[_condition(c)] = c
    for (lab, sev), by in rows.items():
        n = sum(c["runs"] for c in by.values())
        units = max(c["units"] for c in by.values())
        unit = s.get("severity_units", {}).get(lab, "")
        lines.append(f"| {lab} | {sev:g} | " + " | ".join(
            str(by[k]["runs"]) if k in by else "0" for k in conds) + f" | {n} | {units} | "
            f"{unit} |")
    per_class = {}
    for c in s["cells"]:
        per_class[c["label"]] = per_class.get(c["label"], 0) + c["runs"]
    lines += ["", "Runs per class: " + ", ".join(f"{lab} {per_class[lab]}"
                                                 for lab in s["class_names"]) + "."]
    r = s["record"]
    lines += ["", "## Channels", "",
              f"Every channel at {r['fs_hz']:g} Hz, records of {r['duration_s']:.4g} s "
              f"({r['n_samples']} samples).", "",
              "| channel | unit | spectra |", "|---|---|---|"]
    for c in s["channels"]:
        sp = "" if c["spectra"] is None else ("yes" if c["spectra"] else "no")
        lines.append(f"| {c['name']} | {c['unit']} | {sp} |")
    prof = s.get("profiles")
    if prof:
        lines += ["", "## Operating profiles", "",
                  "Each run follows one profile of the joint, commanded through the speed loop "
                  "(input speeds at the motor; the joint torque is the load's gravity, "
                  "friction and inertia torque at the reducer output).", "",
                  "| profile | duration [s] | input speed [rpm] | reversals | peak joint torque "
                  "[N·m] | of rated | load / rotor inertia |",
                  "|---|---:|---:|---:|---:|---:|---:|"]
        for q in prof["profiles"]:
            sp = (f"{q['input_rpm_max']:.4g} (constant)" if q["constant_speed"] else
                  f"{q['input_rpm_min']:.4g}–{q['input_rpm_max']:.4g}")
            lines.append(f"| {q['profile']} | {q['duration_s']:.3g} | {sp} | {q['reversals']} | "
                         f"{q['peak_joint_torque_Nm']:.4g} | "
                         f"{100 * q['peak_joint_torque_Nm'] / q['rated_output_torque_Nm']:.0f} % | "
                         f"{q['inertia_ratio']:.3g} |")
        if prof["allow_overload"]:
            lines += ["", "**Overload allowed** by the scenario (`operating.allow_overload = "
                      "true`): a profile may load the joint beyond 3 × the rated torque or the "
                      "motor beyond 30 × its rotor inertia, outside what the reducer and the "
                      "drive are rated for."]
    lines += ["", "## What a record resolves", "",
              f"A record of {r['duration_s']:.4g} s has lines {1 / r['duration_s']:.4g} Hz "
              "apart. A sideband of the cycloid mesh is resolved when it lies outside its "
              "carrier's band (1 % + 2 lines), as the feature table requires.", ""]
    if prof:
        steady = [q["profile"] for q in prof["profiles"] if q["constant_speed"]]
        varying = [q["profile"] for q in prof["profiles"] if not q["constant_speed"]]
        lines += [("Rows: the constant-speed profile(s) " + ", ".join(steady) + "."
                   if steady else "No profile holds one constant speed: no row.")
                  + (" The speed of " + ", ".join(varying) + " changes within a record, so a "
                     "line spreads over the band its frequency sweeps: order-track them "
                     "(`rvfault plot --kind order`, the order features of `rvfault "
                     "profile-benchmark`)." if varying else ""), ""]
    lines += [
              "| speed [rpm] | f_H [Hz] | output revs / record | crank f_cr [Hz] | "
              "sidebands resolved | not resolved | pin-lobe gap [lines] |",
              "|---:|---:|---:|---:|---|---|---:|"]
    for q in s["resolution"]:
        yes = [m for m, v in q["sidebands_resolved"].items() if v]
        no = [m for m, v in q["sidebands_resolved"].items() if not v]
        lines.append(f"| {q['speed_rpm']:g} | {q['output_hz']:.4g} | "
                     f"{q['output_revolutions']:.3g} | {q['crank_hz']:.4g} | "
                     f"{', '.join(yes) or '-'} | {', '.join(no) or '-'} | "
                     f"{q['pin_lobe_gap_lines']:.3g} |")
    names = [c["name"] for c in s["channels"]]
    for ch in KEYPHASE_SHAFTS:
        if ch not in names:
            continue
        pulses = [q["keyphase_pulses"][ch] for q in s["resolution"]]
        if not pulses:                          # no run present (every run failed)
            continue
        lo, hi = min(pulses), max(pulses)
        text = (f"`{ch}`: {lo:.3g}–{hi:.3g} pulses per record (one per revolution of its "
                "shaft)" if hi > lo else f"`{ch}`: {lo:.3g} pulses per record")
        if lo < 1:
            text += ("; records shorter than a revolution hold at most one pulse, none when "
                     "the record starts past it: the channel can be all zeros")
        scan = s.get("keyphase_scan", {}).get(ch)
        if scan is not None:
            text += (f"; measured: {scan['records_with_pulse']} of {scan['records']} records "
                     "hold a pulse")
        lines += ["", text + "."]
    p = s.get("physics")
    lines += ["", "## Contact physics", ""]
    if p is None and not s.get("runs_read", True):
        lines.append("Lift-off and loaded pins of every run are in the runs table "
                     "(`liftoff_disc*`, `loaded_pins_*_disc*`); `rvfault describe DIR` "
                     "summarises them.")
    elif p is None:
        lines.append("No contact statistics in the runs table (the paper-linear model has no "
                     "pin contacts).")
    else:
        lines.append(f"A disc lifts off (no pin in contact) in {_pct(p['liftoff_runs_fraction'])}"
                     f" of the runs, for at most {_pct(p['liftoff_max'])} of a run's solver "
                     f"steps (mean over runs and discs {_pct(p['liftoff_mean'])}).")
        lines.append(("By profile: " + ", ".join(f"{k}: {_pct(v)}"
                                                 for k, v in p["by_profile"].items())
                      if p.get("by_profile") else
                      "By load: " + ", ".join(f"{100 * float(k):g} % rated: {_pct(v)}"
                                              for k, v in p["by_load"].items()))
                     + "; by class: " + ", ".join(f"{k} {_pct(v)}"
                                                  for k, v in p["liftoff_by_class"].items())
                     + ".")
        if p.get("loaded_pins_mean_range"):
            a, b = p["loaded_pins_mean_range"]
            lines.append(f"Loaded pins per disc: fewest in any run {p['loaded_pins_min']:g}; "
                         f"run means {a:.1f}–{b:.1f}.")
    failed = s.get("failed") or []
    if failed:
        lines += ["", "## Failed runs", "",
                  f"{len(failed)} of the {s['n_runs_planned']} planned runs failed in "
                  "generation and are absent (`failed_runs` in manifest.json; the other runs "
                  "are complete and readable):", "",
                  "| run_id | unit | label | severity | condition | reason |",
                  "|---:|---:|---|---:|---|---|"]
        for f in failed[:FAILED_ROWS]:
            lines.append(f"| {f['run_id']} | {f['unit_id']} | {f['label']} | "
                         f"{f['severity']:g} | {f['condition']} | {f['reason']} |")
        if len(failed) > FAILED_ROWS:
            lines.append(f"| ... | | | | | {len(failed) - FAILED_ROWS} more in manifest.json |")
    lines += ["", "## Size", "",
              f"{_size(s['bytes_total'])} on disk: " + ", ".join(
                  f"{k} {_size(v)}" for k, v in s["bytes"].items()) + ". Scenario "
              f"`{s['scenario_file']}`, sha256 `{s['scenario_sha256']}`, root seed "
              f"{s['root_seed']}."]
    ft = s.get("feature_table")
    if ft:
        lines.append(f"Feature table `{ft['path']}`: {ft['rows']} windows × {ft['columns']} "
                     "columns.")
    if s.get("features_assume"):
        lines += [""] + features_markdown(s["features_assume"])
    return "\n".join(lines)


def features_markdown(fa: dict) -> list:
    """The card's section on what the feature sets assume (lines of Markdown), from the
    ``features_assume`` entry ``rvfault describe`` adds to a summary: each featurized channel
    with its bandwidth and where the limit comes from, the channels each set reads, and per
    class the shaft periods a record resolves.

    Examples
    --------
    >>> fa = {"channels": {"drive_torque": {"bandwidth_hz": 500.0, "limit": "the drive's "
    ...       "current", "source": "motor_torque"}}, "sets": {"ci": ["drive_torque"]},
    ...       "tsa_references": [], "class_periods": {}}
    >>> print("\\n".join(features_markdown(fa)))
    ## Channels each feature set assumes
    <BLANKLINE>
    | channel | bandwidth | where the limit comes from |
    |---|---:|---|
    | drive_torque (from motor_torque) | 500 Hz | the drive's current |
    <BLANKLINE>
    - `ci`: drive_torque
    """
    out = ["## Channels each feature set assumes", ""]
    if "computed" in fa:
        out += [("As the feature table was computed." if fa["computed"] else
                 "`rvfault features`' defaults (no feature table yet)."), ""]
    out += ["| channel | bandwidth | where the limit comes from |", "|---|---:|---|"]
    for c, v in fa.get("channels", {}).items():
        bw = "n/a" if v.get("bandwidth_hz") is None else f"{v['bandwidth_hz']:g} Hz"
        src = "" if v.get("source", c) == c else f" (from {v['source']})"
        out.append(f"| {c}{src} | {bw} | {v.get('limit', '')} |")
    out.append("")
    refs = fa.get("tsa_references") or []
    for name, chans in fa.get("sets", {}).items():
        ref = f"; angles from {', '.join(refs)}" if name == "tsa" and refs else ""
        out.append(f"- `{name}`: {', '.join(chans) or 'no channel'}{ref}")
    per = fa.get("class_periods") or {}
    if per:
        out += ["", "Shaft periods each class needs, at the slowest speed (revolutions per "
                "record / per 0.5 s window; what the synchronous average runs over):", "",
                "| class | shaft | period [s] | revs per record | per window | averaged over |",
                "|---|---|---:|---:|---:|---|"]
        for c, row in per.items():
            for shaft, v in row.items():
                out.append(f"| {c} | {shaft} | {v['period_s']:.3g} | {v['record_revs']:.1f} | "
                           f"{v['window_revs']:.1f} | {v['averaged_over'] or 'NOT RESOLVED'} |")
    return out


def _yaml_str(x: str) -> str:
    """A YAML scalar for ``x``: quoted unless plainly safe."""
    safe = x and all(ch.isalnum() or ch in "_-./*+" for ch in x) and not x[0].isdigit()
    return x if safe and x.lower() not in ("true", "false", "null", "yes", "no") \
        else "'" + x.replace("'", "''") + "'"


def front_matter(configs: dict, names, runs_fields=None, default: str = "signals",
                 fields=None) -> str:
    """The YAML front matter of a Hugging Face dataset card.

    Parameters
    ----------
    configs : dict
        Config name -> data files (a glob relative to the dataset directory), in order.
    names : sequence of str
        Class names of the ``label`` column (:func:`label_names`).
    runs_fields : sequence of (str, str), optional
        Every column of the runs table as ``(name, dtype)`` with the dtypes of
        :mod:`rvfault.datasets.schema`; given, the ``runs`` config declares its features with
        ``label`` a ``ClassLabel`` (Hugging Face casts every column, so all must be listed).
    default : str
        The config :func:`datasets.load_dataset` reads when none is named.
    fields : dict, optional
        Config -> every column as ``(name, dtype)`` (dtypes of :data:`HF_DTYPES`), declared as
        ``runs_fields`` is (e.g. the feature table's, with its ``label``).

    Examples
    --------
    >>> print(front_matter({"runs": "runs/*.parquet"}, ["healthy"]).splitlines()[1:6])
    ['configs:', '- config_name: runs', '  data_files:', '  - split: train', '    path: runs/*.parquet']
    """
    lines = ["---", "configs:"]
    for name, files in configs.items():
        lines += [f"- config_name: {_yaml_str(name)}", "  data_files:", "  - split: train",
                  f"    path: {_yaml_str(files)}"]
        if name == default:
            lines.append("  default: true")
    declared = {**({"runs": runs_fields} if runs_fields else {}),
                **{k: v for k, v in (fields or {}).items() if v and k in configs}}
    if declared:
        lines.append("dataset_info:")
    for config, cols in declared.items():
        lines += [f"- config_name: {_yaml_str(config)}", "  features:"]
        for col, dtype in cols:
            lines.append(f"  - name: {_yaml_str(col)}")
            if col == "label":
                lines += ["    dtype:", "      class_label:", "        names:"]
                lines += [f"          '{i}': {_yaml_str(n)}" for i, n in enumerate(names)]
            elif dtype.startswith("large_list<"):
                lines.append(f"    large_list: {dtype[len('large_list<'):-1]}")
            else:
                lines.append(f"    dtype: {HF_DTYPES[dtype]}")
    lines += ["tags:", "- rvfault", "- vibration", "- fault-diagnosis", "- simulated", "---"]
    return "\n".join(lines)
