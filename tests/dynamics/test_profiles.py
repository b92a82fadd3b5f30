"""Profile kinematics: exact integration, the S-curve's limits, phases, strict parameters."""

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from rvfault.dynamics.drive.profiles import (Constant, Dwell, Ramp, Reversal, SCurve, Sequence, Sine,
                                       Trapezoid, evaluate, scurve_peak, segment_table)
from rvfault.errors import ParameterError

CYCLE = Sequence((SCurve(math.radians(90), 1.5, 6.0, 60.0), Dwell(0.15),
                  Trapezoid(-math.radians(45), 1.0, 5.0), Ramp(0.0, -0.8, 0.2),
                  Reversal(-0.8, 4.0), Ramp(0.8, 0.0, 0.2), Sine(0.1, 2.0, 2), Dwell(0.1)),
                 repeat=2)


@pytest.mark.parametrize("profile", [CYCLE, SCurve(0.3, 2.0, 5.0, 100.0),
                                     Trapezoid(2.0, 1.0, 3.0), Constant(2.0, 0.5)])
def test_integrated_speed_gives_the_commanded_angle(profile):
    # trapezoidal quadrature of the exact speed on a 20 µs grid: error ≤ T h² max|a'|/12,
    # with jerk ≤ 60 rad/s³ (sine: 0.1·(4π)³ ≈ 198) over 4 s: ≤ 4·4e-10·198/12 ≈ 3e-8 rad;
    # acceleration steps add h²·Δa/8 per step (< 1e-9): 1e-7 rad bounds both
    t = np.arange(0.0, profile.duration + 1e-12, 2e-5)
    k = evaluate(profile, t)
    theta = k.angle[0] + cumulative_trapezoid(k.speed, t, initial=0.0)
    assert np.abs(theta - k.angle).max() < 1e-7
    v = k.speed[0] + cumulative_trapezoid(k.acceleration, t, initial=0.0)
    # the speed from the acceleration: a step Δa inside a grid interval costs at most h·Δa/2,
    # so h/2 times the total variation of the acceleration bounds the error
    tv = np.abs(np.diff(k.acceleration)).sum()
    assert np.abs(v - k.speed).max() <= 0.5 * 2e-5 * tv + 1e-9


def test_cycle_returns_to_rest_and_moves_the_commanded_distance():
    k = evaluate(CYCLE.segments[0], [CYCLE.segments[0].duration])
    assert abs(k.angle[0] - math.radians(90)) < 1e-12          # closed form: round-off only
    end = evaluate(CYCLE, [CYCLE.duration])
    # +90° - 45° per cycle; ramp (-0.08 rad), reversal (0), ramp (+0.08 rad) and the whole
    # sine cycles return to where they started: 2 × 45° (round-off of ~40 pieces: 1e-12)
    assert abs(end.angle[0] - 2 * math.radians(45)) < 1e-12
    assert abs(end.speed[0]) < 1e-12


@pytest.mark.parametrize("D,V,A,J", [(math.pi / 2, 1.5, 6.0, 60.0),    # all limits reached
                                     (0.05, 1.5, 6.0, 60.0),           # neither V nor A
                                     (0.3, 1.5, 6.0, 60.0),            # A reached, V not
                                     (2.0, 0.5, 6.0, 10.0)])           # V reached, A not
def test_s_curve_respects_jerk_acceleration_and_speed_limits(D, V, A, J):
    m = SCurve(D, V, A, J)
    t = np.linspace(0.0, m.duration, 200001)
    k = evaluate(m, t)
    # the limits hold to round-off (1e-9 relative), and are reached where the move allows
    assert np.abs(k.jerk).max() <= J * (1 + 1e-9)
    assert np.abs(k.acceleration).max() <= A * (1 + 1e-9)
    assert np.abs(k.speed).max() <= V * (1 + 1e-9)
    v, a = scurve_peak(D, V, A, J)
    assert abs(np.abs(k.speed).max() - v) < 1e-6 * v          # sampled within 5 µs of the peak
    # acceleration is continuous (jerk-limited): steps between samples ≤ J·dt
    dt = t[1] - t[0]
    assert np.abs(np.diff(k.acceleration)).max() <= J * dt * (1 + 1e-6)
    assert abs(k.angle[-1] - D) < 1e-12 * max(1, D) * 10


def test_phases_and_segments():
    tab = segment_table(CYCLE)
    assert set(tab["phase"]) <= {"dwell", "cruise", "accelerate", "decelerate", "oscillate"}
    assert tab["cycle"][0] == 0 and tab["cycle"][-1] == 1
    assert abs(tab["end"][-1] - CYCLE.duration) < 1e-12
    assert np.allclose(tab["start"][1:], tab["end"][:-1])
    # the reversal is a deceleration to zero speed then an acceleration the other way
    k = evaluate(Reversal(0.8, 4.0), [0.0, 0.2, 0.4])
    assert np.allclose(k.speed, [0.8, 0.0, -0.8])


def test_outside_the_profile_holds_start_and_end():
    k = evaluate(Constant(2.0, 1.0), [-0.5, 1.5])
    assert np.allclose(k.angle, [-1.0, 3.0]) and np.allclose(k.speed, [2.0, 2.0])
    k = evaluate(SCurve(1.0, 1.0, 4.0, 40.0), [-1.0, 100.0])
    assert np.allclose(k.angle, [0.0, 1.0]) and np.allclose(k.speed, 0.0)


def test_bad_profiles_fail_clearly():
    with pytest.raises(ParameterError, match="insert a ramp"):
        Sequence((Dwell(0.1), Constant(1.0, 0.5)))
    with pytest.raises(ParameterError, match="max_jerk"):
        SCurve(1.0, 1.0, 1.0, -2.0)
    with pytest.raises(ParameterError, match="distance"):
        Trapezoid(0.0, 1.0, 1.0)
    with pytest.raises(ParameterError, match="repeat"):
        Sequence((Dwell(0.1),), repeat=0)
