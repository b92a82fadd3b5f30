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


# --------------------------------------------------------------------------- issue 23: pictures

def _drawn(fig):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    return fig.canvas.get_renderer()


def test_band_names_are_spaced_out_and_never_under_the_legend():
    # low frequencies crowd: 40 bands of 2 Hz spacing; each name written must keep clear of
    # the last, and the legend sits outside the axes, right of them
    f = np.linspace(0, 1000, 2001)
    bands = [Band(f"fault_h{k}", 2.0 * k, 0.5, "fault", "pin_fault") for k in range(1, 41)]
    bands.append(Band("cycloid_mesh_h1", 325.5, 3.0, "mesh", "cycloid_mesh"))
    fig = plots.plot_spectrum_bands(f, np.ones_like(f), bands, own=("pin_fault",))
    r = _drawn(fig)
    ax = fig.axes[0]
    boxes = sorted((t.get_window_extent(r) for t in ax.texts), key=lambda b: b.x0)
    assert 2 <= len(boxes) < 41 and "cycloid_mesh_h1" in {t.get_text() for t in ax.texts}
    assert all(a.x1 <= b.x0 + 1.0 for a, b in zip(boxes, boxes[1:]))    # no two overlap
    legend = ax.get_legend().get_window_extent(r)
    assert legend.x0 >= ax.get_window_extent(r).x1
    # the run's own bands are set apart (hatched, named in bold, their own legend entry)
    assert "fault (this class)" in {t.get_text() for t in ax.get_legend().get_texts()}
    assert all(p.get_hatch() for p in ax.patches[:40]) and not ax.patches[40].get_hatch()


def test_class_difference_states_the_reference_shows_every_peak_and_the_units_spread():
    f = np.linspace(0, 500, 1001)
    rng = np.random.default_rng(0)
    units1 = 1.0 + 0.1 * rng.random((3, f.size))
    units2 = 2.0 + 0.1 * rng.random((4, f.size))
    units2[:, 400] = 1e4                                      # an 80 dB line of class 2
    A1, A2 = units1.mean(axis=0), units2.mean(axis=0)
    fig = plots.plot_class_difference(f, A1, A2, ("healthy", "pin_hole"), [],
                                      ylabel="amplitude [dB re 1 m/s^2]", units1=units1,
                                      units2=units2, smooth_bins=5)
    top, bottom = fig.axes[:2]
    assert top.get_ylabel() == "amplitude [dB re 1 m/s^2]"
    assert top.get_ylim()[1] > 20 * math.log10(1e4)          # the peak of class 2 not clipped
    assert bottom.get_ylim()[1] > float(np.max(bottom.get_lines()[0].get_ydata()))
    names = {t.get_text() for t in bottom.get_legend().get_texts()}
    assert "difference of the class means, smoothed over 5 lines" in names
    assert "units of pin_hole (4): range" in names and "units of healthy (3) about their mean" \
        in names
    assert len(bottom.collections) == 2                      # the two shaded spreads
    d = bottom.get_lines()[0].get_ydata()
    assert abs(float(np.median(d)) - float(np.median(20 * np.log10(A2 / A1)))) < 1.0
    assert plots.smooth_db(np.array([0.0, 6.0, 0.0]), 3).tolist() == [3.0, 2.0, 3.0]
