"""Mesh stiffness of a sun-planet pair with a root crack on one tooth (potential-energy method).

A tooth is a non-uniform cantilever on the base circle; the tooth-pair compliance along the line
of action is the sum of its parts (the potential-energy method of Yang & Lin, extended to cracks
by Tian, Wu, Zuo & Parey): for a load F on the flank at radius r_c, at the load angle
``α₁ = α_c − β_c`` to the tooth's normal section (α_c the profile pressure angle there, β_c the
half tooth angle), with components ``F_b = F cos α₁`` (bending, shear) and ``F_a = F sin α₁``
(axial compression) and, for a section at height y on the tooth axis of area ``A_y`` and second
moment ``I_y`` (face width L),

* bending ``1/k_b = ∫ [cos α₁ (y_c − y) − sin α₁ h_c]² / (E I_y) dy``,
* shear ``1/k_s = ∫ 1.2 cos² α₁ / (G A_y) dy``,
* axial compression ``1/k_a = ∫ sin² α₁ / (E A_y) dy``,

each integrated from the start of the involute (``max(r_b, r_f)``) to the contact point
(``h_c`` the half thickness there), plus the elastic foundation of the tooth in the gear body
(the rotation of the root section, Ishikawa's base term
``24 h_x² cos² α₁ / (π E L S_f²)``, as in :mod:`rvfault.dynamics.stiffness.mesh`, h_x the height
where the load line crosses the tooth axis, S_f the root thickness) and, once per pair, the
Hertzian contact ``4 (1 − ν²) / (π E L)``. The pair stiffness is ``1 / Σ``. Integrals by the
trapezoidal rule over the involute (the thickness ``2 r sin β(r)``, ``β(r) = π/(2z) + inv α₀ −
inv α_r``).

A **root crack** of depth q (a fraction of the root thickness S_f, 0 < q < 1) starts at the
root on the loaded side and runs across the tooth; the material above the crack line is taken
as not carrying bending or axial stress (Wu, Zuo & Parey's straight-line limit of the cracked
section): where the half thickness ``h_y`` exceeds ``h_q = S_f (1/2 − q)``, the section is
``A_y = (h_y + h_q) L``, ``I_y = (h_y + h_q)³ L / 12``. The foundation and the Hertz terms are
unchanged. The crack only weakens the pair it belongs to; in the double-contact zones the
mesh stiffness is the sum of two pairs, so the mesh stiffness drops by the cracked pair's share
``k_c / (k_c + k_other)`` of its relative reduction.

Validation: the healthy pair stiffness is checked against the repository's Ishikawa model
(:func:`rvfault.dynamics.stiffness.mesh.ishikawa_pair_stiffness`, an independent tooth model);
the reduction's limits (none at q → 0, monotonic in q, largest in single contact with the load
near the tip) are tested. No published stiffness-reduction curve with reproducible gear data
could be consulted; the crack's effect is checked instead against a plane-stress finite-element
planet tooth with a root slit (:mod:`rvfault.dynamics.stiffness.tooth_fe`, tests in
``tests/dynamics/test_tooth_crack_fe.py``): in single contact the mesh-stiffness drop is
1.01-1.04 of the FE's at q = 0.5, 0.79-0.84 at q = 0.3, 0.66-0.71 at q = 0.2 and 0.45-0.49 at
q = 0.1 (shallow cracks are underestimated: the straight-line section has no crack-tip
compliance); a deep crack loaded near the tip is overestimated (compliance increase 1.54x the
FE's at q = 0.5). The sun tooth is not covered by the FE.

Characteristic frequencies: a cracked **planet** tooth meets the sun once per planet revolution
relative to the carrier, ``f_cr = z_p f_H`` (the same as a lobe, in its own mesh); a cracked
**sun** tooth meets the N planets in turn, ``N (f_in − f_H)``.

Examples
--------
>>> from rvfault.dynamics.parts.parameters import Geometry
>>> pos, drop = mesh_drop_table(Geometry(), "planet", 0.3, n=8)
>>> bool(drop.min() >= 0.0 and drop.max() < 0.5), round(float(pos[-1]), 3)
(True, 1.681)
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ...errors import ParameterError
from .mesh import DEDENDUM_COEFFICIENT, contact_ratio

__all__ = ["tooth_compliance", "pair_stiffness", "mesh_drop_table", "GEARS", "RAMP_CYCLES"]

#: Which gear carries the crack.
GEARS = ("sun", "planet")
#: Mesh cycles over which the drop ramps in and out at the ends of the cracked pair's contact.
RAMP_CYCLES = 0.1
_E, _NU = 2.06e11, 0.3


def _inv(a):
    return np.tan(a) - a


def tooth_compliance(u, z: int, geometry, rb: float, crack: float = 0.0, E: float = _E,
                     nu: float = _NU, n: int = 400) -> np.ndarray:
    """Compliance of one tooth [m/N] (bending, shear, axial, foundation) at roll distance u [m].

    ``u`` is the distance from the base-circle tangent point to the contact point along the
    line of action (contact radius ``√(r_b² + u²)``); ``crack`` the root crack depth q [-].
    """
    g = geometry
    m, alpha, ha, L = g.module, g.pressure_angle, g.addendum_coefficient, g.face_width
    if not (0.0 <= crack < 1.0):
        raise ParameterError("crack", f"must be a depth fraction in [0, 1), got {crack!r}",
                             "give q, e.g. 0.3")
    G = E / (2 * (1 + nu))
    r_pitch = 0.5 * m * z
    rf = r_pitch - DEDENDUM_COEFFICIENT * m
    half0 = math.pi / (2 * z) + float(_inv(alpha))

    def beta(r):
        return half0 - _inv(np.arccos(rb / np.maximum(r, rb)))

    rs = max(rb, rf)
    h_s = rs * math.sin(float(beta(rs)))                      # half root thickness
    y_s = rs * math.cos(float(beta(rs)))
    h_q = 2 * h_s * (0.5 - crack)                             # crack line's distance to the axis
    u = np.atleast_1d(np.asarray(u, dtype=float))
    out = np.empty(u.shape)
    for i, ui in enumerate(u):
        rc = math.sqrt(rb * rb + ui * ui)
        bc = float(beta(rc))
        a1 = math.acos(rb / rc) - bc
        yc, hc = rc * math.cos(bc), rc * math.sin(bc)
        r = np.linspace(rs, rc, n)
        b = beta(r)
        y, h = r * np.cos(b), r * np.sin(b)
        upper = np.minimum(h, h_q) if crack > 0 else h
        A = (h + upper) * L
        I = (h + upper) ** 3 * L / 12.0
        Mb = math.cos(a1) * (yc - y) - math.sin(a1) * hc
        f = Mb ** 2 / (E * I) + 1.2 * math.cos(a1) ** 2 / (G * A) + math.sin(a1) ** 2 / (E * A)
        body = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(y)))
        h_x = rb / math.cos(a1) - y_s                          # load line on the tooth axis
        found = 24 * h_x ** 2 * math.cos(a1) ** 2 / (math.pi * E * L * (2 * h_s) ** 2)
        out[i] = body + found
    return out


def pair_stiffness(geometry, s, gear: str = "planet", crack: float = 0.0, E: float = _E,
                   nu: float = _NU) -> np.ndarray:
    """Stiffness of one sun-planet tooth pair [N/m] at roll positions s [m] from the start of
    active contact (planet tip on the sun root), with a crack of depth q on the ``gear`` tooth.

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import Geometry
    >>> k = pair_stiffness(Geometry(), [0.002])
    >>> bool(1e8 < k[0] < 5e8)
    True
    """
    if gear not in GEARS:
        raise ParameterError("gear", f"{gear!r}", "use 'sun' or 'planet'")
    g = geometry
    m, alpha, ha = g.module, g.pressure_angle, g.addendum_coefficient
    r1, r2 = 0.5 * m * g.sun_teeth, 0.5 * m * g.planet_teeth
    rb1, rb2 = r1 * math.cos(alpha), r2 * math.cos(alpha)
    ra2 = r2 + ha * m
    line = (r1 + r2) * math.sin(alpha)
    u1 = line - math.sqrt(ra2 ** 2 - rb2 ** 2) + np.asarray(s, dtype=float)
    u2 = line - u1
    c1 = tooth_compliance(u1, g.sun_teeth, g, rb1, crack if gear == "sun" else 0.0, E, nu)
    c2 = tooth_compliance(u2, g.planet_teeth, g, rb2, crack if gear == "planet" else 0.0, E, nu)
    return 1.0 / (c1 + c2 + 4 * (1 - nu ** 2) / (math.pi * E * g.face_width))


@functools.lru_cache(maxsize=64)
def mesh_drop_table(geometry, gear: str, crack: float, n: int = 64) -> tuple:
    """Relative drop of the mesh stiffness while the cracked pair is in contact.

    Parameters
    ----------
    geometry : Geometry
    gear : {"sun", "planet"}
    crack : float
        Root crack depth q [-].
    n : int
        Table points.

    Returns
    -------
    position : ndarray (n,)
        Mesh cycles since the cracked pair entered contact, ``0 .. ε`` [-] (it enters at the
        start of a double-contact zone, mesh phase ``−(ε − 1)/2``).
    drop : ndarray (n,)
        ``1 − k_mesh,cracked / k_mesh`` [-]: the cracked pair's relative reduction times its
        share of the mesh stiffness (1 in single contact), ramped in and out over
        :data:`RAMP_CYCLES` at the ends.
    """
    eps = contact_ratio(geometry)
    pb = math.pi * geometry.module * math.cos(geometry.pressure_angle)
    pos = np.linspace(0.0, eps, n)
    s = pos * pb
    k_h = pair_stiffness(geometry, s, gear)
    k_c = pair_stiffness(geometry, s, gear, crack) if crack > 0 else k_h
    other = np.zeros_like(s)                                  # the pair before or after it
    early, late = pos < eps - 1.0, pos > 1.0
    other[early] = pair_stiffness(geometry, s[early] + pb, gear)
    other[late] = pair_stiffness(geometry, s[late] - pb, gear)
    drop = (k_h - k_c) / (k_h + other)
    # the load moves onto (and off) a pair over a finite roll angle (tooth deflection, tip
    # relief), as the model's smooth mesh-stiffness wave has it: a raised-cosine ramp over
    # RAMP_CYCLES at each end instead of a step
    ramp = np.clip(np.minimum(pos, eps - pos) / RAMP_CYCLES, 0.0, 1.0)
    drop = drop * 0.5 * (1.0 - np.cos(np.pi * ramp))
    for a in (pos, drop):
        a.setflags(write=False)
    return pos, drop
