"""The housing's structural transfer path: from the forces on the housing to an accelerometer.

Which forces reach the housing, how a fixed sensor weighs them, and the housing modes they
drive; :mod:`rvfault.rig.sensors` samples the result at the rig's rate (with its anti-aliasing
filter and noise). The path's parameters are fields of
:class:`rvfault.rig.sensors.SensorSetup` (a rig's housing is part of its set-up).

Housing accelerometer transfer path
-----------------------------------
The physics (which forces act, how they vary with the load, the errors and the contact
state) lives in the equations of motion; this module only models the structural path from
those forces to an accelerometer's seat on the housing. Housing frame: x through pin
0, pin i at the fixed angle ``γ_i = 2πi/z_p``, angles positive in the output sense (the frames
of :mod:`rvfault.dynamics.defects.unit_errors`). A sensor sits at angle α on the housing's outer
surface. Three kinds of force reach the housing [N]:

(a) **Pin contact forces.** Pin i is pressed into its housing groove by the normal force
    ``F_i >= 0`` of every disc. A fixed sensor does not feel all pins alike: a pin next to it
    loads the housing wall under it, a pin on the far side hardly at all. That is an angular
    influence window ``w(Δ)`` of the distance ``Δ = γ_i - α``, even in Δ; as a cosine series
    truncated at order M::

        u_pin(α) = Σ_k Σ_i F_ki w(γ_i - α),      w(Δ) = Σ_{m=0..M} w_m cos(mΔ)
                 = Σ_k Σ_m w_m [C_km cos(mα) + S_km sin(mα)],
        C_km = Σ_i F_ki cos(m γ_i),   S_km = Σ_i F_ki sin(m γ_i),

    so the transfer path needs only the angular Fourier moments ``C_m, S_m`` (m = 0..M) of
    each disc's pin-force distribution (``pin_load_moments`` of the contact solver), not the
    z_p individual forces.

    *What is physical*: the loaded zone follows the eccentric direction ``β_k`` (it turns at
    ``z_g f_H`` in the housing, backwards) over pins that stay put. Write
    ``Z_km = C_km + i S_km = e^{imβ_k} G_km(β_k)``: ``e^{imβ_k}`` is the rotation of the load
    pattern (a line at ``m z_g f_H``), ``G_km`` is periodic in β_k with the pin pitch 2π/z_p
    because pin i+1 takes pin i's place, i.e. periodic at the cycloid mesh frequency
    ``f_cm = z_p z_g f_H``. The load moving over fixed pins is therefore an **amplitude
    modulation at the pin/lobe passing**: lines at ``m z_g f_H + n f_cm``; the m = 0 moment
    (the sum of the normal forces) carries the pure ``n f_cm`` lines. Load sharing between
    the discs, errors and lift-off change ``F_ki`` in the solver and reach the sensor here
    with no extra term. With z_p even the two discs' patterns are in phase and their
    eccentrics half a turn apart, so ``Z_1m ≈ (-1)^m Z_0m`` at equal load: the odd orders
    (the rotating resultant) cancel between balanced discs, the even ones add.

(b) **Main bearing reaction.** The carrier assembly (carrier, cranks, planets, discs) is held
    in the housing by the main bearings; their reaction vector ``F_mb`` (housing frame) is
    projected on the sensor's measuring axis ``ê(α)`` (radial ``(cos α, sin α)`` or
    tangential ``(-sin α, cos α)``): ``u_mb(α) = g_mb F_mb·ê(α)``. A resultant of constant
    magnitude rotating at f gives a line at f of amplitude ``g_mb |F_mb|`` at every sensor.

(c) **Sun-planet mesh forces** F_pj through the crank bearings and the carrier. Planet j moves
    with the carrier (at ``θ_H + 2πj/N``); a fixed sensor sees it through the planet-passing
    window ``w_p(β) = 1 + m_1 cos β + m_N cos Nβ`` (McFadden and Smith's planetary transfer
    path): ``u_mesh(α) = Σ_j w_p(θ_H + 2πj/N - α) F_pj``. Equal planet forces give the
    ``N f_H`` sidebands around the mesh harmonics; unequal load sharing adds ``f_H`` ones.

The sum ``u = u_pin + u_mb + u_mesh`` drives a few housing structural modes, each a
2nd-order accelerance ``A_i(s) = (1/m_i) s² / (s² + 2ζ_i ω_i s + ω_i²)`` (m_i the modal mass
[kg] for a force at the sensor, normalised to unit displacement there); the modes are
discretised on the solver grid by the bilinear transform with the natural frequencies
pre-warped (so the discrete response equals the analog one exactly at ω_i). At resonance
``A_i(iω_i) = i/(2ζ_i m_i)``: the force is balanced by the damping force ``c v`` alone,
``c = 2ζ_i m_i ω_i``, so ``|a| = ω_i |v| = |u|/(2ζ_i m_i)``.

Paper-linear results: the rigid-pattern approximation
-----------------------------------------------------
The paper's linear model (:mod:`rvfault.dynamics.linear.solver`) has one torsional spring per disc and
no pins: it gives the disc moment M_k(t) and the orbit coordinate, not F_ki. For its results
the pin forces are taken as the **ideal loaded-pin distribution of a healthy disc** (equal
contact stiffness, no clearance, rigid disc rotation: ``F_ki = M_k l_ki / Σ_{loaded} l²``,
:mod:`rvfault.dynamics.stiffness.cycloid`), placed at the disc's actual eccentric angle
``β_k = -z_g ω_H t + θ_H,dev - ψ_k,dev + 2πk/n_d`` and scaled by its actual moment
(:func:`pin_moments_from_disc_moment`). The pattern's shape does not respond to errors or
lift-off (that needs the pin-resolved contact solver); it is linear in M_k, so the moment of
a disc that the linear two-sided model makes negative gives tensile pin forces, as that
model does. Its main bearing reaction follows from the force balance of the carrier assembly
with the parts' inertial forces neglected (a disc's orbit:
``m_d e (z_g ω_H)² = (J_rev / e)(z_g ω_H)²`` = 3.0 N at 1515 rpm with the paper's orbit inertia
``J_rev = m_d e² = 1.72 kg·mm²``, against kN of contact force): ``F_mb = Σ_j F_pj n̂_j - Σ_k R_k``, with ``R_k`` the
resultant of disc k's pin forces on the housing (each along its contact normal from the pitch
point through the pin centre, :func:`pin_resultant_from_disc_moment`) and
``n̂_j = sin α_p ê_r + cos α_p ê_t`` the line of action of the sun's force on planet j (α_p the
pressure angle; the sun is taken as floating, so no sun bearing reaction reaches the housing).

Modelling choices and their defaults
------------------------------------
These are parameters of the structure, not results; a user with a measured frequency
response of a real housing should replace them.

* **Pin window** ``w_m``: the cosine coefficients of a von Mises influence window
  ``w(Δ) = exp(κ (cos Δ - 1))`` (peak 1 for a pin at the sensor, ``exp(-2κ)`` for the pin
  opposite), truncated at M = 3: ``w_0 = e^{-κ} I_0(κ)``, ``w_m = 2 e^{-κ} I_m(κ)``. κ = 2
  puts the half-influence at ``Δ = ±50°``, a quarter of the circumference on each side: a
  thick pin-gear ring spreads a groove load over a wide arc. No published influence data of
  RV housings was found; κ is a stated choice (:func:`von_mises_window`). Both discs press on
  the same pins and the sensor is taken axially between them: the discs' moments add with
  equal weight, and the window acts on the normal force's magnitude along either measuring
  axis (its coefficients absorb the axis).
* **Bearing and mesh paths**: ``g_mb = 1`` (the bearing seat load reaches the sensor like a
  force applied there), ``m_1 = 0.5``, ``m_N = 0.3`` (kept from rvfault's earlier versions).
* **Housing modes** 2.4, 3.9, 5.6 kHz, ζ = 3-4 %, modal masses 4-9 kg. Order-of-magnitude
  sources: the in-plane flexural modes of a free thin ring,
  ``ω_n = n(n²-1)/√(n²+1) · √(EI/(ρA R⁴))`` (e.g. Blevins, *Formulas for natural frequency
  and mode shape*), give for a steel pin-gear ring of the paper reducer's size (mean radius
  110 mm, wall 30 mm) 1.6 kHz (n = 2) and 4.4 kHz (n = 3) (:func:`ring_mode_hz`); the end
  covers and the bolted rig flange stiffen the ring, so the mounted modes lie higher. No
  measured modal set of a robot-joint RV housing was available to rvfault: the defaults are
  that estimate, not a measurement. Bolted steel assemblies have modal damping of a few
  percent (the joints dominate). A ring mode's modal mass for a point drive, normalised at
  the drive point, is half the ring mass (``cos²`` averages to 1/2): 4.9 kg for that ring
  (9.8 kg with 60 mm axial length).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

__all__ = ["HousingLoads", "housing_loads", "housing_forces", "housing_acceleration",
           "modal_accelerance", "pin_moments_from_disc_moment",
           "pin_resultant_from_disc_moment", "eccentric_angles", "von_mises_window",
           "ring_mode_hz", "MAIN_BEARING_NAMES"]


def von_mises_window(kappa: float, max_order: int = 3) -> tuple:
    """Cosine coefficients ``w_0..w_M`` of the influence window ``exp(κ (cos Δ - 1))`` [-].

    ``w_0 = e^{-κ} I_0(κ)``, ``w_m = 2 e^{-κ} I_m(κ)`` (the generating function of the
    modified Bessel functions), truncated at ``max_order``.

    Examples
    --------
    >>> w = von_mises_window(2.0)
    >>> [round(x, 4) for x in w]
    [0.3085, 0.4305, 0.1865, 0.0576]
    >>> round(sum(w), 3), round(w[0] - w[1] + w[2] - w[3], 4)    # pin at the sensor, opposite
    (0.983, 0.0069)
    """
    from scipy.special import ive

    if not (isinstance(kappa, (int, float)) and math.isfinite(kappa) and kappa >= 0):
        raise ParameterError("kappa", f"must be a finite concentration >= 0, got {kappa!r}",
                             "give e.g. 2.0 (half influence at ±50°)")
    # ive(m, κ) = I_m(κ) e^{-κ}
    return tuple(float((1.0 if m == 0 else 2.0) * ive(m, kappa)) for m in range(max_order + 1))


def ring_mode_hz(n: int, mean_radius: float, wall: float, E: float = 2.06e11,
                 density: float = 7850.0) -> float:
    """In-plane flexural natural frequency [Hz] of mode n >= 2 of a free thin ring.

    ``ω_n = n (n² - 1) / √(n² + 1) · √(E I / (ρ A R⁴))`` with ``I/A = h²/12`` for a
    rectangular wall of radial thickness h: the estimate behind the default housing modes.

    Examples
    --------
    >>> round(ring_mode_hz(2, 0.11, 0.03)), round(ring_mode_hz(3, 0.11, 0.03))
    (1566, 4429)
    """
    if not (isinstance(n, int) and n >= 2):
        raise ParameterError("n", f"must be an integer mode number >= 2, got {n!r}",
                             "n = 0 and 1 are the breathing and rigid-body motions")
    root = wall * math.sqrt(E / (12.0 * density)) / mean_radius ** 2
    return n * (n * n - 1) / math.sqrt(n * n + 1) * root / (2 * math.pi)


def _rigid_angle(omega: float, t: np.ndarray, offset: float = 0.0) -> np.ndarray:
    """``omega t + offset`` reduced to [0, 2π) in float64 (fast, accurate cosines) [rad]."""
    cycles = omega / (2 * np.pi) * t + offset / (2 * np.pi)
    return (2 * np.pi) * (cycles - np.floor(cycles))


def _cos32(phase: np.ndarray) -> np.ndarray:
    """cos of a phase reduced to [0, 2π), in float32 (SIMD; phase error ~4e-7 rad)."""
    return np.cos(phase.astype(np.float32))


def _sin32(phase: np.ndarray) -> np.ndarray:
    return np.sin(phase.astype(np.float32))


# --------------------------------------------------------------------------- pin patterns

_TABLE_STEPS = 2048        # table points per pin pitch: linear interpolation error < 1e-6


def _pattern_direct(geometry, beta, max_order):
    """G_m(β) and H(β) of the ideal healthy pattern per N·m, by the sum over the pins.

    ``Z_m = Σ_i a_i e^{imγ_i} = e^{imβ} G_m``, ``R = Σ_i a_i (ĉ_i - K1 ê)/S_i = e^{iβ} H``
    with ``a_i = l_i⁺ / Σ (l⁺)²`` the force per N·m of disc moment.
    """
    from ..dynamics.stiffness.cycloid import force_arms

    g = geometry
    beta = np.asarray(beta, dtype=float)[..., None]
    gamma = 2 * np.pi * np.arange(g.n_pins) / g.n_pins
    phi = beta - gamma                               # pin angle from the eccentric
    arm = force_arms(g, phi)
    arm = np.where(arm > 1e-12 * g.eccentricity * g.cycloid_teeth, arm, 0.0)
    a = arm / np.sum(arm ** 2, axis=-1, keepdims=True)
    k1 = g.shortening_coefficient
    s = np.sqrt(1 + k1 * k1 - 2 * k1 * np.cos(phi))
    rel = np.exp(-1j * phi)                          # ĉ_i e^{-iβ}
    G = np.stack([np.sum(a * rel ** m, axis=-1) for m in range(max_order + 1)], axis=-1)
    H = np.sum(a * (rel - k1) / s, axis=-1)
    return G, H


@functools.lru_cache(maxsize=8)
def _pattern_table(geometry, max_order):
    """Tables (2K, n_tab) of [Re G_0, Im G_0, ..., Re G_M, Im G_M, Re H, Im H] over one pin
    pitch (K = M + 2): the values at the steps and their differences to the next step."""
    pitch = 2 * np.pi / geometry.n_pins
    beta = np.linspace(0.0, pitch, _TABLE_STEPS + 1)
    G, H = _pattern_direct(geometry, beta, max_order)
    c = np.concatenate([G, H[:, None]], axis=1).T              # (K, n_tab + 1)
    v = np.empty((2 * c.shape[0], beta.size))
    v[0::2], v[1::2] = c.real, c.imag
    value, step = np.ascontiguousarray(v[:, :-1]), np.diff(v, axis=1)
    value.setflags(write=False)
    step.setflags(write=False)
    return value, step


_CHUNK = 32768             # samples per block of the pattern look-up (bounds its memory)


def _rigid_pattern(geometry, moment, beta, max_order, out=None):
    """Pin-force moments (M+1, 2, n) [C_m, S_m] and resultant (2, n) of one disc, flat inputs.

    ``C_m + i S_m = M e^{imβ} G_m(β)``, ``R = M e^{iβ} H(β)``; G, H interpolated linearly in
    the one-pitch table, e^{imβ} by the angle-addition recurrence from cos β, sin β (float32
    cosines of β reduced to [0, 2π): 6e-8 relative, the float32 resolution of the solver's
    moments). Works in blocks of :data:`_CHUNK` samples; ``out`` receives the moments.
    """
    n = beta.size
    if out is None:
        out = np.empty((max_order + 1, 2, n))
    R = np.empty((2, n))
    for a in range(0, n, _CHUNK):
        sl = slice(a, min(a + _CHUNK, n))
        _pattern_block(geometry, moment[sl], beta[sl], max_order, out[..., sl], R[:, sl])
    return out, R


def _pattern_block(geometry, moment, beta, max_order, out, R):
    value, step = _pattern_table(geometry, max_order)
    x = beta * (geometry.n_pins / (2 * np.pi))
    x -= np.floor(x)
    x *= _TABLE_STEPS
    j = np.minimum(x.astype(np.intp), _TABLE_STEPS - 1)
    x -= j                                               # fraction of the step
    val = np.take(value, j, axis=1)
    d = np.take(step, j, axis=1)
    d *= x
    val += d
    val *= moment
    b = np.mod(beta, 2 * np.pi).astype(np.float32)
    c1, s1 = np.cos(b).astype(float), np.sin(b).astype(float)
    out[0] = val[0:2]
    cm, sm = c1, s1
    for m in range(1, max_order + 1):
        gr, gi = val[2 * m], val[2 * m + 1]
        out[m, 0] = gr * cm - gi * sm
        out[m, 1] = gr * sm + gi * cm
        if m < max_order:
            cm, sm = cm * c1 - sm * s1, sm * c1 + cm * s1
    hr, hi = val[-2], val[-1]
    R[0] = hr * c1 - hi * s1
    R[1] = hr * s1 + hi * c1


def _flat_inputs(moment, eccentric_angle):
    M, beta = np.broadcast_arrays(np.asarray(moment, dtype=float),
                                  np.asarray(eccentric_angle, dtype=float))
    shape = M.shape
    M2 = np.ascontiguousarray(M).reshape(-1, shape[-1] if shape else 1)
    b2 = np.ascontiguousarray(beta).reshape(M2.shape)
    return shape, M2, b2


def _check_geometry(geometry):
    from ..dynamics.parts.parameters import Geometry

    if not isinstance(geometry, Geometry):
        raise ParameterError("geometry", f"must be a Geometry, got {type(geometry).__name__}",
                             "pass e.g. rvfault.reducer_example().geometry")


def pin_moments_from_disc_moment(geometry, moment, eccentric_angle,
                                 max_order: int = 3) -> np.ndarray:
    """Angular Fourier moments of the pin normal forces of a disc, rigid-pattern approximation.

    ``[C_m, S_m] = Σ_i F_i [cos mγ_i, sin mγ_i]`` (housing frame) with the ideal loaded-pin
    distribution of the healthy disc ``F_i = M l_i⁺ / Σ (l⁺)²``, l_i the force arm of pin i at
    the pin angle ``β - γ_i`` from the eccentric
    (:func:`rvfault.dynamics.stiffness.cycloid.force_arms`; pins of positive arm drive the
    output), scaled by the actual moment M (linear, so M < 0 gives tensile forces: the
    paper-linear model's two-sided contact).

    Parameters
    ----------
    geometry : Geometry
    moment : array_like
        Disc moment M [N·m] (the pins' torque on the disc, positive driving the output).
    eccentric_angle : array_like
        Eccentric direction β of the disc in the housing frame [rad], same shape as moment.
    max_order : int
        Highest order M of the moments.

    Returns
    -------
    ndarray (..., max_order + 1, 2, n)
        For moment of shape (..., n): ``[..., m, 0, :] = C_m``, ``[..., m, 1, :] = S_m`` [N].

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> g = Geometry()
    >>> z = pin_moments_from_disc_moment(g, [600.0], [0.0])
    >>> z.shape, round(float(z[0, 0, 0]), 1)   # Σ F_i at 600 N·m (= cycloid_pin_stiffness)
    ((4, 2, 1), 13010.2)
    """
    _check_geometry(geometry)
    if not (isinstance(max_order, int) and 0 <= max_order <= 8):
        raise ParameterError("max_order", f"must be an integer in [0, 8], got {max_order!r}",
                             "give e.g. 3")
    shape, M, beta = _flat_inputs(moment, eccentric_angle)
    out = np.stack([_rigid_pattern(geometry, m, b, max_order)[0] for m, b in zip(M, beta)])
    return out.reshape(*shape[:-1], max_order + 1, 2, out.shape[-1]) if shape else out[0, ..., 0]


def pin_resultant_from_disc_moment(geometry, moment, eccentric_angle) -> np.ndarray:
    """x, y of the vector sum of a disc's pin forces on the housing [N], rigid pattern.

    Each pin force acts along its contact normal, from the pitch point ``P = e z_p ê`` through
    the pin centre ĉ_i: ``R = Σ_i F_i (ĉ_i - K1 ê)/S_i`` with the forces of
    :func:`pin_moments_from_disc_moment`.

    Returns
    -------
    ndarray (..., 2, n)

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> r = pin_resultant_from_disc_moment(Geometry(), [600.0], [0.0])
    >>> round(float(np.hypot(*r[:, 0])), 0)
    10762.0
    """
    _check_geometry(geometry)
    shape, M, beta = _flat_inputs(moment, eccentric_angle)
    out = np.stack([_rigid_pattern(geometry, m, b, 0)[1] for m, b in zip(M, beta)])
    return out.reshape(*shape[:-1], 2, out.shape[-1]) if shape else out[0, :, 0]


def eccentric_angles(kin, geometry, t, transmission_error, orbit_deviation) -> np.ndarray:
    """Eccentric direction β_k of each disc in the housing frame [rad] (paper-linear DOFs).

    ``β_k = -z_g ω_H t + θ_H,dev - ψ_k,dev + 2πk/n_d``: the absolute orbit angle is the
    carrier angle minus the crank's rotation relative to the carrier (rigid: ``z_p ω_H t``);
    ψ_k,dev is the deviation of the ``disc{k}_revolution`` coordinate of
    :mod:`rvfault.dynamics.assembly.matrices`.

    Parameters
    ----------
    kin : Kinematics
    geometry : Geometry
    t : ndarray (n,)
        Time [s].
    transmission_error : ndarray (n,)
        Carrier deviation [rad].
    orbit_deviation : ndarray (n_d, n)
        Orbit-coordinate deviations ψ_k,dev [rad].

    Returns
    -------
    ndarray (n_d, n)
    """
    nd = geometry.n_discs
    base = -_rigid_angle(geometry.cycloid_teeth * kin.output_speed, np.asarray(t, float))
    dev = np.asarray(transmission_error, dtype=float) - np.asarray(orbit_deviation, float)
    return base + dev + (2 * np.pi * np.arange(nd) / nd)[:, None]


# --------------------------------------------------------------------------- the housing path

@dataclass(frozen=True, eq=False)
class HousingLoads:
    """Forces on the housing of one run, on the solver grid (housing frame) [SI].

    Attributes
    ----------
    carrier_angle : ndarray (n,)
        Absolute carrier angle θ_H [rad] (places the planets).
    mesh_force : ndarray (N, n)
        Sun-planet mesh forces F_pj [N].
    pin_moments : ndarray (n_d, M+1, 2, n)
        Angular Fourier moments C_m, S_m of each disc's pin normal forces [N].
    main_bearing : ndarray (2, n)
        x, y of the main bearing reaction on the housing [N].
    """

    carrier_angle: np.ndarray
    mesh_force: np.ndarray
    pin_moments: np.ndarray
    main_bearing: np.ndarray


def _sun_force_on_planets(geometry, carrier_angle, mesh_force):
    """Σ_j F_pj n̂_j, the sun's forces on the planets (housing frame, complex x + iy) [N]."""
    N = geometry.n_cranks
    a = geometry.pressure_angle
    lead = complex(math.sin(a), math.cos(a))           # sin α ê_r + cos α ê_t
    th = np.mod(np.asarray(carrier_angle, dtype=float), 2 * np.pi)
    c, s = _cos32(th).astype(float), _sin32(th).astype(float)
    # Σ_j F_j e^{i(θ + 2πj/N)} lead = (c + i s)(Σ_j F_j e^{2πij/N}) lead
    wj = np.exp(2j * np.pi * np.arange(N) / N) * lead
    fc = wj.real @ mesh_force
    fs = wj.imag @ mesh_force
    return (c * fc - s * fs) + 1j * (c * fs + s * fc)


#: Names under which a result may hold the main bearing reaction on the housing (x, y) [N].
MAIN_BEARING_NAMES = ("main_bearing_force", "main_bearing")


def housing_loads(res, r: int, kin, geometry, max_order: int = 3) -> HousingLoads:
    """The housing's force inputs of run r of a solver result.

    * ``pin_load_moments`` present (the pin-resolved contact solver): used as they are, with
      the result's main bearing reaction (``main_bearing_force`` or ``main_bearing``).
    * otherwise (a paper-linear result, or a contact result without per-pin moments): the
      rigid-pattern approximation from the disc moments ``cycloid_moment`` and the orbit
      angles (:func:`pin_moments_from_disc_moment`); the main bearing reaction is the
      result's own if it has one, else the carrier assembly's force balance (module
      docstring).
    """
    te = np.asarray(res.transmission_error[r, 0], dtype=float)
    carrier = _rigid_angle(kin.output_speed, np.asarray(res.t, dtype=float)) + te
    mesh = np.asarray(res.mesh_force[r], dtype=float)
    bearing = next((getattr(res, n) for n in MAIN_BEARING_NAMES
                    if getattr(res, n, None) is not None), None)
    moments = getattr(res, "pin_load_moments", None)
    if moments is not None:
        moments = np.asarray(moments[r], dtype=float)
        if moments.shape[1] < max_order + 1:
            raise ParameterError("sensors.pin_window", f"needs pin-force moments up to order "
                                 f"{max_order}; the result holds {moments.shape[1] - 1}",
                                 "shorten pin_window or let the solver keep more orders")
        if bearing is None:
            raise ParameterError("res.main_bearing_force", "missing from a result that has "
                                 "pin_load_moments", "request it from the contact solver")
        return HousingLoads(carrier, mesh, moments[:, :max_order + 1],
                            np.asarray(bearing[r], dtype=float))
    names = res.dof_names
    nd = geometry.n_discs
    psi = np.stack([np.asarray(res.angle[r, names.index(f"disc{k + 1}_revolution")], float)
                    for k in range(nd)])
    beta = eccentric_angles(kin, geometry, res.t, te, psi)
    M = np.asarray(res.cycloid_moment[r], dtype=float)
    moments = np.empty((nd, max_order + 1, 2, M.shape[-1]))
    fb = _sun_force_on_planets(geometry, carrier, mesh)
    balance = np.stack([fb.real, fb.imag])
    for k in range(nd):                                # one table look-up for both
        _, R = _rigid_pattern(geometry, M[k], beta[k], max_order, out=moments[k])
        balance -= R
    if bearing is not None:
        balance = np.asarray(bearing[r], dtype=float)
    return HousingLoads(carrier, mesh, moments, balance)


def housing_forces(loads: HousingLoads, setup, angles) -> list:
    """Force input u(t) [N] of the housing modes at each sensor angle (one run).

    ``u = Σ_k Σ_m w_m [C_km cos mα + S_km sin mα] + g_mb F_mb·ê(α)
    + Σ_j w_p(θ_H + 2πj/N - α) F_pj`` (module docstring).

    Parameters
    ----------
    loads : HousingLoads
    setup : rvfault.rig.sensors.SensorSetup
    angles : sequence of float
        Sensor angles α [rad].

    Returns
    -------
    list of ndarray (n,)

    Examples
    --------
    A single pin load of 1 kN at the sensor, nothing else: u = F Σ_m w_m.

    >>> from rvfault.rig.sensors import SensorSetup
    >>> n = 4
    >>> pm = np.zeros((1, 4, 2, n)); pm[0, :, 0] = 1000.0      # C_m = F cos(m·0)
    >>> loads = HousingLoads(np.zeros(n), np.zeros((3, n)), pm, np.zeros((2, n)))
    >>> round(float(housing_forces(loads, SensorSetup(), [0.0])[0][0]), 1)
    983.1
    """
    F = np.asarray(loads.mesh_force, dtype=float)
    N = F.shape[0]
    theta_h = np.mod(np.asarray(loads.carrier_angle, dtype=float), 2 * np.pi)
    c1, s1 = _cos32(theta_h), _sin32(theta_h)
    thN = np.mod(N * theta_h, 2 * np.pi)
    cN, sN = _cos32(thN), _sin32(thN)
    f_sum = F.sum(axis=0)
    f_cos = np.cos(2 * np.pi * np.arange(N) / N) @ F
    f_sin = np.sin(2 * np.pi * np.arange(N) / N) @ F
    pm = np.asarray(loads.pin_moments, dtype=float)
    w = setup.pin_window
    if pm.shape[1] < len(w):
        raise ParameterError("sensors.pin_window", f"has {len(w)} orders, the loads "
                             f"{pm.shape[1]}", "give as many pin-force moments as window orders")
    Fb = np.asarray(loads.main_bearing, dtype=float)
    # u(α) = Σ_q c_q(α) x_q(t): the signals x_q do not depend on the angle, so all sensors are
    # one matrix product. Σ_j F_j cos(θ + 2πj/N − α) = cos α (c₁ Σ F_j cos_j − s₁ Σ F_j sin_j)
    # + sin α (s₁ Σ F_j cos_j + c₁ Σ F_j sin_j); the discs' moments enter summed.
    orders = len(w)
    pm_sum = pm[:, :orders].sum(axis=0).reshape(2 * orders, -1)          # C_0, S_0, C_1, ...
    X = np.vstack([f_sum, f_sum * cN, f_sum * sN, c1 * f_cos - s1 * f_sin,
                   s1 * f_cos + c1 * f_sin, pm_sum, Fb[:2]])
    coef = np.zeros((len(angles), X.shape[0]))
    for row, a in enumerate(angles):
        coef[row, :5] = (1.0, setup.window_mN * math.cos(N * a), setup.window_mN
                         * math.sin(N * a), setup.window_m1 * math.cos(a),
                         setup.window_m1 * math.sin(a))
        for m, wm in enumerate(w):
            coef[row, 5 + 2 * m] = wm * math.cos(m * a)
            coef[row, 6 + 2 * m] = wm * math.sin(m * a)
        if setup.measuring_axis == "radial":
            ex, ey = math.cos(a), math.sin(a)
        else:
            ex, ey = -math.sin(a), math.cos(a)
        coef[row, -2:] = setup.bearing_gain * ex, setup.bearing_gain * ey
    return list(coef @ X)


# --------------------------------------------------------------------------- housing modes

@functools.lru_cache(maxsize=16)
def _modal_sos(setup, fs: float) -> tuple:
    import scipy.signal as sig

    out = []
    for f, zeta, mass in zip(setup.mode_hz, setup.mode_damping, setup.mode_mass):
        if f >= 0.5 * fs:
            continue                                        # above the grid's Nyquist rate
        w = 2 * fs * math.tan(math.pi * f / fs)              # pre-warped natural frequency
        poles = w * (-zeta + np.array([1j, -1j]) * math.sqrt(1 - zeta * zeta))
        z, p, k = sig.bilinear_zpk([0.0, 0.0], poles, 1.0 / mass, fs)
        out.append(sig.zpk2sos(z, p, k))
    return tuple(out)


def modal_accelerance(setup, fs: float, f) -> np.ndarray:
    """Complex accelerance [m/s² per N] of the discretised housing modes at frequencies f [Hz].

    The sum over the modes below the grid's Nyquist rate of the bilinear-transformed
    ``(1/m_i) s² / (s² + 2ζ_i ω_i s + ω_i²)`` on a grid of rate ``fs``; the modes are the
    ``mode_hz``, ``mode_damping`` and ``mode_mass`` of ``setup`` (a
    :class:`rvfault.rig.sensors.SensorSetup`).

    Examples
    --------
    >>> from rvfault.rig.sensors import SensorSetup
    >>> s = SensorSetup(mode_hz=(2000.0,), mode_damping=(0.02,), mode_mass=(5.0,))
    >>> round(abs(complex(modal_accelerance(s, 20000.0, [2000.0])[0])), 6)   # 1 / (2 ζ m)
    5.0
    """
    import scipy.signal as sig

    f = np.atleast_1d(np.asarray(f, dtype=float))
    h = np.zeros(f.shape, dtype=complex)
    for sos in _modal_sos(setup, fs):
        h += sig.sosfreqz(sos, worN=f, fs=fs)[1]
    return h


def housing_acceleration(u, setup, fs: float) -> np.ndarray:
    """Housing acceleration [m/s²] of the force input u [N] on a grid of rate fs [Hz].

    The force's first value is subtracted first (the record starts from rest, with no step
    into the modes); the sum of the responses of ``setup``'s modes (as in
    :func:`modal_accelerance`) is returned.
    """
    import scipy.signal as sig

    u = np.asarray(u, dtype=float)
    u = u - u[..., :1]
    out = np.zeros(u.shape)
    for sos in _modal_sos(setup, fs):
        out += sig.sosfilt(sos, u, axis=-1)
    return out
