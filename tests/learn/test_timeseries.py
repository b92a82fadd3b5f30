"""MiniRocket and the 1D CNN (issue 22): scikit-learn conventions, and they learn a toy task.

Each test is skipped where its extra is not installed (``.ci/run`` installs ``minirocket``).
"""

import importlib.util

import numpy as np
import pytest
from sklearn.utils.estimator_checks import parametrize_with_checks

from rvfault.learn.timeseries import CNN1DClassifier, MiniRocketClassifier

HAS_SKTIME = importlib.util.find_spec("sktime") is not None
HAS_TORCH = importlib.util.find_spec("torch") is not None

_ESTIMATORS = []
if HAS_SKTIME:
    _ESTIMATORS.append(MiniRocketClassifier(num_kernels=84))
if HAS_TORCH:
    _ESTIMATORS.append(CNN1DClassifier(epochs=2))


def _toy(n=40, seed=0):
    """Two classes: a 5-cycle and a 9-cycle sinusoid in noise, two channels of 128."""
    rng = np.random.default_rng(seed)
    t = np.arange(128) / 128
    y = np.array(["a", "b"] * (n // 2))
    f = np.where(y == "a", 5, 9)[:, None]
    x1 = (np.sin(2 * np.pi * f * t + rng.uniform(0, 6.3, (n, 1)))
          + 0.3 * rng.standard_normal((n, 128)))
    x2 = 0.3 * rng.standard_normal((n, 128))
    return np.hstack([x1, x2]), y


if _ESTIMATORS:
    @parametrize_with_checks(_ESTIMATORS)
    def test_sklearn_conventions(estimator, check):
        check(estimator)


@pytest.mark.skipif(not HAS_SKTIME, reason="extra minirocket (sktime) not installed")
@pytest.mark.parametrize("seed", [0, 1])
def test_minirocket_separates_frequencies(seed):
    # two well separated line frequencies: MiniRocket's PPV features separate them perfectly
    # on unseen cases (any seed); 0.9 leaves room for an unlucky kernel draw
    X, y = _toy(seed=seed)
    Xt, yt = _toy(seed=seed + 100)
    clf = MiniRocketClassifier(n_channels=2, num_kernels=500, random_state=seed).fit(X, y)
    assert np.mean(clf.predict(Xt) == yt) >= 0.9


@pytest.mark.skipif(not HAS_TORCH, reason="extra torch not installed")
def test_cnn_learns_toy_task():
    # 40 cases, 60 epochs on the CPU (~seconds): the wide first kernel sees the frequency
    X, y = _toy()
    Xt, yt = _toy(seed=100)
    clf = CNN1DClassifier(n_channels=2, epochs=60, batch_size=8, random_state=0).fit(X, y)
    assert np.mean(clf.predict(Xt) == yt) >= 0.85
    p = clf.predict_proba(Xt)
    np.testing.assert_allclose(p.sum(axis=1), 1.0, rtol=1e-5)   # float32 softmax


def test_panel_reshape_is_channel_major():
    from rvfault.learn.timeseries import _as_panel

    X = np.arange(2 * 3 * 10, dtype=float).reshape(2, 30)
    P = _as_panel(X, 3)
    assert P.shape == (2, 3, 10)
    np.testing.assert_array_equal(P[1, 2], X[1, 20:30])
    with pytest.raises(ValueError, match="channels"):
        _as_panel(X, 4)
