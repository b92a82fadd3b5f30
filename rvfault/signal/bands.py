"""Characteristic frequency bands of an RV reducer and their spectral metrics.

From a :class:`rvfault.dynamics.parts.parameters.Geometry` and an input speed,
:func:`characteristic_bands` builds the named bands a diagnostician reads (the frequencies come
from :func:`rvfault.dynamics.parts.kinematics.kinematics`):

========================  ==============================================================
family                    bands (names)
========================  ==============================================================
``mesh``                  ``sun_mesh_h{h}``, ``cycloid_mesh_h{h}``: harmonic h of the
                          sun-planet mesh ``f_sp`` and of the cycloid-pin mesh ``f_cp``
``sideband``              ``{mesh}_h{h}_{mod}_{±k}``: ``h f_mesh ± k f_mod``, k = 1..K, for
                          each modulator ``output`` (carrier rotation f_H),
                          ``planet_pass`` (N f_H), ``crank`` (crank rotation relative to
                          the carrier, f_cr = z_p f_H) and ``pin_pass`` (rate at which the
                          loaded zone passes one pin, z_g f_H)
``error``                 ``small_period_error_h{h}`` (f_cr), ``large_period_error_h{h}``
                          (f_H)
``fault``                 ``sun_tooth_fault_h{h}``, ``planet_tooth_fault_h{h}``,
                          ``cycloid_lobe_fault_h{h}``, ``pin_fault_h{h}``
``bearing``               ``crank_bearing_{ftf,bpfo,bpfi,bsf}_h{h}``,
                          ``main_bearing_{ftf,bpfo,bpfi,bsf}_h{h}``
========================  ==============================================================

Tolerance of a band
-------------------
Every characteristic frequency is proportional to the input speed, so a relative speed
error ε (drive jitter, slip, an uncertain set point) shifts the line at ``c`` by ``ε c``;
and a windowed DFT of n samples at fs shows a line anywhere within its main lobe, ±2 lines
of ``fs/n`` for Hann. :func:`band_half_width` adds the two:
``half_width = ε |c| + n_bins · fs / n``.

Several bands may overlap at short records (``crank`` and ``pin_pass`` differ by f_H
= 0.21 Hz at 1515 rpm, resolved only by records longer than ~10 s); the metrics of
overlapping bands then see the same peak. That is the physics of the record, not an error.

References
----------
* MATLAB Predictive Maintenance Toolbox: ``faultBands``, ``gearMeshFaultBands``,
  ``faultBandMetrics`` (peak amplitude, peak frequency, band power per band).
* Hanna, J., Hatch, C., Kalb, M., Weiss, A. and Luo, H. (2011). Detection of wind turbine
  gear tooth defects using sideband energy ratio. *Orbit* 31(2), 4-11 (SER).
* Lebold, M. et al. (2000), op. cit. in :mod:`rvfault.signal.indicators` (sideband index).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError

__all__ = [
    "Band",
    "BandMetrics",
    "MODULATORS",
    "band_half_width",
    "characteristic_bands",
    "band_metrics",
    "sideband_energy_ratio",
    "sideband_index",
]

#: Modulating frequencies: band-name token -> field of
#: :class:`rvfault.dynamics.parts.kinematics.Kinematics`.
MODULATORS = {
    "output": "output_hz",
    "planet_pass": "planet_passing_hz",
    "crank": "crank_relative_hz",
    "pin_pass": "pin_fault_hz",
}

_MESHES = {"sun_mesh": "sun_planet_mesh_hz", "cycloid_mesh": "cycloid_mesh_hz"}
_ERRORS = ("small_period_error", "large_period_error")
_FAULTS = ("sun_tooth_fault", "planet_tooth_fault", "cycloid_lobe_fault", "pin_fault")
_BEARINGS = tuple(f"{b}_bearing_{k}" for b in ("crank", "main")
                  for k in ("ftf", "bpfo", "bpfi", "bsf"))
FAMILIES = ("mesh", "sideband", "error", "fault", "bearing")


@dataclass(frozen=True)
class Band:
    """A named frequency band ``[centre - half_width, centre + half_width]`` [Hz].

    Attributes
    ----------
    name : str
        Unique name, e.g. ``"cycloid_mesh_h1_crank_-2"``.
    centre_hz : float
        Characteristic frequency [Hz].
    half_width_hz : float
        Search tolerance on either side [Hz].
    family : str
        ``"mesh"``, ``"sideband"``, ``"error"``, ``"fault"``, ``"bearing"`` or user-defined.
    source : str
        The characteristic frequency it derives from (``"cycloid_mesh"``, ``"pin_fault"``...).
    harmonic : int
        Harmonic number h of the source [-].
    modulator : str or None
        Modulator token of a sideband (a key of :data:`MODULATORS`).
    order : int
        Signed sideband order k (0 for a carrier) [-].
    """

    name: str
    centre_hz: float
    half_width_hz: float
    family: str = "custom"
    source: str = ""
    harmonic: int = 1
    modulator: str | None = None
    order: int = 0

    def __post_init__(self):
        if not (math.isfinite(self.centre_hz) and self.centre_hz >= 0):
            raise ParameterError(f"band.{self.name}.centre_hz",
                                 f"must be finite and >= 0, got {self.centre_hz!r}",
                                 "give the centre frequency in Hz")
        if not (math.isfinite(self.half_width_hz) and self.half_width_hz >= 0):
            raise ParameterError(f"band.{self.name}.half_width_hz",
                                 f"must be finite and >= 0, got {self.half_width_hz!r}",
                                 "give the half-width in Hz")

    @property
    def low_hz(self) -> float:
        """Lower edge [Hz] (not below 0)."""
        return max(0.0, self.centre_hz - self.half_width_hz)

    @property
    def high_hz(self) -> float:
        """Upper edge [Hz]."""
        return self.centre_hz + self.half_width_hz


def band_half_width(centre_hz, speed_tolerance=0.01, fs=None, n=None, n_bins=2.0):
    """Half-width of a search band [Hz]: ``ε |c| + n_bins · fs / n``.

    Parameters
    ----------
    centre_hz : float or array_like
        Band centre c [Hz].
    speed_tolerance : float, optional
        Relative speed uncertainty ε [-] (every line scales with speed).
    fs : float, optional
        Sampling rate [Hz]; with ``n``, adds the resolution term.
    n : int, optional
        Samples of the analysed window (the DFT line spacing is ``fs / n``).
    n_bins : float, optional
        Lines either side the peak may fall in: 2 covers the Hann main lobe.

    Examples
    --------
    >>> round(band_half_width(325.5, 0.01, fs=10240.0, n=10240), 3)   # 3.255 + 2 × 1 Hz
    5.255
    """
    if not (0 <= speed_tolerance < 1):
        raise ParameterError("speed_tolerance", f"must be in [0, 1), got {speed_tolerance!r}",
                             "give the relative speed uncertainty, e.g. 0.01")
    hw = speed_tolerance * np.abs(np.asarray(centre_hz, dtype=float))
    if fs is not None and n is not None:
        if not (fs > 0 and n >= 1):
            raise ParameterError("fs, n", f"need fs > 0 and n >= 1, got fs={fs!r}, n={n!r}",
                                 "give the sampling rate [Hz] and window length [samples]")
        hw = hw + float(n_bins) * float(fs) / float(n)
    return float(hw) if hw.ndim == 0 else hw


def characteristic_bands(geometry, input_speed, n_harmonics=3, n_sidebands=2,
                         modulators=tuple(MODULATORS), n_fault_harmonics=3,
                         families=FAMILIES, speed_tolerance=0.01, fs=None, n=None,
                         n_bins=2.0, fmax=None):
    """Named characteristic bands of an RV reducer at one input speed.

    Parameters
    ----------
    geometry : rvfault.dynamics.parts.parameters.Geometry
    input_speed : float
        Input (motor) speed [rad/s].
    n_harmonics : int, optional
        Mesh harmonics h = 1..H.
    n_sidebands : int, optional
        Sideband orders k = 1..K on each side of every mesh harmonic.
    modulators : sequence of str, optional
        Keys of :data:`MODULATORS`.
    n_fault_harmonics : int, optional
        Harmonics of the error, fault and bearing frequencies.
    families : sequence of str, optional
        Families to build (subset of ``mesh, sideband, error, fault, bearing``).
    speed_tolerance, fs, n, n_bins
        Half-width, see :func:`band_half_width`.
    fmax : float, optional
        Drop bands centred above it [Hz] (e.g. the Nyquist frequency ``fs/2``).

    Returns
    -------
    tuple of Band
        Ordered by family then as listed above; bands at or below 0 Hz are dropped.

    Examples
    --------
    >>> import math
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> bands = characteristic_bands(Geometry(), 1515 * 2 * math.pi / 60)
    >>> b = {x.name: x for x in bands}
    >>> round(b["cycloid_mesh_h1"].centre_hz, 1), round(b["cycloid_mesh_h1_crank_-2"].centre_hz, 2)
    (325.5, 308.84)
    """
    from ..dynamics.parts.kinematics import kinematics

    k = kinematics(geometry, input_speed)
    unknown = set(modulators) - set(MODULATORS)
    if unknown:
        raise ParameterError("modulators", f"unknown modulator(s) {sorted(unknown)}",
                             f"choose from {list(MODULATORS)}")
    unknown = set(families) - set(FAMILIES)
    if unknown:
        raise ParameterError("families", f"unknown famil(ies) {sorted(unknown)}",
                             f"choose from {list(FAMILIES)}")
    for name, v in (("n_harmonics", n_harmonics), ("n_sidebands", n_sidebands),
                    ("n_fault_harmonics", n_fault_harmonics)):
        if not (isinstance(v, (int, np.integer)) and v >= 0):
            raise ParameterError(name, f"must be an integer >= 0, got {v!r}",
                                 "give a whole number")
    out = []

    def add(name, centre, family, source, h=1, mod=None, order=0):
        if centre <= 0 or (fmax is not None and centre > fmax):
            return
        hw = band_half_width(centre, speed_tolerance, fs=fs, n=n, n_bins=n_bins)
        out.append(Band(name, float(centre), hw, family, source, h, mod, order))

    for mesh, attr in _MESHES.items():
        fm = getattr(k, attr)
        for h in range(1, n_harmonics + 1):
            if "mesh" in families:
                add(f"{mesh}_h{h}", h * fm, "mesh", mesh, h)
            if "sideband" in families:
                for mod in modulators:
                    fmod = getattr(k, MODULATORS[mod])
                    for s in range(1, n_sidebands + 1):
                        for sign in (-1, 1):
                            add(f"{mesh}_h{h}_{mod}_{sign * s:+d}", h * fm + sign * s * fmod,
                                "sideband", mesh, h, mod, sign * s)
    for family, names in (("error", _ERRORS), ("fault", _FAULTS), ("bearing", _BEARINGS)):
        if family not in families:
            continue
        for src in names:
            f0 = getattr(k, f"{src}_hz")
            for h in range(1, n_fault_harmonics + 1):
                add(f"{src}_h{h}", h * f0, family, src, h)
    return tuple(out)


@dataclass(frozen=True, eq=False)
class BandMetrics:
    """Spectral metrics of bands, as ``faultBandMetrics``; arrays are ``(..., n_bands)``.

    Attributes
    ----------
    names : tuple of str
        Band names, in the order of the last axis.
    peak_amplitude : ndarray
        Largest spectrum value in the band [unit of the spectrum].
    peak_frequency : ndarray
        Frequency of that value [Hz].
    band_power : ndarray
        Power in the band [unit²]: ``Σ A_k² / (2 ENBW)`` over its lines, the mean square of
        the signal components in the band (a sinusoid of amplitude a gives a²/2).
    """

    names: tuple
    peak_amplitude: np.ndarray
    peak_frequency: np.ndarray
    band_power: np.ndarray
    _index: dict = field(default=None, repr=False, compare=False)

    def index(self, name: str) -> int:
        """Position of band ``name`` on the last axis."""
        idx = self._index if self._index is not None else {n: i for i, n in
                                                          enumerate(self.names)}
        try:
            return idx[name]
        except KeyError:
            raise ParameterError("band", f"no band named {name!r}",
                                 "build it (more harmonics or sidebands?) or check the name") \
                from None

    def to_dict(self) -> dict:
        """``{"{name}_{metric}": array (...)}`` for every band and metric."""
        out = {}
        for i, name in enumerate(self.names):
            out[f"{name}_peak_amplitude"] = self.peak_amplitude[..., i]
            out[f"{name}_peak_frequency"] = self.peak_frequency[..., i]
            out[f"{name}_band_power"] = self.band_power[..., i]
        return out


def band_metrics(f, A, bands, enbw=1.5):
    """Peak amplitude, peak frequency and band power of each band of an amplitude spectrum.

    The peak is searched over the lines with ``low_hz <= f <= high_hz``; a band narrower than
    the line spacing uses the line nearest its centre, so every band yields finite values.

    Parameters
    ----------
    f : array_like
        Frequencies [Hz], increasing, shape (n_lines,).
    A : array_like
        Amplitude spectrum (:func:`rvfault.signal.spectra.amplitude_spectrum`), shape
        (..., n_lines).
    bands : sequence of Band
    enbw : float, optional
        Equivalent noise bandwidth of the spectrum's window in lines (1.5 Hann, 1
        rectangular; :func:`rvfault.signal.spectra.enbw`), for the band power.

    Returns
    -------
    BandMetrics

    Examples
    --------
    >>> import numpy as np
    >>> from rvfault.signal.spectra import amplitude_spectrum
    >>> t = np.arange(1000) / 1000.0
    >>> f, A = amplitude_spectrum(2.0 * np.cos(2 * np.pi * 100 * t), 1000.0)
    >>> m = band_metrics(f, A, [Band("line", 101.0, 4.0)])
    >>> float(m.peak_amplitude[0]), float(m.peak_frequency[0]), round(float(m.band_power[0]), 9)
    (2.0, 100.0, 2.0)
    """
    f = np.asarray(f, dtype=float)
    A = np.asarray(A)
    if f.ndim != 1 or A.shape[-1] != f.size:
        raise ParameterError("f, A", f"spectrum of shape {A.shape} for {f.size} frequencies",
                             "give A with the frequency lines on its last axis")
    bands = tuple(bands)
    nb = len(bands)
    lead = A.shape[:-1]
    pa = np.empty(lead + (nb,), dtype=float)
    pf = np.empty(lead + (nb,), dtype=float)
    bp = np.empty(lead + (nb,), dtype=float)
    lo = np.searchsorted(f, [b.low_hz for b in bands], side="left")
    hi = np.searchsorted(f, [b.high_hz for b in bands], side="right")
    a_ = np.empty(nb, dtype=np.intp)
    z_ = np.empty(nb, dtype=np.intp)
    for i, b in enumerate(bands):
        a, z = int(lo[i]), int(hi[i])
        if z <= a:                                    # no line inside: nearest line
            a = int(np.clip(np.searchsorted(f, b.centre_hz), 0, f.size - 1))
            if a > 0 and abs(f[a - 1] - b.centre_hz) <= abs(f[a] - b.centre_hz):
                a -= 1
            z = a + 1
        a_[i], z_[i] = a, z
    if nb:
        # every band at once (issue 22): the lines of band i are a_i + (0 .. width_i - 1),
        # gathered into (..., bands, widest band), the lines past a band's end masked
        width = z_ - a_
        k = np.arange(int(width.max()))
        inside = k[None, :] < width[:, None]
        idx = np.where(inside, a_[:, None] + k[None, :], a_[:, None])
        seg = A[..., idx]                                       # (..., bands, widest)
        masked = np.where(inside, seg, -np.inf)
        j = np.argmax(masked, axis=-1)                          # first maximum, as before
        pa[...] = np.take_along_axis(seg, j[..., None], axis=-1)[..., 0]
        pf[...] = f[a_ + j]
        sq = seg.astype(float) ** 2
        bp[...] = np.sum(np.where(inside, sq, 0.0), axis=-1) / (2.0 * enbw)
    names = tuple(b.name for b in bands)
    return BandMetrics(names, pa, pf, bp, {n: i for i, n in enumerate(names)})


def _sideband_peaks(metrics, carrier, modulator, k):
    lower = metrics.peak_amplitude[..., metrics.index(f"{carrier}_{modulator}_{-k:+d}")]
    upper = metrics.peak_amplitude[..., metrics.index(f"{carrier}_{modulator}_{k:+d}")]
    return lower, upper


def sideband_energy_ratio(metrics, carrier, modulator, n_sidebands=None):
    """Sideband energy ratio ``SER = Σ_{k=1..K} (A_{c-k} + A_{c+k}) / A_c`` [-].

    The sum of the sideband peak amplitudes about a carrier over the carrier's peak amplitude
    (Hanna et al. 2011, who take K = 6). Uses the bands' peak amplitudes from
    :func:`band_metrics`.

    Parameters
    ----------
    metrics : BandMetrics
    carrier : str
        Carrier band name, e.g. ``"cycloid_mesh_h1"``.
    modulator : str
        Modulator token, e.g. ``"crank"``.
    n_sidebands : int, optional
        K; default every order built for this carrier and modulator.

    Examples
    --------
    >>> import numpy as np
    >>> names = ("m_h1", "m_h1_x_-1", "m_h1_x_+1")
    >>> bm = BandMetrics(names, np.array([2.0, 0.1, 0.3]), np.zeros(3), np.zeros(3))
    >>> round(float(sideband_energy_ratio(bm, "m_h1", "x")), 9)
    0.2
    """
    if n_sidebands is None:
        n_sidebands = 0
        while f"{carrier}_{modulator}_{n_sidebands + 1:+d}" in metrics.names:
            n_sidebands += 1
        if n_sidebands == 0:
            raise ParameterError("modulator", f"no sideband bands {carrier}_{modulator}_±k",
                                 "build sidebands for this carrier and modulator")
    total = 0.0
    for k in range(1, int(n_sidebands) + 1):
        lower, upper = _sideband_peaks(metrics, carrier, modulator, k)
        total = total + lower + upper
    with np.errstate(divide="ignore", invalid="ignore"):
        return total / metrics.peak_amplitude[..., metrics.index(carrier)]


def sideband_index(metrics, carrier, modulator):
    """Sideband index ``SI = (A_{c-1} + A_{c+1}) / 2`` [unit of the spectrum].

    The mean peak amplitude of the first-order sidebands about a carrier (Lebold et al. 2000).

    Examples
    --------
    >>> import numpy as np
    >>> names = ("m_h1", "m_h1_x_-1", "m_h1_x_+1")
    >>> bm = BandMetrics(names, np.array([2.0, 0.1, 0.3]), np.zeros(3), np.zeros(3))
    >>> round(float(sideband_index(bm, "m_h1", "x")), 9)
    0.2
    """
    lower, upper = _sideband_peaks(metrics, carrier, modulator, 1)
    return 0.5 * (lower + upper)
