"""Local faults seen by the rig's sensors: they act inside the dynamics, the transfer path carries
them to the housing (nothing is added at a sensor)."""

import numpy as np

from rvfault.dynamics.parts.kinematics import kinematics
from rvfault.dynamics.defects.local_faults import LocalFault
from rvfault.dynamics.parts.parameters import OperatingPoint
from rvfault.dynamics.presets import get_preset
from rvfault.dynamics.defects.tolerances import draw_part_errors
from rvfault.dynamics.defects.unit_errors import UnitErrors
from rvfault.rig.record import record_batch
from rvfault.rig.sensors import SensorSetup
from rvfault.signal.spectra import amplitude_spectrum, envelope_spectrum
from rvfault.units import rpm_to_rad_s

P = get_preset("rv81")
G = P.design.geometry
W = rpm_to_rad_s(1500.0)
KIN = kinematics(G, W)
#: The housing modes (2.4 and 3.9 kHz) below the 4 kHz anti-aliasing cut: the envelope band.
BAND = (1500.0, 3500.0)


def _record(units, channels, duration, snr_db=30.0):
    ops = [OperatingPoint(W, P.rated_input_torque)] * len(units)
    seeds = [np.random.SeedSequence(1, spawn_key=(i,)) for i in range(len(units))]
    rec = record_batch(P.design, ops, units, SensorSetup(fs=10240.0, snr_db=snr_db), channels,
                       duration, seeds, model="contact", stage=P.stage)
    return rec


def _line(f, a, centre):
    return a[..., np.abs(f - centre) <= f[1]].max(axis=-1)   # within one bin


def test_bearing_outer_race_defect_envelope_peaks_at_bpfo_and_grows_with_width():
    # A calibrated healthy unit and the same unit with an outer-race defect on the support
    # bearing of crank 1, 300 and 1000 µm wide, at rated load, 30 dB SNR, 3 s (a 0.33 Hz bin).
    # The envelope spectrum of the housing acceleration in the housing-mode band: the faulty
    # units' envelope peaks within one bin of BPFO (71.9 Hz) and stands 5x above the median
    # level around it (the noise floor; measured 11x and 27x), the 1 mm defect's is the largest
    # line in 2-200 Hz; the healthy unit has nothing there above 5x its floor (measured 2.7x:
    # the skirt of its mesh-modulation lines).
    base = draw_part_errors(np.random.default_rng(5), "calibrated", G)
    units = [base] + [base.replace(local_faults=(LocalFault(
        "crank_bearing_outer", w, index=1, position=0.2, slip=0.015, phase=0.3, seed=9),))
        for w in (300.0, 1000.0)]
    rec = _record(units, ["acc_housing_1"], 3.0)
    f, E = envelope_spectrum(rec.signals["acc_housing_1"], rec.fs, band=BAND)
    fd = KIN.crank_bearing_bpfo_hz
    floor = np.median(E[:, (f > 0.5 * fd) & (f < 1.5 * fd) & (np.abs(f - fd) > 3 * f[1])], axis=1)
    line = _line(f, E, fd)
    assert line[0] < 5 * floor[0]
    near = np.abs(f - fd) <= 5 * f[1]
    for i in (1, 2):
        assert abs(f[near][np.argmax(E[i][near])] - fd) <= f[1], i   # the local peak
        assert line[i] > 5 * floor[i], i
    low = (f > 2) & (f < 200)                 # 1 mm: the largest line of the whole envelope
    assert abs(f[low][np.argmax(E[2][low])] - fd) <= f[1]
    assert line[0] < line[1] < line[2]                        # size monotonicity


def test_missing_pin_line_family_at_zg_fH_in_te_and_housing_vibration():
    # A perfect unit with and without pin 7's sleeve, two output revolutions (6.5 s: a 0.15 Hz
    # bin resolves z_g f_H = 12.04 Hz from f_cr = 12.35 Hz). TE: the line at 2 z_g f_H (the odd
    # multiples cancel between the discs) appears (the perfect unit has none); the envelope of
    # the housing acceleration (the pins' loads on the housing through the transfer path) has
    # its 2 z_g f_H line more than doubled.
    zero = UnitErrors.zero_for(G)
    miss = zero.replace(local_faults=(LocalFault("pin_missing", 1.0, index=7),))
    rec = _record([zero, miss], ["acc_housing_1", "transmission_error"], 6.5, snr_db=None)
    zf = KIN.pin_fault_hz
    f, A = amplitude_spectrum(rec.signals["transmission_error"], rec.fs)
    te = _line(f, A, 2 * zf)
    assert te[1] > 100 * te[0] + 1e-7
    f, E = envelope_spectrum(rec.signals["acc_housing_1"], rec.fs, band=BAND)
    env = _line(f, E, 2 * zf)
    assert env[1] > 2 * env[0]


def test_faultspec_local_sizes_kind_and_unit_draw():
    import pytest

    from rvfault.errors import ParameterError
    from rvfault.dynamics.defects.fault_classes import FaultSpec

    s = FaultSpec(("pin_wear",), 0.0, model="contact", sizes=(("pin_wear", 20.0),))
    assert (s.severity, s.kind, s.label) == (20.0, "local", "pin_wear")
    m = FaultSpec(("pin_hole", "lobe_spall"), 3.0, model="contact",
                  sizes=(("lobe_spall", 800.0),))
    assert (m.severity, m.kind) == (3.0, "mixed")
    with pytest.raises(ParameterError, match="contact"):
        FaultSpec(("pin_wear",), 20.0, sizes=(("pin_wear", 20.0),))
    with pytest.raises(ParameterError, match="sizes"):
        FaultSpec(("pin_wear",), 20.0, model="contact")
    # a faulty unit keeps every part error of the healthy unit of the same seed
    healthy = draw_part_errors(np.random.default_rng(4), "calibrated", G)
    faulty = draw_part_errors(np.random.default_rng(4), "calibrated", G, fault=("pin_hole", "pin_wear"),
                       severity=3.0, sizes={"pin_wear": 20.0})
    assert np.array_equal(faulty.lobe_profile, healthy.lobe_profile)
    assert faulty.local_faults[0].kind == "pin_wear" and faulty.local_faults[0].size == 20.0
    again = draw_part_errors(np.random.default_rng(4), "calibrated", G, fault=("pin_hole", "pin_wear"),
                      severity=3.0, sizes={"pin_wear": 20.0})
    assert again == faulty                                    # same seed, same unit
