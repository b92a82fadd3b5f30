"""Floquet multipliers and modes."""

import numpy as np
import pytest

from rvfault.dynamics.assembly.matrices import system_matrices
from rvfault.dynamics.parts.parameters import paper_operating_point, reducer_example
from rvfault.dynamics.linear.stability import floquet_multipliers, modal_analysis, startup_time


def _matrices(harmonics=None):
    d = reducer_example()
    if harmonics is not None:
        import dataclasses

        d = d.replace(stiffness=dataclasses.replace(d.stiffness, mesh_harmonics=harmonics))
    return system_matrices(d, paper_operating_point())


def test_constant_stiffness_multipliers_are_exp_of_eigenvalues():
    # with constant stiffness the monodromy is exp(A T): |mu| = exp(-zeta omega T) per mode.
    # The multipliers come from 64 Magnus steps and expm; the eigenvalues from eig(A).
    m = _matrices(harmonics=())
    fl = floquet_multipliers(m)
    md = modal_analysis(m)
    omega = 2 * np.pi * md.damped_frequencies_hz / np.sqrt(1 - md.damping_ratios ** 2)
    expected = np.sort(np.exp(-md.damping_ratios * omega * fl.period))
    got = np.sort(np.abs(fl.multipliers))
    # each expected value appears twice (conjugate pair); Magnus-4 on a constant matrix is exact,
    # so only expm/eig round-off remains: 1e-9 relative, and 1e-12 absolute for the fast, heavily
    # damped modes whose multipliers are ~1e-17
    np.testing.assert_allclose(got[::2], expected, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(got[1::2], expected, rtol=1e-9, atol=1e-12)


def test_paper_reducer_is_stable_and_monodromy_converges():
    m = _matrices()
    a = floquet_multipliers(m, n_steps=32).max_abs
    b = floquet_multipliers(m, n_steps=128).max_abs
    assert a < 1
    # step-count independence: both are converged maps of the same period (Magnus substeps
    # are refined automatically), so they agree to ~1e-8
    assert a == pytest.approx(b, rel=1e-8)


def test_startup_time_matches_least_damped_mode():
    m = _matrices()
    md = modal_analysis(m)
    sigma = md.damping_ratios * 2 * np.pi * md.damped_frequencies_hz / np.sqrt(
        1 - md.damping_ratios ** 2)
    assert startup_time(m) == pytest.approx(np.log(1e3) / sigma.min(), rel=1e-9)


def test_modes_are_mass_orthonormal():
    m = _matrices()
    md = modal_analysis(m)
    V = md.mode_shapes
    np.testing.assert_allclose(V.T @ (m.J[:, None] * V), np.eye(16), atol=1e-9)
    assert np.all(np.diff(md.natural_frequencies_hz) >= 0)
