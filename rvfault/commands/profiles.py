"""``rvfault profile-benchmark DIR``: the cross-profile benchmark of a profile dataset.

Builds the profile feature table (:func:`rvfault.features.angle_domain.profile_feature_table`:
windows per profile phase, time-domain and order-domain features) and runs
:func:`rvfault.learn.cross_profile.cross_profile_benchmark` for each seed: accuracy on held-out
units at the training profiles and at the others, time-domain against order-domain features,
both directions (constant speed -> duty cycles and back).
"""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("profile-benchmark",
                       help="cross-profile benchmark of a profile dataset (time vs order "
                            "features)")
    p.add_argument("dataset", metavar="DIR", help="profile dataset (e.g. from rvfault "
                   "generate robot_cycle)")
    p.add_argument("--constant", nargs="+", default=None, metavar="PROFILE",
                   help="the constant-speed profiles (default: those of one constant "
                        "segment speed)")
    p.add_argument("--window", type=float, default=None, metavar="S",
                   help="window length [s] (default 0.3)")
    p.add_argument("--channels", nargs="+", default=None, metavar="CH",
                   help="channels (default acc_housing_1 transmission_error motor_current)")
    p.add_argument("--seeds", nargs="+", type=int, default=[0], metavar="N",
                   help="seeds of the unit folds and forests (default 0); the mean is shown")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    import numpy as np

    from rvfault.commands._output import emit
    from rvfault.errors import ParameterError
    from rvfault.features import angle_domain as ad
    from rvfault.learn.cross_profile import cross_profile_benchmark, format_table
    from rvfault.learn.splits import row_profiles

    from rvfault._checks import positive
    from rvfault.datasets.integrity import _planned
    from rvfault.datasets.reader import read_manifest

    positive("--window", args.window, allow_none=True,
             fix="give a window length in seconds, e.g. --window 0.3")
    bad = [s for s in args.seeds if not 0 <= s < 2 ** 32]
    if bad:
        raise ParameterError("--seeds", f"must be whole numbers in [0, 2^32), got {bad[0]}",
                             "pass e.g. --seeds 0 1 2")
    if len(set(args.seeds)) != len(args.seeds):
        raise ParameterError("--seeds", f"names a seed twice: {args.seeds}",
                             "name each seed once, e.g. --seeds 0 1 2")
    plan = _planned(read_manifest(args.dataset))
    if args.window is not None and plan is not None and args.window > plan.duration:
        raise ParameterError("--window", f"{args.window:g} s is longer than the records "
                             f"({plan.duration:g} s)", f"give at most {plan.duration:g} s, "
                             "e.g. --window 0.3")
    df = ad.profile_feature_table(
        args.dataset, channels=tuple(args.channels) if args.channels else ad.DEFAULT_CHANNELS,
        window_s=args.window or ad.DEFAULT_WINDOW_S)
    constant = args.constant
    if constant is None:
        constant = ad.constant_speed_profiles(read_manifest(args.dataset))
    known = set(row_profiles(df)) if len(df) else set()
    every = [m.name for m in plan.profiles] if plan is not None else sorted(known)
    lost = [name for name in every if name not in known]
    if lost and plan is not None:
        w = args.window or ad.DEFAULT_WINDOW_S
        longest = _longest_window(args.dataset, plan, lost)
        raise ParameterError("--window", f"no window of {w:g} s fits in a moving phase of "
                             f"profile(s) {', '.join(lost)}",
                             f"give --window {longest:.3g} or shorter (the longest that fits "
                             "a phase of each)" if longest > 0 else
                             "give profiles with a moving phase inside the record")
    if not constant or not set(constant) < known:
        raise ParameterError("--constant", f"{constant} must be some, not all, of the "
                             f"dataset's profiles {sorted(known)}",
                             "name the constant-speed profiles, e.g. --constant cruise")
    runs = [cross_profile_benchmark(df, constant=constant, seed=s) for s in args.seeds]
    mean = []
    for i, r in enumerate(runs[0]):
        m = {k: v for k, v in r.items()}
        for k in ("same", "cross", "drop"):
            vals = [rr[i][k] for rr in runs]
            m[k], m[f"{k}_sd"] = float(np.mean(vals)), float(np.std(vals))
        m["cross_by_phase"] = {ph: float(np.mean([rr[i]["cross_by_phase"].get(ph, np.nan)
                                                  for rr in runs]))
                               for ph in r["cross_by_phase"]}
        mean.append(m)
    phases = "\n".join(f"  {m['direction']}, {m['features']}: cross-profile accuracy by phase "
                       + ", ".join(f"{ph} {a:.3f}" for ph, a in m["cross_by_phase"].items())
                       for m in mean)
    payload = {"dataset": str(args.dataset), "constant": constant, "seeds": list(args.seeds),
               "windows": int(len(df)), "rows": mean}
    emit(args, payload, f"profile-benchmark: {len(df)} windows, constant-speed profiles "
                        f"{constant}, mean of seeds {list(args.seeds)}\n" + format_table(mean)
         + "\n" + phases)
    return 0


def _longest_window(dataset, plan, profiles) -> float:
    """The longest window [s] (rounded down to 3 digits) that fits a moving phase of at least
    one run of each of ``profiles`` (what :func:`profile_windows` needs for one window)."""
    import math

    from rvfault.datasets.reader import read_runs
    from rvfault.features.angle_domain import profile_windows

    runs = read_runs(dataset, verify_checksums=False)[0]      # verified by the feature table
    motions = {m.name: m for m in plan.profiles}
    fs, n = plan.fs, int(round(plan.duration * plan.fs))
    best = {}
    for name, t0 in zip(runs["profile"], runs["profile_time_s"]):
        if name not in profiles:
            continue
        lo, hi = 1, n                       # profile_windows is monotonic in the window length
        while lo < hi:
            mid = (lo + hi + 1) // 2
            lo, hi = (mid, hi) if profile_windows(motions[name], float(t0), fs, n, mid) \
                else (lo, mid - 1)
        ok = bool(profile_windows(motions[name], float(t0), fs, n, lo))
        best[name] = max(best.get(name, 0), lo if ok else 0)
    w = min(best.get(p, 0) for p in profiles) / fs
    return math.floor(w * 1000) / 1000 if w >= 1e-3 else w
