"""Figures: confusion matrix, accuracy against SNR, spectra with characteristic bands."""

import math

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from rvfault import plots  # noqa: E402
from rvfault.signal.bands import Band, characteristic_bands  # noqa: E402
from rvfault.dynamics.parts.parameters import Geometry  # noqa: E402


def test_confusion(tmp_path):
    fig = plots.plot_confusion([[5, 1, 0], [0, 6, 0], [2, 0, 4]], ["a", "b", "c"], title="t")
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["a", "b", "c"]
    assert sorted(t.get_text() for t in ax.texts) == sorted(["5", "1", "6", "2", "4"])
    path = plots.save_figure(fig, tmp_path / "sub" / "cm.png")
    assert path.stat().st_size > 1000
    with pytest.raises(ValueError, match="shape"):
        plots.plot_confusion([[1, 2]], ["a", "b"])


def test_accuracy_vs_snr():
    fig = plots.plot_accuracy_vs_snr({"knn (run)": ([30, 10, 20], [0.9, 0.5, 0.7]),
                                      "knn (snr)": ([10, 20, 30], [0.4, 0.6, 0.9])},
                                     chance=1 / 6)
    lines = fig.axes[0].get_lines()
    assert len(lines) == 3
    assert list(lines[0].get_xdata()) == [10, 20, 30]  # sorted by SNR
    assert lines[1].get_linestyle() == "--"


def test_spectrum_with_characteristic_bands():
    speed = 1515 * 2 * math.pi / 60
    bands = characteristic_bands(Geometry(), speed, families=("mesh", "fault"), fmax=2000)
    f = np.linspace(0, 2000, 4001)
    A = sum(np.exp(-((f - b.centre_hz) / 1.0) ** 2) for b in bands if b.family == "mesh")
    fig = plots.plot_spectrum_bands(f, A, bands, title="healthy")
    ax = fig.axes[0]
    assert len(ax.patches) == len(bands)  # one shaded span per band
    spans = sorted((p.get_x(), p.get_x() + p.get_width()) for p in ax.patches)
    assert any(lo <= 325.5 <= hi for lo, hi in spans)  # the cycloid mesh at 1515 rpm
    assert {t.get_text() for t in ax.get_legend().get_texts()} == {"mesh", "fault"}
    fig = plots.plot_spectrum_bands(f, A + 1e-9, bands, families=("fault",), db=True)
    assert len(fig.axes[0].patches) == sum(b.family == "fault" for b in bands)
    with pytest.raises(ValueError, match="equal length"):
        plots.plot_spectrum_bands(f, A[:-1], bands)


def test_class_spectra():
    f = np.linspace(0, 500, 501)
    spectra = {c: (f, np.abs(np.sin(f / (i + 5)))) for i, c in
               enumerate(["healthy", "pin_hole", "cycloid_pitch"])}
    fig = plots.plot_class_spectra(spectra, [Band("cycloid_mesh_h1", 325.5, 3.0, "mesh")])
    axes = [a for a in fig.axes if a.get_title()]
    assert [a.get_title() for a in axes] == list(spectra)
    with pytest.raises(ValueError, match="empty"):
        plots.plot_class_spectra({}, [])
