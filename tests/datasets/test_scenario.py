"""Strict scenario loading, the shipped scenarios, run grid, batches and seeds."""

from pathlib import Path

import numpy as np
import pytest

from rvfault.errors import ScenarioError
from rvfault.datasets.scenario import load_scenario, parse_scenario

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"

BASE = """
name = "t"
seed = 1
model = "paper-linear"
[faults]
classes = ["healthy", "pin_hole"]
severities = [2.0, 4.0]
[operating]
speeds_rpm = [1000.0, 1515.0]
loads = [0.5, 1.0]
[record]
units_per_cell = 3
duration_s = 0.5
fs_hz = 12800.0
[generation]
batch_runs = 5
"""


def test_shipped_scenarios_load_and_meet_the_issue():
    q = load_scenario(SCENARIOS / "quickstart.toml")
    classes = {"healthy", "pin_hole", "cycloid_pitch", "cycloid_runout", "carrier_hole",
               "bearing_runout"}
    assert {c for f in q.faults for c in (f.classes or ("healthy",))} == classes
    p = load_scenario(SCENARIOS / "paper.toml")
    assert p.speeds_rpm == (1515.0,) and p.input_torques == pytest.approx((10.337,), abs=1e-3)
    b = load_scenario(SCENARIOS / "benchmark.toml")
    assert {c for f in b.faults for c in (f.classes or ("healthy",))} == classes
    assert len({f.severity for f in b.faults if f.classes}) >= 3
    assert len(b.speeds_rpm) >= 3 and len(b.input_torques) >= 3 and b.units_per_cell >= 10
    # issue 10: contact model on the ratio-81 preset with the calibrated tolerances
    for sc in (q, b):
        assert (sc.model, sc.reducer, sc.tolerances) == ("contact", "rv81", "calibrated")
    assert p.model == "paper-linear" and p.reducer == "paper"
    # the pin (z_g f_H) and lobe (z_p f_H) lines, f_H apart, are >= 2.5 Hann bins apart at
    # the lowest speed (a 3.7 dB dip between them; benchmark.toml): f_H = rpm/60/ratio
    ratio = b.design().geometry.ratio
    assert b.duration * min(b.speeds_rpm) / 60 / ratio >= 2.5 - 1e-9
    assert b.n_runs * b.duration <= 20000                # run-second budget of the benchmark


def test_grid_units_batches_and_seeds():
    s = parse_scenario(BASE)
    n_faults = 1 + 2                      # healthy + pin_hole at 2 severities
    assert s.n_runs == n_faults * 3 * 2 * 2
    # a unit is run at every grid point, with one fault condition
    by_unit = {}
    for r in s.runs:
        by_unit.setdefault(r.unit_id, set()).add((r.condition_id, r.fault.label,
                                                  r.fault.severity))
    assert len(by_unit) == n_faults * 3
    assert all(len(v) == 4 and len({x[1:] for x in v}) == 1 for v in by_unit.values())
    batches = s.batches()
    assert sorted(i for b in batches for i in b) == list(range(s.n_runs))
    for b in batches:
        assert len(b) <= 5 and len({s.runs[i].speed_rpm for i in b}) == 1
    from rvfault.datasets.generation import run_seed

    child = np.random.SeedSequence(1).spawn(s.n_runs)[7]
    assert run_seed(1, 7).generate_state(4).tolist() == child.generate_state(4).tolist()


@pytest.mark.parametrize("edit, key", [
    (("[record]", "[record]\ncolour = 1"), "record.colour"),
    (("seed = 1", "seed = 1\nbogus = 2"), "bogus"),
    (("units_per_cell = 3", "units_per_cell = \"3\""), "record.units_per_cell"),
    (("units_per_cell = 3", "units_per_cell = 0"), "record.units_per_cell"),
    (("severities = [2.0, 4.0]", "severities = [2.0, 60.0]"), "faults.severities"),
    (("classes = [\"healthy\", \"pin_hole\"]", "classes = [\"healthy\", \"crack\"]"),
     "faults.classes"),
    (("loads = [0.5, 1.0]", "loads = [0.5, -1.0]"), "operating.loads"),
    (("duration_s = 0.5", "duration_s = 0.5\noutput_revolutions = 1.0"), "record.duration_s"),
    (("fs_hz = 12800.0", "fs_hz = 2000.0"), "record.fs_hz"),
    (("batch_runs = 5", "batch_runs = 5\nspectrum_max_hz = 99999.0"),
     "generation.spectrum_max_hz"),
    (("name = \"t\"", "name = \"a b\""), "name"),
])
def test_strict_errors_name_file_key_and_fix(edit, key):
    text = BASE.replace(*edit)
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, "my.toml")
    msg = str(info.value)
    assert msg.startswith("my.toml: ") and key in msg and "fix:" in msg


def test_fs_below_mesh_harmonics_says_what_rate_is_needed():
    with pytest.raises(ScenarioError, match=r"fs_hz >= \d+"):
        parse_scenario(BASE.replace("fs_hz = 12800.0", "fs_hz = 12800.0\nmesh_harmonics = 12"),
                       "x.toml")


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = ", encoding="utf-8")
    with pytest.raises(ScenarioError, match="bad.toml: TOML syntax"):
        load_scenario(bad)


def test_output_revolutions_sets_the_duration_at_the_lowest_speed():
    s = parse_scenario(BASE.replace("duration_s = 0.5", "output_revolutions = 2.0"))
    assert s.duration == pytest.approx(2.0 / (1000.0 / 60 / 121))


def test_the_contact_solver_step_is_a_scenario_key():
    # record.solver_max_step_us reaches the rig as seconds, and sets the Newmark substeps:
    # at fs = 12800 Hz the contact grid is 25600 Hz, so 12.5 µs needs ceil(3.125) = 4 steps
    # per grid sample and the default 25 µs ceil(1.5625) = 2
    from rvfault.datasets.batch import RecordSettings
    from rvfault.dynamics.contact.model import contact_system
    from rvfault.dynamics.presets import get_preset
    from rvfault.rig.record import contact_timing

    contact = BASE.replace('model = "paper-linear"', 'model = "contact"\nreducer = "rv81"')
    sc = parse_scenario(contact.replace("[record]\n", "[record]\nsolver_max_step_us = 12.5\n"))
    assert sc.solver_max_step == pytest.approx(12.5e-6)
    assert RecordSettings.of(sc).solver_max_step == pytest.approx(12.5e-6)
    assert parse_scenario(contact).solver_max_step is None
    system = contact_system(get_preset("rv81").design, get_preset("rv81").stage)
    assert contact_timing(system, 5.0, 0.1, 12800.0, 12.5e-6)[4] == 4
    assert contact_timing(system, 5.0, 0.1, 12800.0)[4] == 2
    with pytest.raises(ScenarioError, match=r"record\.solver_max_step_us: only applies"):
        parse_scenario(BASE.replace("[record]\n", "[record]\nsolver_max_step_us = 12.5\n"))
    with pytest.raises(ScenarioError, match=r"record\.solver_max_step_us"):
        parse_scenario(contact.replace("[record]\n", "[record]\nsolver_max_step_us = 0.1\n"))


def test_liftoff_substeps_is_a_contact_scenario_key():
    from rvfault.datasets.batch import RecordSettings

    contact = BASE.replace('model = "paper-linear"', 'model = "contact"\nreducer = "rv81"')
    sc = parse_scenario(contact.replace("[record]\n", "[record]\nliftoff_substeps = 16\n"))
    assert sc.liftoff_substeps == 16 and RecordSettings.of(sc).liftoff_substeps == 16
    assert parse_scenario(contact).liftoff_substeps is None
    with pytest.raises(ScenarioError, match=r"record\.liftoff_substeps: only applies"):
        parse_scenario(BASE.replace("[record]\n", "[record]\nliftoff_substeps = 16\n"))
    for bad in ("2", "100", "8.5"):
        with pytest.raises(ScenarioError, match=r"record\.liftoff_substeps"):
            parse_scenario(contact.replace("[record]\n", f"[record]\nliftoff_substeps = {bad}\n"))
