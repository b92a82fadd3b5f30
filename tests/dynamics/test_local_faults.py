"""Local faults through the contact dynamics: missing and worn pins, lobe spall, bearing defects.

Each fault is an extra gap or a displacement inside the equations of motion
(:mod:`rvfault.dynamics.defects.local_faults`); the compiled kernel and the numpy/scipy reference must
agree on it, and its signature must sit at the kinematic frequency and grow with its size.
"""

import numpy as np
import pytest

from rvfault.dynamics.contact.model import contact_system, pin_terms, state_pin_loads
from rvfault.dynamics.contact.errors import pack_errors
from rvfault.dynamics.contact.statics import static_state
from rvfault.dynamics.contact.solver import simulate_contact
from rvfault.dynamics.contact.reference import simulate_contact_reference
from rvfault.dynamics.parts.kinematics import kinematics
from rvfault.dynamics.defects.local_faults import (LocalFault, bearing_displacement, characteristic_orders,
                                           draw_local, pack_local)
from rvfault.dynamics.parts.parameters import paper_operating_point
from rvfault.dynamics.checks.timing import band_errors, dynamic_rel_error, settled_comparison
from rvfault.dynamics.defects.unit_errors import UnitErrors
from rvfault.errors import ParameterError

SYS = contact_system()
G = SYS.geometry
OP = paper_operating_point()
T_IN = OP.input_torque
W = OP.input_speed
KIN = kinematics(G, W)
ZERO = UnitErrors.zero_for(G)


def _unit(*faults):
    return ZERO.replace(local_faults=tuple(faults))


def _numpy_contact(unit, r):
    """Per-pin forces (T, n_d, z_p) and disc moments (T, n_d) from a kernel run's own states,
    with the numpy contact functions (the reference path)."""
    f, loads, _ = state_pin_loads(SYS, pack_errors(unit, G), W * r.t, r.angle[0], r.velocity[0])
    return f, loads[:, :G.n_discs]


def test_missing_pin_never_loaded_its_neighbours_take_the_load():
    # quasi-static, over one lobe passage: the pin carries nothing on either disc, the loaded
    # neighbour carries more (the same moment is shared by one pin fewer) and the disc that
    # had it loaded counts one pin fewer
    miss = _unit(LocalFault("pin_missing", 1.0, index=7))
    for th in np.linspace(0.0, 0.3, 4):
        a, b = static_state(SYS, T_IN, th, ZERO), static_state(SYS, T_IN, th, miss)
        assert np.all(b.forces[:, 7] == 0.0)
        k = int(np.argmax(a.forces[:, 7]))
        assert a.forces[k, 7] > 100.0                          # loaded in the healthy unit
        assert b.loaded_pins[k] == a.loaded_pins[k] - 1
        assert b.forces[k, 6] > a.forces[k, 6] and b.forces[k, 8] > a.forces[k, 8]
        np.testing.assert_allclose(b.moment.sum(), a.moment.sum(), rtol=1e-9)  # torque balance


def test_missing_pin_kernel_against_reference():
    # 10 ms from a settled state against LSODA rtol 1e-9 on the same equations. Below the
    # datasets' 4.1 kHz cutoff within 1 % (the bound of the healthy-unit comparison); full band the sun-planet force's small
    # dynamic part is off by 4.4 % (measured, 10 ms; 0.3 % before the discs had radial
    # freedom): the missing pin lets the disc's radial modes (5.4 kHz) ring, and they drive
    # the 4.9-5.0 kHz shaft/planet modes that the period correction leaves out for this
    # reducer (a step error: it falls with substeps); 6 % bounds it.
    c = settled_comparison(SYS, _unit(LocalFault("pin_missing", 1.0, index=7)), T_IN, 0.01)
    for name, err in c["errors"].items():
        assert err < 0.06, name
    for name, err in band_errors(c["fast"], c["reference"]).items():
        assert err < 0.01, name


def _spectra(unit, channels=("transmission_error", "cycloid_moment")):
    dur = 2.0 / KIN.output_hz                                # two output revolutions
    r = simulate_contact(system=SYS, errors=unit, duration=dur, substeps=1, channels=channels)
    f = np.fft.rfftfreq(r.t.size, 1 / r.fs)
    spec = lambda x: np.abs(np.fft.rfft(x - x.mean())) / x.size  # noqa: E731
    return f, r, spec


def _line(f, a, centre):
    band = np.abs(f - centre) <= f[1]                         # within one bin (f_H / 2)
    return float(a[band].max())


def test_missing_pin_loss_of_load_once_per_orbit_and_line_family_at_zg_fH():
    # Per-pin forces from the kernel's own states: the pin is loaded once per absolute orbit
    # revolution (1/(z_g f_H)) on each disc in the healthy unit, never with the sleeve missing.
    miss = _unit(LocalFault("pin_missing", 1.0, index=7))
    for unit, loaded in ((ZERO, True), (miss, False)):
        r = simulate_contact(system=SYS, errors=unit, duration=1.5 / KIN.pin_fault_hz,
                             channels=("angle", "velocity"), substeps=1)
        f, _ = _numpy_contact(unit, r)
        on = f[:, :, 7] > 0                                   # (T, n_d)
        if loaded:
            # loaded about half an orbit revolution in each: 40-60 % of the time per disc
            assert np.all((on.mean(axis=0) > 0.35) & (on.mean(axis=0) < 0.65))
        else:
            assert not on.any()
    # line family: the disc moments at z_g f_H (the discs trade the lost load), the TE at
    # 2 z_g f_H (odd multiples cancel between the discs 180° apart); a perfect unit has none
    f, r0, spec = _spectra(ZERO)
    _, r1, _ = _spectra(miss)
    zf = KIN.pin_fault_hz
    for h in (1, 2, 3):
        assert _line(f, spec(r1.cycloid_moment[0, 0]), h * zf) > \
            20 * _line(f, spec(r0.cycloid_moment[0, 0]), h * zf) + 1e-3, h
    assert _line(f, spec(r1.transmission_error[0, 0]), 2 * zf) > \
        20 * _line(f, spec(r0.transmission_error[0, 0]), 2 * zf)


def test_pin_wear_size_monotonic_and_drive_flank():
    # the TE line at 2 z_g f_H grows with the wear depth (a sweep 5, 10, 20 µm); below the
    # missing pin's (the limit of infinite wear)
    zf = KIN.pin_fault_hz
    amps = []
    for d in (5.0, 10.0, 20.0):
        f, r, spec = _spectra(_unit(LocalFault("pin_wear", d, index=7)), ("transmission_error",))
        amps.append(_line(f, spec(r.transmission_error[0, 0]), 2 * zf))
    f, r, spec = _spectra(_unit(LocalFault("pin_missing", 1.0, index=7)), ("transmission_error",))
    amps.append(_line(f, spec(r.transmission_error[0, 0]), 2 * zf))
    assert np.all(np.diff(amps) > 0), amps
    # worn on the driving flank only: that pin loses load where its arm is positive (the
    # loaded side at a positive torque): the same quasi-static forces as an evenly worn pin
    both = static_state(SYS, T_IN, 0.1, _unit(LocalFault("pin_wear", 10.0, index=7)))
    drive = static_state(SYS, T_IN, 0.1, _unit(LocalFault("pin_wear", 10.0, index=7,
                                                          flank="drive")))
    np.testing.assert_allclose(drive.forces, both.forces, rtol=1e-9, atol=1e-9)
    healthy = static_state(SYS, T_IN, 0.1, ZERO)
    assert drive.forces[:, 7].max() < healthy.forces[:, 7].max() - 1.0


def test_lobe_spall_kernel_equals_numpy_contact_law_and_grows_with_width():
    # over one crank revolution (the spalled lobe meets the loaded zone once), the disc moments
    # recomputed with the numpy functions from the kernel's own states equal the kernel's
    # (fastmath rounding: rtol 1e-9); the disc's moment fluctuation grows with the width
    dur = 1.1 / KIN.crank_relative_hz
    stds = []
    for w in (0.0, 300.0, 600.0, 1200.0):
        unit = ZERO if w == 0 else _unit(LocalFault("lobe_spall", w, index=11, disc=1,
                                                    position=1.5))
        r = simulate_contact(system=SYS, errors=unit, duration=dur,
                             channels=("cycloid_moment", "angle", "velocity"))
        stds.append(float(r.cycloid_moment[0, 1].std()))
        if w == 1200.0:
            _, M = _numpy_contact(unit, r)
            np.testing.assert_allclose(M.T, r.cycloid_moment[0], rtol=1e-9,
                                       atol=1e-9 * np.abs(M).max())
    assert np.all(np.diff(stds) > 0), stds
    assert stds[-1] > 10 * stds[0]


def test_bearing_pulse_train_interval_slip_and_load_zone():
    # strikes at the defect frequency: mean interval 1/BPFO within the slip's standard error,
    # each interval within ±s of the nominal one (s = 1.5 %)
    f = LocalFault("crank_bearing_outer", 500.0, index=1, position=0.0, slip=0.015, phase=0.1,
                   seed=3)
    loc = pack_local([(f,)], G)
    row, slip = loc["bearing"][0], loc["slip"][0]
    t = np.arange(0, 1.0, 1 / 200000.0)
    d = bearing_displacement(row, slip, W * t, G.n_pins, G.ratio)
    starts = t[1:][(d[1:] > 0) & (d[:-1] == 0)]
    iv = np.diff(starts)
    nominal = 1 / KIN.crank_bearing_bpfo_hz
    assert np.all(np.abs(iv / nominal - 1) <= 0.015 + 2e-5 * KIN.crank_bearing_bpfo_hz / 5)
    assert abs(iv.mean() / nominal - 1) < 0.015 / np.sqrt(len(iv))
    assert iv.std() / nominal > 0.003                         # the slip is there
    # inner race: the amplitude follows the load zone once per crank revolution
    g = LocalFault("crank_bearing_inner", 500.0, index=1, position=0.0, slip=0.0, seed=3)
    loc = pack_local([(g,)], G)
    d = bearing_displacement(loc["bearing"][0], loc["slip"][0], W * t, G.n_pins, G.ratio)
    crank_angle = (G.n_pins * W * t / G.ratio + np.pi) % (2 * np.pi) - np.pi
    assert d[np.abs(crank_angle) > 0.6 * np.pi].max() == 0.0     # outside the load zone
    assert d[np.abs(crank_angle) < 0.2 * np.pi].max() > 0.5 * d.max()
    assert characteristic_orders(G)["crank_bearing_outer"] * KIN.input_hz == \
        pytest.approx(KIN.crank_bearing_bpfo_hz, rel=1e-12)


# 5-10 s of scipy reference (see test_missing_pin_kernel_against_reference)
@pytest.mark.slow
def test_bearing_defect_kernel_against_reference_when_a_roller_strikes():
    # A 2 ms window with a strike 0.5 ms in, from the fast solver's own state. The strike's
    # fall (10 % of 0.85 ms) excites the 5-11 kHz modes, which the trapezoidal rule follows
    # only with a step well below their period: at 16 substeps (3.1 µs) within 1 % (measured
    # 0.54 %, 0.05 %, 0.01 %); at 12.5 µs the mesh force's dynamic part is 55 % off, the TE
    # 0.1 % (see the contact solver's docstring for the default step).
    f = LocalFault("crank_bearing_outer", 500.0, index=1, position=0.1, slip=0.015, phase=0.3,
                   seed=4)
    unit = _unit(f)
    loc = pack_local([(f,)], G)
    row = loc["bearing"][0]
    t_strike = (row[11] + row[4] * (1 + row[5] * loc["slip"][0, 1])) / W
    pre = simulate_contact(system=SYS, errors=unit, input_torque=T_IN, substeps=4,
                           duration=round((t_strike - 5e-4) * 20000) / 20000,
                           channels=("transmission_error",))
    t0 = float(pre.t[-1])
    angle = lambda t: W * (t0 + np.asarray(t, dtype=float))  # noqa: E731
    chans = ("mesh_force", "cycloid_moment", "transmission_error")
    fast = simulate_contact(system=SYS, errors=unit, input_torque=T_IN, duration=0.002,
                            input_angle=angle, initial_state=pre.final_state, channels=chans,
                            substeps=16)
    ref, _ = simulate_contact_reference(SYS, T_IN, unit, fast.t, method="LSODA",
                                        input_angle=angle, initial_state=pre.final_state)
    healthy = simulate_contact(system=SYS, errors=ZERO, input_torque=T_IN, duration=0.002,
                               input_angle=angle, initial_state=pre.final_state, channels=chans)
    for name in chans:
        assert dynamic_rel_error(getattr(fast, name), getattr(ref, name)) < 0.01, name
    # the strike is in the window: the mesh force moves 10x more than the healthy unit's
    assert fast.mesh_force[0, 1].std() > 10 * healthy.mesh_force[0, 1].std()


def test_local_faults_in_unit_errors_round_trip_and_checks():
    rng = np.random.default_rng(0)
    faults = tuple(draw_local(rng, k, s, G) for k, s in
                   (("pin_wear", 10.0), ("lobe_spall", 500.0), ("main_bearing_outer", 800.0)))
    u = _unit(*faults)
    assert UnitErrors.from_dict(u.to_dict()) == u
    assert u != ZERO and not u.is_zero
    assert "local_faults" not in ZERO.to_dict()             # older manifests unchanged
    assert u.scaled(2.0).local_faults == faults
    with pytest.raises(ParameterError, match="size"):
        LocalFault("pin_wear", 0.0)
    with pytest.raises(ParameterError, match="bearing defects"):
        pack_local([(LocalFault("crank_bearing_outer", 100.0),
                     LocalFault("main_bearing_outer", 100.0))], G)


def test_each_class_has_a_named_feature_band_at_its_frequency():
    # the band the features read for each class sits at the class's kinematic frequency
    from rvfault.dynamics.defects.local_faults import BANDS, LOCAL_CLASSES
    from rvfault.signal.bands import characteristic_bands

    bands = {b.name: b for b in characteristic_bands(G, W)}
    orders = characteristic_orders(G)
    for c in LOCAL_CLASSES:
        assert bands[f"{BANDS[c]}_h1"].centre_hz == pytest.approx(orders[c] * KIN.input_hz,
                                                                  rel=1e-12), c


# --------------------------------------------------------------------------- tooth cracks

def test_tooth_crack_stiffness_model_limits():
    # potential-energy pair stiffness: the healthy pair within a factor 1-2.5 of the Ishikawa
    # model's (an independent tooth model; this one omits the fillet below the base circle, so
    # it is stiffer), no reduction without a crack, a reduction growing with the depth, larger
    # for the planet's (longer, thinner-rooted) tooth, largest in single contact
    from rvfault.dynamics.stiffness.mesh import ishikawa_pair_stiffness
    from rvfault.dynamics.stiffness.tooth_crack import mesh_drop_table, pair_stiffness

    s, k_ish = ishikawa_pair_stiffness(G, n_points=21)
    ratio = pair_stiffness(G, s).mean() / k_ish.mean()
    assert 1.0 < ratio < 2.5
    np.testing.assert_allclose(pair_stiffness(G, s, "planet", 1e-9), pair_stiffness(G, s),
                               rtol=1e-6)
    peaks = []
    for q in (0.1, 0.2, 0.4, 0.6):
        pos, drop = mesh_drop_table(G, "planet", q)
        peaks.append(drop.max())
        single = (pos > 0.7) & (pos < 1.0)
        assert drop[single].mean() > drop[pos < 0.3].mean()   # shared load in double contact
        assert mesh_drop_table(G, "sun", q)[1].max() < drop.max()
    assert np.all(np.diff(peaks) > 0), peaks


def test_cracked_planet_tooth_drops_its_mesh_stiffness_once_per_planet_revolution():
    # The kernel's mesh forces recomputed with the numpy cracked mesh stiffness from the
    # kernel's own states (fastmath rounding: 1e-9 of the force); that mesh's stiffness dips once
    # per planet revolution relative to the carrier (z_2 mesh periods, 1/f_cr) by the table's
    # largest drop (within the table's interpolation), the other meshes never
    from rvfault.dynamics.contact.errors import element_errors, run_mesh_stiffness
    from rvfault.dynamics.stiffness.tooth_crack import mesh_drop_table

    unit = _unit(LocalFault("planet_tooth_crack", 0.4, index=1, position=5.0))
    r = simulate_contact(system=SYS, errors=unit, duration=2.2 / KIN.crank_relative_hz,
                         channels=("mesh_force", "angle", "velocity"))
    err = pack_errors(unit, G)
    elem = element_errors(SYS, err, W * r.t, load=np.array([T_IN]))
    k = run_mesh_stiffness(SYS, err, 0, elem["angles"].mesh_phase)
    Ua = SYS.mesh_vectors
    f = k * (Ua @ r.angle[0] + elem["mesh"][0]) + SYS.mesh_damping * (Ua @ r.velocity[0])
    np.testing.assert_allclose(f, r.mesh_force[0], atol=1e-9 * np.abs(f).max())
    ratio = k / SYS.mesh_stiffness(elem["angles"].mesh_phase)
    assert ratio[0].min() == 1.0 and ratio[2].min() == 1.0
    starts = r.t[1:][(ratio[1, 1:] < 1) & (ratio[1, :-1] == 1)]
    np.testing.assert_allclose(np.diff(starts), 1 / KIN.crank_relative_hz, atol=2 / r.fs)
    assert 1 - ratio[1].min() == pytest.approx(mesh_drop_table(G, "planet", 0.4)[1].max(),
                                               rel=0.02)


# 12-25 s of scipy reference; test_missing_pin_kernel_against_reference checks the local-
# fault kernel path against its reference quickly
@pytest.mark.slow
def test_cracked_tooth_kernel_against_reference_while_it_meshes():
    # 2 ms from the fast solver's state, starting 0.5 ms before the cracked pair enters
    # contact (found from the numpy stiffness): against LSODA on the same equations, within
    # 1 %. The drop (ramped in over 0.1 mesh cycle) rings the 5-11 kHz sun and planet modes,
    # which the trapezoidal rule follows only with a fine step: 32 substeps (1.6 µs) measured
    # 0.17 %, 0.01 %, 0.00 %; the default 25 µs step is 44 % off in the mesh force's dynamic
    # part (those modes, above the sensors' band), 6 % in the disc moments, 0.1 % in the TE.
    from rvfault.dynamics.contact.errors import element_errors, run_mesh_stiffness

    unit = _unit(LocalFault("planet_tooth_crack", 0.4, index=1, position=5.0))
    err = pack_errors(unit, G)
    t = np.arange(0, 0.13, 1 / 40000)
    k = run_mesh_stiffness(SYS, err, 0, element_errors(SYS, err, W * t)["angles"].mesh_phase)
    enter = t[1:][(k[1, 1:] < k[0, 1:]) & (k[1, :-1] == k[0, :-1])]
    t0 = round((enter[enter > 0.05][0] - 5e-4) * 20000) / 20000
    pre = simulate_contact(system=SYS, errors=unit, duration=t0, substeps=4,
                           channels=("transmission_error",))
    angle = lambda tt: W * (float(pre.t[-1]) + np.asarray(tt, dtype=float))  # noqa: E731
    chans = ("mesh_force", "cycloid_moment", "transmission_error")
    fast = simulate_contact(system=SYS, errors=unit, duration=0.002, input_angle=angle,
                            initial_state=pre.final_state, channels=chans, substeps=32)
    ref, _ = simulate_contact_reference(SYS, T_IN, unit, fast.t, method="LSODA",
                                        input_angle=angle, initial_state=pre.final_state)
    for name in chans:
        assert dynamic_rel_error(getattr(fast, name), getattr(ref, name)) < 0.01, name


def test_cracked_planet_tooth_raises_the_tsa_residual_kurtosis_of_its_mesh_force():
    # TSA of the sun-planet force of the cracked planet over 6 planet revolutions (keyphase once
    # per revolution relative to the carrier); its residual (mesh harmonics of order z_2 and the
    # first shaft orders removed) and FM4 of the difference signal rise above the healthy
    # unit's (measured on a perfect unit: kurtosis 2.3 healthy, 204 at q = 0.2, 219 at 0.5)
    from rvfault.signal.indicators import fm4, kurtosis
    from rvfault.signal.tsa import difference_signal, residual_signal, tsa

    n_rev = 6
    out = {}
    for q in (0.0, 0.2, 0.5):
        unit = ZERO if q == 0 else _unit(LocalFault("planet_tooth_crack", q, index=1,
                                                    position=5.0))
        r = simulate_contact(system=SYS, errors=unit, duration=(n_rev + 0.5) /
                             KIN.crank_relative_hz, channels=("mesh_force",))
        pulses = np.arange(n_rev + 1) / KIN.crank_relative_hz + 0.2 / KIN.crank_relative_hz
        _, x = tsa(r.mesh_force[0, 1], r.fs, pulses, samples_per_rev=4096)
        res = residual_signal(x, [G.planet_teeth], n_harmonics=4)
        d = difference_signal(x, [G.planet_teeth], n_harmonics=4)
        out[q] = (float(kurtosis(res)), float(fm4(d)))
    assert out[0.5][0] > out[0.2][0] > out[0.0][0], out     # size monotonicity on the sweep
    assert out[0.5][1] > out[0.0][1] + 1.0, out


def test_cracked_sun_tooth_meets_the_planets_in_turn_evenly():
    # rv81 (z1 = 16 teeth, not a multiple of N = 3: the meshes are out of phase by thirds of a
    # mesh cycle): the cracked sun tooth's strikes on the three meshes are 1/(N (f_in − f_H))
    # apart (within one sample of 1e-5 s), each mesh once per sun revolution relative to the
    # carrier
    from rvfault.dynamics.contact.errors import element_errors, run_mesh_stiffness
    from rvfault.dynamics.presets import get_preset

    p = get_preset("rv81")
    sys81 = contact_system(p.design, p.stage)
    g = sys81.geometry
    kin = kinematics(g, W)
    unit = UnitErrors.zero_for(g).replace(local_faults=(LocalFault("sun_tooth_crack", 0.4,
                                                                   position=3.0),))
    err = pack_errors(unit, g)
    t = np.arange(0, 3 / (kin.input_hz - kin.output_hz), 1e-5)
    tau = element_errors(sys81, err, W * t)["angles"].mesh_phase
    on = run_mesh_stiffness(sys81, err, 0, tau) < sys81.mesh_stiffness(tau)
    starts = np.sort(np.concatenate([t[1:][on[j, 1:] & ~on[j, :-1]] for j in range(3)]))
    np.testing.assert_allclose(np.diff(starts), 1 / (3 * (kin.input_hz - kin.output_hz)),
                               atol=1e-5)
