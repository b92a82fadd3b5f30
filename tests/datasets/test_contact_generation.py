"""Datasets on the contact model (issue 10): scenario keys, determinism, runs columns, physics.

The dataset of these tests is chosen so that its records are exactly one output revolution
long: rv81 (ratio 81) at 1944 rpm has f_H = 1944/60/81 = 0.4 Hz, and 2.5 s at 10240 Hz are
25600 samples = 1/f_H. The steady-state response of a unit at constant speed and load repeats
once per output revolution (every rigid angle does: 81 input, 40 crank and z_s·81 mesh periods
per output revolution are whole numbers), so a rectangular-window DFT of a record puts output
order k exactly on bin k, with no leakage between the pin family (orders m·z_g: 39, 78, 117)
and the lobe family (orders m·z_p: 40, 80, 120) one bin away.
"""

import json

import numpy as np
import pytest

from rvfault.datasets.generation import TABLES, generate
from rvfault.datasets.scenario import parse_scenario
from rvfault.errors import ScenarioError

CONTACT = """
name = "contact"
model = "contact"
reducer = "rv81"
seed = 2026
[faults]
classes = ["healthy", "pin_hole"]
severities = [6.0]
tolerances = "calibrated"
[operating]
speeds_rpm = [1944.0]
loads = [1.0]
[record]
units_per_cell = 1
duration_s = 2.5
fs_hz = 10240.0
channels = ["transmission_error", "acc_housing_1"]
[generation]
batch_runs = 1
spectrum_max_hz = 2000.0
"""

Z_P, Z_G = 40, 39


def shard_hashes(out):
    m = json.loads((out / "manifest.json").read_text())
    return {t: [(s["path"], s["sha256"]) for s in m["shards"][t]] for t in TABLES}


@pytest.fixture(scope="module")
def contact_dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("contact")
    sc = root / "contact.toml"
    sc.write_text(CONTACT, encoding="utf-8")
    generate(sc, root / "j1", jobs=1, progress=False)
    return root, sc


@pytest.mark.slow
def test_contact_dataset_is_the_same_with_one_or_two_jobs(contact_dataset):
    root, sc = contact_dataset
    generate(sc, root / "j2", jobs=2, progress=False)
    assert shard_hashes(root / "j1") == shard_hashes(root / "j2")


@pytest.mark.slow
def test_contact_signals_do_not_depend_on_the_batch_size(contact_dataset):
    # a batch shares only functions of the rigid angles (pin geometry, mesh stiffness) and, for
    # the period correction, the batch's load, which is one here: runs do not interact, so a
    # run simulated with another equals the run alone up to the rounding of the stored float32
    # samples (measured: the TE bit-identical; the housing acceleration, whose transfer path
    # works on batch-shaped arrays, 1 ulp of float32 in 9 % of one run's samples, 2.6e-8 of its
    # scale; batch_runs is part of the scenario, so a scenario's bytes stay deterministic)
    import pandas as pd

    root, sc = contact_dataset
    sc2 = root / "contact_b2.toml"
    sc2.write_text(CONTACT.replace("batch_runs = 1", "batch_runs = 2"), encoding="utf-8")
    generate(sc2, root / "b2", jobs=1, progress=False)
    key = ["run_id", "channel"]
    a = pd.read_parquet(root / "j1" / "signals").sort_values(key).reset_index(drop=True)
    b = pd.read_parquet(root / "b2" / "signals").sort_values(key).reset_index(drop=True)
    assert len(a) == len(b) == 4 and a[key].equals(b[key])
    for x, y in zip(a["values"], b["values"]):
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        # 2 ulp of float32 (1.2e-7) relative to the channel's scale
        np.testing.assert_allclose(x, y, rtol=0, atol=2.5e-7 * np.abs(y).max())


def test_runs_table_has_the_contact_columns_in_range(contact_dataset):
    import pandas as pd

    root, _ = contact_dataset
    runs = pd.read_parquet(root / "j1" / "runs").sort_values("run_id")
    assert set(runs["model"]) == {"contact"} and set(runs["reducer"]) == {"rv81"}
    assert set(runs["tolerances"]) == {"calibrated"}
    for k in (1, 2):
        lift = runs[f"liftoff_disc{k}"]
        pmin, pmean = runs[f"loaded_pins_min_disc{k}"], runs[f"loaded_pins_mean_disc{k}"]
        assert ((lift >= 0) & (lift <= 1)).all()
        assert ((pmin >= 1) & (pmin <= pmean) & (pmean <= Z_P)).all()
    # at rated load a healthy calibrated unit (µm errors against the profile modification's
    # clearance) keeps pins in contact on both discs at every step
    healthy = runs[runs["label"] == "healthy"]
    assert (healthy[["liftoff_disc1", "liftoff_disc2"]].to_numpy() == 0).all()
    # the paper-linear error columns do not apply to the contact model
    assert runs["delta_carrier_hole_disc1_m"].isna().all()
    m = json.loads((root / "j1" / "manifest.json").read_text())
    assert m["model"] == "contact" and m["reducer"] == "rv81"
    assert m["tolerances"]["name"] == "calibrated"
    assert sorted(m["units"]) == ["0", "1"]
    # the pin_hole unit (unit 1) is inspected with a larger pin pitch error than the healthy one
    assert m["units"]["1"]["pin_single_pitch_max"] > m["units"]["0"]["pin_single_pitch_max"]


def _order_amplitudes(te: np.ndarray) -> np.ndarray:
    """Amplitude of output order k at index k (te is exactly one output revolution)."""
    n = te.size
    return 2.0 * np.abs(np.fft.rfft(te - te.mean())) / n


def test_pin_hole_raises_the_pin_order_family_in_the_transmission_error(contact_dataset):
    from rvfault.datasets.reader import load

    root, _ = contact_dataset
    d = load(root / "j1")
    te = np.asarray(d.signals[:, list(d.channels).index("transmission_error")], dtype=float)
    labels = list(d.labels)
    assert te.shape[1] == 25600                      # one output revolution (module docstring)
    amp = {lab: _order_amplitudes(x) for lab, x in zip(labels, te)}
    pin = [Z_G, 2 * Z_G, 3 * Z_G]                    # pins fixed in the housing: m z_g f_H
    lobe = [Z_P, 2 * Z_P, 3 * Z_P]                   # lobes on the disc: m z_p f_H
    energy = {lab: {"pin": float(np.sum(a[pin] ** 2)), "lobe": float(np.sum(a[lobe] ** 2))}
              for lab, a in amp.items()}
    # 6x the pin part's size: its lines grow ~6x in amplitude (36x in energy) where the pin
    # errors dominate them; the healthy unit's other parts differ (another seed), so ask for
    # a factor 4 in energy (2x in amplitude) only
    assert energy["pin_hole"]["pin"] > 4 * energy["healthy"]["pin"], energy
    # ... and the pin family gains much more than the lobe family (which the pins only touch
    # through the shared contact): the signature is selective
    gain_pin = energy["pin_hole"]["pin"] / energy["healthy"]["pin"]
    gain_lobe = energy["pin_hole"]["lobe"] / energy["healthy"]["lobe"]
    assert gain_pin > 2 * gain_lobe, (gain_pin, gain_lobe)


@pytest.mark.parametrize("edit, key, words", [
    (('model = "contact"', 'model = "linear"'), "model", "contact"),
    (('tolerances = "calibrated"', 'tolerances = "tight"'), "faults.tolerances", "calibrated"),
    (('model = "contact"', 'model = "paper-linear"'), "faults.tolerances", "applies to model"),
    (('severities = [6.0]', 'severities = [60.0]'), "faults.severities", "50"),
    (('[record]\n', '[record]\npin_ripple = [0.02, 0.01]\n'), "record.pin_ripple",
     "was removed"),
    (('seed = 2026\n', 'seed = 2026\npin_ripple = [0.02, 0.01]\n'), "pin_ripple",
     "was removed"),
])
def test_scenario_key_errors_name_the_key(edit, key, words):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(CONTACT.replace(*edit), "c.toml")
    assert f"c.toml: {key}" in str(info.value) and words in str(info.value)


def test_model_defaults_and_severity_meaning():
    s = parse_scenario(CONTACT.replace('model = "contact"\n', "").replace(
        'tolerances = "calibrated"\n', ""))
    assert s.model == "contact" and s.tolerances == "calibrated"     # rv81 default
    p = parse_scenario(CONTACT.replace('reducer = "rv81"', 'reducer = "paper"').replace(
        'tolerances = "calibrated"\n', ""))
    assert p.tolerances == "paper"                                    # paper reducer default
    assert p.rated_torque == pytest.approx(10.337, abs=1e-3)
    assert s.rated_torque == pytest.approx(412 / 81, rel=1e-3)        # rv81 preset
    # 10x is a valid contact severity (preset multiples up to 50) but puts the paper's
    # typical δ above 1 mm in the paper-linear model
    parse_scenario(CONTACT.replace("[6.0]", "[10.0]"))
    lin = CONTACT.replace('model = "contact"', 'model = "paper-linear"').replace(
        'tolerances = "calibrated"\n', "")
    with pytest.raises(ScenarioError, match="faults.severities"):
        parse_scenario(lin.replace("[6.0]", "[10.0]"))
    runs = parse_scenario(CONTACT).runs
    assert {(r.model, r.reducer, r.tolerances) for r in runs} == {("contact", "rv81",
                                                                   "calibrated")}
