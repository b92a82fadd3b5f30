"""The monitored-unit task and the detection scores (issue 22), on synthetic tables."""

import numpy as np
import pandas as pd
import pytest

from rvfault.learn.evaluate import _chance_flag, detection_auroc, fold_metrics
from rvfault.learn.monitoring import change_features, evaluate_monitoring, roles


def _table(seed=0, n_units=6, n_w=6, effect=3.0):
    """Units 0..n-1 of class 'pin_missing' (even) or 'lobe_spall' (odd), each with a baseline,
    a healthy repeat and a faulted run. Feature x: a unit offset (scatter between units, 10x
    the window noise) plus, on the faulted runs of pin_missing only, +effect x the noise."""
    rng = np.random.default_rng(seed)
    rows, run = [], 0
    for u in range(n_units):
        cls = "pin_missing" if u % 2 == 0 else "lobe_spall"
        off = 10.0 * rng.standard_normal()
        for role, lab in (("b", "healthy"), ("r", "healthy"), ("c", cls)):
            for w in range(n_w):
                x = off + rng.standard_normal() + (effect if (role == "c" and
                                                              cls == "pin_missing") else 0)
                rows.append({"run_id": run, "window": w, "unit_id": u, "label": lab,
                             "severity": 0.0, "speed_rpm": 1500.0, "load": 1.0,
                             "snr_db": 30.0, "condition": "1500rpm_1.00", "fs_hz": 10240.0,
                             "ci__acc__x": x, "ci__acc__noise": rng.standard_normal()})
            run += 1
    return pd.DataFrame(rows)


def test_roles_take_the_first_healthy_run_as_baseline():
    t = _table(n_units=2, n_w=1)
    assert roles(t).tolist() == ["baseline", "repeat", "changed"] * 2


def test_change_features_remove_the_unit_offset():
    t = _table()
    rows, X = change_features(t, ["ci__acc__x"])
    assert len(rows) == 6 * 2 * 6                           # repeats and changed, not baselines
    rep = roles(t).to_numpy()[rows] == "repeat"
    # the unit offset (sd 10) is gone: repeats scatter by the window noise (sd ~1.4)
    assert np.std(X[rep, 0]) < 2.5


@pytest.mark.parametrize("seed", range(5))
def test_monitored_auroc_finds_the_change_and_not_the_null(seed):
    res = evaluate_monitoring(_table(seed, n_units=8, effect=6.0), n_splits=2, seed=seed)
    assert res["leakage_check"]["passed"] and res["leakage_check"]["folds_checked"] > 0
    pm, ls = res["classes"]["pin_missing"], res["classes"]["lobe_spall"]
    # +6 sd against the unit's own baseline: near-perfect; the null class: no better than a
    # coin by far (4 units, 2 folds: the fold AUROCs scatter widely around 0.5)
    assert pm["novelty"]["mean"] > 0.9 and pm["supervised"]["mean"] > 0.9
    assert pm["best_feature"]["name"] == "ci__acc__x"
    assert ls["novelty"]["mean"] < 0.85


def test_no_monitoring_without_twins():
    t = _table()
    assert evaluate_monitoring(t[t["label"] != "healthy"].assign(label=t["label"])) is None


def test_detection_auroc_and_balanced_accuracy():
    y = np.array(["healthy", "healthy", "a", "a", "b"])
    scores = (["a", "b", "healthy"], np.array([[0, 0, 1.0], [0.5, 0, 0.5], [0.9, 0, 0.1],
                                               [0.2, 0.2, 0.6], [0, 1, 0]]))
    auc = detection_auroc(y, scores, ["healthy", "a", "b"])
    assert auc["a"] == pytest.approx(0.75)                  # (1 + 1 + 1 + 0) / 4 pairs
    assert auc["b"] == 1.0
    m = fold_metrics(y, np.array(["healthy", "a", "a", "healthy", "a"]), ["healthy", "a", "b"])
    # recalls: healthy 1/2, a 1/2, b 0
    assert m["balanced_accuracy"] == pytest.approx((0.5 + 0.5 + 0.0) / 3)


def test_chance_flag():
    s = {"balanced_accuracy": {"mean": 0.2}, "accuracy": {"mean": 0.4}}
    assert _chance_flag(s, [], [], 5, False)["at_or_below_chance"]        # 0.2 <= 1/5
    f = _chance_flag({"balanced_accuracy": {"mean": 0.5}, "accuracy": {"mean": 0.117}},
                     [0.231], [0.25], 6, True)
    assert f["at_or_below_chance"] and "permuted" in f["why"][0]
    assert not _chance_flag({"balanced_accuracy": {"mean": 0.5}, "accuracy": {"mean": 0.5}},
                            [0.2], [0.2], 6, True)["at_or_below_chance"]
