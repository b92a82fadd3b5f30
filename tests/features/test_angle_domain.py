"""Order-domain features of profile runs and their per-segment windows."""

import math

import numpy as np

from rvfault.dynamics.drive.joint import JointLoad, JointMotion
from rvfault.dynamics.presets import get_preset
from rvfault.dynamics.drive.profiles import Dwell, SCurve, Sequence
from rvfault.features.angle_domain import (characteristic_orders, order_feature_names,
                                           order_features, profile_windows,
                                           samples_per_output_rev)

G = get_preset("rv81").design.geometry


def test_windows_lie_inside_one_non_dwell_phase():
    prof = Sequence((SCurve(math.radians(90), math.radians(90), math.radians(300),
                            math.radians(6000)), Dwell(0.3)))
    m = JointMotion(prof, JointLoad(constant=1.0))
    fs, L = 1000.0, 100
    wins = profile_windows(m, 0.01, fs, 2000, L)
    from rvfault.dynamics.drive.profiles import segment_table

    tab = segment_table(prof)
    for s, ph, seg, cyc in wins:
        t0, t1 = 0.01 + s / fs, 0.01 + (s + L) / fs        # profile time of the window
        k = [i for i, p in enumerate(tab["phase"])
             if tab["start"][i] <= t0 + 1e-12 < tab["end"][i]]
        assert len(k) == 1 and tab["phase"][k[0]] == ph != "dwell"
        assert t1 <= tab["end"][k[0]] + 1e-9
    assert {w[1] for w in wins} == {"accelerate", "cruise", "decelerate"}


def test_order_line_under_acceleration_is_measured_in_its_order_band():
    # the output accelerates from 0.5 to 1.5 rad/s over a 0.4 s window; a line at the
    # cycloid-mesh order (1560 on rv81), amplitude 0.7, sweeps 124 -> 372 Hz in time.
    # Its ord band amplitude is 0.7 within 2 % (main-lobe power: no scalloping, 0.1 % of the
    # Hann power outside ±2 bins; the anti-aliasing FIR passband and interpolation: < 1 %)
    fs = 10240.0
    t = np.arange(int(0.4 * fs)) / fs
    ang = 0.5 * t + 0.5 * 2.5 * t ** 2
    z = characteristic_orders(G)["cycloid_mesh_h1"]
    x = 0.7 * np.cos(z * ang) + 0.05 * np.cos(2 * np.pi * 50.0 * t)
    F, names = order_features(x[None, :], ang[None, :], G)
    got = dict(zip(names, F[0]))
    assert abs(got["cycloid_mesh_h1"] - 0.7) < 0.02 * 0.7
    assert got["sun_mesh_h1"] < 0.05 * 0.7          # nothing where there is no line
    assert names == order_feature_names(G) and samples_per_output_rev(G) % 40 == 0
    # the crank-angle TSA of a line at a crank harmonic keeps it: residual ≈ 0
    y = np.cos(3 * characteristic_orders(G)["crank_o1"] * ang)
    F, _ = order_features(y[None, :], ang[None, :], G)
    assert dict(zip(names, F[0]))["residual_ratio"] < 0.05


def test_too_little_rotation_gives_nan():
    ang = np.linspace(0.0, 0.2 * 2 * np.pi / 40, 1000)         # a fifth of a crank revolution
    F, _ = order_features(np.ones((1, 1000)), ang[None, :], G)
    assert np.isnan(F).all()


def test_profile_dataset_end_to_end(tiny_profile_dataset, tmp_path):
    # generate -> profile feature table: one table row per window, condition <profile>/<phase>;
    # the constant-speed featurizer refuses the dataset instead of using bands at one speed
    import pytest

    from rvfault.errors import DatasetError
    from rvfault.features.angle_domain import profile_feature_table
    from rvfault.features.schema import validate_table
    from rvfault.features.table import featurize

    out = tiny_profile_dataset
    df = validate_table(profile_feature_table(out, window_s=0.1), "tiny")
    assert set(df["condition"]) >= {"cruise/cruise", "move/accelerate", "move/cruise"}
    assert not any(c.endswith("/dwell") for c in df["condition"])
    # every order feature is computed somewhere, except the output-revolution average, which
    # needs windows of two output revolutions (0.1 s windows turn a few degrees)
    ords = df.filter(like="ord__transmission_error__")
    out_tsa = [c for c in ords if "tsa_output" in c]
    assert len(out_tsa) == 3 and ords[out_tsa].isna().all().all()
    assert ords.drop(columns=out_tsa).notna().any().all()
    with pytest.raises(DatasetError, match="profile dataset"):
        featurize(out, out=tmp_path / "f.parquet")


def test_output_revolution_average_where_the_coverage_allows():
    # three output revolutions at a varying speed: a pattern fixed to the output angle
    # (orders 3 and 40) is kept by the output TSA, noise is not: residual = noise / total
    rng = np.random.default_rng(0)
    fs = 10240.0
    n = int(3.0 * fs)
    t = np.arange(n) / fs
    ang = 2 * np.pi * (t + 0.05 * t ** 2) / 1.15         # 3.0 revolutions in 3 s
    pattern = np.cos(3 * ang) + 0.5 * np.cos(40 * ang)
    x = pattern + 0.2 * rng.standard_normal(n)
    F, names = order_features(x[None, :], ang[None, :], G)
    got = dict(zip(names, F[0]))
    # noise std 0.2 on a total rms of sqrt(0.5 + 0.125 + 0.04) = 0.815 -> residual 0.25 (the
    # anti-aliasing in the order domain removes part of the white noise: allow 0.1-0.3)
    assert 0.1 < got["tsa_output_residual_ratio"] < 0.3
    # the average's rms is the pattern's, sqrt(0.625) = 0.79, within 5 % (residual noise / √3)
    assert abs(got["tsa_output_rms"] - math.sqrt(0.625)) < 0.05 * math.sqrt(0.625)
    # below two output revolutions: NaN
    short = slice(0, int(1.5 * fs))
    F, _ = order_features(x[None, short], ang[None, short], G)
    assert np.isnan(dict(zip(names, F[0]))["tsa_output_rms"])
