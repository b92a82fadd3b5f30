"""Modal analysis of the mean system and Floquet stability of the periodic system.

* Undamped natural frequencies and mass-normalised mode shapes solve ``K̄ φ = ω² J φ`` at the
  mean mesh stiffness (:func:`scipy.linalg.eigh`).
* Damped modes are the eigenvalues λ = -ζω ± iω√(1-ζ²) of the mean state matrix.
* Floquet: the monodromy matrix M maps the state over one mesh period T_m; the system is
  asymptotically stable iff every multiplier μ (eigenvalue of M) has |μ| < 1. With constant
  stiffness μ = exp(λ T_m), so ``|μ| = exp(-ζ ω T_m)``; a time-varying stiffness can push a
  multiplier out of the unit circle (parametric resonance near ``ω_i + ω_j = n ω_sp``).

Examples
--------
>>> from rvfault.dynamics.parts.parameters import reducer_example, paper_operating_point
>>> from rvfault.dynamics.assembly.matrices import system_matrices
>>> m = system_matrices(reducer_example(), paper_operating_point())
>>> modes = modal_analysis(m)
>>> len(modes.natural_frequencies_hz), bool(modes.natural_frequencies_hz[0] > 100)
(16, True)
>>> bool(floquet_multipliers(m).max_abs < 1)
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ...errors import ParameterError
from ..assembly.matrices import SystemMatrices
from .propagator import first_order_matrix, mean_state_matrix, monodromy

__all__ = ["Modes", "modal_analysis", "Floquet", "floquet_multipliers", "startup_time"]


@dataclass(frozen=True, eq=False)
class Modes:
    """Modes of the mean system.

    Attributes
    ----------
    natural_frequencies_hz : ndarray (n,)
        Undamped natural frequencies, ascending [Hz].
    mode_shapes : ndarray (n, n)
        Mass-normalised shapes, column i for frequency i [rad per √(kg·m²)].
    damped_frequencies_hz : ndarray (n,)
        Damped frequencies ω_d/2π of the state-space eigenvalues, ascending [Hz].
    damping_ratios : ndarray (n,)
        ζ = -Re λ / |λ| of those eigenvalues [-].
    dof_names : tuple
    inertia : ndarray (n,)
        Diagonal of J [kg·m²], for energy shares.
    """

    natural_frequencies_hz: np.ndarray
    mode_shapes: np.ndarray
    damped_frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    dof_names: tuple
    inertia: np.ndarray

    def dominant_dofs(self, i: int, count: int = 3) -> list:
        """Names of the DOFs with the largest kinetic energy share J_k φ_k² in mode i."""
        energy = self.inertia * self.mode_shapes[:, i] ** 2
        return [self.dof_names[k] for k in np.argsort(energy)[::-1][:count]]


def _check_matrices(m):
    if not isinstance(m, SystemMatrices):
        raise ParameterError("m", f"must be SystemMatrices, got {type(m).__name__}",
                             "build them with system_matrices(design, operating_point)")


def modal_analysis(m: SystemMatrices, mesh_mean: float | None = None,
                   keep: list | None = None) -> Modes:
    """Modes of the mean system, optionally at another mean mesh stiffness [N/m].

    Parameters
    ----------
    m : SystemMatrices
    mesh_mean : float, optional
        Mean mesh stiffness for a sweep; default the design's.
    keep : list of str, optional
        Keep only these DOFs (the others clamped), for reduced sub-models.
    """
    _check_matrices(m)
    if keep is not None and (isinstance(keep, str) or not isinstance(keep, (list, tuple))
                             or not all(isinstance(k, str) for k in keep)):
        raise ParameterError("keep", f"must be a list of DOF names, got {keep!r}",
                             f"choose from {', '.join(m.dof_names)}")
    K = m.K_mean if mesh_mean is None else m.mean_stiffness_with(mesh_mean)
    C = m.C
    J = m.J
    names = m.dof_names
    if keep is not None:
        idx = [m.index(k) for k in keep]
        K, C, J = K[np.ix_(idx, idx)], C[np.ix_(idx, idx)], J[idx]
        names = tuple(keep)
    w2, V = scipy.linalg.eigh(K, np.diag(J))
    lam = np.linalg.eigvals(first_order_matrix(K, C, J))
    lam = lam[lam.imag > 0]
    order = np.argsort(lam.imag)
    lam = lam[order]
    return Modes(natural_frequencies_hz=np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi),
                 mode_shapes=V, damped_frequencies_hz=lam.imag / (2 * np.pi),
                 damping_ratios=-lam.real / np.abs(lam), dof_names=names, inertia=J)


@dataclass(frozen=True, eq=False)
class Floquet:
    """Floquet multipliers over one mesh period.

    Attributes
    ----------
    multipliers : ndarray (2n,) complex
    max_abs : float
        Largest |μ|; below 1 means asymptotically stable.
    period : float
        Mesh period T_m [s].
    """

    multipliers: np.ndarray
    max_abs: float
    period: float

    @property
    def stable(self) -> bool:
        return bool(self.max_abs < 1.0)


def floquet_multipliers(m: SystemMatrices, mesh_mean: float | None = None,
                        n_steps: int = 64) -> Floquet:
    """Floquet multipliers of the periodic system, optionally at another mesh stiffness [N/m].

    The harmonics of the mesh stiffness scale with the mean (same rectangular-wave shape).
    """
    _check_matrices(m)
    if not isinstance(n_steps, int) or isinstance(n_steps, bool) or n_steps < 1:
        raise ParameterError("n_steps", f"must be a whole number >= 1, got {n_steps!r}",
                             "pass e.g. n_steps=64 (steps per mesh period)")
    if mesh_mean is not None:
        from dataclasses import replace

        scale = mesh_mean / m.mesh_mean
        m = replace(m, K_mean=m.mean_stiffness_with(mesh_mean), mesh_mean=mesh_mean,
                    mesh_harmonics=m.mesh_harmonics * scale,
                    C=m.C + (np.sqrt(scale) - 1.0) * m.mesh_damping * m.mesh_vectors.T
                    @ m.mesh_vectors, mesh_damping=m.mesh_damping * np.sqrt(scale))
    mu = np.linalg.eigvals(monodromy(m, n_steps))
    return Floquet(multipliers=mu, max_abs=float(np.max(np.abs(mu))), period=1.0 / m.mesh_hz)


def startup_time(m: SystemMatrices, decay: float = 1e-3) -> float:
    """Time [s] for the least-damped mode to decay by ``decay``: ``ln(1/decay) / min(ζω)``."""
    lam = np.linalg.eigvals(mean_state_matrix(m))
    return float(np.log(1.0 / decay) / np.min(-lam.real))
