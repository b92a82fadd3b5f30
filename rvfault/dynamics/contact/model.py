"""The reducer model with a pin-resolved, one-sided cycloid contact and one load path per crank.

Same 16 coordinates as :mod:`rvfault.dynamics.assembly.matrices` (deviations from the rigid motion). The
equations are

    J q'' + C_L q' + K_L(τ) q + Σ_k b_k M_k(b_k·q, b_k·q', angles) = i T_in·(load) + F_ε(angles),

* ``K_L``, ``C_L``: the paper model's elements except its cycloid springs, with the lumped
  "N cranks in parallel" disc-to-carrier element split into **one element per crank** (eccentric
  bearing in series with the crank's support bearing, ``δ = a(θ_dk − θ_H) + ε_rot,jk``), the
  eccentric bearings per crank and disc (``δ = e(φ_jk − ψ_k) + ε_orb,jk``) and the sun-planet
  meshes (``δ_j = a_j·q + ε_mesh,j``, stiffness ``k_j(τ)`` a function of the mesh phase τ);
* ``M_k``: the pins' moment on disc k, ``Σ_i F_ki l_ki`` (:mod:`rvfault.dynamics.contact.cycloid`);
* ``F_ε = −Σ k ε a``: the crank, carrier, bearing, sun and planet errors on their elements.

Errors on the crank load paths (``D_jk``: displacement of eccentric k of crank j, housing frame)
-----------------------------------------------------------------------------------------------
``D_jk = R(β_0)(x, −y)_ecc + R(Θ_H + 2πj/N)(r, t)_hole + R(Θ_H)(x, y)_main`` (the crank frame's
y axis is the eccentric's direction of motion ``ô = −i ê``). On the crank's own elements:

* eccentric bearing: ``ε_orb,jk = D_jk·ô_k`` (an eccentric ahead along its orbit pushes the
  disc): a constant for eccentric runout (a phase error of that crank: unequal load sharing),
  a line at the crank frequency for a carrier-hole error;
* crank-to-carrier element: ``ε_rot,jk = −D_jk·ŝ_j`` (ŝ_j: tangent of the crank circle at crank j);
* disc k's profile translates by the radial part of the mean ``mean_j(D_jk·ê_k) ê_k``
  (the torsional model has no radial coordinate: radially the disc follows its eccentrics);
* sun-planet mesh j, along its line of action ``l̂_j = cos α ŝ_j + sin α r̂_j`` (the sun's force
  on planet j): ``ε_mesh,j = D_s·l̂_j − (D_hole,j + D_main + D_planet,j)·l̂_j`` with the sun
  runout turning with Θ_in and the planet runout with the crank.

A static solver (:func:`static_state`) solves the same equations without the inertia and
damping terms, by Newton's method on the two disc coordinates s_k: the rest is linear and is
eliminated exactly.

Examples
--------
>>> sys_ = contact_system()
>>> st = static_state(sys_, 10.337, 0.0)
>>> round(float(st.moment.sum() / (39 * 3 * 10.337)), 9)    # torque balance Σ M_k = z_g (z2/z1) T_in
1.0
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ... import units
from ...errors import ParameterError, SolverError
from .cycloid import (CycloidStageDesign, cycloid_stage_example, eccentric_offsets,
                              pin_contact_forces, profile_gap, rigid_angles)
from ..assembly.matrices import SystemMatrices, system_matrices
from ..parts.parameters import OperatingPoint, ReducerDesign, paper_operating_point, reducer_example

__all__ = ["ContactSystem", "contact_system", "pack_errors", "ErrorArrays", "element_errors",
           "run_mesh_stiffness",
           "pin_terms", "disc_moments", "StaticState", "static_state", "static_sweep",
           "stiffness_report", "stage_stiffness", "static_coordinates", "rigid_body_mode"]


def _damping(ratio, k, a, J):
    return 2.0 * ratio * math.sqrt(k / float(a @ (a / J)))


@dataclass(frozen=True, eq=False)
class ContactSystem:
    """Matrices and element data of the contact model [SI].

    Attributes
    ----------
    design : ReducerDesign
    stage : CycloidStageDesign
    linear : SystemMatrices
        The paper's linear equivalent model ("paper-linear"), for reference.
    J : ndarray (n,)
        Inertias [kg·m²].
    K_lin, C_lin : ndarray (n, n)
        Stiffness at the mean mesh stiffness and damping of every element but the pins.
    mesh_vectors : ndarray (N, n)
    mesh_mean, mesh_damping : float
    mesh_harmonics : ndarray
    mesh_phases : ndarray (N,)
    disc_vectors : ndarray (n_d, n)
        b_k, the disc deformation vectors [rad/rad].
    orbit_vectors : ndarray (N, n_d, n)
        Eccentric bearing deformation vectors [m/rad].
    orbit_stiffness : ndarray (N,)
    orbit_damping : ndarray (N, n_d)
        [N·s/m].
    rotation_vectors : ndarray (n_d, n)
        Disc-to-carrier deformation vector per disc (the same for each crank) [m/rad].
    rotation_stiffness : ndarray (N,)
        Eccentric bearing in series with the support bearing of crank j [N/m].
    rotation_damping : ndarray (N,)
        [N·s/m], the damping of the N parallel elements shared in proportion to stiffness.
    load_vector, motor_vector : ndarray (n,)
    motor_stiffness, motor_damping : float
    """

    design: ReducerDesign
    stage: CycloidStageDesign
    linear: SystemMatrices
    J: np.ndarray
    K_lin: np.ndarray
    C_lin: np.ndarray
    mesh_vectors: np.ndarray
    mesh_mean: float
    mesh_damping: float
    mesh_harmonics: np.ndarray
    mesh_phases: np.ndarray
    disc_vectors: np.ndarray
    orbit_vectors: np.ndarray
    orbit_stiffness: np.ndarray
    orbit_damping: np.ndarray
    rotation_vectors: np.ndarray
    rotation_stiffness: np.ndarray
    rotation_damping: np.ndarray
    load_vector: np.ndarray
    motor_vector: np.ndarray
    motor_stiffness: float
    motor_damping: float

    @property
    def geometry(self):
        return self.design.geometry

    @property
    def dof_names(self) -> tuple:
        return self.linear.dof_names

    @property
    def n_dof(self) -> int:
        return len(self.J)

    def index(self, name: str) -> int:
        return self.linear.index(name)

    def mesh_stiffness(self, mesh_phase) -> np.ndarray:
        """k_j(τ) [N/m] of every mesh at planet 0's mesh phase τ [cycles], shape (N, *τ.shape)."""
        tau = np.asarray(mesh_phase, dtype=float)
        ph = self.mesh_phases.reshape((-1,) + (1,) * tau.ndim)
        k = np.full(ph.shape[:1] + tau.shape, self.mesh_mean)
        for n, kn in enumerate(self.mesh_harmonics, start=1):
            k = k + kn * np.cos(2 * np.pi * n * (tau[None] + ph))
        return k


def contact_system(design: ReducerDesign | None = None,
                   stage: CycloidStageDesign | None = None) -> ContactSystem:
    """Assemble the contact model of a design (default: the paper's reducer and stage).

    Examples
    --------
    >>> s = contact_system()
    >>> s.n_dof, s.orbit_vectors.shape, round(float(np.linalg.norm(s.linear.K_mean - s.K_lin)) > 0)
    (16, (3, 2, 16), 1)
    """
    design = reducer_example() if design is None else design
    stage = cycloid_stage_example(design) if stage is None else stage
    g = design.geometry
    stage.check(g)
    return _contact_system(design, stage)


@functools.lru_cache(maxsize=8)
def _contact_system(design, stage):
    g, S, D = design.geometry, design.stiffness, design.damping
    m = system_matrices(design, paper_operating_point())
    J = m.J
    K = m.K_mean.copy()
    C = m.C.copy()
    n = len(J)
    nc, nd = g.n_cranks, g.n_discs
    idx = {name: i for i, name in enumerate(m.dof_names)}
    # remove the paper's cycloid springs
    for b in m.cycloid_vectors:
        K -= m.cycloid_stiffness * np.outer(b, b)
        C -= m.cycloid_damping * np.outer(b, b)
    # remove the paper's eccentric-bearing and lumped disc-to-carrier elements, add per crank
    mass = ["second", "third"]
    orbit = np.zeros((nc, nd, n))
    c_orb = np.zeros((nc, nd))
    for j in range(nc):
        for k in range(nd):
            a = np.zeros(n)
            a[idx[f"crank{j + 1}_{mass[k % 2]}"]] = g.eccentricity
            a[idx[f"disc{k + 1}_revolution"]] = -g.eccentricity
            orbit[j, k] = a
            K -= S.arm_bearing * np.outer(a, a)
            C -= _damping(D.shaft, S.arm_bearing, a, J) * np.outer(a, a)
            k_e = stage.eccentric_bearing_stiffness[j]
            c_orb[j, k] = _damping(D.shaft, k_e, a, J)
            K += k_e * np.outer(a, a)
            C += c_orb[j, k] * np.outer(a, a)
    k_lumped = nc / (1.0 / S.arm_bearing + 1.0 / S.carrier_bearing)
    k_rot = np.array([1.0 / (1.0 / ke + 1.0 / kb) for ke, kb in
                      zip(stage.eccentric_bearing_stiffness, stage.support_bearing_stiffness)])
    rot = np.zeros((nd, n))
    for k in range(nd):
        a = np.zeros(n)
        a[idx[f"disc{k + 1}_rotation"]] = g.crank_circle_radius
        a[idx["carrier"]] = -g.crank_circle_radius
        rot[k] = a
        K -= k_lumped * np.outer(a, a)
        C -= _damping(D.shaft, k_lumped, a, J) * np.outer(a, a)
        # N parallel elements on one vector: the damping of their sum, shared by stiffness
        c_total = _damping(D.shaft, float(k_rot.sum()), a, J)
        K += k_rot.sum() * np.outer(a, a)
        C += c_total * np.outer(a, a)
    c_rot = c_total * k_rot / k_rot.sum()
    for arr in (J, K, C, orbit, rot):
        arr.setflags(write=False)
    return ContactSystem(
        design=design, stage=stage, linear=m, J=J, K_lin=K, C_lin=C,
        mesh_vectors=m.mesh_vectors, mesh_mean=m.mesh_mean, mesh_damping=m.mesh_damping,
        mesh_harmonics=m.mesh_harmonics, mesh_phases=m.mesh_phases,
        disc_vectors=m.cycloid_vectors, orbit_vectors=orbit,
        orbit_stiffness=np.array(stage.eccentric_bearing_stiffness, dtype=float),
        orbit_damping=c_orb, rotation_vectors=rot, rotation_stiffness=k_rot,
        rotation_damping=c_rot, load_vector=m.load_vector,
        motor_vector=m.motor_vector, motor_stiffness=m.motor_stiffness,
        motor_damping=m.motor_damping)


def rigid_body_mode(system: ContactSystem) -> np.ndarray:
    """ρ: the rigid motion of every coordinate per radian of input angle [rad/rad], ρ_input = 1.

    The coordinates are deviations from the rigid motion ``ρ Θ_in(t)``; a varying input speed
    then loads them with the rigid-body inertia ``−Θ̈_in J ρ`` (the kinetic energy of the model
    is ``½ Σ J_i (ρ_i Θ̇_in + q̇_i)²``). ρ spans the null space of every deformation vector (the
    elements without the motor and with the pins): ``K ρ = 0``.

    Examples
    --------
    >>> s = contact_system()
    >>> rho = rigid_body_mode(s)
    >>> round(float(rho[s.index("carrier")] * s.geometry.ratio), 9)    # the carrier turns at 1/i
    1.0
    """
    mv = system.motor_vector
    K = system.K_lin - system.motor_stiffness * np.outer(mv, mv)
    K = K + system.K_lin.diagonal().max() * system.disc_vectors.T @ system.disc_vectors
    w, V = np.linalg.eigh(K)
    rho = V[:, 0] / V[np.argmax(np.abs(mv)), 0]
    if w[0] > 1e-9 * w[-1] or w[1] < 1e-9 * w[-1]:
        raise SolverError("rigid_body_mode", "the model has no single rigid-body mode",
                          "check the design's stiffness elements")
    return rho


# --------------------------------------------------------------------------- errors

@dataclass(frozen=True, eq=False)
class ErrorArrays:
    """A batch of units' errors as float arrays, leading axis = run [m, rad].

    ``pin`` (R, z_p, 3): radial, tangential, radius; ``lobe`` (R, n_d, z_g, 2): profile, pitch;
    ``disc`` (R, n_d, 2); ``eccentric`` (R, N, n_d, 2); ``hole`` (R, N, 2); ``main`` (R, 2);
    ``sun`` (R, 2); ``planet`` (R, N, 2); local faults
    (:func:`rvfault.dynamics.defects.local_faults.pack_local`): ``pin_gap`` (R, z_p, 2) [m],
    ``spall`` (R, 6), ``bearing`` (R, 15), ``slip`` (R, n_slip), ``crack`` (R, 6),
    ``crack_s`` (R, N), ``crack_tab`` (R, n_tab) (zeros: none).
    """

    pin: np.ndarray
    lobe: np.ndarray
    disc: np.ndarray
    eccentric: np.ndarray
    hole: np.ndarray
    main: np.ndarray
    sun: np.ndarray
    planet: np.ndarray
    pin_gap: np.ndarray = None
    spall: np.ndarray = None
    bearing: np.ndarray = None
    slip: np.ndarray = None
    crack: np.ndarray = None
    crack_s: np.ndarray = None
    crack_tab: np.ndarray = None

    def __post_init__(self):
        if self.pin_gap is None:                     # no local faults given: none
            from ..defects.local_faults import pack_local

            R, zp = self.pin.shape[:2]
            nc_ = self.hole.shape[1]

            class _G:                                # sizes only
                n_pins = zp
                n_cranks = nc_

            loc = pack_local([()] * R, _G)
            for k, v in loc.items():
                object.__setattr__(self, k, v)

    @property
    def n_runs(self) -> int:
        return self.pin.shape[0]

    def run(self, r: int) -> "ErrorArrays":
        """The errors of run r as a batch of one."""
        return ErrorArrays(**{f: getattr(self, f)[r:r + 1] for f in self.__dataclass_fields__})


def pack_errors(errors, geometry) -> ErrorArrays:
    """:class:`~rvfault.dynamics.defects.unit_errors.UnitErrors` (one or a sequence) to arrays.

    ``None`` is a perfect unit.

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> e = pack_errors(None, Geometry())
    >>> e.n_runs, e.pin.shape, e.eccentric.shape
    (1, (1, 40, 3), (1, 3, 2, 2))
    """
    from ..defects.unit_errors import UnitErrors

    if errors is None:
        errors = UnitErrors.zero_for(geometry)
    units_ = [errors] if isinstance(errors, UnitErrors) else list(errors)
    if not units_:
        raise ParameterError("errors", "no unit given", "give at least one UnitErrors")
    for u in units_:
        if not isinstance(u, UnitErrors):
            raise ParameterError("errors", f"expected UnitErrors, got {type(u).__name__}",
                                 "build units with rvfault.dynamics.defects.unit_errors.UnitErrors")
        u.check_geometry(geometry)
    st = lambda f: np.ascontiguousarray(np.stack([f(u) for u in units_]), dtype=float)  # noqa: E731
    from ..defects.local_faults import pack_local

    loc = pack_local([u.local_faults for u in units_], geometry)
    return ErrorArrays(
        pin_gap=loc["pin_gap"], spall=loc["spall"], bearing=loc["bearing"], slip=loc["slip"],
        crack=loc["crack"], crack_s=loc["crack_s"], crack_tab=loc["crack_tab"],
        pin=st(lambda u: np.stack([u.pin_radial, u.pin_tangential, u.pin_radius], axis=-1)),
        lobe=st(lambda u: np.stack([u.lobe_profile, u.lobe_pitch], axis=-1)),
        disc=st(lambda u: u.disc_runout), eccentric=st(lambda u: u.eccentric_runout),
        hole=st(lambda u: u.carrier_hole), main=st(lambda u: u.main_bearing_runout),
        sun=st(lambda u: u.sun_runout), planet=st(lambda u: u.planet_runout))


def run_mesh_stiffness(system: ContactSystem, err: ErrorArrays, r: int, mesh_phase):
    """k_j(τ) [N/m] of run r's meshes, shape (N, T): the system's, lowered while a cracked
    tooth of that run meshes (:func:`rvfault.dynamics.defects.local_faults.crack_factor`)."""
    k = system.mesh_stiffness(mesh_phase)
    if err.crack[r, 0] == 0:
        return k
    from ..defects.local_faults import crack_factor

    return k * crack_factor(err.crack[r], err.crack_s[r], err.crack_tab[r], mesh_phase,
                            system.mesh_phases)


def _c(xy):
    return xy[..., 0] + 1j * xy[..., 1]


def _dot(a, b):
    """Dot product of complex numbers read as plane vectors."""
    return (np.conj(a) * b).real


def element_errors(system: ContactSystem, err: ErrorArrays, input_angle, load=None) -> dict:
    """Error terms of the linear elements and the disc translations at input angles Θ_in.

    ``load`` (array (R,) or (R, T), the input torque T_in s(t) [N·m]) scales a crank-bearing
    defect's displacement pulse by ``|load|^0.9`` and gives its sign
    (:func:`rvfault.dynamics.defects.local_faults.bearing_displacement`); without it such a defect
    is left out (a main-bearing defect does not depend on it).

    Returns
    -------
    dict
        ``mesh`` (R, N, T) [m], ``orbit`` (R, N, n_d, T) [m], ``rotation`` (R, N, n_d, T) [m],
        ``translation`` (R, n_d, T) complex [m] (housing frame; profile translation of disc k
        used in the pin gaps), ``eccentric_displacement`` (R, N, n_d, T) complex [m].
    """
    g = system.geometry
    a = rigid_angles(g, np.atleast_1d(input_angle))
    nc = g.n_cranks
    th_h = a.carrier                                                        # (T,)
    beta = a.eccentric                                                      # (n_d, T)
    e_hat = np.exp(1j * beta)
    o_hat = -1j * e_hat
    crank_pos = np.exp(1j * (th_h[None] + 2 * np.pi * np.arange(nc)[:, None] / nc))  # (N, T)
    s_hat = 1j * crank_pos
    b0 = np.exp(1j * beta[0])                                               # crank-frame x
    ecc = np.conj(_c(err.eccentric))[..., None] * b0                        # (R,N,nd,T): (x − iy)e^{iβ0}
    hole = _c(err.hole)[:, :, None] * crank_pos[None]                       # (R, N, T)
    main = _c(err.main)[:, None] * np.exp(1j * th_h)[None]                  # (R, T)
    hole, main = _bearing_defects(g, err, a.input, crank_pos, hole, main, load)
    carrier_part = hole + main[:, None]                                     # (R, N, T)
    D = ecc + carrier_part[:, :, None, :]                                   # (R, N, nd, T)
    orbit = _dot(D, o_hat[None, None])
    rotation = -_dot(D, s_hat[None, :, None])
    radial = _dot(D, e_hat[None, None]).mean(axis=1)                        # (R, nd, T)
    disc_run = _c(err.disc)[..., None] * np.exp(1j * th_h)[None, None]      # (R, nd, T)
    translation = radial * e_hat[None] + disc_run
    alpha = g.pressure_angle
    l_hat = math.cos(alpha) * s_hat + math.sin(alpha) * crank_pos          # (N, T)
    sun = _c(err.sun)[:, None] * np.exp(1j * a.input)[None]                # (R, T)
    planet = np.conj(_c(err.planet))[..., None] * b0                        # (R, N, T)
    mesh = _dot(sun[:, None] - carrier_part - planet, l_hat[None])
    return {"mesh": mesh, "orbit": orbit, "rotation": rotation, "translation": translation,
            "eccentric_displacement": D, "angles": a}


def _bearing_defects(g, err, theta_in, crank_pos, hole, main, load):
    """Add each run's bearing-defect pulse to its crank bore (support bearing, carrier frame
    radial/tangential) or to the carrier axis (main bearing, housing frame)."""
    from ..defects.local_faults import bearing_displacement

    kinds = err.bearing[:, 0]
    if not np.any(kinds):
        return hole, main
    hole, main = hole.copy(), main.copy()
    for r in np.flatnonzero(kinds):
        row = err.bearing[r]
        d = bearing_displacement(row, err.slip[r], theta_in, g.n_pins, g.ratio)
        if row[0] == 1:
            if load is None:
                continue
            L = np.broadcast_to(np.asarray(load, dtype=float)[r], d.shape)
            d = d * np.abs(L) ** row[14] * np.sign(L)
            j = int(row[1])
            hole[r, j] = hole[r, j] + d * complex(row[2], row[3]) * crank_pos[j]
        else:
            main[r] = main[r] + d * complex(row[2], row[3])
    return hole, main


def pin_terms(system: ContactSystem, err: ErrorArrays, input_angle, elem=None) -> tuple:
    """Arms l, offsets h = g − ε and normals of every pair at Θ_in: ``δ = l s − h``.

    Returns
    -------
    l : ndarray (n_d, T, z_p) [m]
    h : ndarray (R, n_d, T, z_p) [m]
    normal : ndarray (n_d, T, z_p) complex, housing frame

    Examples
    --------
    >>> s = contact_system()
    >>> l, h, n = pin_terms(s, pack_errors(None, s.geometry), np.array([0.0]))
    >>> int((l[0, 0] > 0).sum()), round(float(h[0, 0, 0].min()) * 1e6, 2)   # driving pins, gap µm
    (19, 4.99)
    """
    g, st = system.geometry, system.stage
    if elem is None:
        elem = element_errors(system, err, input_angle)
    a = elem["angles"]
    zp, zg, nd = g.n_pins, g.cycloid_teeth, g.n_discs
    k1 = g.shortening_coefficient
    gamma = 2 * np.pi * np.arange(zp) / zp
    beta = a.eccentric[..., None]                                           # (nd, T, 1)
    phi = beta - gamma
    cphi, sphi = np.cos(phi), np.sin(phi)
    S = np.sqrt(1 + k1 * k1 - 2 * k1 * cphi)
    l = g.eccentricity * zg * sphi / S
    gap = profile_gap(g, st, phi)
    normal = (k1 * np.exp(1j * beta) - np.exp(1j * gamma)) / S              # (nd, T, zp)
    pin = err.pin                                                           # (R, zp, 3)
    eps = ((pin[:, None, None, :, 0] * (k1 * cphi - 1) + pin[:, None, None, :, 1] * k1 * sphi)
           / S + pin[:, None, None, :, 2])
    # lobe facing each pin
    alpha = gamma[None, :] - a.carrier[:, None]                             # (T, zp)
    off = 2 * np.pi * np.arange(nd) / nd
    j = np.mod(np.floor((zg * alpha[None] + off[:, None, None]) / (2 * np.pi) + 0.5),
               zg).astype(np.int64)                                          # (nd, T, zp)
    kk = np.arange(nd)[:, None, None]
    lobe = err.lobe[:, kk, j]                                               # (R, nd, T, zp, 2)
    eps = eps + lobe[..., 0] - l[None] * lobe[..., 1]
    u = elem["translation"][..., None]                                      # (R, nd, T, 1)
    eps = eps - _dot(u, normal[None])
    if np.any(err.pin_gap) or np.any(err.spall[:, 4]):
        from ..defects.local_faults import local_gap

        eps = eps - np.stack([local_gap(l, cphi, sphi, j, err.pin_gap[r], err.spall[r])
                              for r in range(err.n_runs)])
    return l, gap[None] - eps, normal


def disc_moments(system: ContactSystem, s, s_dot, l, h):
    """Pair forces, moments and tangent stiffness of each disc.

    Parameters
    ----------
    s, s_dot : array (..., n_d)
        Disc deformations ``b_k·q`` [rad] and rates [rad/s].
    l, h : arrays broadcastable to (..., n_d, z_p)

    Returns
    -------
    forces (..., n_d, z_p) [N], moment (..., n_d) [N·m], stiffness (..., n_d) [N·m/rad]

    Examples
    --------
    >>> s = contact_system()
    >>> l, h, _ = pin_terms(s, pack_errors(None, s.geometry), np.array([0.0]))
    >>> f, M, K = disc_moments(s, np.array([1e-4, 5e-5]), np.zeros(2), l[:, 0], h[0, :, 0])
    >>> bool(M[0] > 0 and M[1] == 0.0 and np.all(f >= 0))   # 1e-4 rad closes 5 µm gaps, 5e-5 not
    True
    """
    st = system.stage
    s = np.asarray(s, dtype=float)[..., None]
    delta = l * s - h
    f = pin_contact_forces(delta, l * np.asarray(s_dot, dtype=float)[..., None], st)
    moment = np.sum(f * l, axis=-1)
    stiff = np.sum(np.where(f > 0, st.pin_stiffness * l * l, 0.0), axis=-1)
    return f, moment, stiff


def error_force(system: ContactSystem, elem: dict, k_mesh) -> np.ndarray:
    """Generalised force of the element errors −Σ k ε a [N·m], shape (R, n, T)."""
    F = -np.einsum("jt,rjt,ja->rat", k_mesh, elem["mesh"], system.mesh_vectors)
    F -= np.einsum("j,rjkt,jka->rat", system.orbit_stiffness, elem["orbit"],
                   system.orbit_vectors)
    F -= np.einsum("j,rjkt,ka->rat", system.rotation_stiffness, elem["rotation"],
                   system.rotation_vectors)
    return F


# --------------------------------------------------------------------------- statics

@dataclass(frozen=True, eq=False)
class StaticState:
    """Quasi-static equilibrium at one load and one input angle (one unit).

    Attributes
    ----------
    q : ndarray (n,)
        Coordinates [rad].
    s : ndarray (n_d,)
        Disc deformations [rad].
    forces : ndarray (n_d, z_p)
        Pin forces [N] (>= 0).
    moment : ndarray (n_d,)
        Σ_i F_ki l_ki [N·m].
    stiffness : ndarray (n_d,)
        Tangent stage stiffness of each disc Σ_active k_n l² [N·m/rad].
    transmission_error : float
        Carrier deviation [rad].
    mesh_force : ndarray (N,)
        Sun-planet mesh forces [N].
    loaded_pins : ndarray (n_d,)
        Pins in contact.
    iterations : int
    """

    q: np.ndarray
    s: np.ndarray
    forces: np.ndarray
    moment: np.ndarray
    stiffness: np.ndarray
    transmission_error: float
    mesh_force: np.ndarray
    loaded_pins: np.ndarray
    iterations: int


def _solve_static(system, T_in, k_mesh, F_err, l, h, max_iter=200):
    """Newton on the disc coordinates; K_L is regularised by κ b bᵀ (removed again in M)."""
    B = system.disc_vectors
    nd = len(B)
    kappa = system.linear.cycloid_stiffness
    K = system.K_lin + np.einsum("j,ja,jb->ab", k_mesh - system.mesh_mean,
                                 system.mesh_vectors, system.mesh_vectors)
    KR = K + kappa * B.T @ B
    F = T_in * system.load_vector + F_err
    y = np.linalg.solve(KR, np.column_stack([F, B.T]))
    y0, W = y[:, 0], y[:, 1:]                                               # KR⁻¹F, KR⁻¹Bᵀ
    H = B @ W
    s0 = B @ y0
    s = s0.copy()
    for it in range(1, max_iter + 1):
        _, M, Kt = disc_moments(system, s, np.zeros(nd), l, h)
        G = s - s0 + H @ (M - kappa * s)
        # quasi-Newton floor: out of contact the tangent is zero and the mechanism is free
        Jac = np.eye(nd) + H @ np.diag(np.maximum(Kt, 0.02 * kappa) - kappa)
        ds = np.linalg.solve(Jac, -G)
        s = s + ds
        if np.max(np.abs(ds)) < 1e-15 + 1e-12 * np.max(np.abs(s)):
            break
    else:
        raise SolverError("static_state", f"Newton did not converge in {max_iter} iterations",
                          "check the load (a disc without any pin in contact carries nothing)")
    f, M, Kt = disc_moments(system, s, np.zeros(nd), l, h)
    q = y0 - W @ (M - kappa * s)
    return q, s, f, M, Kt, it


def static_coordinates(system: ContactSystem, input_torque, input_angles, errors,
                       max_iter: int = 200) -> np.ndarray:
    """Quasi-static coordinates q of a batch of units at several input angles, vectorised.

    The same equations and Newton iteration as :func:`static_state`, for every (run, angle)
    pair at once (used for the start states of the dynamic solver).

    Parameters
    ----------
    input_torque : array (R,)
        T_in of each run [N·m], non-zero.
    input_angles : array (A,)
        Θ_in [rad].
    errors : ErrorArrays
        R units.

    Returns
    -------
    ndarray (R, A, n) [rad]
    """
    T = np.asarray(input_torque, dtype=float)
    th = np.atleast_1d(np.asarray(input_angles, dtype=float))
    cracked = np.flatnonzero(errors.crack[:, 0])
    if cracked.size and errors.n_runs > 1:
        # a cracked tooth gives a run its own mesh stiffness: solve those runs one by one
        out = np.empty((errors.n_runs, th.size, system.n_dof))
        groups = [np.flatnonzero(errors.crack[:, 0] == 0)] + [np.array([r]) for r in cracked]
        for idx in groups:
            if idx.size:
                sub = ErrorArrays(**{f: getattr(errors, f)[idx]
                                     for f in errors.__dataclass_fields__})
                out[idx] = static_coordinates(system, np.broadcast_to(T, (errors.n_runs,))[idx],
                                              th, sub, max_iter)
        return out
    B = system.disc_vectors
    nd = len(B)
    kappa = system.linear.cycloid_stiffness
    elem = element_errors(system, errors, th, load=T)
    k_mesh = run_mesh_stiffness(system, errors, 0, elem["angles"].mesh_phase)  # (N, A)
    F = T[:, None, None] * system.load_vector[None, :, None] + error_force(system, elem, k_mesh)
    l, h, _ = pin_terms(system, errors, None, elem)
    l = np.moveaxis(l, 0, 1)                                                   # (A, nd, zp)
    h = np.moveaxis(h, 1, 2)                                                   # (R, A, nd, zp)
    K = system.K_lin[None] + np.einsum("ja,jt,jb->tab", system.mesh_vectors,
                                       k_mesh - system.mesh_mean, system.mesh_vectors)
    KRinv = np.linalg.inv(K + kappa * B.T @ B)                                 # (A, n, n)
    y0 = np.einsum("aij,rja->rai", KRinv, F)                                   # (R, A, n)
    W = KRinv @ B.T                                                            # (A, n, nd)
    H = B @ W                                                                  # (A, nd, nd)
    s0 = y0 @ B.T                                                              # (R, A, nd)
    s = s0.copy()
    eye = np.eye(nd)
    for _ in range(max_iter):
        _, M, Kt = disc_moments(system, s, np.zeros_like(s), l, h)
        G = s - s0 + np.einsum("aij,raj->rai", H, M - kappa * s)
        Jac = eye + H[None] * (np.maximum(Kt, 0.02 * kappa) - kappa)[..., None, :]
        ds = np.linalg.solve(Jac, -G[..., None])[..., 0]
        s = s + ds
        if np.max(np.abs(ds)) < 1e-15 + 1e-12 * np.max(np.abs(s)):
            break
    else:
        raise SolverError("static_coordinates", f"Newton did not converge in {max_iter} "
                          "iterations", "check the loads (a disc needs a pin in contact)")
    _, M, _ = disc_moments(system, s, np.zeros_like(s), l, h)
    return y0 - np.einsum("aik,rak->rai", W, M - kappa * s)


def static_state(system: ContactSystem, input_torque: float, input_angle: float,
                 errors=None) -> StaticState:
    """Quasi-static equilibrium of one unit at input torque T_in [N·m] and input angle Θ_in [rad].

    The motor holds the input angle; the carrier carries ``i T_in``. Needs a load: without one
    the discs float in their clearance.

    Parameters
    ----------
    system : ContactSystem
    input_torque : float
        T_in [N·m], non-zero (negative reverses the load).
    input_angle : float
        Θ_in [rad].
    errors : UnitErrors or ErrorArrays, optional
        Default a perfect unit.
    """
    if not (isinstance(input_torque, (int, float)) and math.isfinite(input_torque)
            and input_torque != 0):
        raise ParameterError("input_torque", f"must be finite and non-zero, got {input_torque!r}",
                             "give T_in in N·m; at zero load the contact is undetermined")
    err = errors if isinstance(errors, ErrorArrays) else pack_errors(errors, system.geometry)
    if err.n_runs != 1:
        raise ParameterError("errors", "static_state solves one unit", "give one UnitErrors")
    elem = element_errors(system, err, np.array([float(input_angle)]),
                          load=np.array([float(input_torque)]))
    k_mesh = run_mesh_stiffness(system, err, 0, elem["angles"].mesh_phase)  # (N, 1)
    F_err = error_force(system, elem, k_mesh)[0, :, 0]
    l, h, _ = pin_terms(system, err, None, elem)
    q, s, f, M, Kt, it = _solve_static(system, float(input_torque), k_mesh[:, 0], F_err,
                                       l[:, 0], h[0, :, 0])
    mesh = k_mesh[:, 0] * (system.mesh_vectors @ q + elem["mesh"][0, :, 0])
    return StaticState(q=q, s=s, forces=f, moment=M, stiffness=Kt,
                       transmission_error=float(q[system.index("carrier")]), mesh_force=mesh,
                       loaded_pins=np.count_nonzero(f > 0, axis=-1), iterations=it)


def static_sweep(system: ContactSystem, input_torques, input_angles, errors=None) -> dict:
    """Static states over loads × input angles (one unit).

    Returns
    -------
    dict of arrays with shape (n_loads, n_angles[, ...]): ``transmission_error`` [rad],
    ``moment`` (…, n_d) [N·m], ``stiffness`` (…, n_d) [N·m/rad], ``loaded_pins`` (…, n_d),
    ``mesh_force`` (…, N) [N].

    Examples
    --------
    >>> sw = static_sweep(contact_system(), [0.1, 10.337], [0.0, 0.01])
    >>> sw["loaded_pins"][:, 0, 0].tolist()                # more pins engage with the load
    [9, 19]
    """
    err = errors if isinstance(errors, ErrorArrays) else pack_errors(errors, system.geometry)
    torques = np.atleast_1d(np.asarray(input_torques, dtype=float))
    angles = np.atleast_1d(np.asarray(input_angles, dtype=float))
    elem = element_errors(system, err, angles)
    k_mesh = run_mesh_stiffness(system, err, 0, elem["angles"].mesh_phase)
    F_err = error_force(system, elem, k_mesh)[0]
    l, h, _ = pin_terms(system, err, None, elem)
    nl, na, nd = len(torques), len(angles), system.geometry.n_discs
    out = {"transmission_error": np.empty((nl, na)), "moment": np.empty((nl, na, nd)),
           "stiffness": np.empty((nl, na, nd)), "loaded_pins": np.empty((nl, na, nd), int),
           "mesh_force": np.empty((nl, na, system.geometry.n_cranks))}
    ic = system.index("carrier")
    for i, T in enumerate(torques):
        if T == 0:
            raise ParameterError("input_torques", "contains 0", "use small non-zero loads")
        for j in range(na):
            q, s, f, M, Kt, _ = _solve_static(system, float(T), k_mesh[:, j], F_err[:, j],
                                              l[:, j], h[0, :, j])
            out["transmission_error"][i, j] = q[ic]
            out["moment"][i, j] = M
            out["stiffness"][i, j] = Kt
            out["loaded_pins"][i, j] = np.count_nonzero(f > 0, axis=-1)
            out["mesh_force"][i, j] = k_mesh[:, j] * (system.mesh_vectors @ q
                                                      + elem["mesh"][0, :, j])
    return out


def _angles_over_mesh_period(system, n):
    """n input angles spread over one cycloid-mesh period (and many sun-planet phases)."""
    g = system.geometry
    period = 2 * np.pi * g.ratio / (g.n_pins * g.cycloid_teeth)   # Θ_in per cycloid-mesh period
    return (np.arange(n) + 0.5) / n * period


def stage_stiffness(system: ContactSystem, input_torque: float | None = None,
                    n_angles: int = 16, errors=None) -> float:
    """Mean tangent stiffness of one disc's pins, Σ_active k_n l² [N·m/rad], at T_in.

    Default T_in: the paper's rated 10.337 N·m; averaged over one cycloid-mesh period.

    Examples
    --------
    >>> round(stage_stiffness(contact_system()) / 2.8268e5, 1)
    1.0
    """
    T = paper_operating_point().input_torque if input_torque is None else input_torque
    sw = static_sweep(system, [T], _angles_over_mesh_period(system, n_angles), errors)
    return float(sw["stiffness"].mean())


def stiffness_report(system: ContactSystem, rated_input_torque: float | None = None,
                     n_angles: int = 16, errors=None) -> dict:
    """Torsional rigidity, lost motion and loaded pins from a static load sweep (input locked).

    * ``rigidity_nm_per_arcmin``: ``(T_100 − T_50)/(w_100 − w_50)`` with T the output torque
      ``i T_in`` at 50 % and 100 % of rated and w the output wind-up ``−TE`` [arcmin], averaged
      over one cycloid-mesh period (the catalogue definition: slope above half load);
    * ``lost_motion_arcmin``: ``w(+3 %) − w(−3 %)``, the output rotation between ±3 % of rated
      torque (catalogue lost motion; without friction there is no hysteresis, so it is the
      width of the clearance plus the elastic part at ±3 %);
    * ``loaded_pins_mean``: pins in contact per disc at rated load, mean over the angles;
    * ``stage_stiffness_nm_per_rad``: the pins' tangent stiffness per disc at rated load.

    Examples
    --------
    >>> rep = stiffness_report(contact_system(), n_angles=4)
    >>> 50 < rep["rigidity_nm_per_arcmin"] < 200, 0.5 < rep["lost_motion_arcmin"] < 2.0
    (True, True)
    """
    g = system.geometry
    T = paper_operating_point().input_torque if rated_input_torque is None else rated_input_torque
    fr = np.array([-0.03, 0.03, 0.5, 1.0])
    sw = static_sweep(system, fr * T, _angles_over_mesh_period(system, n_angles), errors)
    w = -units.rad_to_arcmin(sw["transmission_error"].mean(axis=1))
    T_out = fr * T * g.ratio
    return {
        "rigidity_nm_per_arcmin": float((T_out[3] - T_out[2]) / (w[3] - w[2])),
        "lost_motion_arcmin": float(w[1] - w[0]),
        "loaded_pins_mean": float(sw["loaded_pins"][3].mean()),
        "loaded_pins_min": int(sw["loaded_pins"][3].min()),
        "stage_stiffness_nm_per_rad": float(sw["stiffness"][3].mean()),
        "rated_output_torque_nm": float(T_out[3]),
        "windup_rated_arcmin": float(w[3]),
    }
