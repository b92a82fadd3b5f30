"""Speed and accuracy benchmark of the fast solver against scipy, measured in one process.

Three solutions of the same problem (the paper's reducer at its operating point, random
manufacturing errors) are compared on the fast solver's output grid:

* the reference: :func:`scipy.integrate.solve_ivp` DOP853 at rtol 1e-9;
* scipy RK45 at rtol 1e-6 (the paper's integrator family at a usual tolerance);
* the fast propagator solver.

The error of each is the rms of the difference of the *dynamic* sun-planet mesh force (mean
removed) over the rms of the reference's dynamic force. The speed of each is wall time per
simulated run-second; the fast solver's throughput is measured on a batch of runs, including
the one-off cost of its propagators, and reported in simulated run-seconds per wall-second.
"""

from __future__ import annotations

import time

import numpy as np

from ..parts.parameters import paper_operating_point, reducer_example
from ..linear.solver import make_problem, simulate_problem, simulate_reference
from ..defects.error_sources import ERROR_SOURCES, ManufacturingErrors

#: The solver's primary outputs (what the dataset generator's sensors are built from).
FORCE_GROUPS = ("mesh_force", "cycloid_moment", "transmission_error", "motor_torque")

__all__ = ["FORCE_GROUPS", "random_units", "dynamic_rel_error", "solver_benchmark", "format_bench",
           "contact_benchmark", "settled_comparison", "liftoff_unit", "typical_unit"]


def random_units(n: int, seed: int = 0, n_discs: int = 2) -> list:
    """``n`` units with each error drawn uniformly in [0, 1]× typical and random phases."""
    rng = np.random.default_rng(seed)
    typical = np.array([[s.typical] * n_discs for s in ERROR_SOURCES])
    return [ManufacturingErrors.from_arrays(typical * rng.uniform(0, 1, typical.shape),
                                            rng.uniform(0, 2 * np.pi, typical.shape))
            for _ in range(n)]


def dynamic_rel_error(x: np.ndarray, ref: np.ndarray) -> float:
    """rms(x̃ - r̃)/rms(r̃) with the means (along the last axis) removed."""
    xd = x - x.mean(axis=-1, keepdims=True)
    rd = ref - ref.mean(axis=-1, keepdims=True)
    return float(np.sqrt(np.mean((xd - rd) ** 2)) / np.sqrt(np.mean(rd ** 2)))


#: The datasets' anti-aliasing cutoff [Hz] below which the solver's accuracy is stated.
RECORD_BAND_HZ = 4096.0


def band_errors(fast, reference, names=("mesh_force", "cycloid_moment", "transmission_error"),
                band_hz: float = RECORD_BAND_HZ) -> dict:
    """:func:`dynamic_rel_error` of each channel below ``band_hz``: both solutions low-passed
    (8th-order Butterworth, zero phase), the outer eighths of the record dropped (the filter's
    edge transients); what a dataset recorded at 2.5 × ``band_hz`` holds."""
    import scipy.signal

    sos = scipy.signal.butter(8, band_hz, fs=fast.fs, output="sos")
    n = fast.t.size
    keep = slice(n // 8, n - n // 8)
    return {name: dynamic_rel_error(
        scipy.signal.sosfiltfilt(sos, getattr(fast, name), axis=-1)[..., keep],
        scipy.signal.sosfiltfilt(sos, getattr(reference, name), axis=-1)[..., keep])
        for name in names}


def liftoff_unit(geometry, amplitude: float = 150e-6, seed: int = 3):
    """A unit with a large once-per-revolution pin-hole error (cumulative pitch) [m].

    ``pin_tangential = A sin(γ_i + 0.4) + N(0, 5 µm)``; at 25 % load one disc lifts off the
    pins for about 4 % of the time (150 µm).
    """
    from ..defects.unit_errors import UnitErrors

    rng = np.random.default_rng(seed)
    gam = 2 * np.pi * np.arange(geometry.n_pins) / geometry.n_pins
    return UnitErrors.zero_for(geometry).replace(
        pin_tangential=amplitude * np.sin(gam + 0.4) + rng.normal(0, 5e-6, geometry.n_pins))


def typical_unit(geometry, rng, scale: float = 2e-6):
    """A unit with every error drawn N(0, scale) [m] (lobe pitch: scale / 60 mm [rad])."""
    from ..defects.unit_errors import UnitErrors

    zero = UnitErrors.zero_for(geometry)
    f = {name: rng.normal(0, scale, getattr(zero, name).shape)
         for name in ("pin_radial", "pin_tangential", "pin_radius", "lobe_profile",
                      "disc_runout", "eccentric_runout", "carrier_hole",
                      "main_bearing_runout", "sun_runout", "planet_runout")}
    f["lobe_pitch"] = rng.normal(0, scale / 60e-3, zero.lobe_pitch.shape)
    return zero.replace(**f)


def settled_comparison(system, unit, input_torque: float, duration: float,
                       settle: float = 0.05, liftoff: bool = False,
                       liftoff_substeps: int | None = None) -> dict:
    """Fast solver against the scipy reference from one settled state of the run.

    The run is pre-rolled with the fast solver (4 substeps) for ``settle`` seconds (or up to
    0.4·duration before the first lift-off of a disc when ``liftoff``), so that the start-up
    transient of the quasi-static start is gone; both solvers then integrate ``duration``
    seconds from that state (the fast one with ``liftoff_substeps``, see
    :func:`rvfault.dynamics.contact.solver.simulate_contact`).

    Returns
    -------
    dict: ``errors`` (relative rms of the dynamic parts), ``reference_cpu_s``, ``nfev``,
    ``liftoff_fraction`` (reference, per disc), ``mesh_dynamic_rms_n``, ``fast``, ``reference``,
    ``fast_refined`` (the fast solver with ``liftoff_substeps=16``).
    """
    from ..contact.solver import simulate_contact
    from ..contact.reference import simulate_contact_reference

    w = paper_operating_point().input_speed
    if liftoff:
        pre = simulate_contact(system=system, errors=unit, input_torque=input_torque,
                               duration=0.2, channels=("loaded_pins",))
        off = (pre.loaded_pins[0] == 0).any(axis=0)
        if off.any():
            settle = max(float(pre.t[np.argmax(off)]) - 0.4 * duration, 1e-3)
    pre = simulate_contact(system=system, errors=unit, input_torque=input_torque,
                           duration=settle, substeps=4, channels=("transmission_error",))
    t0 = float(pre.t[-1])
    angle = lambda t: w * (t0 + np.asarray(t, dtype=float))  # noqa: E731
    fast = simulate_contact(system=system, errors=unit, input_torque=input_torque,
                            duration=duration, input_angle=angle, initial_state=pre.final_state,
                            liftoff_substeps=liftoff_substeps)
    refined = simulate_contact(system=system, errors=unit, input_torque=input_torque,
                               duration=duration, input_angle=angle,
                               initial_state=pre.final_state, liftoff_substeps=16)
    c0 = time.process_time()
    ref, nfev = simulate_contact_reference(system, input_torque, unit, fast.t, method="LSODA",
                                           input_angle=angle, initial_state=pre.final_state)
    cpu = time.process_time() - c0
    errors = {name: dynamic_rel_error(getattr(fast, name), getattr(ref, name))
              for name in ("mesh_force", "cycloid_moment", "transmission_error")}
    dyn = ref.mesh_force - ref.mesh_force.mean(axis=-1, keepdims=True)
    return {"errors": errors, "reference_cpu_s": cpu, "nfev": nfev,
            "liftoff_fraction": ref.liftoff_fraction[0].tolist(),
            "mesh_dynamic_rms_n": float(np.sqrt(np.mean(dyn ** 2))),
            "mesh_mean_n": float(ref.mesh_force.mean()), "fast": fast, "reference": ref,
            "fast_refined": refined}


#: rv81 fault units (class, severity, load fraction) whose default-step errors
#: ``rvfault bench`` reports as ``contact_error_faults``: where ``benchmarks/contact_accuracy.py``
#: found them largest before the disc-mass table (sun-planet force 3.25 %, disc moments 3.95 %
#: full band at 25 µs; with it, at 25 µs in ``rvfault bench``: 0.68 % and 2.55 %).
BENCH_FAULT_CASES = (("cycloid_pitch", 10.0, 0.25), ("bearing_runout", 3.0, 0.25))


def contact_benchmark(ref_duration: float = 0.01, batch: int = 16, batch_duration: float = 1.0,
                      seed: int = 0, liftoff: bool = True, rv81: bool = True) -> dict:
    """Speed and accuracy of the contact-model solver against its scipy reference, one process.

    * accuracy (:func:`settled_comparison`): one unit with 2 µm random errors of every kind at
      rated load, ``ref_duration`` seconds from a settled state, fast solver (Newmark, 25 µs,
      output 20 kHz) against ``solve_ivp`` LSODA at rtol 1e-9 on the same equations;
      ``contact_error`` is the largest relative rms error of the dynamic parts of the
      sun-planet forces, disc moments and TE. With ``liftoff``, the same for a window of a
      lift-off episode (:func:`liftoff_unit` at 25 % load), alone and with the 2 µm errors;
      with ``rv81``, the same for a healthy unit of the rv81 preset's ``calibrated`` tolerances
      (the datasets' reducer) at rated and 25 % load, and ``contact_error`` is the largest error
      of the 2 µm paper unit and the rv81 cases; ``contact_error_faults`` the largest over
      :data:`BENCH_FAULT_CASES`, the two rv81 fault units with the largest default-step errors in
      ``benchmarks/contact_accuracy.py`` (few loaded pins at 25 % load), kept apart because they
      show where the default step is not within 1 %;
    * speed: CPU time (one core; the kernel is single-threaded) per simulated run-second of the
      reference and of a batch of ``batch`` runs × ``batch_duration`` s on the force channels
      (start states and output included); ``contact_speedup`` is their ratio,
      ``contact_run_s_per_s`` the batch's simulated run-seconds per CPU-second.

    Returns
    -------
    dict with ``contact_speedup``, ``contact_error``, ``contact_run_s_per_s`` and details.
    """
    from ..contact.model import contact_system
    from ..contact.solver import FORCE_CHANNELS, simulate_contact

    system = contact_system()
    g = system.geometry
    T = paper_operating_point().input_torque
    rng = np.random.default_rng(seed)
    u = typical_unit(g, rng)
    simulate_contact(system=system, errors=u, duration=0.001)          # compile / load kernel
    healthy = settled_comparison(system, u, T, ref_duration)
    out = {}
    if liftoff:
        lift = liftoff_unit(g)
        both = lift.replace(**{f: getattr(lift, f) + getattr(u, f) for f in
                               ("pin_radial", "pin_radius", "lobe_profile", "lobe_pitch",
                                "disc_runout", "eccentric_runout", "carrier_hole",
                                "main_bearing_runout", "sun_runout", "planet_runout")})
        for key, unit in (("liftoff", lift), ("liftoff_with_typical", both)):
            c = settled_comparison(system, unit, 0.25 * T, ref_duration, liftoff=True)
            out[f"contact_errors_{key}"] = c["errors"]
            out[f"contact_liftoff_fraction_{key}"] = c["liftoff_fraction"]
            out[f"contact_mesh_dynamic_rms_n_{key}"] = c["mesh_dynamic_rms_n"]
            fine = [dynamic_rel_error(getattr(c["fast_refined"], name), getattr(c["reference"], name))
                    for name in ("mesh_force", "cycloid_moment", "transmission_error")]
            out[f"contact_errors_{key}_liftoff_substeps_16"] = dict(
                zip(("mesh_force", "cycloid_moment", "transmission_error"), fine))
    if rv81:
        # the datasets' reducer: healthy units of its calibrated tolerances, rated and 25 % load
        from ..presets import get_preset
        from ..defects.tolerances import draw_part_errors, get_tolerances

        p = get_preset("rv81")
        sys81 = contact_system(p.design, p.stage)
        tol = get_tolerances("calibrated")
        worst = {}
        for load in (1.0, 0.25):
            unit = draw_part_errors(np.random.default_rng(seed + 5), tol, p.design.geometry)
            c = settled_comparison(sys81, unit, load * p.rated_input_torque, ref_duration)
            out[f"contact_errors_rv81_load_{load:g}"] = c["errors"]
            for name, e in c["errors"].items():
                worst[name] = max(worst.get(name, 0.0), e)
        out["contact_errors_rv81"] = worst
        faults = {}
        for fault, sev, load in BENCH_FAULT_CASES:
            unit = draw_part_errors(np.random.default_rng(seed + 11), tol, p.design.geometry,
                             fault=fault, severity=sev)
            c = settled_comparison(sys81, unit, load * p.rated_input_torque, ref_duration)
            out[f"contact_errors_rv81_{fault}_{sev:g}x_load_{load:g}"] = c["errors"]
            faults.update({(fault, name): e for name, e in c["errors"].items()})
        out["contact_error_faults"] = max(faults.values())
    units_ = [typical_unit(g, rng) for _ in range(batch)]
    c0, t0 = time.process_time(), time.perf_counter()
    res = simulate_contact(system=system, errors=units_, duration=batch_duration,
                           channels=FORCE_CHANNELS)
    fast_cpu, fast_wall = time.process_time() - c0, time.perf_counter() - t0
    run_s = batch * batch_duration
    return {
        "contact_speedup": (healthy["reference_cpu_s"] / ref_duration) / (fast_cpu / run_s),
        "contact_error": max([*healthy["errors"].values(),
                              *out.get("contact_errors_rv81", {}).values()]),
        "contact_run_s_per_s": run_s / fast_cpu,
        "contact_errors": healthy["errors"],
        **out,
        "contact_reference": "solve_ivp LSODA rtol 1e-9",
        "contact_reference_duration_s": ref_duration,
        "contact_reference_cpu_s": healthy["reference_cpu_s"],
        "contact_reference_nfev": healthy["nfev"],
        "contact_batch_runs": batch, "contact_batch_duration_s": batch_duration,
        "contact_batch_cpu_s": fast_cpu, "contact_batch_wall_s": fast_wall,
        "contact_kernel_cpu_s": res.meta["kernel_cpu_s"],
        "contact_step_s": res.meta["h"],
        "contact_run_s_per_wall_s": run_s / fast_wall,
    }


def solver_benchmark(duration: float = 1.0, batch: int = 64, batch_duration: float = 1.0,
                     fs: float = 20000.0, seed: int = 0, contact: bool = True) -> dict:
    """Measure accuracy and speed; see the module docstring.

    Parameters
    ----------
    duration : float
        Simulated time [s] of the accuracy comparison (the issue asks for >= 1 s).
    batch, batch_duration : int, float
        Runs and simulated seconds of the throughput measurement.
    fs : float
        Output sampling rate [Hz].
    """
    design, op = reducer_example(), paper_operating_point()
    problem = make_problem(design, op, random_units(1, seed))
    fast = simulate_problem(problem, duration=duration, fs=fs, channels=("mesh_force",))
    t0 = time.perf_counter()
    ref, nfev_ref = simulate_reference(problem, fast.t, method="DOP853", rtol=1e-9)
    t_ref = time.perf_counter() - t0
    t0 = time.perf_counter()
    rk45, nfev_rk45 = simulate_reference(problem, fast.t, method="RK45", rtol=1e-6)
    t_rk45 = time.perf_counter() - t0

    batch_problem = make_problem(design, op, random_units(batch, seed + 1))
    t0 = time.perf_counter()
    out = simulate_problem(batch_problem, duration=batch_duration, fs=fs)
    t_fast = time.perf_counter() - t0
    del out
    t0 = time.perf_counter()
    force_problem = make_problem(design, op, random_units(batch, seed + 2))
    simulate_problem(force_problem, duration=batch_duration, fs=fs, channels=FORCE_GROUPS)
    t_forces = time.perf_counter() - t0
    run_seconds = batch * batch_duration
    fast_per_run_second = t_fast / run_seconds
    rk45_per_run_second = t_rk45 / duration
    extra = {}
    if contact:
        quick = duration < 0.5
        extra = contact_benchmark(ref_duration=0.002 if quick else 0.01,
                                  batch=4 if quick else 16,
                                  batch_duration=0.25 if quick else 1.0, seed=seed)
    return {
        **extra,
        "duration_s": duration, "fs_hz": fast.fs, "batch_runs": batch,
        "batch_duration_s": batch_duration,
        "fast_rel_error": dynamic_rel_error(fast.mesh_force, ref.mesh_force),
        "rk45_rel_error": dynamic_rel_error(rk45.mesh_force, ref.mesh_force),
        "reference": "solve_ivp DOP853 rtol 1e-9",
        "reference_wall_s": t_ref, "reference_nfev": nfev_ref,
        "rk45_wall_s_per_run_second": rk45_per_run_second, "rk45_nfev": nfev_rk45,
        "fast_wall_s_per_run_second": fast_per_run_second,
        "fast_batch_wall_s": t_fast,
        "speedup_vs_rk45": rk45_per_run_second / fast_per_run_second,
        "speedup_vs_rk45_force_channels": rk45_per_run_second / (t_forces / run_seconds),
        "run_seconds_per_wall_second": run_seconds / t_forces,
        "force_channels": list(FORCE_GROUPS),
        "run_seconds_per_wall_second_all_channels": run_seconds / t_fast,
        "goals": {"fast_rel_error_max": 0.005, "speedup_vs_rk45_min": 1000,
                  "run_seconds_per_wall_second_min": 100, "contact_error_max": 0.01,
                  "contact_speedup_min": 1000, "contact_run_s_per_s_min": 25},
    }


def format_bench(b: dict) -> str:
    """Plain-text summary of :func:`solver_benchmark`."""
    g = b["goals"]
    ok = lambda c: "ok" if c else "MISSED"  # noqa: E731
    return "\n".join([
        f"rvfault bench: {b['duration_s']:g} s of the paper's reducer at {b['fs_hz']:.0f} Hz; "
        f"reference {b['reference']} ({b['reference_wall_s']:.1f} s wall, "
        f"{b['reference_nfev']} evaluations)",
        f"  dynamic mesh-force error vs reference: fast {b['fast_rel_error']:.2e}, "
        f"RK45 rtol 1e-6 {b['rk45_rel_error']:.2e} (relative rms)  "
        f"[goal fast <= {100 * g['fast_rel_error_max']:.1f} %: "
        f"{ok(b['fast_rel_error'] <= g['fast_rel_error_max'])}]",
        f"  wall time per simulated run-second: RK45 {b['rk45_wall_s_per_run_second']:.2f} s, "
        f"fast {1e3 * b['fast_wall_s_per_run_second']:.3f} ms "
        f"(batch of {b['batch_runs']} × {b['batch_duration_s']:g} s, every channel: angles, "
        f"velocities, accelerations, forces; {b['fast_batch_wall_s']:.2f} s)",
        f"  speed-up vs RK45: {b['speedup_vs_rk45']:.0f}× with every channel, "
        f"{b['speedup_vs_rk45_force_channels']:.0f}× with the force channels  "
        f"[goal >= {g['speedup_vs_rk45_min']}: {ok(b['speedup_vs_rk45'] >= g['speedup_vs_rk45_min'])}]",
        f"  throughput: {b['run_seconds_per_wall_second']:.0f} run-s per wall-s with the "
        f"force channels ({', '.join(b['force_channels'])}), "
        f"{b['run_seconds_per_wall_second_all_channels']:.0f} with every channel  "
        f"[goal >= {g['run_seconds_per_wall_second_min']}: "
        f"{ok(b['run_seconds_per_wall_second'] >= g['run_seconds_per_wall_second_min'])}]",
    ] + ([] if "contact_speedup" not in b else [
        f"  contact model (pin-resolved, Newmark {1e6 * b['contact_step_s']:.0f} µs): error vs "
        f"{b['contact_reference']} over {b['contact_reference_duration_s']:g} s "
        f"{b['contact_error']:.2e} [goal <= 1 %: {ok(b['contact_error'] <= g['contact_error_max'])}], "
        f"speed-up {b['contact_speedup']:.0f}× [goal >= 1000: "
        f"{ok(b['contact_speedup'] >= g['contact_speedup_min'])}], "
        f"{b['contact_run_s_per_s']:.1f} run-s per CPU-s on the force channels [goal >= 25: "
        f"{ok(b['contact_run_s_per_s'] >= g['contact_run_s_per_s_min'])}]",
    ]))
