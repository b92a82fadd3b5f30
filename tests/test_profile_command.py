"""``rvfault profile-benchmark``: the cross-profile benchmark of a profile dataset from the CLI."""

import json

import pytest

from rvfault.cli import main


def test_profile_benchmark_reports_both_directions_and_groups(tiny_profile_dataset, capsys):
    argv = ["profile-benchmark", str(tiny_profile_dataset), "--window", "0.1", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["constant"] == ["cruise"]                 # the one constant-speed profile
    got = {(r["direction"], r["features"]) for r in out["rows"]}
    assert got == {(d, f) for d in ("cruise -> move", "move -> cruise")
                   for f in ("time", "order")}
    for r in out["rows"]:
        assert 0 <= r["cross"] <= 1 and abs(r["drop"] - (r["same"] - r["cross"])) < 1e-12


def test_profile_benchmark_refuses_all_profiles_as_constant(tiny_profile_dataset, capsys):
    rc = main(["profile-benchmark", str(tiny_profile_dataset), "--window", "0.1",
               "--constant", "cruise", "move"])
    err = capsys.readouterr().err
    assert rc == 2 and "--constant" in err and "\n" == err[-1] and err.count("\n") == 1


def test_rvfault_run_refuses_a_profile_scenario_before_generating(tmp_path, capsys):
    out = tmp_path / "never"
    assert main(["run", "robot_cycle", "--out", str(out)]) == 2
    assert "profile-benchmark" in capsys.readouterr().err and not out.exists()


def test_profile_benchmark_names_a_constant_speed_dataset_as_such(tiny_dataset, capsys):
    # a constant-speed dataset has no profile column: the error says so (not a missing channel)
    assert main(["profile-benchmark", str(tiny_dataset)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not a profile dataset" in err


# --------------------------------------------------------------------------- issue 23 item 7

@pytest.mark.parametrize("argv, what", [
    (["--window", "inf"], "--window"), (["--window", "nan"], "--window"),
    (["--window", "-1"], "--window"), (["--window", "5"], "--window"),
    (["--seeds", "-1"], "--seeds"), (["--seeds", "1", "1"], "--seeds"),
])
def test_bad_window_or_seeds_are_one_line_before_any_work(tiny_profile_dataset, capsys,
                                                          monkeypatch, argv, what):
    # --window inf gave an OverflowError, --seeds -1 a scikit-learn error after the features
    from rvfault.features import angle_domain

    monkeypatch.setattr(angle_domain, "profile_feature_table",
                        lambda *a, **k: pytest.fail("computed the features anyway"))
    assert main(["profile-benchmark", str(tiny_profile_dataset), *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"error: {what}: " in err and "; fix: " in err


def test_a_window_no_phase_holds_names_one_that_works(tiny_profile_dataset, capsys):
    # the fix names the longest window that fits; following it gives a benchmark
    assert main(["profile-benchmark", str(tiny_profile_dataset), "--window", "0.69"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "move" in err
    import re

    w = re.search(r"give --window ([0-9.]+) or shorter", err).group(1)
    # following it: every profile has windows, which is what profile-benchmark checks before it
    # fits (the fits themselves: test_profile_benchmark_reports_both_directions_and_groups)
    from rvfault.features.angle_domain import profile_feature_table
    from rvfault.learn.splits import row_profiles

    df = profile_feature_table(tiny_profile_dataset, window_s=float(w))
    assert set(row_profiles(df)) == {"cruise", "move"}
