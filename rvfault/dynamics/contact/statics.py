"""Quasi-static equilibrium of the contact model: one state, sweeps, and the stage stiffness.

The equations of :mod:`rvfault.dynamics.contact.model` without inertia and damping, solved by
Newton's method on the disc coordinates (the rest is linear and eliminated exactly).

Examples
--------
>>> from rvfault.dynamics.contact.model import contact_system
>>> st = static_state(contact_system(), 10.337, 0.0)
>>> round(float(st.moment.sum() / (39 * 3 * 10.337)), 9)    # torque balance Σ M_k = z_g (z2/z1) T_in
1.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ... import units
from ...errors import ParameterError, SolverError
from .errors import ErrorArrays, element_errors, pack_errors, run_mesh_stiffness
from ..parts.parameters import paper_operating_point
from .model import (ContactSystem, contact_system, error_force, pin_loads,  # noqa: F401
                    pin_terms, radial_arms)

__all__ = ["StaticState", "static_state", "static_sweep", "static_coordinates",
           "stage_stiffness", "stiffness_report"]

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
    radial : ndarray (n_d,)
        Radial translation u_k of each disc along its eccentric direction [m].
    forces : ndarray (n_d, z_p)
        Pin forces [N] (>= 0).
    moment : ndarray (n_d,)
        Σ_i F_ki l_ki [N·m].
    radial_force : ndarray (n_d,)
        Σ_i F_ki m_ki, the pins' force on disc k along ê_k [N] (its bearings hold the opposite).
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
    radial: np.ndarray
    forces: np.ndarray
    moment: np.ndarray
    radial_force: np.ndarray
    stiffness: np.ndarray
    transmission_error: float
    mesh_force: np.ndarray
    loaded_pins: np.ndarray
    iterations: int


def _regularisation(system):
    """κ on the disc rows of the contact coordinates, 0 on the radial rows (their bearings hold
    them): K_L + Cᵀ diag(κ) C is regular, and the Newton iteration subtracts κ z again."""
    nd = system.geometry.n_discs
    return np.concatenate([np.full(nd, system.linear.cycloid_stiffness), np.zeros(nd)])


def _newton_jacobian(H, tangent, kap):
    """I + H (K_t − diag κ), with the disc rows' K_t floored at 0.02 κ: out of contact the
    tangent is zero and the mechanism is free (a quasi-Newton floor)."""
    nz = kap.size
    nd = nz // 2
    Kt = tangent.copy()
    k = np.arange(nd)
    Kt[..., k, k] = np.maximum(Kt[..., k, k], 0.02 * kap[:nd])
    return np.eye(nz) + H @ (Kt - np.diag(kap))


def _damping(it: int) -> float:
    """Newton step factor: full steps first; a piecewise-linear problem can cycle between two
    sets of pins in contact (a floating disc at light load), which shorter steps break."""
    return 1.0 if it <= 30 else 0.5 if it <= 100 else 0.25


def _solve_static(system, T_in, k_mesh, F_err, l, m, h, max_iter=400):
    """Newton on the contact coordinates z = (s, u); K_L is regularised by κ b bᵀ on the disc
    rows (removed again in the pins' loads). Where Newton does not converge (a floating disc at
    light load can cycle between two sets of loaded pins), the load is approached from above:
    solved at 2, 4, ... times T_in until it converges, then stepped back down to T_in, each
    solve starting from the last state (the active set changes little between steps)."""
    try:
        return _newton_static(system, T_in, k_mesh, F_err, l, m, h, max_iter)
    except SolverError:
        pass
    ladder = [T_in * 2.0 ** k for k in range(1, 7)]
    for i, T in enumerate(ladder):
        try:
            out = _newton_static(system, T, k_mesh, F_err, l, m, h, max_iter)
        except SolverError:
            continue
        z = out[1]
        for T_down in ladder[:i][::-1] + [T_in]:
            out = _newton_static(system, T_down, k_mesh, F_err, l, m, h, max_iter, z_start=z)
            z = out[1]
        return out
    raise SolverError("static_state", f"Newton did not converge in {max_iter} iterations, "
                      "also from up to 64x the load",
                      "check the load (a disc without any pin in contact carries nothing)")


def _newton_static(system, T_in, k_mesh, F_err, l, m, h, max_iter=400, z_start=None):
    """One Newton solve of :func:`_solve_static` (from ``z_start``, default the linear
    prediction)."""
    Cv = system.contact_vectors
    kap = _regularisation(system)
    K = system.K_lin + np.einsum("j,ja,jb->ab", k_mesh - system.mesh_mean,
                                 system.mesh_vectors, system.mesh_vectors)
    KR = K + Cv.T @ (kap[:, None] * Cv)
    F = T_in * system.load_vector + F_err
    y = np.linalg.solve(KR, np.column_stack([F, Cv.T]))
    y0, W = y[:, 0], y[:, 1:]                                               # KR⁻¹F, KR⁻¹Cᵀ
    H = Cv @ W
    z0 = Cv @ y0
    z = z0.copy() if z_start is None else np.array(z_start, dtype=float)
    zero = np.zeros_like(z)
    for it in range(1, max_iter + 1):
        _, G, Kt = pin_loads(system, z, zero, l, m, h)
        res = z - z0 + H @ (G - kap * z)
        dz = np.linalg.solve(_newton_jacobian(H, Kt, kap), -res)
        z = z + _damping(it) * dz
        if np.max(np.abs(dz)) < 1e-15 + 1e-12 * np.max(np.abs(z)):
            break
    else:
        raise SolverError("static_state", f"Newton did not converge in {max_iter} iterations",
                          "check the load (a disc without any pin in contact carries nothing)")
    f, G, Kt = pin_loads(system, z, zero, l, m, h)
    q = y0 - W @ (G - kap * z)
    return q, z, f, G, Kt, it


def static_coordinates(system: ContactSystem, input_torque, input_angles, errors,
                       max_iter: int = 400) -> np.ndarray:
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
    Cv = system.contact_vectors
    kap = _regularisation(system)
    elem = element_errors(system, errors, th, load=T)
    k_mesh = run_mesh_stiffness(system, errors, 0, elem["angles"].mesh_phase)  # (N, A)
    F = T[:, None, None] * system.load_vector[None, :, None] + error_force(system, elem, k_mesh)
    l, h, normal = pin_terms(system, errors, None, elem)
    m = np.moveaxis(radial_arms(elem["angles"], normal), 0, 1)                # (A, nd, zp)
    l = np.moveaxis(l, 0, 1)                                                   # (A, nd, zp)
    h = np.moveaxis(h, 1, 2)                                                   # (R, A, nd, zp)
    K = system.K_lin[None] + np.einsum("ja,jt,jb->tab", system.mesh_vectors,
                                       k_mesh - system.mesh_mean, system.mesh_vectors)
    KRinv = np.linalg.inv(K + Cv.T @ (kap[:, None] * Cv))                      # (A, n, n)
    y0 = np.einsum("aij,rja->rai", KRinv, F)                                   # (R, A, n)
    W = KRinv @ Cv.T                                                           # (A, n, nz)
    H = Cv @ W                                                                 # (A, nz, nz)
    z0 = y0 @ Cv.T                                                             # (R, A, nz)
    z = z0.copy()
    zero = np.zeros_like(z)
    # each (run, angle) pair stops where it converges and is not touched again, so a run's
    # state does not depend on the runs that share its batch (bit for bit)
    active = np.ones(z.shape[:2], dtype=bool)
    for it in range(1, max_iter + 1):
        _, G, Kt = pin_loads(system, z, zero, l, m, h)
        res = z - z0 + np.einsum("aij,raj->rai", H, G - kap * z)
        dz = np.linalg.solve(_newton_jacobian(H[None], Kt, kap), -res[..., None])[..., 0]
        z = np.where(active[..., None], z + _damping(it) * dz, z)
        done = np.max(np.abs(dz), axis=-1) < 1e-15 + 1e-12 * np.max(np.abs(z), axis=-1)
        active &= ~done
        if not active.any():
            break
    else:
        # some (run, angle) cycles: solve each pair alone, with the load continuation of
        # _solve_static (the ones that converged come out the same to the Newton tolerance)
        out = np.empty((errors.n_runs, th.size, system.n_dof))
        for r in range(errors.n_runs):
            for a in range(th.size):
                out[r, a] = _solve_static(system, float(T[r]), k_mesh[:, a],
                                          F[r, :, a] - T[r] * system.load_vector, l[a], m[a],
                                          h[r, a])[0]
        return out
    _, G, _ = pin_loads(system, z, zero, l, m, h)
    return y0 - np.einsum("aik,rak->rai", W, G - kap * z)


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
    l, h, normal = pin_terms(system, err, None, elem)
    m = radial_arms(elem["angles"], normal)
    q, z, f, G, Kt, it = _solve_static(system, float(input_torque), k_mesh[:, 0], F_err,
                                       l[:, 0], m[:, 0], h[0, :, 0])
    nd = system.geometry.n_discs
    mesh = k_mesh[:, 0] * (system.mesh_vectors @ q + elem["mesh"][0, :, 0])
    return StaticState(q=q, s=z[:nd], radial=z[nd:], forces=f, moment=G[:nd],
                       radial_force=G[nd:], stiffness=np.diagonal(Kt)[:nd].copy(),
                       transmission_error=float(q[system.index("carrier")]), mesh_force=mesh,
                       loaded_pins=np.count_nonzero(f > 0, axis=-1), iterations=it)


def static_sweep(system: ContactSystem, input_torques, input_angles, errors=None) -> dict:
    """Static states over loads × input angles (one unit).

    Returns
    -------
    dict of arrays with shape (n_loads, n_angles[, ...]): ``transmission_error`` [rad],
    ``moment`` (…, n_d) [N·m], ``stiffness`` (…, n_d) [N·m/rad], ``loaded_pins`` (…, n_d),
    ``mesh_force`` (…, N) [N]; the pin loads per disc: ``pin_force_sum`` and ``pin_force_max``
    (…, n_d) [N], ``pin_resultant`` (…, n_d) [N] (magnitude of the pins' resultant on the
    disc), ``backflank_pins`` (…, n_d) (pins in contact whose arm opposes the load, l T_in < 0:
    pressed by an interference, not by the torque); ``radial`` (…, n_d) [m]: each disc's radial
    translation u_k; ``radial_stiffness`` (…, n_d) [N/m]: the pins' tangent stiffness along
    it, Σ_active k_n m².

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
    l, h, normal = pin_terms(system, err, None, elem)
    m = radial_arms(elem["angles"], normal)
    nl, na, nd = len(torques), len(angles), system.geometry.n_discs
    out = {"transmission_error": np.empty((nl, na)), "moment": np.empty((nl, na, nd)),
           "stiffness": np.empty((nl, na, nd)), "loaded_pins": np.empty((nl, na, nd), int),
           "mesh_force": np.empty((nl, na, system.geometry.n_cranks)),
           "pin_force_sum": np.empty((nl, na, nd)), "pin_force_max": np.empty((nl, na, nd)),
           "pin_resultant": np.empty((nl, na, nd)), "backflank_pins": np.empty((nl, na, nd), int),
           "radial": np.empty((nl, na, nd)), "radial_stiffness": np.empty((nl, na, nd))}
    ic = system.index("carrier")
    for i, T in enumerate(torques):
        if T == 0:
            raise ParameterError("input_torques", "contains 0", "use small non-zero loads")
        for j in range(na):
            q, z, f, G, Kt, _ = _solve_static(system, float(T), k_mesh[:, j], F_err[:, j],
                                              l[:, j], m[:, j], h[0, :, j])
            out["transmission_error"][i, j] = q[ic]
            out["moment"][i, j] = G[:nd]
            out["stiffness"][i, j] = np.diagonal(Kt)[:nd]
            out["radial"][i, j] = z[nd:]
            out["radial_stiffness"][i, j] = np.diagonal(Kt)[nd:]
            out["loaded_pins"][i, j] = np.count_nonzero(f > 0, axis=-1)
            out["pin_force_sum"][i, j] = f.sum(axis=-1)
            out["pin_force_max"][i, j] = f.max(axis=-1)
            out["pin_resultant"][i, j] = np.abs(np.sum(f * normal[:, j], axis=-1))
            out["backflank_pins"][i, j] = np.count_nonzero((f > 0) & (l[:, j] * T < 0), axis=-1)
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
