"""Scenario keys of issue 22: balanced healthy units and baseline twins of faulted units."""

import numpy as np
import pytest

from rvfault.datasets.scenario import parse_scenario
from rvfault.errors import ScenarioError

BASE = open("scenarios/quickstart.toml").read()


def _with(extra):
    return parse_scenario(BASE.replace('tolerances = "calibrated"',
                                       'tolerances = "calibrated"\n' + extra), "t.toml")


def test_balance_healthy_gives_each_class_as_many_units():
    sc = _with("balance_healthy = true")
    first = sc.runs[:len(sc.faults) * sc.units_per_cell]       # one grid point: every unit
    units = {}
    for r in first:
        units.setdefault(r.fault.label, set()).add(r.unit_id)
    assert {len(v) for v in units.values()} == {4}              # 2 severities x 2 units
    assert len({u for v in units.values() for u in v}) == sum(len(v) for v in units.values())


def test_baselines_are_the_same_units_healthy():
    sc = _with("baselines = 2")
    plain = parse_scenario(BASE, "t.toml")
    assert sc.n_runs == plain.n_runs + 2 * 10 * 2 * 4           # 2 twins x 10 faulted x 2 units
    per = len(sc.faults) * sc.units_per_cell
    first = sc.runs[:per]
    faulted = {r.unit_id for r in first if r.fault.classes}
    healthy = [r for r in first if not r.fault.classes]
    twins = [r for r in healthy if r.unit_id in faulted]
    assert len(twins) == 2 * len(faulted)
    assert {r.fault.label for r in twins} == {"healthy"}
    # the original conditions keep their units (the twins come after them at each grid point)
    p = len(plain.faults) * plain.units_per_cell
    assert [(r.unit_id, r.fault.label) for r in plain.runs[:p]] == \
           [(r.unit_id, r.fault.label) for r in sc.runs[:p]]


def test_twin_draws_the_faulted_units_part_errors_without_the_fault():
    from rvfault.datasets.batch import unit_seed
    from rvfault.dynamics.presets import get_reducer
    from rvfault.dynamics.defects.tolerances import draw_part_errors as draw_unit

    g = get_reducer("rv81").geometry
    rng = lambda: np.random.default_rng(unit_seed(7, 12))           # noqa: E731
    sick = draw_unit(rng(), "calibrated", g, fault="pin_missing", sizes={"pin_missing": 1.0})
    twin = draw_unit(rng(), "calibrated", g, fault="healthy")
    # draw_unit consumes the unit's generator in a fixed order whatever the fault: the twin
    # has every part error of the faulted unit, and no local fault
    for f in ("pin_radial", "pin_tangential", "pin_radius", "lobe_profile", "lobe_pitch",
              "disc_runout", "eccentric_runout", "carrier_hole"):
        np.testing.assert_array_equal(np.asarray(getattr(sick, f)), np.asarray(getattr(twin, f)),
                                      err_msg=f)
    assert sick.local_faults and not twin.local_faults


@pytest.mark.parametrize("value", ["-1", "11", '"yes"', "1.5"])
def test_bad_baselines_refused(value):
    with pytest.raises(ScenarioError, match="faults.baselines"):
        _with(f"baselines = {value}")


def test_balance_healthy_must_be_bool():
    with pytest.raises(ScenarioError, match="balance_healthy"):
        _with("balance_healthy = 1")


def test_shipped_scenarios_balanced_and_long_enough():
    from collections import Counter

    from rvfault.datasets.scenario import load_scenario

    b = load_scenario("scenarios/benchmark.toml")
    per_class = Counter(f.label for f in b.faults)
    assert len(set(per_class.values())) == 1, per_class        # healthy as often as each class
    for name in ("local_faults", "local_monitored"):
        s = load_scenario(f"scenarios/{name}.toml")
        revs = s.duration * min(s.speeds_rpm) / 60 / s.design().geometry.ratio
        assert revs >= 3 - 1e-9, name                           # >= 3 output revolutions
