"""Rigid-body inertia and load histories in the contact solver (varying speed, issue 12 hook)."""

import math

import numpy as np
import pytest

from rvfault.dynamics.contact.model import contact_system, rigid_body_mode
from rvfault.dynamics.contact.solver import constant_speed, simulate_contact
from rvfault.dynamics.contact.reference import simulate_contact_reference
from rvfault.dynamics.parts.parameters import paper_operating_point
from rvfault.errors import ParameterError

SYS = contact_system()
OP = paper_operating_point()


def test_rigid_body_mode_is_the_kinematics():
    rho = rigid_body_mode(SYS)
    g = SYS.geometry
    # the null vector of every element: the carrier and discs turn at 1/i, the sun with the input
    assert np.allclose(rho[SYS.index("carrier")], 1 / g.ratio, rtol=1e-9)
    assert np.allclose(rho[SYS.index("sun")], 1.0, rtol=1e-9)
    K = SYS.K_lin - SYS.motor_stiffness * np.outer(SYS.motor_vector, SYS.motor_vector)
    # K ρ vanishes to round-off of the largest stiffness times |ρ|
    assert np.abs(K @ rho).max() < 1e-9 * np.abs(K).max()


def test_constant_acceleration_motor_torque_is_load_plus_reflected_inertia():
    # Θ̈ constant: the motor supplies T_in + J_eff Θ̈, J_eff = Σ J_i ρ_i² (energy balance of the
    # rigid motion); a 2000 rad/s² run-up is 13 % of rated torque for the paper reducer
    alpha = 2000.0
    w0 = OP.input_speed
    angle = lambda t: w0 * np.asarray(t) + 0.5 * alpha * np.asarray(t) ** 2   # noqa: E731
    r = simulate_contact(system=SYS, duration=0.06, input_angle=angle,
                         input_acceleration=lambda t: alpha + 0 * np.asarray(t),
                         channels=("motor_torque",), fs=20000.0)
    rho = rigid_body_mode(SYS)
    j_eff = float(np.sum(SYS.J * rho ** 2))
    tail = r.motor_torque[0, 0, r.t > 0.03]        # after the start-up ringing (30 ms)
    expected = OP.input_torque + j_eff * alpha
    # mesh-stiffness ripple averages out over the 30 ms (about 500 mesh periods): 0.5 %
    assert abs(tail.mean() - expected) < 5e-3 * expected
    # and without the inertia term the motor would carry only the load
    r0 = simulate_contact(system=SYS, duration=0.06, input_angle=angle,
                          input_acceleration=lambda t: 0 * np.asarray(t),
                          channels=("motor_torque",), fs=20000.0)
    assert abs(r0.motor_torque[0, 0, r.t > 0.03].mean() - OP.input_torque) < 5e-3 * expected


def test_finite_difference_acceleration_equals_the_given_one():
    # the default Θ̈ (second differences of Θ_in on the step grid) is exact for a parabola up to
    # round-off: θ ~ 10 rad, h = 25 µs -> 1e-15·10/h² ≈ 2e-5 rad/s², negligible against 2000
    alpha = 2000.0
    angle = lambda t: 150.0 * np.asarray(t) + 0.5 * alpha * np.asarray(t) ** 2   # noqa: E731
    kw = dict(system=SYS, duration=0.01, input_angle=angle, channels=("mesh_force",))
    a = simulate_contact(**kw)
    b = simulate_contact(**kw, input_acceleration=lambda t: alpha + 0 * np.asarray(t))
    assert np.allclose(a.mesh_force, b.mesh_force, rtol=0, atol=1e-6 * np.abs(b.mesh_force).max())


def test_load_history_scales_the_load_and_bad_histories_fail_clearly():
    # a load that doubles: the mean mesh force doubles after the transient (linear in the load
    # to the pins' Hertz non-linearity, which the mean mesh force does not see: torque balance)
    r = simulate_contact(system=SYS, duration=0.03, load_scale=lambda t: 2.0 + 0 * np.asarray(t),
                         channels=("mesh_force",))
    r1 = simulate_contact(system=SYS, duration=0.03, channels=("mesh_force",))
    assert abs(r.mesh_force.mean() / r1.mesh_force.mean() - 2.0) < 1e-3
    with pytest.raises(ParameterError, match="load_scale"):
        simulate_contact(system=SYS, duration=0.001, load_scale=lambda t: np.nan * t)
    with pytest.raises(ParameterError, match="input_acceleration"):
        simulate_contact(system=SYS, duration=0.001, input_acceleration=lambda t: 1.0)


@pytest.mark.slow
def test_accelerating_run_against_the_scipy_reference():
    # 5 ms of a 2000 rad/s² run-up with a load ramp, fast solver against Radau (rtol 1e-9) on the
    # same equations from the same (quasi-static, hence ringing) start: the dynamic parts within
    # 1 %. The start-up ringing of the 5-11 kHz modes needs h = 6.25 µs (substeps 4 at 40 kHz);
    # at 25 µs it is 5 % of this small dynamic part (the step-convergence table of the module)
    alpha, w0 = 2000.0, OP.input_speed
    angle = lambda t: w0 * np.asarray(t) + 0.5 * alpha * np.asarray(t) ** 2   # noqa: E731
    acc = lambda t: alpha + 0 * np.asarray(t)                                   # noqa: E731
    ls = lambda t: 1.0 + 20.0 * np.asarray(t)                                   # noqa: E731
    fs, dur = 40000.0, 0.005
    fast = simulate_contact(system=SYS, duration=dur, fs=fs, substeps=4, input_angle=angle,
                            input_acceleration=acc, load_scale=ls,
                            channels=("mesh_force", "motor_torque"))
    ref, _ = simulate_contact_reference(SYS, OP.input_torque, None, fast.t, input_angle=angle,
                                        input_acceleration=acc, load_scale=ls)
    for name in ("mesh_force", "motor_torque"):
        x, y = getattr(fast, name), getattr(ref, name)
        dyn = y - y.mean(axis=-1, keepdims=True)
        assert math.sqrt(np.mean((x - y) ** 2) / np.mean(dyn ** 2)) < 0.01, name
