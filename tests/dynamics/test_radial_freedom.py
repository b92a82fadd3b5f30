"""Issue 20: the discs float on their bearings; the stiffness budget; healthy units not pinched."""

import numpy as np
import pytest

from rvfault.dynamics.contact.budget import stiffness_budget
from rvfault.dynamics.contact.grading import assembled_unit, design_lost_motion, lost_motion
from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.contact.statics import static_state, static_sweep, stiffness_report
from rvfault.dynamics.defects.tolerances import draw_part_errors, get_tolerances
from rvfault.dynamics.defects.unit_errors import UnitErrors
from rvfault.dynamics.presets import get_preset, rv81_crank_path

P = get_preset("rv81")
SYS = contact_system(P.design, P.stage)
G = SYS.geometry
T_RATED = P.rated_input_torque
ZERO = UnitErrors.zero_for(G)
#: 20 input angles over one pin pass (the disc turns one pin pitch against the housing)
PASS = (np.arange(20) + 0.5) / 20 * 2 * np.pi * G.ratio / G.n_pins


def _pin_sum(unit, load=0.25):
    return float(static_sweep(SYS, [load * T_RATED], PASS, unit)["pin_force_sum"].sum(-1).mean())


def test_a_perfect_disc_stays_on_its_orbit_up_to_its_bearings_deflection():
    # zero errors: the disc leaves its eccentric orbit only by the elastic deflection of its
    # radial elements under the pins' radial load, u = −P / Σ k_rad (force balance of the radial
    # coordinate; rounding and the Newton tolerance: 1e-9), and no back-flank pin touches
    for angle in (0.0, 0.7):
        st = static_state(SYS, 0.25 * T_RATED, angle, ZERO)
        k_rad = SYS.radial_stiffness.sum()
        np.testing.assert_allclose(st.radial, -st.radial_force / k_rad, rtol=1e-9)
        assert np.all(np.abs(st.radial) < 1e-6)            # a fraction of the 5 µm clearance
    sw = static_sweep(SYS, [0.25 * T_RATED, T_RATED], PASS, ZERO)
    assert sw["backflank_pins"].max() == 0


def test_a_radially_displaced_crank_bore_moves_the_disc_not_only_the_pins():
    # every crank's eccentric under disc 1 displaced 3 µm outward (eccentric_runout x, the
    # crank frame's radial axis): the disc follows its bearings (measured 2.85 µm of the 3;
    # the rest is the pins' share, at 10 % load few pins engage), and the pins' force sum
    # changes by 4 % (measured), where a disc that must follow its eccentrics rigidly would
    # press the pins by the whole 3 µm
    base = static_state(SYS, 0.1 * T_RATED, 0.3, ZERO)
    ecc = np.zeros((G.n_cranks, G.n_discs, 2))
    ecc[:, 0, 0] = 3e-6
    st = static_state(SYS, 0.1 * T_RATED, 0.3, ZERO.replace(eccentric_runout=ecc))
    assert st.radial[0] - base.radial[0] > 0.8 * 3e-6
    assert abs(st.radial[1] - base.radial[1]) < 0.05 * 3e-6       # the other disc stays
    assert abs(st.forces.sum() / base.forces.sum() - 1.0) < 0.10


def test_healthy_units_are_not_pinched():
    # selective assembly (the calibrated tolerances fit the pins in 1 µm grades to the design's
    # lost motion), on a unit of twice the calibrated tolerances so that it is pinched as
    # drawn (seed 11: 6.29x the perfect unit's pin-force sum at 25 % load, lost motion 0.24
    # arcmin): graded (−10 µm, measured) its pin-force sum is within 1.5x the perfect unit's
    # (measured 1.06), no back-flank pin is pressed, and its lost motion is the design's 0.87
    # arcmin (measured 0.91) within one grade's step (about 0.15 arcmin = 4.4e-5 rad)
    tol = get_tolerances("calibrated").scaled(2.0, name="calibrated x2")
    drawn = draw_part_errors(np.random.default_rng(11), tol, G)
    built = assembled_unit(SYS, drawn, T_RATED, tol)
    perfect = _pin_sum(ZERO)
    assert _pin_sum(drawn) > 3.0 * perfect
    assert _pin_sum(built) < 1.5 * perfect
    assert static_sweep(SYS, [0.25 * T_RATED], PASS, built)["backflank_pins"].max() == 0
    target = design_lost_motion(SYS, T_RATED)
    assert abs(lost_motion(SYS, T_RATED, built) - target) < 4.4e-5
    assert abs(lost_motion(SYS, T_RATED, drawn) - target) > 1.5e-4


def test_calibrated_healthy_units_run_at_the_perfect_units_pin_load():
    # the figure rvfault validate reports: median over 8 calibrated healthy units of the pin-force
    # sum at 25 % load over the perfect unit's within 1.5 (issue 20; measured 1.06)
    from rvfault.dynamics.contact.preload import pin_preload

    rep = pin_preload(SYS, T_RATED, n_units=8)
    assert rep["healthy_pin_force_ratio"] < 1.5
    assert rep["healthy_backflank_pins"] < 0.5


def test_grading_leaves_a_perfect_unit_alone():
    assert assembled_unit(SYS, ZERO, T_RATED, get_tolerances("calibrated")) is ZERO


def test_the_budget_shares_sum_to_one_and_give_the_rigidity():
    # energy shares of a linear system under a unit output torque sum to one exactly (rounding
    # 1e-12); the tangent rigidity at rated load equals the secant slope of the static sweep
    # between 50 and 100 % to 1 % (the pins' stiffening between the two loads)
    b = stiffness_budget(SYS, T_RATED, rv81_crank_path(), n_angles=8)
    assert sum(r["share"] for r in b["rows"]) == pytest.approx(1.0, abs=1e-12)
    assert all(r["share"] >= -1e-12 for r in b["rows"])
    rep = stiffness_report(SYS, T_RATED, n_angles=16)
    assert b["rigidity_nm_per_arcmin"] == pytest.approx(rep["rigidity_nm_per_arcmin"], rel=0.01)
    fitted = [r for r in b["rows"] if r["fitted"]]
    assert [r["element"] for r in fitted] == ["unattributed (fitted)"]


def test_the_crank_path_in_series_is_the_fitted_linear_element():
    # the parts of the rv81 crank path (support bearing, bending, pillars, the fitted rest) in
    # series give the linear model's single carrier_bearing element (rounding: 1e-12), so the
    # paper-linear rv81 and the contact model's torque path agree
    parts = rv81_crank_path()
    series = 1.0 / sum(1.0 / k for k, _ in parts.values())
    assert series == pytest.approx(P.design.stiffness.carrier_bearing, rel=1e-12)
    # and the radial path leaves the carrier out: stiffer than the torque path
    assert min(SYS.radial_stiffness) > 5 * max(SYS.rotation_stiffness)


def test_the_pairwise_fallback_of_the_batch_statics_gives_the_same_states():
    # static_coordinates solves a batch at once and falls back to solving each (run, angle)
    # alone (with the load continuation) where the batch Newton does not settle; forced here by
    # a one-iteration limit, both paths give the same states (Newton tolerance 1e-12: 1e-10)
    from rvfault.dynamics.contact.errors import pack_errors
    from rvfault.dynamics.contact.statics import static_coordinates

    tol = get_tolerances("calibrated")
    err = pack_errors([draw_part_errors(np.random.default_rng(k), tol, G) for k in range(3)], G)
    T = np.full(3, 0.25 * T_RATED)
    th = np.array([0.0, 0.3])
    a = static_coordinates(SYS, T, th, err)
    b = static_coordinates(SYS, T, th, err, max_iter=1)
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-10 * np.abs(a).max())
