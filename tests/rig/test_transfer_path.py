"""Housing transfer path: forces -> accelerometers (rvfault.rig.transfer_path, issue 10 item 3).

Synthetic force inputs on an exactly periodic grid: every line sits on an FFT bin and the
analysis window holds whole periods, so a rectangular-window DFT gives line amplitudes with no
leakage (only float round-off and the start transient of the housing modes, which has decayed
by exp(-ζ ω t) < 1e-30 at the start of the analysis window).
"""

import math
import types

import numpy as np
import pytest

from rvfault.dynamics.stiffness.cycloid import cycloid_pin_stiffness
from rvfault.dynamics.parts.parameters import Geometry
from rvfault.rig import sensors, transfer_path

# grid rate [Hz]: 52 f_cm of the pattern test (f_cm = 390 Hz), so that its harmonics above the
# grid's Nyquist rate (the kinks where pins enter and leave the loaded zone make them decay only
# as 1/n²) alias onto harmonics again rather than between them
FS = 20280.0
T_SKIP, T_WIN = 0.5, 4.0   # transient skipped, analysis window (df = 0.25 Hz) [s]
G = Geometry()


def _grid():
    return np.arange(int((T_SKIP + T_WIN) * FS)) / FS


def _line(x, f):
    """Complex amplitude of the line at f [Hz] (on a bin) over the analysis window."""
    seg = np.asarray(x, float)[int(T_SKIP * FS):]
    k = int(round(f * T_WIN))
    assert abs(k - f * T_WIN) < 1e-9, "test frequency must sit on a bin"
    return 2.0 * np.fft.rfft(seg)[k] / seg.size


def _loads(n, n_discs=1, orders=4, mesh=None, pins=None, bearing=None, carrier=None):
    return transfer_path.HousingLoads(
        carrier_angle=np.zeros(n) if carrier is None else carrier,
        mesh_force=np.zeros((3, n)) if mesh is None else mesh,
        pin_moments=np.zeros((n_discs, orders, 2, n)) if pins is None else pins,
        main_bearing=np.zeros((2, n)) if bearing is None else bearing)


def test_modal_accelerance_at_resonance_is_one_over_two_zeta_m():
    # A(iω_i) = (1/m)(-ω²)/(2iζω²) = i/(2ζm): at resonance the force is balanced by the
    # damping force c·v alone (c = 2ζmω), so |a| = ω|v| = |u|/(2ζm). Pre-warping makes the
    # bilinear transform exact at ω_i: only round-off remains (rtol 1e-9).
    for f0, zeta, m in ((2400.0, 0.03, 4.0), (5000.0, 0.01, 2.5)):
        s = sensors.SensorSetup(mode_hz=(f0,), mode_damping=(zeta,), mode_mass=(m,))
        h = transfer_path.modal_accelerance(s, FS, [f0])[0]
        assert abs(h) == pytest.approx(1 / (2 * zeta * m), rel=1e-9)
        assert np.angle(h) == pytest.approx(np.pi / 2, abs=1e-9)    # +90°: velocity in phase
        # time domain: a steady 10 N sine at f0 -> 10/(2ζm); the window holds whole periods
        t = _grid()
        a = transfer_path.housing_acceleration(10.0 * np.sin(2 * np.pi * f0 * t), s, FS)
        assert abs(_line(a, f0)) == pytest.approx(10.0 / (2 * zeta * m), rel=1e-6)


def test_rotating_bearing_resultant_gives_a_line_at_its_rotation_frequency():
    t = _grid()
    f_rot, F0, alpha = 137.25, 800.0, 0.7
    bearing = F0 * np.stack([np.cos(2 * np.pi * f_rot * t), np.sin(2 * np.pi * f_rot * t)])
    amp = {}
    for axis in ("radial", "tangential"):
        s = sensors.SensorSetup(measuring_axis=axis, bearing_gain=0.6)
        u = transfer_path.housing_forces(_loads(t.size, bearing=bearing), s, [alpha])[0]
        a = transfer_path.housing_acceleration(u, s, FS)
        amp[axis] = _line(a, f_rot)
        # radial sees F0 cos(Ωt - α), tangential F0 sin(Ωt - α): g_mb F0 |A(Ω)| each
        expect = 0.6 * F0 * abs(transfer_path.modal_accelerance(s, FS, [f_rot])[0])
        assert abs(amp[axis]) == pytest.approx(expect, rel=1e-6)
        assert np.abs(np.fft.rfft(u[int(T_SKIP * FS):]))[1:].argmax() + 1 == f_rot * T_WIN
    # the tangential component lags the radial one by 90°
    lag = np.angle(amp["tangential"] / amp["radial"])
    assert lag == pytest.approx(-np.pi / 2, abs=1e-9)


def test_rotating_pin_load_is_seen_through_the_window():
    # one pin load F0 whose angle turns at f: C_m = F0 cos(m Ω t), S_m = F0 sin(m Ω t);
    # u(α) = F0 Σ_m w_m cos(m(Ωt - α)): a line at m f of amplitude w_m F0 (window-predicted)
    t = _grid()
    f, F0, alpha = 61.5, 1000.0, 1.1
    m = np.arange(4)[:, None]
    pins = np.zeros((1, 4, 2, t.size))
    pins[0, :, 0] = F0 * np.cos(m * 2 * np.pi * f * t)
    pins[0, :, 1] = F0 * np.sin(m * 2 * np.pi * f * t)
    s = sensors.SensorSetup()
    u = transfer_path.housing_forces(_loads(t.size, pins=pins), s, [alpha])[0]
    a = transfer_path.housing_acceleration(u, s, FS)
    for order in (1, 2, 3):
        assert abs(_line(u, order * f)) == pytest.approx(s.pin_window[order] * F0, rel=1e-9)
        expect = s.pin_window[order] * F0 * abs(transfer_path.modal_accelerance(s, FS, [order * f])[0])
        assert abs(_line(a, order * f)) == pytest.approx(expect, rel=1e-6)
    # the window's shape: w(0) = Σ w_m ≈ 1 at the sensor, ≈ exp(-2κ) = 0.018 opposite
    # (truncation at M = 3 leaves 0.0069)
    w = s.pin_window
    assert sum(w) == pytest.approx(math.exp(0.0), abs=0.02)
    assert abs(w[0] - w[1] + w[2] - w[3]) < 0.02


def _direct_pin_forces(beta, moment):
    """Ideal healthy pin forces at eccentric angle β, from cycloid_stiffness (independent)."""
    # cycloid_pin_stiffness measures the pin angle as γ_i - orbit: the same set of forces
    # mirrored; at orbit = -β that is the pattern β - γ_i of rvfault.rig.transfer_path
    cs = cycloid_pin_stiffness(G, moment=moment, orbit_angle=-beta)
    F = np.zeros(G.n_pins)
    F[(-np.asarray(cs.pins)) % G.n_pins] = cs.forces
    return F


def test_rigid_pattern_matches_the_healthy_load_distribution_and_balances_the_torque():
    gam = 2 * np.pi * np.arange(G.n_pins) / G.n_pins
    for beta, M in ((0.0, 600.0), (0.0371, 250.0), (2.5, 1200.0)):
        F = _direct_pin_forces(beta, M)
        z = transfer_path.pin_moments_from_disc_moment(G, [M], [beta])[..., 0]
        for m in range(4):
            expect = [np.sum(F * np.cos(m * gam)), np.sum(F * np.sin(m * gam))]
            # table interpolation (2048 steps per pin pitch): < 1e-6 of Σ F
            np.testing.assert_allclose(z[m], expect, atol=1e-6 * F.sum())
        # torque of the pin forces on the disc about its centre, from the vectors: pin i
        # pushes the disc along (P - c_i)/|P - c_i|, P = e z_p ê the pitch point
        e_hat = np.array([np.cos(beta), np.sin(beta)])
        centre, pitch = G.eccentricity * e_hat, G.eccentricity * G.n_pins * e_hat
        pin = G.pin_circle_radius * np.stack([np.cos(gam), np.sin(gam)], 1)
        n = (pitch - pin) / np.linalg.norm(pitch - pin, axis=1, keepdims=True)
        r = pitch - centre
        torque = np.sum(F * (r[0] * n[:, 1] - r[1] * n[:, 0]))
        assert torque == pytest.approx(M, rel=1e-9), "pins of positive arm drive the output"
        # the resultant on the housing is the vector sum of the opposite forces
        R = transfer_path.pin_resultant_from_disc_moment(G, [M], [beta])[:, 0]
        np.testing.assert_allclose(R, -(F[:, None] * n).sum(0), atol=1e-6 * F.sum())


def test_even_pin_count_puts_the_two_discs_in_phase():
    # z_p = 40 even: disc 2's eccentric at β + π meets an identical pin pattern (shifted by
    # 20 pins), so Z_2m = (-1)^m Z_1m: odd orders cancel between equally loaded discs
    beta = np.linspace(0.0, 0.4, 57)
    z1 = transfer_path.pin_moments_from_disc_moment(G, np.full(57, 500.0), beta)
    z2 = transfer_path.pin_moments_from_disc_moment(G, np.full(57, 500.0), beta + np.pi)
    for m in range(4):
        np.testing.assert_allclose(z2[m], (-1) ** m * z1[m], atol=1e-6 * z1[0, 0].max())
    R1 = transfer_path.pin_resultant_from_disc_moment(G, np.full(57, 500.0), beta)
    R2 = transfer_path.pin_resultant_from_disc_moment(G, np.full(57, 500.0), beta + np.pi)
    np.testing.assert_allclose(R1 + R2, 0.0, atol=1e-6 * np.abs(R1).max())


def test_pin_pattern_repeating_at_the_cycloid_mesh_frequency_gives_lines_at_its_harmonics():
    t = _grid()
    f_h = 0.25                                   # output [Hz]: every line below sits on a bin
    zg, zp = G.cycloid_teeth, G.n_pins
    f_cm = zp * zg * f_h                         # 390 Hz
    beta = -2 * np.pi * zg * f_h * t             # eccentric turns backwards at z_g f_H
    M = 600.0
    pins = transfer_path.pin_moments_from_disc_moment(G, np.full(t.size, M), beta)[None]
    # m = 0 only (the sum of the normal forces): pure f_cm harmonics
    s0 = sensors.SensorSetup(pin_window=(1.0,))
    u0 = transfer_path.housing_forces(_loads(t.size, pins=pins), s0, [0.3])[0]
    a0 = transfer_path.housing_acceleration(u0, s0, FS)
    spec = np.abs(np.fft.rfft(a0[int(T_SKIP * FS):]))
    k_cm = int(f_cm * T_WIN)
    on = np.zeros(spec.size, bool)
    on[::k_cm] = True
    on[0] = False
    # off-harmonic content: interpolation round-off only (< 1e-6 of the harmonics' energy)
    assert np.sum(spec[~on][1:] ** 2) < 1e-6 * np.sum(spec[on] ** 2)
    # fundamental amplitude of Σ F_i from the independent per-pin forces at the grid's 52
    # phases per pin pitch (the same sampling, hence the same aliasing, as the grid); what
    # remains is the table's linear interpolation error, O(h²) with h = 1/2048 of a pitch:
    # 3e-8 measured, 1e-6 allowed
    b = -np.arange(52) / 52 * 2 * np.pi / zp
    total = np.array([_direct_pin_forces(x, M).sum() for x in b])
    c1 = 2 * abs(np.fft.fft(total)[1]) / b.size
    assert abs(_line(u0, f_cm)) == pytest.approx(c1, rel=1e-6)
    # the full window: every line at m z_g f_H + n f_cm, the rotation of order m of the pattern
    s = sensors.SensorSetup()
    u = transfer_path.housing_forces(_loads(t.size, pins=pins), s, [0.3])[0]
    spec = np.abs(np.fft.rfft(u[int(T_SKIP * FS):]))
    top = np.argsort(spec[1:])[-12:] + 1
    for k in top:
        f = k / T_WIN
        ok = any(abs(((f - m * zg * f_h) / f_cm) - round((f - m * zg * f_h) / f_cm)) < 1e-9
                 or abs(((f + m * zg * f_h) / f_cm) - round((f + m * zg * f_h) / f_cm)) < 1e-9
                 for m in range(4))
        assert ok, f"line at {f} Hz is not m z_g f_H + n f_cm"


def test_planet_passing_sidebands_around_the_mesh_frequency():
    t = _grid()
    f_h, f_sp, N = 0.5, 600.0, 3
    theta = 2 * np.pi * f_h * t
    mesh = np.tile(1000.0 + 50.0 * np.cos(2 * np.pi * f_sp * t), (N, 1))
    s = sensors.SensorSetup(window_m1=0.5, window_mN=0.3)
    u = transfer_path.housing_forces(_loads(t.size, mesh=mesh, carrier=theta), s, [0.4])[0]
    # equal planets: Σ_j w_p(θ + 2πj/N - α) F = N F (1 + m_N cos N(θ - α)): a carrier of N·50 N
    # at f_sp, sidebands m_N N 50 / 2 at f_sp ± N f_H, nothing at f_sp ± f_H
    assert abs(_line(u, f_sp)) == pytest.approx(N * 50.0, rel=1e-6)
    for sb in (f_sp - N * f_h, f_sp + N * f_h):
        assert abs(_line(u, sb)) == pytest.approx(0.3 * N * 50.0 / 2, rel=1e-5)
    assert abs(_line(u, f_sp + f_h)) < 1e-4 * N * 50.0          # float32 cosines: ~1e-6
    # planet 1 carries 20 % more mesh fluctuation: m_1 sidebands at f_sp ± f_H appear,
    # amplitude m_1 · 10 N / 2
    mesh[1] = 1000.0 + 60.0 * np.cos(2 * np.pi * f_sp * t)
    u = transfer_path.housing_forces(_loads(t.size, mesh=mesh, carrier=theta), s, [0.4])[0]
    assert abs(_line(u, f_sp + f_h)) == pytest.approx(0.5 * 10.0 / 2, rel=1e-4)
    # through the modes the sideband ratio is kept up to |A| across 3 f_H = 1.5 Hz
    a = transfer_path.housing_acceleration(u, s, FS)
    ratio = abs(_line(a, f_sp + N * f_h)) / abs(_line(a, f_sp))
    A = transfer_path.modal_accelerance(s, FS, [f_sp, f_sp + N * f_h])
    assert ratio == pytest.approx(abs(_line(u, f_sp + N * f_h)) / abs(_line(u, f_sp))
                                  * abs(A[1] / A[0]), rel=1e-6)


def _contact_result(n_t, fs, pin=0.0, bearing=0.0, mesh=0.0):
    """A stand-in for a pin-resolved contact result (the names of INTERFACE_NOTES.md)."""
    names = ("input_shaft", "disc1_revolution", "disc2_revolution", "carrier")
    return types.SimpleNamespace(
        t=np.arange(n_t) / fs, fs=fs, dof_names=names,
        angle=np.zeros((1, 4, n_t), np.float32), velocity=np.zeros((1, 4, n_t), np.float32),
        transmission_error=np.zeros((1, 1, n_t), np.float32),
        motor_torque=np.zeros((1, 1, n_t), np.float32),
        mesh_force=np.full((1, 3, n_t), mesh, np.float32),
        pin_load_moments=np.full((1, 2, 4, 2, n_t), pin, np.float32),
        pin_force_resultant=np.zeros((1, 2, 2, n_t), np.float32),
        main_bearing_force=np.full((1, 2, n_t), bearing, np.float32))


def test_zero_forces_give_zero_acceleration_and_noise_only_when_asked():
    from rvfault.dynamics.parts.kinematics import kinematics

    k = kinematics(G, 158.65)
    res = _contact_result(20000, 20000.0)
    ch = ["acc_housing_1", "acc_housing_2"]
    sig, _ = sensors.measure(res, k, G, sensors.SensorSetup(fs=8000.0), ch, 0.1, 4000)
    for c in ch:
        assert np.all(sig[c] == 0.0)
    # constant forces: the accelerance has a double zero at DC, and the first value is
    # subtracted before the modes: still exactly zero
    # (a constant mesh force would not do: the planets carry it past the sensor at N f_H)
    res = _contact_result(20000, 20000.0, pin=3000.0, bearing=500.0)
    sig, _ = sensors.measure(res, k, G, sensors.SensorSetup(fs=8000.0), ch, 0.1, 4000)
    assert all(np.all(sig[c] == 0.0) for c in ch)
    # noise: the SNR part is relative to the (zero) signal; the floor is what remains
    setup = sensors.SensorSetup(fs=8000.0, snr_db=30.0, accelerometer_noise=2e-3)
    sig, _ = sensors.measure(res, k, G, setup, ch, 0.1, 4000, [np.random.default_rng(3)])
    for c in ch:
        # std of 4000 Gaussian samples: relative standard error 1/sqrt(2·4000) = 1.1 %; 5 σ
        assert sig[c].std() == pytest.approx(2e-3, rel=0.056)
    assert sensors.required_groups(ch, contact=True) == (
        "mesh_force", "transmission_error", "pin_load_moments", "main_bearing_force")


def test_contact_result_with_too_few_moment_orders_is_refused():
    from rvfault.dynamics.parts.kinematics import kinematics
    from rvfault.errors import ParameterError

    res = _contact_result(20000, 20000.0)
    res.pin_load_moments = res.pin_load_moments[:, :, :2]
    with pytest.raises(ParameterError, match="pin_window"):
        sensors.measure(res, kinematics(G, 158.65), G, sensors.SensorSetup(fs=8000.0),
                        ["acc_housing_1"], 0.1, 4000)


def test_pin_ripple_is_gone_and_paper_result_main_bearing_balances():
    with pytest.raises(TypeError, match="pin_ripple"):
        sensors.SensorSetup(pin_ripple=(0.02, 0.01))
    assert not hasattr(sensors.SensorSetup(), "pin_ripple")
    # a paper-linear stand-in with equal disc moments and equal planet forces: the two discs'
    # resultants cancel (even z_p, eccentrics half a turn apart) and so do three equal
    # planet forces 120° apart: the main bearing carries nothing (round-off of 1e-6·|R|)
    from rvfault.dynamics.parts.kinematics import kinematics

    k = kinematics(G, 158.65)
    n_t = 5000
    names = ("input_shaft", "disc1_revolution", "disc2_revolution", "carrier")
    res = types.SimpleNamespace(
        t=np.arange(n_t) / 20000.0, fs=20000.0, dof_names=names,
        angle=np.zeros((1, 4, n_t)), transmission_error=np.zeros((1, 1, n_t)),
        mesh_force=np.full((1, 3, n_t), 400.0), cycloid_moment=np.full((1, 2, n_t), 625.0))
    loads = transfer_path.housing_loads(res, 0, k, G)
    R = transfer_path.pin_resultant_from_disc_moment(G, [625.0], [0.0])
    assert np.abs(loads.main_bearing).max() < 1e-6 * np.abs(R).max()
    # unequal disc moments: the bearing carries the difference of the two resultants
    res.cycloid_moment[0, 1] = 525.0
    loads = transfer_path.housing_loads(res, 0, k, G)
    mag = np.hypot(*loads.main_bearing)
    R100 = np.hypot(*transfer_path.pin_resultant_from_disc_moment(G, [100.0], [0.0]))[0]
    np.testing.assert_allclose(mag, R100, rtol=2e-3)     # |H| ripples 0.14 % over a pin pitch


def test_contact_result_without_pin_moments_uses_the_rigid_pattern_and_its_own_bearing():
    # the contact solver may give disc moments and its main bearing reaction (named
    # ``main_bearing``) but no per-pin moments: pins by the rigid pattern, bearing as given
    from rvfault.dynamics.parts.kinematics import kinematics

    k = kinematics(G, 158.65)
    n_t = 5000
    names = ("input_shaft", "disc1_revolution", "disc2_revolution", "carrier")
    rng = np.random.default_rng(0)
    given = rng.normal(size=(1, 2, n_t))
    res = types.SimpleNamespace(
        t=np.arange(n_t) / 20000.0, fs=20000.0, dof_names=names,
        angle=np.zeros((1, 4, n_t)), transmission_error=np.zeros((1, 1, n_t)),
        mesh_force=np.full((1, 3, n_t), 400.0), cycloid_moment=np.full((1, 2, n_t), 625.0),
        main_bearing=given)
    loads = transfer_path.housing_loads(res, 0, k, G)
    np.testing.assert_array_equal(loads.main_bearing, given[0])
    beta = transfer_path.eccentric_angles(k, G, res.t, np.zeros(n_t), np.zeros((2, n_t)))
    np.testing.assert_allclose(loads.pin_moments[1],
                               transfer_path.pin_moments_from_disc_moment(G, res.cycloid_moment[0, 1],
                                                                    beta[1]), rtol=0, atol=1e-9)


@pytest.mark.parametrize("kw, key", [
    ({"measuring_axis": "axial"}, "sensors.measuring_axis"),
    ({"pin_window": ()}, "sensors.pin_window"),
    ({"pin_window": (1.0, float("nan"))}, "sensors.pin_window"),
    ({"bearing_gain": -1.0}, "sensors.bearing_gain"),
    ({"accelerometer_noise": -1e-3}, "sensors.accelerometer_noise"),
    ({"mode_damping": (0.03, 0.03, 1.5)}, "sensors.mode_damping"),
])
def test_setup_errors_name_the_field(kw, key):
    from rvfault.errors import ParameterError

    with pytest.raises(ParameterError) as info:
        sensors.SensorSetup(**kw)
    assert info.value.what == key
