"""Tests of rvfault.dynamics.stiffness.cycloid: arms, curvature, load distribution, k_cp."""

import math

import numpy as np
import pytest

from rvfault.dynamics.stiffness.cycloid import (cycloid_pin_stiffness, force_arms,
                                                line_contact_stiffness, profile_curvature_radius)
from rvfault.errors import ParameterError
from rvfault.dynamics.parts.parameters import Geometry


def test_torque_balance_is_exact():
    # Σ F_i l_i = M by construction: equal to rounding (rtol 1e-12).
    for moment in (50.0, 600.0, 1250.0):
        r = cycloid_pin_stiffness(Geometry(), moment=moment, orbit_angle=0.03)
        assert np.sum(r.forces * r.arms) == pytest.approx(moment, rel=1e-12)
        assert np.all(r.forces > 0) and np.all(r.arms > 0)


def test_arms_vanish_at_zero_and_pi_and_peak_at_pitch_radius():
    g = Geometry()
    pitch = g.eccentricity * g.cycloid_teeth
    # sin 0 = 0 exactly; sin π ≈ 1.2e-16, so the arm there is ~1e-17 m (atol 1e-15 m)
    assert abs(float(force_arms(g, 0.0))) < 1e-15
    assert abs(float(force_arms(g, math.pi))) < 1e-15
    phi = np.linspace(0, math.pi, 10001)
    assert force_arms(g, phi).max() <= pitch * (1 + 1e-12)
    # maximum e z_g at cos φ = K1 (rounding, rtol 1e-12)
    assert float(force_arms(g, math.acos(g.shortening_coefficient))) == pytest.approx(
        pitch, rel=1e-12)


def test_arm_is_distance_from_disc_centre_to_the_contact_normal():
    # Independent geometry: O_p at the origin, eccentric direction +x, disc centre (e, 0),
    # pitch point (e z_p, 0); pin at R_p (cos φ, sin φ). The normal passes through the pin
    # centre and the pitch point; its distance from the disc centre is the arm (rtol 1e-12).
    g = Geometry()
    centre = np.array([g.eccentricity, 0.0])
    pitch_point = np.array([g.eccentricity * g.n_pins, 0.0])
    for phi in np.linspace(0.1, 3.0, 7):
        pin = g.pin_circle_radius * np.array([math.cos(phi), math.sin(phi)])
        d = pin - pitch_point
        v = centre - pitch_point
        distance = abs(d[0] * v[1] - d[1] * v[0]) / np.hypot(*d)
        assert float(force_arms(g, phi)) == pytest.approx(distance, rel=1e-12)


def test_profile_curvature_matches_finite_differences():
    # Pin-centre locus in the disc frame q(φ) = R_p e^{-iφ/z_g} - e e^{-iφ z_p/z_g}; signed
    # curvature from central differences with Richardson extrapolation (steps 1e-3 and 5e-4
    # rad): truncation O(h⁴) ~ 1e-10, rounding ~ 1e-16 · |q| / h² / |q''| ~ 1e-8, so the
    # closed form must agree to 1e-6.
    g = Geometry()
    zg, zp, e, rp = g.cycloid_teeth, g.n_pins, g.eccentricity, g.pin_circle_radius

    def q(p):
        return rp * np.exp(-1j * p / zg) - e * np.exp(-1j * p * zp / zg)

    def rho_fd(phi, h):
        d1 = (q(phi + h) - q(phi - h)) / (2 * h)
        d2 = (q(phi + h) - 2 * q(phi) + q(phi - h)) / h ** 2
        kappa = (np.conj(d1) * d2).imag / abs(d1) ** 3
        return -1.0 / kappa          # the locus runs clockwise with φ: convex arcs have κ < 0

    for phi in (0.0, 0.3, 0.9, 1.6, 2.5, math.pi):
        h = 1e-3
        extrapolated = (4 * rho_fd(phi, h / 2) - rho_fd(phi, h)) / 3
        rho = float(profile_curvature_radius(g, phi, theoretical=True))
        assert rho == pytest.approx(extrapolated, rel=1e-6), f"φ = {phi}"
    # the real profile is the locus offset inwards by the pin radius
    assert float(profile_curvature_radius(g, 2.0)) == pytest.approx(
        float(profile_curvature_radius(g, 2.0, theoretical=True)) - g.pin_radius, rel=1e-12)


def test_peak_force_matches_textbook_closed_form():
    # With the pins symmetric about the eccentric line (orbit_angle 0, z_p even), Σ l_i² over
    # the loaded half is half the sum over all pins; the trapezoidal rule of the periodic,
    # analytic l² converges like K1^{z_p} = (2/3)^40 ≈ 1e-7, and ∫_0^{2π} l² dφ / (e z_g)² = π.
    # Hence F_max = 4 M / (K1 z_g R_p), the classical cycloid-drive formula, to ~1e-7 (1e-6).
    g = Geometry()
    r = cycloid_pin_stiffness(g, moment=600.0)
    f_max = r.forces.max() * (g.eccentricity * g.cycloid_teeth) / r.arms.max()
    expected = 4 * 600.0 / (g.shortening_coefficient * g.cycloid_teeth * g.pin_circle_radius)
    assert f_max == pytest.approx(expected, rel=1e-6), "classical F_max = 4M/(K1 z_g R_p)"


def test_loaded_pins_are_about_half():
    g = Geometry()
    r = cycloid_pin_stiffness(g)
    # z_p = 40 with pins at φ = 0 and π unloaded: exactly 19 carry load; off-symmetric 20
    assert len(r.pins) == g.n_pins // 2 - 1
    assert len(cycloid_pin_stiffness(g, orbit_angle=0.05).pins) == g.n_pins // 2
    assert np.all((r.angles > 0) & (r.angles < math.pi))


def test_stiffness_grows_with_moment():
    # Hertz line contacts stiffen with load, so k_cp increases monotonically with M.
    g = Geometry()
    k = [cycloid_pin_stiffness(g, moment=m).k_cp for m in (10.0, 100.0, 600.0, 2000.0)]
    assert all(a < b for a, b in zip(k, k[1:]))
    # ... but only logarithmically: a 200x load changes it by well under a factor 2
    assert k[-1] / k[0] < 2.0


def test_stiffness_periodic_in_orbit_angle():
    # Moving the eccentric direction by one pin pitch reproduces the configuration (rtol 1e-12;
    # the loaded set is the same pins renumbered).
    g = Geometry()
    pitch = 2 * math.pi / g.n_pins
    for a in (0.0, 0.02, 0.06):
        k0 = cycloid_pin_stiffness(g, orbit_angle=a).k_cp
        k1 = cycloid_pin_stiffness(g, orbit_angle=a + pitch).k_cp
        assert k1 == pytest.approx(k0, rel=1e-12)


def test_k_cp_is_sum_of_pair_stiffness_times_arm_squared():
    r = cycloid_pin_stiffness(Geometry())
    assert r.k_cp == pytest.approx(float(np.sum(r.stiffnesses * r.arms ** 2)), rel=1e-12)
    # per-pin contact stiffness of steel pins 15 mm long: order 1e8 to 1e9 N/m
    assert np.all((r.stiffnesses > 1e8) & (r.stiffnesses < 1e10))
    with pytest.raises(ValueError):
        r.arms[0] = 0.0                                       # results are read-only


def test_line_contact_limits():
    # Equal pin and profile curvature on both sides (convex ρ → concave -ρ) changes only the
    # equivalent radius: the conformal (concave) contact is wider, hence stiffer.
    convex = line_contact_stiffness(1000.0, 5e-3, 20e-3, 15e-3)
    concave = line_contact_stiffness(1000.0, 5e-3, -20e-3, 15e-3)
    assert concave > convex
    # k ∝ L at fixed load per unit length (rounding, rtol 1e-12)
    assert line_contact_stiffness(2000.0, 5e-3, 20e-3, 30e-3) == pytest.approx(
        2 * convex, rel=1e-12)


@pytest.mark.parametrize("call", [
    lambda: cycloid_pin_stiffness(Geometry(), moment=-1.0),
    lambda: cycloid_pin_stiffness(Geometry(), moment=0.0),
    lambda: cycloid_pin_stiffness(Geometry(), E=0.0),
    lambda: cycloid_pin_stiffness(Geometry(), nu=0.7),
    lambda: line_contact_stiffness(1000.0, 5e-3, -4e-3, 15e-3),   # concave tighter than pin
    lambda: line_contact_stiffness(-1.0, 5e-3, 20e-3, 15e-3),
])
def test_bad_input_raises_parameter_error(call):
    with pytest.raises(ParameterError):
        call()
