"""Throughput of the feature transformers on synthetic runs: :func:`benchmark_features`."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .transformers import ConditionIndicators, SidebandFeatures, SpectrumBins, window_signal

__all__ = ["FeatureTiming", "benchmark_features"]


@dataclass(frozen=True)
class FeatureTiming:
    """A measured feature-extraction throughput.

    Attributes
    ----------
    megabytes : float
        Signal processed [MB] (10^6 bytes of float32).
    seconds : float
        Best wall time of the repeats [s].
    n_windows, n_features : int
        Windows processed and features per window.
    """

    megabytes: float
    seconds: float
    n_windows: int
    n_features: int

    @property
    def mb_per_s(self) -> float:
        """Throughput [MB/s]."""
        return self.megabytes / self.seconds

    def to_dict(self) -> dict:
        return {**self.__dict__, "mb_per_s": self.mb_per_s}


def benchmark_features(n_runs=4, seconds=10.0, fs=10240.0, window_seconds=1.0, hop_seconds=None,
                       seed=0, repeats=3):
    """Measure feature-extraction throughput in MB of float32 signal per second.

    Synthetic runs (a cycloid-mesh carrier with crank sidebands plus noise, float32) are
    windowed, then the three transformers (all statistics; every characteristic band; 32 log
    bins) are fitted and applied. The best of ``repeats`` timings is reported.

    Parameters
    ----------
    n_runs : int, optional
    seconds : float, optional
        Length of each run [s].
    fs : float, optional
        Sampling rate [Hz].
    window_seconds, hop_seconds : float, optional
        Window length and hop [s] (hop defaults to the window: no overlap).
    seed : int, optional
    repeats : int, optional

    Returns
    -------
    FeatureTiming

    Examples
    --------
    >>> r = benchmark_features(n_runs=1, seconds=2.0, fs=4096.0, repeats=1)
    >>> r.n_windows, r.mb_per_s > 0
    (2, True)
    """
    from ..dynamics.parts.parameters import Geometry
    from ..dynamics.parts.kinematics import kinematics

    omega = 1515 * 2 * math.pi / 60
    k = kinematics(Geometry(), omega)
    rng = np.random.default_rng(seed)
    n = int(round(seconds * fs))
    t = np.arange(n) / fs
    carrier = (1 + 0.2 * np.cos(2 * np.pi * k.crank_relative_hz * t)) * np.cos(
        2 * np.pi * k.cycloid_mesh_hz * t)
    x = (carrier + 0.5 * rng.standard_normal((n_runs, n))).astype(np.float32)
    wl = int(round(window_seconds * fs))
    hop = wl if hop_seconds is None else int(round(hop_seconds * fs))
    best = math.inf
    n_feat = 0
    for _ in range(max(1, int(repeats))):
        t0 = time.perf_counter()
        X = window_signal(x, wl, hop).reshape(-1, wl)
        parts = [ConditionIndicators().fit_transform(X),
                 SidebandFeatures(fs=fs, input_speed=omega).fit_transform(X),
                 SpectrumBins(fs=fs).fit_transform(X)]
        best = min(best, time.perf_counter() - t0)
        n_feat = sum(p.shape[1] for p in parts)
    mb = x.nbytes / 1e6
    return FeatureTiming(megabytes=mb, seconds=best, n_windows=int(X.shape[0]),
                         n_features=int(n_feat))
