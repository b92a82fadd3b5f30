"""rvfault validate's contact-model checks: computed values, ranges and verdicts."""

import pytest

from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.contact.statics import stiffness_report
from rvfault.dynamics.presets import get_preset
from rvfault.dynamics.checks.validation import CONTACT_CHECK_KEYS, contact_checks, format_contact_checks
from rvfault.errors import ParameterError


@pytest.fixture(scope="module")
def checks():
    return contact_checks(n_units=2, n_angles=256)


def test_every_key_has_a_value_a_range_and_a_consistent_verdict(checks):
    for key in CONTACT_CHECK_KEYS:
        c = checks[key]
        lo, hi = c["range"]
        inside = (lo is None or c["value"] >= lo) and (hi is None or c["value"] <= hi)
        assert c["ok"] is inside, key
    assert "rigidity_nm_per_arcmin" in format_contact_checks(checks)


def test_values_are_those_of_the_static_sweep(checks):
    p = get_preset("rv81")
    rep = stiffness_report(contact_system(p.design, p.stage), rated_input_torque=p.rated_input_torque,
                           n_angles=16)
    assert checks["rigidity_nm_per_arcmin"]["value"] == rep["rigidity_nm_per_arcmin"]
    assert checks["lost_motion_frictionless_arcmin"]["value"] == rep["lost_motion_arcmin"]
    # with friction the lost motion is read off the hysteresis curve's mid-line: the pins'
    # friction moves both branches alike, so the mid-line stays the frictionless one
    assert checks["lost_motion_arcmin"]["value"] == pytest.approx(rep["lost_motion_arcmin"],
                                                                  rel=0.02)
    assert checks["rigidity_nm_per_arcmin"]["range"] == list(p.catalogue.rigidity_range)


def test_rv81_meets_its_catalogue(checks):
    # rigidity 105 N·m/arcmin in 39-130, lost motion 0.87 <= 1.0 arcmin, 10.9 pins in 10-20,
    # efficiency 0.88 in 0.70-0.90 (quasi-static), falling with speed
    for key in ("rigidity_nm_per_arcmin", "lost_motion_arcmin", "loaded_pins_mean",
                "efficiency_rated", "hysteresis_loss_arcmin", "efficiency_by_speed"):
        assert checks[key]["ok"], key


def test_the_dynamic_efficiency_is_the_quasi_static_one(checks):
    # the same friction terms in the equations of motion: a perfect unit's steady running gives
    # the quasi-static efficiency to the vibration's extra slip and the one-step lag of the
    # bearing moments (measured 4e-5; 1e-3 is a tenth of a percent point of efficiency), and
    # the integration conserves energy: P_in = P_out + Σ losses to 1e-3 of the losses
    dyn, st = checks["efficiency_rated_dynamic"], checks["efficiency_rated"]
    assert dyn["ok"] and abs(dyn["value"] - st["value"]) < 1e-3, (dyn["value"], st["value"])
    assert abs(dyn["power_balance"]) < 1e-3, dyn["power_balance"]
    assert f"{dyn['power_balance']:+.1e}" in dyn["note"]           # the note quotes it


def test_the_curve_carries_the_figures_its_rows_read_off_it(checks):
    # validate --plot annotates the curve with these figures: the same numbers as the rows
    fig = checks["hysteresis_curve"]["figures"]
    assert fig["lost_motion_arcmin"] == checks["lost_motion_arcmin"]["value"]
    assert fig["hysteresis_loss_arcmin"] == checks["hysteresis_loss_arcmin"]["value"]


def test_a_preset_without_catalogue_is_refused():
    with pytest.raises(ParameterError, match="no catalogue"):
        contact_checks(reducer="paper", n_units=1)
