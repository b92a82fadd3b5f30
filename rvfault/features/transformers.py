"""scikit-learn feature transformers for vibration windows, and a throughput benchmark.

Inputs are 2-D arrays ``X`` of windows × samples (one window a row), every window cut from a
single run (:func:`window_signal` never lets a window straddle two runs). The transformers
follow scikit-learn's conventions: parameters stored untouched by ``__init__``, everything
learned in ``fit`` (here only the window length and what follows from it) in attributes ending
in ``_``, ``get_feature_names_out`` for the columns.

* :class:`ConditionIndicators` — waveform statistics of each window and, for TSA windows of one
  revolution, the gear metrics FM0 ... SLF (:mod:`rvfault.signal.indicators`);
* :class:`SidebandFeatures` — peak amplitude, peak frequency and power in the characteristic
  bands of the reducer (:mod:`rvfault.signal.bands`), plus sideband energy ratios and indices;
* :class:`SpectrumBins` — the amplitude spectrum averaged in linear or logarithmic bins.

Examples
--------
>>> import numpy as np
>>> X = window_signal(np.random.default_rng(0).standard_normal(4096), 1024, hop=512)
>>> ConditionIndicators().fit_transform(X).shape
(7, 9)
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_is_fitted

from ..errors import ParameterError
from ._spectra import WindowSpectra

__all__ = ["window_signal", "ConditionIndicators", "SidebandFeatures", "SpectrumBins",
           "GEAR_METRICS"]

#: Gear metrics computed by :class:`ConditionIndicators` when ``mesh_orders`` is given.
GEAR_METRICS = ("fm0", "fm4", "m6a", "m8a", "na4", "nb4", "energy_ratio",
                "sideband_level_factor")


def _validate(estimator, X, reset):
    try:
        from sklearn.utils.validation import validate_data
    except ImportError:                                        # scikit-learn < 1.6
        return estimator._validate_data(X, reset=reset)
    return validate_data(estimator, X, reset=reset)


def _names_out(estimator, input_features):
    check_is_fitted(estimator)
    if input_features is not None:
        input_features = np.asarray(input_features, dtype=object)
        names_in = getattr(estimator, "feature_names_in_", None)
        if names_in is not None and not np.array_equal(input_features, names_in):
            raise ValueError("input_features is not equal to feature_names_in_")
        if len(input_features) != estimator.n_features_in_:
            raise ValueError(f"input_features should have length {estimator.n_features_in_}, "
                             f"got {len(input_features)}")
    return np.asarray(estimator.feature_names_out_, dtype=object)


def window_signal(x, window_len, hop=None):
    """Cut each run into windows of ``window_len`` samples every ``hop`` samples.

    Windows never cross from one run to the next: with ``x`` of shape (runs, samples) the
    result is (runs, n_windows, window_len) and each window lies inside its run, so overlap
    (``hop < window_len``) exists only within a run. Reshape with
    ``w.reshape(-1, window_len)`` and ``np.repeat(np.arange(runs), n_windows)`` for run ids.

    Parameters
    ----------
    x : array_like
        One run (samples,) or several (..., samples).
    window_len : int
        Window length [samples].
    hop : int, optional
        Step between window starts [samples]; default ``window_len`` (no overlap).

    Returns
    -------
    ndarray
        ``(..., n_windows, window_len)``, ``n_windows = 1 + (samples - window_len) // hop``
        (a copy; trailing samples that do not fill a window are dropped).

    Examples
    --------
    >>> import numpy as np
    >>> window_signal(np.arange(10), 4, hop=3).tolist()
    [[0, 1, 2, 3], [3, 4, 5, 6], [6, 7, 8, 9]]
    >>> window_signal(np.zeros((2, 10)), 5).shape
    (2, 2, 5)
    """
    x = np.asarray(x)
    n = x.shape[-1] if x.ndim else 0
    window_len = int(window_len)
    hop = window_len if hop is None else int(hop)
    if window_len < 1 or hop < 1:
        raise ParameterError("window_len, hop", f"must be >= 1, got {window_len}, {hop}",
                             "give positive numbers of samples")
    if window_len > n:
        raise ParameterError("window_len", f"{window_len} samples exceed the run ({n})",
                             "use a shorter window or longer runs")
    view = np.lib.stride_tricks.sliding_window_view(x, window_len, axis=-1)
    return np.ascontiguousarray(view[..., ::hop, :])


_STAT_KERNEL = None


def _stat_kernel():
    """The numba kernel of :func:`_statistics`: two passes over each window (the mean, then
    every sum), compiled once and cached on disk."""
    global _STAT_KERNEL
    if _STAT_KERNEL is None:
        import numba

        @numba.njit(cache=True, nogil=True)
        def kernel(X, out):                   # out: (windows, 9) in STATISTICAL's order
            n = X.shape[1]
            for w in range(X.shape[0]):
                s = 0.0
                for i in range(n):
                    s += X[w, i]
                mu = s / n
                sq = sa = sr = m2 = m3 = m4 = 0.0
                mx = mn = X[w, 0]
                pk = 0.0
                for i in range(n):
                    x = X[w, i]
                    a = abs(x)
                    sq += x * x
                    sa += a
                    sr += np.sqrt(a)
                    d = x - mu
                    d2 = d * d
                    m2 += d2
                    m3 += d2 * d
                    m4 += d2 * d2
                    mx = max(mx, x)
                    mn = min(mn, x)
                    pk = max(pk, a)
                rms = np.sqrt(sq / n)
                mabs = sa / n
                m2 /= n
                out[w, 0] = rms
                out[w, 1] = pk
                out[w, 2] = mx - mn
                out[w, 3] = pk / rms if rms > 0 else np.nan
                out[w, 4] = (m4 / n) / (m2 * m2) if m2 > 0 else np.nan
                out[w, 5] = (m3 / n) / m2 ** 1.5 if m2 > 0 else np.nan
                out[w, 6] = rms / mabs if mabs > 0 else np.nan
                out[w, 7] = pk / mabs if mabs > 0 else np.nan
                out[w, 8] = pk / (sr / n) ** 2 if sr > 0 else np.nan

        _STAT_KERNEL = kernel
    return _STAT_KERNEL


def _statistics(X, names) -> dict:
    """The waveform statistics ``names`` of :data:`rvfault.signal.indicators.STATISTICAL` of
    each row of X, in one numba pass per window where X is a finite 2-D float64 array with
    every statistic asked (the feature table's case: 5-6x faster than nine numpy reductions,
    profiled on the quickstart's 0.5 s windows, issue 22), else from shared numpy
    intermediates. The same numbers as :mod:`rvfault.signal.indicators` to rounding
    (``tests/features/test_shared_spectra.py``; a zero denominator gives NaN where numpy
    gives NaN or inf, which the table turns into NaN anyway).
    """
    from ..signal.indicators import STATISTICAL

    if (X.ndim == 2 and X.dtype == np.float64 and X.shape[1] > 0 and len(names) > 3
            and np.isfinite(X).all()):
        out = np.empty((X.shape[0], len(STATISTICAL)))
        _stat_kernel()(np.ascontiguousarray(X), out)
        order = list(STATISTICAL)
        return {nm: out[:, order.index(nm)] for nm in names}
    return _statistics_numpy(X, names)


def _statistics_numpy(X, names) -> dict:
    """The waveform statistics ``names`` of :data:`rvfault.signal.indicators.STATISTICAL` of
    each row of X, their intermediates (|x|, x², the centred window and its square, the
    peak, the RMS) computed once and shared: the same numbers as the functions of
    :mod:`rvfault.signal.indicators` to rounding (``tests/features/test_shared_spectra.py``).
    """
    from ..signal.indicators import _div

    cache = {}

    def get(key, make):
        if key not in cache:
            cache[key] = make()
        return cache[key]

    absx = lambda: get("abs", lambda: np.abs(X))                        # noqa: E731
    pk = lambda: get("peak", lambda: np.max(absx(), axis=-1))          # noqa: E731
    rms = lambda: get("rms", lambda: np.sqrt(np.mean(X * X, axis=-1)))  # noqa: E731
    mabs = lambda: get("mabs", lambda: np.mean(absx(), axis=-1))       # noqa: E731
    d = lambda: get("d", lambda: X - X.mean(axis=-1, keepdims=True))   # noqa: E731
    d2 = lambda: get("d2", lambda: d() * d())                           # noqa: E731
    m2 = lambda: get("m2", lambda: np.mean(d2(), axis=-1))              # noqa: E731
    make = {
        "rms": rms,
        "peak": pk,
        "peak_to_peak": lambda: np.max(X, axis=-1) - np.min(X, axis=-1),
        "crest_factor": lambda: _div(pk(), rms()),
        "kurtosis": lambda: _div(np.mean(d2() * d2(), axis=-1), m2() ** 2),
        "skewness": lambda: _div(np.mean(d2() * d(), axis=-1), m2() ** 1.5),
        "shape_factor": lambda: _div(rms(), mabs()),
        "impulse_factor": lambda: _div(pk(), mabs()),
        "clearance_factor": lambda: _div(pk(), np.mean(np.sqrt(absx()), axis=-1) ** 2),
    }
    return {n: make[n]() for n in names}


class ConditionIndicators(TransformerMixin, BaseEstimator):
    """Condition indicators of each window (row of X).

    Parameters
    ----------
    indicators : sequence of str, optional
        Names from :data:`rvfault.signal.indicators.STATISTICAL` and, with ``mesh_orders``,
        :data:`GEAR_METRICS`. Default: all statistics, plus all gear metrics if
        ``mesh_orders`` is given.
    mesh_orders : int or sequence of int, optional
        Mesh orders Z of the averaged shaft; the rows of X are then TSA signals of one
        revolution each (:func:`rvfault.signal.tsa.tsa`), in time order for NA4/NB4 trending.
    n_harmonics, n_shaft_harmonics, n_sidebands : optional
        Define the regular, residual and difference signals (:mod:`rvfault.signal.tsa`).
    trend : bool, optional
        NA4 and NB4 normalised by the mean variance of the rows so far (rows = records of one
        run in time order); default each row by its own variance.

    Attributes
    ----------
    n_features_in_ : int
        Window length [samples].
    feature_names_out_ : tuple of str
        Indicator names.

    Notes
    -----
    NB4 demodulates the band ``(Z/2, 3Z/2)`` orders about the first mesh order.

    Examples
    --------
    >>> import numpy as np
    >>> th = np.arange(256) / 256
    >>> X = np.stack([np.cos(2 * np.pi * 16 * th) + 0.01 * np.cos(2 * np.pi * 41 * th)] * 2)
    >>> ci = ConditionIndicators(indicators=["crest_factor", "energy_ratio"], mesh_orders=16)
    >>> np.round(ci.fit_transform(X), 4).tolist()
    [[1.4283, 0.01], [1.4283, 0.01]]
    """

    def __init__(self, indicators=None, mesh_orders=None, n_harmonics=None, n_shaft_harmonics=1,
                 n_sidebands=1, trend=False):
        self.indicators = indicators
        self.mesh_orders = mesh_orders
        self.n_harmonics = n_harmonics
        self.n_shaft_harmonics = n_shaft_harmonics
        self.n_sidebands = n_sidebands
        self.trend = trend

    def fit(self, X, y=None):
        """Check X and the indicator names; learn the window length."""
        from ..signal.indicators import STATISTICAL

        _validate(self, X, reset=True)
        gear = self.mesh_orders is not None
        available = tuple(STATISTICAL) + (GEAR_METRICS if gear else ())
        names = available if self.indicators is None else tuple(self.indicators)
        unknown = [n for n in names if n not in available]
        if unknown:
            hint = (" (gear metrics need mesh_orders)"
                    if any(n in GEAR_METRICS for n in unknown) else "")
            raise ParameterError("indicators", f"unknown indicator(s) {unknown}{hint}",
                                 f"choose from {list(available)}")
        if not names:
            raise ParameterError("indicators", "no indicator selected", "name at least one")
        self.feature_names_out_ = names
        return self

    def transform(self, X):
        """Indicators of each row: array (n_windows, n_indicators)."""
        from ..signal import indicators as ind
        from ..signal.tsa import difference_signal, residual_signal

        check_is_fitted(self)
        X = _validate(self, X, reset=False)
        X = X if np.issubdtype(X.dtype, np.floating) else X.astype(float)
        cols = {}
        opts = dict(n_harmonics=self.n_harmonics, n_shaft_harmonics=self.n_shaft_harmonics)
        cache = {}

        def diff():
            if "d" not in cache:
                cache["d"] = difference_signal(X, self.mesh_orders, n_sidebands=self.n_sidebands,
                                               **opts)
            return cache["d"]

        stats = _statistics(X, [n for n in self.feature_names_out_ if n in ind.STATISTICAL])
        for name in self.feature_names_out_:
            if name in ind.STATISTICAL:
                cols[name] = stats[name]
            elif name == "fm0":
                cols[name] = ind.fm0(X, self.mesh_orders, n_harmonics=self.n_harmonics)
            elif name in ("fm4", "m6a", "m8a"):
                cols[name] = getattr(ind, name)(diff())
            elif name == "na4":
                cols[name] = ind.na4(residual_signal(X, self.mesh_orders, **opts),
                                     trend=self.trend)
            elif name == "nb4":
                z = float(np.atleast_1d(self.mesh_orders)[0])
                n = X.shape[-1]
                band = (0.5 * z, min(1.5 * z, n / 2))
                cols[name] = ind.nb4(X, float(n), band, trend=self.trend)
            elif name == "energy_ratio":
                cols[name] = ind.energy_ratio(X, self.mesh_orders, n_sidebands=self.n_sidebands,
                                              **opts)
            elif name == "sideband_level_factor":
                cols[name] = ind.sideband_level_factor(X, int(np.atleast_1d(self.mesh_orders)[0]))
        return np.column_stack([np.asarray(cols[n], dtype=float) for n in
                                self.feature_names_out_])

    def get_feature_names_out(self, input_features=None):
        """Indicator names (ndarray of str)."""
        return _names_out(self, input_features)


class SidebandFeatures(TransformerMixin, BaseEstimator):
    """Metrics of the reducer's characteristic bands in the amplitude spectrum of each window.

    Parameters
    ----------
    fs : float
        Sampling rate [Hz] (required).
    geometry : rvfault.dynamics.parts.parameters.Geometry, optional
        Reducer geometry; default ``Geometry()``. Ignored when ``bands`` is given.
    input_speed : float, optional
        Input speed [rad/s]; required unless ``bands`` is given.
    bands : sequence of rvfault.signal.bands.Band, optional
        Precomputed bands, used as given (their half-widths included).
    n_harmonics, n_sidebands, modulators, families, n_fault_harmonics
        Passed to :func:`rvfault.signal.bands.characteristic_bands` (``modulators=None``: all).
    speed_tolerance, n_bins : float, optional
        Band half-width ``speed_tolerance · centre + n_bins · fs / window_len``.
    window : str, optional
        Window of the amplitude spectrum.
    metrics : sequence of str, optional
        Among ``peak_amplitude``, ``peak_frequency``, ``band_power``.
    sideband_ratios : bool, optional
        Add the sideband energy ratio (``_ser``) and sideband index (``_si``) of every mesh
        band and modulator with first-order sidebands.

    Attributes
    ----------
    n_features_in_ : int
        Window length [samples].
    bands_ : tuple of Band
        Bands used: those centred at or below the Nyquist frequency ``fs/2`` (a band is
        clipped to ``[0, fs/2]``; one narrower than a line uses its nearest line).
    ratios_ : tuple of (str, str)
        (carrier, modulator) pairs of the ratio features.
    feature_names_out_ : tuple of str

    Examples
    --------
    >>> import math
    >>> import numpy as np
    >>> X = np.random.default_rng(0).standard_normal((3, 4096))
    >>> sf = SidebandFeatures(fs=4096.0, input_speed=1515 * 2 * math.pi / 60).fit(X)
    >>> names = sf.get_feature_names_out()
    >>> sf.transform(X).shape[0], "cycloid_mesh_h1_crank_-2_peak_amplitude" in names
    (3, True)
    """

    def __init__(self, fs=None, geometry=None, input_speed=None, bands=None, n_harmonics=3,
                 n_sidebands=2, modulators=None, families=("mesh", "sideband", "error", "fault",
                                                           "bearing"),
                 n_fault_harmonics=3, speed_tolerance=0.01, n_bins=2.0, window="hann",
                 metrics=("peak_amplitude", "peak_frequency", "band_power"),
                 sideband_ratios=True):
        self.fs = fs
        self.geometry = geometry
        self.input_speed = input_speed
        self.bands = bands
        self.n_harmonics = n_harmonics
        self.n_sidebands = n_sidebands
        self.modulators = modulators
        self.families = families
        self.n_fault_harmonics = n_fault_harmonics
        self.speed_tolerance = speed_tolerance
        self.n_bins = n_bins
        self.window = window
        self.metrics = metrics
        self.sideband_ratios = sideband_ratios

    def fit(self, X, y=None):
        """Build the bands for this window length and sampling rate."""
        from ..signal.bands import MODULATORS, characteristic_bands

        X = _validate(self, X, reset=True)
        if self.fs is None or not (np.isscalar(self.fs) and self.fs > 0):
            raise ParameterError("fs", f"must be a sampling rate > 0 Hz, got {self.fs!r}",
                                 "pass SidebandFeatures(fs=...)")
        fs, n = float(self.fs), X.shape[1]
        if self.bands is not None:
            bands = tuple(self.bands)
        else:
            if self.input_speed is None:
                raise ParameterError("input_speed", "needed to compute the bands",
                                     "pass input_speed [rad/s] or precomputed bands")
            from ..dynamics.parts.parameters import Geometry

            geometry = Geometry() if self.geometry is None else self.geometry
            mods = tuple(MODULATORS) if self.modulators is None else tuple(self.modulators)
            bands = characteristic_bands(
                geometry, self.input_speed, n_harmonics=self.n_harmonics,
                n_sidebands=self.n_sidebands, modulators=mods, families=tuple(self.families),
                n_fault_harmonics=self.n_fault_harmonics,
                speed_tolerance=self.speed_tolerance, fs=fs, n=n, n_bins=self.n_bins)
        self.bands_ = tuple(b for b in bands if b.centre_hz <= fs / 2)
        if not self.bands_:
            raise ParameterError("fs", f"no band lies below the Nyquist frequency {fs / 2} Hz",
                                 "raise the sampling rate")
        bad = [m for m in self.metrics if m not in ("peak_amplitude", "peak_frequency",
                                                    "band_power")]
        if bad:
            raise ParameterError("metrics", f"unknown metric(s) {bad}",
                                 "choose from peak_amplitude, peak_frequency, band_power")
        names = {b.name for b in self.bands_}
        ratios = []
        if self.sideband_ratios:
            for b in self.bands_:
                if b.family != "mesh":
                    continue
                for mod in MODULATORS:
                    if f"{b.name}_{mod}_-1" in names and f"{b.name}_{mod}_+1" in names:
                        ratios.append((b.name, mod))
        self.ratios_ = tuple(ratios)
        out = [f"{b.name}_{m}" for b in self.bands_ for m in self.metrics]
        for carrier, mod in self.ratios_:
            out += [f"{carrier}_{mod}_ser", f"{carrier}_{mod}_si"]
        self.feature_names_out_ = tuple(out)
        return self

    def transform(self, X):
        """Band metrics of each row: array (n_windows, n_features_out)."""
        check_is_fitted(self)
        X = _validate(self, X, reset=False)
        return self._from_spectra(WindowSpectra(X, float(self.fs)))

    def _from_spectra(self, S):
        """:meth:`transform` from the shared spectra of the windows
        (:class:`rvfault.features._spectra.WindowSpectra`)."""
        from ..signal.bands import band_metrics, sideband_energy_ratio, sideband_index
        from ..signal.spectra import enbw

        X = S.X
        f, A = S.amplitude(self.window)
        m = band_metrics(f, A, self.bands_, enbw=enbw(self.window, X.shape[1]))
        per = np.stack([getattr(m, k) for k in self.metrics], axis=-1)   # (w, bands, metrics)
        cols = [per.reshape(X.shape[0], -1)]
        for carrier, mod in self.ratios_:
            cols.append(np.column_stack([sideband_energy_ratio(m, carrier, mod),
                                         sideband_index(m, carrier, mod)]))
        return np.concatenate(cols, axis=1).astype(float, copy=False)

    def get_feature_names_out(self, input_features=None):
        """Feature names ``{band}_{metric}``, ``{mesh}_{modulator}_ser`` / ``_si``."""
        return _names_out(self, input_features)


class SpectrumBins(TransformerMixin, BaseEstimator):
    """Amplitude spectrum of each window reduced to ``n_bins`` linear or logarithmic bins.

    Parameters
    ----------
    fs : float, optional
        Sampling rate [Hz].
    n_bins : int, optional
        Number of bins.
    fmin, fmax : float, optional
        Range [Hz]. Defaults: ``fmax = fs/2``; ``fmin`` the first non-zero line ``fs/n`` for
        log bins, 0 for linear bins. ``fmax`` is clipped to the Nyquist frequency.
    scale : {"log", "linear"}, optional
        Bin spacing.
    statistic : {"mean", "max", "rms"}, optional
        Reduction of the amplitude lines in a bin. A bin holding no line (log bins narrower
        than the line spacing at low frequency) takes the spectrum linearly interpolated at
        its centre, so every feature is finite.
    window : str, optional
        Window of the amplitude spectrum.

    Attributes
    ----------
    n_features_in_ : int
    edges_ : ndarray
        Bin edges [Hz], ``n_bins + 1``.
    feature_names_out_ : tuple of str
        ``spectrum_b{i}_{lo}_{hi}hz``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(1024) / 1024.0
    >>> X = np.stack([np.sin(2 * np.pi * 100 * t)])
    >>> sb = SpectrumBins(fs=1024.0, n_bins=4, scale="linear", statistic="max").fit(X)
    >>> sb.edges_.tolist(), np.round(sb.transform(X), 6).tolist()
    ([0.0, 128.0, 256.0, 384.0, 512.0], [[1.0, 0.0, 0.0, 0.0]])
    """

    def __init__(self, fs=1.0, n_bins=32, fmin=None, fmax=None, scale="log", statistic="mean",
                 window="hann"):
        self.fs = fs
        self.n_bins = n_bins
        self.fmin = fmin
        self.fmax = fmax
        self.scale = scale
        self.statistic = statistic
        self.window = window

    def fit(self, X, y=None):
        """Compute the bin edges and the lines of each bin for this window length."""
        X = _validate(self, X, reset=True)
        if not (np.isscalar(self.fs) and self.fs > 0):
            raise ParameterError("fs", f"must be > 0 Hz, got {self.fs!r}", "give fs in Hz")
        if self.scale not in ("log", "linear"):
            raise ParameterError("scale", f"must be 'log' or 'linear', got {self.scale!r}",
                                 "choose log or linear bins")
        if self.statistic not in ("mean", "max", "rms"):
            raise ParameterError("statistic", f"unknown statistic {self.statistic!r}",
                                 "choose mean, max or rms")
        nb = int(self.n_bins)
        if nb < 1:
            raise ParameterError("n_bins", f"must be >= 1, got {self.n_bins!r}", "give >= 1")
        fs, n = float(self.fs), X.shape[1]
        nyq = fs / 2
        fmax = nyq if self.fmax is None else min(float(self.fmax), nyq)
        if self.fmin is not None:
            fmin = float(self.fmin)
            if not (0 <= fmin < fmax) or (self.scale == "log" and fmin <= 0):
                raise ParameterError("fmin", f"needs 0 < fmin < fmax={fmax} Hz, got {fmin}",
                                     "give a lower fmin (> 0 for log bins)")
        else:
            fmin = fs / n if self.scale == "log" else 0.0
        if self.scale == "log" and fmin < fmax:
            edges = np.geomspace(fmin, fmax, nb + 1)
        else:                                   # linear, or windows too short for log bins
            edges = np.linspace(0.0 if fmin >= fmax else fmin, fmax, nb + 1)
        self.edges_ = edges
        f = np.arange(n // 2 + 1) * fs / n
        inside = (f >= edges[0]) & (f <= edges[-1])
        idx = np.clip(np.searchsorted(edges, f, side="right") - 1, 0, nb - 1)
        counts = np.bincount(idx[inside], minlength=nb)
        first = np.flatnonzero(inside)
        self._lines = (first[0], first[-1] + 1) if first.size else (0, 0)
        self._counts = counts
        self._starts = np.searchsorted(idx[inside], np.arange(nb))   # within the inside slice
        centres = np.sqrt(edges[:-1] * edges[1:]) if edges[0] > 0 else 0.5 * (edges[:-1]
                                                                             + edges[1:])
        self._centres = centres
        self._f = f
        self.feature_names_out_ = tuple(
            f"spectrum_b{i:02d}_{lo:.4g}_{hi:.4g}hz" for i, (lo, hi) in
            enumerate(zip(edges[:-1], edges[1:])))
        return self

    def transform(self, X):
        """Binned amplitude spectrum of each row: array (n_windows, n_bins)."""
        check_is_fitted(self)
        X = _validate(self, X, reset=False)
        return self._from_spectra(WindowSpectra(X, float(self.fs)))

    def _from_spectra(self, S):
        """:meth:`transform` from the shared spectra of the windows
        (:class:`rvfault.features._spectra.WindowSpectra`)."""
        _, A = S.amplitude(self.window)
        A = A.astype(float, copy=False)
        nb = len(self.edges_) - 1
        out = np.empty((A.shape[0], nb))
        full = self._counts > 0
        a, z = self._lines
        if full.any():
            seg = A[:, a:z]
            starts = self._starts[full]
            if self.statistic == "max":
                val = np.maximum.reduceat(seg, starts, axis=1)
            elif self.statistic == "mean":
                val = np.add.reduceat(seg, starts, axis=1) / self._counts[full]
            else:
                val = np.sqrt(np.add.reduceat(seg * seg, starts, axis=1) / self._counts[full])
            out[:, full] = val
        if (~full).any():
            f = self._f
            for i in np.flatnonzero(~full):
                c = self._centres[i]
                j = int(np.clip(np.searchsorted(f, c), 1, max(1, f.size - 1)))
                if f.size == 1:
                    out[:, i] = A[:, 0]
                    continue
                w = (c - f[j - 1]) / (f[j] - f[j - 1])
                out[:, i] = (1 - w) * A[:, j - 1] + w * A[:, j]
        return out

    def get_feature_names_out(self, input_features=None):
        """Bin names ``spectrum_b{i}_{lo}_{hi}hz``."""
        return _names_out(self, input_features)
