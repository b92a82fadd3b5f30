"""The paper's error formulas and the composite error e(t)."""

import numpy as np
import pytest

from rvfault.errors import ParameterError
from rvfault.dynamics.parts.parameters import Geometry
from rvfault.dynamics.defects.error_sources import (ERROR_SOURCES, ManufacturingErrors,
                                                 complex_amplitudes, composite_error,
                                                 error_angular_frequencies, source_gains)


def test_gains_follow_the_tables():
    g = Geometry()
    k1, e, z = 40 * 1.5 / 90, 1.5e-3, 39
    gains = dict(zip([s.name for s in ERROR_SOURCES], source_gains(g)))
    assert gains["pin_hole_circumferential"] == pytest.approx(k1 / (e * z), rel=1e-12)
    assert gains["pin_hole_radial"] == pytest.approx(1 / (2 * e * z), rel=1e-12)
    assert gains["bearing_runout"] == pytest.approx(1 / (2 * e * z), rel=1e-12)
    assert len(ERROR_SOURCES) == 8
    assert sum(s.period == "small" for s in ERROR_SOURCES) == 3


def test_composite_error_periods_and_phasors():
    g = Geometry()
    rng = np.random.default_rng(0)
    u = ManufacturingErrors.from_arrays(rng.uniform(0, 5e-5, (8, 2)), rng.uniform(0, 6, (8, 2)))
    w_h = 1.3
    t = np.linspace(0, 2 * np.pi / w_h, 4001)
    e, e_dot = composite_error(u, g, w_h, t)
    # periodic over one output revolution (the small period divides it 40 times)
    np.testing.assert_allclose(e[..., 0], e[..., -1], atol=1e-15)
    E = complex_amplitudes(u, g)
    W = error_angular_frequencies(g, w_h)
    e2 = np.real(np.einsum("rdf,ft->rdt", E, np.exp(1j * W[:, None] * t)))
    np.testing.assert_allclose(e, e2, atol=1e-15)
    # the rate is the derivative: central differences err by (w h)^2/6 of the fastest term
    # (the crank frequency, 40 w_h); allow twice that
    h = t[1] - t[0]
    tol = 2 * (40 * w_h * h) ** 2 / 6
    np.testing.assert_allclose((e[..., 2:] - e[..., :-2]) / (2 * h), e_dot[..., 1:-1],
                               atol=tol * np.abs(e_dot).max())


def test_bad_errors():
    with pytest.raises(ParameterError, match="errors.amplitudes"):
        ManufacturingErrors.from_arrays(np.full((8, 2), -1e-6), np.zeros((8, 2)))
    with pytest.raises(ParameterError, match="1 mm"):
        ManufacturingErrors.from_arrays(np.full((8, 2), 0.026), np.zeros((8, 2)))  # mm, not m
    with pytest.raises(ParameterError):
        ManufacturingErrors.from_arrays(np.zeros((7, 2)), np.zeros((7, 2)))
