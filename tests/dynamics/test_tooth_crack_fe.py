"""The potential-energy cracked tooth (:mod:`rvfault.dynamics.stiffness.tooth_crack`) against the
plane-stress finite-element tooth (:mod:`rvfault.dynamics.stiffness.tooth_fe`), issue #11.

The FE is checked first (a slender cantilever against beam theory, mesh convergence of the
healthy tooth, the load along the line of action, the slit opening), then used as the
reference for the crack's stiffness loss on the planet of ``Geometry()``. Numbers quoted in
the comments are the measured ones (``python benchmarks/crack_stiffness.py``, scale 4, and the
scale-2 fixture here, which differs from scale 4 by at most 0.003 on a reduction).
"""

import math

import numpy as np
import pytest
import scipy.sparse.linalg

from rvfault.dynamics.stiffness.mesh import contact_ratio
from rvfault.dynamics.parts.parameters import Geometry
from rvfault.dynamics.stiffness.tooth_fe import (ToothMesh, _t6_blocks, crack_comparison, flank_load,
                                       load_direction, mesh_sizes, solve_tooth,
                                       stiffness_matrix, tooth_mesh)
from rvfault.errors import ParameterError

G = Geometry()
E, NU = 2.06e11, 0.3
CRACKS = (0.1, 0.2, 0.3, 0.5)
EPS = contact_ratio(G)
# load positions [mesh cycles since the planet tooth entered contact at its tip]: near the
# tip, highest and lowest points of single contact, near the end of contact (low on the flank)
POSITIONS = (0.1, EPS - 1.0, 1.0, 0.95 * EPS)
UPPER = slice(0, 3)          # the tip and single-contact positions
LOW = 3                      # near the end of contact


@pytest.fixture(scope="module")
def comparison():
    return crack_comparison(G, CRACKS, POSITIONS, scale=2)


def test_t6_elements_reproduce_a_slender_cantilever():
    # element and assembly check independent of the tooth: a 20 x 1 mm strip (10 mm wide)
    # clamped at x = 0 with a 1 N shear at its free end; Timoshenko beam theory
    # P L^3/(3 E I) + P L/(k G A), k = 5/6. At L/h = 20 the clamped end's local warping and the
    # end-load distribution change the tip deflection by < 0.5 %: tolerance 1 % (measured
    # -0.15 %).
    length, h, b = 20e-3, 1e-3, 10e-3
    delta = strip_compliance(40, 4, 0.0, length, h, b)
    inertia, area, shear = b * h ** 3 / 12, b * h, E / (2 * (1 + NU))
    beam = length ** 3 / (3 * E * inertia) + length / (5 / 6 * shear * area)
    assert delta == pytest.approx(beam, rel=0.01), (delta, beam)


def strip_compliance(nx, ny, crack, length=20e-3, h=1e-3, b=10e-3, x_crack=5e-3):
    """Tip compliance [m/N] of a clamped strip (nx x ny quadratic-triangle pairs) under a 1 N
    end shear, with an edge slit of depth ``crack·h`` from its tension (-y) edge at x_crack."""
    xs, ys = np.linspace(0, length, 2 * nx + 1), np.linspace(-h / 2, h / 2, 2 * ny + 1)
    ids = np.arange(xs.size * ys.size).reshape(xs.size, ys.size)
    nodes = np.column_stack([np.repeat(xs, ys.size), np.tile(ys, xs.size)])
    ic, na = int(round(x_crack / length * 2 * nx)), int(round(crack * 2 * ny))
    right = ids.copy()                                 # the slit: the right side's own nodes
    right[ic, :na] = len(nodes) + np.arange(na)
    nodes = np.vstack([nodes, nodes[ids[ic, :na]]])
    elements = np.vstack([_t6_blocks(ids[:ic + 1]), _t6_blocks(right[ic:])])
    mesh = ToothMesh(nodes, elements, ids[0], ids[-1], ids[:, ny], np.empty((0, 2)), G, 63,
                     0.0, 0.0, b)
    K = stiffness_matrix(mesh, E, NU)
    fixed = np.concatenate([2 * ids[0], 2 * ids[0] + 1])
    free = np.setdiff1d(np.arange(K.shape[0]), fixed)
    f = np.zeros(K.shape[0])
    tip = ids[-1]
    for e in range(0, tip.size - 2, 2):               # uniform shear, consistent nodal loads
        f[2 * tip[e:e + 3] + 1] += np.array([1, 4, 1]) / 6 * (ys[e + 2] - ys[e]) / h
    u = np.zeros_like(f)
    u[free] = scipy.sparse.linalg.spsolve(K[free][:, free].tocsc(), f[free])
    return float(f @ u)


def test_the_slit_reproduces_the_edge_crack_compliance_of_fracture_mechanics():
    # the crack model's check: a slit of depth a = 0.3 h in the strip, 15 mm from the load.
    # Its compliance increase from the energy release rate, dC = L^2 (72 pi / (E b h^2))
    # int_0^{a/h} x F(x)^2 dx, with the single-edge-crack bending factor
    # F(x) = 1.122 - 1.40 x + 7.33 x^2 - 13.08 x^3 + 14.0 x^4 (Brown & Srawley's fit, Tada,
    # Paris & Irwin, "The Stress Analysis of Cracks Handbook", within 0.2 % for x <= 0.6).
    # The slit converges as O(h) (the crack-tip singularity): measured -11.0 % (10 elements
    # through the strip) and -5.4 % (20); their Richardson extrapolation 2 dC_20 - dC_10 is
    # +0.2 %. Tolerances: below the reference on both meshes, the error halving (ratio 1.7-2.3),
    # the extrapolation within 2 %.
    a, lever = 0.3, 15e-3
    x = np.linspace(0.0, a, 2001)
    F = 1.122 - 1.40 * x + 7.33 * x ** 2 - 13.08 * x ** 3 + 14.0 * x ** 4
    g = x * F ** 2
    integral = float(np.sum(0.5 * (g[1:] + g[:-1]) * np.diff(x)))
    reference = lever ** 2 * 72 * math.pi / (E * 10e-3 * 1e-3 ** 2) * integral
    dc = {n: strip_compliance(10 * n, n, a) - strip_compliance(10 * n, n, 0.0) for n in (10, 20)}
    e10, e20 = dc[10] / reference - 1, dc[20] / reference - 1
    assert e10 < e20 < 0, (e10, e20)
    assert 1.7 < e10 / e20 < 2.3, (e10, e20)
    assert (2 * dc[20] - dc[10]) == pytest.approx(reference, rel=0.02)


def test_healthy_tooth_compliance_converges(comparison):
    # measured largest changes: 2.2 % from scale 1 to 2, 0.6 % from 2 to 4 (a ratio of 3.6,
    # near the h^2 of the patch-loaded quadratic elements): tolerances 3 % and 1 %, and the
    # change must at least halve with each refinement
    u = comparison.u
    c1, c2, c4 = (solve_tooth(tooth_mesh(G, **mesh_sizes(s)), u).compliance for s in (1, 2, 4))
    np.testing.assert_allclose(c2, comparison.fe_healthy, rtol=1e-12)
    d12, d24 = np.abs(c2 / c1 - 1).max(), np.abs(c4 / c2 - 1).max()
    assert d12 < 0.03 and d24 < 0.01, (d12, d24)
    assert d24 < 0.5 * d12, (d12, d24)


def test_the_load_is_a_unit_force_normal_to_the_loaded_flank():
    mesh = tooth_mesh(G, **mesh_sizes(2))
    p = mesh.nodes[mesh.flank]
    r = np.hypot(p[:, 0], p[:, 1])
    for u in crack_comparison(G, (), POSITIONS, scale=1).u:
        f = flank_load(mesh, u)
        assert math.hypot(f[0::2].sum(), f[1::2].sum()) == pytest.approx(1.0, rel=1e-12)
        k = int(np.searchsorted(r, math.hypot(mesh.rb, u)))
        tangent = (p[k + 1] - p[k - 1]) / np.linalg.norm(p[k + 1] - p[k - 1])
        d = load_direction(mesh, u)
        assert abs(d @ tangent) < 0.01                  # the involute's normal is the LOA
        assert d[0] < 0 and d[1] < 0                     # pushes into the tooth, towards the root


def test_fe_reduction_grows_with_depth_falls_towards_the_root_and_the_slit_opens(comparison):
    R = comparison.fe_reduction
    assert np.all(R > 0) and np.all(np.diff(R, axis=0) > 0), R
    # a root crack weakens the tooth most when the moment arm is longest (load near the tip)
    assert np.all(np.diff(R, axis=1) < 0), R
    # the slit's faces separate at every node pair for every load: no contact across them,
    # so the FE's open slit is the right model
    assert np.all(comparison.crack_opening > 0)
    np.testing.assert_allclose(
        solve_tooth(tooth_mesh(G, crack=0.0, **mesh_sizes(1)), comparison.u).compliance,
        solve_tooth(tooth_mesh(G, **mesh_sizes(1)), comparison.u).compliance, rtol=1e-12)


def test_the_crack_tip_must_sit_on_a_node():
    with pytest.raises(ParameterError, match="n_thick"):
        tooth_mesh(G, crack=0.15, n_thick=10)
    with pytest.raises(ParameterError, match="root circle"):
        tooth_mesh(G, gear="sun")                        # z = 21: the involute starts above r_f


def test_potential_energy_agrees_with_fe_for_moderate_and_deep_cracks(comparison):
    c = comparison
    # (1) the mesh-stiffness drop the dataset uses (each model's crack compliance increase dc
    # on the same potential-energy pair, shared in double contact): PE/FE measured 0.79-1.02
    # at q = 0.3 and 0.88-1.18 at q = 0.5 over all four positions. Tolerance 25 %: the FE's
    # own choices (free or clamped rim cuts, rim depth, patch width) move its reduction by up
    # to 0.019 (10 % at q = 0.2) and its dc converges only as O(h) at the crack tip (2.7 %
    # from scale 2 to 4); the rest is the models' difference (slit vs straight-line limit).
    ratio = c.pe_mesh_drop / c.fe_mesh_drop
    deep = np.isin(c.cracks, (0.3, 0.5))
    assert np.all((ratio[deep] > 0.75) & (ratio[deep] < 1.25)), ratio
    # (2) the tooth-alone reduction 1 - k_c/k_h, each model with its own healthy tooth, at the
    # tip and single-contact positions for q = 0.2-0.3: PE/FE measured 0.86-1.23 with the
    # FE's work-conjugate compliance (its healthy tooth includes the local compression under
    # the patch and the rim: 1.0-1.7x the PE tooth there) and 0.70-0.94 with the FE's
    # tooth-axis displacement (which leaves most of the local compression out). The two FE
    # measures bracket the tooth-alone value, so the tolerance is their spread plus the FE's
    # own 10 %: PE/FE within 0.65-1.35 for both.
    mid = np.isin(c.cracks, (0.2, 0.3))
    for fe in (c.fe_reduction, c.fe_axis_reduction):
        r = c.pe_reduction[mid][:, UPPER] / fe[mid][:, UPPER]
        assert np.all((r > 0.65) & (r < 1.35)), r


def test_where_potential_energy_and_fe_disagree(comparison):
    # recorded, not hidden (the README's statement rests on these):
    c = comparison
    dc_fe, dc_pe = c.fe - c.fe_healthy, c.pe - c.pe_healthy
    shallow = c.cracks == 0.1
    # shallow cracks: the straight-line limit misses the slit's crack-tip compliance; PE gives
    # 0.44-0.58 of the FE's dc and 0.46-0.60 of its mesh drop (measured)
    assert np.all(dc_pe[shallow] / dc_fe[shallow] < 0.7), dc_pe / dc_fe
    assert np.all(c.pe_mesh_drop[shallow] / c.fe_mesh_drop[shallow] < 0.7)
    # deep crack, load near the tip: the removed material above the crack line overstates the
    # loss; PE's dc is 1.56x the FE's (measured), its mesh drop 1.18x (shared, double contact)
    deep = c.cracks == 0.5
    assert dc_pe[deep][0, 0] / dc_fe[deep][0, 0] > 1.3
    # low on the flank the PE healthy tooth is 3.6x stiffer than the FE's (no local
    # compression, a stiff foundation term), so its *relative* tooth reduction is 2.1-2.3x the
    # FE's work-conjugate one for q >= 0.2, while against the FE's tooth-axis measure it is
    # 0.9-1.36x: a baseline difference, not a crack one (the mesh drop uses dc and is 0.48-0.88)
    low = c.pe_reduction[1:, LOW] / c.fe_reduction[1:, LOW]
    assert np.all(low > 1.8), low
    assert np.all(c.pe_reduction[:, LOW] / c.fe_axis_reduction[:, LOW] < 1.5)
