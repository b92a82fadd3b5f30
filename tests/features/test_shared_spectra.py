"""One spectrum per window (issue 22): the shared spectra, the vectorised band metrics and the
one-pass statistics give the numbers of the public functions they replace.

Tolerances: every path computes the same sums in another order, so they agree to float64
rounding: ``rtol=1e-12`` on amplitudes and ratios, ``atol=1e-12 · scale`` on skewness (a third
moment near zero whose relative error is meaningless).
"""

import numpy as np
import pytest

from rvfault.features._spectra import WindowSpectra
from rvfault.signal.spectra import amplitude_spectrum, envelope_spectrum


@pytest.mark.parametrize("n", [64, 65, 1000, 5120])
def test_hann_from_rfft_equals_amplitude_spectrum(n):
    X = np.random.default_rng(n).standard_normal((3, n)) + 2.0
    S = WindowSpectra(X, 1000.0)
    S.rfft                                         # the path the feature table takes
    f, A = S.amplitude()
    f0, A0 = amplitude_spectrum(X, 1000.0)
    np.testing.assert_allclose(f, f0, rtol=1e-15)
    np.testing.assert_allclose(A, A0, rtol=1e-12, atol=1e-15 * A0.max())


@pytest.mark.parametrize("n,band", [(1024, (100.0, 300.0)), (1001, (0.0, 499.0)),
                                    (5120, (1900.0, 4100.0))])
def test_envelope_from_rfft_equals_envelope_spectrum(n, band):
    fs = 1000.0 if n < 5000 else 10240.0
    X = np.random.default_rng(1).standard_normal((2, n))
    _, A = WindowSpectra(X, fs).envelope(band)
    _, A0 = envelope_spectrum(X, fs, band=band)
    np.testing.assert_allclose(A, A0, rtol=1e-10, atol=1e-13 * A0.max())


def test_statistics_equal_indicator_functions():
    from rvfault.features.transformers import _statistics
    from rvfault.signal.indicators import STATISTICAL

    X = np.random.default_rng(3).standard_normal((7, 2048)) ** 3 + 0.5
    got = _statistics(X, list(STATISTICAL))
    for name, fn in STATISTICAL.items():
        ref = fn(X)
        if name == "skewness":
            np.testing.assert_allclose(got[name], ref, atol=1e-12 * np.abs(ref).max() + 1e-12,
                                       err_msg=name)
        else:
            np.testing.assert_allclose(got[name], ref, rtol=1e-12, err_msg=name)


def _band_metrics_loop(f, A, bands, enbw):
    """The band-by-band loop that band_metrics replaced (the reference)."""
    out = []
    for b in bands:
        a = np.searchsorted(f, b.low_hz, side="left")
        z = np.searchsorted(f, b.high_hz, side="right")
        if z <= a:
            a = int(np.clip(np.searchsorted(f, b.centre_hz), 0, f.size - 1))
            if a > 0 and abs(f[a - 1] - b.centre_hz) <= abs(f[a] - b.centre_hz):
                a -= 1
            z = a + 1
        seg = A[..., a:z]
        j = np.argmax(seg, axis=-1)
        out.append((seg.max(axis=-1), f[a + j], np.sum(seg ** 2, axis=-1) / (2 * enbw)))
    return [np.stack(v, axis=-1) for v in zip(*out)]


def test_vectorised_band_metrics_equal_the_loop():
    from rvfault.signal.bands import Band, band_metrics

    rng = np.random.default_rng(4)
    f = np.arange(513) * 2.0
    A = rng.random((5, 513))
    A[:, 100] = A[:, 101] = 2.0                         # a tie: the first line wins
    bands = [Band("a", 200.0, 3.0), Band("b", 201.0, 0.1), Band("c", 1000.0, 40.0),
             Band("d", 1023.0, 10.0), Band("e", 0.5, 0.2)]
    m = band_metrics(f, A, bands, enbw=1.5)
    pa, pf, bp = _band_metrics_loop(f, A, bands, 1.5)
    np.testing.assert_array_equal(m.peak_amplitude, pa)
    np.testing.assert_array_equal(m.peak_frequency, pf)
    np.testing.assert_allclose(m.band_power, bp, rtol=1e-13)


def test_feature_table_unchanged_by_sharing(tmp_path):
    """_features_for_group with the shared spectra equals each transformer's own transform."""
    from rvfault.dynamics.presets import get_reducer
    from rvfault.features.envelope import EnvelopeFeatures, envelope_bands
    from rvfault.features.table import _common_bands, _features_for_group
    from rvfault.features.transformers import (ConditionIndicators, SidebandFeatures,
                                               SpectrumBins)

    fs, n = 10240.0, 5120
    g = get_reducer("rv81").geometry
    bands = _common_bands(g, {1500.0: n}, fs)[1500.0]
    env = envelope_bands(g, {1500.0: n}, fs)[1500.0]
    X = np.random.default_rng(5).standard_normal((4, n))
    F, names = _features_for_group(X, fs, bands, ("ci", "sb", "spec", "env"), None, env)
    ref = np.hstack([ConditionIndicators().fit_transform(X),
                     SidebandFeatures(fs=fs, bands=bands).fit_transform(X),
                     SpectrumBins(fs=fs, n_bins=48, fmin=10.0, fmax=0.45 * fs).fit_transform(X),
                     EnvelopeFeatures(fs=fs, bands=env).fit_transform(X)])
    assert F.shape == ref.shape == (4, len(names))
    np.testing.assert_allclose(F, ref, rtol=1e-9, atol=1e-12 * np.nanmax(np.abs(ref)))
