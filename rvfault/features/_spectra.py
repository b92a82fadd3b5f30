"""One set of spectra per window, shared by every feature set that needs one (issue 22).

The feature sets of a window used to transform it again and again: the ``sb`` and ``spec``
sets each took the Hann amplitude spectrum (two real-to-complex FFTs of the same product), the
``env`` set a complex FFT of the real window and a complex inverse. :class:`WindowSpectra`
computes each spectrum once, on first use, and hands the same arrays to every set:

=====================  ==========================================  =====================
spectrum               used by                                     FFTs per window
=====================  ==========================================  =====================
``rfft``               ``env`` (band-pass + Hilbert from it)       1 real-to-complex
``amplitude()``        ``sb``, ``spec`` (Hann, 2|X|/Σw)            1 real-to-complex
``envelope(band)``     ``env``                                     1 c2c inverse + 1 r2c
=====================  ==========================================  =====================

Every array equals what the public functions of :mod:`rvfault.signal.spectra` return for the
same window (:func:`~rvfault.signal.spectra.amplitude_spectrum`,
:func:`~rvfault.signal.spectra.envelope_spectrum`) to floating-point rounding:
``tests/features/test_shared_spectra.py`` checks it, and checks that the feature table does not
change.

Examples
--------
>>> import numpy as np
>>> from rvfault.signal.spectra import amplitude_spectrum
>>> X = np.random.default_rng(0).standard_normal((3, 512))
>>> S = WindowSpectra(X, 512.0)
>>> bool(np.allclose(S.amplitude()[1], amplitude_spectrum(X, 512.0)[1]))
True
"""

from __future__ import annotations

import numpy as np

__all__ = ["WindowSpectra"]


class WindowSpectra:
    """Lazily computed, cached spectra of windows ``X`` (n_windows, n) sampled at ``fs`` [Hz]."""

    def __init__(self, X, fs: float):
        X = np.asarray(X)
        self.X = X if np.issubdtype(X.dtype, np.floating) else X.astype(float)
        self.fs = float(fs)
        self.n = self.X.shape[-1]
        self._cache = {}

    @property
    def f(self) -> np.ndarray:
        """Frequencies of the one-sided spectra [Hz]."""
        return np.arange(self.n // 2 + 1) * self.fs / self.n

    @property
    def rfft(self) -> np.ndarray:
        """``scipy.fft.rfft`` of the (unwindowed) windows."""
        if "rfft" not in self._cache:
            import scipy.fft

            self._cache["rfft"] = scipy.fft.rfft(self.X, axis=-1)
        return self._cache["rfft"]

    def amplitude(self, window="hann"):
        """``(f, A)`` as :func:`rvfault.signal.spectra.amplitude_spectrum` ``(X, fs, window)``."""
        key = ("amp", window)
        if key not in self._cache:
            if window == "hann" and "rfft" in self._cache and self.n >= 4:
                self._cache[key] = (self.f, self._hann_from_rfft())
            else:
                from ..signal.spectra import amplitude_spectrum

                self._cache[key] = amplitude_spectrum(self.X, self.fs, window=window)
        return self._cache[key]

    def _hann_from_rfft(self) -> np.ndarray:
        """The periodic-Hann amplitude spectrum from :attr:`rfft`, without a second FFT.

        The periodic Hann window ``w_m = 1/2 - 1/2 cos(2π m / n)`` is three lines in the
        frequency domain, so ``X_w[k] = X[k]/2 - (X[k-1] + X[k+1])/4`` (the lines below 0 and
        above n/2 are the conjugates of their mirrors), and ``Σw = n/2``; scaled as
        :func:`rvfault.signal.spectra.amplitude_spectrum` (``2|X_w|/Σw``, DC and Nyquist not
        doubled).
        """
        X = self.rfft
        n = self.n
        m = X.shape[-1]
        below = np.concatenate([np.conj(X[..., 1:2]), X[..., :-1]], axis=-1)
        if n % 2 == 0:
            top = np.conj(X[..., m - 2:m - 1])
        else:
            top = np.conj(X[..., m - 1:m])
        above = np.concatenate([X[..., 1:], top], axis=-1)
        Xw = 0.5 * X - 0.25 * (below + above)
        A = np.abs(Xw) * (4.0 / n)
        A[..., 0] *= 0.5
        if n % 2 == 0:
            A[..., -1] *= 0.5
        return A.astype(self.X.dtype, copy=False)

    def envelope(self, band, window="hann"):
        """``(f, A)`` as :func:`rvfault.signal.spectra.envelope_spectrum` ``(X, fs, band,
        window)``: the analytic signal band-passed to ``band`` [Hz] is built from
        :attr:`rfft` (the negative frequencies of a real signal are its mirror, so the complex
        FFT of the window is not needed), then one complex inverse FFT."""
        key = ("env", tuple(band), window)
        if key not in self._cache:
            import scipy.fft

            from ..signal.spectra import _check_band, amplitude_spectrum

            lo, hi = _check_band(band, self.fs)
            n = self.n
            f = self.f
            h = np.where(f > 0, 2.0, 1.0)         # DC once; every positive line doubled
            if n % 2 == 0:
                h[-1] = 1.0                       # the Nyquist line is its own mirror
            h[(f < lo) | (f > hi)] = 0.0
            Z = np.zeros(self.X.shape[:-1] + (n,), dtype=complex)
            Z[..., :f.size] = self.rfft * h
            env = np.abs(scipy.fft.ifft(Z, axis=-1)).astype(self.X.dtype, copy=False)
            env = env - env.mean(axis=-1, keepdims=True)
            self._cache[key] = amplitude_spectrum(env, self.fs, window=window)
        return self._cache[key]
