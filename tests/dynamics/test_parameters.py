"""The paper's reducer converted to SI, and typed errors for impossible parameters."""

import dataclasses
import math

import pytest

from rvfault.errors import ParameterError
from rvfault.dynamics.parts.parameters import (Damping, Geometry, Inertias, OperatingPoint,
                                         paper_operating_point, reducer_example)


def test_example_converts_the_tables_once():
    d = reducer_example()
    # table values [kg·mm²] × 1e-6; revolution = difference of the two disc values (choice b)
    assert d.inertias.carrier == pytest.approx(14920.6917e-6, rel=1e-12)
    assert d.inertias.disc_revolution == pytest.approx((2549.8650 - 2548.1443) * 1e-6, rel=1e-9)
    # N·mm/rad × 1e-3, N/mm × 1e3; k_cp read as N·m/rad (choice a)
    assert d.stiffness.input_shaft == pytest.approx(7.66e4, rel=1e-12)
    assert d.stiffness.mesh_mean == pytest.approx(1.46e8, rel=1e-12)
    assert d.stiffness.cycloid_pin == pytest.approx(2.8268e5, rel=1e-12)


def test_geometry_gives_the_papers_ratio_and_mesh_force():
    g = reducer_example().geometry
    assert g.ratio == 121.0
    op = paper_operating_point()
    # 1.64 kW at 1515 rpm; the paper's 233.5 N mean mesh force within the 0.3 % that a standard
    # module costs (r_bs = 14.800 mm instead of 14.757 mm)
    assert op.input_torque == pytest.approx(1640 / (1515 * 2 * math.pi / 60), rel=1e-12)
    assert op.input_torque / (3 * g.sun_base_radius) == pytest.approx(233.5, rel=0.005)
    assert 0.5 < g.shortening_coefficient < 0.8   # usual range of K1 in cycloid drives


def test_choice_a_wind_up_is_a_tenth_of_a_degree():
    # mean disc moment / k_cp: ~0.1° for N·m/rad, ~2 rad if the table value were N·mm/rad
    d = reducer_example()
    op = paper_operating_point()
    moment = 39 * 3 * op.input_torque / 2
    assert 0.05 < math.degrees(moment / d.stiffness.cycloid_pin) < 0.2
    assert moment / (d.stiffness.cycloid_pin * 1e-3) > 1.0


@pytest.mark.parametrize("change, name", [
    ({"sun_teeth": 0}, "geometry.sun_teeth"),
    ({"n_pins": 41}, "geometry.n_pins"),
    ({"eccentricity": -1e-3}, "geometry.eccentricity"),
    ({"eccentricity": 3e-3}, "geometry.eccentricity"),     # K1 = 3·40/90 > 1
    ({"planet_teeth": 62}, "geometry.planet_teeth"),       # (21 + 62) % 3 != 0
])
def test_impossible_geometry(change, name):
    with pytest.raises(ParameterError) as info:
        Geometry(**change)
    assert info.value.name == name
    assert "fix:" in str(info.value)


def test_negative_inertia_is_named():
    inertias = reducer_example().inertias
    with pytest.raises(ParameterError, match="inertias.sun"):
        dataclasses.replace(inertias, sun=-1e-6)
    with pytest.raises(ParameterError):
        Inertias(*([1.0] * 7 + [float("nan")]))


def test_bad_damping_and_operating_point():
    with pytest.raises(ParameterError, match="damping.mesh"):
        Damping(mesh=1.5)
    with pytest.raises(ParameterError, match="input_speed"):
        OperatingPoint(input_speed=0.0, input_torque=1.0)
    with pytest.raises(ParameterError, match="speed_rpm"):
        OperatingPoint.from_rpm_power(-5.0, 100.0)
