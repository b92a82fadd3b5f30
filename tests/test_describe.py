"""``rvfault describe`` and the dataset card: one summary, counts from the runs table."""

import json
import math

import pandas as pd
import pytest

from rvfault.cli import main
from rvfault.datasets import hub
from rvfault.datasets.describe import describe, format_description, write_card


@pytest.fixture(scope="module")
def summary(tiny_dataset):
    return describe(tiny_dataset)


def test_counts_are_those_of_the_runs_table(tiny_dataset, summary):
    runs = pd.read_parquet(tiny_dataset / "runs")
    assert sum(c["runs"] for c in summary["cells"]) == len(runs) == summary["n_runs"]
    for c in summary["cells"]:
        sel = runs[(runs.label == c["label"]) & (runs.severity == c["severity"])
                   & (runs.speed_rpm == c["speed_rpm"])
                   & (runs.load_fraction == c["load_fraction"])]
        assert c["runs"] == len(sel) and c["units"] == sel.unit_id.nunique()
    # class order is the fault catalogue's: healthy first
    assert summary["class_names"] == ["healthy", "cycloid_runout"]
    assert [c["name"] for c in summary["channels"]] == ["acc_housing_1", "transmission_error",
                                                        "keyphase_input"]
    assert [c["spectra"] for c in summary["channels"]] == [True, True, False]


def test_record_resolution_and_keyphase(summary):
    # 0.25 s at 1515 rpm on the paper's reducer (ratio 121): 25.25 Hz input, 6.31 pulses of
    # keyphase_input a record; f_H = 0.2087 Hz, 0.052 output revolutions: no sideband of the
    # cycloid mesh is outside its carrier's band of 1 % + 2 lines of 4 Hz
    (r,) = summary["resolution"]
    assert r["keyphase_pulses"]["keyphase_input"] == pytest.approx(0.25 * 1515 / 60, rel=1e-12)
    assert r["output_revolutions"] == pytest.approx(0.25 * 1515 / 60 / 121, rel=1e-12)
    assert not any(r["sidebands_resolved"].values())
    # measured: every record of 6 input revolutions holds a pulse
    assert summary["keyphase_scan"]["keyphase_input"] == {"records": 8,
                                                         "records_with_pulse": 8}


def test_physics_and_size(tiny_dataset, summary):
    assert summary["physics"] is None          # paper-linear: no pin contacts
    # every file but the card, which states the size (else each rewrite would change it)
    files = sum(p.stat().st_size for p in tiny_dataset.rglob("*")
                if p.is_file() and p != tiny_dataset / "README.md")
    assert summary["bytes_total"] == files
    text = format_description(summary)
    assert "paper-linear model has no pin contacts" in text
    assert summary["scenario_sha256"] in text


def test_runs_statistics_of_contact_columns():
    # two runs of two discs: one lifts off for 2 % of its steps on disc 2
    runs = pd.DataFrame({"label": ["healthy", "pin_hole"], "severity": [0.0, 3.0],
                         "speed_rpm": [1000.0] * 2, "load_fraction": [0.25, 0.25],
                         "input_torque_Nm": [1.0] * 2, "unit_id": [0, 1],
                         "liftoff_disc1": [0.0, 0.0], "liftoff_disc2": [0.0, 0.02],
                         "loaded_pins_min_disc1": [3.0, 0.0], "loaded_pins_min_disc2": [4, 2],
                         "loaded_pins_mean_disc1": [10.5, 6.0],
                         "loaded_pins_mean_disc2": [11.0, 7.5]})
    p = hub.runs_statistics(runs)["physics"]
    assert p["liftoff_runs_fraction"] == 0.5 and p["liftoff_max"] == 0.02
    assert p["liftoff_by_class"] == {"healthy": 0.0, "pin_hole": 1.0}
    assert p["loaded_pins_min"] == 0.0 and p["loaded_pins_mean_range"] == [6.0, 11.0]
    assert math.isclose(p["liftoff_mean"], 0.005)


def test_cli_json_and_text(tiny_dataset, capsys):
    assert main(["describe", str(tiny_dataset), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["n_runs"] == 8 and out["class_names"] == ["healthy", "cycloid_runout"]
    assert main(["describe", str(tiny_dataset), "--no-scan"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("dataset 'tiny'") and "| healthy | 0 | 2 | 2 | 4 | 2 |" in text


def test_cli_refuses_a_directory_that_is_not_a_dataset(tmp_path, capsys):
    assert main(["describe", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "manifest.json" in err


def test_the_generated_card_and_the_rewritten_card_share_the_summary(tiny_dataset, tmp_path,
                                                                     summary):
    import shutil

    card = (tiny_dataset / "README.md").read_text()
    assert card.startswith("---\nconfigs:\n") and "class_label" in card
    # the generated card renders the scenario's plan: the same class table as describe
    row = "| cycloid_runout | 3 | 2 | 2 | 4 | 2 |"
    assert row in card and row in hub.summary_markdown(summary)
    # paths in the card's examples are relative to where `rvfault generate` ran
    assert 'pd.read_parquet(f"{DIR}/runs")' in card and 'pd.read_parquet("runs")' not in card
    copy = tmp_path / "tiny"
    shutil.copytree(tiny_dataset, copy)
    new = write_card(copy).read_text()
    assert row in new and "paper-linear model has no pin contacts" in new


def test_front_matter_is_yaml_with_one_config_per_table():
    yaml = pytest.importorskip("yaml")
    names = ["healthy", "pin_hole", "pin_hole+carrier_hole", "a: b", "true", "0x"]
    text = hub.front_matter({"runs": "runs/*.parquet", "signals": "signals/*.parquet"}, names,
                            [("run_id", "int32"), ("label", "string"),
                             ("values", "large_list<float32>")])
    assert text.startswith("---\n") and text.endswith("\n---")
    meta = yaml.safe_load(text[4:-4])
    assert [c["config_name"] for c in meta["configs"]] == ["runs", "signals"]
    assert meta["configs"][1]["default"] is True
    (info,) = meta["dataset_info"]
    label = info["features"][1]["dtype"]["class_label"]["names"]
    assert [label[str(i)] for i in range(len(names))] == names    # quoted where YAML needs it
    assert info["features"][2] == {"name": "values", "large_list": "float32"}


def test_profiles_are_the_conditions_of_a_profile_dataset(tiny_dataset):
    # a dataset of operating profiles has one peak speed for several profiles: the conditions
    # are the profiles (counting by speed alone would merge them)
    from rvfault.datasets.reader import read_runs

    runs, manifest = read_runs(tiny_dataset)
    runs = runs.assign(profile=["cruise", "wave"] * 4)
    stats = hub.runs_statistics(runs)
    assert {c["profile"] for c in stats["cells"]} == {"cruise", "wave"}
    s = hub.summarize(manifest, stats["cells"], duration_s=0.25, channel_units={},
                      table_bytes={"runs": 1})
    # two loads of the tiny dataset: each profile at each load
    assert [(c["profile"], c["load_fraction"]) for c in s["conditions"]] == [
        ("cruise", 0.5), ("cruise", 1.0), ("wave", 0.5), ("wave", 1.0)]
    text = hub.summary_markdown(s)
    assert ("| label | severity | cruise (1515 rpm peak, 50 %) | cruise (1515 rpm peak, 100 %) "
            "| wave (1515 rpm peak, 50 %) | wave (1515 rpm peak, 100 %) |") in text
    assert sum(c["runs"] for c in s["cells"]) == 8


def test_a_profile_dataset_through_describe_the_card_and_plot(tiny_profile_dataset, tmp_path,
                                                              capsys):
    # the conftest's contact-model profile dataset: 2 classes x 2 units x 2 profiles
    s = describe(tiny_profile_dataset)
    assert [c["profile"] for c in s["conditions"]] == ["cruise", "move"]
    assert all(c["runs"] == 2 and c["units"] == 2 for c in s["cells"])
    assert s["physics"] is not None and s["physics"]["loaded_pins_mean_range"][0] > 0
    card = (tiny_profile_dataset / "README.md").read_text()
    assert "| healthy | 0 | 2 | 2 | 4 | 2 |" in card      # the plan, by profile
    hf = pytest.importorskip("datasets")
    runs = hf.load_dataset(str(tiny_profile_dataset), "runs", split="train",
                           cache_dir=str(tmp_path / "hf"))             # profile columns declared
    assert runs.features["label"].names == ["healthy", "pin_hole"]
    assert sorted(set(runs["profile"])) == ["cruise", "move"]
    pytest.importorskip("matplotlib")
    out = tmp_path / "order.png"
    assert main(["plot", str(tiny_profile_dataset), "--run", "5", "--kind", "order",
                 "--out", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["order_method"] == "order tracking on the output_angle encoder"
    assert 10_000 < out.stat().st_size < 200_000


def test_severity_units_name_what_a_severity_measures(summary):
    assert summary["severity_units"] == {"healthy": "-", "cycloid_runout": "× typical δ"}
    u = hub.severity_units(["pin_wear", "pin_hole", "pin_hole+lobe_spall"], "contact")
    assert u["pin_wear"].startswith("µm") and u["pin_hole"] == "× healthy part size"
    assert u["pin_hole+lobe_spall"] == "pin_hole: × healthy part size; lobe_spall: µm (spall width)"


def test_resume_keeps_the_card_describe_wrote_and_says_nothing(tiny_dataset, tmp_path,
                                                                tiny_scenario_text):
    # `rvfault describe --write-card` then `rvfault generate --resume`: the card is rvfault's
    # own (it describes the dataset as it is), so resume keeps it without the "edited" note;
    # a card someone edited is still kept, with the note
    import shutil

    from rvfault.datasets.generation import generate

    copy = tmp_path / "tiny"
    shutil.copytree(tiny_dataset, copy)
    sc = tmp_path / "tiny.toml"
    sc.write_text(tiny_scenario_text, encoding="utf-8")
    card = write_card(copy).read_text()
    res = generate(sc, copy, resume=True, progress=False)
    assert (copy / "README.md").read_text() == card
    assert "not the card rvfault wrote" not in " ".join(str(n) for n in res.notes)
    (copy / "README.md").write_text(card + "\nmy note\n")
    res = generate(sc, copy, resume=True, progress=False)
    assert (copy / "README.md").read_text().endswith("my note\n")
    assert "not the card rvfault wrote" in " ".join(str(n) for n in res.notes)


def test_a_described_card_of_an_older_state_is_replaced(tiny_dataset, tmp_path,
                                                       tiny_scenario_text):
    # when a resume changes the manifest (runs added), describe's card would describe the
    # dataset as it was: it is rvfault's own, so the new generation card replaces it
    import json
    import shutil

    from rvfault.datasets import generation
    from rvfault.datasets.scenario import parse_scenario

    copy = tmp_path / "tiny"
    shutil.copytree(tiny_dataset, copy)
    card = write_card(copy).read_text()
    manifest = json.loads((copy / "manifest.json").read_text())
    scenario = parse_scenario(tiny_scenario_text)
    older = dict(manifest, n_runs=manifest["n_runs"] - 1)
    assert generation._write_card(scenario, copy, manifest, manifest) is None
    assert (copy / "README.md").read_text() == card                   # unchanged: kept
    assert generation._write_card(scenario, copy, manifest, older) is None
    new = (copy / "README.md").read_text()
    assert new != card and new == generation._card(scenario, manifest)


# --------------------------------------------------------------------------- issue 23 item 1

def test_describe_verifies_what_it_reads(tiny_dataset, tmp_path, capsys):
    # before issue 23 describe trusted the shards unless --verify
    import shutil

    ds = tmp_path / "ds"
    shutil.copytree(tiny_dataset, ds)
    shard = ds / "runs" / "part-00002.parquet"
    data = bytearray(shard.read_bytes())
    data[len(data) // 2] ^= 0x01
    shard.write_bytes(bytes(data))
    assert main(["describe", str(ds)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "runs/part-00002.parquet: checksum mismatch" in err


@pytest.mark.parametrize("key, value", [("fs_hz", 16384.0), ("channels", ["acc_housing_1",
                                         "keyphase_input", "transmission_error"]),
                                        ("root_seed", 12)])
def test_an_edited_copy_of_a_scenario_value_in_the_manifest_is_refused(tiny_dataset, tmp_path,
                                                                        capsys, key, value):
    # an edited fs_hz made describe print twice the rate and twice the samples of the records
    import shutil

    import rvfault

    ds = tmp_path / "ds"
    shutil.copytree(tiny_dataset, ds)
    m = json.loads((ds / "manifest.json").read_text())
    m[key] = value
    (ds / "manifest.json").write_text(json.dumps(m))
    assert main(["describe", str(ds)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"manifest.json: {key}: is " in err and "edited" in err
    with pytest.raises(rvfault.errors.DatasetError, match=key):
        rvfault.load(ds, verify_checksums=False)


# --------------------------------------------------------------------------- issue 23 item 4

def test_write_card_keeps_a_user_edited_card_unless_overwrite(tiny_dataset, tmp_path, capsys):
    import shutil

    ds = tmp_path / "ds"
    shutil.copytree(tiny_dataset, ds)
    card = ds / "README.md"
    generated = card.read_text()
    # rvfault's own cards are replaced: generate's, then describe's (also once the dataset
    # changed: a feature table added)
    assert main(["describe", str(ds), "--write-card"]) == 0
    described = card.read_text()
    assert described != generated and "sha256 of the text above" in described.splitlines()[-1]
    from rvfault.datasets.describe import _sealed

    card.write_text(_sealed("a card describe wrote of an older state\n"))
    assert main(["describe", str(ds), "--write-card"]) == 0
    assert card.read_text() == described
    capsys.readouterr()
    # an edited card is kept, in one line naming the file and the option
    card.write_text(card.read_text().replace("# rvfault dataset", "# my dataset"))
    mine = card.read_bytes()
    assert main(["describe", str(ds), "--write-card"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "README.md" in err and "--overwrite" in err
    assert card.read_bytes() == mine
    # the fix, followed
    assert main(["describe", str(ds), "--write-card", "--overwrite"]) == 0
    assert card.read_bytes() != mine and card.read_text() == described
    capsys.readouterr()
    assert main(["describe", str(ds), "--overwrite"]) == 2
    assert "--write-card" in capsys.readouterr().err


# --------------------------------------------------------------------------- issue 23 item 9

def test_a_profile_dataset_is_not_shown_as_constant_speed(tiny_profile_dataset, tmp_path,
                                                          capsys):
    # before: --compare averaged every profile "at 1215 rpm", run titles gave the peak speed
    # and "100 % load", and the card's resolution table was true of the cruise runs only
    pytest.importorskip("matplotlib")
    import pandas as pd

    s = describe(tiny_profile_dataset, scan_keyphase=False)
    rows = {q["profile"]: q for q in s["profiles"]["profiles"]}
    assert rows["cruise"]["constant_speed"] and not rows["move"]["constant_speed"]
    assert rows["move"]["input_rpm_min"] == pytest.approx(0.0, abs=1e-6)
    # 20 kg at 0.4 m: m g l = 78.5 N·m; cruise starts at 20° and turns 63°: cos 20° of it
    assert rows["cruise"]["peak_joint_torque_Nm"] == pytest.approx(78.45 * math.cos(
        math.radians(20.0)), rel=2e-3)
    text = format_description(s)
    assert "## Operating profiles" in text and "| cruise | 0.7 | 1215 (constant) | 0 |" in text
    assert "Rows: the constant-speed profile(s) cruise. The speed of move changes" in text
    assert "By profile: cruise:" in text and "% rated:" not in text
    runs = pd.read_parquet(tiny_profile_dataset / "runs")
    move = int(runs.loc[runs["profile"] == "move", "run_id"].min())
    info = _plot(capsys, tiny_profile_dataset, tmp_path, "--run", str(move))
    assert "profile move (0–1215 rpm" in info["title"] and "% load" not in info["title"]
    assert info["bands"] == 0 and info["profile"] == "move"
    info = _plot(capsys, tiny_profile_dataset, tmp_path, "--compare", "healthy", "pin_hole")
    assert info["profile"] == "cruise" and info["runs"] == [2, 2] and info["bands"] > 0
    assert "in profile cruise (constant 1215 rpm" in info["title"]
    info = _plot(capsys, tiny_profile_dataset, tmp_path, "--compare", "healthy", "pin_hole",
                 "--profile", "move")
    assert info["profile"] == "move" and info["runs"] == [2, 2] and info["bands"] == 0
    assert main(["plot", str(tiny_profile_dataset), "--compare", "healthy", "pin_hole",
                 "--speed", "1215", "--out", str(tmp_path / "x.png")]) == 2
    assert "--profile" in capsys.readouterr().err


def _plot(capsys, ds, tmp_path, *argv):
    out = tmp_path / f"p{len(list(tmp_path.glob('*.png')))}.png"
    assert main(["plot", str(ds), *argv, "--out", str(out), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_an_allowed_overload_is_recorded_in_the_card():
    from rvfault.datasets.scenario import parse_scenario

    from conftest import TINY_PROFILE_SCENARIO

    text = TINY_PROFILE_SCENARIO.replace("mass_kg = 20.0", "mass_kg = 2000.0").replace(
        'profiles = ["cruise", "move"]', 'profiles = ["cruise", "move"]\nallow_overload = true')
    sc = parse_scenario(text)
    manifest = {"scenario_text": text, "scenario_file": "x.toml", "fs_hz": sc.fs, "name": "x",
                "rvfault_version": "0", "schema_version": 1, "scenario_sha256": "0" * 64,
                "root_seed": 3, "n_runs": 0, "n_runs_planned": 0, "channels": ["acc_housing_1"],
                "model": "contact", "reducer": "rv81"}
    s = hub.summarize(manifest, [], duration_s=0.85, channel_units={}, table_bytes={})
    assert s["profiles"]["allow_overload"] is True
    text = hub.summary_markdown(s)
    assert "**Overload allowed**" in text and "operating.allow_overload = true" in text
    assert "| cruise | 0.7 | 1215 (constant) | 0 | 7372 | 1789 % |" in text


def test_the_card_says_which_channels_each_feature_set_assumes(tiny_dataset, tmp_path,
                                                                tiny_scenario_text, capsys):
    # issue 22 item 1: `describe` prints each featurized channel's bandwidth and the channels of
    # every feature set; `--write-card` puts the same in the card, and a resume keeps that card
    # as rvfault's own (sealed), without the "edited" note
    import shutil

    from rvfault.datasets.generation import generate

    ds = tmp_path / "ds"
    shutil.copytree(tiny_dataset, ds)
    assert main(["describe", str(ds), "--write-card", "--json"]) == 0
    fa = json.loads(capsys.readouterr().out)["features_assume"]
    card = (ds / "README.md").read_text()
    assert "## Channels each feature set assumes" in card
    for name, chans in fa["sets"].items():
        assert f"- `{name}`: {', '.join(chans) or 'no channel'}" in card
    from rvfault.features.channels import channel_bandwidth

    hz = channel_bandwidth("acc_housing_1", 8192.0)[0]      # the tiny rig's anti-aliasing cutoff
    assert f"| acc_housing_1 | {hz:g} Hz |" in card
    assert fa["sets"]["env"] == ["acc_housing_1"]          # the housing accelerometers only
    sc = tmp_path / "tiny.toml"
    sc.write_text(tiny_scenario_text, encoding="utf-8")
    res = generate(sc, ds, resume=True, progress=False)
    assert (ds / "README.md").read_text() == card
    assert "not the card rvfault wrote" not in " ".join(str(n) for n in res.notes)
