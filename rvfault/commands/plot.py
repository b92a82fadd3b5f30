"""``rvfault plot DIR``: one run's record or spectrum, or two classes compared, as a PNG.

``--run N --kind time|spectrum|order|envelope`` draws run N's channel: the record (keyphase
pulses marked when the dataset has ``keyphase_input``), its amplitude spectrum (Hann, the whole
record), its order spectrum per output revolution, or its envelope spectrum; the spectral kinds
mark the reducer's named characteristic bands at the run's speed
(:func:`rvfault.signal.bands.characteristic_bands`, record-length resolution). The order
spectrum is computed order tracking, on the output encoder angle when the dataset records
``output_angle`` (:func:`rvfault.signal.order_tracking.resample_to_angle`, the longest stretch
turning one way), else on the ``keyphase_input`` pulses
(:func:`rvfault.signal.spectra.order_spectrum`, input orders times the ratio), else the
spectrum on the axis ``f / f_H`` of the run's nominal speed. ``--compare C1 C2``
draws the mean stored spectra (the spectra table) of two classes at one speed and their
difference in dB. Needs matplotlib (the ``plot`` extra).
"""

from __future__ import annotations

KINDS = ("time", "spectrum", "order", "envelope")
#: Band families marked by each spectral kind (bearings would crowd the labels); sidebands are
#: those of the crank rotation f_cr, the modulation a record of a second or more resolves.
FAMILIES = {"spectrum": ("mesh", "sideband", "fault"), "order": ("mesh", "sideband", "fault"),
            "envelope": ("error", "fault"), "compare": ("mesh", "sideband", "fault")}
SIDEBAND_MODULATORS = ("crank",)
#: The fault bands (``Band.source``) at the characteristic frequency of each class: the pin
#: pass rate of a pin-hole error (z_g f_H, its line family), the lobe rate of a cycloid pitch
#: error, and the band of each local class
#: (:data:`rvfault.dynamics.defects.local_faults.BANDS`); the large-period classes (runouts,
#: carrier holes) modulate at f_H, which no record resolves.
CLASS_BANDS = {"pin_hole": ("pin_fault",), "cycloid_pitch": ("cycloid_lobe_fault",),
               "cycloid_runout": (), "carrier_hole": (), "bearing_runout": (), "healthy": ()}
#: Folder of a dataset that holds the plots written without --out (never read as data).
PLOTS_DIR = "plots"


def register(sub) -> None:
    p = sub.add_parser("plot", help="a PNG of one run (time, spectrum, order, envelope) with "
                       "the characteristic bands, or of two classes' mean spectra")
    p.add_argument("dataset", metavar="DIR", help="dataset directory (from rvfault generate)")
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--run", type=int, metavar="N", help="run_id of the run to draw")
    what.add_argument("--compare", nargs=2, metavar=("CLASS1", "CLASS2"),
                      help="mean spectra of two classes and their difference")
    p.add_argument("--channel", default=None, metavar="C",
                   help="channel (default acc_housing_1, else the first analog channel)")
    p.add_argument("--kind", choices=KINDS, default="spectrum",
                   help="what to draw of the run (default spectrum)")
    p.add_argument("--speed", type=float, default=None, metavar="RPM",
                   help="--compare: the input speed whose runs are averaged (default the "
                        "lowest both classes have)")
    p.add_argument("--profile", default=None, metavar="NAME",
                   help="--compare on a profile dataset: the operating profile whose runs are "
                        "averaged (default the first constant-speed profile both classes "
                        "have)")
    p.add_argument("--fmax", type=float, default=None, metavar="HZ",
                   help="upper end of the frequency axis [Hz] (order: [orders])")
    p.add_argument("--out", default=None, metavar="FILE",
                   help="PNG to write (default DIR/plots/<name>_run<N>_<channel>_<kind>.png "
                        "or DIR/plots/<name>_<CLASS1>_vs_<CLASS2>_<channel>.png)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing --out file (default: refuse it)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _matplotlib():
    from rvfault.errors import ParameterError

    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise ParameterError("rvfault plot", "needs matplotlib, which is not installed",
                             "pip install 'rvfault[plot]'") from None


def _channel(args, manifest) -> str:
    from rvfault.errors import ParameterError
    from rvfault.rig.sensors import ANALOG

    chans = manifest["channels"]
    if args.channel is None:
        analog = [c for c in chans if c in ANALOG]
        return "acc_housing_1" if "acc_housing_1" in chans else (analog or chans)[0]
    if args.channel not in chans:
        raise ParameterError("--channel", f"{args.channel!r} is not a channel of the dataset",
                             f"choose from {', '.join(chans)}")
    return args.channel


def _bands(manifest, speed_rpm, fs, n, families):
    from rvfault.features.table import dataset_reducer
    from rvfault.signal.bands import characteristic_bands
    from rvfault.units import rpm_to_rad_s

    _, design = dataset_reducer(manifest)
    return design, characteristic_bands(design.geometry, rpm_to_rad_s(speed_rpm), fs=fs, n=n,
                                        fmax=fs / 2, families=families,
                                        modulators=SIDEBAND_MODULATORS)


def _class_sources(label: str) -> tuple:
    """The fault band sources of a label (a combined label: those of each of its classes)."""
    from rvfault.dynamics.defects.local_faults import BANDS

    out = []
    for c in str(label).split("+"):
        out += list(CLASS_BANDS.get(c, (BANDS[c],) if c in BANDS else ()))
    return tuple(dict.fromkeys(out))


def _for_classes(bands, labels):
    """Bands of the mesh and sideband families, and the fault/bearing bands of ``labels``
    only (another class's bands would suggest lines that are not there)."""
    own = {src for lab in labels for src in _class_sources(lab)}
    return [b for b in bands if b.family not in ("fault", "bearing") or b.source in own], own


def _default_out(args, name: str):
    from pathlib import Path

    return Path(args.dataset) / PLOTS_DIR / name


def _default_fmax(bands, fs):
    return min(fs / 2, 1.05 * max((b.high_hz for b in bands), default=fs / 2))


def run(args) -> int:
    from rvfault.commands._output import emit
    from rvfault.errors import ParameterError

    _matplotlib()
    if args.fmax is not None and not args.fmax > 0:
        raise ParameterError("--fmax", f"must be > 0, got {args.fmax:g}", "pass e.g. --fmax 1200")
    if args.profile is not None and not args.compare:
        raise ParameterError("--profile", "applies to --compare only (--run draws one run, of "
                             "its own profile)", "leave --profile out, or use --compare C1 C2")
    info = _compare(args) if args.compare else _one_run(args)
    emit(args, info, f"plot: {info['title']} -> {info['path']} ({info['bytes'] / 1e3:.0f} kB)")
    return 0


def _save(fig, out, overwrite=False):
    """Write the PNG atomically; an existing file is refused unless ``--overwrite``."""
    from pathlib import Path

    from rvfault import _checks, _io

    path = _checks.refuse_unless_overwrite(Path(out), overwrite, kind="file")
    _checks.check_destination(path)
    _io.write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=100, format="png"))
    return str(path), path.stat().st_size


def _verified(dataset, table: str, batches=None) -> None:
    """Verify the checksums of the runs shards and of the ``table`` shards (of ``batches``,
    default all) that a plot reads: it never draws a flipped bit."""
    from rvfault.datasets.integrity import verify
    from rvfault.datasets.reader import read_manifest
    from rvfault.datasets.schema import shard_path

    manifest = read_manifest(dataset)
    want = None if batches is None else {shard_path(table, b) for b in batches}
    paths = [s["path"] for s in manifest["shards"]["runs"]]
    paths += [s["path"] for s in manifest["shards"][table] if want is None or s["path"] in want]
    verify(dataset, manifest, paths=paths)


def _one_run(args) -> dict:
    import numpy as np

    import rvfault
    from rvfault import plots
    from rvfault.datasets.integrity import check_manifest
    from rvfault.datasets.reader import read_runs
    from rvfault.errors import ParameterError

    _verified(args.dataset, "runs")
    runs, manifest = read_runs(args.dataset, verify_checksums=False)
    if args.run not in set(runs["run_id"].tolist()):
        raise ParameterError("--run", f"run {args.run} is not in the dataset (run_id "
                             f"{runs['run_id'].min()}..{runs['run_id'].max()})",
                             "pass a run_id of the runs table (rvfault describe DIR)")
    _verified(args.dataset, "signals", {check_manifest(args.dataset).batch_of_run[args.run]})
    ch = _channel(args, manifest)
    kp = "keyphase_input" if "keyphase_input" in manifest["channels"] else None
    enc = ("output_angle" if args.kind == "order" and "output_angle" in manifest["channels"]
           else None)
    chans = [ch] + [c for c in (kp, enc) if c and c != ch]
    d = rvfault.load(args.dataset, channels=chans, run_ids=[args.run], dtype=np.float64,
                     verify_checksums=False)
    r = d.runs.iloc[0]
    x, fs, n = d.signals[0, 0], d.fs, d.signals.shape[-1]
    speed = float(r["speed_rpm"])
    unit = d.units[0]
    prof = _profile_of(manifest, r)
    condition = (f"profile {prof['profile']} ({_profile_text(prof)})" if prof else
                 f"{speed:g} rpm, {100 * r['load_fraction']:g} % load")
    title = (f"{manifest['name']} run {args.run}: {r['label']} (severity {r['severity']:g}), "
             f"unit {r['unit_id']}, {condition}, {ch}")
    # a speed that changes within the record sweeps every line: bands in Hz would mark one
    # instant's frequencies (the orders are speed-free)
    sweeps = prof is not None and not prof["constant_speed"]
    pulses = np.array([])
    if kp:
        from rvfault.rig.sensors import pulse_times

        pulses = pulse_times(d.signals[0, chans.index(kp)], fs)
    n_bands, how = 0, None
    if args.kind == "time":
        fig = plots.plot_signal(d.t, x, title=title, ylabel=f"{ch} [{unit}]", marks=pulses,
                                mark_label="keyphase_input pulse")
    else:
        from rvfault.signal.bands import Band
        from rvfault.signal.spectra import amplitude_spectrum, envelope_spectrum, order_spectrum

        design, bands = _bands(manifest, speed, fs, n, FAMILIES[args.kind])
        bands, own = _for_classes(bands, [r["label"]])
        if sweeps and args.kind != "order":
            bands = []
            title += "\n(the speed varies: no characteristic bands in Hz; --kind order)"
        if args.kind == "spectrum":
            f, A = amplitude_spectrum(x, fs)
            fmax = args.fmax or _default_fmax([b for b in bands if b.family == "mesh"], fs)
            fig = plots.plot_spectrum_bands(f, A, bands, title=title, fmax=fmax, own=own,
                                            ylabel=f"amplitude [{unit}]")
        elif args.kind == "envelope":
            f, A = envelope_spectrum(x, fs)
            fmax = args.fmax or _default_fmax(bands, fs)
            fig = plots.plot_spectrum_bands(f, A, bands, title=title + " (envelope)",
                                            fmax=fmax, own=own,
                                            ylabel=f"envelope amplitude [{unit}]")
        else:
            ratio = design.geometry.ratio
            f_out = float(r["input_speed_rad_s"]) / (2 * np.pi) / ratio
            tracked = _encoder_orders(x, d.signals[0, chans.index(enc)], fs) if enc else None
            if tracked is not None:
                f, A = tracked
                how = "order tracking on the output_angle encoder"
            elif len(pulses) >= 3:
                o_in, A = order_spectrum(x, fs, pulses)
                f, how = o_in * ratio, "order tracking on keyphase_input"
            else:
                f, A = amplitude_spectrum(x, fs)
                f, how = f / f_out, "f / f_H at the run's constant speed"
            bands = [Band(b.name, b.centre_hz / f_out, b.half_width_hz / f_out, b.family,
                          b.source, b.harmonic, b.modulator, b.order) for b in bands]
            fmax = args.fmax or _default_fmax([b for b in bands if b.family == "mesh"],
                                              np.inf)
            fig = plots.plot_spectrum_bands(f, A, bands, title=f"{title}\n({how})", fmax=fmax,
                                            xlabel="order [cycles per output revolution]",
                                            ylabel=f"amplitude [{unit}]", own=own)
        n_bands = len(bands)
    out = args.out or _default_out(args, f"{manifest['name']}_run{args.run}_{ch}_{args.kind}.png")
    path, size = _save(fig, out, args.overwrite)
    return {"path": path, "bytes": size, "kind": args.kind, "run_id": args.run, "channel": ch,
            "label": str(r["label"]), "speed_rpm": speed, "bands": n_bands,
            "keyphase_pulses": int(len(pulses)), "order_method": how, "title": title,
            "profile": prof["profile"] if prof else None}


def _profile_of(manifest, row):
    """The card's facts of the run's operating profile (None at constant speed)."""
    if "profile" not in row.index:
        return None
    from rvfault.datasets.hub import _profile_facts

    facts = _profile_facts(manifest) or {"profiles": []}
    for q in facts["profiles"]:
        if q["profile"] == str(row["profile"]):
            return q
    return {"profile": str(row["profile"]), "constant_speed": False, "input_rpm_min": 0.0,
            "input_rpm_max": float(row["speed_rpm"]), "reversals": 0,
            "peak_joint_torque_Nm": float("nan"), "rated_output_torque_Nm": float("nan")}


def _profile_text(q) -> str:
    """A profile as a title states it: its speeds, reversals and peak joint torque."""
    import math

    speed = (f"constant {q['input_rpm_max']:.4g} rpm" if q["constant_speed"] else
             f"{q['input_rpm_min']:.4g}–{q['input_rpm_max']:.4g} rpm"
             + (f", {q['reversals']} reversal{'s' if q['reversals'] != 1 else ''}"
                if q["reversals"] else ""))
    tq = q["peak_joint_torque_Nm"]
    if not math.isfinite(tq):
        return speed
    return (f"{speed}, joint torque up to {tq:.3g} N·m = "
            f"{100 * tq / q['rated_output_torque_Nm']:.0f} % rated")


def _encoder_orders(x, angle, fs):
    """Order spectrum per output revolution of ``x`` resampled on the encoder angle, over the
    longest stretch of the record that turns one way; None when the shaft hardly turns."""
    import numpy as np

    from rvfault.errors import ParameterError
    from rvfault.signal.order_tracking import (direction_segments, order_spectrum,
                                               resample_to_angle, unwrap_angle)

    a = unwrap_angle(angle)
    speed = float(np.mean(np.abs(np.diff(a)))) * fs               # mean |speed| [rad/s]
    segs = direction_segments(a, fs, min_speed=0.05 * speed) if speed > 0 else []
    if not segs:
        return None
    s0, s1, _ = max(segs, key=lambda s: s[1] - s[0])
    # as many samples per revolution as the time samples give at the stretch's mean speed, a
    # power of 2 (at most 2^20: a stretch creeping at 1e-5 rev/s is not worth 1e9 samples)
    seg_speed = abs(a[s1 - 1] - a[s0]) * fs / (s1 - s0)
    spr = int(2 ** np.clip(np.floor(np.log2(2 * np.pi * fs / seg_speed)), 2, 20))
    try:
        _, y = resample_to_angle(x[s0:s1], a[s0:s1], samples_per_rev=spr)
    except ParameterError:                                        # under two target samples
        return None
    return order_spectrum(y, spr)


def _compare_profile(args, manifest, by_id, c1, c2) -> dict:
    """The profile whose runs ``--compare`` averages on a profile dataset (issue 23: all
    profiles were averaged together under the peak speed)."""
    from rvfault.datasets.hub import _profile_facts
    from rvfault.errors import ParameterError

    if args.speed is not None:
        raise ParameterError("--speed", "a profile dataset's runs have no single speed",
                             "choose the runs by --profile NAME instead")
    order = [q["profile"] for q in (_profile_facts(manifest) or {"profiles": []})["profiles"]]
    facts = {q["profile"]: q for q in (_profile_facts(manifest) or {"profiles": []})["profiles"]}
    both = [p for p in (order or sorted(set(by_id["profile"])))
            if {c1, c2} <= set(by_id.loc[by_id["profile"] == p, "label"])]
    if args.profile is not None:
        if args.profile not in both:
            raise ParameterError("--profile", f"{c1} and {c2} are not both recorded in profile "
                                 f"{args.profile!r}", f"choose one of {', '.join(both)}"
                                 if both else "the two classes share no profile")
        name = args.profile
    elif both:
        steady = [p for p in both if facts.get(p, {}).get("constant_speed")]
        name = (steady or both)[0]
    else:
        raise ParameterError("--compare", f"{c1} and {c2} share no operating profile",
                             "choose two classes recorded in one profile")
    return facts.get(name) or {"profile": name, "constant_speed": False, "input_rpm_min": 0.0,
                               "input_rpm_max": float(by_id.loc[by_id["profile"] == name,
                                                                "speed_rpm"].max()),
                               "reversals": 0, "peak_joint_torque_Nm": float("nan"),
                               "rated_output_torque_Nm": float("nan")}


def _compare(args) -> dict:
    import numpy as np

    from rvfault import plots
    from rvfault.datasets.reader import read_runs, read_spectra
    from rvfault.errors import ParameterError

    _verified(args.dataset, "spectra")
    runs, manifest = read_runs(args.dataset, verify_checksums=False)
    c1, c2 = args.compare
    labels = sorted(set(runs["label"]))
    for c in (c1, c2):
        if c not in labels:
            raise ParameterError("--compare", f"{c!r} is not a class of the dataset",
                                 f"choose two of {', '.join(labels)}")
    if c1 == c2:
        raise ParameterError("--compare", f"names {c1!r} twice", "name two different classes")
    ch = _channel(args, manifest)
    f, A, ids = read_spectra(args.dataset, ch, verify_checksums=False)   # verified above
    by_id = runs.set_index("run_id").loc[ids]
    prof = None
    if "profile" in by_id.columns:
        prof = _compare_profile(args, manifest, by_id, c1, c2)
        speed = float(prof["input_rpm_max"])
        sel = [(by_id["label"].to_numpy() == c) & (by_id["profile"].to_numpy() == prof["profile"])
               for c in (c1, c2)]
    else:
        if args.profile is not None:
            raise ParameterError("--profile", "applies to profile datasets only (this one runs "
                                 "at constant speeds)", "leave --profile out; choose a speed "
                                 "with --speed")
        common = sorted(set(by_id.loc[by_id["label"] == c1, "speed_rpm"])
                        & set(by_id.loc[by_id["label"] == c2, "speed_rpm"]))
        speed = args.speed if args.speed is not None else (common[0] if common else None)
        if speed not in common:
            raise ParameterError("--speed", f"{c1} and {c2} are not both recorded at {speed} "
                                 "rpm", f"choose one of {common} rpm" if common else
                                 "the two classes share no speed")
        sel = [(by_id["label"].to_numpy() == c) & (by_id["speed_rpm"].to_numpy() == speed)
               for c in (c1, c2)]
    m1, m2 = A[sel[0]].mean(axis=0), A[sel[1]].mean(axis=0)
    unit_ids = by_id["unit_id"].to_numpy()
    per_unit = [np.array([A[s & (unit_ids == u)].mean(axis=0) for u in np.unique(unit_ids[s])])
                for s in sel]
    fs = float(manifest["fs_hz"])
    n = int(round(float(runs["duration_s"].iloc[0]) * fs))
    _, bands = _bands(manifest, speed, fs, n, FAMILIES["compare"])
    bands, own = _for_classes([b for b in bands if b.high_hz <= f[-1]], (c1, c2))
    fmax = args.fmax or _default_fmax([b for b in bands if b.family == "mesh"], f[-1])
    where = f"at {speed:g} rpm"
    if prof is not None:
        where = f"in profile {prof['profile']} ({_profile_text(prof)})"
        if not prof["constant_speed"]:
            bands = []                        # the lines sweep: no band holds them
            where += "; the speed varies: no characteristic bands"
    title = (f"{manifest['name']}: mean spectra of {c1} ({int(sel[0].sum())} runs) and {c2} "
             f"({int(sel[1].sum())} runs) {where}, {ch}")
    from rvfault.rig.sensors import CHANNEL_UNITS

    unit = CHANNEL_UNITS.get(ch, "")
    # the difference averaged over about 1 % of the axis (at least 3 lines): the line-to-line
    # scatter of a few runs' spectra would hide its trend; the units' spread is drawn too
    smooth = max(3, int(0.01 * fmax / (f[1] - f[0])) | 1) if len(f) > 1 else 1
    fig = plots.plot_class_difference(f, m1, m2, (c1, c2), bands, fmax=fmax, title=title,
                                      ylabel=f"amplitude [dB re 1 {unit}]" if unit else
                                      "amplitude [dB]", units1=per_unit[0],
                                      units2=per_unit[1], smooth_bins=smooth, own=own)
    out = args.out or _default_out(args, f"{manifest['name']}_{c1}_vs_{c2}_{ch}.png")
    path, size = _save(fig, out, args.overwrite)
    return {"path": path, "bytes": size, "kind": "compare", "classes": [c1, c2],
            "runs": [int(sel[0].sum()), int(sel[1].sum())], "channel": ch,
            "speed_rpm": float(speed), "bands": len(bands), "title": title,
            "profile": prof["profile"] if prof else None, "smoothed_lines": smooth,
            "units": [len(per_unit[0]), len(per_unit[1])],
            "max_abs_difference_db": float(np.max(np.abs(20 * np.log10(
                np.maximum(m2, 1e-30) / np.maximum(m1, 1e-30))[f <= fmax])))}
