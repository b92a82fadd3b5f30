"""The torsional stiffness budget: which element holds how much of the output's compliance.

At a static state under the rated load (input held by the motor, as the catalogues measure
the rigidity), the contact model is linearised: the pins in contact by their tangent
stiffness, the meshes at their stiffness at that angle, every other element as it is. A unit
torque on the output then deforms every element by ``δ_e = a_e·dq`` and

    dθ_out = dqᵀ K_t dq = Σ_e k_e δ_e²,

so each element's share of the output compliance is its strain energy ``k_e δ_e² / dθ_out``
(the shares sum to one exactly; for elements in series, which carry the same force, the shares
are the compliance shares). Series parts of one element (the needle bearing, the crank support
and the carrier on a crank's path) split its share in proportion to their compliances. Shares
are averaged over input angles spread over one cycloid-mesh period.
"""

from __future__ import annotations

import numpy as np

from .errors import element_errors, pack_errors, run_mesh_stiffness
from .model import ContactSystem, error_force, pin_terms, radial_arms

__all__ = ["stiffness_budget"]


def _series_split(parts: dict) -> dict:
    """Fraction of a series chain's compliance held by each part: {name: (k, source)}."""
    comp = {name: 1.0 / k for name, (k, _) in parts.items()}
    total = sum(comp.values())
    return {name: c / total for name, c in comp.items()}


def stiffness_budget(system: ContactSystem, rated_input_torque: float, crank_parts=None,
                     n_angles: int = 8, errors=None) -> dict:
    """Each element's stiffness and share of the output's torsional compliance at rated load.

    Parameters
    ----------
    system : ContactSystem
    rated_input_torque : float
        T_in at which the state is linearised [N·m].
    crank_parts : dict, optional
        ``{name: (stiffness [N/m], source)}`` of the parts in series on a crank's path beyond
        the needle bearing (e.g. :func:`rvfault.dynamics.presets.rv81_crank_path`); names
        ending in ``(fitted)`` are marked fitted. Default: the stage's crank support and
        carrier as two parts.
    n_angles : int
        Input angles over one cycloid-mesh period.

    Returns
    -------
    dict
        ``rows``: list of ``{"element", "stiffness", "unit", "share", "source", "fitted"}``;
        ``rigidity_nm_per_arcmin``: the tangent torsional rigidity at rated load (1/Σ of the
        compliances); ``fitted_share``: the share held by fitted elements.

    Examples
    --------
    >>> from rvfault.dynamics.contact.model import contact_system
    >>> b = stiffness_budget(contact_system(), 10.337, n_angles=2)
    >>> round(sum(r["share"] for r in b["rows"]), 12)
    1.0
    """
    from .statics import _angles_over_mesh_period, _solve_static

    g, st = system.geometry, system.stage
    err = errors if errors is not None else pack_errors(None, g)
    angles = _angles_over_mesh_period(system, n_angles)
    elem = element_errors(system, err, angles, load=np.array([rated_input_torque]))
    k_mesh = run_mesh_stiffness(system, err, 0, elem["angles"].mesh_phase)        # (N, A)
    F_err = error_force(system, elem, k_mesh)[0]
    l, h, normal = pin_terms(system, err, None, elem)
    m = radial_arms(elem["angles"], normal)
    Cv = system.contact_vectors
    ic = system.index("carrier")
    e_out = np.zeros(system.n_dof)
    e_out[ic] = 1.0                                   # a unit torque on the output [N·m]
    acc = {}
    compliance = []
    for a in range(len(angles)):
        _, z, _, _, Kz, _ = _solve_static(system, float(rated_input_torque), k_mesh[:, a],
                                          F_err[:, a], l[:, a], m[:, a], h[0, :, a])
        dK_mesh = np.einsum("j,ja,jb->ab", k_mesh[:, a] - system.mesh_mean,
                            system.mesh_vectors, system.mesh_vectors)
        Kt = system.K_lin + dK_mesh + Cv.T @ Kz @ Cv
        dq = np.linalg.solve(Kt, e_out)
        c = float(dq[ic])                             # output compliance [rad/(N·m)]
        compliance.append(c)
        dz = Cv @ dq
        energy = {
            "pins (cycloid-pin contacts)": float(dz @ Kz @ dz),
            "sun-planet meshes": float(np.sum(k_mesh[:, a] * (system.mesh_vectors @ dq) ** 2)),
            "eccentric bearings, orbit direction": float(np.sum(
                system.orbit_stiffness[:, None] * (system.orbit_vectors @ dq) ** 2)),
            "crank paths, disc to carrier": float(np.sum(
                system.rotation_stiffness[:, None] * (system.rotation_vectors @ dq)[None] ** 2)),
            "crank paths, radial": float(np.sum(
                system.radial_stiffness[:, None] * (system.radial_vectors @ dq)[None] ** 2)),
        }
        energy["input shaft, motor coupling, crank torsion"] = c - sum(energy.values())
        for k, v in energy.items():
            acc[k] = acc.get(k, 0.0) + v / c / len(angles)
    c_mean = float(np.mean(compliance))
    # split the crank paths into their series parts
    k_e = float(np.mean(st.eccentric_bearing_stiffness))
    k_sup = float(np.mean(st.support_bearing_stiffness))
    k_car = (float(np.mean(st.carrier_stiffness)) if st.carrier_stiffness is not None
             else None)
    if crank_parts is None:
        crank_parts = {"crank support": (k_sup, "the stage's support_bearing_stiffness")}
        if k_car is not None:
            crank_parts["carrier"] = (k_car, "the stage's carrier_stiffness")
    support_names = [n for n in crank_parts if n in ("support bearing", "crank bending",
                                                    "crank support")]
    rot_parts = {"eccentric (needle) bearing": (k_e, "the stage's eccentric_bearing_stiffness"),
                 **crank_parts}
    rad_parts = {"eccentric (needle) bearing": rot_parts["eccentric (needle) bearing"],
                 **{n: crank_parts[n] for n in support_names}}
    shares = {k: v for k, v in acc.items() if not k.startswith("crank paths")
              and k != "eccentric bearings, orbit direction"}
    element_share = {}
    for name, f in _series_split(rot_parts).items():
        element_share[name] = element_share.get(name, 0.0) + f * acc["crank paths, disc to carrier"]
    for name, f in _series_split(rad_parts).items():
        element_share[name] = element_share.get(name, 0.0) + f * acc["crank paths, radial"]
    element_share["eccentric (needle) bearing"] += acc["eccentric bearings, orbit direction"]
    rows = []
    pins_k = float(st.pin_stiffness)
    rows.append({"element": "pins (cycloid-pin contacts)", "stiffness": pins_k, "unit": "N/m",
                 "share": shares["pins (cycloid-pin contacts)"],
                 "source": "Hertz line contact in series with the pin support "
                           "(rvfault.dynamics.stiffness.cycloid)", "fitted": False})
    for name, (k, source) in rot_parts.items():
        rows.append({"element": name, "stiffness": float(k), "unit": "N/m",
                     "share": element_share.get(name, 0.0), "source": source,
                     "fitted": name.endswith("(fitted)")})
    rows.append({"element": "sun-planet meshes", "stiffness": float(system.mesh_mean),
                 "unit": "N/m", "share": shares["sun-planet meshes"],
                 "source": "mean mesh stiffness (rvfault.dynamics.stiffness.mesh)",
                 "fitted": False})
    rows.append({"element": "input shaft, motor coupling, crank torsion", "stiffness": None,
                 "unit": "", "share": shares["input shaft, motor coupling, crank torsion"],
                 "source": "G J_p / L of the shafts (the rest of the energy)", "fitted": False})
    rigidity = 1.0 / c_mean * np.pi / (180.0 * 60.0)
    return {"rows": rows, "rigidity_nm_per_arcmin": float(rigidity),
            "fitted_share": float(sum(r["share"] for r in rows if r["fitted"])),
            "rated_input_torque": float(rated_input_torque), "n_angles": int(n_angles)}
