"""Exact discrete propagators of the reducer model augmented with its excitation.

The model ``ẋ = A(t) x + B u(t)`` (``x = [θ, θ']``, n_x = 2n) has A periodic with the mesh
period T_m = 1/f_sp, because only the sun-planet mesh stiffness varies in time. Its inputs are
generated exactly by a linear time-invariant *exosystem* ξ' = S ξ:

* the input torque T_in, constant (ξ' = 0);
* for each disc k and each error frequency Ω (crank and output rotation), the rotating pair
  ``p = [Re(E e^{iΩt}), Im(E e^{iΩt})]`` with ``p' = [[0, -Ω], [Ω, 0]] p``, so that the composite
  error is ``e_k = Σ_Ω p₀`` and its rate ``ė_k = -Σ_Ω Ω p₁``
  (:func:`rvfault.dynamics.defects.error_sources.complex_amplitudes` gives E).

The augmented state ``z = [x, ξ]`` obeys ``ż = Ã(t) z``, linear with period T_m. On the grid
``t_k = k h``, ``h = T_m/N``, the step maps Φ̃_k (one per phase k = 0..N-1) are computed once
with a fourth-order Magnus integrator (two Gauss points per substep,
``Ω = Δ(Ã₁ + Ã₂)/2 + √3 Δ² [Ã₂, Ã₁]/12``, then a matrix exponential). The cumulative maps
Ψ_j = Φ̃_{j-1}⋯Φ̃_0 carry a period-start state to every phase j of the period, so a simulation
is one small matrix product per mesh period plus one large matrix product (BLAS) that fills in
all samples. No step-size limit comes from the fastest mode: the maps are exact up to the
Magnus error, which the tests bound against ``solve_ivp`` at rtol 1e-9.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

__all__ = ["Augmented", "augmented_system", "state_matrices", "step_maps", "cumulative_maps",
           "monodromy", "mean_state_matrix", "first_order_matrix"]


def state_matrices(m, t) -> np.ndarray:
    """Physical state matrices A(t), shape (len(t), 2n, 2n)."""
    n = m.n_dof
    t = np.atleast_1d(np.asarray(t, dtype=float))
    Jinv = 1.0 / m.J
    dk = m.mesh_stiffness(t) - m.mesh_mean                          # (N, T)
    K = m.K_mean[None] + np.einsum("jt,ja,jb->tab", dk, m.mesh_vectors, m.mesh_vectors)
    A = np.zeros((len(t), 2 * n, 2 * n))
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n] = -Jinv[None, :, None] * K
    A[:, n:, n:] = -Jinv[:, None] * m.C
    return A


def first_order_matrix(K: np.ndarray, C: np.ndarray, J: np.ndarray) -> np.ndarray:
    """State matrix (2n, 2n) of ``J θ'' + C θ' + K θ = 0`` with the state ``x = [θ, θ']``.

    Examples
    --------
    >>> first_order_matrix(np.array([[4.0]]), np.array([[0.0]]), np.array([1.0]))
    array([[ 0.,  1.],
           [-4., -0.]])
    """
    n = len(J)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -K / J[:, None]
    A[n:, n:] = -C / J[:, None]
    return A


def mean_state_matrix(m) -> np.ndarray:
    """State matrix (2n, 2n) of the mean system (mean mesh stiffness)."""
    return first_order_matrix(m.K_mean, m.C, m.J)


@dataclass(frozen=True, eq=False)
class Augmented:
    """Layout of the augmented state ``z = [θ, θ', T_in, (p₀, p₁) per disc and frequency]``.

    Attributes
    ----------
    n_x : int
        Physical states (2n).
    frequencies : ndarray
        Error angular frequencies Ω [rad/s].
    S : ndarray (n_ξ, n_ξ)
        Exosystem matrix.
    force_map : ndarray (n, n_ξ)
        Generalised force F = force_map @ ξ [N·m].
    error_map, error_rate_map : ndarray (n_d, n_ξ)
        e_k = error_map @ ξ [rad], ė_k = error_rate_map @ ξ [rad/s].
    """

    n_x: int
    frequencies: np.ndarray
    S: np.ndarray
    force_map: np.ndarray
    error_map: np.ndarray
    error_rate_map: np.ndarray

    @property
    def n_z(self) -> int:
        return self.n_x + self.S.shape[0]

    def pair_index(self, disc: int, freq: int) -> int:
        """Index in ξ of p₀ of (disc, frequency); p₁ follows."""
        return 1 + 2 * (disc * len(self.frequencies) + freq)


def augmented_system(m, frequencies) -> Augmented:
    """Exosystem and force maps for ``SystemMatrices`` m and error frequencies [rad/s]."""
    freqs = np.asarray(frequencies, dtype=float)
    nd = len(m.cycloid_vectors)
    n_xi = 1 + 2 * nd * len(freqs)
    S = np.zeros((n_xi, n_xi))
    force = np.zeros((m.n_dof, n_xi))
    force[:, 0] = m.load_vector
    emap = np.zeros((nd, n_xi))
    edot = np.zeros((nd, n_xi))
    for k in range(nd):
        for f, om in enumerate(freqs):
            i = 1 + 2 * (k * len(freqs) + f)
            S[i, i + 1], S[i + 1, i] = -om, om
            emap[k, i] = 1.0
            edot[k, i + 1] = -om
            # F += b_k (k_cp e_k + c_cp ė_k)
            force[:, i] += m.cycloid_stiffness * m.cycloid_vectors[k]
            force[:, i + 1] += -m.cycloid_damping * om * m.cycloid_vectors[k]
    return Augmented(2 * m.n_dof, freqs, S, force, emap, edot)


def _augmented_matrices(m, aug: Augmented, t) -> np.ndarray:
    n = m.n_dof
    A = state_matrices(m, t)
    Z = np.zeros((A.shape[0], aug.n_z, aug.n_z))
    Z[:, :2 * n, :2 * n] = A
    Z[:, n:2 * n, 2 * n:] = aug.force_map / m.J[:, None]
    Z[:, 2 * n:, 2 * n:] = aug.S
    return Z


def step_maps(m, aug: Augmented, n_steps: int, substeps: int | None = None) -> np.ndarray:
    """Step maps Φ̃_k, k = 0..N-1, of the augmented system over one mesh period.

    Parameters
    ----------
    m : SystemMatrices
    aug : Augmented
    n_steps : int
        Steps per mesh period N (step ``h = 1/(N f_sp)``).
    substeps : int, optional
        Magnus substeps per step; default: at most 1/64 of a mesh period and at most 1 rad of
        the fastest mode per substep (the Magnus-4 local error then stays below 1e-9 relative,
        see the tests).

    Returns
    -------
    ndarray (N, n_z, n_z)
    """
    h = 1.0 / (n_steps * m.mesh_hz)
    omega_max = float(np.max(np.abs(np.linalg.eigvals(mean_state_matrix(m)))))
    if substeps is None:
        substeps = max(1, math.ceil(omega_max * h / 1.0), math.ceil(64 / n_steps))
    d = h / substeps
    c1, c2 = 0.5 - math.sqrt(3) / 6, 0.5 + math.sqrt(3) / 6
    starts = (np.arange(n_steps)[:, None] * h + np.arange(substeps)[None, :] * d).ravel()
    Z1 = _augmented_matrices(m, aug, starts + c1 * d) * d
    Z2 = _augmented_matrices(m, aug, starts + c2 * d) * d
    omega = 0.5 * (Z1 + Z2) + (math.sqrt(3) / 12) * (Z2 @ Z1 - Z1 @ Z2)
    E = scipy.linalg.expm(omega).reshape(n_steps, substeps, aug.n_z, aug.n_z)
    Phi = E[:, 0].copy()
    for s in range(1, substeps):
        Phi = E[:, s] @ Phi
    return Phi


def cumulative_maps(Phi: np.ndarray) -> np.ndarray:
    """Ψ_j = Φ_{j-1}⋯Φ_0 for j = 0..N (Ψ_0 = I, Ψ_N = monodromy)."""
    N, nz, _ = Phi.shape
    Psi = np.empty((N + 1, nz, nz))
    Psi[0] = np.eye(nz)
    for j in range(N):
        Psi[j + 1] = Phi[j] @ Psi[j]
    return Psi


def monodromy(m, n_steps: int = 64) -> np.ndarray:
    """Monodromy matrix (2n, 2n) of the physical system over one mesh period."""
    aug = augmented_system(m, [])
    Phi = step_maps(m, aug, n_steps)
    return cumulative_maps(Phi)[-1][:aug.n_x, :aug.n_x]
