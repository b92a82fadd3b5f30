"""Sensors: keyphases, encoders, noise at the SNR, housing modes and resampling."""


import numpy as np
import pytest

from rvfault.rig import sensors, transfer_path
from rvfault.dynamics.defects.fault_classes import FaultSpec, draw_equivalent_errors
from rvfault.dynamics.parts.kinematics import kinematics
from rvfault.dynamics.parts.parameters import paper_operating_point, reducer_example
from rvfault.dynamics.linear.solver import make_problem, simulate_problem
from rvfault.dynamics.linear.stability import startup_time


@pytest.fixture(scope="module")
def batch():
    d = reducer_example()
    op = paper_operating_point()
    errs = [draw_equivalent_errors(np.random.default_rng(u), FaultSpec(("pin_hole",), 3.0)) for u in range(2)]
    pr = make_problem(d, [op, op], errs)
    ts = startup_time(pr.matrices) + 0.03
    T = 5.0                      # > one output revolution (4.79 s) for the output keyphase
    res = simulate_problem(pr, ts + T + 0.01, 10240.0,
                           channels=sensors.required_groups(sensors.SENSOR_CHANNELS),
                           dtype=np.float32)
    k = kinematics(d.geometry, op.input_speed)
    return d, k, res, ts, T


def _measure(batch, fs=10240.0, snr=None, seed=0, **setup_kw):
    d, k, res, ts, T = batch
    setup = sensors.SensorSetup(fs=fs, snr_db=snr, **setup_kw)
    rngs = [np.random.default_rng([seed, r]) for r in range(2)] if snr is not None else None
    return sensors.measure(res, k, d.geometry, setup, sensors.SENSOR_CHANNELS, ts,
                           int(T * fs), rngs)


def test_encoders_and_keyphases_follow_the_kinematics(batch):
    d, k, res, ts, T = batch
    sig, info = _measure(batch)
    fs = info["fs"]
    assert abs(info["rate_error"]) < 1e-6
    assert all(x.dtype == np.float32 and x.shape == (2, int(T * fs)) for x in sig.values())
    # mean speeds equal the rigid ones. The output speed deviates by dTE/dt; with ~1 mrad of
    # output-period TE that is ω_H·1e-3 ≈ 1.3e-3 rad/s, not averaged out over one revolution
    np.testing.assert_allclose(sig["output_velocity"].mean(-1), k.output_speed, atol=2e-3)
    np.testing.assert_allclose(sig["input_speed"].mean(-1), k.input_speed, rtol=1e-6)
    pin = sensors.pulse_times(sig["keyphase_input"][0], fs)
    # one pulse per input revolution; spacing within one sample of 1/f_in
    np.testing.assert_allclose(np.diff(pin), 1 / k.input_hz, atol=1.0 / fs)
    assert abs(len(pin) - T * k.input_hz) <= 1
    assert len(sensors.pulse_times(sig["keyphase_output"][0], fs)) in (1, 2)
    # output angle = wrapped rigid angle + TE at the record's solver times
    t = info["t_start_s"] + np.arange(sig["output_angle"].shape[1]) / fs
    expect = np.mod(k.output_speed * t + sig["transmission_error"][0], 2 * np.pi)
    diff = np.angle(np.exp(1j * (sig["output_angle"][0] - expect)))
    assert np.max(np.abs(diff)) < 1e-5            # float32 of angles < 2π: 5e-7 rad


def test_noise_at_the_requested_snr_and_seeded(batch):
    clean, _ = _measure(batch)
    noisy, _ = _measure(batch, snr=20.0, seed=1)
    again, _ = _measure(batch, snr=20.0, seed=1)
    # the encoders' noise follows the reducer's TE, without the encoder's own eccentricity line
    reducer_te = _measure(batch, output_encoder_eccentricity=0.0)[0]["transmission_error"]
    for c in ("acc_housing_1", "transmission_error", "motor_torque"):
        np.testing.assert_array_equal(noisy[c], again[c])
        ref = reducer_te if c == "transmission_error" else clean[c]
        ratio = (noisy[c] - clean[c]).std(-1) / ref.std(-1)
        # 20 dB -> 0.1; the std estimate over 51,200 samples is good to ~0.3 %
        np.testing.assert_allclose(ratio, 0.1, rtol=0.02)
    np.testing.assert_array_equal(noisy["keyphase_input"], clean["keyphase_input"])


def test_housing_modes_resonate_at_their_frequencies():
    import scipy.signal as sig

    setup = sensors.SensorSetup()
    fs = 20000.0
    for sos, f0, m in zip(transfer_path._modal_sos(setup, fs), setup.mode_hz, setup.mode_mass):
        f = np.linspace(0.5 * f0, 1.5 * f0, 20001)
        _, h = sig.sosfreqz(sos, worN=f, fs=fs)
        # pre-warped bilinear: the peak lands on f0 (within the 0.3 % damping shift
        # sqrt(1 - 2ζ²)^-1 of an accelerance peak); peak height 1/(2ζ m)
        assert f[np.argmax(abs(h))] == pytest.approx(f0, rel=3e-3)


def test_sensor_rate_is_independent_of_the_solver_grid(batch):
    sig_a, info = _measure(batch, fs=8000.0)
    assert info["fs"] == 8000.0 and sig_a["acc_housing_1"].shape[1] == int(5.0 * 8000)
    up, down, err = sensors.resample_ratio(10757.37, 8000.0)
    assert abs(err) < 1e-6


def test_minimum_fs_and_unknown_channel(batch):
    d, k, res, ts, T = batch
    need = sensors.minimum_fs(k, 3)
    assert need == pytest.approx((3 * k.sun_planet_mesh_hz + 3 * k.crank_relative_hz) / 0.4)
    from rvfault.errors import ParameterError

    with pytest.raises(ParameterError, match="unknown sensor channel"):
        sensors.measure(res, k, d.geometry, sensors.SensorSetup(fs=8000.0), ["strain"], ts, 10)
    with pytest.raises(ParameterError, match="rngs"):
        sensors.measure(res, k, d.geometry, sensors.SensorSetup(fs=8000.0, snr_db=10.0),
                        ["acc_housing_1"], ts, 10)


def test_output_encoder_eccentricity_adds_its_order_one_line_to_angle_and_te(batch):
    # a single-readhead encoder with its scale e off the axis reads (e/R) sin(θ_out + φ) too much:
    # the TE channel is the reducer's TE plus that line, the same in the output angle
    d, k, res, ts, T = batch
    fs = 10240.0
    n = int(T * fs)
    kw = dict(channels=("transmission_error", "output_angle"), t_start=ts, n_samples=n)
    ideal, info = sensors.measure(res, k, d.geometry, sensors.SensorSetup(
        fs=fs, output_encoder_eccentricity=0.0), **kw)
    e, R, phi = 20e-6, 0.04, 0.7
    rig, _ = sensors.measure(res, k, d.geometry, sensors.SensorSetup(
        fs=fs, output_encoder_eccentricity=e, output_encoder_radius=R, output_encoder_phase=phi),
        **kw)
    t = info["t_start_s"] + np.arange(n) / fs
    theta = k.output_speed * t + ideal["transmission_error"][0].astype(float)
    line = (e / R) * np.sin(theta + phi)
    # float32 storage of a 1e-3 rad TE: 1e-10 rad
    np.testing.assert_allclose(rig["transmission_error"][0] - ideal["transmission_error"][0],
                               line, atol=1e-9)
    diff = np.angle(np.exp(1j * (rig["output_angle"][0] - ideal["output_angle"][0])))
    np.testing.assert_allclose(diff, line, atol=1e-6)     # float32 of angles < 2π: 5e-7 rad
    # the default is the measuring rig's: 62 arcsec of order 1 (rvfault.dynamics.checks.calibration)
    s = sensors.SensorSetup()
    assert abs(np.degrees(s.output_encoder_eccentricity / s.output_encoder_radius) * 3600
               - 62.0) < 1e-9
    with pytest.raises(Exception, match="output_encoder_radius"):
        sensors.SensorSetup(output_encoder_eccentricity=0.01, output_encoder_radius=0.05)
