"""The scenario key ``record.liftoff_substeps`` on the rig: only the runs in which a disc lifts
off are integrated again, with the finer step."""

import numpy as np

from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.parts.parameters import OperatingPoint, paper_operating_point
from rvfault.dynamics.presets import get_preset
from rvfault.dynamics.defects.unit_errors import UnitErrors
from rvfault.rig.record import record_batch
from rvfault.rig.sensors import SensorSetup

P = get_preset("paper")
G = contact_system(P.design, P.stage).geometry
OP = paper_operating_point()


def _lifting_unit():
    # a 150 µm once-per-revolution pin-hole (cumulative pitch) error at 25 % load: disc 1 leaves
    # the pins for part of every pin-pattern cycle (tests/dynamics/test_contact_solver.py)
    gam = 2 * np.pi * np.arange(G.n_pins) / G.n_pins
    return UnitErrors.zero_for(G).replace(pin_tangential=150e-6 * np.sin(gam + 0.4))


def _record(**kw):
    ops = [OperatingPoint(OP.input_speed, 0.25 * OP.input_torque)] * 2
    units = [UnitErrors.zero_for(G), _lifting_unit()]
    return record_batch(P.design, ops, units, SensorSetup(fs=20480.0),
                        ["acc_housing_1", "transmission_error"], 0.03, model="contact",
                        stage=P.stage, **kw)


def test_only_lifting_runs_are_integrated_again():
    coarse, fine = _record(), _record(liftoff_substeps=8)
    assert coarse.summaries["liftoff_fraction"][1].max() > 0.01       # it does lift off (3 %)
    assert coarse.summaries["liftoff_fraction"][0].max() == 0.0
    for c in ("acc_housing_1", "transmission_error"):
        # the unit that stays on the pins: the same bytes
        np.testing.assert_array_equal(fine.signals[c][0], coarse.signals[c][0])
        # the lifting one: integrated again; the same physics, a finer step (the change is
        # the part of the free disc's 5-11 kHz ringing the coarse step misses; measured 0.8 %
        # of the housing acceleration's std and 8e-6 of the TE's: bound 3 %)
        a, b = coarse.signals[c][1], fine.signals[c][1]
        assert not np.array_equal(a, b)
        assert np.sqrt(np.mean((a - b) ** 2)) < 0.03 * np.std(a)
