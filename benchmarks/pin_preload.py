"""Pin loads of healthy units against a perfect one, static, over one pin pass (issue 20).

For each unit (the ``calibrated`` tolerances on rv81, seeds 11, 12, ...) and each load, 40 input
angles over one pin-pass period: the largest pin force, the sum of the pin forces and the radial
resultant per disc, and the back-flank pins in contact (mean over the angles). Prints a table and,
with ``--json``, the figures ``rvfault validate`` reports (the median healthy/perfect ratio of
the pin-force sum at 25 % load and the mean back-flank pins per disc).

    python benchmarks/pin_preload.py [--units 8] [--json]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.contact.preload import pin_preload
from rvfault.dynamics.presets import get_preset


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--units", type=int, default=8)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    p = get_preset("rv81")
    system = contact_system(p.design, p.stage)
    rep = pin_preload(system, p.rated_input_torque, n_units=args.units)
    if args.json:
        print(json.dumps({k: v for k, v in rep.items() if k != "rows"}, indent=2))
        return
    print(f"{'unit, load':<16}{'max pin force [N]':>18}{'sum disc 1 / 2 [N]':>22}"
          f"{'radial 1 / 2 [N]':>20}{'back-flank 1 / 2':>18}")
    for r in rep["rows"]:
        print(f"{r['unit']:<8}{r['load']:>5.0%}   {r['max']:>15.0f}"
              f"{r['sum'][0]:>12.0f} / {r['sum'][1]:<7.0f}{r['radial'][0]:>10.0f} / "
              f"{r['radial'][1]:<7.0f}{r['backflank'][0]:>9.1f} / {r['backflank'][1]:.1f}")
    print(f"healthy pin-force ratio (median over {args.units} units, 25 % load): "
          f"{rep['healthy_pin_force_ratio']:.2f}; back-flank pins per disc: "
          f"{rep['healthy_backflank_pins']:.1f}")


if __name__ == "__main__":
    main()
