"""Fault catalogue, unit draws and the sideband family each fault class raises."""

import numpy as np
import pytest

from rvfault.errors import ParameterError
from rvfault.dynamics.defects.fault_classes import (DISTRIBUTED_CLASSES, FAULT_CLASSES, LOCAL_CLASSES, SHARING,
                                FaultSpec, draw_equivalent_errors, max_severity, severity_mm)
from rvfault.dynamics.defects.error_sources import ERROR_SOURCES

TYPICAL = np.array([s.typical for s in ERROR_SOURCES])
NAMES = [s.name for s in ERROR_SOURCES]


def test_catalogue_covers_the_issue_classes_and_every_source():
    assert set(DISTRIBUTED_CLASSES) == {"pin_hole", "cycloid_pitch", "cycloid_runout",
                                        "carrier_hole", "bearing_runout"}
    assert set(FAULT_CLASSES) == {"healthy", *DISTRIBUTED_CLASSES, *LOCAL_CLASSES}
    raised = {s for c in FAULT_CLASSES.values() for s in c}
    assert raised == set(NAMES) == set(SHARING)


def test_faultspec_validation_and_label():
    assert FaultSpec().label == "healthy" and FaultSpec().severity == 0.0
    assert FaultSpec(("pin_hole", "carrier_hole"), 2.0).label == "pin_hole+carrier_hole"
    with pytest.raises(ParameterError, match="fault.classes"):
        FaultSpec(("gear_crack",), 2.0)
    with pytest.raises(ParameterError, match="fault.severity"):
        FaultSpec(("pin_hole",), 0.0)
    # pin_hole_cumulative is 0.115 mm typical: 1 mm at 8.70x
    with pytest.raises(ParameterError, match="1 mm"):
        FaultSpec(("pin_hole",), max_severity(["pin_hole"]) + 0.1)
    assert severity_mm(FaultSpec(("carrier_hole",), 3.0)) == {"carrier_hole": pytest.approx(0.06)}


@pytest.mark.parametrize("seed", range(5))
def test_healthy_units_within_tolerance_with_physical_disc_phases(seed):
    e = draw_equivalent_errors(np.random.default_rng(seed), FaultSpec(), tolerance=1.0)
    a, p = np.asarray(e.amplitudes), np.asarray(e.phases)
    assert np.all(a >= 0) and np.all(a <= TYPICAL[:, None])
    for i, name in enumerate(NAMES):
        kind = SHARING[name]
        if kind == "anti":
            assert a[i, 1] == a[i, 0]
            assert np.isclose(np.cos(p[i, 1] - p[i, 0]), -1.0)   # half a crank revolution
        elif kind == "common":
            assert a[i, 1] == a[i, 0] and p[i, 1] == p[i, 0]
        else:
            assert a[i, 1] != a[i, 0]                         # drawn per disc


def test_fault_raises_its_sources_and_keeps_the_healthy_draws():
    healthy = np.asarray(draw_equivalent_errors(np.random.default_rng(3), FaultSpec()).amplitudes)
    for cls in DISTRIBUTED_CLASSES:
        sources = FAULT_CLASSES[cls]
        if cls == "healthy":
            continue
        a = np.asarray(draw_equivalent_errors(np.random.default_rng(3), FaultSpec((cls,), 4.0)).amplitudes)
        for i, name in enumerate(NAMES):
            if name in sources:
                assert a[i, 0] == pytest.approx(4.0 * TYPICAL[i])
                if SHARING[name] == "disc":
                    assert a[i, 1] == healthy[i, 1]                # the faulty disc is disc 1
                else:
                    assert a[i, 1] == a[i, 0]
            else:
                np.testing.assert_array_equal(a[i], healthy[i])


def test_each_fault_class_raises_its_predicted_sideband_family():
    """Housing accelerometer around the odd orders of the eccentric rotation, n·z_g·f_H (n = 1, 3).

    The pin-force pattern of disc k turns with its eccentric (absolute speed z_g·f_H, since
    z_p - z_g = 1) over the fixed pins; the discs' eccentrics are half a turn apart, so the m-th
    angular order of the summed pin forces is ``P_m e^{imβ} (M_1 + (-1)^m M_2)``: the even
    orders carry the total load (constant by torque balance), the odd ones the difference of the
    disc moments. A source acting on the two discs differently ("anti" or "disc" sharing) moves
    that difference at its own frequency and raises ``n z_g f_H ± f_error`` (n odd); a source
    common to both discs does not. Small-period sources modulate at the crank frequency f_cr,
    large-period ones at f_H. Four units per class share their healthy draws (same generator per
    unit), severity 6. Measured ratios (this seed, 19:30 UTC): small family 4.9 (pin_hole),
    7.8 (cycloid_pitch), 1.00 for the large-only classes; large family 7.8, 2.4, 2.2, 1.6 for
    the classes with a disc-specific large source, 1.00 for pin_hole (its large source,
    pin_hole_cumulative, is common to both discs). Thresholds leave margin: raised > 2
    (small) / > 1.3 (large), untouched within ±25 %.
    """
    from rvfault.rig import sensors
    from rvfault.dynamics.parts.kinematics import kinematics
    from rvfault.dynamics.parts.parameters import OperatingPoint, reducer_example
    from rvfault.dynamics.linear.solver import make_problem, simulate_problem
    from rvfault.signal.spectra import amplitude_spectrum
    from rvfault.dynamics.linear.stability import startup_time
    from rvfault.units import rpm_to_rad_s

    design = reducer_example()
    g = design.geometry
    # 3000 rpm: f_H = 0.41 Hz, so 10 s puts the output sidebands 4 bins from the carrier
    op = OperatingPoint(rpm_to_rad_s(3000.0), 10.337)
    k = kinematics(g, op.input_speed)
    U = 4
    specs = [FaultSpec((c,), 6.0) for c in ("healthy", *DISTRIBUTED_CLASSES)]
    errs = [draw_equivalent_errors(np.random.default_rng([7, u]), s) for s in specs for u in range(U)]
    problem = make_problem(design, [op] * len(errs), errs)
    setup = sensors.SensorSetup(fs=8192.0)
    T, ts = 10.0, startup_time(problem.matrices) + 0.03
    res = simulate_problem(problem, T + ts + 0.01, setup.fs,
                           channels=sensors.required_groups(["acc_housing_1"]), dtype=np.float32)
    sig, _ = sensors.measure(res, k, g, setup, ["acc_housing_1"], ts, int(T * setup.fs))
    f, A = amplitude_spectrum(sig["acc_housing_1"].astype(float), setup.fs)
    df = f[1]
    eccentric_hz = g.cycloid_teeth * k.output_hz

    def family(mod):          # peak within ±1 bin (Hann main lobe), both sides, n = 1, 3
        tot = 0.0
        for n in (1, 3):
            for s in (1, -1):
                j = int(round(abs(n * eccentric_hz + s * mod) / df))
                tot = tot + A[:, j - 1:j + 2].max(-1)
        return tot.reshape(len(specs), U).mean(1)

    paper = ("healthy", *DISTRIBUTED_CLASSES)          # the paper-linear classes
    small = dict(zip(paper, family(k.crank_relative_hz) / family(k.crank_relative_hz)[0]))
    large = dict(zip(paper, family(k.output_hz) / family(k.output_hz)[0]))
    for cls in paper:
        sources = FAULT_CLASSES[cls]
        if cls == "healthy":
            continue
        acting = {next(s.period for s in ERROR_SOURCES if s.name == n) for n in sources
                  if SHARING[n] != "common"}
        if "small" in acting:
            assert small[cls] > 2.0, f"{cls}: z_g f_H ± f_cr family only {small[cls]:.2f}x healthy"
        else:
            assert 0.75 < small[cls] < 1.25, f"{cls}: no small-period source, yet {small[cls]:.2f}x"
        if "large" in acting:
            assert large[cls] > 1.3, f"{cls}: z_g f_H ± f_H family only {large[cls]:.2f}x healthy"
        else:
            assert 0.75 < large[cls] < 1.25, f"{cls}: no large-period source, yet {large[cls]:.2f}x"
