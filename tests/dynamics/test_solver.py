"""The fast propagator solver against scipy's solve_ivp, and the solvers' input checks."""

import numpy as np
import pytest

from rvfault.dynamics.checks.timing import dynamic_rel_error, random_units
from rvfault.errors import ParameterError
from rvfault.dynamics.parts.parameters import OperatingPoint, paper_operating_point, reducer_example
from rvfault.dynamics.linear.solver import (make_problem, max_stable_rk4_step, simulate,
                                     simulate_explicit, simulate_problem, simulate_reference)
from rvfault.dynamics.linear.stability import startup_time


@pytest.fixture(scope="module")
def problem():
    return make_problem(reducer_example(), paper_operating_point(), random_units(2, seed=3))


@pytest.fixture(scope="module")
def fast(problem):
    return simulate_problem(problem, duration=0.02)


def test_fast_solver_matches_tight_reference(problem, fast):
    ref, _ = simulate_reference(problem, fast.t, method="DOP853", rtol=1e-9)
    # the accuracy target: dynamic mesh force within 0.5 % rms of the reference;
    # the propagators are exact up to Magnus-4 error, measured here at ~1e-4
    err = dynamic_rel_error(fast.mesh_force, ref.mesh_force)
    assert err < 5e-3, f"fast vs solve_ivp(rtol=1e-9): {err:.2e}"
    # states: the full signal (dominated by the static wind-up) agrees to ~1e-7 relative
    np.testing.assert_allclose(fast.angle, ref.angle, rtol=0, atol=1e-6 * np.abs(ref.angle).max())
    np.testing.assert_allclose(fast.cycloid_moment, ref.cycloid_moment, rtol=1e-6)


def test_batch_equals_single_runs(problem, fast):
    # runs of a batch are independent: simulating run 1 alone gives the same numbers
    single = make_problem(reducer_example(), paper_operating_point(), problem.errors[1:])
    one = simulate_problem(single, duration=0.02)
    np.testing.assert_allclose(one.mesh_force[0], fast.mesh_force[1], rtol=1e-12, atol=1e-9)


def test_acceleration_is_derivative_of_velocity(fast):
    # central difference of the velocity vs the equation-of-motion acceleration, on a smooth,
    # slow DOF (the carrier): the difference error is O((omega h)^2/6) ~ 1 % at the 833 Hz mode
    i = fast.dof_names.index("carrier")
    v = fast.velocity[0, i]
    dv = (v[2:] - v[:-2]) * fast.fs / 2
    a = fast.acceleration[0, i, 1:-1]
    assert np.sqrt(np.mean((dv - a) ** 2)) < 0.02 * np.sqrt(np.mean(a ** 2))


def test_means_follow_torque_balance():
    d, op = reducer_example(), paper_operating_point()
    p = make_problem(d, op, random_units(1))
    settle = startup_time(p.matrices)
    r = simulate_problem(p, duration=settle + 0.5)
    keep = r.t > settle
    g = d.geometry
    # 0.5 s is not a whole number of error periods, so the window mean keeps part of the
    # errors' quasi-static ripple (~1e-4 of the mean): 1e-3 bounds it with margin
    assert r.mesh_force[0][:, keep].mean() == pytest.approx(
        op.input_torque / (3 * g.sun_base_radius), rel=1e-3)
    assert r.motor_torque[0, 0, keep].mean() == pytest.approx(op.input_torque, rel=1e-3)
    assert r.cycloid_moment[0][:, keep].sum(axis=0).mean() == pytest.approx(
        39 * 3 * op.input_torque, rel=1e-3)


def test_output_grid_and_channels():
    r = simulate(reducer_example(), paper_operating_point(), duration=0.01, fs=12000,
                 channels=("transmission_error",), dtype=np.float32)
    assert r.fs >= 12000 and r.mesh_force is None
    assert r.transmission_error.dtype == np.float32
    assert r.t[-1] == pytest.approx(0.01, abs=1 / r.fs)
    cols = r.channels(0)
    assert list(cols) == ["t_s", "transmission_error_rad"]
    assert all(len(v) == len(r.t) for v in cols.values())


def test_zero_load_zero_error_is_at_rest():
    op = OperatingPoint(input_speed=paper_operating_point().input_speed, input_torque=0.0)
    from rvfault.dynamics.defects.error_sources import ManufacturingErrors

    r = simulate(reducer_example(), op, ManufacturingErrors.zero(), duration=0.005)
    assert np.abs(r.angle).max() == 0.0


def test_bad_inputs_are_named():
    d, op = reducer_example(), paper_operating_point()
    with pytest.raises(ParameterError, match="fs"):
        simulate(d, op, duration=0.01, fs=500.0)       # below 2 × 525.9 Hz mesh harmonic
    with pytest.raises(ParameterError, match="duration"):
        simulate(d, op, duration=-1.0)
    with pytest.raises(ParameterError, match="input_speed"):
        make_problem(d, [op, OperatingPoint(op.input_speed * 2, 1.0)], random_units(2))
    with pytest.raises(ParameterError, match="channels"):
        simulate(d, op, duration=0.01, channels=("nonsense",))


def test_explicit_step_too_large_is_refused_and_would_diverge(problem):
    h = max_stable_rk4_step(problem.matrices)
    with pytest.raises(ParameterError, match="too large for the fastest mode"):
        simulate_explicit(problem, duration=0.001, h=2 * h)
    blown = simulate_explicit(problem, duration=0.002, h=1.5 * h, allow_unstable=True)
    assert not np.all(np.isfinite(blown.mesh_force))
    ok = simulate_explicit(problem, duration=0.002, h=0.9 * h)
    assert np.all(np.isfinite(ok.mesh_force))


def test_dof_subset_equals_full_output(problem, fast):
    sub = simulate_problem(problem, duration=0.02, dofs=("carrier", "sun"),
                           channels=("angle", "acceleration"))
    assert sub.dof_names == ("carrier", "sun")
    i, j = fast.dof_names.index("carrier"), fast.dof_names.index("sun")
    np.testing.assert_array_equal(sub.angle[:, 0], fast.angle[:, i])
    np.testing.assert_allclose(sub.acceleration[:, 1], fast.acceleration[:, j], rtol=1e-12,
                               atol=1e-9 * np.abs(fast.acceleration[:, j]).max())
    with pytest.raises(ParameterError, match="dofs"):
        simulate_problem(problem, duration=0.01, dofs=("nope",))
