"""The trapezoidal step's period error and its removal: a modal mass correction and the disc-mass
table that follows the pins' tangent stiffness.

The average-acceleration Newmark scheme lengthens the period of a mode of frequency ω by about
``(ωh)²/12``; :func:`corrected_mass` removes it for the well-resolved modes of the nominal
system, :func:`disc_mass_table` for the disc modes at every pin stiffness a run passes through.
Both leave the stiffness untouched (static responses unchanged) and vanish as ``h → 0``.
"""

from __future__ import annotations

import functools

import numpy as np

from .model import ContactSystem

__all__ = ["PERIOD_CORRECTION_MAX", "corrected_mass", "disc_mass_table"]

#: Modes with ω h/2 below this get the period correction (:func:`corrected_mass`).
PERIOD_CORRECTION_MAX = 0.3

#: Radial modes (their kinetic energy at least this share on the discs' radial coordinates)
#: are corrected up to :data:`RADIAL_CORRECTION_MAX` of ω h/2, beyond ``x_max``: the pins hold
#: little of the radial stiffness (the paper reducer: 9 %, the bearings the rest), so these
#: modes keep their frequency over a run, unlike the mesh-sensitive planet modes that
#: ``x_max`` keeps out.
RADIAL_MODE_SHARE = 0.8
RADIAL_CORRECTION_MAX = 0.75


@functools.lru_cache(maxsize=64)
def _nominal_stage(system: ContactSystem, input_torque: float | None = None) -> float:
    from .statics import stage_stiffness

    return stage_stiffness(system, input_torque, n_angles=4)


@functools.lru_cache(maxsize=64)
def _nominal_radial(system: ContactSystem, input_torque: float | None = None) -> float:
    """The pins' mean tangent stiffness along a disc's radial coordinate, Σ_active k_n m² [N/m],
    at T_in (default the paper's rated), over one cycloid-mesh period."""
    from ..parts.parameters import paper_operating_point
    from .statics import _angles_over_mesh_period, static_sweep

    T = paper_operating_point().input_torque if input_torque is None else input_torque
    sw = static_sweep(system, [T], _angles_over_mesh_period(system, 4))
    return float(sw["radial_stiffness"].mean())


def corrected_mass(system: ContactSystem, h: float, x_max: float = PERIOD_CORRECTION_MAX,
                   input_torque: float | None = None) -> np.ndarray:
    """Mass matrix with the trapezoidal rule's period error removed for each mode [kg·m²].

    The average-acceleration scheme turns a mode of frequency ω into one of frequency
    ``(2/h) arctan(ωh/2)`` (a period elongation of about ``(ωh)²/12``). Scaling the modal mass
    of mode i by ``μ_i = (ω_i h/2)² / tan²(ω_i h/2)`` makes its discrete frequency ω_i again.
    Modes are those of the nominal system (the pins' tangent stiffness at ``input_torque``,
    default the paper's rated 10.337 N·m, :func:`rvfault.dynamics.contact.statics.stage_stiffness`;
    :func:`simulate_contact` uses the median load of its batch); the
    stiffness is untouched, so static and quasi-static responses are unchanged,
    and ``μ_i → 1`` as ``h → 0`` (the scheme stays consistent and unconditionally stable).
    Only the well-resolved modes, ``ω_i h/2 < x_max`` (default 0.3: below 0.095/h Hz, the
    833 Hz mode at h = 25 µs), are corrected: for the paper reducer the higher ones (input shaft
    and planets, 5-11 kHz) change their frequency with the mesh stiffness, and correcting them
    for the nominal system made the sun-planet force less accurate against the scipy reference
    (measured: 0.98 % with 0.6 instead of 0.26 % with 0.3, settled start). For a stiffer stage
    (the rv81 preset: disc modes at 6.5-7 kHz) 0.57 is better (``benchmarks/
    period_correction.py``), and its disc modes away from the nominal pin stiffness are kept
    right by :func:`disc_mass_table`. Radial modes of the discs (their kinetic energy mostly
    on the radial coordinates, :data:`RADIAL_MODE_SHARE`) are corrected up to
    :data:`RADIAL_CORRECTION_MAX`, the pins' nominal radial stiffness included.
    """
    import scipy.linalg

    J = system.J
    B = system.disc_vectors
    R = system.radial_vectors
    K = (system.K_lin + _nominal_stage(system, input_torque) * B.T @ B
         + _nominal_radial(system, input_torque) * R.T @ R)
    w2, phi = scipy.linalg.eigh(K, np.diag(J))           # phiᵀ M phi = I
    x = 0.5 * h * np.sqrt(np.maximum(w2, 0.0))
    radial = (J[:, None] * (R.T @ R) @ phi * phi).sum(axis=0) >= RADIAL_MODE_SHARE
    limit = np.where(radial, max(x_max, RADIAL_CORRECTION_MAX), x_max)
    with np.errstate(divide="ignore", invalid="ignore"):
        mu = np.where((x > 1e-8) & (x < limit), (x / np.tan(x)) ** 2, 1.0)
    Mphi = J[:, None] * phi
    return (Mphi * mu) @ Mphi.T


#: Nodes of the disc-mass table (:func:`disc_mass_table`): tangent stiffnesses of one disc's
#: pins from 0 to this multiple of the nominal one ...
DISC_TABLE_RANGE = 3.0
#: ... on this many equally spaced nodes (the kernel interpolates without a logarithm).
DISC_TABLE_NODES = 61
#: The disc modes are corrected while their ω h/2 stays below this (above it the trapezoidal
#: rule's period error is too large for a mass along the contact coordinate to remove).
DISC_CORRECTION_MAX = 0.75
#: Disc modes are the n_d modes below that limit with the largest share of their strain energy
#: in the pins, at least this share (else the node has none and keeps c = 0).
DISC_MODE_SHARE = 0.3
#: ... and a node keeps its c only if the disc modes' period error with it is below this (a mass
#: along the contact coordinate fixes the disc modes only where they are nearly pure disc-on-pin
#: modes: rv81 0.16 % at worst; the paper reducer's disc modes share their motion with
#: mesh-sensitive planet modes, the best c leaves 1.6 % and made the sun-planet force worse,
#: measured 1.03-1.94 % -> 1.52-2.20 %, so its table stays zero).
DISC_CORRECTION_TOL = 5e-3


@functools.lru_cache(maxsize=64)
def disc_mass_table(system: ContactSystem, h: float, x_max: float = PERIOD_CORRECTION_MAX,
                    input_torque: float | None = None):
    """Mass along each disc's contact coordinate that keeps the disc modes' period right [kg·m²].

    :func:`corrected_mass` fixes the modes of the nominal system, whose disc modes (the discs
    rotating on the pins) are those of the nominal pin stiffness. The pins' tangent stiffness
    ``k_t = Σ_active k_n l²`` of a disc varies in a run by a factor of several (3 loaded pins
    instead of 7 at light load, a few pins carrying a faulted disc), and with it the disc modes
    (rv81: 6.5 kHz at the nominal 25 % load, 3.3 kHz at 0.15 k_t): a correction made for the
    nominal modes is then wrong for them (measured: the sun-planet force 2.3 % off in the
    recorded band where a faulted disc comes down to one pin). The solver therefore adds the mass
    ``c_k b_k b_kᵀ`` along disc k's contact coordinate ``s_k = b_k·q``, with ``c_k = c(k_t,k)``
    from the last step; it enters the 2-unknown Newton problem as the inertia force
    ``c_k s̈_k`` (no refactorisation). ``c(k_t)`` is chosen at each node so that the discrete
    frequencies ``(2/h) arctan(ω̃ h/2)`` of the disc modes of ``(K_L + k_t Bᵀ B, M̃ + c Bᵀ B)``
    equal the true ones (``M̃``: :func:`corrected_mass`); disc modes are the n_d modes below
    :data:`DISC_CORRECTION_MAX` with the largest share (at least :data:`DISC_MODE_SHARE`) of
    their strain energy in the pins. A node is accepted where some c halves their period error
    and leaves less than :data:`DISC_CORRECTION_TOL`; the others (k_t = 0, where a free disc has
    no disc mode, and stiffnesses whose disc modes are too fast to correct) take the accepted
    neighbours' values, held beyond the accepted range, so that c is continuous in k_t. With no
    accepted node c = 0 throughout (the paper reducer). The stiffness is untouched (static
    responses unchanged) and ``c → 0`` with ``h → 0``.

    Returns
    -------
    kt : ndarray
        Tangent-stiffness nodes [N·m/rad], equally spaced from 0 to ``DISC_TABLE_RANGE`` times
        the nominal stage stiffness at ``input_torque``.
    c : ndarray
        Mass c at each node [kg·m²] (``c > −0.9 m_s``, ``m_s = 1/(b M⁻¹ bᵀ)``: the mass
        stays positive definite).
    period_error : ndarray
        Largest relative period error of the disc modes at each node, with c where the node
        was accepted, else without (NaN: no disc mode), for the record.

    Examples
    --------
    >>> from rvfault.dynamics.contact.model import contact_system
    >>> from rvfault.dynamics.presets import get_preset
    >>> p = get_preset("rv81")
    >>> s = contact_system(p.design, p.stage)
    >>> kt, c, err = disc_mass_table(s, 1 / 40960, p.period_correction,
    ...                               0.25 * p.rated_input_torque)
    >>> bool(np.nanmax(err[kt < kt[-1] / 3]) < 2e-3)          # up to the nominal k_t
    True
    """
    import scipy.linalg
    import scipy.optimize

    J = system.J
    B = system.disc_vectors
    nd = B.shape[0]
    Mm = corrected_mass(system, h, x_max, input_torque) if x_max > 0 else np.diag(J)
    m_s = float((1.0 / np.einsum("ki,i,ki->k", B, 1.0 / J, B)).min())
    kt_nom = _nominal_stage(system, input_torque)
    kts = kt_nom * np.linspace(0.0, DISC_TABLE_RANGE, DISC_TABLE_NODES)
    cs = np.zeros_like(kts)
    errs = np.full_like(kts, np.nan)
    ok = np.zeros(kts.size, dtype=bool)
    BtB = B.T @ B
    for g, kt in enumerate(kts):
        if g == 0:
            continue
        K = system.K_lin + kt * BtB
        w2, phi = scipy.linalg.eigh(K, np.diag(J))
        w = np.sqrt(np.maximum(w2, 0.0))
        share = kt * ((B @ phi) ** 2).sum(axis=0) / np.maximum(w2, 1e-300)
        share[0.5 * h * w >= DISC_CORRECTION_MAX] = 0.0
        idx = np.argsort(-share)[:nd]
        if share[idx].min() < DISC_MODE_SHARE:
            continue

        def period_error(c):
            w2c, phic = scipy.linalg.eigh(K, Mm + c * BtB)
            wc = np.sqrt(np.maximum(w2c, 0.0))
            overlap = np.abs((phi[:, idx] * J[:, None]).T @ phic)
            wd = (2.0 / h) * np.arctan(0.5 * h * wc[np.argmax(overlap, axis=1)])
            return float(np.max(np.abs(wd / w[idx] - 1.0)))

        e0 = period_error(0.0)
        errs[g] = e0
        best = scipy.optimize.minimize_scalar(period_error, bounds=(-0.9 * m_s, 3.0 * m_s),
                                              method="bounded",
                                              options={"xatol": 1e-5 * m_s})
        if best.fun < min(0.5 * e0, DISC_CORRECTION_TOL):
            cs[g], errs[g] = best.x, best.fun
            ok[g] = True
    if ok.any():
        # c continuous in k_t: the other nodes (k_t = 0, the ends) take the accepted
        # neighbours' values, held beyond the accepted range
        cs = np.interp(kts, kts[ok], cs[ok])
    for a in (kts, cs, errs):                  # cached: shared by every caller
        a.flags.writeable = False
    return kts, cs, errs


