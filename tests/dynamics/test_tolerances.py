"""Tolerance presets and draw_part_errors: determinism, the paper mapping, faults as rescaled parts."""

import json
import math

import numpy as np
import pytest

from rvfault.dynamics.presets import get_reducer
from rvfault.dynamics.defects.tolerances import (FAULT_PARTS, TolerancePreset, draw_part_errors, get_tolerances,
                                         part_metrics, tolerance_names)
from rvfault.dynamics.defects.unit_errors import FIELD_UNITS
from rvfault.errors import ParameterError

G = get_reducer("rv81").geometry


def _units(preset, n, seed=0, **kw):
    children = np.random.SeedSequence(seed).spawn(n)
    return [draw_part_errors(np.random.default_rng(c), preset, G, **kw) for c in children]


def test_same_child_same_unit_other_child_other_unit():
    a, b = _units("calibrated", 2, seed=5)
    again = _units("calibrated", 2, seed=5)
    assert a == again[0] and b == again[1] and a != b


@pytest.mark.parametrize("fault", [f for f in FAULT_PARTS if f != "healthy"])
def test_a_fault_changes_only_its_parts(fault):
    seq = np.random.SeedSequence(9)
    healthy = draw_part_errors(np.random.default_rng(seq), "calibrated", G)
    faulty = draw_part_errors(np.random.default_rng(seq), "calibrated", G, fault=fault, severity=4.0)
    raised = {name for name, _, _ in FAULT_PARTS[fault]}
    for name in FIELD_UNITS:
        same = np.array_equal(getattr(healthy, name), getattr(faulty, name))
        assert same == (name not in raised), name


def test_severity_sets_the_realised_size_of_the_raised_part():
    p = get_tolerances("calibrated")
    scatter = TolerancePreset("t", "radial scatter only", pin_radial_sd=p.pin_radial_sd)
    u = _units(scatter, 1, seed=3, fault="pin_hole", severity=3.0)[0]
    # radial scatter is rescaled to an rms of exactly 3 sigma (float rounding only)
    assert np.sqrt(np.mean(u.pin_radial ** 2)) == pytest.approx(3.0 * p.pin_radial_sd, rel=1e-12)
    v = _units("calibrated", 1, seed=3, fault=("carrier_hole", "bearing_runout"), severity=2.5)[0]
    # offsets: magnitude = severity x expected magnitude = severity x value/2
    assert np.hypot(*v.carrier_hole[0]) == pytest.approx(2.5 * p.carrier_hole_position / 2)
    assert np.hypot(*v.eccentric_runout[0, 0]) == pytest.approx(2.5 * p.eccentric_runout_tir / 2)


def test_paper_runouts_have_the_tabulated_expected_tir():
    units = _units("paper", 400, seed=1)
    tir = np.array([part_metrics(u, G)["disc_runout_tir"] for u in units]).ravel()
    # Rayleigh magnitudes: relative sd sqrt(4/pi - 1) = 0.52; mean of 800 -> 1.8 %; 4 sd = 7.4 %
    assert tir.mean() == pytest.approx(0.038e-3, rel=0.074)


def test_paper_single_pitch_deviation_is_met_at_two_sigma():
    only = TolerancePreset("t", "scatter only", pin_tangential_sd=get_tolerances("paper")
                           .pin_tangential_sd)
    fp = np.concatenate([u.pin_tangential - np.roll(u.pin_tangential, 1)
                         for u in _units(only, 100, seed=2)])
    inside = float(np.mean(np.abs(fp) <= 0.026e-3))
    # P(|N(0,1)| <= 2) = 0.9545; 4000 correlated-by-pairs samples -> binomial sd ~0.5 %, use 2 %
    assert inside == pytest.approx(0.9545, abs=0.02)


def test_cumulative_series_rms_matches_its_peak_to_peak_reading():
    pp = get_tolerances("paper").lobe_cumulative_pp
    only = TolerancePreset("t", "cumulative only", lobe_cumulative_pp=pp)
    ms = np.mean([np.mean((u.lobe_pitch * G.pin_circle_radius) ** 2)
                  for u in _units(only, 400, seed=4)])
    # E[ms] = (pp / 2√2)²; ms of a 3-term Rayleigh series has relative sd ~0.8, mean of 800
    # discs -> ~3 %; 4 sd = 12 %
    assert ms == pytest.approx((pp / (2 * math.sqrt(2))) ** 2, rel=0.12)


def test_pitch_errors_have_zero_mean():
    u = _units("paper", 1, seed=8)[0]
    assert abs(u.pin_tangential.mean()) < 1e-18
    np.testing.assert_allclose(u.lobe_pitch.mean(axis=1), 0.0, atol=1e-18)


def test_bad_arguments():
    with pytest.raises(ParameterError, match="unknown fault"):
        _units("paper", 1, fault="pin_crack")
    with pytest.raises(ParameterError, match="severity"):
        _units("paper", 1, fault="pin_hole", severity=0.0)
    with pytest.raises(ParameterError, match="unknown tolerance preset"):
        _units("tight", 1)
    with pytest.raises(ParameterError, match="pin_radius_sd"):
        TolerancePreset("t", "mm by mistake", pin_radius_sd=0.005)


def test_presets_round_trip_and_scale():
    assert tolerance_names() == ("paper", "calibrated")
    p = get_tolerances("calibrated")
    assert TolerancePreset.from_dict(json.loads(json.dumps(p.to_dict()))) == p
    assert p.scaled(2.0).disc_runout_tir == 2.0 * p.disc_runout_tir
    with pytest.raises(ParameterError, match="unknown key"):
        TolerancePreset.from_dict({**p.to_dict(), "pin_sd": 1e-6})


def test_disc_pack_correlation():
    kw = dict(lobe_pitch_sd=2e-6, disc_runout_tir=5e-6)
    pack = _units(TolerancePreset("t", "pack", disc_pack_correlation=1.0, **kw), 3, seed=6)
    for u in pack:
        np.testing.assert_array_equal(u.lobe_pitch[0], u.lobe_pitch[1])
        np.testing.assert_array_equal(u.disc_runout[0], u.disc_runout[1])
    half = _units(TolerancePreset("t", "half", disc_pack_correlation=0.5, **kw), 100, seed=6)
    x = np.concatenate([u.lobe_pitch[0] for u in half])
    y = np.concatenate([u.lobe_pitch[1] for u in half])
    # 3900 pairs: the sd of a sample correlation near 0.5 is (1 - 0.25)/sqrt(3900) = 0.012
    assert np.corrcoef(x, y)[0, 1] == pytest.approx(0.5, abs=0.05)


def test_pin_circle_runout_is_a_translation_of_every_pin():
    u = _units(TolerancePreset("t", "circle", pin_circle_runout_tir=10e-6), 1, seed=2)[0]
    ang = 2 * np.pi * np.arange(G.n_pins) / G.n_pins
    x = u.pin_radial * np.cos(ang) - u.pin_tangential * np.sin(ang)
    y = u.pin_radial * np.sin(ang) + u.pin_tangential * np.cos(ang)
    # every pin moved by the same vector (to float rounding)
    assert np.ptp(x) < 1e-18 and np.ptp(y) < 1e-18
