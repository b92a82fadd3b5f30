"""Tests of rvfault.dynamics.contact.model: assembly, torque balance, load paths, static solver."""

import dataclasses
import math

import numpy as np
import pytest

from rvfault.dynamics.contact.model import contact_system, pin_terms
from rvfault.dynamics.contact.errors import pack_errors
from rvfault.dynamics.contact.statics import (stage_stiffness, static_state, static_sweep,
                                              stiffness_report)
from rvfault.dynamics.contact.cycloid import cycloid_stage_example
from rvfault.dynamics.assembly.matrices import system_matrices
from rvfault.dynamics.parts.parameters import paper_operating_point, reducer_example
from rvfault.dynamics.defects.unit_errors import UnitErrors
from rvfault.errors import ParameterError

from _units import random_unit

SYS = contact_system()
G = SYS.geometry
T_IN = paper_operating_point().input_torque
ZERO = UnitErrors.zero_for(G)


def _random_unit(seed, scale=10e-6):
    return random_unit(G, seed, scale)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_torque_balance_and_no_tension(seed):
    # Statics: Σ_k M_k = z_g (z2/z1) T_in at any angle and any errors (the carrier gets the rest
    # of i T_in from the cranks): exact up to the Newton tolerance (rtol 1e-9).
    unit = _random_unit(seed)
    angle = 0.37 + seed
    for frac in (0.25, 1.0):
        st = static_state(SYS, frac * T_IN, angle, unit)
        expected = G.cycloid_teeth * G.planet_teeth / G.sun_teeth * frac * T_IN
        assert st.moment.sum() == pytest.approx(expected, rel=1e-9)
        assert np.all(st.forces >= 0.0)
        # the pins' moments make up each disc's moment
        l, _, _ = pin_terms(SYS, pack_errors(unit, G), np.array([angle]))
        np.testing.assert_allclose((st.forces * l[:, 0]).sum(axis=1), st.moment, rtol=1e-12)
        # output torque balance: mean mesh forces carry T_in on the sun (rtol 1e-9)
        assert st.mesh_force.sum() * G.sun_base_radius == pytest.approx(frac * T_IN, rel=1e-9)


def test_zero_errors_half_load_each_disc_and_pattern_repeats_at_cycloid_mesh_period():
    # One cycloid-mesh period of the input angle later the pattern is the same, moved by one pin
    # (the eccentric turns backwards: pin i takes pin i+1's place... checked both ways).
    period = 2 * math.pi * G.ratio / (G.n_pins * G.cycloid_teeth)
    a = 0.21
    s0 = static_state(SYS, T_IN, a, ZERO)
    s1 = static_state(SYS, T_IN, a + period, ZERO)
    # half the load each, up to the crank's torsion between its two eccentrics (disc 0 sits on
    # the second crank mass, disc 1 on the third, k_23 = 2.95e5 N·m/rad): 9e-5 here, rtol 5e-4
    np.testing.assert_allclose(s0.moment, s0.moment.sum() / 2, rtol=5e-4)
    shifted = [np.roll(s1.forces, k, axis=1) for k in (-1, 1)]
    err = min(np.max(np.abs(x - s0.forces)) for x in shifted)
    assert err < 1e-9 * s0.forces.max()
    # z_p even: both discs carry the same pattern (in phase), scaled by their moments
    f0 = np.sort(s0.forces[0]) / s0.moment[0]
    f1 = np.sort(s0.forces[1]) / s0.moment[1]
    np.testing.assert_allclose(f0, f1, rtol=5e-4, atol=1e-6)


def _radially_held(system):
    K = np.array(system.K_lin)
    for r in system.radial_vectors:
        K += 1e18 * np.outer(r, r)
    return dataclasses.replace(system, K_lin=K)


def test_linear_limit_equals_the_paper_linear_model():
    # No clearance, no error, every driving pin loaded: M_k = (Σ k_n l²) s_k, so the static TE
    # must equal the paper-linear model's with k_cp = Σ k_n l² at that angle (same elements,
    # the per-crank split has the lumped element's total): rtol 1e-9.
    # The discs are held radially here (their radial elements 1e18 N/m: 1e-10 of the pins'
    # compliance): the paper's model has no radial coordinate.
    stage = SYS.stage.replace(pin_circle_modification=0.0, pin_radius_modification=0.0)
    sys0 = _radially_held(contact_system(SYS.design, stage))
    angle = 0.5
    st = static_state(sys0, T_IN, angle, ZERO)
    l, _, _ = pin_terms(sys0, pack_errors(ZERO, G), np.array([angle]))
    assert np.all(st.loaded_pins == np.count_nonzero(l[:, 0] > 0, axis=1))
    k_cp = float(st.stiffness[0])
    design = SYS.design.replace(stiffness=dataclasses.replace(SYS.design.stiffness,
                                                             cycloid_pin=k_cp))
    m = system_matrices(design, paper_operating_point())
    t = angle / paper_operating_point().input_speed           # same mesh phase at constant speed
    q = np.linalg.solve(m.K(t), m.F(t, T_IN, np.zeros(2), np.zeros(2)))
    assert st.transmission_error == pytest.approx(q[m.index("carrier")], rel=1e-9)


def test_stage_stiffness_rigidity_and_lost_motion_in_catalogue_range():
    # design target: the paper's k_cp per disc at rated load (choice of the support stiffness,
    # within 2 %); whole-reducer rigidity 50-200 N·m/arcmin and lost motion 0.5-2 arcmin
    # (RV reducers of this size); every driving pin loaded at rated load (deflections ~100 µm
    # against 5 µm gaps).
    assert stage_stiffness(SYS, n_angles=4) == pytest.approx(2.8268e5, rel=0.02)
    rep = stiffness_report(SYS, n_angles=4)
    assert 50 < rep["rigidity_nm_per_arcmin"] < 200
    assert 0.5 < rep["lost_motion_arcmin"] < 2.0
    assert 18 <= rep["loaded_pins_mean"] <= 21
    # the clearance part of the lost motion: twice the first-contact rotation (0.29 arcmin each)
    assert rep["lost_motion_arcmin"] > 2 * 0.29


def test_low_load_engages_fewer_pins():
    sw = static_sweep(SYS, [0.01 * T_IN, 0.05 * T_IN, T_IN], [0.3], ZERO)
    n = sw["loaded_pins"][:, 0, 0]
    assert n[0] < n[1] <= n[2]


def test_carrier_hole_error_makes_planet_loads_unequal():
    # a 20 µm tangential carrier-hole error on crank 0: its planet is moved along its line of
    # action by 20 µm·cos α, resisted by the soft eccentric bearings: unequal sharing of several
    # newtons on 233 N (zero errors: equal to 1e-9).
    s0 = static_state(SYS, T_IN, 0.3, ZERO)
    assert np.ptp(s0.mesh_force) < 1e-9 * s0.mesh_force.mean()
    hole = np.zeros((3, 2))
    hole[0, 1] = 20e-6
    s1 = static_state(SYS, T_IN, 0.3, ZERO.replace(carrier_hole=hole))
    assert np.ptp(s1.mesh_force) > 1.0
    assert s1.mesh_force.sum() == pytest.approx(s0.mesh_force.sum(), rel=1e-9)


def test_eccentric_phase_error_loads_that_crank_more():
    # both eccentrics of crank 0 ahead along their orbits (disc 0's eccentric at +x, so +y is
    # ahead for it; disc 1's at −x, so −y): a phase error of that crank, which then pushes first
    ecc = np.zeros((3, 2, 2))
    ecc[0, 0, 1] = 10e-6
    ecc[0, 1, 1] = -10e-6
    s1 = static_state(SYS, T_IN, 0.3, ZERO.replace(eccentric_runout=ecc))
    assert s1.mesh_force[0] > s1.mesh_force[1] + 1.0
    assert s1.mesh_force[1] == pytest.approx(s1.mesh_force[2], rel=1e-6)


def _orders(unit, n=1248):
    """Static TE and disc-0 moment over one output revolution (no mesh-stiffness ripple), minus
    those of a perfect unit: their order spectra (amplitudes)."""
    design = SYS.design.replace(stiffness=dataclasses.replace(SYS.design.stiffness,
                                                             mesh_harmonics=(0.0,)))
    s = contact_system(design, SYS.stage)
    angles = 2 * np.pi * G.ratio * np.arange(n) / n
    sw = static_sweep(s, [T_IN], angles, unit)
    sw0 = static_sweep(s, [T_IN], angles, ZERO)
    te = sw["transmission_error"][0] - sw0["transmission_error"][0]
    m0 = sw["moment"][0, :, 0] - sw0["moment"][0, :, 0]
    spec = lambda x: 2 * np.abs(np.fft.rfft(x - x.mean())) / n  # noqa: E731
    return spec(te), spec(m0)


def test_single_pin_error_orders_zg_in_the_load_split_2zg_in_the_te():
    # Pins are fixed in the housing: a pin meets disc 0's eccentric z_g times per output
    # revolution, disc 1's half an eccentric revolution later. The load moves from one disc to
    # the other at order z_g (disc moment), while in the TE the two discs' contributions cancel
    # at the odd multiples of z_g (z_p even, discs 180° apart): the TE line is 2 z_g = 78.
    pin = np.zeros(G.n_pins)
    pin[3] = 20e-6
    te, m0 = _orders(ZERO.replace(pin_radial=pin))
    assert int(np.argmax(m0[1:200])) + 1 == G.cycloid_teeth
    assert int(np.argmax(te[1:200])) + 1 == 2 * G.cycloid_teeth
    assert te[G.cycloid_teeth] < 1e-2 * te[2 * G.cycloid_teeth]
    # a lobe of one disc meets the loaded zone z_p times per output revolution: order 40 in the
    # TE (the other disc has no error to cancel it)
    lobe = np.zeros((2, G.cycloid_teeth))
    lobe[0, 5] = 20e-6
    te, m0 = _orders(ZERO.replace(lobe_profile=lobe))
    assert int(np.argmax(te[1:200])) + 1 == G.n_pins
    assert int(np.argmax(m0[1:200])) + 1 == G.n_pins


def test_static_state_needs_a_load():
    with pytest.raises(ParameterError, match="input_torque"):
        static_state(SYS, 0.0, 0.0)


def test_stage_example_for_another_design_checks_crank_count():
    st = cycloid_stage_example(reducer_example())
    assert st.n_cranks == 3
