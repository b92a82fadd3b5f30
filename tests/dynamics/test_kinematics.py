"""Kinematics against hand-computed numbers (i = 121 at 1515 rpm)."""

import math

import pytest

from rvfault.errors import ParameterError
from rvfault.dynamics.parts.kinematics import bearing_frequencies, kinematics, planet_mesh_phases
from rvfault.dynamics.parts.parameters import Geometry

OMEGA = 1515 * 2 * math.pi / 60


def test_hand_numbers_at_1515_rpm():
    k = kinematics(Geometry(), OMEGA)
    f_in = 1515 / 60                      # 25.25 Hz
    assert k.ratio == 121
    # hand values quoted to their printed digits: tolerance = half a unit of the last digit
    assert k.output_hz == pytest.approx(0.2087, abs=5e-5)            # 25.25/121
    assert k.crank_relative_hz == pytest.approx(8.35, abs=5e-3)      # 40 × 0.20868
    assert k.cycloid_mesh_hz == pytest.approx(325.5, abs=0.05)       # 39 × 8.3471
    assert k.sun_planet_mesh_hz == pytest.approx(21 * (f_in - f_in / 121), rel=1e-12)
    assert k.sun_planet_mesh_hz == pytest.approx(63 * k.crank_relative_hz, rel=1e-12)
    assert k.crank_absolute_hz == pytest.approx(39 * f_in / 121, rel=1e-12)
    assert k.planet_passing_hz == pytest.approx(3 * f_in / 121, rel=1e-12)
    assert k.small_period_error_hz == k.crank_relative_hz
    assert k.large_period_error_hz == k.output_hz


def test_ratio_formula_for_other_tooth_numbers():
    g = Geometry(sun_teeth=15, planet_teeth=45, n_pins=30, cycloid_teeth=29)
    assert g.ratio == 1 + 3 * 30
    k = kinematics(g, OMEGA)
    # power flows: sun relative to carrier turns z2/z1 times faster than the crank
    assert (k.input_hz - k.output_hz) * 15 == pytest.approx(45 * k.crank_relative_hz, rel=1e-12)


def test_bearing_frequencies_sum_rule():
    # BPFI + BPFO = n f_r for any geometry
    f = bearing_frequencies(8.0, (13, 7e-3, 46e-3, 0.2))
    assert f["bpfi"] + f["bpfo"] == pytest.approx(13 * 8.0, rel=1e-12)
    assert f["ftf"] * 13 == pytest.approx(f["bpfo"], rel=1e-12)


def test_planet_phasing():
    assert planet_mesh_phases(Geometry()) == (0.0, 0.0, 0.0)
    g = Geometry(sun_teeth=20, planet_teeth=61, n_pins=40, cycloid_teeth=39)
    assert planet_mesh_phases(g) == pytest.approx((0.0, 2 / 3, 1 / 3), abs=1e-12)


def test_bad_speed():
    with pytest.raises(ParameterError, match="input_speed"):
        kinematics(Geometry(), -1.0)
