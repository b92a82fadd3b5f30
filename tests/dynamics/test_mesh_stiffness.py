"""Tests of rvfault.dynamics.stiffness.mesh: contact ratio, Ishikawa stiffness, Fourier wave,
k(t)."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from rvfault.errors import ParameterError
from rvfault.dynamics.stiffness.mesh import (contact_ratio, ishikawa_pair_stiffness,
                                             mesh_stiffness, mesh_stiffness_harmonics,
                                             single_double_stiffness, square_wave_harmonics)
from rvfault.dynamics.parts.parameters import Geometry


def test_contact_ratio_textbook_pair():
    # Hand calculation, m = 1 mm, z = 20/40, 20°, h_a* = 1 (mm):
    # √(11² - 9.396926²) = 5.718205, √(21² - 18.793852²) = 9.369693,
    # a sin α = 30 · 0.342020 = 10.260604, p_b = π · 0.939693 = 2.952131
    # → ε = (5.718205 + 9.369693 - 10.260604) / 2.952131 = 1.635186.
    # Tolerance 1e-6: the hand values carry 7 significant digits.
    g = Geometry(sun_teeth=20, planet_teeth=40, module=1e-3)
    assert contact_ratio(g) == pytest.approx(1.635186, abs=1e-6), "hand calculation"


def test_contact_ratio_independent_of_module():
    # ε is a ratio of lengths that all scale with m: equal to rounding (1e-12).
    a = contact_ratio(Geometry(module=1.0e-3))
    b = contact_ratio(Geometry(module=4.0e-3))
    assert a == pytest.approx(b, rel=1e-12)


@pytest.mark.parametrize("addendum", [0.3, 1.6])
def test_contact_ratio_outside_single_double_model_is_rejected(addendum):
    g = Geometry(addendum_coefficient=addendum)
    with pytest.raises(ParameterError):
        mesh_stiffness_harmonics(g, 1.46e8)


def test_ishikawa_pair_stiffness_literature_range():
    # ISO 6336-1 gives c' ≈ 14 N/(mm·µm) for the maximum single-pair stiffness of solid steel
    # spur gears; Ishikawa's model has no rim/body compliance, so it runs stiffer (the
    # zhygear source reports its "original Ishikawa" 2-3 % above FEM for the tooth alone).
    # A band of 10 to 40 N/(mm·µm) checks the order of magnitude and catches unit slips
    # (a factor 1e3) or a missing term (a factor of several), nothing finer.
    g = Geometry()
    s, k = ishikawa_pair_stiffness(g)
    per_width = k / g.face_width / 1e9                      # N/(mm·µm)
    assert np.all(k > 0)
    assert 10.0 < per_width.max() < 40.0, f"max {per_width.max():.1f} N/(mm·µm) vs ISO 14"
    # the path of contact has length ε p_b
    pb = math.pi * g.module * math.cos(g.pressure_angle)
    assert s[-1] == pytest.approx(contact_ratio(g) * pb, rel=1e-12)
    # stiffest in the middle of the path, softer at both tips (the lever arm is longest there)
    i_max = int(np.argmax(k))
    assert 0 < i_max < len(k) - 1
    assert k[0] < 0.7 * k.max() and k[-1] < 0.7 * k.max()


def test_ishikawa_scaling_laws():
    # Every Ishikawa term is F/(E b) times a ratio of lengths: k ∝ b and ∝ E (at fixed ν) and
    # does not depend on the module. Exact up to rounding (rtol 1e-12).
    g = Geometry()
    _, k = ishikawa_pair_stiffness(g, n_points=11)
    _, k_wide = ishikawa_pair_stiffness(Geometry(face_width=2 * g.face_width), n_points=11)
    _, k_soft = ishikawa_pair_stiffness(g, E=1.0e11, n_points=11)
    _, k_big = ishikawa_pair_stiffness(Geometry(module=3e-3), n_points=11)
    np.testing.assert_allclose(k_wide, 2 * k, rtol=1e-12)
    np.testing.assert_allclose(k_soft, k * 1.0e11 / 2.06e11, rtol=1e-12)
    np.testing.assert_allclose(k_big, k, rtol=1e-12)


def test_single_double_levels():
    ks, kd = single_double_stiffness(Geometry())
    # Two pairs in parallel are stiffer than one, and neither exceeds the stiffest position:
    # k_s < k_d < 2 max k_pair. The single value is a mean of k_pair, so it lies between its
    # extremes. Inequalities only: they hold for any sound discretisation.
    _, k = ishikawa_pair_stiffness(Geometry())
    assert ks < kd < 2 * k.max()
    assert k.min() <= ks <= k.max()


def _wave(tau, mean, r, D):
    """The scaled rectangular wave: double-contact centred at τ = 0."""
    ks = mean / (1 + D * (r - 1))
    tau = (np.asarray(tau) + 0.5) % 1.0 - 0.5
    return np.where(np.abs(tau) < D / 2, r * ks, ks)


@pytest.mark.parametrize("r, D", [(1.5081, 0.6807), (2.0, 0.5), (1.2, 0.05)])
def test_square_wave_coefficients_match_numerical_integration(r, D):
    # k_n = 2 ∫_{-1/2}^{1/2} k(τ) cos(2π n τ) dτ by adaptive quadrature on each smooth piece
    # (the jumps at ±D/2 are break points); quad is accurate to ~1e-14 there, so 1e-10
    # relative to the mean checks the closed form, not the integrator.
    mean = 1.46e8
    coefficients = square_wave_harmonics(mean, r, D, 6)
    for n, kn in enumerate(coefficients, start=1):
        total = 0.0
        for lo, hi in ((-0.5, -D / 2), (-D / 2, D / 2), (D / 2, 0.5)):
            mid = 0.5 * (lo + hi)
            level = float(_wave(mid, mean, r, D))
            total += level * quad(lambda x: math.cos(2 * math.pi * n * x), lo, hi,
                                  epsabs=1e-12, epsrel=1e-12)[0]
        assert kn == pytest.approx(2 * total, abs=1e-10 * mean), f"harmonic {n}"
    # the mean of the wave is the requested mean
    mean_numeric = sum(
        quad(lambda x: float(_wave(x, mean, r, D)), lo, hi)[0]
        for lo, hi in ((-0.5, -D / 2), (-D / 2, D / 2), (D / 2, 0.5)))
    assert mean_numeric == pytest.approx(mean, rel=1e-12)


def test_square_wave_partial_sum_reaches_levels_at_zone_centres():
    # At the centre of each zone the partial sum converges like 1/N (no Gibbs overshoot away
    # from the jumps): with N = 2000 and the jumps ≥ 0.16 periods away, the error is below
    # jump/(π² N · 0.16) ≈ 3e-4 of the jump; 1e-3 of the mean is a safe bound.
    mean, r, D = 1.46e8, 1.5081, 0.6807
    kn = np.array(square_wave_harmonics(mean, r, D, 2000))
    n = np.arange(1, kn.size + 1)
    ks = mean / (1 + D * (r - 1))
    at_double = mean + np.sum(kn)                                # τ = 0
    at_single = mean + np.sum(kn * np.cos(np.pi * n))            # τ = 1/2
    assert at_double == pytest.approx(r * ks, abs=1e-3 * mean)
    assert at_single == pytest.approx(ks, abs=1e-3 * mean)


def test_mesh_stiffness_harmonics_default_geometry():
    g = Geometry()
    ks, kd = single_double_stiffness(g)
    eps = contact_ratio(g)
    (k1,) = mesh_stiffness_harmonics(g, 1.46e8)
    # closed form with the Ishikawa ratio, to rounding
    expected = 1.46e8 * 2 * (kd / ks - 1) * math.sin(math.pi * (eps - 1)) / (
        math.pi * (1 + (eps - 1) * (kd / ks - 1)))
    assert k1 == pytest.approx(expected, rel=1e-12)
    assert 0 < k1 < 1.46e8
    assert mesh_stiffness_harmonics(g, 1.46e8, 0) == ()


def test_mesh_stiffness_mean_phase_and_shape():
    f, mean, harmonics = 536.0, 1.46e8, (2.9e7, -1.6e7, 1.5e6)
    # 16 equally spaced samples in one period average a trig polynomial of degree 3 exactly
    t = np.arange(16) / (16 * f)
    k = mesh_stiffness(t, f, mean, harmonics)
    assert k.shape == t.shape
    assert k.mean() == pytest.approx(mean, rel=1e-12)
    # phase is a fraction of a mesh period: shifting it by 1/4 equals a time shift of 1/(4f)
    np.testing.assert_allclose(mesh_stiffness(t, f, mean, harmonics, phase=0.25),
                               mesh_stiffness(t + 0.25 / f, f, mean, harmonics), rtol=1e-12)
    # 2-D input keeps its shape; at t = 0 all cosines are 1
    assert mesh_stiffness(np.zeros((2, 3)), f, mean, harmonics).shape == (2, 3)
    assert float(mesh_stiffness(0.0, f, mean, harmonics)) == pytest.approx(mean + sum(harmonics))


@pytest.mark.parametrize("call", [
    lambda: square_wave_harmonics(1.46e8, 1.5, 0.6, -1),
    lambda: square_wave_harmonics(-1.0, 1.5, 0.6, 1),
    lambda: square_wave_harmonics(1.46e8, 1.5, 1.6, 1),
    lambda: mesh_stiffness_harmonics(Geometry(), -1.46e8),
    lambda: mesh_stiffness([0.0], 100.0, 1.0e8, (2.0e8,)),
    lambda: mesh_stiffness([0.0], -1.0, 1.0e8, ()),
    lambda: mesh_stiffness([0.0], 100.0, 0.0, ()),
    lambda: ishikawa_pair_stiffness(Geometry(), E=-1.0),
    lambda: ishikawa_pair_stiffness(Geometry(), n_points=1),
])
def test_bad_input_raises_parameter_error(call):
    with pytest.raises(ParameterError):
        call()
