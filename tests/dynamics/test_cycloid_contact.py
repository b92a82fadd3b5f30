"""Tests of rvfault.dynamics.contact.cycloid: exact profile geometry, clearance, phases, contact law."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from rvfault.dynamics.contact.cycloid import (CycloidStageDesign, contact_normals,
                                              cycloid_stage_example, disc_mesh_phase,
                                              first_contact_rotation, force_arm, lobe_facing,
                                              pin_angles, pin_contact_forces, profile_gap,
                                              rigid_angles, textbook_clearance)
from rvfault.dynamics.parts.parameters import Geometry
from rvfault.errors import ParameterError

G = Geometry()
ST = cycloid_stage_example()


def _exact_gap(g, st, beta, theta_d, pin):
    """Gap of pin `pin` to the modified profile, built from scratch (closest point search).

    Disc frame: the disc generated with pin circle R_p + Δr_p has the pin-centre locus
    q(u) = (R_p + Δr_p) e^{iu/z_g} − e e^{iu z_p/z_g}; the real profile is that curve offset
    inwards by r_rp + Δr_rp. The pin's gap is its signed distance to q (+ outside) + Δr_rp.
    """
    e, zp, zg = g.eccentricity, g.n_pins, g.cycloid_teeth
    R = g.pin_circle_radius + st.pin_circle_modification
    gamma = 2 * math.pi * pin / zp
    w = (g.pin_circle_radius * np.exp(1j * gamma) - e * np.exp(1j * beta)) * np.exp(-1j * theta_d)
    q = lambda u: R * np.exp(1j * u / zg) - e * np.exp(1j * u * zp / zg)  # noqa: E731
    # the pin lies on the unmodified curve at u0 = z_g (θ_d·(−1)·... ) = −z_g θ_d + z_g γ
    u0 = -zg * theta_d + zg * gamma
    r = minimize_scalar(lambda u: abs(q(u) - w), bounds=(u0 - 0.3, u0 + 0.3), method="bounded",
                        options={"xatol": 1e-12})
    outside = abs(w) > abs(q(r.x))
    return (1 if outside else -1) * r.fun + st.pin_radius_modification


@pytest.mark.parametrize("pin", [-2, -7, -12, -18, -25, -33])
def test_gap_arm_and_normal_against_exact_profile(pin):
    # Rigid position at β = 0 (disc 0), θ_d = 0; pins with φ = β − γ in (0, π) are pins −1..−19.
    g, st = G, ST
    phi = float(pin_angles(g, 0.0)[pin % g.n_pins])
    g_exact = _exact_gap(g, st, 0.0, 0.0, pin)
    # first-order modification theory vs the exact envelope: second-order terms ~ Δr²/ρ,
    # below 2e-9 m here (µm modifications, mm radii); the closest-point search resolves 1e-12.
    assert float(profile_gap(g, st, phi)) == pytest.approx(g_exact, abs=2e-9)
    # the arm is the gap's sensitivity to a disc rotation (central difference, h = 1e-7 rad).
    # The textbook arm is that of the unmodified profile; the modified profile's normal differs
    # by O(Δr/|ρ|): 2e-3 at the pin nearest the tooth space (|ρ| = 5.9 mm; it scales with the
    # modification, 2e-4 at a tenth of it), ~1e-4 elsewhere (search noise): rtol 3e-3.
    h = 1e-7
    d_rot = (_exact_gap(g, st, 0.0, h, pin) - _exact_gap(g, st, 0.0, -h, pin)) / (2 * h)
    d_orb = (_exact_gap(g, st, h, 0.0, pin) - _exact_gap(g, st, -h, 0.0, pin)) / (2 * h)
    l = float(force_arm(g, phi))
    assert d_rot == pytest.approx(l, rel=3e-3), "textbook l = e z_g sin φ / S"
    # an orbit step moves the disc by e dβ along t̂ = iê: gap change e t̂·n̂ = l / z_g
    assert d_orb * g.cycloid_teeth == pytest.approx(l, rel=3e-3)
    n = contact_normals(g, 0.0)[pin % g.n_pins]
    t_hat = np.array([0.0, 1.0])
    assert g.eccentricity * float(n @ t_hat) == pytest.approx(l / g.cycloid_teeth, rel=1e-12)


def test_textbook_clearance_is_gap_minus_rotation_to_longest_arm():
    # Δ(φ) = g(φ) − l(φ)·g*/l* with * at cos φ = K1 (exact algebra: rtol 1e-12)
    phi = np.linspace(0.05, math.pi - 0.05, 50)
    k1 = G.shortening_coefficient
    star = math.acos(k1)
    rot = float(profile_gap(G, ST, star) / force_arm(G, star))
    np.testing.assert_allclose(textbook_clearance(G, ST, phi),
                               profile_gap(G, ST, phi) - force_arm(G, phi) * rot,
                               rtol=1e-9, atol=1e-15)
    assert float(textbook_clearance(G, ST, star)) == pytest.approx(0.0, abs=1e-15)
    # closed form of the first-contact rotation (grid of 20001 points: 1e-6 relative)
    closed = (ST.pin_radius_modification
              - ST.pin_circle_modification * math.sqrt(1 - k1 ** 2)) / (
        G.eccentricity * G.cycloid_teeth)
    assert first_contact_rotation(G, ST) == pytest.approx(closed, rel=1e-5)


def test_clearance_in_the_range_of_rv_reducers():
    # design choice: 5-15 µm gaps along the normals (typical RV clearances)
    phi = np.linspace(0, 2 * math.pi, 721)
    gap = profile_gap(G, ST, phi)
    assert 4.5e-6 < gap.min() and gap.max() < 15e-6


def test_disc_phase_relation_even_and_odd_pin_counts():
    # z_p even: the second disc's eccentric (β + π) sees the same set of pin angles -> in phase
    a = rigid_angles(G, 0.123)
    p0 = np.sort(pin_angles(G, a.eccentric[0]))
    p1 = np.sort(pin_angles(G, a.eccentric[1]))
    np.testing.assert_allclose(p0, p1, atol=1e-12)
    assert disc_mesh_phase(G).tolist() == [0.0, 0.0]
    # z_p odd: shifted by half a pin pitch, half a cycloid-mesh period
    g_odd = Geometry(n_pins=41, cycloid_teeth=40, planet_teeth=60)
    a = rigid_angles(g_odd, 0.123)
    p0 = np.sort(pin_angles(g_odd, a.eccentric[0]))
    p1 = np.sort(np.mod(pin_angles(g_odd, a.eccentric[1]) + math.pi / 41, 2 * math.pi))
    np.testing.assert_allclose(np.sort(np.mod(p1, 2 * math.pi)), p0, atol=1e-9)
    assert disc_mesh_phase(g_odd).tolist() == [0.0, 0.5]


def test_lobe_facing_changes_at_the_tooth_space_tip_and_cycles_at_zp_per_output_rev():
    # over one output revolution each pin meets every lobe of disc 0 once per eccentric
    # revolution relative to the disc: z_p lobe passes... counted as lobe-index changes
    n = 40000
    th_h = np.linspace(0, 2 * math.pi, n, endpoint=False)
    j = lobe_facing(G, 0, th_h, np.array([0]))[:, 0]
    changes = np.count_nonzero(np.diff(j) != 0)
    # pin 0 faces z_g (disc turns once) + ... the pin's disc angle −θ_d sweeps 2π: z_g lobes
    assert changes in (G.cycloid_teeth - 1, G.cycloid_teeth)
    # at θ_d = 0 pin 0 sits in disc 0's tooth space 0 (centred at disc angle 0)
    assert int(lobe_facing(G, 0, 0.0, np.array([0]))[0]) == 0


def test_contact_force_is_compression_only():
    d = np.linspace(-5e-6, 5e-6, 201)
    for rate in (-10.0, -0.01, 0.0, 0.01, 10.0):
        f = pin_contact_forces(d, np.full_like(d, rate), ST)
        assert np.all(f >= 0)
        assert np.all(f[d <= 0] == 0)
    # continuous at touch-down: the damping ramps in over δ_r
    f = pin_contact_forces([1e-12], [1.0], ST)
    assert f[0] < 1e-3


def test_stage_design_validation():
    with pytest.raises(ParameterError, match="pin_circle_modification"):
        ST.replace(pin_circle_modification=-3e-3)
    with pytest.raises(ParameterError, match="support_bearing_stiffness"):
        ST.replace(support_bearing_stiffness=(1e8, 1e8))
    assert isinstance(ST, CycloidStageDesign)
