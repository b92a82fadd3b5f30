"""The compiled contact kernel's outputs, bit for bit, against stored hashes.

``benchmarks/kernel_identity.py`` runs units that reach every branch of the kernel (part
errors, a lift-off unit, every local fault, a speed and load profile, both reducers, rv81 with
friction, every channel); the hashes in ``kernel_hashes.json`` are main b47eb04's kernel's (the
friction cases f28164f's). A refactor that
means to change nothing must keep them; a change that means to change bits updates them and
says why (and checks the accuracy against the scipy reference). Fast math lets LLVM choose the
code for the host CPU, so bit-identity is a property of one CPU and numba version: elsewhere
the test skips.
"""

import importlib.util
import json
from pathlib import Path

import numba
import pytest

ROOT = Path(__file__).resolve().parents[2]
STORED = json.loads((Path(__file__).parent / "kernel_hashes.json").read_text())


def _script():
    spec = importlib.util.spec_from_file_location("kernel_identity",
                                                  ROOT / "benchmarks" / "kernel_identity.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_kernel_outputs_bit_identical_to_the_stored_hashes():
    import llvmlite.binding as llvm

    if (llvm.get_host_cpu_name(), numba.__version__) != (STORED["host_cpu"], STORED["numba"]):
        pytest.skip("hashes stored for another CPU or numba version")
    ki = _script()
    got = {name: ki.digest(res) for name, res in ki.cases().items()}
    assert got == STORED["hashes"]
