"""Cross-profile split and benchmark: disjoint profiles and units; a feature that depends on
speed only transfers badly, one normalised by it transfers."""

import numpy as np
import pandas as pd
import pytest

from rvfault.learn.cross_profile import cross_profile_benchmark
from rvfault.learn.splits import check_disjoint, split_profile
from rvfault.errors import ParameterError


def _table(seed=0):
    # 4 classes x 4 units; each unit has a cruise run and a duty-cycle run of 10 windows.
    # "ord" feature: the class's signature in orders (speed-independent); "ci" feature: the
    # same signature scaled by the window's speed, which differs between the profiles
    rng = np.random.default_rng(seed)
    rows = []
    for c, lab in enumerate(["healthy", "pin_hole", "cycloid_pitch", "carrier_hole"]):
        for u in range(4):
            for p, (prof, speed) in enumerate((("cruise", 1.0), ("pick", 0.4))):
                for w in range(10):
                    sig = c + 0.2 * rng.standard_normal()
                    rows.append({"run_id": (c * 4 + u) * 2 + p, "window": w,
                                 "unit_id": c * 4 + u, "label": lab,
                                 "severity": 0.0 if c == 0 else 6.0, "speed_rpm": 1000.0,
                                 "load": 1.0, "snr_db": np.inf,
                                 "condition": f"{prof}/{'cruise' if w % 2 else 'accelerate'}",
                                 "fs_hz": 10240.0, "ord__acc__line": sig,
                                 "ci__acc__rms": sig * speed + 0.2 * rng.standard_normal()})
    return pd.DataFrame(rows)


def test_split_keeps_profiles_and_units_apart():
    df = _table()
    split, _ = split_profile(df, ["cruise"], ["pick"], n_splits=2)
    rep = check_disjoint(df, split)                      # raises on a shared unit or run
    assert all(e["shared_units"] == 0 for e in rep) and len(split.folds) == 2
    prof = df["condition"].str.split("/").str[0].to_numpy()
    for f in split.folds:
        assert set(prof[f.train]) == {"cruise"} and set(prof[f.test]) == {"pick"}
    with pytest.raises(ParameterError):
        split_profile(df, ["cruise"], ["cruise"])


# 5-10 s of forests; the cross-profile pipeline runs quickly in
# tests/test_profile_command.py (both directions, both feature kinds)
@pytest.mark.slow
def test_order_feature_transfers_across_profiles_time_feature_does_not():
    rows = cross_profile_benchmark(_table(), constant=["cruise"],
                                   groups={"time": ("ci",), "order": ("ord",)})
    by = {(r["direction"], r["features"]): r for r in rows}
    t = by[("cruise -> pick", "time")]
    o = by[("cruise -> pick", "order")]
    # class means 1 apart with 0.2 noise: both near 1.0 on the training profile; the speed-
    # scaled feature collapses the classes (0.4 apart at the duty cycle) and is mislearnt
    assert o["same"] > 0.9 and o["drop"] < 0.1
    assert t["drop"] > 0.3
