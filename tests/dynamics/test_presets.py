"""Reducer presets: the registry, the rv81 geometry and the values derived from its dimensions."""

import math

import numpy as np
import pytest

from rvfault.dynamics.stiffness.cycloid import cycloid_pin_stiffness, profile_curvature_radius
from rvfault.dynamics.parts.kinematics import kinematics
from rvfault.dynamics.parts.parameters import reducer_example
from rvfault.dynamics.presets import (RV81_DIMENSIONS, STEEL, get_preset, get_reducer,
                                      linear_rigidity_nm_per_arcmin, reducer_names,
                                      rv81_arm_bearing_stiffness)
from rvfault.errors import ParameterError


def test_registry_names_and_unknown_name():
    assert reducer_names() == ("paper", "rv81")
    with pytest.raises(ParameterError) as info:
        get_reducer("rv-40e")
    assert "paper" in info.value.fix and "rv81" in info.value.fix
    assert get_reducer("paper") == reducer_example()
    assert get_preset("paper").catalogue is None


def test_rv81_tooth_numbers_and_ratio():
    g = get_reducer("rv81").geometry
    assert (g.n_pins, g.cycloid_teeth) == (40, 39)
    assert g.planet_teeth == 2 * g.sun_teeth
    assert g.ratio == 81.0 == 1 + 2 * 40
    k = kinematics(g, 1500 * 2 * math.pi / 60)
    # 1500 rpm / 81 = 18.52 rpm at the output: the measured reference's speed
    assert k.output_hz == pytest.approx(25.0 / 81.0, rel=1e-12)


def test_rv81_profile_has_no_undercut_and_pins_fit():
    g = get_reducer("rv81").geometry
    phi = np.linspace(0.0, math.pi, 4001)[1:-1]
    rho0 = profile_curvature_radius(g, phi, theoretical=True)
    # the pin must be smaller than every convex radius of the pin-centre locus
    assert rho0[rho0 > 0].min() > 1.5 * g.pin_radius
    assert g.pin_radius < g.pin_circle_radius * math.sin(math.pi / g.n_pins)
    assert 0.5 <= g.shortening_coefficient <= 0.85


def test_rv81_disc_inertia_against_a_grid_integration():
    # independent check of the parallel-axis bookkeeping: integrate r² over the plate with holes
    d, g = RV81_DIMENSIONS, get_reducer("rv81").geometry
    J = get_reducer("rv81").inertias
    h = 0.1e-3
    x = np.arange(-d["disc_outer_radius"], d["disc_outer_radius"], h) + h / 2
    X, Y = np.meshgrid(x, x)
    r2 = X ** 2 + Y ** 2
    inside = (r2 <= d["disc_outer_radius"] ** 2) & (r2 >= d["disc_centre_bore_radius"] ** 2)
    a = g.crank_circle_radius
    for k in range(6):
        ang = k * math.pi / 3
        rad = d["disc_crank_bore_radius"] if k % 2 == 0 else d["disc_pillar_hole_radius"]
        inside &= (X - a * math.cos(ang)) ** 2 + (Y - a * math.sin(ang)) ** 2 > rad ** 2
    rho_b = STEEL["density"] * g.disc_width * h * h
    j_grid = rho_b * float(np.sum(r2[inside]))
    m_grid = rho_b * float(np.count_nonzero(inside))
    # 0.1 mm cells on edges of ~10 mm radius: the area error is ~h/r ~ 1 %, so 1 % tolerance
    assert J.disc_rotation == pytest.approx(j_grid, rel=1e-2)
    assert J.disc_revolution == pytest.approx(m_grid * g.eccentricity ** 2, rel=1e-2)


def test_rv81_linear_rigidity_equals_the_catalogue_value():
    p = get_preset("rv81")
    # the crank-path stiffness is fitted so that this holds (root found to 1e-10 in log k)
    assert linear_rigidity_nm_per_arcmin(p.design) == pytest.approx(108.0, rel=1e-6)
    lo, hi = p.catalogue.rigidity_range
    assert lo < 108.0 < hi


def test_rv81_rated_torque_and_bearing_stiffness():
    p = get_preset("rv81")
    assert p.rated_input_torque * p.design.geometry.ratio == pytest.approx(412.0)
    # Palmgren: δ ∝ Q^0.9, so the tangent stiffness grows with load as F^0.1
    k1, k2 = rv81_arm_bearing_stiffness(1000.0), rv81_arm_bearing_stiffness(2000.0)
    assert k2 / k1 == pytest.approx(2 ** 0.1, rel=1e-12)


def test_rv81_hertz_pin_stiffness_is_far_stiffer_than_the_catalogue():
    # the reason the crank path carries the budget: the pins alone give > 10x the rigidity
    g = get_reducer("rv81").geometry
    k_cp = cycloid_pin_stiffness(g, moment=100.0).k_cp
    assert 2 * k_cp * math.pi / 10800 > 10 * 108.0
