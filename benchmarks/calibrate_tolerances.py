"""Calibrate the ``calibrated`` tolerance preset on the rv81 reducer and print the comparison.

Fits the scale of :func:`rvfault.dynamics.defects.tolerances.calibration_shape` so that the geometric
mean of the TE orders 39 and 40 of healthy units (quasi-static, light load) equals the measured
2.15 arcsec, then reports the TE statistics of 20 units of the shipped ``calibrated`` preset
against the measurement (:mod:`rvfault.dynamics.checks.calibration`).

Run: ``python benchmarks/calibrate_tolerances.py`` (about 3 minutes on one core);
``--report-only`` skips the fit.
"""

import argparse
import json
import time

from rvfault.dynamics.checks.calibration import (MEASURED, compare_with_measurement, fit_scale,
                                          healthy_te_statistics)
from rvfault.dynamics.defects.tolerances import CALIBRATION_SCALE, calibration_shape


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--report-only", action="store_true", help="skip the fit")
    ap.add_argument("--units", type=int, default=20, help="units in the report (default 20)")
    ap.add_argument("--json", action="store_true", help="print the report as JSON")
    args = ap.parse_args()
    t0 = time.perf_counter()
    if not args.report_only:
        # the bracket holds the scales of a precision reducer (at 3x the tolerances a floating
        # disc at 5 % load has states the static Newton does not settle)
        scale, st = fit_scale(calibration_shape(), n_units=10, bracket=(0.4, 1.0))
        print(f"fitted scale {scale:.4f} (10 units: 39/40 geometric mean "
              f"{st['geomean_39_40']:.3f} arcsec, target {MEASURED.line_target:.3f}); "
              f"shipped CALIBRATION_SCALE = {CALIBRATION_SCALE}")
    stats = healthy_te_statistics(tolerances="calibrated", n_units=args.units)
    rows = compare_with_measurement(stats)
    if args.json:
        print(json.dumps({"stats": {k: v for k, v in stats.items() if k != "units"},
                          "comparison": rows}, indent=1))
        return
    print(f"rv81, tolerances 'calibrated', {args.units} healthy units, T_in = "
          f"{stats['input_torque']:.3f} N·m ({100 * stats['load_fraction']:.0f} % rated), "
          f"{stats['n_angles']} angles per output revolution")
    print(f"{'quantity':24s} {'model mean':>10s} {'sd':>7s} {'measured':>12s} {'ratio':>6s} "
          f"{'verdict':>14s}")
    for r in rows:
        lo, hi = r["measured_range"]
        meas = f"{lo:g}" if lo == hi else f"{lo:g}-{hi:g}"
        verdict = "-" if r["ok"] is None else (("ok" if r["ok"] else "FAIL")
                                               + f" (x{r['factor']:g})")
        print(f"{r['quantity']:24s} {r['model_mean']:10.2f} {r['model_sd']:7.2f} {meas:>12s} "
              f"{r['ratio']:6.2f} {verdict:>14s}")
    other = {k: v for k, v in stats["mean"].items() if k.startswith("order_")
             and int(k.split("_")[1]) not in (1, 39, 40, 78, 120, 156, 81, 162)}
    print("other orders (mean):", ", ".join(f"{k[6:]}: {v:.2f}" for k, v in other.items()))
    print(f"measured rms without its order-1 line: {MEASURED.rms_without_order1:.2f} arcsec; "
          f"wall {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
