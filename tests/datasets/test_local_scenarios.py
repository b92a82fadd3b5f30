"""Scenario keys of the local faults (issue 11): sizes per class, strict, through to the units."""

import numpy as np
import pytest

from rvfault.datasets.batch import RecordSettings, _unit_errors
from rvfault.datasets.scenario import load_scenario, parse_scenario
from rvfault.errors import ScenarioError

LOCAL = "scenarios/local_faults.toml"
MIXED = "scenarios/mixed_faults.toml"


def test_local_scenario_conditions_and_units():
    sc = load_scenario(LOCAL)
    kinds = {f.kind for f in sc.faults}
    assert kinds == {"healthy", "local"}
    wear = [f for f in sc.faults if f.label == "pin_wear"]
    assert [f.severity for f in wear] == [1.0, 2.0]          # the severity is the size, µm
    settings = RecordSettings.of(sc)
    run = next(r for r in sc.runs if r.fault.label == "lobe_spall")
    u = _unit_errors(settings, run)
    assert u.local_faults[0].kind == "lobe_spall" and u.local_faults[0].size == run.fault.severity
    healthy = next(r for r in sc.runs if r.fault.label == "healthy")
    assert _unit_errors(settings, healthy).local_faults == ()


def test_mixed_scenario_has_local_distributed_and_mixed_conditions():
    sc = load_scenario(MIXED)
    assert {f.kind for f in sc.faults} == {"healthy", "distributed", "local", "mixed"}


def _text(**faults):
    lines = [f"{k} = {v}" for k, v in faults.items()]
    return "\n".join(['name = "t"', 'model = "contact"', 'reducer = "rv81"', "seed = 1",
                      "[faults]", *lines, "[operating]", "speeds_rpm = [1000.0]",
                      "loads = [1.0]", "[record]", "units_per_cell = 1", "duration_s = 0.5",
                      "fs_hz = 10240.0"])


def test_local_sizes_are_strict():
    ok = parse_scenario(_text(classes='["healthy", "pin_missing"]',
                              local_sizes="{ pin_missing = [1.0] }"))
    assert ok.faults[1].sizes == (("pin_missing", 1.0),)
    with pytest.raises(ScenarioError, match="local_sizes.pin_wear"):
        parse_scenario(_text(classes='["pin_missing"]',
                             local_sizes="{ pin_missing = [1.0], pin_wear = [5.0] }"))
    with pytest.raises(ScenarioError, match="local_sizes.lobe_spall"):
        parse_scenario(_text(classes='["lobe_spall"]', local_sizes="{ lobe_spall = [1.0] }"))
    with pytest.raises(ScenarioError, match="local_sizes.pin_wear"):
        parse_scenario(_text(classes='["pin_wear"]'))         # a size is needed
    with pytest.raises(ScenarioError, match="contact"):
        parse_scenario(_text(classes='["pin_wear"]', local_sizes="{ pin_wear = [5.0] }")
                       .replace('model = "contact"', 'model = "paper-linear"')
                       .replace('reducer = "rv81"', 'reducer = "paper"'))
    assert np.isfinite(ok.n_runs)


LOCAL_TINY = """
name = "local_tiny"
model = "contact"
reducer = "rv81"
seed = 77
[faults]
classes = ["healthy", "pin_missing", "crank_bearing_inner"]
combined = [["pin_hole", "lobe_spall"]]
severities = [3.0]
tolerances = "calibrated"
local_sizes = { pin_missing = [1.0], crank_bearing_inner = [500.0], lobe_spall = [800.0] }
[operating]
speeds_rpm = [1500.0]
loads = [1.0]
[record]
units_per_cell = 1
duration_s = 0.3
fs_hz = 10240.0
channels = ["transmission_error", "acc_housing_1"]
[generation]
batch_runs = 2
"""


# worker processes: the dataset again with --jobs 2
@pytest.mark.slow
def test_local_dataset_same_bytes_with_one_or_two_jobs_and_units_in_the_manifest(tmp_path):
    # the local faults' places and slips come from the unit seeds: the shards do not depend on
    # which worker ran which batch; the manifest names each unit's local fault
    import json

    from rvfault.datasets.generation import TABLES, generate

    sc = tmp_path / "local_tiny.toml"
    sc.write_text(LOCAL_TINY, encoding="utf-8")
    generate(sc, tmp_path / "j1", jobs=1, progress=False)
    generate(sc, tmp_path / "j2", jobs=2, progress=False)
    m1 = json.loads((tmp_path / "j1" / "manifest.json").read_text())
    m2 = json.loads((tmp_path / "j2" / "manifest.json").read_text())
    for t in TABLES:
        assert [s["sha256"] for s in m1["shards"][t]] == [s["sha256"] for s in m2["shards"][t]]
    keys = {k for u in m1["units"].values() for k in u if k.startswith("local_")}
    assert keys == {"local_pin_missing", "local_crank_bearing_inner", "local_lobe_spall"}
