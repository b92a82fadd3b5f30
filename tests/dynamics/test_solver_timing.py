"""rvfault bench's contact keys: what they measure and how they are combined."""

import math

import pytest

from rvfault.dynamics.checks.timing import contact_benchmark


# 15-30 s: times every contact case of rvfault bench; the contact solver's accuracy is
# checked against scipy in tests/dynamics/test_contact_solver.py (the quick short case)
@pytest.mark.slow
def test_contact_bench_keys_include_the_rv81_cases():
    # a tiny run: 2 ms reference windows, 2 runs x 50 ms for the speed
    b = contact_benchmark(ref_duration=0.002, batch=2, batch_duration=0.05, liftoff=False)
    for key in ("contact_speedup", "contact_error", "contact_run_s_per_s"):
        assert math.isfinite(b[key]) and b[key] > 0, key
    worst = b["contact_errors_rv81"]
    assert set(worst) == {"mesh_force", "cycloid_moment", "transmission_error"}
    for load in ("1", "0.25"):
        for name, e in b[f"contact_errors_rv81_load_{load}"].items():
            assert e <= worst[name]
    # contact_error is the worst of the paper unit and the rv81 cases
    assert b["contact_error"] == max(*b["contact_errors"].values(), *worst.values())
    # 2 ms windows are short for a dynamic-part rms (1.4 % measured; the 10 ms bench gives
    # 0.63 %): a loose bound that still catches a broken solver or a wrong reference
    assert b["contact_error"] < 0.05
    # the fault units are reported apart, as the worst of their own cases
    faults = [v for k, v in b.items() if k.startswith("contact_errors_rv81_") and "x_load_" in k]
    assert len(faults) == 2
    assert b["contact_error_faults"] == max(e for f in faults for e in f.values())
