"""Features of profile runs (issue 12): windows inside profile segments, time and order domain.

A profile run has no single speed, so the windows of :mod:`rvfault.features.table` (a length
in seconds or in revolutions at *the* speed) and its bands in Hz do not apply. Here:

* **Windows per segment.** Each run's profile (the scenario in the manifest, the run's
  ``profile`` and ``profile_time_s`` columns) is cut into its phases
  (:func:`rvfault.dynamics.drive.profiles.segment_table`: cruise, accelerate, decelerate, oscillate;
  dwells are skipped: nothing turns). Windows of a fixed length lie wholly inside one phase;
  the table's ``condition`` column records ``<profile>/<phase>`` and ``window`` counts the
  windows of the run in time order.
* **Time-domain features**: the condition indicators (``ci``) and log-binned spectrum
  (``spec``) of :mod:`rvfault.features.transformers`, as for constant speed.
* **Order-domain features** (set ``ord``): every channel is resampled to the *output* angle
  measured by the output encoder (``output_angle``, unwrapped; not the nominal profile) with
  :func:`rvfault.signal.order_tracking.resample_to_angle` (anti-aliasing in the order domain)
  at :func:`samples_per_output_rev` samples per revolution. The characteristic lines are
  bands in *orders* of the output (one definition for every speed): the crank order
  ``o_c = f_crank,rel / f_H`` (40 on rv81) and its 2nd harmonic, the cycloid and sun-planet
  mesh orders (``z_p z_g`` and ``z_1 (i − 1)``) and their first harmonics, each mesh's ±1
  crank-order sidebands; the amplitude is that of the Hann-window order-spectrum peak within
  ±1.5 order bins, from the power of its main lobe (±2 bins over the window's ENBW of 1.5
  bins: no scalloping loss, which reaches 15 % half-way between bins). Synchronous
  averaging: a window covers a fraction of an output revolution (a pick-and-place move
  rarely turns a whole one), so the *fallback* is the
  average over the crank revolution (1/o_c of an output revolution, covered many times):
  ``tsa_rms``, ``tsa_kurtosis``, ``tsa_peak_to_peak`` and ``residual_ratio`` (rms of the
  window minus the repeated average over the window's rms). Where the coverage allows (a
  window of at least ``MIN_OUTPUT_REVS`` = 2 output revolutions, e.g. a constant-speed cruise
  or an oscillating joint's long record) the synchronous average over the *output*
  revolution, the one that keeps every pin and lobe pattern: ``tsa_output_rms``,
  ``tsa_output_kurtosis``, ``tsa_output_residual_ratio`` (NaN in shorter windows). A window
  covering less than one crank revolution gets NaN crank-TSA features, less than half of one
  NaN order features.

Examples
--------
>>> from rvfault.dynamics.presets import get_preset
>>> g = get_preset("rv81").design.geometry
>>> characteristic_orders(g)["cycloid_mesh_h1"], samples_per_output_rev(g)
(1560.0, 8000)
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import DatasetError, ParameterError

__all__ = ["characteristic_orders", "samples_per_output_rev", "order_features",
           "order_feature_names", "profile_windows", "profile_feature_table", "ENCODER_CHANNEL",
           "DEFAULT_WINDOW_S", "DEFAULT_CHANNELS", "figure_profile_run",
           "constant_speed_profiles"]

#: The channel whose angle drives the order tracking.
ENCODER_CHANNEL = "output_angle"
#: Window length of :func:`profile_feature_table` [s].
DEFAULT_WINDOW_S = 0.3
#: Channels of :func:`profile_feature_table` by default.
DEFAULT_CHANNELS = ("acc_housing_1", "transmission_error", "motor_current")
_TSA = ("tsa_rms", "tsa_kurtosis", "tsa_peak_to_peak", "residual_ratio", "order_rms")
#: Synchronous average over the output revolution, where a window covers at least
#: :data:`MIN_OUTPUT_REVS` of them (NaN otherwise).
_TSA_OUT = ("tsa_output_rms", "tsa_output_kurtosis", "tsa_output_residual_ratio")
#: Output revolutions a window must cover for the output-revolution average.
MIN_OUTPUT_REVS = 2


def _crank_order(geometry) -> int:
    from ..dynamics.parts.kinematics import kinematics

    k = kinematics(geometry, 1.0)
    return int(round(k.crank_relative_hz / k.output_hz))


def samples_per_output_rev(geometry, per_crank_rev: int = 200) -> int:
    """Angular rate of the order tracking [samples/output rev]: a whole number of samples per
    crank revolution (the TSA fallback), ``per_crank_rev`` × the crank order."""
    return per_crank_rev * _crank_order(geometry)


def characteristic_orders(geometry) -> dict:
    """The lines of the reducer in orders of the output shaft (module docstring)."""
    oc = float(_crank_order(geometry))
    z_cyc = float(geometry.n_pins * geometry.cycloid_teeth)
    z_sun = float(round(geometry.sun_teeth * (geometry.ratio - 1)))
    out = {"crank_o1": oc, "crank_o2": 2 * oc}
    for name, z in (("cycloid_mesh", z_cyc), ("sun_mesh", z_sun)):
        out[f"{name}_h1"] = z
        out[f"{name}_h2"] = 2 * z
        out[f"{name}_h1_sb_minus1"] = z - oc
        out[f"{name}_h1_sb_plus1"] = z + oc
    return out


def order_feature_names(geometry) -> tuple:
    """Names of the ``ord`` features of one channel, in column order."""
    return tuple(characteristic_orders(geometry)) + _TSA + _TSA_OUT


def order_features(x, angle, geometry, samples_per_rev: int | None = None) -> tuple:
    """Order-domain features of windows of one channel.

    Parameters
    ----------
    x : array (n_windows, n)
        Time windows of the channel.
    angle : array (n_windows, n)
        Unwrapped output encoder angle of the same samples [rad].
    geometry : Geometry
    samples_per_rev : int, optional
        Default :func:`samples_per_output_rev`.

    Returns
    -------
    values : array (n_windows, n_features)
    names : tuple of str
    """
    from ..signal.indicators import STATISTICAL
    from ..signal.order_tracking import angle_tsa, order_spectrum, resample_to_angle

    spr = samples_per_output_rev(geometry) if samples_per_rev is None else int(samples_per_rev)
    oc = _crank_order(geometry)
    per_crank = spr // oc
    if per_crank * oc != spr:
        raise ParameterError("samples_per_rev", f"{spr} is not a multiple of the crank order "
                             f"{oc}", f"use a multiple of {oc}")
    orders = characteristic_orders(geometry)
    names = order_feature_names(geometry)
    x = np.atleast_2d(np.asarray(x, dtype=float))
    angle = np.atleast_2d(np.asarray(angle, dtype=float))
    out = np.full((x.shape[0], len(names)), np.nan)
    kurt = STATISTICAL["kurtosis"]
    for w in range(x.shape[0]):
        span = abs(angle[w, -1] - angle[w, 0]) / (2 * np.pi)
        if span * oc < 0.5:                    # less than half a crank revolution
            continue
        _, y = resample_to_angle(x[w], angle[w], spr)
        y = y - y.mean()
        o, A = order_spectrum(y, spr, window="hann")
        d_o = o[1] - o[0]
        vals = []
        for name, z in orders.items():
            near = np.flatnonzero(np.abs(o - z) <= 1.5 * d_o)
            if not near.size:
                vals.append(np.nan)
                continue
            k = near[np.argmax(A[near])]
            lobe = A[max(k - 2, 0):k + 3]          # the Hann main lobe: ±2 bins
            vals.append(float(np.sqrt(np.sum(lobe ** 2) / 1.5)))     # ENBW of Hann: 1.5
        rms = float(np.sqrt(np.mean(y ** 2)))
        if y.size >= per_crank:
            avg, k = angle_tsa(y, per_crank)
            rest = y[:k * per_crank] - np.tile(avg, k)
            vals += [float(np.sqrt(np.mean(avg ** 2))), float(kurt(avg[None, :])[0]),
                     float(np.ptp(avg)),
                     float(np.sqrt(np.mean(rest ** 2))) / rms if rms else np.nan]
        else:
            vals += [np.nan] * 4
        vals.append(rms)
        if y.size >= MIN_OUTPUT_REVS * spr:        # where the coverage allows: the output
            avg, k = angle_tsa(y, spr)
            rest = y[:k * spr] - np.tile(avg, k)
            vals += [float(np.sqrt(np.mean(avg ** 2))), float(kurt(avg[None, :])[0]),
                     float(np.sqrt(np.mean(rest ** 2))) / rms if rms else np.nan]
        else:
            vals += [np.nan] * len(_TSA_OUT)
        out[w] = vals
    return out, names


def profile_windows(motion, profile_time_s: float, fs: float, n_samples: int,
                    window_n: int) -> list:
    """``(start sample, phase, segment, cycle)`` of each window of a record lying wholly inside
    one non-dwell phase of the profile (windows do not overlap; time order)."""
    from ..dynamics.drive.profiles import segment_table

    tab = segment_table(motion.profile)
    out = []
    for t0, t1, ph, seg, cyc in zip(tab["start"], tab["end"], tab["phase"], tab["segment"],
                                    tab["cycle"]):
        if ph == "dwell":
            continue
        s0 = int(math.ceil((t0 - profile_time_s) * fs - 1e-9))
        s1 = min(int(math.floor((t1 - profile_time_s) * fs + 1e-9)), n_samples)
        s = max(s0, 0)
        while s + window_n <= s1:
            out.append((s, ph, seg, cyc))
            s += window_n
    return out


def profile_feature_table(path, channels=DEFAULT_CHANNELS,
                          window_s: float = DEFAULT_WINDOW_S, sets=("ci", "spec", "ord")):
    """The feature table of a profile dataset (module docstring), as a pandas DataFrame in the
    layout of :mod:`rvfault.features.schema` (``condition`` = ``<profile>/<phase>``).

    Raises
    ------
    DatasetError
        Not a profile dataset, or no encoder channel.
    """
    import pandas as pd

    from ..datasets.reader import load, read_runs
    from ..datasets.scenario import parse_scenario
    from .schema import META_COLUMNS, format_feature
    from .table import dataset_reducer
    from .transformers import ConditionIndicators, SpectrumBins

    if "profile" not in read_runs(path, verify_checksums=False)[0].columns:   # before the signals
        raise DatasetError(str(path), "is not a profile dataset (no runs column 'profile')",
                           "use `rvfault features` for constant-speed datasets")
    ds = load(path, channels=list(channels) + [ENCODER_CHANNEL])
    runs = ds.runs
    sc = parse_scenario(ds.manifest["scenario_text"], str(path))
    motions = {m.name: m for m in sc.profiles}
    _, design = dataset_reducer(ds.manifest)
    geometry = design.geometry
    fs = float(runs["fs_hz"].iloc[0])
    n = ds.signals.shape[-1]
    L = int(round(window_s * fs))
    enc = ds.signals[:, len(channels)].astype(np.float64)
    frames = []
    for r in range(len(runs)):
        row = runs.iloc[r]
        m = motions[row["profile"]]
        wins = profile_windows(m, float(row["profile_time_s"]), fs, n, L)
        if not wins:
            continue
        starts = np.array([w[0] for w in wins])
        idx = starts[:, None] + np.arange(L)[None, :]
        ang = np.unwrap(enc[r])[idx]
        blocks, names = [], []
        for ci, ch in enumerate(channels):
            X = ds.signals[r, ci].astype(np.float64)[idx]
            if "ci" in sets:
                t = ConditionIndicators().fit(X)
                blocks.append(t.transform(X))
                names += [format_feature("ci", ch, f) for f in t.get_feature_names_out()]
            if "spec" in sets:
                t = SpectrumBins(fs=fs, n_bins=48, fmin=10.0, fmax=0.45 * fs).fit(X)
                blocks.append(t.transform(X))
                names += [format_feature("spec", ch, f) for f in t.get_feature_names_out()]
            if "ord" in sets:
                F, fn = order_features(X, ang, geometry)
                blocks.append(F)
                names += [format_feature("ord", ch, f) for f in fn]
        nw = len(wins)
        meta = pd.DataFrame({
            "run_id": np.full(nw, int(row["run_id"]), np.int64),
            "window": np.arange(nw, dtype=np.int32),
            "unit_id": np.full(nw, int(row["unit_id"]), np.int64),
            "label": [str(row["label"])] * nw,
            "severity": np.full(nw, float(row["severity"])),
            "speed_rpm": np.full(nw, float(row["speed_rpm"])),
            "load": np.full(nw, float(row["load_fraction"])),
            "snr_db": np.full(nw, np.inf if pd.isna(row["snr_db"]) else float(row["snr_db"])),
            "condition": [f"{row['profile']}/{w[1]}" for w in wins],
            "fs_hz": np.full(nw, fs),
        })
        assert tuple(meta.columns) == META_COLUMNS
        frames.append(pd.concat([meta, pd.DataFrame(np.hstack(blocks), columns=names)], axis=1))
    if not frames:
        raise DatasetError(str(path), f"no window of {window_s:g} s fits in a profile phase",
                           "use a shorter window_s")
    return pd.concat(frames, ignore_index=True)


def figure_profile_run(path, run_id: int, acc_channel: str = "acc_housing_1"):
    """A figure of one profile run over its cycle: commanded and measured input speed, the TE
    [arcmin] and a housing acceleration, the profile's phases shaded (needs matplotlib).

    Drawn with :func:`rvfault.plots.plot_signal` on three shared-time panels; save it with
    :func:`rvfault.plots.save_figure`.
    """
    from matplotlib.figure import Figure

    from ..datasets.reader import load
    from ..datasets.scenario import parse_scenario
    from ..dynamics.drive.profiles import segment_table
    from ..plots import plot_signal
    from ..units import rad_to_arcmin

    chans = ["input_speed_command", "input_speed", "transmission_error", acc_channel]
    ds = load(path, channels=chans, run_ids=[int(run_id)])
    row = ds.runs.iloc[0]
    if "profile" not in ds.runs.columns:
        raise DatasetError(str(path), "is not a profile dataset", "give a profile dataset")
    fs = float(row["fs_hz"])
    x = ds.signals[0].astype(float)
    t = float(row["profile_time_s"]) + np.arange(x.shape[-1]) / fs
    fig = Figure(figsize=(8.0, 5.6), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    plot_signal(t, x[1], ax=axes[0], ylabel="input speed [rad/s]")
    axes[0].lines[-1].set(label="measured")
    axes[0].plot(t, x[0], color="tab:orange", lw=1.0, label="commanded")
    axes[0].legend(fontsize=7, loc="upper right")
    plot_signal(t, rad_to_arcmin(x[2]), ax=axes[1], ylabel="TE [arcmin]")
    plot_signal(t, x[3], ax=axes[2], ylabel=f"{acc_channel} [m/s²]")
    m = {mm.name: mm for mm in parse_scenario(ds.manifest["scenario_text"]).profiles}[
        row["profile"]]
    tab = segment_table(m.profile)
    shade = {"accelerate": "tab:green", "decelerate": "tab:red", "dwell": "tab:gray"}
    for a0, a1, ph in zip(tab["start"], tab["end"], tab["phase"]):
        for ax in axes:
            if ph in shade:
                ax.axvspan(a0, a1, color=shade[ph], alpha=0.08, lw=0)
    for ax in axes[:2]:
        ax.set_xlabel("")
    axes[0].set_title(f"run {int(row['run_id'])}: {row['label']}, profile {row['profile']} "
                      "(green: accelerate, red: decelerate, grey: dwell)", fontsize=9)
    return fig


def constant_speed_profiles(manifest: dict) -> list:
    """Names of the profiles of a profile dataset's scenario that hold one constant speed
    (every segment :class:`~rvfault.dynamics.drive.profiles.Constant` at the same speed)."""
    from ..datasets.scenario import parse_scenario
    from ..dynamics.drive.profiles import Constant

    out = []
    for m in parse_scenario(manifest["scenario_text"]).profiles:
        segs = m.profile.segments
        if all(isinstance(s, Constant) for s in segs) and len({s.speed for s in segs}) == 1:
            out.append(m.name)
    return out
