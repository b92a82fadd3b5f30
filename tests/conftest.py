"""Fixtures shared by the test tree.

``tiny_dataset`` is one small generated dataset (2 fault conditions x 2 units x 2 loads = 8 runs
of 0.25 s at 8192 Hz), generated once per test session for every test that only reads one.
"""

import pytest

#: The scenario of ``tiny_dataset``; tests that need other runs edit a copy of this text.
TINY_SCENARIO = """
name = "tiny"
seed = 11
model = "paper-linear"
[faults]
classes = ["healthy", "cycloid_runout"]
severities = [3.0]
[operating]
speeds_rpm = [1515.0]
loads = [0.5, 1.0]
[record]
units_per_cell = 2
duration_s = 0.25
fs_hz = 8192.0
channels = ["acc_housing_1", "transmission_error", "keyphase_input"]
[generation]
batch_runs = 3
spectrum_max_hz = 1500.0
"""


@pytest.fixture(scope="session")
def tiny_scenario_text():
    """The TOML text of :func:`tiny_dataset`."""
    return TINY_SCENARIO


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory, tiny_scenario_text):
    """Directory of the generated tiny dataset (read only: copy it before changing it)."""
    from rvfault.datasets.generation import generate

    root = tmp_path_factory.mktemp("tiny")
    sc = root / "tiny.toml"
    sc.write_text(tiny_scenario_text, encoding="utf-8")
    out = root / "out"
    generate(sc, out, progress=False)
    return out


#: A tiny profile dataset (issue 12): 2 classes x 2 units x 2 profiles, 0.7 s records.
TINY_PROFILE_SCENARIO = """
name = "tiny_profile"
seed = 3
reducer = "rv81"
[faults]
classes = ["healthy", "pin_hole"]
severities = [6.0]
[operating]
profiles = ["cruise", "move"]
[profile.cruise]
segments = [{kind = "constant", speed_deg_s = 90.0, duration_s = 0.7}]
[profile.move]
segments = [
  {kind = "s_curve", angle_deg = 45.0, max_speed_deg_s = 90.0, max_acceleration_deg_s2 = 600.0, max_jerk_deg_s3 = 6000.0},
  {kind = "dwell", duration_s = 0.1},
]
[load.arm]
mass_kg = 20.0
arm_m = 0.4
angle_offset_deg = 20.0
[record]
units_per_cell = 2
fs_hz = 10240.0
channels = ["acc_housing_1", "transmission_error", "output_angle", "input_speed",
            "input_speed_command", "motor_current"]
[generation]
batch_runs = 4
spectrum_max_hz = 2000.0
"""


@pytest.fixture(scope="session")
def tiny_profile_dataset(tmp_path_factory):
    """Directory of the generated tiny profile dataset (read only)."""
    from rvfault.datasets.generation import generate
    from rvfault.datasets.scenario import parse_scenario

    out = tmp_path_factory.mktemp("tiny_profile") / "out"
    generate(parse_scenario(TINY_PROFILE_SCENARIO), out)
    return out
