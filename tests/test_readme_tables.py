"""benchmarks/readme_tables.py: the README's quoted tables come from one script (issue 23)."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _script():
    spec = importlib.util.spec_from_file_location("readme_tables",
                                                  ROOT / "benchmarks" / "readme_tables.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _payload():
    rows = []
    for direction, phases in (("cruise -> pick_place+wave", ("accelerate", "cruise", "decelerate")),
                              ("pick_place+wave -> cruise", ("cruise",))):
        for k, (feat, n) in enumerate((("time", 171), ("order", 54))):
            same, cross = 0.8 - 0.05 * k, 0.6 + 0.01 * k
            rows.append({"direction": direction, "features": feat, "n_features": n,
                         "same": same, "cross": cross, "drop": same - cross,
                         "same_sd": 0.02, "cross_sd": 0.01, "drop_sd": 0.015,
                         "cross_by_phase": {p: 0.3 + 0.1 * i for i, p in enumerate(phases)}})
    return {"rows": rows, "windows": 456}


def test_every_readme_block_has_a_generator_and_renders_its_numbers(monkeypatch, tmp_path):
    mod = _script()
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    names = [m.group(2) for m in mod.BLOCK.finditer(text)]
    assert names == ["quickstart_pin_hole", "cross_profile"] and set(names) == set(mod.BLOCKS)
    assert set(mod.SOURCES) == set(mod.BLOCKS)
    monkeypatch.setattr(mod, "_profile_benchmark", lambda dataset: _payload())
    block = mod.cross_profile(tmp_path)
    assert "| cruise -> pick_place+wave | time (171) | 0.800 (0.020) | 0.600 (0.010) | " \
           "+0.200 (0.015) |" in block
    assert "| order | 0.400 | 0.300 | 0.500 |" in block      # cruise, accelerate, decelerate
    assert "lose 0.14 accuracy against 0.20" in block        # order 0.75 - 0.61, time 0.2
    # --check names a drifted block; writing puts the rendering in place, then --check passes
    readme = tmp_path / "README.md"
    readme.write_text("a\n<!-- readme_tables: cross_profile -->\nold\n<!-- /readme_tables -->\nb\n")
    assert mod.main(["--dataset", str(tmp_path), "--readme", str(readme), "--check"]) == 1
    assert mod.main(["--dataset", str(tmp_path), "--readme", str(readme)]) == 0
    assert readme.read_text() == ("a\n<!-- readme_tables: cross_profile -->\n" + block
                                  + "<!-- /readme_tables -->\nb\n")
    assert mod.main(["--dataset", str(tmp_path), "--readme", str(readme), "--check"]) == 0
