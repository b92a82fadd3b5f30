"""The ``env`` feature set: envelope-spectrum lines of local damage in the housing acceleration.

Each window of an accelerometer channel (``acc_housing_*``) is band-passed to the housing
modes, demodulated and its envelope spectrum taken (:func:`rvfault.signal.spectra.envelope_spectrum`);
in the band of every characteristic defect frequency at the run's speed, harmonics 1x and 2x
(:func:`envelope_bands`), the set reports

* ``{band}_peak_amplitude``: the envelope-spectrum peak in the band [m/s²];
* ``{band}_peak_db``: its ratio to the local floor, the median of the envelope spectrum in
  the band's neighbourhood (:func:`rvfault.signal.envelope.envelope_band_metrics`) [dB]; a
  scale-free contrast that does not follow the load or the sensor gain.

Bands: the ``fault`` family (pins ``pin_fault``, lobes ``cycloid_lobe_fault``, sun and planet
teeth), the ``bearing`` family (crank and main bearings: FTF, BPFO, BPFI, BSF) and the
``error`` family (the distributed lobe-profile error once per crank revolution,
``small_period_error``) of :func:`rvfault.signal.bands.characteristic_bands`; bands centred
below three envelope-spectrum lines (the main bearing's FTF, the once-per-output-revolution
error: 0.1-0.3 Hz) carry no line a window can resolve and are left out.

Demodulation band: :func:`rvfault.signal.envelope.demodulation_band` of the rig's housing modes
and anti-aliasing cutoff, :class:`rvfault.rig.sensors.SensorSetup` at the dataset's ``fs``
(the scenarios keep the default modes): 1.92-4.10 kHz at fs = 10240 Hz (modes 2.4 and 3.9 kHz),
1.92-6.72 kHz at 20480 Hz.

Examples
--------
>>> import numpy as np
>>> from rvfault.signal.bands import Band
>>> X = np.random.default_rng(0).standard_normal((2, 10240))
>>> ef = EnvelopeFeatures(fs=10240.0, bands=[Band("crank_bearing_bpfo_h1", 71.9, 2.7)]).fit(X)
>>> ef.demod_band_, ef.get_feature_names_out().tolist()
((1920.0, 4096.0), ['crank_bearing_bpfo_h1_peak_amplitude', 'crank_bearing_bpfo_h1_peak_db'])
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_is_fitted

from ..errors import ParameterError
from ._spectra import WindowSpectra
from .transformers import _names_out, _validate

__all__ = ["EnvelopeFeatures", "envelope_bands", "default_demodulation_band", "ENV_FAMILIES",
           "ENV_METRICS", "is_envelope_channel"]

#: Band families of the ``env`` set (:func:`rvfault.signal.bands.characteristic_bands`).
ENV_FAMILIES = ("error", "fault", "bearing")
#: Metrics of each band.
ENV_METRICS = ("peak_amplitude", "peak_db")
#: Bands centred below this many envelope-spectrum lines are left out.
MIN_LINES = 3.0


def is_envelope_channel(channel: str) -> bool:
    """Whether the ``env`` set applies: housing accelerometers only (``acc_housing_*``)."""
    return str(channel).startswith("acc_housing")


def default_demodulation_band(fs: float) -> tuple:
    """Demodulation band [Hz] of the rig's default housing modes at sampling rate ``fs``.

    Examples
    --------
    >>> default_demodulation_band(10240.0)
    (1920.0, 4096.0)
    """
    from ..rig.sensors import SensorSetup
    from ..signal.envelope import demodulation_band

    s = SensorSetup(fs=float(fs))
    return demodulation_band(s.mode_hz, s.aa_cutoff_hz)


def envelope_bands(geometry, n_window: dict, fs: float, n_harmonics: int = 2) -> dict:
    """Per speed [rpm], the ``env`` bands for windows of ``n_window[speed]`` samples.

    The bands of :data:`ENV_FAMILIES`, harmonics ``1..n_harmonics``, centred at least
    :data:`MIN_LINES` envelope-spectrum lines above 0 Hz, and only the names that exist at
    every speed, in one order: every row of a table has the same columns.

    Examples
    --------
    >>> from rvfault.dynamics.presets import get_reducer
    >>> b = envelope_bands(get_reducer("rv81").geometry, {1500.0: 10240}, 10240.0)[1500.0]
    >>> [x.name for x in b if x.source == "crank_bearing_bpfo"]
    ['crank_bearing_bpfo_h1', 'crank_bearing_bpfo_h2']
    """
    from ..signal.bands import characteristic_bands
    from ..units import rpm_to_rad_s

    per_speed = {}
    for s, n in n_window.items():
        bands = characteristic_bands(geometry, rpm_to_rad_s(s), families=ENV_FAMILIES,
                                     n_fault_harmonics=int(n_harmonics), fs=fs, n=n,
                                     fmax=fs / 2)
        per_speed[s] = tuple(b for b in bands if b.centre_hz >= MIN_LINES * fs / n)
    if not per_speed:
        return {}
    common = set.intersection(*({b.name for b in bands} for bands in per_speed.values()))
    names = [b.name for b in next(iter(per_speed.values())) if b.name in common]
    return {s: tuple(next(b for b in bands if b.name == nm) for nm in names)
            for s, bands in per_speed.items()}


class EnvelopeFeatures(TransformerMixin, BaseEstimator):
    """Envelope-spectrum peak and peak-to-floor ratio in characteristic bands, per window.

    Parameters
    ----------
    fs : float
        Sampling rate [Hz] (required).
    bands : sequence of rvfault.signal.bands.Band
        Bands in the envelope spectrum (required; :func:`envelope_bands`).
    demod_band : (float, float), optional
        Demodulation band [Hz]; default :func:`default_demodulation_band` of ``fs``.
    floor_lines : int, optional
        Lines on each side of a band for its floor
        (:func:`rvfault.signal.envelope.envelope_band_metrics`).
    window : str, optional
        Window of the envelope's amplitude spectrum.
    metrics : sequence of str, optional
        Among :data:`ENV_METRICS`.

    Attributes
    ----------
    n_features_in_ : int
        Window length [samples].
    demod_band_ : (float, float)
        Demodulation band used [Hz].
    bands_ : tuple of Band
    feature_names_out_ : tuple of str
        ``{band}_{metric}``.
    """

    def __init__(self, fs=None, bands=None, demod_band=None, floor_lines=10, window="hann",
                 metrics=ENV_METRICS):
        self.fs = fs
        self.bands = bands
        self.demod_band = demod_band
        self.floor_lines = floor_lines
        self.window = window
        self.metrics = metrics

    def fit(self, X, y=None):
        """Check the parameters; fix the demodulation band and the feature names."""
        _validate(self, X, reset=True)
        if self.fs is None or not (np.isscalar(self.fs) and self.fs > 0):
            raise ParameterError("fs", f"must be a sampling rate > 0 Hz, got {self.fs!r}",
                                 "pass EnvelopeFeatures(fs=...)")
        if self.bands is None or not len(tuple(self.bands)):
            raise ParameterError("bands", "no band given",
                                 "pass bands=envelope_bands(...)[speed]")
        bad = [m for m in self.metrics if m not in ENV_METRICS]
        if bad or not len(self.metrics):
            raise ParameterError("metrics", f"unknown metric(s) {bad}" if bad else "no metric",
                                 f"choose from {', '.join(ENV_METRICS)}")
        fs = float(self.fs)
        band = (default_demodulation_band(fs) if self.demod_band is None
                else tuple(float(b) for b in self.demod_band))
        self.demod_band_ = band
        self.bands_ = tuple(self.bands)
        self.feature_names_out_ = tuple(f"{b.name}_{m}" for b in self.bands_
                                        for m in self.metrics)
        return self

    def transform(self, X):
        """Band metrics of each row's envelope spectrum: array (n_windows, n_features_out)."""
        check_is_fitted(self)
        X = _validate(self, X, reset=False)
        return self._from_spectra(WindowSpectra(X, float(self.fs)))

    def _from_spectra(self, S):
        """:meth:`transform` from the shared spectra of the windows
        (:class:`rvfault.features._spectra.WindowSpectra`)."""
        from ..signal.envelope import envelope_band_metrics

        X = S.X
        f, A = S.envelope(self.demod_band_, self.window)
        m = envelope_band_metrics(f, A, self.bands_, floor_lines=self.floor_lines)
        per = np.stack([getattr(m, k) for k in self.metrics], axis=-1)   # (w, bands, metrics)
        return per.reshape(X.shape[0], -1).astype(float, copy=False)

    def get_feature_names_out(self, input_features=None):
        """Feature names ``{band}_{metric}``."""
        return _names_out(self, input_features)
