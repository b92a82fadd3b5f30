"""scikit-learn conformance and analytic checks of rvfault.features.transformers."""

import math

import numpy as np
import pytest
from sklearn.pipeline import make_union
from sklearn.utils.estimator_checks import parametrize_with_checks

from rvfault.signal.bands import Band
from rvfault.errors import ParameterError
from rvfault.features.transformers import (ConditionIndicators, SidebandFeatures, SpectrumBins,
                                           window_signal)
from rvfault.dynamics.parts.kinematics import kinematics
from rvfault.dynamics.parts.parameters import Geometry

OMEGA = 1515 * 2 * math.pi / 60


# The estimator checks feed generic data with a handful of columns: at fs = 4096 Hz every
# characteristic band below 2048 Hz is kept and, with a window of a few samples, the band
# half-width (2 lines of fs/n) spans several lines, so each band yields finite values.
@parametrize_with_checks([
    ConditionIndicators(),
    SidebandFeatures(fs=4096.0, input_speed=OMEGA),
    SpectrumBins(fs=100.0, n_bins=8),
])
def test_sklearn_compatible(estimator, check):
    check(estimator)


def test_window_signal_stays_within_runs():
    x = np.arange(20).reshape(2, 10)
    w = window_signal(x, 4, hop=2)
    assert w.shape == (2, 4, 4)
    assert np.all(w[0] < 10) and np.all(w[1] >= 10)       # no window straddles two runs
    np.testing.assert_array_equal(w[1, -1], [16, 17, 18, 19])
    with pytest.raises(ParameterError):
        window_signal(x, 11)


def test_condition_indicators_names_and_values():
    t = np.arange(4000) / 4000
    X = np.stack([np.sin(2 * np.pi * 10 * t), np.sign(np.sin(2 * np.pi * 10 * t + 0.01))])
    ci = ConditionIndicators().fit(X)
    out = dict(zip(ci.get_feature_names_out(), ci.transform(X).T))
    # 400 samples per period, crest on a sample: √2 to round-off; square wave: 1
    np.testing.assert_allclose(out["crest_factor"], [math.sqrt(2), 1.0], rtol=1e-9)
    np.testing.assert_allclose(out["kurtosis"], [1.5, 1.0], rtol=1e-9)
    with pytest.raises(ParameterError, match="mesh_orders"):
        ConditionIndicators(indicators=["fm4"]).fit(X)


def test_condition_indicators_gear_metrics_on_tsa_rows():
    # TSA rows with a 20-tooth mesh: a healthy row (Gaussian difference signal) and one with
    # a local fault (a one-tooth impulse). FM4 ≈ 3 ± 4√(24/N) for the healthy row; the fault
    # raises FM4, M6A, M8A well above the Gaussian 3, 15, 105.
    rng = np.random.default_rng(0)
    n = 4096
    th = np.arange(n) / n
    base = np.cos(2 * np.pi * 20 * th)
    healthy = base + 0.02 * rng.standard_normal(n)
    fault = healthy.copy()
    fault[1000:1010] += 0.5
    ci = ConditionIndicators(mesh_orders=20).fit(np.stack([healthy, fault]))
    out = dict(zip(ci.get_feature_names_out(), ci.transform(np.stack([healthy, fault])).T))
    assert abs(out["fm4"][0] - 3.0) < 4 * math.sqrt(24 / n)
    assert out["fm4"][1] > 10 and out["m6a"][1] > 15 * 5 and out["m8a"][1] > 105 * 10
    assert set(("fm0", "na4", "nb4", "energy_ratio", "sideband_level_factor")) <= set(out)
    assert np.all(np.isfinite(np.column_stack(list(out.values()))))


def test_sideband_features_see_the_crank_sidebands():
    # Cycloid-mesh carrier with crank sidebands of 0.2 (lower) and 0.1 (upper), 1 s windows at
    # 4096 Hz; the sideband index is their mean peak, 0.15, within the Hann scalloping
    # (each line off its bin by < 1/2 line: the peak is 0.85..1 of the amplitude).
    fs = 4096.0
    k = kinematics(Geometry(), OMEGA)
    t = np.arange(int(4 * fs)) / fs
    x = (np.cos(2 * np.pi * k.cycloid_mesh_hz * t)
         + 0.2 * np.cos(2 * np.pi * (k.cycloid_mesh_hz - k.crank_relative_hz) * t)
         + 0.1 * np.cos(2 * np.pi * (k.cycloid_mesh_hz + k.crank_relative_hz) * t))
    X = window_signal(x, int(fs))
    sf = SidebandFeatures(fs=fs, input_speed=OMEGA).fit(X)
    out = dict(zip(sf.get_feature_names_out(), sf.transform(X).T))
    assert all(b.centre_hz <= fs / 2 for b in sf.bands_)
    si = out["cycloid_mesh_h1_crank_si"]
    assert np.all((si > 0.85 * 0.15) & (si <= 0.15 + 1e-9))
    pf = out["cycloid_mesh_h1_crank_-1_peak_frequency"]
    np.testing.assert_allclose(pf, k.cycloid_mesh_hz - k.crank_relative_hz, atol=1.0)  # 1 line
    # precomputed bands are used as given
    sf2 = SidebandFeatures(fs=fs, bands=[Band("mesh", k.cycloid_mesh_hz, 3.0)]).fit(X)
    assert list(sf2.get_feature_names_out()) == ["mesh_peak_amplitude", "mesh_peak_frequency",
                                                 "mesh_band_power"]
    with pytest.raises(ParameterError, match="input_speed"):
        SidebandFeatures(fs=fs).fit(X)


@pytest.mark.parametrize("scale", ["log", "linear"])
def test_spectrum_bins_of_a_tone(scale):
    # A unit tone at 100 Hz on a line: the "max" bin containing 100 Hz reads 1 exactly; the
    # union with the other transformers composes into one feature matrix with unique names.
    fs, n = 1024.0, 1024
    t = np.arange(n) / fs
    X = np.stack([np.sin(2 * np.pi * 100 * t)] * 3)
    sb = SpectrumBins(fs=fs, n_bins=16, scale=scale, statistic="max").fit(X)
    Y = sb.transform(X)
    i = np.searchsorted(sb.edges_, 100.0, side="right") - 1
    np.testing.assert_allclose(Y[:, i], 1.0, rtol=1e-12)
    assert Y.shape == (3, 16) and np.all(np.isfinite(Y))
    union = make_union(ConditionIndicators(), SpectrumBins(fs=fs, n_bins=16, scale=scale))
    names = union.fit(X).get_feature_names_out()
    assert len(set(names)) == len(names) == union.transform(X).shape[1]


def test_benchmark_reports_measured_throughput():
    from rvfault.features.timing import benchmark_features

    r = benchmark_features(n_runs=1, seconds=2.0, fs=4096.0, repeats=1)
    assert r.megabytes == pytest.approx(2 * 4096 * 4 / 1e6)     # one 2 s run of float32
    assert r.seconds > 0 and r.mb_per_s == pytest.approx(r.megabytes / r.seconds)
    assert r.to_dict()["n_windows"] == 2
