"""The kernel's measuring tools in ``benchmarks/``: the section profiler finds every section of
today's kernel, and a rounding-level start difference stays at the rounding level."""

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
KERNEL = ROOT / "rvfault" / "dynamics" / "contact" / "_kernel.py"


def _script(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_section_profiler_counts_every_section_of_the_kernel():
    ks = _script("kernel_sections")
    source = KERNEL.read_text()
    out = ks.instrumented_source(source)            # parses (ast) or raises
    n = len(ks.SECTIONS)
    for i in range(n):
        assert out.count(f"_t{i} = _rdtsc()") == 1
        assert out.count(f"_acc[{i}] += _rdtsc() - _t{i}") == 1
    assert "_acc[-1] += _rdtsc() - _tloop" in out
    # a counter's start and end sit at the section's indentation, around its lines only
    lines = out.split("\n")
    for i in range(n):
        a = next(k for k, x in enumerate(lines) if x.strip() == f"_t{i} = _rdtsc()")
        b = next(k for k, x in enumerate(lines) if x.strip() == f"_acc[{i}] += _rdtsc() - _t{i}")
        ind = len(lines[a]) - len(lines[a].lstrip())
        assert len(lines[b]) - len(lines[b].lstrip()) == ind
        assert lines[a + 1].strip() == ks.SECTIONS[i][2]


def test_the_section_profiler_names_a_section_it_cannot_find():
    ks = _script("kernel_sections")
    broken = KERNEL.read_text().replace("lobe[k, i] = jj", "lobe[k, i] = jj  # moved")
    with pytest.raises(SystemExit, match="lobe\\[k, i\\] = jj"):
        ks.instrumented_source(broken)


def test_a_rounding_level_start_difference_stays_at_the_rounding_level():
    rg = _script("rounding_growth")
    res = rg.growth(duration=0.1, windows=2)
    for row in res["windows"]:
        for name in rg.CHANNELS:
            # the 1e-15 difference reaches the records (> 0) and stays far below the 30 dB
            # sensor noise (3e-2 of the dynamic rms); over 12 s it grows to 6e-6 at most
            assert 0.0 < row[name] < 1e-5
