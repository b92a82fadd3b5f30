"""The healthy-TE machinery and the calibrated preset against the measured reducer.

The TE over one output revolution is quasi-static (the contact model's static solver), so these
tests need no time integration; 256-512 angles per revolution resolve every order checked.
"""

import math

import numpy as np
import pytest

from rvfault.dynamics.checks.calibration import (MEASURED, compare_with_measurement, order_amplitudes,
                                          te_over_revolution, healthy_te_statistics)
from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.presets import get_preset
from rvfault.dynamics.defects.tolerances import TolerancePreset, draw_part_errors

PRESET = get_preset("rv81")
SYSTEM = contact_system(PRESET.design, PRESET.stage)
G = PRESET.design.geometry
LIGHT = 0.05 * PRESET.rated_input_torque


def _te(preset, seed=0, n=256):
    unit = draw_part_errors(np.random.default_rng(seed), preset, G)
    return te_over_revolution(SYSTEM, unit, LIGHT, n)[1]


def test_order_amplitudes_of_a_known_signal():
    th = 2 * np.pi * np.arange(512) / 512
    arcsec = math.radians(1 / 3600)
    te = arcsec * (5 * np.cos(th + 0.3) + 2 * np.sin(78 * th) + 0.5 * np.cos(162 * th))
    a = order_amplitudes(te, (1, 78, 162, 40))
    # exact periodic record: every line is one bin, leakage only at float rounding
    assert a == pytest.approx({1: 5.0, 78: 2.0, 162: 0.5, 40: 0.0}, abs=1e-9)


def test_a_perfect_unit_has_no_geometric_te():
    _, te = te_over_revolution(SYSTEM, None, LIGHT, 256)
    # the only ripple is the stiffness variation of the loaded set at 5 % load: well below
    # the 1 arcsec lines of a real unit
    assert np.ptp(te) * 180 / math.pi * 3600 < 0.2


def test_pin_errors_only_give_even_multiples_of_z_g():
    # both discs see the same pins half an orbit apart: odd multiples of 39 cancel
    a = order_amplitudes(_te(TolerancePreset("p", "pins", pin_tangential_sd=3e-6)),
                         (39, 40, 78, 80))
    assert a[78] > 10 * max(a[39], a[40], a[80])


def test_lobe_errors_of_one_disc_give_z_p():
    only_disc0 = TolerancePreset("l", "lobes", lobe_cumulative_pp=10e-6)
    unit = draw_part_errors(np.random.default_rng(3), only_disc0, G)
    unit = unit.replace(lobe_pitch=unit.lobe_pitch * np.array([[1.0], [0.0]]))
    a = order_amplitudes(te_over_revolution(SYSTEM, unit, LIGHT, 256)[1], (39, 40, 78))
    assert a[40] > 10 * max(a[39], a[78])


def test_pack_ground_discs_cancel_the_lobe_order():
    kw = dict(lobe_cumulative_pp=10e-6, disc_runout_tir=3e-6)
    own = order_amplitudes(_te(TolerancePreset("a", "own", **kw), seed=4), (40,))[40]
    pack = order_amplitudes(_te(TolerancePreset("b", "pack", disc_pack_correlation=1.0, **kw),
                                seed=4), (40,))[40]
    # identical discs on eccentrics 180° apart: the first lobe harmonic cancels in the output
    assert pack < 0.2 * own


@pytest.mark.slow
def test_calibrated_units_meet_the_cycloid_line_target():
    st = healthy_te_statistics(tolerances="calibrated", n_units=6, n_angles=512, seed=7)
    rows = {r["quantity"]: r for r in compare_with_measurement(st)}
    # the fit targets the 39/40 geometric mean of 20 units; 6 other units scatter by ~±35 %
    # (unit-to-unit sd of the lines ~60 %, /sqrt(6)), so the factor-2 acceptance band holds
    assert st["geomean_39_40"] == pytest.approx(MEASURED.line_target, rel=0.5)
    assert rows["order 39 [arcsec]"]["ok"] and rows["order 40 [arcsec]"]["ok"]
    # the whole TE stays below the measurement: its order-1 line is not in the geometry
    assert st["mean"]["rms"] < MEASURED.rms and st["mean"]["order_1"] < MEASURED.order1


def test_the_spectrum_is_made_of_the_geometric_order_families():
    # orders m·39 + n·40 (pin and lobe families, their harmonics and combination tones such as
    # 81 = 3·40 − 39) against the orders between the clusters (8-32, 47-72), which no pattern
    # of the geometry feeds: the families stand out by an order of magnitude in the mean spectrum
    spectra = []
    for seed in range(4):
        te = _te("calibrated", seed=seed, n=512) * 180 / math.pi * 3600
        spectra.append(np.abs(np.fft.rfft(te - te.mean())) * 2 / te.size)
    a = np.mean(spectra, axis=0)
    family = a[[39, 40, 78, 80, 81]].mean()
    between = np.median(a[list(range(8, 33)) + list(range(47, 73))])
    assert family > 4 * between


@pytest.mark.slow
def test_quasi_static_te_equals_the_dynamic_te_at_the_measured_speed():
    # issue 10: the fault response is quasi-static; here the dynamic contact solver at the
    # measured 1500 rpm over one output revolution against the static sweep, same unit
    from rvfault.dynamics.checks.calibration import te_summary
    from rvfault.dynamics.contact.solver import simulate_contact

    unit = draw_part_errors(np.random.default_rng(0), "calibrated", G)
    omega = 1500 * 2 * math.pi / 60
    rev = 2 * math.pi * G.ratio / omega
    r = simulate_contact(system=SYSTEM, input_torque=LIGHT, errors=[unit], duration=rev,
                         fs=4096 / rev, input_speed=omega, channels=("transmission_error",))
    dyn = te_summary(r.transmission_error[0, 0, :4096:8])              # 512 samples, one rev
    sta = te_summary(te_over_revolution(SYSTEM, unit, LIGHT, 512)[1])
    # the lowest mode (1.66 kHz) is 66x above order 81 (25 Hz at 1500 rpm), the highest line:
    # dynamic amplification ~(f/f_n)² = 2e-4; 3 % covers the start-up transient and sampling
    for key in ("rms", "order_1", "order_39", "order_78"):
        assert dyn[key] == pytest.approx(sta[key], rel=0.03), key
