"""Assembly of J, C, K(t): torque balance and reduced sub-models against closed forms."""

import dataclasses
import math

import numpy as np
import pytest

from rvfault.dynamics.assembly.matrices import system_matrices
from rvfault.dynamics.parts.parameters import paper_operating_point, reducer_example
from rvfault.dynamics.linear.stability import modal_analysis


@pytest.fixture(scope="module")
def setup():
    d, op = reducer_example(), paper_operating_point()
    return d, op, system_matrices(d, op)


def test_matrices_are_symmetric_and_positive(setup):
    _, _, m = setup
    assert m.n_dof == 16
    np.testing.assert_allclose(m.K_mean, m.K_mean.T, rtol=0, atol=1e-9 * abs(m.K_mean).max())
    np.testing.assert_allclose(m.C, m.C.T, rtol=0, atol=1e-12 * abs(m.C).max())
    # the motor holds the input: no rigid-body mode, K positive definite
    assert np.linalg.eigvalsh(m.K_mean).min() > 0
    assert np.linalg.eigvalsh(m.C).min() > -1e-12 * abs(m.C).max()


def test_static_torque_balance(setup):
    d, op, m = setup
    g = d.geometry
    q = np.linalg.solve(m.K_mean, m.F(0.0, op.input_torque, np.zeros(2), np.zeros(2)))
    # a linear solve of a well-conditioned system: agreement to ~1e-9 relative
    forces = m.mesh_mean * m.mesh_vectors @ q
    np.testing.assert_allclose(forces, op.input_torque / (3 * g.sun_base_radius), rtol=1e-8,
                               err_msg="mean mesh force = T_in/(N r_bs)")
    moments = m.cycloid_stiffness * m.cycloid_vectors @ q
    assert moments.sum() == pytest.approx(39 * 3 * op.input_torque, rel=1e-8), \
        "sum of the disc moments = z_g (z2/z1) T_in"
    # the two discs sit on different crank segments (k_12 vs k_23 in series), so their shares
    # differ slightly: within 1e-3 of an equal split
    np.testing.assert_allclose(moments, 39 * 3 * op.input_torque / 2, rtol=1e-3)
    motor = m.motor_stiffness * (m.motor_vector @ q)
    assert motor == pytest.approx(op.input_torque, rel=1e-8)


def test_mesh_stiffness_varies_about_its_mean(setup):
    _, _, m = setup
    t = np.linspace(0, 1 / m.mesh_hz, 2001)[:-1]
    k = m.mesh_stiffness(t)
    assert k.shape == (3, 2000)
    # the mean of whole periods of a cosine series is k_m to rounding
    np.testing.assert_allclose(k.mean(axis=1), m.mesh_mean, rtol=1e-12)
    assert k.min() > 0
    Kt = m.K(0.3e-3)
    assert not np.allclose(Kt, m.K_mean)


def test_two_dof_input_sun_submodel_closed_form(setup):
    # input shaft and sun with every other DOF clamped: J1 J2 w^4 - (K11 J2 + K22 J1) w^2 + det = 0
    d, _, m = setup
    k = 2 * d.stiffness.input_shaft
    K11, K12, K22 = 2 * k, -k, k + 3 * d.stiffness.mesh_mean * d.geometry.sun_base_radius ** 2
    J1, J2 = d.inertias.input_shaft, d.inertias.sun
    b = K11 * J2 + K22 * J1
    disc = math.sqrt(b * b - 4 * J1 * J2 * (K11 * K22 - K12 * K12))
    w2 = sorted([(b - disc) / (2 * J1 * J2), (b + disc) / (2 * J1 * J2)])
    expected = np.sqrt(w2) / (2 * math.pi)
    got = modal_analysis(m, keep=["input_shaft", "sun"]).natural_frequencies_hz
    # eigh on a 2x2: round-off only
    np.testing.assert_allclose(got, expected, rtol=1e-10)


def test_clamped_carrier_closed_form(setup):
    # carrier alone: 2 discs through N crank bearings (series arm + carrier bearing) at the crank
    # circle, 2 cycloid meshes reflected by 1/z_g^2, 3 meshes at the sun base radius
    d, _, m = setup
    g, s = d.geometry, d.stiffness
    k_series = 1 / (1 / s.arm_bearing + 1 / s.carrier_bearing)
    k = (2 * 3 * k_series * g.crank_circle_radius ** 2 + 2 * s.cycloid_pin / 39 ** 2
         + 3 * s.mesh_mean * g.sun_base_radius ** 2)
    f = math.sqrt(k / d.inertias.carrier) / (2 * math.pi)
    got = modal_analysis(m, keep=["carrier"]).natural_frequencies_hz[0]
    assert got == pytest.approx(f, rel=1e-12)


def test_damping_ratio_of_a_single_element():
    # one mesh with everything else clamped: c = 2 xi sqrt(k m_eff) gives exactly zeta = xi
    d = reducer_example()
    d = d.replace(damping=dataclasses.replace(d.damping, mesh=0.1))
    m = system_matrices(d, paper_operating_point())
    a = m.mesh_vectors[0]
    m_eff = 1 / float(a @ (a / m.J))
    zeta = m.mesh_damping / (2 * math.sqrt(m.mesh_mean * m_eff))
    assert zeta == pytest.approx(0.1, rel=1e-12)
