"""Time-varying mesh stiffness of the involute sun-planet pair.

The paper (Sec. "time-varying meshing stiffness") computes the single- and double-tooth
stiffness "based on the Ishikawa formula" and keeps the first term of a Fourier series,
``k_sp(t) = k_m + k_1 cos(ω_sp t + φ)``. This module supplies each step:

1. :func:`contact_ratio` — transverse contact ratio ε of the standard external pair.
2. :func:`ishikawa_pair_stiffness` — stiffness of one tooth pair along the path of contact.
3. :func:`single_double_stiffness` — mean single-pair and double-pair stiffness.
4. :func:`mesh_stiffness_harmonics` — cosine amplitudes k_n of the rectangular
   single/double wave, scaled to a given mean (the paper's 1.46e8 N/m by default).
5. :func:`mesh_stiffness` — ``k(t)`` on a time grid.

Ishikawa's tooth model
----------------------
Source: J. Ishikawa (1951), as summarised in "Improved Ishikawa deformation formula" (zhygear,
https://www.zhygear.com/?p=30079): the tooth is a cantilever made of a **rectangle** (height
``h_r``, width ``S_f``) on the root and a **trapezoid** on top whose flanks, extended, meet at
height ``h_i``; the deflection along the line of action is
``δ = δ_Br + δ_Bt + δ_s + δ_G`` per tooth (bending of the rectangle, bending of the trapezoid,
shear, inclination of the tooth base) plus an approximate Hertzian term ``δ_pv`` per pair.
The closed forms below were re-derived here by integrating Euler-Bernoulli beam theory over
that profile (load ``F`` at angle ω_x to the normal of the tooth axis, crossing the axis at
height ``h_x``, face width ``b``; ``I = b s³/12``):

* ``δ_Br = 12 F cos²ω_x / (E b S_f³) · [h_x h_r (h_x - h_r) + h_r³/3]``
  (``∫₀^{h_r} (h_x - y)² dy`` at constant width);
* ``δ_Bt = 6 F cos²ω_x (h_i - h_r)³ / (E b S_f³) · [q (4 - q) - 3 - 2 ln q]``,
  ``q = (h_i - h_x)/(h_i - h_r)`` (width ``s = S_f (h_i - y)/(h_i - h_r)``);
* ``δ_s = 2(1+ν) F cos²ω_x / (E b S_f) · [h_r + (h_i - h_r) ln(1/q)]``
  (``F cos ω_x ∫ dy/(G b s)``, shear coefficient 1 as in Ishikawa's form);
* ``δ_G = 24 F h_x² cos²ω_x / (π E b S_f²)`` (rotation of the root section on an elastic
  foundation);
* ``δ_pv = 4 F (1 - ν²) / (π E b)`` per pair (Ishikawa's load-independent Hertz term).

All terms are proportional to F, so the pair stiffness ``F / (δ_sun + δ_planet + δ_pv)`` is
load-independent.

Geometry of the rectangle and trapezoid (choices, the source gives the model, not the fit):
the dedendum is the standard ``1.25 m``; below the base circle the flank is radial. The
trapezoid joins the chordal tooth thickness at the start of the involute, ``r_s = max(r_b,
r_f)``, to the chordal thickness at the tip circle; the rectangle, of the same width
``S_f``, fills the radial-flank zone between the root circle and ``r_s`` (height 0 when the
involute reaches the root, as for the 63-tooth planet). Heights are measured along the tooth
axis from the chord at the root. The load line is tangent to the base circle, so it crosses the
tooth axis at radius ``r_b / cos ω_x``; ``ω_x = α_x - β_x`` with α_x the profile pressure angle
at the contact radius and β_x the half tooth angle there.

Rectangular wave and its Fourier series
---------------------------------------
With contact ratio 1 <= ε < 2, two pairs are in contact for a fraction ``D = ε - 1`` of a mesh
period and one pair for the rest. Phase convention: the **double-contact zone is centred at
mesh phase τ = 0**, so with ``τ = frac(f t + phase)``::

    k(τ) = k_d  for |τ| < D/2 (mod 1),   k_s otherwise.

Being even, it has only cosine terms, ``k(τ) = k_m + Σ k_n cos(2π n τ)``, with

    k_m = k_s + D (k_d - k_s),
    k_n = 2 ∫_{-1/2}^{1/2} k(τ) cos(2π n τ) dτ = 2 (k_d - k_s) ∫_{-D/2}^{D/2} cos(2π n τ) dτ
        = 2 (k_d - k_s) sin(π n D) / (π n).

Keeping only the ratio ``r = k_d / k_s`` from Ishikawa and scaling the wave to a prescribed mean
``k_m`` gives ``k_n = k_m · 2 (r - 1) sin(π n D) / (π n (1 + D (r - 1)))``.

Examples
--------
>>> from rvfault.dynamics.parts.parameters import Geometry
>>> g = Geometry()
>>> round(contact_ratio(g), 4)
1.6807
>>> k1, = mesh_stiffness_harmonics(g, 1.46e8)
>>> round(k1 / 1.46e8, 4)
0.2027
"""

from __future__ import annotations

import math

import numpy as np

from ..._checks import positive
from ...errors import ParameterError
from ...units import n_per_mm_to_n_per_m
from ..parts.parameters import PAPER_STIFFNESS_TABLE, Geometry

__all__ = [
    "DEDENDUM_COEFFICIENT",
    "contact_ratio",
    "ishikawa_pair_stiffness",
    "single_double_stiffness",
    "square_wave_harmonics",
    "mesh_stiffness_harmonics",
    "mesh_stiffness",
]

#: Standard dedendum coefficient h_f* (dedendum = 1.25 m, ISO 53 basic rack) [-].
DEDENDUM_COEFFICIENT = 1.25

#: The paper's mean mesh stiffness [N/m] (its table prints 1.46e5 N/mm).
PAPER_MESH_MEAN = n_per_mm_to_n_per_m(PAPER_STIFFNESS_TABLE["mesh_n_per_mm"])


def _check_positive(name: str, value, fix: str) -> float:
    return float(positive(name, value, fix=fix))


def _check_material(E, nu) -> tuple:
    E = _check_positive("E", E, "give Young's modulus in Pa, e.g. 2.06e11 for steel")
    if not (isinstance(nu, (int, float)) and math.isfinite(nu) and 0.0 <= nu < 0.5):
        raise ParameterError("nu", f"Poisson's ratio must lie in [0, 0.5), got {nu!r}",
                             "give e.g. 0.3 for steel")
    return E, float(nu)


def _trapezoid(y, x) -> float:
    """Trapezoidal rule (numpy >= 1.24 compatible)."""
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def _inv(angle):
    """Involute function tan α - α."""
    return np.tan(angle) - angle


def _pair_radii(g: Geometry) -> dict:
    """Pitch, base and tip radii of sun (1) and planet (2) and the centre distance [m]."""
    m, alpha, ha = g.module, g.pressure_angle, g.addendum_coefficient
    r1, r2 = 0.5 * m * g.sun_teeth, 0.5 * m * g.planet_teeth
    return {
        "rb1": r1 * math.cos(alpha), "rb2": r2 * math.cos(alpha),
        "ra1": r1 + ha * m, "ra2": r2 + ha * m,
        "a": r1 + r2, "pb": math.pi * m * math.cos(alpha),
    }


def contact_ratio(geometry: Geometry) -> float:
    """Transverse contact ratio ε of the external sun-planet pair [-].

    Standard spur gears without profile shift at the standard centre distance
    ``a = m (z1 + z2) / 2``; tip radius ``r_a = m z / 2 + h_a* m``, base radius
    ``r_b = m z cos α / 2``, base pitch ``p_b = π m cos α``::

        ε = (√(r_a1² - r_b1²) + √(r_a2² - r_b2²) - a sin α) / p_b

    Parameters
    ----------
    geometry : Geometry

    Returns
    -------
    float
        Contact ratio [-].

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> round(contact_ratio(Geometry(sun_teeth=20, planet_teeth=40, module=1e-3)), 4)
    1.6352
    """
    r = _pair_radii(geometry)
    path = (math.sqrt(r["ra1"] ** 2 - r["rb1"] ** 2) + math.sqrt(r["ra2"] ** 2 - r["rb2"] ** 2)
            - r["a"] * math.sin(geometry.pressure_angle))
    return path / r["pb"]


def _check_contact_ratio(eps: float) -> None:
    if eps < 1.0:
        raise ParameterError("geometry", f"contact ratio {eps:.4f} < 1: the mesh loses contact",
                             "increase the addendum coefficient or the tooth numbers")
    if eps >= 2.0:
        raise ParameterError("geometry",
                             f"contact ratio {eps:.4f} >= 2: the single/double-contact model "
                             "does not apply (two or three pairs in contact)",
                             "use a standard addendum (h_a* = 1) or a model for ε >= 2")


def _tooth_compliance(u, z, module, alpha, ha, rb, E, nu, b):
    """Ishikawa compliance δ/F of one tooth [m/N] for contact at roll distance ``u`` [m].

    ``u`` is the distance from the base-circle tangent point to the contact point along the
    line of action, so the contact radius is ``√(r_b² + u²)``.
    """
    r_pitch = 0.5 * module * z
    rf = r_pitch - DEDENDUM_COEFFICIENT * module
    ra = r_pitch + ha * module
    half_pitch_angle = math.pi / (2 * z) + _inv(alpha)          # β(r) = this - inv α_r

    def half_angle(r):
        r = np.maximum(r, rb)                                    # radial flank below r_b
        return half_pitch_angle - _inv(np.arccos(rb / r))

    rs = max(rb, rf)                                             # start of the involute
    beta_s, beta_a = half_angle(rs), half_angle(ra)
    if beta_a <= 0:
        raise ParameterError("geometry.addendum_coefficient", "the teeth are pointed (zero "
                             "thickness below the tip circle)", "reduce the addendum")
    y_ref = rf * math.cos(beta_s)                                # chord at the root
    s_f = 2 * rs * math.sin(beta_s)                              # rectangle / trapezoid base
    s_a = 2 * ra * math.sin(beta_a)                              # trapezoid top
    h_r = rs * math.cos(beta_s) - y_ref
    y_a = ra * math.cos(beta_a) - y_ref
    h_i = h_r + (y_a - h_r) * s_f / (s_f - s_a)                  # apex of the trapezoid

    rx = np.sqrt(rb ** 2 + np.asarray(u, float) ** 2)
    omega = np.arccos(rb / rx) - half_angle(rx)                  # load angle ω_x
    h_x = rb / np.cos(omega) - y_ref
    c2 = np.cos(omega) ** 2
    q = (h_i - h_x) / (h_i - h_r)
    if np.any(q <= 0) or np.any(h_x < h_r):
        raise ParameterError("geometry", "the load line crosses the tooth axis outside the "
                             "Ishikawa trapezoid", "check module, tooth numbers and addendum")
    bend_rect = 12 * c2 / (E * b * s_f ** 3) * (h_x * h_r * (h_x - h_r) + h_r ** 3 / 3)
    bend_trap = 6 * c2 * (h_i - h_r) ** 3 / (E * b * s_f ** 3) * (q * (4 - q) - 3 - 2 * np.log(q))
    shear = 2 * (1 + nu) * c2 / (E * b * s_f) * (h_r + (h_i - h_r) * np.log(1 / q))
    base = 24 * h_x ** 2 * c2 / (math.pi * E * b * s_f ** 2)
    return bend_rect + bend_trap + shear + base


def ishikawa_pair_stiffness(geometry: Geometry, E: float = 2.06e11, nu: float = 0.3,
                            n_points: int = 201) -> tuple:
    """Stiffness of one sun-planet tooth pair along the path of contact (Ishikawa) [N/m].

    The two teeth and the Hertzian term act in series:
    ``k = 1 / (δ_sun/F + δ_planet/F + 4(1 - ν²)/(π E b))`` (see the module docstring for the
    tooth model and its source).

    Parameters
    ----------
    geometry : Geometry
        Uses the tooth numbers, module, pressure angle, addendum coefficient and face width.
    E : float
        Young's modulus of both gears [Pa].
    nu : float
        Poisson's ratio [-].
    n_points : int
        Number of roll positions, >= 2.

    Returns
    -------
    roll_positions : numpy.ndarray
        Distance along the line of action from the start of active contact (planet tip on the
        sun root) to its end (sun tip), ``0 .. ε p_b`` [m].
    k_pair : numpy.ndarray
        Single-pair stiffness at each position [N/m].

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> s, k = ishikawa_pair_stiffness(Geometry(), n_points=5)
    >>> [round(float(v) / 1e8, 3) for v in k]
    [1.182, 1.908, 2.338, 1.913, 1.082]
    """
    E, nu = _check_material(E, nu)
    if isinstance(n_points, bool) or not isinstance(n_points, int) or n_points < 2:
        raise ParameterError("n_points", f"must be an integer >= 2, got {n_points!r}",
                             "give e.g. 201 roll positions")
    g = geometry
    eps = contact_ratio(g)
    _check_contact_ratio(eps)
    r = _pair_radii(g)
    line = r["a"] * math.sin(g.pressure_angle)                  # T1T2, tangent points
    u1_start = line - math.sqrt(r["ra2"] ** 2 - r["rb2"] ** 2)   # contact on the sun [m]
    if u1_start <= 0:
        raise ParameterError("geometry", "involute interference: the planet tip contacts the "
                             "sun below its base circle",
                             "use more sun teeth or a smaller addendum")
    s = np.linspace(0.0, eps * r["pb"], n_points)
    return s, _pair_stiffness_at(g, s, E, nu)


def _pair_stiffness_at(g: Geometry, s, E: float, nu: float):
    """Pair stiffness [N/m] at roll positions ``s`` [m] from the start of active contact."""
    r = _pair_radii(g)
    line = r["a"] * math.sin(g.pressure_angle)                  # T1T2, tangent points
    u1 = line - math.sqrt(r["ra2"] ** 2 - r["rb2"] ** 2) + np.asarray(s, float)
    u2 = line - u1
    common = (g.module, g.pressure_angle, g.addendum_coefficient)
    c_sun = _tooth_compliance(u1, g.sun_teeth, *common, r["rb1"], E, nu, g.face_width)
    c_planet = _tooth_compliance(u2, g.planet_teeth, *common, r["rb2"], E, nu, g.face_width)
    c_hertz = 4 * (1 - nu ** 2) / (math.pi * E * g.face_width)
    return 1.0 / (c_sun + c_planet + c_hertz)


def single_double_stiffness(geometry: Geometry, E: float = 2.06e11, nu: float = 0.3,
                            n_points: int = 401) -> tuple:
    """Mean single-pair and mean double-pair mesh stiffness (Ishikawa) [N/m].

    In one mesh period (roll positions ``s`` in ``[0, p_b)``) two pairs, at ``s`` and
    ``s + p_b``, share the load for ``s < (ε - 1) p_b``; one pair carries it for the rest. The
    double value is the mean of ``k(s) + k(s + p_b)`` over the first zone, the single value the
    mean of ``k(s)`` over the second (trapezoidal rule).

    Returns
    -------
    k_single, k_double : float
        [N/m]

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> ks, kd = single_double_stiffness(Geometry())
    >>> round(ks / 1e8, 3), round(kd / 1e8, 3), round(kd / ks, 4)
    (2.314, 3.49, 1.5081)
    """
    E, nu = _check_material(E, nu)
    eps = contact_ratio(geometry)
    _check_contact_ratio(eps)
    pb = _pair_radii(geometry)["pb"]
    # Integrate each zone on its own grid so that no zone boundary falls between grid points.
    d = (eps - 1.0) * pb
    ishikawa_pair_stiffness(geometry, E, nu, 2)                 # validates the geometry

    def k_at(positions):
        return _pair_stiffness_at(geometry, positions, E, nu)

    s_double = np.linspace(0.0, d, n_points)
    s_single = np.linspace(d, pb, n_points)
    k_double = _trapezoid(k_at(s_double) + k_at(s_double + pb), s_double) / d
    k_single = _trapezoid(k_at(s_single), s_single) / (pb - d)
    return float(k_single), float(k_double)


def square_wave_harmonics(mesh_mean: float, double_to_single: float, double_fraction: float,
                          n_harmonics: int = 1) -> tuple:
    """Cosine amplitudes of the rectangular single/double stiffness wave [N/m].

    The wave is ``k_d`` for ``|τ| < D/2`` (mod 1) and ``k_s`` elsewhere (double contact centred
    at mesh phase 0), scaled so that its mean is ``mesh_mean``:
    ``k_n = mesh_mean · 2 (r - 1) sin(π n D) / (π n (1 + D (r - 1)))``.

    Parameters
    ----------
    mesh_mean : float
        Mean stiffness k_m [N/m], > 0.
    double_to_single : float
        Ratio r = k_d / k_s [-], > 0.
    double_fraction : float
        Fraction D = ε - 1 of a period in double contact, 0 <= D <= 1 [-].
    n_harmonics : int
        Number of harmonics, >= 0.

    Returns
    -------
    tuple of float
        ``(k_1, ..., k_N)`` [N/m].

    Examples
    --------
    >>> [round(k, 6) for k in square_wave_harmonics(1.0, 2.0, 0.5, 3)]
    [0.424413, 0.0, -0.141471]
    """
    mesh_mean = _check_positive("mesh_mean", mesh_mean, "give the mean mesh stiffness in N/m")
    r = _check_positive("double_to_single", double_to_single,
                        "give the ratio of double- to single-pair stiffness")
    if not (isinstance(double_fraction, (int, float)) and 0.0 <= double_fraction <= 1.0):
        raise ParameterError("double_fraction", f"must lie in [0, 1], got {double_fraction!r}",
                             "give ε - 1 for a contact ratio 1 <= ε <= 2")
    if isinstance(n_harmonics, bool) or not isinstance(n_harmonics, int) or n_harmonics < 0:
        raise ParameterError("n_harmonics", f"must be an integer >= 0, got {n_harmonics!r}",
                             "give 0 for a constant stiffness, 1 for the paper's model")
    D = float(double_fraction)
    scale = mesh_mean * 2.0 * (r - 1.0) / (math.pi * (1.0 + D * (r - 1.0)))
    return tuple(scale * math.sin(math.pi * n * D) / n for n in range(1, n_harmonics + 1))


def mesh_stiffness_harmonics(geometry: Geometry, mesh_mean: float = PAPER_MESH_MEAN,
                             n_harmonics: int = 1, E: float = 2.06e11,
                             nu: float = 0.3) -> tuple:
    """Fourier cosine amplitudes k_n of the sun-planet mesh stiffness [N/m].

    Duty cycle ``D = ε - 1`` from :func:`contact_ratio`, level ratio ``k_d / k_s`` from
    :func:`single_double_stiffness`, mean ``mesh_mean`` (the paper's 1.46e8 N/m by default).
    Phase convention: double contact centred at mesh phase 0 (see the module docstring), so
    ``k_n`` has the sign of ``sin(π n (ε - 1))``; ``k_1 > 0`` for every 1 < ε < 2.

    Parameters
    ----------
    geometry : Geometry
    mesh_mean : float
        Mean mesh stiffness [N/m], > 0.
    n_harmonics : int
        Number of harmonics, >= 0.
    E, nu : float
        Material of both gears [Pa], [-].

    Returns
    -------
    tuple of float
        ``(k_1, ..., k_N)`` [N/m].

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> [round(k / 1e6, 3) for k in mesh_stiffness_harmonics(Geometry(), 1.46e8, 3)]
    [29.588, -15.907, 1.54]
    """
    mesh_mean = _check_positive("mesh_mean", mesh_mean, "give the mean mesh stiffness in N/m")
    eps = contact_ratio(geometry)
    _check_contact_ratio(eps)
    k_single, k_double = single_double_stiffness(geometry, E, nu)
    return square_wave_harmonics(mesh_mean, k_double / k_single, eps - 1.0, n_harmonics)


def mesh_stiffness(t, mesh_hz: float, mesh_mean: float, harmonics=(), phase: float = 0.0):
    """Mesh stiffness ``k(t) = k_m + Σ k_n cos(2π n (f t + phase))`` [N/m].

    Parameters
    ----------
    t : array_like
        Times [s].
    mesh_hz : float
        Mesh frequency f [Hz], >= 0 (e.g. ``kinematics(...).sun_planet_mesh_hz``).
    mesh_mean : float
        Mean stiffness k_m [N/m], > 0.
    harmonics : sequence of float
        Cosine amplitudes ``(k_1, ..., k_N)`` [N/m].
    phase : float
        Mesh phase offset as a fraction of a mesh period [-]
        (see :func:`rvfault.dynamics.parts.kinematics.planet_mesh_phases`).

    Returns
    -------
    numpy.ndarray
        k(t) with the shape of ``t`` [N/m].

    Examples
    --------
    >>> mesh_stiffness([0.0, 0.25, 0.5], 1.0, 1.0e8, (2.0e7,)).round(3)
    array([1.2e+08, 1.0e+08, 8.0e+07])
    """
    mesh_mean = _check_positive("mesh_mean", mesh_mean, "give the mean mesh stiffness in N/m")
    if not (isinstance(mesh_hz, (int, float)) and math.isfinite(mesh_hz) and mesh_hz >= 0):
        raise ParameterError("mesh_hz", f"must be finite and >= 0, got {mesh_hz!r}",
                             "give the mesh frequency in Hz")
    if not (isinstance(phase, (int, float)) and math.isfinite(phase)):
        raise ParameterError("phase", f"must be a finite fraction of a period, got {phase!r}",
                             "give e.g. a value of planet_mesh_phases(geometry)")
    amplitudes = np.asarray(harmonics, dtype=float).reshape(-1)
    if not np.all(np.isfinite(amplitudes)):
        raise ParameterError("harmonics", "non-finite amplitude", "give finite values in N/m")
    if np.sum(np.abs(amplitudes)) >= mesh_mean:
        raise ParameterError("harmonics", "sum(|k_n|) >= mesh_mean, so k(t) can turn negative",
                             "use fewer harmonics or smaller amplitudes")
    t = np.asarray(t, dtype=float)
    cycles = mesh_hz * t + phase
    k = np.full(t.shape, mesh_mean)
    for n, kn in enumerate(amplitudes, start=1):
        k = k + kn * np.cos(2.0 * np.pi * n * cycles)
    return k
