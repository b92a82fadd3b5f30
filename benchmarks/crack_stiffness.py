"""The cracked planet tooth's stiffness loss: finite elements against the potential-energy model.

An independent check of :mod:`rvfault.dynamics.stiffness.tooth_crack` (issue #11) with the plane-stress
FE tooth of :mod:`rvfault.dynamics.stiffness.tooth_fe`: one tooth of the planet of ``Geometry()`` on a
3-pitch rim sector 3 modules deep (clamped inner arc and cuts), a root slit of depth q·S_f from
the loaded flank's root, a unit force along the line of action spread over a 0.1 mm
half-width patch. Printed (every number computed here):

1. mesh convergence: the healthy FE compliance at mesh scales 1, 2, 4 and the change of the
   FE reductions from scale 2 to 4;
2. the comparison at scale 4: per crack depth q and load position, the tooth stiffness
   reduction ``1 − k_c/k_h`` of both models (each with its own healthy tooth), their ratio,
   the compliance increase Δc of both, and the drop of the sun-planet mesh stiffness that each
   Δc gives on the potential-energy pair (what the dataset's ``mesh_drop_table`` uses);
3. sensitivity of the FE reduction to the FE's own choices (free sector cuts, a 5-module rim,
   a 0.05 mm patch), at scale 2.

No published stiffness-reduction curve with enough gear data to reproduce was found (see
/work/scratch/crack_report.md), so the FE is the reference here, not a paper.

Run: ``python benchmarks/crack_stiffness.py`` (about 10 s on one core).
"""

import argparse

import numpy as np

from rvfault.dynamics.parts.parameters import Geometry
from rvfault.dynamics.stiffness.tooth_fe import crack_comparison, mesh_sizes, solve_tooth, tooth_mesh

CRACKS = (0.1, 0.2, 0.3, 0.5)


def convergence(geometry, u, scales=(1, 2, 4)) -> np.ndarray:
    """Healthy FE compliance [m/N] per mesh scale (rows) at roll distances u [m] (columns)."""
    return np.array([solve_tooth(tooth_mesh(geometry, **mesh_sizes(s)), u).compliance
                     for s in scales])


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", type=int, default=4, help="mesh scale of the table (4)")
    args = parser.parse_args(argv)
    g = Geometry()
    fine = crack_comparison(g, CRACKS, scale=args.scale)
    coarse = crack_comparison(g, CRACKS, scale=max(1, args.scale // 2))
    pos = fine.position

    print("1. Mesh convergence, healthy planet tooth (FE work-conjugate compliance, 1e-9 m/N)")
    scales = (1, 2, 4)
    conv = convergence(g, fine.u, scales)
    print("   position [cycles]   " + "".join(f"{p:>9.3f}" for p in pos))
    print("   contact radius [mm] " + "".join(f"{r * 1e3:>9.3f}" for r in fine.radius))
    for s, row in zip(scales, conv):
        n = mesh_sizes(s)
        print(f"   scale {s} ({n['n_thick']}x{n['n_height']} tooth) "
              + "".join(f"{c * 1e9:>9.4f}" for c in row))
    for a, b in zip(range(len(scales) - 1), range(1, len(scales))):
        change = np.abs(conv[b] / conv[a] - 1).max()
        print(f"   largest change scale {scales[a]} -> {scales[b]}: {change:.2%}")
    dR = np.abs(fine.fe_reduction - coarse.fe_reduction).max()
    dc_f, dc_c = fine.fe - fine.fe_healthy, coarse.fe - coarse.fe_healthy
    print(f"   FE reduction 1-k_c/k_h, largest change scale {max(1, args.scale // 2)} -> "
          f"{args.scale}: {dR:.4f} (absolute); crack compliance dc: "
          f"{np.abs(dc_f / dc_c - 1).max():.1%} (O(h) at the crack tip)")
    rich = 2 * dc_f - dc_c                 # Richardson, O(h): the slit's crack-tip singularity
    print(f"   O(h) extrapolation of dc (2 dc_fine - dc_coarse): {(rich / dc_f - 1).min():+.1%} "
          f"to {(rich / dc_f - 1).max():+.1%} on the table's FE dc (the FE converges from below)")
    print(f"   slit opening > 0 everywhere (no contact across it): "
          f"{bool(np.all(fine.crack_opening > 0))}")
    print(f"   healthy potential-energy tooth [1e-9 m/N]: "
          + " ".join(f"{c * 1e9:.4f}" for c in fine.pe_healthy)
          + "  (FE/PE: " + " ".join(f"{r:.2f}" for r in fine.fe_healthy / fine.pe_healthy)
          + ")")

    print(f"\n2. Crack comparison at scale {args.scale}")
    print("   R = 1 - k_c/k_h of the tooth alone (each model's own healthy tooth); R_FEax: FE "
          "with the tooth-axis displacement;")
    print("   dc = crack compliance increase; mesh drop: 1 - k_mesh,c/k_mesh with that dc on "
          "the PE pair")
    print("   q    pos  r[mm]  R_FE    R_PE   PE/FE  R_FEax  dc_FE[1e-9] dc_PE[1e-9] PE/FE"
          "  drop(FE dc) drop(PE dc) PE/FE")
    for i, q in enumerate(fine.cracks):
        for j, p in enumerate(pos):
            rf, rp = fine.fe_reduction[i, j], fine.pe_reduction[i, j]
            df, dp = dc_f[i, j], fine.pe[i, j] - fine.pe_healthy[j]
            print(f"   {q:.1f}  {p:.3f} {fine.radius[j] * 1e3:.2f}  {rf:.4f}  {rp:.4f}  "
                  f"{rp / rf:.2f}   {fine.fe_axis_reduction[i, j]:.4f}  {df * 1e9:9.4f}   "
                  f"{dp * 1e9:9.4f}   {dp / df:.2f}   {fine.fe_mesh_drop[i, j]:.4f}      "
                  f"{fine.pe_mesh_drop[i, j]:.4f}      "
                  f"{fine.pe_mesh_drop[i, j] / fine.fe_mesh_drop[i, j]:.2f}")

    print("\n3. Sensitivity of the FE reduction to the FE's own choices (scale 2)")
    ref = crack_comparison(g, CRACKS, scale=2)
    for label, kw in (("free sector cuts", {"free_sides": True}),
                      ("rim 5 modules deep", {"rim_depth": 5.0}),
                      ("patch half-width 0.05 mm", {"half_width": 0.05e-3})):
        alt = crack_comparison(g, CRACKS, scale=2, **kw)
        dh = np.abs(alt.fe_healthy / ref.fe_healthy - 1).max()
        dr = np.abs(alt.fe_reduction - ref.fe_reduction).max()
        print(f"   {label:26s} healthy compliance {dh:6.1%}, reduction largest change {dr:.4f}")


if __name__ == "__main__":
    main()
