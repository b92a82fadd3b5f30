"""Equivalent torsional stiffness of one cycloid disc against the pins, k_cp = Σ k_ni l_i².

The paper replaces the many simultaneous cycloid-pin contacts by one torsional spring,
``k_cp = Σ_{i=1}^{n} k_ni · l_i²`` (k_ni: contact stiffness of pair i, l_i: its force arm about
the disc centre). This module evaluates that sum from the geometry as an independent
estimate; the design default stays the paper's value (``reducer_example().stiffness
.cycloid_pin``, 2.8268e5 read as N·m/rad per disc, choice (a) of
:mod:`rvfault.dynamics.parts.parameters`).

Derivation (standard cycloid-drive theory, re-derived here)
-----------------------------------------------------------
Pin-gear centre O_p, disc centre O_c at distance e along the eccentric direction; pin circle
R_p, z_p pins, z_g = z_p - 1 lobes, shortening coefficient ``K1 = e z_p / R_p``. The disc's
pitch circle (radius ``r_c' = e z_g``) rolls inside the pin gear's (``e z_p = K1 R_p``); they
touch at the pitch point P on the line O_p O_c beyond O_c. Let φ_i be the angle at O_p from
O_pP to pin i.

* **Force arm.** Without friction the contact force of pin i acts along the common normal,
  which passes through the pin centre and P. The distance from O_p to that line is
  ``K1 R_p sin φ_i / S_i`` with ``S_i = √(1 + K1² - 2 K1 cos φ_i)`` (twice the area of the
  triangle O_p-pin-P over its side ``R_p S_i``); O_c lies on O_pP at ``e z_g / (e z_p)`` of
  P's distance, so ``l_i = e z_g sin φ_i / S_i``. It vanishes at φ = 0 and π and peaks at
  ``cos φ = K1`` with ``l = e z_g``. Pins with ``0 < φ_i < π`` (positive arm) carry the load.
* **Profile curvature.** In the disc frame the pin centre traces
  ``q(φ) = R_p e^{-iφ/z_g} - e e^{-iφ z_p/z_g}`` (the theoretical profile); the signed
  curvature ``Im(q̄' q'')/|q'|³`` gives the radius
  ``ρ_0 = R_p S³ / (1 + z_p K1² - K1 (1 + z_p) cos φ)`` (> 0 convex, < 0 concave). The real
  profile is offset inwards by the pin radius: ``ρ = ρ_0 - r_rp``. The tests check ρ_0 against
  a finite-difference curvature of q.
* **Load distribution.** With equal contact stiffness and no clearance the contact deflection
  of pin i is proportional to its arm (rigid disc rotation), hence ``F_i = F_max l_i / (e z_g)``;
  the moment balance ``Σ F_i l_i = M`` gives ``F_max = M e z_g / Σ l_i²``.
* **Contact stiffness.** Hertz line contact of the convex pin (radius r_rp) on the profile
  (signed radius ρ), length L = disc width, ``1/R = 1/r_rp + 1/ρ``,
  ``1/E* = 2(1 - ν²)/E``; half-width ``b = √(4 F R / (π L E*))`` (Hertz, e.g.
  https://e6.ijs.si/medusa/wiki/index.php?title=Hertzian_contact). The approach of the two
  bodies (Johnson, *Contact Mechanics*, 1985, pp. 99-104, as quoted in
  https://huggingface.co/datasets/nvidia/Nemotron-CC-Math-v1) is
  ``δ = (F / (π L E*)) (ln(4 r_rp / b) + ln(4 |ρ| / b) - 1)``. Differentiating, with
  ``db/dF = b/(2F)``, gives the **tangent** (linearised, load-dependent) stiffness used here::

      k_n = dF/dδ = π L E* / (ln(4 r_rp / b) + ln(4 |ρ| / b) - 2),

  which grows with load (Hertz contacts stiffen). Using |ρ| for the disc body in the
  logarithm is an approximation: the formula is for two convex cylinders.

Comparison with the paper
-------------------------
>>> from rvfault.dynamics.parts.parameters import Geometry, reducer_example
>>> est = cycloid_pin_stiffness(Geometry(), moment=600.0)
>>> paper = reducer_example().stiffness.cycloid_pin
>>> round(est.k_cp / 1e7, 3), round(est.k_cp / paper, 1)
(1.798, 63.6)

The contact-only estimate is about 64 times the paper's 2.8268e5 N·m/rad: the paper's value
cannot be the Hertz contact stiffness of these pins alone under this reading; it is closer to
a whole-reducer rigidity (see :mod:`rvfault.dynamics.parts.parameters`, choice (a)), which adds pin
bending, crank bearings and shaft torsion in series.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ..parts.parameters import Geometry

__all__ = ["CycloidStiffness", "force_arms", "profile_curvature_radius",
           "line_contact_stiffness", "cycloid_pin_stiffness"]


@dataclass(frozen=True, eq=False)
class CycloidStiffness:
    """Equivalent torsional stiffness of one disc and the per-pin quantities behind it.

    Attributes
    ----------
    k_cp : float
        Equivalent torsional stiffness Σ k_ni l_i² of one disc [N·m/rad].
    pins : numpy.ndarray
        Indices i of the loaded pins (pin i at angle 2π i / z_p from the pin-gear x axis) [-].
    angles : numpy.ndarray
        Angle φ_i of each loaded pin from the eccentric direction [rad].
    arms : numpy.ndarray
        Force arms l_i about the disc centre [m].
    forces : numpy.ndarray
        Contact forces F_i [N], with Σ F_i l_i = moment.
    radii : numpy.ndarray
        Signed radius of curvature ρ_i of the real disc profile at each contact [m]
        (> 0 convex, < 0 concave).
    stiffnesses : numpy.ndarray
        Tangent contact stiffness k_ni of each pair [N/m].
    moment : float
        Disc moment M the forces balance [N·m].
    """

    k_cp: float
    pins: np.ndarray
    angles: np.ndarray
    arms: np.ndarray
    forces: np.ndarray
    radii: np.ndarray
    stiffnesses: np.ndarray
    moment: float


def _readonly(a):
    a = np.array(a, dtype=float if np.asarray(a).dtype.kind == "f" else None)
    a.setflags(write=False)
    return a


def force_arms(geometry: Geometry, phi):
    """Force arm ``l = e z_g sin φ / √(1 + K1² - 2 K1 cos φ)`` about the disc centre [m].

    Parameters
    ----------
    geometry : Geometry
    phi : array_like
        Pin angle from the eccentric direction [rad].

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> g = Geometry()
    >>> float(force_arms(g, math.acos(g.shortening_coefficient))) == g.eccentricity * g.cycloid_teeth
    True
    """
    g = geometry
    k1 = g.shortening_coefficient
    phi = np.asarray(phi, dtype=float)
    return g.eccentricity * g.cycloid_teeth * np.sin(phi) / np.sqrt(1 + k1 ** 2 - 2 * k1 * np.cos(phi))


def profile_curvature_radius(geometry: Geometry, phi, theoretical: bool = False):
    """Signed radius of curvature of the disc profile at the contact with a pin at φ [m].

    ``ρ_0 = R_p S³ / (1 + z_p K1² - K1 (1 + z_p) cos φ)`` for the theoretical profile (pin-centre
    locus), ``ρ = ρ_0 - r_rp`` for the real one; > 0 convex, < 0 concave.

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> round(float(profile_curvature_radius(Geometry(), math.pi)) * 1e3, 4)   # lobe tip, mm
    4.0361
    """
    g = geometry
    k1, zp = g.shortening_coefficient, g.n_pins
    phi = np.asarray(phi, dtype=float)
    s = np.sqrt(1 + k1 ** 2 - 2 * k1 * np.cos(phi))
    with np.errstate(divide="ignore"):
        rho0 = g.pin_circle_radius * s ** 3 / (1 + zp * k1 ** 2 - k1 * (1 + zp) * np.cos(phi))
    return rho0 if theoretical else rho0 - g.pin_radius


def line_contact_stiffness(force, pin_radius: float, profile_radius, length: float,
                           E: float = 2.06e11, nu: float = 0.3):
    """Tangent stiffness dF/dδ of a Hertz line contact pin/profile [N/m].

    ``k = π L E* / (ln(4 r_rp / b) + ln(4 |ρ| / b) - 2)``, ``b = √(4 F R / (π L E*))``,
    ``1/R = 1/r_rp + 1/ρ``, ``1/E* = 2 (1 - ν²) / E`` (see the module docstring).

    Parameters
    ----------
    force : array_like
        Contact force F [N], > 0.
    pin_radius : float
        Pin radius r_rp [m].
    profile_radius : array_like
        Signed radius ρ of the disc profile [m] (> 0 convex, < 0 concave with |ρ| > r_rp).
    length : float
        Contact length L [m].
    E, nu : float
        Material of pin and disc [Pa], [-].

    Examples
    --------
    >>> k_low = line_contact_stiffness(100.0, 5e-3, 20e-3, 15e-3)
    >>> k_high = line_contact_stiffness(1000.0, 5e-3, 20e-3, 15e-3)
    >>> bool(k_high > k_low)
    True
    """
    force = np.asarray(force, dtype=float)
    rho = np.asarray(profile_radius, dtype=float)
    if np.any(~np.isfinite(force)) or np.any(force <= 0):
        raise ParameterError("force", "contact forces must be finite and > 0",
                             "give the pin load in N")
    curvature = 1.0 / pin_radius + 1.0 / rho
    if np.any(curvature <= 0):
        raise ParameterError("profile_radius", "a concave profile tighter than the pin cannot "
                             "touch it along a line", "check the cycloid geometry")
    e_star = E / (2.0 * (1.0 - nu ** 2))
    half_width = np.sqrt(4.0 * force / (curvature * math.pi * length * e_star))
    denominator = np.log(4 * pin_radius / half_width) + np.log(4 * np.abs(rho) / half_width) - 2
    if np.any(denominator <= 0):
        raise ParameterError("force", "the contact half-width is comparable to the radii; the "
                             "Hertz line-contact model does not apply",
                             "use a smaller moment or larger pins")
    return math.pi * length * e_star / denominator


def cycloid_pin_stiffness(geometry: Geometry, moment: float = 600.0, E: float = 2.06e11,
                          nu: float = 0.3, orbit_angle: float = 0.0) -> CycloidStiffness:
    """Equivalent torsional stiffness k_cp = Σ k_ni l_i² of one disc against the pins.

    Parameters
    ----------
    geometry : Geometry
        Uses n_pins z_p, cycloid_teeth z_g, eccentricity e, pin_circle_radius R_p,
        pin_radius r_rp and disc_width (contact length).
    moment : float
        Moment M carried by this disc [N·m], > 0. The paper's operating point gives
        ``i T_in / n_discs = 121 · 10.337 / 2 ≈ 625`` N·m.
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio [-] of pins and disc (steel by default).
    orbit_angle : float
        Angle of the eccentric direction from pin 0 [rad]; k_cp is periodic in it with
        period 2π / z_p.

    Returns
    -------
    CycloidStiffness

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> r = cycloid_pin_stiffness(Geometry(), moment=600.0)
    >>> len(r.pins), round(float(r.forces.max()), 1), round(float(np.sum(r.forces * r.arms)), 9)
    (19, 1024.0, 600.0)
    >>> round(r.k_cp / 1e7, 3)
    1.798
    """
    g = geometry
    if isinstance(moment, bool) or not isinstance(moment, (int, float)) or not (
            math.isfinite(moment) and moment > 0):
        raise ParameterError("moment", f"must be a finite moment > 0 N·m, got {moment!r}",
                             "give the moment carried by one disc, e.g. 600.0")
    if not (isinstance(E, (int, float)) and math.isfinite(E) and E > 0):
        raise ParameterError("E", f"must be > 0 Pa, got {E!r}", "give e.g. 2.06e11 for steel")
    if not (isinstance(nu, (int, float)) and 0.0 <= nu < 0.5):
        raise ParameterError("nu", f"must lie in [0, 0.5), got {nu!r}", "give e.g. 0.3")
    if not (isinstance(orbit_angle, (int, float)) and math.isfinite(orbit_angle)):
        raise ParameterError("orbit_angle", f"must be finite, got {orbit_angle!r}",
                             "give the eccentric direction in rad")
    # No undercut: wherever the theoretical profile is convex its radius must exceed the pin's.
    grid = np.linspace(0.0, math.pi, 2049)[1:-1]
    rho0 = profile_curvature_radius(g, grid, theoretical=True)
    convex = rho0 > 0
    if np.any(rho0[convex] <= g.pin_radius):
        raise ParameterError("geometry.pin_radius",
                             f"undercut cycloid profile: min convex radius "
                             f"{rho0[convex].min() * 1e3:.3f} mm <= pin radius "
                             f"{g.pin_radius * 1e3:.3f} mm",
                             "use smaller pins, a smaller eccentricity or a larger pin circle")
    index = np.arange(g.n_pins)
    phi = np.mod(2 * math.pi * index / g.n_pins - orbit_angle + math.pi, 2 * math.pi) - math.pi
    arms_all = force_arms(g, phi)
    # Loaded: positive arm, away from the zero-arm pins at φ = 0 and π (numerical zero there).
    loaded = arms_all > 1e-12 * g.eccentricity * g.cycloid_teeth
    pins, phi, arms = index[loaded], phi[loaded], arms_all[loaded]
    r_pitch = g.eccentricity * g.cycloid_teeth
    f_max = moment * r_pitch / np.sum(arms ** 2)
    forces = f_max * arms / r_pitch
    radii = profile_curvature_radius(g, phi)
    k_n = line_contact_stiffness(forces, g.pin_radius, radii, g.disc_width, E, nu)
    return CycloidStiffness(
        k_cp=float(np.sum(k_n * arms ** 2)),
        pins=_readonly(pins), angles=_readonly(phi), arms=_readonly(arms),
        forces=_readonly(forces), radii=_readonly(radii), stiffnesses=_readonly(k_n),
        moment=float(moment),
    )
