"""Package surface: every public name is the object it names (never a submodule), gives the
same answer on every call, and ``import rvfault`` stays light."""

import dataclasses
import importlib
import pkgutil
import subprocess
import sys
import types

import numpy as np
import pytest

import rvfault


def _import_every_submodule():
    names = []
    for info in pkgutil.walk_packages(rvfault.__path__, "rvfault."):
        if info.name == "rvfault.__main__":       # runs the CLI on import
            continue
        importlib.import_module(info.name)
        names.append(info.name)
    return names


SUBMODULES = _import_every_submodule()


def same(a, b) -> bool:
    """Structural equality: two calls of a deterministic function must agree bit for bit (same
    inputs, same process, same code path, so no tolerance is needed)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)
                and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return type(a) is type(b) and all(same(getattr(a, f.name), getattr(b, f.name))
                                          for f in dataclasses.fields(a))
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return type(a) is type(b) and len(a) == len(b) and all(map(same, a, b))
    if hasattr(a, "equals") and hasattr(a, "columns"):       # pandas.DataFrame
        return a.equals(b)
    if callable(a) and not isinstance(a, type):
        return a == b or getattr(a, "__qualname__", 1) == getattr(b, "__qualname__", 2)
    return a == b


@pytest.fixture(scope="module")
def calls(tiny_dataset):
    """Public name -> a function making one call of it with small valid arguments."""
    from rvfault.dynamics.linear.solver import make_problem

    design = rvfault.reducer_example()
    op = rvfault.paper_operating_point()
    m = rvfault.system_matrices(design, op)
    errors = rvfault.ManufacturingErrors.typical()

    def rebuild(obj):
        cls = type(obj)
        return lambda: cls(**{f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)
                              if f.init})

    return {
        "reducer_example": rvfault.reducer_example,
        "paper_operating_point": rvfault.paper_operating_point,
        "ReducerDesign": rebuild(design),
        "OperatingPoint": rebuild(op),
        "Geometry": rvfault.Geometry,
        "ManufacturingErrors": rebuild(errors),
        "SystemMatrices": rebuild(m),
        "kinematics": lambda: rvfault.kinematics(design.geometry, op.input_speed),
        "system_matrices": lambda: rvfault.system_matrices(design, op),
        "simulate": lambda: rvfault.simulate(design, op, errors, duration=0.05, fs=8000.0),
        "simulate_reference": lambda: rvfault.simulate_reference(
            make_problem(design, op, errors), np.arange(0, 2e-3, 1 / 8000.0), rtol=1e-6),
        "modal_analysis": lambda: rvfault.modal_analysis(m),
        "floquet_multipliers": lambda: rvfault.floquet_multipliers(m, n_steps=16),
        "load": lambda: rvfault.load(tiny_dataset),
        "iter_batches": lambda: [b.signals for b in rvfault.iter_batches(tiny_dataset,
                                                                         batch_runs=2)],
        "get_preset": lambda: rvfault.get_preset("rv81").design,
        "reducer_names": rvfault.reducer_names,
        "get_tolerances": lambda: rvfault.get_tolerances("calibrated").to_dict(),
        "draw_part_errors": lambda: rvfault.draw_part_errors(np.random.default_rng(5), "calibrated",
                                               rvfault.get_preset("rv81").design.geometry,
                                               fault="pin_hole", severity=3.0),
        "UnitErrors": lambda: rvfault.UnitErrors.zero(40, 39),
        "draw_equivalent_errors": lambda: rvfault.draw_equivalent_errors(
            np.random.default_rng(5)).amplitudes,
        "simulate_contact": lambda: rvfault.simulate_contact(
            design, input_torque=op.input_torque, duration=0.005, fs=8000.0,
            input_speed=op.input_speed).mesh_force,
    }


def test_submodules_were_all_imported():
    # the checks below run after every submodule is imported: that is when a submodule of the
    # same name as a public function used to replace it on the package
    assert {"rvfault.dynamics.linear.solver", "rvfault.dynamics.parts.kinematics", "rvfault.plots",
            "rvfault.datasets.reader", "rvfault.learn.benchmark"} <= set(SUBMODULES)


def test_all_is_complete_and_no_public_name_is_a_module():
    public = [n for n in rvfault.__all__ if n != "__version__"]
    assert sorted(public) == sorted(rvfault._LAZY)
    assert set(dir(rvfault)) >= set(rvfault.__all__)
    for name in rvfault.__all__:
        obj = getattr(rvfault, name)
        assert not isinstance(obj, types.ModuleType), f"rvfault.{name} is a module"
        assert getattr(rvfault, name) is obj, f"rvfault.{name} changes between look-ups"


def test_every_public_callable_is_called_twice_and_agrees(calls):
    public = [n for n in rvfault.__all__ if callable(getattr(rvfault, n))]
    assert sorted(calls) == sorted(public), "give every public callable a call in `calls`"
    for name in public:
        first, second = calls[name](), calls[name]()
        assert first is not None, name
        assert same(first, second), f"rvfault.{name}: two calls disagree"


def test_dynamics_layer_names_are_the_package_names_and_agree_twice(calls):
    # every public name of the dynamics layer is also reachable as rvfault.dynamics.<name>,
    # is the same object as rvfault.<name>, and a call through it agrees twice
    import rvfault.dynamics as dyn

    assert set(dyn.__all__) <= set(rvfault.__all__)
    wings = {"assembly", "checks", "contact", "defects", "drive", "linear", "parts", "stiffness"}
    assert not wings & set(dyn.__all__), "a public name shadows a wing"
    for name in dyn.__all__:
        obj = getattr(dyn, name)
        assert not isinstance(obj, types.ModuleType), f"rvfault.dynamics.{name} is a module"
        assert obj is getattr(rvfault, name), name
        if callable(obj) and name in calls:
            assert same(calls[name](), calls[name]()), f"rvfault.dynamics.{name}"


def test_renamed_name_warns_and_still_works():
    with pytest.warns(FutureWarning, match="draw_part_errors"):
        old = rvfault.draw_unit
    assert old is rvfault.draw_part_errors


def test_simulate_twice_has_the_documented_shape():
    # the reproduction: the second call used to raise "'module' object is not callable"
    design, op = rvfault.reducer_example(), rvfault.paper_operating_point()
    for _ in range(2):
        r = rvfault.simulate(design, op, duration=0.05)
        assert r.mesh_force.shape[:2] == (1, 3)        # (runs, 3 sun-planet meshes, samples)
        assert r.t[-1] == pytest.approx(0.05, abs=1 / r.fs)
    assert rvfault.kinematics(design.geometry, op.input_speed).ratio == pytest.approx(121)


def test_import_is_light():
    code = "import sys, rvfault; print(sorted(m for m in ('numpy', 'scipy', 'pandas', " \
           "'pyarrow', 'sklearn') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"

