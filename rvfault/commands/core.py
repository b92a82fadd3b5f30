"""Core commands: ``frequencies``, ``modes``, ``validate`` and ``bench``."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser("frequencies", help="characteristic frequencies of the paper's reducer")
    p.add_argument("--speed", type=float, default=None, metavar="RPM",
                   help="input speed [rpm], 0 < RPM <= 10000 (default: the paper's 1515 rpm)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=frequencies)

    p = sub.add_parser("modes", help="natural frequencies of the mean system")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=modes)

    p = sub.add_parser("validate", help="the model side by side with the reference paper")
    p.add_argument("--duration", type=float, default=None, metavar="S",
                   help="analysed window [s] (default: one output revolution)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", default=None, metavar="FILE",
                   help="also draw the hysteresis curve (rv81, friction) as PNG (extra plot)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing --plot file (default: refuse it)")
    p.set_defaults(func=validate)

    p = sub.add_parser("bench", help="fast solver vs scipy RK45: speed-up, error, throughput")
    p.add_argument("--duration", type=float, default=1.0, metavar="S",
                   help="simulated time of the accuracy comparison [s] (default 1)")
    p.add_argument("--batch", type=int, default=64, help="runs in the throughput batch")
    p.add_argument("--quick", action="store_true",
                   help="0.02 s comparison and a 16-run batch (a smoke test, not the benchmark)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=bench)


def _positive(name, value):
    from rvfault._checks import positive

    positive(name, value, allow_none=True)


def frequencies(args: argparse.Namespace) -> int:
    from rvfault import units
    from rvfault.commands._output import emit
    from rvfault.dynamics.parts.kinematics import MAX_INPUT_SPEED_RPM, kinematics
    from rvfault.dynamics.parts.parameters import PAPER_SPEED_RPM, reducer_example
    from rvfault.errors import ParameterError

    _positive("--speed", args.speed)
    if args.speed is not None and args.speed > MAX_INPUT_SPEED_RPM:
        raise ParameterError("--speed", f"{args.speed:g} rpm is above the "
                             f"{MAX_INPUT_SPEED_RPM:,.0f} rpm the model covers",
                             f"give an input speed in (0, {MAX_INPUT_SPEED_RPM:.0f}] rpm")
    rpm = args.speed if args.speed is not None else PAPER_SPEED_RPM
    k = kinematics(reducer_example().geometry, units.rpm_to_rad_s(rpm))
    f = k.frequencies()
    payload = {"speed_rpm": rpm, **f}
    width = max(map(len, f))
    text = "\n".join([f"characteristic frequencies at {rpm:g} rpm (ratio {k.ratio:g}):"]
                     + [f"  {name:{width}s} {value:12.4f}" for name, value in f.items()
                        if name != "ratio"])
    emit(args, payload, text)
    return 0


def modes(args: argparse.Namespace) -> int:
    from rvfault.commands._output import emit
    from rvfault.dynamics.assembly.matrices import system_matrices
    from rvfault.dynamics.parts.parameters import paper_operating_point, reducer_example
    from rvfault.dynamics.linear.stability import floquet_multipliers, modal_analysis

    m = system_matrices(reducer_example(), paper_operating_point())
    md = modal_analysis(m)
    fl = floquet_multipliers(m)
    payload = {"natural_frequencies_hz": md.natural_frequencies_hz.tolist(),
               "damped_frequencies_hz": md.damped_frequencies_hz.tolist(),
               "damping_ratios": md.damping_ratios.tolist(),
               "dominant_dofs": [md.dominant_dofs(i) for i in range(len(md.dof_names))],
               "floquet_max_abs": fl.max_abs}
    lines = ["natural frequencies of the mean system (paper's reducer):",
             f"  {'#':>2s} {'f [Hz]':>10s} {'zeta':>6s}  dominant DOFs (kinetic energy)"]
    for i, f in enumerate(md.natural_frequencies_hz):
        lines.append(f"  {i + 1:2d} {f:10.1f} {md.damping_ratios[i]:6.3f}  "
                     + ", ".join(md.dominant_dofs(i)))
    lines.append(f"Floquet max |mu| over one mesh period: {fl.max_abs:.4f} "
                 f"({'stable' if fl.stable else 'UNSTABLE'})")
    emit(args, payload, "\n".join(lines))
    return 0


def validate(args: argparse.Namespace) -> int:
    from rvfault.commands._output import emit
    from rvfault.dynamics.checks.validation import (contact_checks, format_contact_checks,
                                             format_report, validation_report)

    _positive("--duration", args.duration)
    if args.plot is not None:           # refuse a bad destination before minutes of checks
        from pathlib import Path

        from rvfault import _checks
        from rvfault._optional import require

        require("matplotlib", "plot")
        _checks.check_destination(_checks.refuse_unless_overwrite(
            Path(args.plot), args.overwrite, what="--plot", kind="file"), what="--plot")
    rep = validation_report(duration=args.duration)
    # the contact model's own checks (rv81 preset): rigidity_nm_per_arcmin, lost_motion_arcmin,
    # loaded_pins_mean, healthy_te_rms_arcsec (+ without its order-1 line), each with its range
    checks = contact_checks()
    rep.update({k: v for k, v in checks.items() if k != "settings"})
    rep["contact_checks_settings"] = checks["settings"]
    emit(args, rep, format_report(rep) + "\n\n" + format_contact_checks(checks))
    if args.plot is not None and "hysteresis_curve" in checks:
        from rvfault.commands.plot import _save
        from rvfault.plots import plot_hysteresis

        import numpy as np

        curve = {k: (np.asarray(v) if isinstance(v, list) else v)
                 for k, v in checks["hysteresis_curve"].items() if k != "figures"}
        figs = checks["hysteresis_curve"]["figures"]     # the figures the checks read off it
        fig = plot_hysteresis(curve, figs, title=f"{checks['settings']['reducer']}: "
                              "hysteresis curve (input held, ±rated)")
        path, size = _save(fig, args.plot, args.overwrite)
        import sys

        print(f"validate: hysteresis curve in {path} ({size:,} bytes)", file=sys.stderr)
    return 0


def bench(args: argparse.Namespace) -> int:
    from rvfault.dynamics.checks.timing import format_bench, solver_benchmark
    from rvfault.commands._output import emit
    from rvfault.errors import ParameterError

    _positive("--duration", args.duration)
    if args.batch < 1:
        raise ParameterError("--batch", f"must be >= 1, got {args.batch}", "pass e.g. --batch 64")
    if args.quick:
        b = solver_benchmark(duration=0.02, batch=16, batch_duration=0.5)
    else:
        b = solver_benchmark(duration=args.duration, batch=args.batch)
    emit(args, b, format_bench(b))
    return 0
