"""The model against the reference paper: means, amplitudes and the mesh-stiffness sweep.

Every model number here is computed by :func:`validation_report`; the paper's numbers are the
published ones, quoted with their source. Where the model cannot agree, the row says why.
"""

from __future__ import annotations

import math

import numpy as np

from ... import units
from ..parts.parameters import paper_operating_point, reducer_example
from ..linear.solver import (make_problem, max_stable_rk4_step, simulate_explicit, simulate_problem)
from ..linear.stability import floquet_multipliers, modal_analysis, startup_time

__all__ = ["PAPER", "validation_report", "format_report", "CONTACT_CHECK_KEYS", "contact_checks",
           "format_contact_checks", "friction_checks", "dynamic_efficiency", "EFFICIENCY_RANGE", "EFFICIENCY_SPEEDS_RPM"]

#: Efficiency at rated torque that RV catalogues' efficiency charts show [-] (issue 21: "typically
#: 70-90 % at rated"; Nabtesco's RV-E charts at a 30 °C case, grease, efficiency rising with the
#: output torque and falling with speed; the charts' own values were not retrieved here).
EFFICIENCY_RANGE = (0.70, 0.90)
#: Input speeds of ``efficiency_by_speed`` [rpm].
EFFICIENCY_SPEEDS_RPM = (500.0, 1000.0, 1500.0, 2000.0)

#: Published figures of the reference paper (and its ADAMS check), in the paper's units.
PAPER = {
    "mean_mesh_force_N": (233.5, 242.49),
    "mean_cycloid_moment_Nmm": (640053.0, 597791.2),
    "sun_angle_amplitude_deg": (0.1094, None),
    "sun_angle_mean_deg": (0.0256, None),
    "planet_angle_amplitude_deg": (0.1097, None),
    "carrier_angle_amplitude_deg": (0.1092, None),
    "carrier_angle_mean_deg": (0.0240, None),
    "sun_velocity_amplitude_deg_s": (5.3825, None),
    "planet_velocity_amplitude_deg_s": (6.2832, None),
    "carrier_velocity_amplitude_deg_s": (5.9364, None),
    # mesh stiffness sweep [N/mm]: (force amplitude [N], mean [N]); None = diverged
    "sweep": {1.46e3: (385.7, 247.1), 1.46e5: (794.9, 233.5), 1.46e6: (None, None)},
}


def _amp_mean(x):
    return 0.5 * (float(np.max(x)) - float(np.min(x))), float(np.mean(x))


def _rel(model, paper):
    if paper is None or model is None or paper == 0:
        return None
    return (model - paper) / paper


def validation_report(duration: float | None = None, rk4_duration: float = 0.01) -> dict:
    """Compute the comparison with the paper.

    Parameters
    ----------
    duration : float, optional
        Analysed window [s] after the start-up; default one output revolution (the period of
        the large-period errors), so amplitudes and means cover every excitation.
    rk4_duration : float
        Window [s] of the fixed-step RK4 divergence check.

    Returns
    -------
    dict
        ``rows`` (quantity, unit, model, paper, adams, rel_error, note), ``stiffness_sweep``,
        ``mean_mesh_force_N``, ``mean_cycloid_moment_Nmm`` and the facts used in the notes.
    """
    design = reducer_example()
    op = paper_operating_point()
    g = design.geometry
    problem = make_problem(design, op)
    m = problem.matrices
    settle = startup_time(m)
    window = duration if duration is not None else 1.0 / m.kinematics.output_hz
    r = simulate_problem(problem, duration=settle + window,
                         channels=("angle", "velocity", "mesh_force", "cycloid_moment"))
    keep = r.t >= settle
    T_in = op.input_torque
    n_c, n_d = g.n_cranks, g.n_discs
    f_balance = T_in / (n_c * g.sun_base_radius)
    m_balance = g.cycloid_teeth * g.planet_teeth / g.sun_teeth * T_in / n_d
    f_amp, f_mean = _amp_mean(r.mesh_force[0, :, keep.nonzero()[0]])
    _, m_mean = _amp_mean(r.cycloid_moment[0, :, keep.nonzero()[0]])
    lowest = float(modal_analysis(m).natural_frequencies_hz[0])
    kin = m.kinematics

    rows = []

    def row(key, unit, model, note):
        paper, adams = PAPER[key]
        rows.append({"quantity": key, "unit": unit, "model": model, "paper": paper,
                     "adams": adams, "rel_error": _rel(model, paper), "note": note})

    r_needed = T_in / (n_c * PAPER["mean_mesh_force_N"][0])
    row("mean_mesh_force_N", "N", f_mean,
        f"torque balance T_in/(N r_bs) = {f_balance:.2f} N with r_bs = "
        f"{units.m_to_mm(g.sun_base_radius):.3f} mm (module {units.m_to_mm(g.module):g} mm, "
        f"z1 = {g.sun_teeth}); the paper's value needs r_bs = {units.m_to_mm(r_needed):.3f} mm")
    row("mean_cycloid_moment_Nmm", "N·mm", units.n_m_to_n_mm(m_mean),
        f"torque balance z_g (z2/z1) T_in / n_d = {units.n_m_to_n_mm(m_balance):.0f} N·mm about "
        f"the disc centre; even i T_in / n_d = {units.n_m_to_n_mm(g.ratio * T_in / n_d):.0f} N·mm "
        "is below the paper's value, which therefore does not follow from torque balance at "
        "1.64 kW, 1515 rpm")
    held = ("the motor holds the input speed, so input and sun only move by the mesh-stiffness "
            "ripple; the paper's near-equal amplitudes of sun, planets and carrier suggest "
            "angles referred to the output")
    quasi = (f"the errors excite at {kin.crank_relative_hz:.2f} Hz and {kin.output_hz:.4f} Hz, "
             f"far below the lowest mode ({lowest:.0f} Hz): they pass quasi-statically to the "
             "output as transmission error; all 8 typical errors with zero phase add up")
    for dof, key_a, key_m, key_v in (("sun", "sun_angle_amplitude_deg", "sun_angle_mean_deg",
                                      "sun_velocity_amplitude_deg_s"),
                                     ("crank1_planet", "planet_angle_amplitude_deg", None,
                                      "planet_velocity_amplitude_deg_s"),
                                     ("carrier", "carrier_angle_amplitude_deg",
                                      "carrier_angle_mean_deg",
                                      "carrier_velocity_amplitude_deg_s")):
        i = m.index(dof)
        a, mean = _amp_mean(units.rad_to_deg(r.angle[0, i, keep]))
        va, _ = _amp_mean(units.rad_to_deg(r.velocity[0, i, keep]))
        note = held if dof == "sun" else quasi
        row(key_a, "deg", a, note)
        if key_m:
            row(key_m, "deg", mean, "mean deviation = static wind-up under load (negative: "
                "lagging the rigid motion); the paper's sign convention is not given")
        row(key_v, "deg/s", va, note)

    # mesh stiffness sweep
    h = 0.9 * max_stable_rk4_step(m)
    sweep = []
    for km_n_per_mm, (p_amp, p_mean) in PAPER["sweep"].items():
        d_km = design.with_mesh_stiffness(units.n_per_mm_to_n_per_m(km_n_per_mm))
        pk = make_problem(d_km, op)
        rk = simulate_problem(pk, duration=settle + window, channels=("mesh_force",))
        a, mean = _amp_mean(rk.mesh_force[0, :, rk.t >= settle])
        fl = floquet_multipliers(pk.matrices)
        rk4 = simulate_explicit(pk, duration=rk4_duration, h=h, allow_unstable=True)
        rk4_diverged = not bool(np.all(np.isfinite(rk4.mesh_force)))
        freqs = modal_analysis(pk.matrices).natural_frequencies_hz
        top, bottom = float(freqs[-1]), float(freqs[0])
        sweep.append({
            "km_N_per_mm": km_n_per_mm, "amplitude_N": a, "mean_N": mean,
            "paper_amplitude_N": p_amp, "paper_mean_N": p_mean,
            "amplitude_rel_error": _rel(a, p_amp), "mean_rel_error": _rel(mean, p_mean),
            "floquet_max_abs": fl.max_abs, "stable": fl.stable,
            "highest_mode_hz": top, "lowest_mode_hz": bottom, "rk4_step_s": h, "rk4_diverged": rk4_diverged,
        })
    return {
        "operating_point": {"speed_rpm": units.rad_s_to_rpm(op.input_speed),
                            "input_torque_Nm": T_in, "input_power_W": op.input_power},
        "window_s": window, "startup_s": settle,
        "mean_mesh_force_N": f_mean, "mesh_force_amplitude_N": f_amp,
        "mean_cycloid_moment_Nmm": units.n_m_to_n_mm(m_mean),
        "rows": rows, "stiffness_sweep": sweep,
        "lowest_mode_hz": lowest,
        "sweep_notes": _sweep_notes(sweep),
    }


def _sweep_notes(sweep) -> str:
    """Explain the sweep from its computed rows."""
    means = ", ".join(f"{s['mean_N']:.1f}" for s in sweep)
    out = ["A linear model's mean mesh force is torque balance at every stiffness "
           f"({means} N), so it cannot follow "
           "the paper's falling mean; the paper's amplitudes exceed its means (tooth separation), "
           "which a linear model excited far below resonance cannot produce."]
    soft, mid = sweep[0], sweep[1]
    trend = "falls" if soft["amplitude_N"] > mid["amplitude_N"] else "rises"
    out.append(f"From {soft['km_N_per_mm']:.3g} to {mid['km_N_per_mm']:.3g} N/mm the model's "
               f"force ripple {trend} ({soft['amplitude_N']:.3g} N to {mid['amplitude_N']:.3g} N; "
               f"lowest mode {soft['lowest_mode_hz']:.0f} Hz to {mid['lowest_mode_hz']:.0f} Hz), "
               "the paper's rises.")
    stiff = sweep[-1]
    if stiff["stable"]:
        out.append(f"At {stiff['km_N_per_mm']:.3g} N/mm every Floquet multiplier is inside the "
                   f"unit circle (max |mu| = {stiff['floquet_max_abs']:.4f}): the system is "
                   "stable, the paper's divergence is not physical.")
    else:
        out.append(f"At {stiff['km_N_per_mm']:.3g} N/mm a Floquet multiplier leaves the unit "
                   f"circle (max |mu| = {stiff['floquet_max_abs']:.4f}): a physical instability.")
    stable_rk4 = [s for s in sweep if not s["rk4_diverged"]]
    if stiff["rk4_diverged"] and stable_rk4:
        out.append(f"A fixed explicit RK4 step of {stiff['rk4_step_s']:.2g} s, stable at "
                   f"{stable_rk4[-1]['km_N_per_mm']:.3g} N/mm, diverges at "
                   f"{stiff['km_N_per_mm']:.3g} N/mm because the top mode rises from "
                   f"{stable_rk4[-1]['highest_mode_hz']:.0f} Hz to "
                   f"{stiff['highest_mode_hz']:.0f} Hz, beyond the step's stability limit: an "
                   "artefact of the explicit integrator.")
    return " ".join(out)


def _fmt(x, digits=4):
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if abs(x) >= 1e4 or (abs(x) < 1e-2 and x != 0):
        return f"{x:.{digits}g}"
    return f"{x:.{digits}g}" if abs(x) < 1 else f"{x:.{max(digits - int(math.log10(abs(x))) - 1, 0)}f}"


def format_report(rep: dict) -> str:
    """A plain-text table of :func:`validation_report`."""
    op = rep["operating_point"]
    lines = [f"rvfault validate: paper's reducer at {op['speed_rpm']:.0f} rpm, "
             f"{op['input_power_W'] / 1e3:.2f} kW (T_in = {op['input_torque_Nm']:.3f} N·m); "
             f"window {rep['window_s']:.2f} s after a {rep['startup_s'] * 1e3:.0f} ms start-up",
             "", f"{'quantity':34s} {'unit':6s} {'model':>12s} {'paper':>12s} {'ADAMS':>12s} "
             f"{'rel.err':>8s}"]
    notes = []
    for r in rep["rows"]:
        rel = "-" if r["rel_error"] is None else f"{100 * r['rel_error']:+.1f}%"
        lines.append(f"{r['quantity']:34s} {r['unit']:6s} {_fmt(r['model']):>12s} "
                     f"{_fmt(r['paper']):>12s} {_fmt(r['adams']):>12s} {rel:>8s}")
        if r["note"] not in notes:
            notes.append(r["note"])
    lines += ["", "mesh stiffness sweep (mesh force, all three meshes):",
              f"{'km [N/mm]':>10s} {'amp [N]':>10s} {'paper':>8s} {'mean [N]':>10s} {'paper':>8s} "
              f"{'Floquet max|mu|':>16s} {'top mode [Hz]':>14s} {'RK4 h=' + format(rep['stiffness_sweep'][0]['rk4_step_s'], '.2g') + ' s':>14s}"]
    for s in rep["stiffness_sweep"]:
        lines.append(f"{s['km_N_per_mm']:10.3g} {_fmt(s['amplitude_N']):>10s} "
                     f"{_fmt(s['paper_amplitude_N']) if s['paper_amplitude_N'] else 'diverges':>8s} "
                     f"{_fmt(s['mean_N']):>10s} {_fmt(s['paper_mean_N']):>8s} "
                     f"{s['floquet_max_abs']:16.4f} {s['highest_mode_hz']:14.0f} "
                     f"{'diverges' if s['rk4_diverged'] else 'stable':>14s}")
    lines += ["", "why the model differs:"] + [f"- {n}" for n in notes] + [f"- {rep['sweep_notes']}"]
    return "\n".join(lines)


# ---------------------------------------------------------------- contact model's own checks

#: Keys of the contact-model checks in ``rvfault validate --json``.
CONTACT_CHECK_KEYS = ("reducer_te_rms_arcsec", "healthy_te_rms_without_order1_arcsec",
                      "cycloid_orders_39_40_arcsec", "rigidity_nm_per_arcmin",
                      "lost_motion_arcmin", "lost_motion_frictionless_arcmin",
                      "hysteresis_loss_arcmin", "efficiency_rated", "efficiency_rated_dynamic",
                      "loaded_pins_mean",
                      "healthy_pin_force_ratio",
                      "healthy_backflank_pins", "healthy_te_rms_arcsec", "healthy_te_pp_arcsec",
                      "drive_line_loop_mode_hz", "drive_line_transducer_mode_hz")

#: What a row's verdict can be: inside/outside an independent range, matched because an input
#: was fitted to it, matched because a sensor property was sized from it, or a figure without
#: a reference.
STATUSES = ("pass", "fail", "fitted", "by construction", "info")


def _check(value, lo, hi, unit, source, note="", status=None, **extra):
    """One row; ``status`` overrides pass/fail where the figure is not an independent check
    (``fitted``: a model input was fitted to it; ``by construction``: a sensor was sized from
    it). ``ok`` stays the range test, so a fitted row that leaves its range is still seen.
    ``extra``: further computed figures of the row (floats), e.g. ``power_balance``."""
    ok = bool((lo is None or value >= lo) and (hi is None or value <= hi))
    if status is None:
        status = "info" if lo is None and hi is None else "pass" if ok else "fail"
    return {"value": float(value), "range": [lo, hi], "unit": unit, "ok": ok, "source": source,
            "note": note, "status": status, **{k: float(v) for k, v in extra.items()}}


def contact_checks(reducer: str = "rv81", tolerances: str = "calibrated", n_units: int = 8,
                   seed: int = 20261213, n_angles: int = 1024) -> dict:
    """The pin-resolved contact model against catalogue and measured figures.

    Every value is computed: the rigidity, lost motion and loaded pins from the static load
    sweep of :func:`rvfault.dynamics.contact.statics.stiffness_report` (input locked, a perfect
    unit), the healthy TE from ``n_units`` units of the tolerance preset over one output
    revolution at light load (:func:`rvfault.dynamics.checks.calibration.healthy_te_statistics`), as
    the measuring rig reads it (its output encoder's eccentricity,
    :data:`rvfault.dynamics.checks.calibration.RIG_ENCODER_ECCENTRICITY_RATIO`, adds the order-1 line)
    and the reducer's own (``reducer_te_rms_arcsec``, no range: what the gear geometry gives).

    Ranges: rigidity and lost motion from the preset's catalogue figures
    (:class:`rvfault.dynamics.presets.CatalogueFigures`); loaded pins per disc at rated load
    between ``z_p/4`` (a modified profile must still share the load among many pins, the point
    of a cycloid stage) and ``z_p/2`` (the pins of positive force arm, the bound of the
    unmodified profile, :mod:`rvfault.dynamics.stiffness.cycloid`); the healthy TE rms within a
    factor 1.5 of the measured reducer (issue 10), for the whole TE as the rig reads it (rms and
    peak-to-peak) and for the TE without its order-1 line (the part of the measurement the gear
    geometry produces, see :mod:`rvfault.dynamics.checks.calibration`); the cycloid-stage orders 39 and
    40 (their geometric mean over the units, the calibration target) within a factor 2 of the
    measured range.

    Returns
    -------
    dict
        One entry per :data:`CONTACT_CHECK_KEYS`, each ``{"value", "range", "unit", "ok",
        "source", "note"}``, and ``settings``.
    """
    from .calibration import (MEASURED, RIG_ENCODER_ECCENTRICITY_RATIO, RIG_ENCODER_RADIUS,
                              healthy_te_statistics)
    from ..contact.budget import stiffness_budget
    from ..contact.model import contact_system
    from ..contact.preload import pin_preload
    from ..contact.statics import stiffness_report
    from ..presets import crank_path_of, get_preset

    preset = get_preset(reducer)
    if preset.catalogue is None:
        from ...errors import ParameterError
        raise ParameterError("reducer", f"preset {reducer!r} has no catalogue figures",
                             "check a preset with a catalogue, e.g. 'rv81'")
    cat, g = preset.catalogue, preset.design.geometry
    system = contact_system(preset.design, preset.stage)
    rep = stiffness_report(system, rated_input_torque=preset.rated_input_torque, n_angles=16)
    budget = stiffness_budget(system, preset.rated_input_torque, crank_path_of(preset),
                              n_angles=8)
    preload = pin_preload(system, preset.rated_input_torque, n_units=n_units,
                          tolerances=tolerances)
    fitted = [r["element"] for r in budget["rows"] if r["fitted"]]
    te = healthy_te_statistics(reducer=reducer, tolerances=tolerances, n_units=n_units,
                               seed=seed, n_angles=n_angles)
    rig = healthy_te_statistics(reducer=reducer, tolerances=tolerances, n_units=n_units,
                                seed=seed, n_angles=n_angles,
                                encoder_ratio=RIG_ENCODER_ECCENTRICITY_RATIO)
    rms = np.array([u["rms"] for u in te["units"]])
    o1 = np.array([u["order_1"] for u in te["units"]])
    rest = float(np.mean(np.sqrt(np.maximum(rms ** 2 - 0.5 * o1 ** 2, 0.0))))
    rig_rms = np.array([u["rms"] for u in rig["units"]])
    rig_pp = np.array([u["pp"] for u in rig["units"]])
    m = MEASURED
    e_um = RIG_ENCODER_ECCENTRICITY_RATIO * RIG_ENCODER_RADIUS * 1e6
    calibrated = tolerances == "calibrated"
    line = _drive_line_rows(preset, system)
    return {
        "rigidity_nm_per_arcmin": _check(
            rep["rigidity_nm_per_arcmin"], *cat.rigidity_range, "N·m/arcmin", cat.source,
            "slope between 50 % and 100 % rated torque, input locked, mean over a mesh period"
            + (f"; fitted: {', '.join(fitted)} holds {100 * budget['fitted_share']:.1f} % of "
               f"the compliance, set so the linear model meets the catalogue; without it the "
               f"parts give about {budget['rigidity_nm_per_arcmin'] / (1 - budget['fitted_share']):.0f}"
               " N·m/arcmin" if fitted else ""),
            status="fitted" if fitted else None),
        "healthy_pin_force_ratio": _check(
            preload["healthy_pin_force_ratio"], None, 1.5, "-",
            "a healthy unit carries its load on the pins as a perfect one does (issue 20)",
            f"sum of pin forces of {preload['n_units']} '{tolerances}' units at "
            f"{100 * preload['loads'][0]:g} % rated load over the perfect unit's, median; > 1: "
            "the part errors' interference preloads the pins"),
        "healthy_backflank_pins": _check(
            preload["healthy_backflank_pins"], None, None, "pins per disc",
            "computed (no reference)",
            "back-flank pins in contact (arm against the load), healthy units, mean; a perfect "
            "unit has none"),
        "lost_motion_frictionless_arcmin": _check(
            rep["lost_motion_arcmin"], None, None, "arcmin", "computed (no reference)",
            f"the frictionless model's output rotation between ±"
            f"{100 * cat.lost_motion_torque_fraction:g} % rated torque (static sweep, mean over "
            "a mesh period)"),
        **friction_checks(preset, system, rep),
        "loaded_pins_mean": _check(
            rep["loaded_pins_mean"], g.n_pins / 4, g.n_pins / 2, "pins per disc",
            "design bounds z_p/4 .. z_p/2 (see contact_checks)",
            f"at rated load ({rep['rated_output_torque_nm']:.0f} N·m), min "
            f"{rep['loaded_pins_min']}"),
        "healthy_te_rms_arcsec": _check(
            float(rig_rms.mean()), m.rms / 1.5, m.rms * 1.5, "arcsec", m.source,
            f"as the measuring rig reads it: mean of {n_units} '{tolerances}' units (sd "
            f"{rig_rms.std():.2f}) at {100 * te['load_fraction']:g} % rated load, output encoder "
            f"{e_um:.1f} µm eccentric on a {RIG_ENCODER_RADIUS * 1e3:g} mm scale (a sensor "
            "property sized from the measured order-1 line, which alone is most of this rms; "
            f"the units' own order 1 is {o1.mean():.2f} arcsec)", status="by construction"),
        "healthy_te_pp_arcsec": _check(
            float(rig_pp.mean()), m.pp / 1.5, m.pp * 1.5, "arcsec", m.source,
            f"peak-to-peak as the rig reads it, mean (sd {rig_pp.std():.2f}); the rig encoder's "
            "order-1 line sized from the measurement", status="by construction"),
        "healthy_te_rms_without_order1_arcsec": _check(
            rest, m.rms_without_order1 / 1.5, m.rms_without_order1 * 1.5, "arcsec", m.source,
            "the reducer's own TE: √(rms² − a1²/2) per unit, mean; measured √(44² − 62²/2)"),
        "reducer_te_rms_arcsec": _check(
            float(rms.mean()), None, None, "arcsec", "computed (no reference)",
            f"the reducer's own TE rms (no encoder), mean (sd {rms.std():.2f}); its order 1: "
            f"{o1.mean():.2f} arcsec"),
        "cycloid_orders_39_40_arcsec": _check(
            te["geomean_39_40"], m.cycloid_range[0] / 2, m.cycloid_range[1] * 2, "arcsec",
            m.source, f"geometric mean of the orders 39 ({te['mean']['order_39']:.2f}) and 40 "
            f"({te['mean']['order_40']:.2f}) over the units; measured "
            f"{m.cycloid_range[0]:g}-{m.cycloid_range[1]:g} each"
            + ("; the 'calibrated' tolerances are scaled to this target" if calibrated else ""),
            status="fitted" if calibrated else None),
        **line,
        "stiffness_budget": budget,
        "settings": {"reducer": reducer, "tolerances": tolerances, "n_units": n_units,
                     "seed": seed, "n_angles": n_angles, "load_fraction": te["load_fraction"]},
    }


def _drive_line_rows(preset, base) -> dict:
    """The rig's drive line (:func:`rvfault.dynamics.drive.lines.drive_line_of`) against its
    closed forms: the speed loop's mode on the rigid inertia, and the transducer's mode between
    two bounds, the data-sheet two-inertia rule with rigid couplings (above) and with every link
    of the line in series as the transducer's spring (below)."""
    import math

    from ..contact.model import contact_system
    from ..drive.lines import drive_line_of, line_modes

    line = drive_line_of(preset, "rig")
    m = line_modes(contact_system(preset.design, preset.stage, line),
                   preset.rated_input_torque)
    k_t = line.links[line.sensor_link]
    series = 1.0 / (sum(1.0 / k for k in line.links) + 1.0 / base.motor_stiffness)
    hi = m["transducer_formula_hz"]
    lo = hi * math.sqrt(series / k_t)
    f_t = min(m["modes_hz"][1:], key=lambda f: abs(f - hi))
    return {
        "drive_line_loop_mode_hz": _check(
            m["modes_hz"][0], 0.98 * m["loop_hz"], 1.02 * m["loop_hz"], "Hz",
            "closed form √(K_i/J_tot)/2π of the PI loop on the rigid inertia",
            f"lowest mode of the rig line ({m['description']}); closed form "
            f"{m['loop_hz']:.2f} Hz (±2 %: the reducer's elasticity shifts it by (f/f_1)², "
            "below 1e-3)"),
        "drive_line_transducer_mode_hz": _check(
            f_t, lo, hi, "Hz", "torque-transducer data sheet, f0 = √(c_T (1/J1 + 1/J2))/2π",
            f"the mode nearest the two-inertia rule ({hi:.0f} Hz with rigid couplings; "
            f"{lo:.0f} Hz with every link of the line in series); the line's modes at rated "
            f"load: {', '.join(f'{f:.0f}' for f in m['modes_hz'])} Hz"),
    }


def friction_checks(preset, system, rep: dict) -> dict:
    """The quasi-static friction rows: ``efficiency_rated``, ``efficiency_by_speed`` (a table),
    ``hysteresis_loss_arcmin`` and ``lost_motion_arcmin`` (from the hysteresis curve where the
    preset has friction; else the frictionless static sweep's, as before).

    Quasi-static (:mod:`rvfault.dynamics.contact.losses`): the efficiency at the preset's rated
    torque and speed, a perfect unit; the hysteresis cycle 0 → +rated → −rated → +rated in 2 %
    steps, input held, at input angle 0. ``efficiency_rated_dynamic``: the same operating point
    in the dynamic solver with the same friction terms (:func:`dynamic_efficiency`).
    """
    from ..contact.losses import (efficiency, efficiency_by_speed, hysteresis_curve,
                                  hysteresis_figures)

    cat = preset.catalogue
    fm = preset.friction
    lm_note = (f"output rotation between ±{100 * cat.lost_motion_torque_fraction:g} % rated "
               "torque")
    if fm is None:
        return {"lost_motion_arcmin": _check(
            rep["lost_motion_arcmin"], None, cat.lost_motion_max, "arcmin", cat.source,
            lm_note + " (no friction: no hysteresis)")}
    T, w = preset.rated_input_torque, preset.rated_input_speed_rpm * math.pi / 30.0
    eff = efficiency(system, fm, T, w)
    by_speed = efficiency_by_speed(system, fm, T, EFFICIENCY_SPEEDS_RPM)
    curve = hysteresis_curve(system, fm, T, step=0.02)
    hyst = hysteresis_figures(curve, cat.lost_motion_torque_fraction)
    share = ", ".join(f"{k} {100 * v / eff['input_power']:.1f} %" for k, v in eff["losses"].items())
    falls = all(a["efficiency"] > b["efficiency"] for a, b in zip(by_speed, by_speed[1:]))
    quasi = "quasi-static"
    dyn = dynamic_efficiency(system, fm, T, w)
    src_h = ("definitions: Nabtesco RV catalogue wording as quoted in "
             "http://www.chietom.net/News_info/id/641.html, Spinea TwinSpin catalogue as quoted "
             "in https://www.spinea.com/en/article/when-the-motion-is-lost")
    return {
        "efficiency_rated": _check(
            eff["efficiency"], *EFFICIENCY_RANGE, "-",
            "RV catalogue efficiency charts, typically 70-90 % at rated torque (issue 21; "
            "Nabtesco RV-E charts, 30 °C case; chart values not retrieved)",
            f"{quasi}: output/input power at {cat.rated_output_torque:g} N·m and "
            f"{preset.rated_input_speed_rpm:g} rpm input, perfect unit, mean over a crank "
            f"revolution; losses of the input power: {share}; μ_pin {fm.pin:g}, μ_mesh "
            f"{fm.mesh:g}, Palmgren f0/f1 needle {fm.needle_f0:g}/{fm.needle_f1:g}, support "
            f"{fm.support_f0:g}/{fm.support_f1:g}, main {fm.main_f0:g}/{fm.main_f1:g}, "
            f"ν {fm.viscosity * 1e6:g} mm²/s (rvfault.dynamics.parts.friction)"),
        "efficiency_rated_dynamic": _check(
            dyn["efficiency"], *EFFICIENCY_RANGE, "-",
            "as efficiency_rated",
            f"the dynamic solver (compiled kernel, friction in the equations of motion) at the "
            f"same point: input torque over the motor torque's mean over one crank revolution "
            f"after {1e3 * dyn['settle_s']:g} ms; quasi-static {eff['efficiency']:.5f}, "
            f"difference {dyn['efficiency'] - eff['efficiency']:+.1e} (the dynamics' own slip "
            f"rates and bearing loads against the statics' rigid sliding, and the one-step lag "
            f"of the bearing moments); power balance residual "
            f"{dyn['balance']:+.1e} of the losses", power_balance=dyn["balance"]),
        "efficiency_by_speed": {
            "rows": [{"speed_rpm": r["speed_rpm"], "efficiency": r["efficiency"],
                      "losses_W": r["losses"]} for r in by_speed],
            "unit": "-", "status": "pass" if falls else "fail", "ok": falls,
            "source": "RV catalogue efficiency charts: efficiency falls with speed at a given "
                      "torque (Nabtesco RV-E)",
            "note": f"{quasi}: at rated torque; the bearings' viscous moments M0 ∝ (ν n)^(2/3) "
                    "make the loss grow faster than the speed"},
        "hysteresis_loss_arcmin": _check(
            hyst["hysteresis_loss_arcmin"], None, cat.lost_motion_max, "arcmin", src_h,
            f"{quasi}: the hysteresis curve's width at zero torque (input held, ±rated cycle); "
            f"the clearance's free play is most of it (frictionless "
            f"{2 * _free_play_arcmin(system):.2f} arcmin); the pins' friction widens the curve "
            f"by {hyst['width_half_rated_arcmin']:.4f} arcmin at ±50 % (loop energy "
            f"{hyst['loop_energy_J'] * 1e3:.2f} mJ per cycle): the pins barely slide while the "
            "crank bearings and carrier wind up; bound: the catalogue's 1 arcmin lost-motion "
            "limit (no separate hysteresis-loss figure found)"),
        "lost_motion_arcmin": _check(
            hyst["lost_motion_arcmin"], None, cat.lost_motion_max, "arcmin", cat.source,
            f"{quasi}: {lm_note} on the hysteresis curve's mid-line (with friction; the "
            f"frictionless figure is lost_motion_frictionless_arcmin)"),
        "hysteresis_curve": {**{k: (v.tolist() if hasattr(v, "tolist") else v)
                                for k, v in curve.items()},
                             "figures": {k: float(v) for k, v in hyst.items()}},
    }


def dynamic_efficiency(system, friction, input_torque: float, input_speed: float,
                       settle: float = 0.02) -> dict:
    """Efficiency [-] of a perfect unit in the dynamic solver with ``friction``.

    Constant input speed [rad/s] and input torque [N·m]; after ``settle`` seconds the mean of
    the motor torque over one crank revolution gives the input power, the load the output
    power: ``η = T_in / mean(T_motor)``. ``balance``: ``(P_in − P_out − Σ losses)/Σ losses``
    from the ``friction_power`` channel (energy conservation of the integration).
    """
    from ..contact.solver import simulate_contact

    g = system.geometry
    window = 2.0 * math.pi * g.ratio / g.n_pins / input_speed       # one crank revolution [s]
    r = simulate_contact(system=system, input_torque=input_torque, input_speed=input_speed,
                         duration=settle + window, channels=("motor_torque", "friction_power"),
                         friction=friction)
    i0 = int(round(settle * r.fs))
    t_m = float(r.motor_torque[0, 0, i0:].mean())
    loss = float(r.friction_power[0, :, i0:].mean(axis=-1).sum())
    return {"efficiency": input_torque / t_m, "settle_s": settle,
            "balance": ((t_m - input_torque) * input_speed - loss) / loss}


def _free_play_arcmin(system) -> float:
    from ..contact.cycloid import first_contact_rotation

    return float(units.rad_to_arcmin(first_contact_rotation(system.geometry, system.stage)))


def format_contact_checks(checks: dict) -> str:
    """A plain-text table of :func:`contact_checks`."""
    s = checks["settings"]
    lines = [f"contact model checks: {s['reducer']} preset, tolerances {s['tolerances']!r} "
             f"({s['n_units']} healthy units)",
             f"{'check':38s} {'model':>10s} {'range':>16s} {'verdict':>15s}"]
    for key in CONTACT_CHECK_KEYS:
        c = checks[key]
        lo, hi = c["range"]
        rng = ("-" if lo is None and hi is None else f"<= {hi:.3g}" if lo is None
               else f">= {lo:.3g}" if hi is None else f"{lo:.3g}-{hi:.3g}")
        verdict = c["status"].upper() if c["status"] == "fail" else c["status"]
        lines.append(f"{key:38s} {c['value']:10.3f} {rng:>16s} {verdict:>15s}")
    if "efficiency_by_speed" in checks:
        e = checks["efficiency_by_speed"]
        lines.append(f"{'efficiency_by_speed':38s} " + "  ".join(
            f"{r['speed_rpm']:.0f} rpm {100 * r['efficiency']:.1f} %" for r in e["rows"])
            + f"  {e['status']}")
    lines += [f"- {key}: {checks[key]['note']}" for key in CONTACT_CHECK_KEYS]
    if "efficiency_by_speed" in checks:
        lines.append(f"- efficiency_by_speed: {checks['efficiency_by_speed']['note']}")
    lines += ["", "verdicts: pass/fail = inside/outside an independent range; fitted = a model "
              "input was fitted to this figure; by construction = a sensor was sized from it",
              "", format_budget(checks["stiffness_budget"])]
    return "\n".join(lines)


def format_budget(budget: dict) -> str:
    """The stiffness budget of :func:`rvfault.dynamics.contact.budget.stiffness_budget` as a
    plain-text table."""
    lines = [f"torsional stiffness budget at rated load (input held; tangent rigidity "
             f"{budget['rigidity_nm_per_arcmin']:.1f} N·m/arcmin):",
             f"{'element':44s} {'stiffness':>12s} {'share':>7s}  source"]
    for r in budget["rows"]:
        k = "-" if r["stiffness"] is None else f"{r['stiffness']:.3g} {r['unit']}"
        lines.append(f"{r['element']:44s} {k:>12s} {100 * r['share']:6.1f}%  {r['source']}")
    return "\n".join(lines)
