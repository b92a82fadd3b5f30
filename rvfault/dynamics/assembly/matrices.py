"""The coupled torsional model ``J θ'' + C θ' + K(t) θ = F(t)`` of a three-crank RV reducer.

Coordinates (16 for 3 cranks and 2 discs) are deviations [rad] from the rigid kinematic motion
of :mod:`rvfault.dynamics.parts.kinematics`, so the system has no rigid-body drift:

* ``input_shaft``: input shaft mass, absolute;
* ``sun``: sun gear, absolute;
* ``crank{j}_planet``, ``crank{j}_second``, ``crank{j}_third``: the three lumped masses of
  crank j (the planet gear and the two eccentrics), rotation relative to the carrier, positive
  in the sense the sun drives them;
* ``disc{k}_rotation``: rotation of disc k, absolute;
* ``disc{k}_revolution``: orbit (revolution) angle of disc k relative to the carrier, positive
  in the sense the cranks drive it;
* ``carrier``: the planet carrier (output), absolute.

Every elastic element has a deformation ``δ = aᵀθ`` (in m or rad) and a stiffness k; it adds
``k a aᵀ`` to K and ``c a aᵀ`` to C with ``c = 2ξ√(k m_eff)``, ``m_eff = 1/(aᵀ J⁻¹ a)``
(choice (c) of :mod:`rvfault.dynamics.parts.parameters`). The elements are

* motor coupling and input shaft: the motor holds its speed (prescribed angle, deviation 0); the
  input shaft of stiffness k_in joins the motor to the sun with its inertia lumped at mid-length,
  so each half is a spring ``2 k_in``: ``δ = -θ_in`` and ``δ = θ_in - θ_s``;
* sun-planet mesh j: ``δ_j = r_bs (θ_s - θ_H) - r_bp φ_pj`` [m], stiffness k_sp,j(t)
  (:mod:`rvfault.dynamics.stiffness.mesh`); ``F_pj = k_sp,j δ_j + c_sp δ̇_j`` (positive in
  compression; the paper writes the opposite sign);
* crank shaft j: ``φ_pj - φ_bj`` (k_12) and ``φ_bj - φ_cj`` (k_23);
* eccentric (arm) bearing of crank j on disc k (disc 1 on the second mass, disc 2 on the third):
  orbit direction ``δ = e (φ_jk - ψ_k)`` [m], stiffness k_arm;
* disc k to carrier through the cranks: ``δ = a (θ_dk - θ_H)`` [m] with a the crank circle
  radius and stiffness ``N (1/k_arm + 1/k_cb)⁻¹`` (arm bearing in series with the crank support
  bearing in the carrier, N cranks in parallel). The bearing's two directions (orbit and
  rotation) are decoupled: their cross term varies as the cosine of the crank angle and
  averages to zero over a crank revolution;
* cycloid-pin mesh of disc k: ``δ_ck = (ψ_k - θ_H)/z_g - θ_dk`` [rad], so that
  ``M_pk = k_cp (δ_ck - e_k) + c_cp (δ̇_ck - ė_k)``, the torque of the pins on the disc about its
  centre (positive driving the output), with e_k(t) from
  :mod:`rvfault.dynamics.defects.error_sources`.

Forces: the load ``i T_in`` on the carrier (lossless), and the error terms
``(k_cp e_k + c_cp ė_k) b_k`` with ``b_k`` the cycloid deformation vector. Torque balance of the
means then gives ``F̄_p = T_in/(N r_bs)`` and ``M̄_p = z_g (z2/z1) N T_in / (N n_d)``.

Neglected, as in the paper: friction, the inertial coupling between relative crank coordinates
and the carrier (of order J_p/J_H = 0.5 %), the translational bearing DOFs.

Examples
--------
>>> from rvfault.dynamics.parts.parameters import reducer_example, paper_operating_point
>>> m = system_matrices(reducer_example(), paper_operating_point())
>>> m.n_dof, m.dof_names[0], m.dof_names[-1]
(16, 'input_shaft', 'carrier')
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ..parts.kinematics import Kinematics, kinematics, planet_mesh_phases
from ..stiffness.mesh import mesh_stiffness, mesh_stiffness_harmonics
from ..parts.parameters import Geometry, OperatingPoint, ReducerDesign

__all__ = ["SystemMatrices", "system_matrices", "dof_names"]


def dof_names(n_cranks: int = 3, n_discs: int = 2) -> tuple:
    """Names of the degrees of freedom, in the order of the matrices."""
    names = ["input_shaft", "sun"]
    for part in ("planet", "second", "third"):
        names += [f"crank{j + 1}_{part}" for j in range(n_cranks)]
    names += [f"disc{k + 1}_rotation" for k in range(n_discs)]
    names += [f"disc{k + 1}_revolution" for k in range(n_discs)]
    names.append("carrier")
    return tuple(names)


@dataclass(frozen=True, eq=False)
class SystemMatrices:
    """Matrices of ``J θ'' + C θ' + K(t) θ = F(t)`` [SI: kg·m², N·m·s/rad, N·m/rad, N·m].

    Attributes
    ----------
    dof_names : tuple of str
    J : ndarray (n,)
        Diagonal of the inertia matrix [kg·m²].
    C : ndarray (n, n)
        Damping matrix.
    K_mean : ndarray (n, n)
        Stiffness matrix at the mean mesh stiffness.
    mesh_vectors : ndarray (N, n)
        Deformation vectors a_j of the sun-planet meshes [m/rad].
    mesh_mean : float
        Mean mesh stiffness k_m [N/m].
    mesh_harmonics : ndarray (n_h,)
        Fourier amplitudes k_n [N/m]: ``k_j(t) = k_m + Σ k_n cos(2π n (f_sp t + γ_j))``.
    mesh_phases : ndarray (N,)
        γ_j, fraction of a mesh period.
    mesh_hz : float
        Sun-planet mesh frequency f_sp [Hz].
    mesh_damping : float
        c_sp [N·s/m].
    cycloid_vectors : ndarray (n_d, n)
        Deformation vectors b_k of the cycloid meshes [rad/rad].
    cycloid_stiffness, cycloid_damping : float
        k_cp [N·m/rad], c_cp [N·m·s/rad].
    load_vector : ndarray (n,)
        Generalised force per N·m of input torque (``-i`` on the carrier).
    motor_vector : ndarray (n,)
        Deformation vector of the motor coupling; motor torque on the input shaft
        ``= k_mc·(this·θ) + c_mc·(this·θ')``.
    motor_stiffness, motor_damping : float
    kinematics : Kinematics
    geometry : Geometry
        The geometry the matrices were built from.
    """

    dof_names: tuple
    J: np.ndarray
    C: np.ndarray
    K_mean: np.ndarray
    mesh_vectors: np.ndarray
    mesh_mean: float
    mesh_harmonics: np.ndarray
    mesh_phases: np.ndarray
    mesh_hz: float
    mesh_damping: float
    cycloid_vectors: np.ndarray
    cycloid_stiffness: float
    cycloid_damping: float
    load_vector: np.ndarray
    motor_vector: np.ndarray
    motor_stiffness: float
    motor_damping: float
    kinematics: Kinematics
    geometry: Geometry

    @property
    def n_dof(self) -> int:
        return len(self.dof_names)

    def index(self, name: str) -> int:
        """Position of a named DOF."""
        return self.dof_names.index(name)

    def mesh_stiffness(self, t) -> np.ndarray:
        """k_j(t) [N/m] of every mesh, shape (N, *t.shape)."""
        t = np.asarray(t, dtype=float)
        return np.stack([mesh_stiffness(t, self.mesh_hz, self.mesh_mean, self.mesh_harmonics,
                                        float(p)) for p in self.mesh_phases])

    def K(self, t: float) -> np.ndarray:
        """Stiffness matrix K(t) (n, n) at time t [s]."""
        dk = self.mesh_stiffness(t) - self.mesh_mean
        return self.K_mean + np.einsum("j,ja,jb->ab", dk, self.mesh_vectors, self.mesh_vectors)

    def F(self, t, input_torque: float, e: np.ndarray, e_dot: np.ndarray) -> np.ndarray:
        """Generalised forces F(t) [N·m].

        Parameters
        ----------
        t : float
            Unused (the load is constant); kept for ODE-solver signatures.
        input_torque : float
            T_in [N·m].
        e, e_dot : ndarray (n_d,)
            Composite errors e_k [rad] and rates [rad/s] at t.
        """
        w = self.cycloid_stiffness * np.asarray(e) + self.cycloid_damping * np.asarray(e_dot)
        return input_torque * self.load_vector + w @ self.cycloid_vectors

    def input_matrix(self) -> np.ndarray:
        """Generalised-force patterns (n, 1 + n_d): load per N·m of T_in, then each b_k.

        ``F(t) = input_matrix() @ [T_in, w_1(t), ..., w_nd(t)]`` with
        ``w_k = k_cp e_k + c_cp ė_k`` [N·m].
        """
        return np.column_stack([self.load_vector, *self.cycloid_vectors])

    def mean_stiffness_with(self, mesh_mean: float) -> np.ndarray:
        """K at another mean mesh stiffness (for sweeps), no harmonics."""
        return self.K_mean + (mesh_mean - self.mesh_mean) * self.mesh_vectors.T @ self.mesh_vectors


def _damping(ratio: float, k: float, a: np.ndarray, J: np.ndarray) -> float:
    m_eff = 1.0 / float(a @ (a / J))
    return 2.0 * ratio * math.sqrt(k * m_eff)


def system_matrices(design: ReducerDesign, operating_point: OperatingPoint) -> SystemMatrices:
    """Assemble J, C, K(t) and F(t) for a design at an operating point.

    Only the mesh frequency depends on the operating point; the load enters through
    :meth:`SystemMatrices.F`.

    Parameters
    ----------
    design : ReducerDesign
    operating_point : OperatingPoint

    Returns
    -------
    SystemMatrices

    Raises
    ------
    ParameterError
        ``design`` or ``operating_point`` of the wrong type (the message names which).
    """
    if not isinstance(design, ReducerDesign):
        raise ParameterError("design", f"must be a ReducerDesign, got {type(design).__name__}",
                             "pass rvfault.reducer_example() or another ReducerDesign")
    if not isinstance(operating_point, OperatingPoint):
        raise ParameterError("operating_point", "must be an OperatingPoint, got "
                             f"{operating_point!r}", "pass OperatingPoint(input_speed [rad/s], "
                             "input_torque [N·m]), e.g. rvfault.paper_operating_point()")
    g, I, S, D = design.geometry, design.inertias, design.stiffness, design.damping
    nc, nd = g.n_cranks, g.n_discs
    names = dof_names(nc, nd)
    n = len(names)
    idx = {name: i for i, name in enumerate(names)}
    J = np.empty(n)
    J[idx["input_shaft"]] = I.input_shaft
    J[idx["sun"]] = I.sun
    for j in range(nc):
        J[idx[f"crank{j + 1}_planet"]] = I.planet
        J[idx[f"crank{j + 1}_second"]] = I.crank_second
        J[idx[f"crank{j + 1}_third"]] = I.crank_third
    for k in range(nd):
        J[idx[f"disc{k + 1}_rotation"]] = I.disc_rotation
        J[idx[f"disc{k + 1}_revolution"]] = I.disc_revolution
    J[idx["carrier"]] = I.carrier

    def vec(**coef):
        a = np.zeros(n)
        for name, c in coef.items():
            a[idx[name]] += c
        return a

    K = np.zeros((n, n))
    C = np.zeros((n, n))

    def add(a, k, ratio):
        nonlocal K, C
        K += k * np.outer(a, a)
        C += _damping(ratio, k, a, J) * np.outer(a, a)

    k_half = 2.0 * S.input_shaft
    motor = vec(input_shaft=-1.0)
    add(motor, k_half, D.shaft)
    add(vec(input_shaft=1.0, sun=-1.0), k_half, D.shaft)

    rbs, rbp = g.sun_base_radius, g.planet_base_radius
    mesh_vectors = np.array([vec(sun=rbs, carrier=-rbs, **{f"crank{j + 1}_planet": -rbp})
                             for j in range(nc)])
    mesh_c = _damping(D.mesh, S.mesh_mean, mesh_vectors[0], J)
    for a in mesh_vectors:
        K += S.mesh_mean * np.outer(a, a)
        C += mesh_c * np.outer(a, a)

    eccentric_mass = ["second", "third"]
    for j in range(nc):
        add(vec(**{f"crank{j + 1}_planet": 1.0, f"crank{j + 1}_second": -1.0}), S.crank_12, D.shaft)
        add(vec(**{f"crank{j + 1}_second": 1.0, f"crank{j + 1}_third": -1.0}), S.crank_23, D.shaft)
        for k in range(nd):
            mass = eccentric_mass[k % 2]
            add(vec(**{f"crank{j + 1}_{mass}": g.eccentricity,
                       f"disc{k + 1}_revolution": -g.eccentricity}), S.arm_bearing, D.shaft)
    k_series = 1.0 / (1.0 / S.arm_bearing + 1.0 / S.carrier_bearing)
    a_c = g.crank_circle_radius
    for k in range(nd):
        add(vec(**{f"disc{k + 1}_rotation": a_c, "carrier": -a_c}), nc * k_series, D.shaft)

    zg = g.cycloid_teeth
    cyc = np.array([vec(**{f"disc{k + 1}_revolution": 1.0 / zg, "carrier": -1.0 / zg,
                           f"disc{k + 1}_rotation": -1.0}) for k in range(nd)])
    cyc_c = _damping(D.cycloid, S.cycloid_pin, cyc[0], J)
    for b in cyc:
        K += S.cycloid_pin * np.outer(b, b)
        C += cyc_c * np.outer(b, b)

    kin = kinematics(g, operating_point.input_speed)
    harmonics = S.mesh_harmonics
    if harmonics is None:
        harmonics = mesh_stiffness_harmonics(g, S.mesh_mean)
    return SystemMatrices(
        dof_names=names, J=J, C=C, K_mean=K, mesh_vectors=mesh_vectors,
        mesh_mean=S.mesh_mean, mesh_harmonics=np.asarray(harmonics, dtype=float),
        mesh_phases=np.asarray(planet_mesh_phases(g), dtype=float),
        mesh_hz=kin.sun_planet_mesh_hz, mesh_damping=mesh_c,
        cycloid_vectors=cyc, cycloid_stiffness=S.cycloid_pin, cycloid_damping=cyc_c,
        load_vector=vec(carrier=-g.ratio), motor_vector=motor, motor_stiffness=k_half,
        motor_damping=_damping(D.shaft, k_half, motor, J), kinematics=kin, geometry=g,
    )
