"""The drive: PI speed loop of finite bandwidth, joint load, motor current, and its decoupling
from the elastic contact model."""

import math

import numpy as np
import pytest

from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.contact.statics import stage_stiffness
from rvfault.dynamics.drive.joint import (GRAVITY, JointLoad, Motor, motor_current, reducer_inertia,
                                    simulate_drive)
from rvfault.dynamics.presets import get_preset
from rvfault.dynamics.drive.profiles import Constant, SCurve, Sequence, Dwell, Sine
from rvfault.errors import ParameterError

P = get_preset("rv81")
SYS = contact_system(P.design, P.stage)
I = P.design.geometry.ratio
J_RED = reducer_inertia(SYS)


def test_constant_speed_and_load_is_a_steady_state():
    # the drive starts in steady state: speed = command, torque = load / i, to round-off
    load = JointLoad(constant=200.0)
    r = simulate_drive(Constant(1.0, 0.5), I, J_RED, Motor(), load, 0.5)
    assert np.abs(r.input_speed - I).max() < 1e-9 * I
    assert np.allclose(r.motor_torque, 200.0 / I, rtol=1e-9)


@pytest.mark.parametrize("ratio_to_fc", [0.1, 1.0, 10.0])
def test_speed_loop_has_the_pi_closed_loop_response(ratio_to_fc):
    # small sine of the joint at f = x·f_c, no load: measured/commanded speed amplitude is
    # |T(jω)| with T = (K_p s + K_i)/(J s² + K_p s + K_i), K_p = J ω_c, K_i = J ω_c²/4.
    # Over the last of 6 cycles (start-up transient decays at ≥ ω_c/4·0.5): within 2 %
    m = Motor(speed_bandwidth_hz=30.0)
    f = ratio_to_fc * 30.0
    prof = Sine(1e-3, f, 6)
    r = simulate_drive(prof, I, J_RED, m, JointLoad(), prof.duration, fs=max(4000.0, 80 * f))
    last = r.t > prof.duration * 5 / 6
    wc, w = 2 * math.pi * 30.0, 2 * math.pi * f
    s = 1j * w
    T = (wc * s + wc * wc / 4) / (s * s + wc * s + wc * wc / 4)
    amp = 0.5 * np.ptp(r.input_speed[last]) / (0.5 * np.ptp(r.command_speed[last]))
    assert abs(amp - abs(T)) < 0.02 * max(abs(T), 0.1), (amp, abs(T))


def test_measured_speed_differs_during_moves_and_settles_after():
    load = JointLoad(mass=60.0, arm=0.5, link_inertia=4.0, coulomb=15.0, viscous=5.0)
    prof = Sequence((SCurve(math.pi / 2, 1.2, 6.0, 60.0), Dwell(0.6)))
    r = simulate_drive(prof, I, J_RED, Motor(), load, prof.duration + 0.1, t_profile_start=0.1)
    err = r.command_speed - r.input_speed
    # during the move the lag is of order J a / K_p (a few % of the peak speed) ...
    assert np.abs(err).max() > 1e-3 * np.abs(r.command_speed).max()
    # ... and 0.5 s into the dwell (decay rate ≥ ω_c/4 = 47 /s: e^-23) the joint is at rest
    end = r.t > r.t[-1] - 0.05
    assert np.abs(r.input_speed[end]).max() < 1e-3
    # a speed loop holds no position: its integral state z = ∫(ω_cmd − Θ̇) carries the static
    # load (K_i z = T_L / i), so when gravity goes from m g l (0°) to 0 (90°) the joint ends
    # off by ΔT_L / (i² K_i); friction makes it creep further (the smoothed Coulomb term is a
    # 1500 N·m·s/rad damper near rest). Without friction: that offset, within 1 %
    r0 = simulate_drive(prof, I, J_RED, Motor(), JointLoad(mass=60.0, arm=0.5, link_inertia=4.0),
                        prof.duration + 0.1, t_profile_start=0.1)
    j = Motor().rotor_inertia + J_RED + 4.0 / I ** 2
    ki = j * (2 * math.pi * 30.0) ** 2 / 4
    offset = 60.0 * 0.5 * GRAVITY / (I ** 2 * ki)
    assert abs((r0.input_angle[-1] / I - math.pi / 2) - offset) < 0.01 * offset
    assert abs(r.input_angle[-1] / I - math.pi / 2) < 2 * offset
    # torque balance at rest: the motor holds gravity m g l cos(90°) = 0 plus what the
    # smoothed Coulomb term leaves at the residual speed: small against m g l / i = 3.6 N·m
    assert abs(r.motor_torque[-1]) < 0.02 * 60.0 * 0.5 * GRAVITY / I


def test_motor_current_lines_are_where_the_model_puts_them():
    # constant speed and torque: i_q = T/k_t plus lines at p, 2p and 6p times the rotation
    m = Motor()
    fs, n = 8192.0, 8192
    w = 2 * math.pi * 8.0                                # 8 rev/s: lines at 32, 64, 192 Hz
    t = np.arange(n) / fs
    iq = motor_current(np.full(n, 3.0), w * t, m)
    spec = np.abs(np.fft.rfft(iq)) * 2 / n
    f = np.fft.rfftfreq(n, 1 / fs)
    line = lambda hz: spec[np.argmin(np.abs(f - hz))]    # noqa: E731  (exact bins, 1 Hz apart)
    assert abs(spec[0] / 2 - 3.0 / m.torque_constant) < 1e-9
    assert abs(line(32.0) - m.offset_current) < 1e-9
    assert abs(line(64.0) - 0.5 * m.gain_mismatch * 3.0 / m.torque_constant) < 1e-9
    assert abs(line(192.0) - m.ripple_6th * m.rated_current) < 1e-9


def test_elastic_modes_lie_far_above_the_speed_loop():
    # the decoupling argument: the lowest elastic mode of the linearised contact system at
    # rated load (rv81: 1.6 kHz) lies far above the speed loop (default 30 Hz)
    k = stage_stiffness(SYS, P.rated_input_torque)
    B = np.asarray(SYS.disc_vectors)
    K = np.asarray(SYS.K_lin) + k * B.T @ B
    w2 = np.linalg.eigvals(K / np.asarray(SYS.J)[:, None]).real
    f_min = math.sqrt(w2[w2 > 1e-6 * w2.max()].min()) / (2 * math.pi)
    # (the motor spring holds the input in the elastic model); > 50× the loop's crossover
    assert f_min > 50 * Motor().speed_bandwidth_hz, f_min


@pytest.mark.slow
def test_contact_model_carries_the_drive_torque():
    # decoupling check: the contact model, driven by the drive's Θ_in, Θ̈_in and load history,
    # gives a coupling torque whose slow part equals the drive's T_m − J_rotor Θ̈ (the rigid
    # balance the loop assumed). 5 ms moving mean (removes the mesh ripple, ≥ 600 Hz here);
    # measured 2e-5 of the peak torque; 1e-3 leaves room for the elastic ripple that a 5 ms
    # mean leaves at the slowest mesh orders of the start of the move
    from rvfault.dynamics.contact.solver import simulate_contact

    load = JointLoad(mass=60.0, arm=0.5, link_inertia=4.0, coulomb=15.0, viscous=5.0,
                     angle_offset=0.3)
    prof = SCurve(0.5, 1.2, 8.0, 80.0)
    m = Motor()
    r = simulate_drive(prof, I, J_RED, m, load, 0.1 + prof.duration, t_profile_start=0.06)
    T_ref = P.rated_input_torque
    res = simulate_contact(system=SYS, input_torque=T_ref, duration=0.06 + prof.duration,
                           fs=10000.0, input_angle=r.angle, input_acceleration=r.acceleration,
                           load_scale=r.load_scale(T_ref), channels=("motor_torque",))
    win = 50
    mt = np.convolve(res.motor_torque[0, 0], np.ones(win) / win, mode="same")
    drive = np.interp(res.t, r.t, r.motor_torque - m.rotor_inertia * r.input_acceleration)
    drive = np.convolve(drive, np.ones(win) / win, mode="same")
    keep = (res.t > 0.06) & (res.t < res.t[-1] - 0.01)
    peak = np.abs(drive[keep]).max()
    assert np.abs(mt[keep] - drive[keep]).max() < 1e-3 * peak


def test_bad_drive_parameters_fail_clearly():
    with pytest.raises(ParameterError, match="speed_bandwidth_hz"):
        Motor(speed_bandwidth_hz=2000.0)
    with pytest.raises(ParameterError, match="load.mass"):
        JointLoad(mass=-1.0)


def test_payload_step_adds_its_gravity_and_inertia():
    # a 5 kg payload at 0.4 m picked up at t_p = 0.2 s while the joint holds θ_out = 30°:
    # after the loop settles the motor holds the payload's gravity torque too; its inertia
    # m_p l_p² (0.8 kg·m²) joins the link's
    from rvfault.dynamics.drive.profiles import Dwell

    load = JointLoad(mass=10.0, arm=0.3, angle_offset=math.radians(30), payload_mass=5.0,
                     payload_arm=0.4, payload_time=0.2)
    r = simulate_drive(Dwell(1.0), I, J_RED, Motor(), load, 1.0)
    before = r.motor_torque[(r.t > 0.1) & (r.t < 0.2)].mean()
    after = r.motor_torque[r.t > 0.9].mean()
    # the speed loop lets the joint sag by ΔT/(i K_i) (0.004 rad here): the gravity torques at
    # the measured angles; settled to e^-30 (decay ≥ ω_c/4 = 47 /s over 0.7 s): 1e-6 relative
    th0 = math.radians(30) + r.input_angle[(r.t > 0.1) & (r.t < 0.2)].mean() / I
    th1 = math.radians(30) + r.input_angle[-1] / I
    expect = ((10 * 0.3 + 5 * 0.4) * GRAVITY * math.cos(th1)
              - 10 * 0.3 * GRAVITY * math.cos(th0)) / I
    assert abs((after - before) - expect) < 1e-6 * expect
    assert th0 - th1 > 1e-3                              # the sag the loop leaves
    assert load.inertia(0.3) - load.inertia(0.1) == pytest.approx(5.0 * 0.4 ** 2)
