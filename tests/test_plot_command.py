"""``rvfault plot``: a PNG per kind, bands marked, two classes compared, one-line errors."""

import json

import pytest

pytest.importorskip("matplotlib")

from rvfault.cli import main  # noqa: E402

PNG = b"\x89PNG\r\n\x1a\n"


def plot(capsys, *argv):
    assert main(["plot", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("kind, size", [("time", (300, 800)), ("spectrum", (320, 800)),
                                        ("order", (320, 800)), ("envelope", (320, 800))])
def test_each_kind_writes_a_png(tiny_dataset, tmp_path, capsys, kind, size):
    from matplotlib.image import imread

    out = tmp_path / f"{kind}.png"
    info = plot(capsys, str(tiny_dataset), "--run", "3", "--kind", kind, "--out", str(out))
    data = out.read_bytes()
    assert data[:8] == PNG and info["bytes"] == len(data)
    # a figure of 8 x 3.0 (time) or 8 x 3.2 in at 100 dpi; more than a blank canvas, and
    # small enough for a README (< 200 kB)
    assert imread(out).shape[:2] == size
    assert 10_000 < len(data) < 200_000
    assert info["run_id"] == 3 and info["channel"] == "acc_housing_1"
    # 0.25 s at 1515 rpm: keyphase_input pulses at 25.25 Hz, 6 rising edges in the record
    assert info["keyphase_pulses"] in (6, 7)
    if kind != "time":
        assert info["bands"] > 0
    if kind == "order":          # no output_angle in the tiny dataset: the input keyphase
        assert info["order_method"] == "order tracking on keyphase_input"


def test_encoder_order_spectrum_finds_an_order_under_a_ramp():
    # output angle ramping 0.5 -> 1.5 rev/s, wrapped as the encoder channel is; a line of
    # order 12 must peak at 12 within one order bin (1 / 2 rev covered)
    import numpy as np

    from rvfault.commands.plot import _encoder_orders

    fs = 2048.0
    t = np.arange(int(2 * fs)) / fs
    theta = 2 * np.pi * (0.5 * t + 0.25 * t ** 2)
    o, A = _encoder_orders(np.cos(12 * theta), np.mod(theta, 2 * np.pi), fs)
    assert abs(o[np.argmax(A)] - 12) <= o[1] - o[0]
    assert _encoder_orders(np.ones(100), np.zeros(100), fs) is None     # a shaft at rest


def test_compare_two_classes(tiny_dataset, tmp_path, capsys):
    out = tmp_path / "cmp.png"
    info = plot(capsys, str(tiny_dataset), "--compare", "healthy", "cycloid_runout",
                "--channel", "transmission_error", "--out", str(out))
    assert out.read_bytes()[:8] == PNG and 10_000 < info["bytes"] < 200_000
    assert info["runs"] == [4, 4] and info["speed_rpm"] == 1515.0
    # a runout three times the typical size changes the TE spectrum by more than 1 dB
    # somewhere below fmax
    assert info["max_abs_difference_db"] > 1.0


@pytest.mark.parametrize("argv, what", [
    (["--run", "99"], "--run"),
    (["--run", "1", "--channel", "nope"], "--channel"),
    (["--compare", "healthy", "pin_hole"], "--compare"),
    (["--compare", "healthy", "cycloid_runout", "--speed", "1000"], "--speed"),
    (["--run", "1", "--fmax", "-5"], "--fmax"),
    (["--run", "1", "--profile", "cruise"], "--profile"),
    (["--compare", "healthy", "cycloid_runout", "--profile", "cruise"], "--profile"),
])
def test_bad_input_is_one_line_exit_2(tiny_dataset, tmp_path, capsys, argv, what):
    assert main(["plot", str(tiny_dataset), *argv, "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and what in err
    assert not (tmp_path / "x.png").exists()


def test_an_existing_file_or_a_kernel_path_is_refused_in_one_line(tiny_dataset, tmp_path, capsys):
    # nothing a user made is overwritten: an existing --out needs --overwrite; /proc is refused
    mine = tmp_path / "mine.png"
    mine.write_bytes(b"user data")
    assert main(["plot", str(tiny_dataset), "--run", "1", "--out", str(mine)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "already exists" in err and "--overwrite" in err
    assert mine.read_bytes() == b"user data"
    assert main(["plot", str(tiny_dataset), "--run", "1", "--out", str(mine), "--overwrite"]) == 0
    assert mine.read_bytes()[:8] == PNG
    capsys.readouterr()
    assert main(["plot", str(tiny_dataset), "--run", "1", "--out", "/proc/x.png"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "/proc" in err


# --------------------------------------------------------------------------- issue 23 item 1

def _flip_a_bit(shard):
    data = bytearray(shard.read_bytes())
    data[len(data) // 2] ^= 0x01                              # one bit in the data pages
    shard.write_bytes(bytes(data))


@pytest.mark.parametrize("table, argv", [
    ("signals", ["--run", "3", "--kind", "time"]),
    ("signals", ["--run", "4", "--kind", "spectrum"]),
    ("runs", ["--run", "0"]),
    ("spectra", ["--compare", "healthy", "cycloid_runout"]),
    ("runs", ["--compare", "healthy", "cycloid_runout"]),
])
def test_plot_refuses_a_flipped_bit_in_what_it_draws(tiny_dataset, tmp_path, capsys, table,
                                                     argv):
    # before issue 23 plot read with checksums off: a flipped bit became a 1e24 sample
    import shutil

    ds = tmp_path / "ds"
    shutil.copytree(tiny_dataset, ds)
    _flip_a_bit(ds / table / "part-00001.parquet")
    out = tmp_path / "x.png"
    assert main(["plot", str(ds), *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{table}/part-00001.parquet: checksum mismatch" in err
    assert not out.exists()


def test_plot_of_a_run_outside_the_damaged_shard_is_drawn(tiny_dataset, tmp_path, capsys):
    # it verifies what it reads: run 0 is in batch 0, the damaged signals shard is batch 1's
    import shutil

    ds = tmp_path / "ds"
    shutil.copytree(tiny_dataset, ds)
    _flip_a_bit(ds / "signals" / "part-00001.parquet")
    info = plot(capsys, str(ds), "--run", "0", "--kind", "time", "--out", str(tmp_path / "a.png"))
    assert info["run_id"] == 0


# --------------------------------------------------------------------------- issue 23: pictures

def test_default_out_is_the_datasets_plots_folder(tiny_dataset, tmp_path, capsys, monkeypatch):
    import shutil

    ds = tmp_path / "ds"
    shutil.copytree(tiny_dataset, ds)
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    assert main(["plot", str(ds), "--run", "1", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["path"] == str(ds / "plots" / "tiny_run1_acc_housing_1_spectrum.png")
    assert not any(cwd.iterdir())
    assert main(["plot", str(ds), "--compare", "healthy", "cycloid_runout", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["path"] == str(ds / "plots" / "tiny_healthy_vs_cycloid_runout_acc_housing_1.png")
    assert info["units"] == [2, 2] and info["smoothed_lines"] >= 3
    # the dataset is still what the reader accepts and its card describes (plots/ not counted)
    import rvfault
    from rvfault.datasets.describe import describe

    assert len(rvfault.load(ds).runs) == 8
    assert describe(ds)["bytes"] == describe(tiny_dataset)["bytes"]


def test_only_the_plotted_classes_fault_bands_are_marked():
    from rvfault.commands.plot import _class_sources, _for_classes
    from rvfault.signal.bands import Band

    bands = [Band("cycloid_mesh_h1", 325.5, 3.0, "mesh", "cycloid_mesh"),
             Band("pin_fault_h1", 8.0, 0.5, "fault", "pin_fault"),
             Band("sun_tooth_fault_h1", 49.0, 0.5, "fault", "sun_tooth_fault"),
             Band("crank_bearing_bpfo_h1", 90.0, 0.5, "bearing", "crank_bearing_bpfo")]
    kept, own = _for_classes(bands, ["healthy", "pin_hole"])
    assert [b.name for b in kept] == ["cycloid_mesh_h1", "pin_fault_h1"] and own == {"pin_fault"}
    kept, own = _for_classes(bands, ["healthy", "cycloid_runout"])
    assert [b.name for b in kept] == ["cycloid_mesh_h1"] and own == set()
    assert _class_sources("pin_hole+crank_bearing_outer") == ("pin_fault", "crank_bearing_bpfo")
