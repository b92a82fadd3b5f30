"""Band names and centres against hand numbers; band metrics on an analytic AM spectrum."""

import math

import numpy as np
import pytest

from rvfault.signal.bands import (Band, BandMetrics, band_half_width, band_metrics,
                                  characteristic_bands, sideband_energy_ratio, sideband_index)
from rvfault.errors import ParameterError
from rvfault.dynamics.parts.parameters import Geometry
from rvfault.signal.spectra import amplitude_spectrum

RPM = 1515.0
OMEGA = RPM * 2 * math.pi / 60

# Hand numbers for the default geometry (z1=21, z2=63, z_p=40, z_g=39, 3 cranks), 1515 rpm:
F_IN = 1515 / 60                 # 25.25 Hz
F_H = F_IN / 121                 # output 0.20868 Hz (i = 1 + 3·40 = 121)
F_CR = 40 * F_H                  # crank relative to carrier 8.3471 Hz
F_CP = 39 * F_CR                 # cycloid-pin mesh 325.537 Hz
F_SP = 21 * (F_IN - F_H)         # sun-planet mesh 525.868 Hz (= 63 f_cr)


@pytest.fixture(scope="module")
def bands():
    return {b.name: b for b in characteristic_bands(Geometry(), OMEGA)}


def test_centres_against_hand_numbers(bands):
    # Rounded figures of issue 4 (1515 rpm: cycloid mesh 325.5 Hz, crank 8.35 Hz, output
    # 0.2087 Hz) to their printed digits, and exact combinations to round-off.
    assert round(bands["cycloid_mesh_h1"].centre_hz, 1) == 325.5
    assert round(bands["small_period_error_h1"].centre_hz, 2) == 8.35
    assert round(bands["large_period_error_h1"].centre_hz, 4) == 0.2087
    hand = {
        "cycloid_mesh_h1": F_CP,
        "cycloid_mesh_h1_crank_-2": F_CP - 2 * F_CR,
        "cycloid_mesh_h3_planet_pass_+1": 3 * F_CP + 3 * F_H,
        "cycloid_mesh_h2_pin_pass_-1": 2 * F_CP - 39 * F_H,
        "sun_mesh_h1": F_SP,
        "sun_mesh_h2_output_+1": 2 * F_SP + F_H,
        "sun_mesh_h1_crank_+2": F_SP + 2 * F_CR,
        "pin_fault_h1": 39 * F_H,
        "sun_tooth_fault_h2": 2 * 3 * (F_IN - F_H),
        "cycloid_lobe_fault_h1": F_CR,
    }
    for name, f in hand.items():
        assert bands[name].centre_hz == pytest.approx(f, rel=1e-12), name
    assert bands["sun_mesh_h1"].centre_hz == pytest.approx(63 * F_CR, rel=1e-12)
    b = bands["cycloid_mesh_h1_crank_-2"]
    assert (b.family, b.source, b.harmonic, b.modulator, b.order) == \
        ("sideband", "cycloid_mesh", 2 - 1, "crank", -2)


def test_band_count_families_and_fmax():
    bs = characteristic_bands(Geometry(), OMEGA)
    # 2 meshes × 3 harmonics × (1 + 4 modulators × 2 sides × 2 orders) + 3 harmonics × (2 error
    # + 4 fault + 8 bearing frequencies)
    assert len(bs) == 2 * 3 * (1 + 16) + 3 * (2 + 4 + 8)
    assert len({b.name for b in bs}) == len(bs)
    only = characteristic_bands(Geometry(), OMEGA, families=("mesh",), fmax=900.0)
    assert [b.name for b in only] == ["sun_mesh_h1", "cycloid_mesh_h1", "cycloid_mesh_h2"]
    with pytest.raises(ParameterError, match="modulator"):
        characteristic_bands(Geometry(), OMEGA, modulators=("belt",))


def test_half_width_from_speed_tolerance_and_resolution():
    # 1 % speed on 325.5 Hz = 3.255 Hz, plus 2 lines of 0.1 Hz (fs/n = 4096/40960)
    assert band_half_width(F_CP, 0.01, fs=4096.0, n=40960) == pytest.approx(
        0.01 * F_CP + 0.2, rel=1e-12)
    assert band_half_width(100.0, 0.0) == 0.0
    bs = characteristic_bands(Geometry(), OMEGA, fs=4096.0, n=40960, speed_tolerance=0.002)
    for b in bs:
        assert b.half_width_hz == pytest.approx(0.002 * b.centre_hz + 0.2)
    with pytest.raises(ParameterError):
        Band("x", -1.0, 1.0)


def _hann_response(delta, n):
    """Hann window response at δ lines off a line centre, relative to the centre."""
    w = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)
    return abs(np.sum(w * np.exp(-2j * np.pi * delta * np.arange(n) / n))) / w.sum()


def test_band_metrics_recover_am_sidebands_within_one_percent():
    # Cycloid mesh carrier (1.0) with crank sidebands ±1 (0.2, 0.15) and ±2 (0.05, 0.04), 10 s
    # at 4096 Hz: lines every 0.1 Hz, the components off the lines by δ. Each band's peak
    # divided by the Hann response at its δ must give the amplitude within 1 % (issue 4);
    # leakage between components 83 lines apart is < 1e-5. Band power must give a²/2 within
    # 1 %: ±(3.3 Hz + 2 lines) holds > 99.9 % of a Hann line's energy.
    fs, n = 4096.0, 40960
    t = np.arange(n) / fs
    comps = {0: 1.0, -1: 0.2, 1: 0.15, -2: 0.05, 2: 0.04}
    x = sum(a * np.cos(2 * np.pi * (F_CP + k * F_CR) * t + 0.3 * k) for k, a in comps.items())
    f, A = amplitude_spectrum(x, fs)
    bs = characteristic_bands(Geometry(), OMEGA, n_harmonics=1, modulators=("crank",),
                              families=("mesh", "sideband"), fs=fs, n=n)
    bs = [b for b in bs if b.source == "cycloid_mesh"]
    m = band_metrics(f, A, bs)
    for k, a in comps.items():
        name = "cycloid_mesh_h1" if k == 0 else f"cycloid_mesh_h1_crank_{k:+d}"
        i = m.index(name)
        fc = F_CP + k * F_CR
        delta = fc / (fs / n) - round(fc / (fs / n))
        assert abs(m.peak_frequency[i] - fc) <= fs / n, name          # within one line
        np.testing.assert_allclose(m.peak_amplitude[i] / _hann_response(delta, n), a,
                                   rtol=0.01, err_msg=name)
        np.testing.assert_allclose(m.band_power[i], a * a / 2, rtol=0.01, err_msg=name)
    # SER and SI from the scalloping-free amplitudes are checked on exact numbers below; here
    # they must agree with the peaks they are built from.
    pk = {n_: m.peak_amplitude[m.index(n_)] for n_ in m.names}
    ser = sideband_energy_ratio(m, "cycloid_mesh_h1", "crank")
    expect = sum(pk[f"cycloid_mesh_h1_crank_{k:+d}"] for k in (-2, -1, 1, 2)) / pk[
        "cycloid_mesh_h1"]
    assert ser == pytest.approx(expect)
    assert sideband_index(m, "cycloid_mesh_h1", "crank") == pytest.approx(
        0.5 * (pk["cycloid_mesh_h1_crank_-1"] + pk["cycloid_mesh_h1_crank_+1"]))
    d = m.to_dict()
    assert len(d) == 3 * len(m.names) and "cycloid_mesh_h1_crank_-2_band_power" in d


def test_band_metrics_2d_and_narrow_band_uses_nearest_line():
    f = np.arange(11.0)
    A = np.stack([np.eye(11)[3], 2 * np.eye(11)[7]])
    m = band_metrics(f, A, [Band("a", 3.2, 0.05), Band("b", 6.0, 1.5)], enbw=1.0)
    np.testing.assert_array_equal(m.peak_amplitude, [[1.0, 0.0], [0.0, 2.0]])
    np.testing.assert_array_equal(m.peak_frequency[1], [3.0, 7.0])
    np.testing.assert_allclose(m.band_power, [[0.5, 0.0], [0.0, 2.0]])


def test_ser_and_si_exact_and_missing_band():
    names = ("c", "c_m_-1", "c_m_+1", "c_m_-2", "c_m_+2")
    bm = BandMetrics(names, np.array([[2.0, 0.2, 0.4, 0.1, 0.1]]), np.zeros((1, 5)),
                     np.zeros((1, 5)))
    assert sideband_energy_ratio(bm, "c", "m")[0] == pytest.approx(0.4)
    assert sideband_energy_ratio(bm, "c", "m", n_sidebands=1)[0] == pytest.approx(0.3)
    assert sideband_index(bm, "c", "m")[0] == pytest.approx(0.3)
    with pytest.raises(ParameterError, match="no band"):
        sideband_index(bm, "c", "q")
