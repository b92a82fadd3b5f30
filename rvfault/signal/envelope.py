"""Envelope analysis of local damage: the demodulation band and line-to-floor ratios.

A local defect (a bearing-race pit, a spalled lobe, a cracked tooth, a missing pin sleeve)
strikes once per passage: a train of short impulses that rings the housing's structural modes
far above the mesh harmonics. Its energy sits at the modes, its *repetition* in the envelope of
the signal band-passed around them (Randall 2011, ch. 5; Randall and Antoni 2011). The steps:

1. band-pass to the demodulation band and take the envelope of the analytic signal
   (:func:`rvfault.signal.spectra.analytic_envelope`, an FFT-domain ideal filter);
2. the amplitude spectrum of the envelope with its mean removed
   (:func:`rvfault.signal.spectra.envelope_spectrum`): a line at the strike rate and its
   harmonics;
3. in the characteristic band of each defect (:func:`rvfault.signal.bands.characteristic_bands`),
   the peak of the envelope spectrum and its ratio to the local floor
   (:func:`envelope_band_metrics`): the floor is the median of the envelope spectrum in a
   neighbourhood of the band, the band itself excluded, so broadband noise, whatever its level,
   gives a ratio near 0 dB plus the peak-over-median excess of a noise spectrum (about
   5-8 dB for a band of a few lines), and a line stands out by its height above that.

Demodulation band (:func:`demodulation_band`): from ``lower_margin`` below the lowest housing
mode to ``upper_margin`` above the highest mode below the anti-aliasing cutoff, clipped to the
cutoff. With the rig's defaults (modes 2.4, 3.9, 5.6 kHz; cutoff 0.4 fs) and fs = 10240 Hz,
that is 1.92-4.10 kHz: the 2.4 and 3.9 kHz modes, above the third cycloid-pin mesh harmonic
of the scenarios' speeds (1.44 kHz at 1500 rpm on rv81). The function takes the numbers, not a
:class:`rvfault.rig.sensors.SensorSetup` (signal does not import rig); the feature set
(:mod:`rvfault.features.envelope`) passes the set-up's values.

References
----------
* Randall, R. B. (2011). *Vibration-based Condition Monitoring*. Wiley; ch. 5 (envelope
  analysis, the choice of the demodulation band at a structural resonance).
* Randall, R. B. and Antoni, J. (2011). Rolling element bearing diagnostics - a tutorial.
  *Mechanical Systems and Signal Processing* 25(2), 485-520.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

__all__ = ["demodulation_band", "EnvelopeBandMetrics", "envelope_band_metrics"]


def demodulation_band(mode_hz, cutoff_hz, lower_margin=0.2, upper_margin=0.2):
    """Demodulation band ``(lo, hi)`` [Hz] spanning the structural modes below a cutoff.

    Parameters
    ----------
    mode_hz : sequence of float
        Natural frequencies of the housing modes [Hz].
    cutoff_hz : float
        Anti-aliasing cutoff of the channel [Hz] (``aa_fraction · fs``); modes above it are not
        in the record.
    lower_margin, upper_margin : float, optional
        Fractions of the lowest and highest retained mode added below and above [-]: 0.2 holds
        a mode's resonance peak (half-power width ``2 ζ f``, ζ = 3-4 %) several times over.

    Returns
    -------
    (float, float)
        ``((1 - lower_margin) f_min, min(cutoff, (1 + upper_margin) f_max))`` over the modes
        below the cutoff.

    Raises
    ------
    rvfault.errors.ParameterError
        No mode below the cutoff (no resonance to demodulate: raise the sampling rate).

    Examples
    --------
    >>> demodulation_band((2400.0, 3900.0, 5600.0), 0.4 * 10240.0)
    (1920.0, 4096.0)
    >>> demodulation_band((2400.0, 3900.0, 5600.0), 0.4 * 20480.0)
    (1920.0, 6720.0)
    """
    modes = np.asarray(mode_hz, dtype=float).ravel()
    cutoff = float(cutoff_hz)
    if not (0 <= lower_margin < 1 and upper_margin >= 0):
        raise ParameterError("lower_margin, upper_margin", f"need 0 <= lower < 1 and upper >= 0, "
                             f"got {lower_margin!r}, {upper_margin!r}", "use e.g. 0.2")
    inside = modes[(modes > 0) & (modes < cutoff)]
    if inside.size == 0:
        raise ParameterError("mode_hz", f"no housing mode below the cutoff {cutoff:g} Hz "
                             f"(modes {modes.tolist()})", "raise the sampling rate")
    return (float((1.0 - lower_margin) * inside.min()),
            float(min(cutoff, (1.0 + upper_margin) * inside.max())))


@dataclass(frozen=True, eq=False)
class EnvelopeBandMetrics:
    """Peak, local floor and their ratio per band; arrays ``(..., n_bands)``.

    Attributes
    ----------
    names : tuple of str
        Band names, in the order of the last axis.
    peak_amplitude : ndarray
        Largest envelope-spectrum value in the band [unit of the signal].
    floor : ndarray
        Median of the envelope spectrum in the band's neighbourhood, the band excluded [unit].
    peak_db : ndarray
        ``20 log10(peak_amplitude / floor)`` [dB].
    """

    names: tuple
    peak_amplitude: np.ndarray
    floor: np.ndarray
    peak_db: np.ndarray


def envelope_band_metrics(f, A, bands, floor_lines=10):
    """Peak of an (envelope) amplitude spectrum in each band and its ratio to the local floor.

    Parameters
    ----------
    f : array_like
        Frequencies [Hz], evenly spaced from 0, shape (n_lines,).
    A : array_like
        Amplitude spectrum, shape (..., n_lines) (:func:`rvfault.signal.spectra.envelope_spectrum`).
    bands : sequence of rvfault.signal.bands.Band
        The band's lines are ``low_hz <= f <= high_hz`` (the nearest line if none).
    floor_lines : int, optional
        Lines taken on each side of the band for the floor [-]; the neighbourhood starts at
        the first non-zero line (the DC of a mean-free envelope is empty) and is shifted up
        when the band lies near 0 Hz, so it always holds ``2 floor_lines`` lines.

    Returns
    -------
    EnvelopeBandMetrics

    Notes
    -----
    The median, not the mean, so that the neighbouring lines of another defect or the harmonic
    series of the mesh do not lift the floor; a floor of exactly 0 (a noiseless, line-free
    neighbourhood) is raised to the smallest positive float times the spectrum's maximum, so
    the ratio stays finite.

    Examples
    --------
    >>> import numpy as np
    >>> from rvfault.signal.bands import Band
    >>> f = np.arange(101.0)
    >>> A = np.full(101, 0.01)
    >>> A[40] = 1.0
    >>> m = envelope_band_metrics(f, A, [Band("line", 40.0, 2.0), Band("none", 70.0, 2.0)])
    >>> m.peak_amplitude.tolist(), np.round(m.peak_db, 6).tolist()
    ([1.0, 0.01], [40.0, 0.0])
    """
    f = np.asarray(f, dtype=float)
    A = np.asarray(A, dtype=float)
    if f.ndim != 1 or f.size < 2 or A.shape[-1] != f.size:
        raise ParameterError("f, A", f"spectrum of shape {A.shape} for {f.size} frequencies",
                             "give A with the frequency lines on its last axis")
    k = int(floor_lines)
    if k < 1:
        raise ParameterError("floor_lines", f"must be >= 1, got {floor_lines!r}", "use e.g. 10")
    bands = tuple(bands)
    lead = A.shape[:-1]
    peak = np.empty(lead + (len(bands),))
    floor = np.empty(lead + (len(bands),))
    n = f.size
    spans, floors = [], []
    for i, b in enumerate(bands):
        a = int(np.searchsorted(f, b.low_hz, side="left"))
        z = int(np.searchsorted(f, b.high_hz, side="right"))
        if z <= a:                                      # narrower than a line: nearest line
            a = int(np.clip(np.argmin(np.abs(f - b.centre_hz)), 0, n - 1))
            z = a + 1
        lo = max(1, a - k)
        hi = min(n, z + k + (k - (a - lo)))             # lines missing below: taken above
        lo = max(1, lo - (k - (hi - z)) if hi - z < k else lo)
        idx = np.r_[lo:a, z:hi]
        if idx.size == 0:
            raise ParameterError("floor_lines", f"no line around band {b.name!r} for a floor "
                                 f"({n} lines)", "use a longer window")
        spans.append((a, z))
        floors.append(idx)
    if bands:
        # every band at once (issue 22): the same maxima and medians as band by band
        a_ = np.array([s[0] for s in spans])
        width = np.array([s[1] - s[0] for s in spans])
        j = np.arange(int(width.max()))
        inside = j[None, :] < width[:, None]
        seg = A[..., np.where(inside, a_[:, None] + j[None, :], a_[:, None])]
        peak[...] = np.where(inside, seg, -np.inf).max(axis=-1)
        if len({x.size for x in floors}) == 1:
            floor[...] = np.median(A[..., np.stack(floors)], axis=-1)
        else:
            for i, idx in enumerate(floors):
                floor[..., i] = np.median(A[..., idx], axis=-1)
    tiny = np.finfo(float).tiny * np.maximum(A.max(axis=-1, keepdims=True), 1.0)
    floor = np.maximum(floor, tiny)
    return EnvelopeBandMetrics(tuple(b.name for b in bands), peak, floor,
                               20.0 * np.log10(np.maximum(peak, tiny) / floor))
