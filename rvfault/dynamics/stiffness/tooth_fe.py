"""Plane-stress finite elements of one involute tooth on its rim, healthy or with a root crack.

An independent check of :mod:`rvfault.dynamics.stiffness.tooth_crack` (the potential-energy tooth): the
same tooth, the same crack, solved as a 2-D elastic body instead of a cantilever beam.

Geometry (gear centre at the origin, tooth axis along +y, SI units). The flanks are the
involutes of the base circle ``r_b``, ``x = ±r sin β(r)``, ``y = r cos β(r)`` with the half
tooth angle ``β(r) = π/(2z) + inv α₀ − inv α_r`` (as in
:mod:`~rvfault.dynamics.stiffness.tooth_crack`), from the root circle ``r_f = m z/2 − 1.25 m`` to the tip circle ``r_a``. The involute must
reach the root circle (``r_b <= r_f``, z >= 42 at 20°, as for the 63-tooth planet): there is
no fillet, the flank meets the root circle at a corner, as the potential-energy model assumes.
The tooth sits on a rim sector between radii ``r_f − d`` and ``r_f`` (d the rim depth) that
spans ``rim_pitches`` base pitches, centred on the tooth; its neighbours are absent (their
share of the rim's stiffness is neglected). The sector's inner arc is clamped; its two radial
cuts are clamped too unless ``free_sides``.

Mesh: structured, 6-node (quadratic) triangles. The tooth is mapped from ``(t, r)``,
``t ∈ [−1, 1]`` across the tooth at ``x = t r sin β(r)``, ``y = r cos β(r)``, so every row of
nodes is a straight section normal to the tooth axis; the bottom row is the root chord
``y_s = r_f cos β(r_f)``, shared with the rim. ``n_thick`` elements across, ``n_height``
along the tooth (graded towards the root), ``n_rim`` through the rim, ``n_side`` in each
rim side (graded away from the tooth).

Root crack of depth q (fraction of the root thickness ``S_f = 2 r_f sin β(r_f)``): a slit along
the root chord from the loaded (+x) flank's root corner to ``x = h_s (1 − 2q)``, made by giving
the tooth its own copy of the chord's nodes there (no contact across it: the tension-side
slit opens under the load, which :func:`solve_tooth` reports). ``n_thick · q`` must be a whole
number (the crack tip on a node).

Load: a unit force along the line of action on the +x flank, ``(−cos α₁, −sin α₁)`` with
``α₁ = α_c − β_c`` as in the potential-energy model, spread as a semi-elliptic (Hertz-like)
pressure of half-width ``b`` along the flank, in consistent nodal loads. The compliance is the
work-conjugate displacement ``f·u / |F|²`` [m/N]: finite for a patch (a point load's would
diverge logarithmically with refinement). It includes the local compression under the patch
(per tooth; the potential-energy model has it in its per-pair Hertz term) and the rim's
deformation (the potential-energy model has Ishikawa's foundation term instead).

Checks (``tests/dynamics/test_tooth_crack_fe.py``): the elements reproduce a slender
cantilever's Timoshenko deflection (−0.15 %); an edge slit in a strip reproduces the crack
compliance that follows from the single-edge-crack bending stress-intensity factor (Tada,
Paris & Irwin's handbook) once the O(h) convergence at the crack tip is extrapolated (+0.2 %);
the healthy tooth's compliance changes by 2.2 % and 0.6 % over two mesh doublings.
:func:`crack_comparison` sets the FE against the potential-energy model
(``benchmarks/crack_stiffness.py`` prints the table).

Examples
--------
>>> from rvfault.dynamics.parts.parameters import Geometry
>>> mesh = tooth_mesh(Geometry(), n_thick=4, n_height=8, n_rim=3, n_side=2)
>>> c = solve_tooth(mesh, [16e-3]).compliance
>>> bool(1e-9 < c[0] < 1e-8)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

from ...errors import ParameterError
from .mesh import DEDENDUM_COEFFICIENT

__all__ = ["ToothMesh", "ToothSolution", "CrackComparison", "tooth_mesh", "stiffness_matrix",
           "load_direction", "flank_load", "solve_tooth", "mesh_sizes", "crack_comparison"]

_E, _NU = 2.06e11, 0.3

# 6-point Gauss rule on the reference triangle (degree 4; Dunavant): area coordinates, weights
# summing to 1/2 (the reference triangle's area)
_G_A, _G_B = 0.445948490915965, 0.091576213509771
_W_A, _W_B = 0.223381589678011 / 2, 0.109951743655322 / 2
_GAUSS = np.array([[_G_A, _G_A], [1 - 2 * _G_A, _G_A], [_G_A, 1 - 2 * _G_A],
                   [_G_B, _G_B], [1 - 2 * _G_B, _G_B], [_G_B, 1 - 2 * _G_B]])
_GAUSS_W = np.array([_W_A] * 3 + [_W_B] * 3)


@dataclass(frozen=True)
class ToothMesh:
    """A meshed tooth on its rim sector [SI].

    Attributes
    ----------
    nodes : ndarray (n, 2)
        Node coordinates [m] (gear centre at the origin, tooth axis +y).
    elements : ndarray (m, 6)
        6-node triangles: corners counter-clockwise, then the midsides of edges 1-2, 2-3, 3-1.
    fixed : ndarray
        Indices of the clamped nodes.
    flank : ndarray
        Nodes of the loaded (+x) flank, root to tip (corner and midside nodes alternate).
    axis : ndarray
        Nodes on the tooth axis (x = 0), root to tip.
    crack_pairs : ndarray (k, 2)
        (tooth-side node, rim-side node) of each node pair on the slit's faces, empty when
        healthy; the crack tip node is shared and not listed.
    geometry : Geometry
    z : int
        Tooth number.
    rb : float
        Base radius [m].
    crack : float
        Crack depth q [-].
    face_width : float
        Face width L [m] (the plane-stress thickness).
    """

    nodes: np.ndarray
    elements: np.ndarray
    fixed: np.ndarray
    flank: np.ndarray
    axis: np.ndarray
    crack_pairs: np.ndarray
    geometry: object
    z: int
    rb: float
    crack: float
    face_width: float


@dataclass(frozen=True)
class ToothSolution:
    """Compliances of a meshed tooth at several load positions.

    Attributes
    ----------
    u : ndarray (p,)
        Roll distances of the load points [m] (contact radius ``√(r_b² + u²)``).
    compliance : ndarray (p,)
        Work-conjugate compliance along the line of action [m/N].
    axis_compliance : ndarray (p,)
        Displacement along the line of action of the tooth-axis point (x = 0) of the section
        through the contact point, per unit load [m/N]: the tooth's deflection without most of
        the local compression under the patch.
    crack_opening : ndarray (p,)
        Smallest opening of the slit's faces normal to the root chord per unit load [m/N]
        (positive: the faces separate everywhere, so contact across them would not act; NaN
        when healthy).
    """

    u: np.ndarray
    compliance: np.ndarray
    axis_compliance: np.ndarray
    crack_opening: np.ndarray


def _inv(a):
    return np.tan(a) - a


def _profile(geometry, z: int):
    """(r_b, r_f, r_a, β(r)) of a standard external gear of z teeth."""
    g = geometry
    m, alpha = g.module, g.pressure_angle
    rb = 0.5 * m * z * math.cos(alpha)
    rf = 0.5 * m * z - DEDENDUM_COEFFICIENT * m
    ra = 0.5 * m * z + g.addendum_coefficient * m
    half0 = math.pi / (2 * z) + float(_inv(alpha))

    def beta(r):
        return half0 - _inv(np.arccos(rb / np.maximum(r, rb)))

    return rb, rf, ra, beta


def _graded(n: int, power: float) -> np.ndarray:
    """2n+1 points on [0, 1] (corners and midsides of n intervals), denser near 0."""
    return np.linspace(0.0, 1.0, 2 * n + 1) ** power


def tooth_mesh(geometry, gear: str = "planet", crack: float = 0.0, n_thick: int = 10,
               n_height: int = 24, n_rim: int = 8, n_side: int = 4, rim_depth: float = 3.0,
               rim_pitches: float = 3.0, free_sides: bool = False) -> ToothMesh:
    """Mesh one tooth of the sun or planet of ``geometry`` on its rim sector.

    Parameters
    ----------
    geometry : Geometry
        Module, pressure angle, addendum, face width and tooth numbers [SI].
    gear : {"planet", "sun"}
        Which gear's tooth (the involute must reach its root circle).
    crack : float
        Root crack depth q [-], a fraction of the root thickness, 0 <= q < 1; ``n_thick·q``
        must be a whole number.
    n_thick, n_height, n_rim, n_side : int
        Elements across the tooth, along its height, through the rim and in each rim side.
    rim_depth : float
        Rim depth below the root circle [modules].
    rim_pitches : float
        Angular span of the rim sector [tooth pitches], > 1.
    free_sides : bool
        Leave the sector's radial cuts free (default: clamped, like the inner arc).

    Returns
    -------
    ToothMesh

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> mesh = tooth_mesh(Geometry(), crack=0.5, n_thick=4, n_height=6, n_rim=2, n_side=2)
    >>> mesh.elements.shape[1], len(mesh.crack_pairs)
    (6, 4)
    """
    if gear not in ("planet", "sun"):
        raise ParameterError("gear", f"{gear!r}", "use 'planet' or 'sun'")
    for name, v in (("n_thick", n_thick), ("n_height", n_height), ("n_rim", n_rim),
                    ("n_side", n_side)):
        if not isinstance(v, int) or v < 1:
            raise ParameterError(name, f"must be a positive integer, got {v!r}",
                                 "give e.g. 10")
    if not (0.0 <= crack < 1.0):
        raise ParameterError("crack", f"must be a depth fraction in [0, 1), got {crack!r}",
                             "give q, e.g. 0.3")
    tip_cells = n_thick * crack
    if abs(tip_cells - round(tip_cells)) > 1e-9:
        raise ParameterError("n_thick", f"{n_thick} puts the tip of a q={crack} crack between "
                             "nodes", f"make n_thick*q whole, e.g. n_thick="
                             f"{10 * max(1, n_thick // 10)}")
    if rim_depth <= 0 or rim_pitches <= 1:
        raise ParameterError("rim_depth, rim_pitches", f"{rim_depth!r}, {rim_pitches!r}",
                             "give a positive depth and a span of more than one pitch")
    g = geometry
    z = g.sun_teeth if gear == "sun" else g.planet_teeth
    rb, rf, ra, beta = _profile(g, z)
    if rb > rf:
        raise ParameterError("gear", f"the {gear}'s involute starts above its root circle "
                             f"(r_b {rb * 1e3:.3f} mm > r_f {rf * 1e3:.3f} mm); this mesh has no "
                             "radial flank or fillet", "check the planet (z >= 42 at 20°)")
    m = g.module
    beta_f = float(beta(rf))
    h_s, y_s = rf * math.sin(beta_f), rf * math.cos(beta_f)

    # tooth grid: i across (t = -1..1), j up the tooth (r = rf..ra), fine index = corners+midsides
    t = np.linspace(-1.0, 1.0, 2 * n_thick + 1)
    r = rf + (ra - rf) * _graded(n_height, 1.3)
    b = beta(r)
    tx = t[:, None] * (r * np.sin(b))[None, :]
    ty = np.broadcast_to((r * np.cos(b))[None, :], tx.shape)

    # rim top row: left side (root arc), the tooth's root chord, right side; the inner arc below
    phi_side = beta_f + (math.pi * rim_pitches / z - beta_f) * _graded(n_side, 1.6)[1:]
    top_x = np.concatenate([-rf * np.sin(phi_side[::-1]), tx[:, 0], rf * np.sin(phi_side)])
    top_y = np.concatenate([rf * np.cos(phi_side[::-1]), ty[:, 0], rf * np.cos(phi_side)])
    phi = np.arctan2(top_x, top_y)
    r_in = rf - rim_depth * m
    w = 1.0 - _graded(n_rim, 1.4)[::-1]                 # 0 (inner arc) .. 1 (top), dense at top
    rx = r_in * np.sin(phi)[:, None] + (top_x - r_in * np.sin(phi))[:, None] * w[None, :]
    ry = r_in * np.cos(phi)[:, None] + (top_y - r_in * np.cos(phi))[:, None] * w[None, :]
    nc, nk = rx.shape

    rim_id = np.arange(nc * nk).reshape(nc, nk)
    n_rim_nodes = nc * nk
    offset = 2 * n_side                                  # column of the tooth's left corner
    ni, nj = tx.shape
    tooth_id = np.empty((ni, nj), dtype=np.int64)
    tooth_id[:, 0] = rim_id[offset:offset + ni, -1]
    tooth_id[:, 1:] = n_rim_nodes + np.arange(ni * (nj - 1)).reshape(ni, nj - 1)
    coords = [np.column_stack([rx.ravel(), ry.ravel()]),
              np.column_stack([tx[:, 1:].ravel(), ty[:, 1:].ravel()])]
    n_nodes = n_rim_nodes + ni * (nj - 1)
    pairs = np.empty((0, 2), dtype=np.int64)
    if crack > 0:
        i_tip = int(round(2 * n_thick * (1.0 - crack)))  # fine index of the crack tip
        cracked = np.arange(i_tip + 1, ni)
        new = n_nodes + np.arange(cracked.size)
        pairs = np.column_stack([new, tooth_id[cracked, 0]])
        coords.append(np.column_stack([tx[cracked, 0], ty[cracked, 0]]))
        tooth_id[cracked, 0] = new
        n_nodes += cracked.size
    nodes = np.vstack(coords)

    elements = np.vstack([_t6_blocks(rim_id), _t6_blocks(tooth_id)])
    elements = _counter_clockwise(nodes, elements)

    fixed = [rim_id[:, 0]]
    if not free_sides:
        fixed += [rim_id[0, :], rim_id[-1, :]]
    fixed = np.unique(np.concatenate(fixed))
    flank = tooth_id[-1, :].copy()
    axis = tooth_id[n_thick, :].copy()
    return ToothMesh(nodes, elements, fixed, flank, axis, pairs, g, z, rb, float(crack),
                     g.face_width)


def _t6_blocks(ids: np.ndarray) -> np.ndarray:
    """Two 6-node triangles per 3×3 block of a fine (corners + midsides) node grid."""
    a = ids[0:-2:2, 0:-2:2].ravel()
    b = ids[2::2, 0:-2:2].ravel()
    c = ids[2::2, 2::2].ravel()
    d = ids[0:-2:2, 2::2].ravel()
    ab, bc = ids[1:-1:2, 0:-2:2].ravel(), ids[2::2, 1:-1:2].ravel()
    cd, da = ids[1:-1:2, 2::2].ravel(), ids[0:-2:2, 1:-1:2].ravel()
    ac = ids[1:-1:2, 1:-1:2].ravel()
    return np.vstack([np.column_stack([a, b, c, ab, bc, ac]),
                      np.column_stack([a, c, d, ac, cd, da])])


def _counter_clockwise(nodes, el):
    p = nodes[el[:, :3]]
    area2 = ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
             - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    flip = area2 < 0
    el = el.copy()
    el[flip] = el[flip][:, [0, 2, 1, 5, 4, 3]]
    return el


def _shape_derivatives(xi, eta):
    """dN/dξ and dN/dη (6,) of the 6-node triangle at (ξ, η)."""
    l1 = 1.0 - xi - eta
    dxi = np.array([1 - 4 * l1, 4 * xi - 1, 0.0, 4 * (l1 - xi), 4 * eta, -4 * eta])
    deta = np.array([1 - 4 * l1, 0.0, 4 * eta - 1, -4 * xi, 4 * xi, 4 * (l1 - eta)])
    return dxi, deta


def stiffness_matrix(mesh: ToothMesh, E: float = _E, nu: float = _NU):
    """Global plane-stress stiffness matrix [N/m] (CSC, DOFs ``[u₀, v₀, u₁, v₁, ...]``).

    Parameters
    ----------
    mesh : ToothMesh
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio [-].

    Returns
    -------
    scipy.sparse.csc_matrix
    """
    D = E / (1 - nu * nu) * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, 0.5 * (1 - nu)]])
    xy = mesh.nodes[mesh.elements]                       # (m, 6, 2)
    ke = np.zeros((len(xy), 12, 12))
    for (xi, eta), wgt in zip(_GAUSS, _GAUSS_W):
        dxi, deta = _shape_derivatives(xi, eta)
        J = np.stack([dxi @ xy, deta @ xy], axis=1)      # (m, 2, 2): rows d/dξ, d/dη
        det = J[:, 0, 0] * J[:, 1, 1] - J[:, 0, 1] * J[:, 1, 0]
        if np.any(det <= 0):
            raise ParameterError("mesh", "an element is inverted", "use a finer n_height/n_rim")
        inv = np.stack([np.stack([J[:, 1, 1], -J[:, 0, 1]], -1),
                        np.stack([-J[:, 1, 0], J[:, 0, 0]], -1)], 1) / det[:, None, None]
        dN = inv @ np.stack([dxi, deta])                 # (m, 2, 6): d/dx, d/dy
        B = np.zeros((len(xy), 3, 12))
        B[:, 0, 0::2] = dN[:, 0]
        B[:, 1, 1::2] = dN[:, 1]
        B[:, 2, 0::2] = dN[:, 1]
        B[:, 2, 1::2] = dN[:, 0]
        ke += (wgt * det * mesh.face_width)[:, None, None] * np.einsum(
            "mki,kl,mlj->mij", B, D, B, optimize=True)
    dof = np.empty((len(xy), 12), dtype=np.int64)
    dof[:, 0::2] = 2 * mesh.elements
    dof[:, 1::2] = 2 * mesh.elements + 1
    rows = np.repeat(dof, 12, axis=1).ravel()
    cols = np.tile(dof, (1, 12)).ravel()
    n = 2 * len(mesh.nodes)
    return scipy.sparse.csc_matrix((ke.ravel(), (rows, cols)), shape=(n, n))


def load_direction(mesh: ToothMesh, u: float) -> np.ndarray:
    """Unit vector of the contact force on the +x flank at roll distance u [m].

    Along the line of action, ``(−cos α₁, −sin α₁)`` with ``α₁ = arccos(r_b/r_c) − β(r_c)``,
    the load angle of :func:`rvfault.dynamics.stiffness.tooth_crack.tooth_compliance`.

    Parameters
    ----------
    mesh : ToothMesh
    u : float
        Roll distance [m] (contact radius ``√(r_b² + u²)``).

    Returns
    -------
    ndarray (2,)
    """
    _, _, _, beta = _profile(mesh.geometry, mesh.z)
    rc = math.hypot(mesh.rb, u)
    a1 = math.acos(mesh.rb / rc) - float(beta(rc))
    return np.array([-math.cos(a1), -math.sin(a1)])


def flank_load(mesh: ToothMesh, u: float, half_width: float = 0.1e-3) -> np.ndarray:
    """Consistent nodal force vector [N] of a unit contact force at roll distance u [m].

    A semi-elliptic pressure of half-width ``half_width`` [m] (along the flank, centred at the
    contact radius ``√(r_b² + u²)``), acting along :func:`load_direction`, integrated against
    the quadratic edge shape functions of the flank and scaled to a total of exactly 1 N.

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> mesh = tooth_mesh(Geometry(), n_thick=4, n_height=8, n_rim=2, n_side=2)
    >>> f = flank_load(mesh, 16e-3)
    >>> round(float(np.hypot(f[0::2].sum(), f[1::2].sum())), 12)
    1.0
    """
    p = mesh.nodes[mesh.flank]
    rad = np.hypot(p[:, 0], p[:, 1])
    rc = math.hypot(mesh.rb, u)
    if not (rad[0] < rc < rad[-1]):
        raise ParameterError("u", f"{u!r} m puts the contact radius {rc * 1e3:.3f} mm off the "
                             f"flank ({rad[0] * 1e3:.3f}-{rad[-1] * 1e3:.3f} mm)",
                             "give a roll distance on the active profile")
    # arc length along the flank polyline of its fine nodes
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    s_c = float(np.interp(rc, rad, s))
    if s_c - half_width < 0 or s_c + half_width > s[-1]:
        raise ParameterError("half_width", f"{half_width!r} m runs the load patch off the flank",
                             "load further from the tip and root, or narrow the patch")
    weights = np.zeros(len(p))
    xi = (np.arange(64) + 0.5) / 64                      # midpoint rule on each quadratic edge
    shape = np.stack([2 * (xi - 0.5) * (xi - 1), 4 * xi * (1 - xi), 2 * xi * (xi - 0.5)])
    for e in range(0, len(p) - 2, 2):
        se = s[e] + (s[e + 2] - s[e]) * xi
        pres = np.sqrt(np.clip(1.0 - ((se - s_c) / half_width) ** 2, 0.0, None))
        weights[e:e + 3] += shape @ pres * (s[e + 2] - s[e]) / 64
    weights /= weights.sum()
    d = load_direction(mesh, u)
    f = np.zeros(2 * len(mesh.nodes))
    f[2 * mesh.flank] = weights * d[0]
    f[2 * mesh.flank + 1] = weights * d[1]
    return f


def solve_tooth(mesh: ToothMesh, u, half_width: float = 0.1e-3, E: float = _E,
                nu: float = _NU) -> ToothSolution:
    """Compliance of the meshed tooth along the line of action at roll distances u [m].

    Parameters
    ----------
    mesh : ToothMesh
    u : array_like
        Roll distances of the load points [m] (contact radius ``√(r_b² + u²)``).
    half_width : float
        Half-width of the load patch along the flank [m].
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio [-].

    Returns
    -------
    ToothSolution
    """
    u = np.atleast_1d(np.asarray(u, dtype=float))
    K = stiffness_matrix(mesh, E, nu)
    n = K.shape[0]
    fixed = np.concatenate([2 * mesh.fixed, 2 * mesh.fixed + 1])
    free = np.setdiff1d(np.arange(n), fixed)
    lu = scipy.sparse.linalg.splu(K[free][:, free].tocsc())
    F = np.column_stack([flank_load(mesh, ui, half_width) for ui in u])
    U = np.zeros_like(F)
    U[free] = lu.solve(F[free])
    compliance = np.einsum("ij,ij->j", F, U)
    _, _, _, beta = _profile(mesh.geometry, mesh.z)
    y_axis = mesh.nodes[mesh.axis, 1]
    axis_c = np.empty(u.shape)
    for k, uk in enumerate(u):
        rc = math.hypot(mesh.rb, uk)
        yc = rc * math.cos(float(beta(rc)))
        d = load_direction(mesh, uk)
        axis_c[k] = (d[0] * np.interp(yc, y_axis, U[2 * mesh.axis, k])
                     + d[1] * np.interp(yc, y_axis, U[2 * mesh.axis + 1, k]))
    if len(mesh.crack_pairs):
        top, bottom = mesh.crack_pairs[:, 0], mesh.crack_pairs[:, 1]
        # opening normal to the chord (+y: the tooth side above the rim side)
        opening = (U[2 * top + 1] - U[2 * bottom + 1]).min(axis=0)
    else:
        opening = np.full(u.shape, np.nan)
    return ToothSolution(u, compliance, axis_c, opening)


def mesh_sizes(scale: int) -> dict:
    """Element counts of the mesh family used here, ``scale`` = 1, 2, 4, ...: ``n_thick = 10 s``
    (so that q = 0.1 k puts the crack tip on a node), ``n_height = 24 s``, ``n_rim = 8 s``,
    ``n_side = 4 s``.

    Examples
    --------
    >>> mesh_sizes(2)
    {'n_thick': 20, 'n_height': 48, 'n_rim': 16, 'n_side': 8}
    """
    if not isinstance(scale, int) or scale < 1:
        raise ParameterError("scale", f"must be a positive integer, got {scale!r}",
                             "give 1, 2 or 4")
    return {"n_thick": 10 * scale, "n_height": 24 * scale, "n_rim": 8 * scale,
            "n_side": 4 * scale}


@dataclass(frozen=True)
class CrackComparison:
    """The planet tooth's crack-induced stiffness loss, finite elements against the
    potential-energy model (:func:`rvfault.dynamics.stiffness.tooth_crack.tooth_compliance`).

    Rows are crack depths, columns load positions.

    Attributes
    ----------
    cracks : ndarray (nq,)
        Crack depths q [-].
    position : ndarray (np,)
        Load positions [mesh cycles since the planet tooth entered contact at its tip], as in
        :func:`rvfault.dynamics.stiffness.tooth_crack.mesh_drop_table`.
    u : ndarray (np,)
        Roll distances on the planet [m].
    radius : ndarray (np,)
        Contact radii [m].
    fe_healthy, pe_healthy : ndarray (np,)
        Healthy tooth compliance [m/N]: FE (work-conjugate, with the rim and the local
        compression under the load patch) and potential-energy (bending, shear, axial,
        foundation; no Hertz).
    fe, pe : ndarray (nq, np)
        Cracked tooth compliance [m/N].
    fe_reduction, pe_reduction : ndarray (nq, np)
        Tooth stiffness reduction ``1 − k_cracked / k_healthy`` [-], each model with its own
        healthy tooth.
    fe_axis_reduction : ndarray (nq, np)
        The FE reduction measured with the tooth-axis displacement
        (:attr:`ToothSolution.axis_compliance`) instead of the work-conjugate one: the FE
        tooth without most of the local compression under the patch [-].
    fe_mesh_drop, pe_mesh_drop : ndarray (nq, np)
        Relative drop of the sun-planet mesh stiffness [-] when the crack's compliance increase
        ``Δc`` is the FE's or the potential-energy model's, both added to the potential-energy
        pair (sun tooth, planet tooth, Hertz) and shared with the other pair in double contact,
        as :func:`~rvfault.dynamics.stiffness.tooth_crack.mesh_drop_table` does (without its ramp).
    crack_opening : ndarray (nq, np)
        Smallest FE opening of the slit per unit load [m/N] (> 0: no contact across it).
    """

    cracks: np.ndarray
    position: np.ndarray
    u: np.ndarray
    radius: np.ndarray
    fe_healthy: np.ndarray
    pe_healthy: np.ndarray
    fe: np.ndarray
    pe: np.ndarray
    fe_reduction: np.ndarray
    pe_reduction: np.ndarray
    fe_axis_reduction: np.ndarray
    fe_mesh_drop: np.ndarray
    pe_mesh_drop: np.ndarray
    crack_opening: np.ndarray


def crack_comparison(geometry, cracks=(0.1, 0.2, 0.3, 0.5), position=None, scale: int = 2,
                     half_width: float = 0.1e-3, **mesh_options) -> CrackComparison:
    """Compare the FE planet tooth's crack-induced stiffness loss with the potential-energy one.

    Parameters
    ----------
    geometry : Geometry
    cracks : sequence of float
        Crack depths q [-] (``10·scale·q`` whole).
    position : sequence of float, optional
        Load positions [mesh cycles since the planet tooth entered contact]; default: 0.1
        (near the tip), ε − 1 (highest point of single contact), 1 (lowest point of single
        contact), 0.95 ε (near the end of contact).
    scale : int
        Mesh density (:func:`mesh_sizes`).
    half_width : float
        Half-width of the FE load patch [m].
    **mesh_options
        Passed to :func:`tooth_mesh` (``rim_depth``, ``rim_pitches``, ``free_sides``).

    Returns
    -------
    CrackComparison

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> c = crack_comparison(Geometry(), cracks=(0.3,), position=(0.7,), scale=1)
    >>> bool(0.2 < c.fe_reduction[0, 0] < 0.4 and 0.2 < c.pe_reduction[0, 0] < 0.4)
    True
    """
    from .mesh import contact_ratio
    from .tooth_crack import pair_stiffness, tooth_compliance

    g = geometry
    eps = contact_ratio(g)
    pb = math.pi * g.module * math.cos(g.pressure_angle)
    if position is None:
        position = (0.1, eps - 1.0, 1.0, 0.95 * eps)
    pos = np.asarray(position, dtype=float)
    cracks = np.asarray(cracks, dtype=float)
    z = g.planet_teeth
    rb, _, ra, _ = _profile(g, z)
    u = math.sqrt(ra * ra - rb * rb) - pos * pb
    sizes = {**mesh_sizes(scale), **{k: v for k, v in mesh_options.items() if k in
                                     ("n_thick", "n_height", "n_rim", "n_side")}}
    options = {k: v for k, v in mesh_options.items() if k not in sizes}
    healthy = solve_tooth(tooth_mesh(g, "planet", 0.0, **sizes, **options), u, half_width)
    fe_h = healthy.compliance
    fe, axis, opening = (np.empty((cracks.size, pos.size)) for _ in range(3))
    for i, q in enumerate(cracks):
        sol = solve_tooth(tooth_mesh(g, "planet", float(q), **sizes, **options), u, half_width)
        fe[i], axis[i], opening[i] = sol.compliance, sol.axis_compliance, sol.crack_opening
    pe_h = tooth_compliance(u, z, g, rb)
    pe = np.array([tooth_compliance(u, z, g, rb, float(q)) for q in cracks]).reshape(fe.shape)

    s = pos * pb
    k_pair = pair_stiffness(g, s, "planet")
    other = np.zeros_like(s)
    early, late = pos < eps - 1.0, pos > 1.0
    other[early] = pair_stiffness(g, s[early] + pb, "planet")
    other[late] = pair_stiffness(g, s[late] - pb, "planet")

    def mesh_drop(dc):
        k_c = 1.0 / (1.0 / k_pair + dc)
        return (k_pair - k_c) / (k_pair + other)

    return CrackComparison(cracks, pos, u, np.hypot(rb, u), fe_h, pe_h, fe, pe,
                           1.0 - fe_h / fe, 1.0 - pe_h / pe,
                           1.0 - healthy.axis_compliance / axis, mesh_drop(fe - fe_h),
                           mesh_drop(pe - pe_h), opening)
