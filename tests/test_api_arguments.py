"""Bad arguments to every public name of ``rvfault.__all__`` (issue 9 item 6).

Each call below gave a raw ``TypeError``/``AttributeError``/``KeyError``/``ValueError`` (or was
accepted) before; now each raises rvfault's own error whose one-line message starts with the
argument it is about and ends with a fix. ``reducer_example`` and ``paper_operating_point`` take
no argument, and ``SystemMatrices`` is a result of ``system_matrices`` that users do not build, so
their calls are Python's own business; the test checks that every other public name is covered.
"""

import math

import numpy as np
import pytest

import rvfault
from rvfault.errors import DatasetError, ParameterError, RVFaultError

DESIGN = rvfault.reducer_example()
OP = rvfault.paper_operating_point()


def _matrices():
    return rvfault.system_matrices(DESIGN, OP)


#: (public name, call, argument the message must name first)
CASES = [
    ("Geometry", lambda: rvfault.Geometry(crank_bearing=None), "geometry.crank_bearing"),
    ("Geometry", lambda: rvfault.Geometry(n_pins="40"), "geometry.n_pins"),
    ("ReducerDesign", lambda: rvfault.ReducerDesign(None, DESIGN.inertias, DESIGN.stiffness),
     "reducerdesign.geometry"),
    ("OperatingPoint", lambda: rvfault.OperatingPoint(158.0, None),
     "operating_point.input_torque"),
    ("OperatingPoint", lambda: rvfault.OperatingPoint("fast", 10.0),
     "operatingpoint.input_speed"),
    ("ManufacturingErrors", lambda: rvfault.ManufacturingErrors("typical", "zero"),
     "errors.amplitudes"),
    ("ManufacturingErrors", lambda: rvfault.ManufacturingErrors.typical("2"), "n_discs"),
    ("kinematics", lambda: rvfault.kinematics(None, 158.0), "geometry"),
    ("kinematics", lambda: rvfault.kinematics(DESIGN.geometry, "158"), "input_speed"),
    # 1e300 rad/s was accepted: the model covers 0 < rpm <= 10,000
    ("kinematics", lambda: rvfault.kinematics(DESIGN.geometry, 1e300), "input_speed"),
    ("kinematics", lambda: rvfault.kinematics(DESIGN.geometry, 10_001 * 2 * math.pi / 60),
     "input_speed"),
    ("system_matrices", lambda: rvfault.system_matrices(DESIGN, None), "operating_point"),
    ("system_matrices", lambda: rvfault.system_matrices("paper", OP), "design"),
    ("simulate", lambda: rvfault.simulate(DESIGN, (158, 10)), "operating_point"),
    ("simulate", lambda: rvfault.simulate(DESIGN, OP, errors="typical"), "errors"),
    ("simulate", lambda: rvfault.simulate(None, OP), "design"),
    ("simulate", lambda: rvfault.simulate(DESIGN, OP, duration="1"), "duration"),
    ("simulate", lambda: rvfault.simulate(DESIGN, OP, duration=0.01, dtype="real"), "dtype"),
    ("simulate_reference", lambda: rvfault.simulate_reference(None, np.zeros(3)), "problem"),
    ("modal_analysis", lambda: rvfault.modal_analysis(None), "m"),
    ("modal_analysis", lambda: rvfault.modal_analysis(_matrices(), keep="carrier"), "keep"),
    ("floquet_multipliers", lambda: rvfault.floquet_multipliers(DESIGN), "m"),
    ("floquet_multipliers", lambda: rvfault.floquet_multipliers(_matrices(), n_steps=6.5),
     "n_steps"),
    ("load", lambda: rvfault.load(None), "path"),
    ("load", lambda: rvfault.load(42), "path"),
    ("iter_batches", lambda: rvfault.iter_batches(None), "path"),
    # presets are named by the scenario keys that select them
    ("get_preset", lambda: rvfault.get_preset("rv100"), "reducer"),
    ("get_tolerances", lambda: rvfault.get_tolerances("tight"), "tolerances"),
    ("draw_part_errors", lambda: rvfault.draw_part_errors(np.random.default_rng(1), "calibrated",
                                            DESIGN.geometry, fault="gear_crack"), "fault"),
    ("draw_part_errors", lambda: rvfault.draw_part_errors(np.random.default_rng(1), "calibrated",
                                            DESIGN.geometry, fault="pin_hole", severity=-1),
     "severity"),
    ("draw_equivalent_errors", lambda: rvfault.draw_equivalent_errors(None), "rng"),
    ("draw_equivalent_errors", lambda: rvfault.draw_equivalent_errors(
        np.random.default_rng(1), tolerance=-1.0), "tolerance"),
    ("UnitErrors", lambda: rvfault.UnitErrors(**{**rvfault.UnitErrors.zero(40, 39).to_dict(),
                                                 "pin_tangential": np.zeros(3)}),
     "unit_errors.pin_tangential"),
    ("simulate_contact", lambda: rvfault.simulate_contact(duration=-1), "duration"),
    ("simulate_contact", lambda: rvfault.simulate_contact(errors="typical", duration=0.01),
     "errors"),
    # issue 23 item 7: these gave AttributeError / ValueError tracebacks
    ("draw_part_errors", lambda: rvfault.draw_part_errors(None, "calibrated", DESIGN.geometry),
     "rng"),
    ("draw_part_errors", lambda: rvfault.draw_part_errors(np.random.default_rng(1), "calibrated",
                                                          None), "geometry"),
    ("simulate_contact", lambda: rvfault.simulate_contact(input_torque="x", duration=0.01),
     "input_torque"),
    ("simulate_contact", lambda: rvfault.simulate_contact(input_torque=[[1.0]], duration=0.01),
     "input_torque"),
]

#: load's arguments on a real dataset: (keyword arguments, argument named)
LOAD_CASES = [
    (dict(run_ids=5), "run_ids"),                    # an int: refused (a list of one: [5])
    (dict(run_ids=[]), "run_ids"),
    (dict(run_ids=[1.5]), "run_ids"),
    (dict(run_ids=[True]), "run_ids"),
    (dict(run_ids=[1, 1]), "run_ids"),
    (dict(run_ids=[99]), "run_ids"),
    (dict(channels=[]), "channels"),
    (dict(channels=["acc_housing_1", 3]), "channels"),
    (dict(channels=["no_such_channel"]), "channels"),
    (dict(channels="acc_housing_2"), "channels"),     # a channel the dataset does not record
    (dict(channels=["acc_housing_1", "acc_housing_1"]), "channels"),
    (dict(channels=7), "channels"),
    (dict(dtype=np.int16), "dtype"),
    (dict(dtype="complex"), "dtype"),
    (dict(verify_checksums="yes"), "verify_checksums"),
    (dict(partial=1), "partial"),
]

UNCHECKED = {"reducer_example", "paper_operating_point", "SystemMatrices", "reducer_names",
             "__version__"}


def _named(err: Exception, what: str):
    text = str(err)
    assert isinstance(err, RVFaultError), f"{type(err).__name__}: {text}"
    assert err.what == what and text.startswith(f"{what}: ") and err.fix, text
    assert "\n" not in text


def test_every_public_name_is_covered():
    covered = {name for name, _, _ in CASES}
    assert covered | UNCHECKED == set(rvfault.__all__), set(rvfault.__all__) - covered


@pytest.mark.parametrize("name, call, what", CASES,
                         ids=[f"{c[0]}-{c[2]}-{i}" for i, c in enumerate(CASES)])
def test_bad_argument_names_itself(name, call, what):
    with pytest.raises(ParameterError) as info:
        call()
    _named(info.value, what)


@pytest.mark.parametrize("kwargs, what", LOAD_CASES, ids=[str(k) for k, _ in LOAD_CASES])
def test_bad_load_argument_names_itself(tiny_dataset, kwargs, what):
    with pytest.raises(ParameterError) as info:
        rvfault.load(tiny_dataset, **kwargs)
    _named(info.value, what)


def test_a_str_channel_is_one_channel_name(tiny_dataset):
    # documented choice: channels="acc_housing_1" means ["acc_housing_1"], never its letters
    d = rvfault.load(tiny_dataset, channels="acc_housing_1", run_ids=np.array([0, 1]))
    assert d.channels == ("acc_housing_1",) and d.signals.shape[:2] == (2, 1)
    with pytest.raises(ParameterError, match="^name: channel 'a' is not in this Dataset"):
        d.channel_index("a")


def test_iter_batches_and_read_spectra_arguments(tiny_dataset):
    from rvfault.datasets.reader import iter_batches, read_spectra

    for bad in (0, 2.5, "4", None):
        with pytest.raises(ParameterError) as info:      # raised by the call, not at next()
            iter_batches(tiny_dataset, batch_runs=bad)
        _named(info.value, "batch_runs")
    with pytest.raises(ParameterError) as info:
        read_spectra(tiny_dataset, ["acc_housing_1"])
    _named(info.value, "channel")
    with pytest.raises(ParameterError, match="only analog channels"):
        read_spectra(tiny_dataset, "keyphase_input")


def test_paths_that_are_not_datasets(tmp_path):
    f = tmp_path / "file.txt"
    f.write_text("x")
    for path, problem in ((tmp_path / "nowhere", "does not exist"), (f, "is not a directory")):
        with pytest.raises(DatasetError, match=problem) as info:
            rvfault.load(path)
        assert info.value.what == str(path) and "\n" not in str(info.value)


def test_frequencies_speed_is_bounded(capsys):
    from rvfault.cli import main

    assert main(["frequencies", "--speed", "1e300"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ("rvfault frequencies: error: --speed: 1e+300 rpm is above the 10,000 rpm the "
                   "model covers; fix: give an input speed in (0, 10000] rpm")
    assert main(["frequencies", "--speed", "10000", "--json"]) == 0     # the bound itself


@pytest.mark.parametrize("call", [
    lambda: rvfault.simulate(DESIGN, OP, duration=1e9),
    lambda: rvfault.simulate_contact(duration=1e9),
], ids=["simulate", "simulate_contact"])
def test_a_request_beyond_the_array_limit_is_refused_before_allocating(call):
    # 1e9 s asked for 157 TiB (MemoryError after trying); now refused from the sizes alone
    from rvfault.errors import ResourceError

    with pytest.raises(ResourceError) as info:
        call()
    _named(info.value, "duration")
    assert "GB limit" in info.value.problem


def test_simulate_refuses_a_sampling_rate_beyond_the_memory_at_once():
    # issue 23 item 7: fs = 1e9 ran 20 s into a MemoryError; the period maps are now sized first
    import time

    from rvfault.errors import ResourceError

    t0 = time.perf_counter()
    with pytest.raises(ResourceError) as info:
        rvfault.simulate(DESIGN, OP, fs=1e9)
    assert time.perf_counter() - t0 < 10
    _named(info.value, "fs")
    assert "lower fs" in info.value.fix


def test_rig_draw_unit_checks_its_arguments():
    from rvfault.dynamics.defects.fault_classes import FaultSpec
    from rvfault.dynamics.defects.fault_classes import draw_equivalent_errors as draw_unit

    for kwargs, what in [(dict(rng=None), "rng"), (dict(spec="pin_hole"), "spec"),
                         (dict(n_discs=0), "n_discs"), (dict(tolerance="1"), "tolerance")]:
        args = dict(rng=np.random.default_rng(0), spec=FaultSpec())
        args.update(kwargs)
        with pytest.raises(ParameterError) as info:
            draw_unit(**args)
        _named(info.value, what)


def test_loky_teardown_keyerror_is_silenced_only_for_a_killed_manager():
    # issue 23 item 7: after the one-line disk-full error, loky's manager thread printed a
    # KeyError traceback when the killed pool's work items were gone
    import threading

    from rvfault.datasets._workers import _quiet_loky_teardown

    class _ExecutorManagerThread(threading.Thread):
        def run(self):
            raise KeyError(3)

    seen = []
    previous = threading.excepthook
    try:
        threading.excepthook = lambda args: seen.append(args.exc_type)   # what would print
        _quiet_loky_teardown()
        killed = _ExecutorManagerThread()
        killed._rvfault_killed = True
        killed.start()
        killed.join()
        assert seen == []
        other = _ExecutorManagerThread()                  # not killed by rvfault: reported
        other.start()
        other.join()
        assert seen == [KeyError]
    finally:
        threading.excepthook = previous
