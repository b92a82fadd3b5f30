"""Friction in the equations of motion of the dynamic contact model (issue 21 item 1): the
frictionless limit, the compiled kernel against the scipy reference with friction, the power
balance, the dynamic efficiency against the quasi-static one, the loss against μ, the scenario
key."""

import numpy as np
import pytest

from rvfault.dynamics.checks.timing import dynamic_rel_error, typical_unit
from rvfault.dynamics.contact.losses import efficiency
from rvfault.dynamics.contact.model import contact_system
from rvfault.dynamics.contact.reference import simulate_contact_reference
from rvfault.dynamics.contact.solver import FORCE_CHANNELS, simulate_contact
from rvfault.dynamics.parts.friction import FrictionModel
from rvfault.dynamics.presets import get_preset
from rvfault.units import rpm_to_rad_s

P = get_preset("rv81")
SYS = contact_system(P.design, P.stage)
T_R = P.rated_input_torque
W_R = rpm_to_rad_s(P.rated_input_speed_rpm)
#: Θ_in of one crank revolution (the needle bearings' loads turn with the crank) [rad]
CRANK_SPAN = 2 * np.pi * SYS.geometry.ratio / SYS.geometry.n_pins
#: the start is the frictionless quasi-static state: 20 ms lets the friction's step settle
#: (the slowest mode the step excites, the input shaft on the motor element, rings at
#: ~1 kHz with a few per cent damping: 20 cycles)
SETTLE = 0.02
MECHANISMS = ("pins", "needle", "support", "main", "mesh")


def _unit(seed=0):
    return typical_unit(SYS.geometry, np.random.default_rng(seed))


def _steady(friction, torque=T_R, speed=W_R, unit=None, window=None):
    """A settled run over one crank revolution (or ``window`` seconds): mean motor torque
    [N·m], mean friction powers [W] per mechanism, the result."""
    window = CRANK_SPAN / speed if window is None else window
    ch = ("motor_torque", "transmission_error") + (("friction_power",) if friction else ())
    r = simulate_contact(system=SYS, input_torque=torque, input_speed=speed, errors=unit,
                         duration=SETTLE + window, channels=ch, friction=friction)
    i0 = int(round(SETTLE * r.fs))
    power = (dict(zip(MECHANISMS, r.friction_power[0, :, i0:].mean(axis=-1)))
             if friction else None)
    return float(r.motor_torque[0, 0, i0:].mean()), power, r


def test_friction_off_is_the_frictionless_kernel_bit_for_bit():
    unit = _unit()
    ch = FORCE_CHANNELS + ("pin_force_resultant", "loaded_pins")
    a = simulate_contact(system=SYS, input_torque=T_R, errors=unit, duration=0.005, channels=ch)
    b = simulate_contact(system=SYS, input_torque=T_R, errors=unit, duration=0.005, channels=ch,
                         friction=None)
    # every coefficient zero: the friction path adds zeros; its pin loop (the normal loads and
    # the friction's sums together) is another summation order under fast math, so the same to
    # rounding (1e-9 of each channel's largest value bounds it, measured 1e-13), not bit for bit
    c = simulate_contact(system=SYS, input_torque=T_R, errors=unit, duration=0.005,
                         channels=ch + ("friction_power",), friction=FrictionModel().scaled(0.0))
    assert b.friction_power is None and not np.any(c.friction_power)
    for name in ch:
        x, y, z = getattr(a, name), getattr(b, name), getattr(c, name)
        assert np.array_equal(x, y), name
        assert np.max(np.abs(z - x)) <= 1e-9 * np.max(np.abs(x)), name


def _reference_pair(duration):
    unit = _unit(1)
    fm = P.friction
    pre = simulate_contact(system=SYS, errors=unit, input_torque=T_R, input_speed=W_R,
                           duration=SETTLE, substeps=4, channels=("transmission_error",),
                           friction=fm)
    t0 = float(pre.t[-1])
    angle = lambda t: W_R * (t0 + np.asarray(t, dtype=float))  # noqa: E731
    ch = ("mesh_force", "cycloid_moment", "transmission_error", "motor_torque")
    fast = simulate_contact(system=SYS, errors=unit, input_torque=T_R, duration=duration,
                            input_angle=angle, initial_state=pre.final_state, friction=fm,
                            channels=ch)
    ref, _ = simulate_contact_reference(SYS, T_R, unit, fast.t, method="LSODA",
                                        input_angle=angle, initial_state=pre.final_state,
                                        friction=fm)
    return fast, ref, ch


def test_kernel_against_the_scipy_reference_with_friction_short():
    # 1 ms (the reference's numpy rhs is slow): the kernel lags σ and the bearing moments by
    # one 24 µs step, the reference does not; the channels (means included, where the
    # friction shows: the motor torque carries the losses) agree to 1e-3 of their rms
    # (measured 1e-6 to 8e-5; frictionless 5e-7 to 3e-5); the dynamic parts are the slow test's
    fast, ref, ch = _reference_pair(0.001)
    for name in ch:
        a, b = getattr(fast, name), getattr(ref, name)
        assert np.sqrt(np.mean((a - b) ** 2)) < 1e-3 * np.sqrt(np.mean(b ** 2)), name


@pytest.mark.slow
def test_kernel_against_the_scipy_reference_with_friction_dynamic_part():
    # 5 ms, the dynamic parts below the datasets' 4.1 kHz anti-aliasing cutoff (8th-order
    # Butterworth both ways, the outer eighths dropped), within 1 % (measured 0.02-0.2 %).
    # The motor torque's dynamic part is 3e-4 of its mean (1.4e-3 N·m rms on 5.7 N·m): the
    # frictionless kernel already differs from the reference by 3.8 % of that (the existing
    # reference tests leave the channel out), with friction 5.2 %. Its mean carries the
    # friction's loss (0.62 N·m of 5.7): frictionless it agrees to 3e-6, with friction to
    # 2.4e-5 (the lagged σ and bearing moments: 2e-4 of the loss), so 1e-4
    import scipy.signal

    fast, ref, ch = _reference_pair(0.005)
    sos = scipy.signal.butter(8, 4096.0, fs=fast.fs, output="sos")
    n = fast.t.size
    keep = slice(n // 8, n - n // 8)
    for name in ch:
        a = scipy.signal.sosfiltfilt(sos, getattr(fast, name), axis=-1)[..., keep]
        b = scipy.signal.sosfiltfilt(sos, getattr(ref, name), axis=-1)[..., keep]
        if name == "motor_torque":
            assert dynamic_rel_error(a, b) < 0.1
            assert a.mean() == pytest.approx(b.mean(), rel=1e-4)
        else:
            assert dynamic_rel_error(a, b) < 0.01, name


def test_power_balance_input_is_output_plus_friction_losses():
    # steady running at rated torque and speed over one crank revolution: the motor's power
    # T_m Θ̇_in = the load's T_in Θ̇_in + Σ friction dissipations + damping + the change of the
    # stored energy. The last two are measured on the frictionless run (its T_m − T_in is
    # what they take): below 1e-4 of the friction losses, so the balance holds to 1 %
    unit = _unit(2)
    T_m, power, _ = _steady(P.friction, unit=unit)
    loss = sum(power.values())
    T_0, _, _ = _steady(None, unit=unit)
    damping = (T_0 - T_R) * W_R
    assert abs(damping) < 1e-4 * loss
    assert abs((T_m - T_R) * W_R - loss) < 0.01 * loss
    assert all(power[k] > 0 for k in MECHANISMS)


def test_dynamic_efficiency_is_the_quasi_static_one_at_rated():
    # a perfect unit at rated torque and speed: the dynamics' mean over one crank revolution
    # against contact/losses.efficiency (6 quasi-static states over the same revolution, σ
    # kinematic). The pins' elastic vibration and the damping move the mean by less than 1e-5
    # of the power; the quasi-static average over 6 angles against the dynamics' over every
    # step is the rest (the needle and support loads turn once per crank revolution, the pins'
    # friction ripples at the lobe passing): 5e-4 in efficiency (measured 4e-5)
    T_m, power, _ = _steady(P.friction)
    st = efficiency(SYS, P.friction, T_R, W_R)
    assert T_R / T_m == pytest.approx(st["efficiency"], abs=5e-4)
    for k in MECHANISMS:          # each mechanism's loss within 1 % of its quasi-static one
        assert power[k] == pytest.approx(st["losses"][k], rel=0.01), k


def test_loss_grows_with_mu():
    # the pins' coefficient 0.02 -> 0.05 -> 0.1 (the bearings' and meshes' fixed): the pins'
    # dissipation and the motor torque grow, and each pins' loss is the quasi-static one of its
    # μ within 1 % (not exactly in proportion to μ: the friction couple opposes the
    # transmission, so the normal forces grow with μ too; measured 5.5x for 5x μ)
    res, static = [], []
    for mu in (0.02, 0.05, 0.1):
        fm = P.friction.replace(pin=mu)
        res.append(_steady(fm))
        static.append(efficiency(SYS, fm, T_R, W_R)["losses"]["pins"])
    pins = [p["pins"] for _, p, _ in res]
    torque = [t for t, _, _ in res]
    assert pins[0] < pins[1] < pins[2] and torque[0] < torque[1] < torque[2]
    assert pins == pytest.approx(static, rel=0.01)


def test_scenario_key(tmp_path):
    from pathlib import Path

    from rvfault.datasets.batch import RecordSettings
    from rvfault.datasets.scenario import load_scenario
    from rvfault.errors import ScenarioError

    import re

    path = Path(__file__).resolve().parents[2] / "scenarios" / "quickstart.toml"
    # the quickstart without its friction line (the default), and with a placeholder for it
    shipped = path.read_text(encoding="utf-8").replace("{", "{{").replace("}", "}}")
    text = re.sub(r'(?m)^friction = "\w+"', 'friction = "{}"', shipped)
    assert 'friction = "{}"' in text
    base = re.sub(r'(?m)^friction = "\{\}".*\n', "", text).format()
    default = tmp_path / "default.toml"
    default.write_text(base, encoding="utf-8")
    sc = load_scenario(default)
    assert sc.friction == "off" and sc.sensor_setup().friction is None
    good = tmp_path / "good.toml"
    good.write_text(text.format("preset"), encoding="utf-8")
    sc = load_scenario(good)
    want = get_preset(sc.reducer).friction
    assert sc.friction == "preset" and sc.sensor_setup().friction == want
    assert RecordSettings.of(sc).friction == want
    bad = tmp_path / "bad.toml"
    bad.write_text(text.format("on"), encoding="utf-8")
    with pytest.raises(ScenarioError, match="record.friction"):
        load_scenario(bad)


def test_the_rig_records_the_friction_of_its_setup():
    # a constant-speed rig recording at rated load with SensorSetup(friction=preset): the
    # torque channel's mean rises by the losses over the speed (the quasi-static efficiency's
    # motor torque within 1 %: the sensor chain's anti-aliasing and the perfect unit's
    # vibration move the mean by far less)
    from rvfault.dynamics.defects.unit_errors import UnitErrors
    from rvfault.dynamics.parts.parameters import OperatingPoint
    from rvfault.rig.record import record_batch
    from rvfault.rig.sensors import SensorSetup

    ops = [OperatingPoint(W_R, T_R)]
    unit = [UnitErrors.zero_for(SYS.geometry)]
    mean = {}
    for f in (None, P.friction):
        rec = record_batch(P.design, ops, unit, SensorSetup(fs=10240.0, friction=f),
                           ["motor_torque"], 0.05, model="contact", stage=P.stage)
        mean[f is None] = float(rec.signals["motor_torque"][0].astype(float).mean())
    st = efficiency(SYS, P.friction, T_R, W_R)
    assert mean[True] == pytest.approx(T_R, rel=1e-3)
    assert mean[False] - mean[True] == pytest.approx(st["motor_torque"] - T_R, rel=0.01)
    with pytest.raises(Exception, match="friction"):
        SensorSetup(friction="preset")


def test_the_reaction_channels_carry_the_pins_friction():
    """The pins' friction reaches the housing: pin_force_resultant is each pin's normal force
    plus its sliding friction, checked against an independent construction from the kernel's
    own states: the normal forces by the numpy contact law, the friction from the disc's rigid
    motion alone (the disc point at the contact Q moves at ``Ω_H ẑ×(Q − P)`` about its
    instantaneous centre P = e z_p ê; the friction on the disc is ``−μ F tanh(|v_Q|/v_reg)
    v̂_Q``, against that sliding). And the main bearings carry it: the housing stays in
    balance (pins + main bearings + the sun's bearings), while the frictionless run's main
    bearing force differs by about μ of the pins' net force on the two discs."""
    from rvfault.dynamics.contact.errors import element_errors, pack_errors
    from rvfault.dynamics.contact.model import state_pin_loads

    g = SYS.geometry
    unit = _unit(2)
    ch = ("angle", "velocity", "pin_force_resultant", "main_bearing_force", "sun_reaction")
    fm = P.friction
    r = simulate_contact(system=SYS, input_torque=T_R, input_speed=W_R, errors=unit,
                         duration=0.01, channels=ch, friction=fm)
    th = W_R * r.t
    err = pack_errors(unit, g)
    f, _, normal = state_pin_loads(SYS, err, th, r.angle[0], r.velocity[0])
    fk = np.moveaxis(f, 0, 1)                                        # (n_d, T, z_p)
    beta = element_errors(SYS, err, th)["angles"].eccentric          # (n_d, T)
    gam = 2 * np.pi * np.arange(g.n_pins) / g.n_pins
    Q = g.pin_circle_radius * np.exp(1j * gam) + g.pin_radius * normal
    Pc = g.eccentricity * g.n_pins * np.exp(1j * beta)[..., None]
    vq = 1j * (W_R / g.ratio) * (Q - Pc)                              # disc at Q, rigid motion
    drag = -fm.pin * fk * np.tanh(np.abs(vq) / fm.regularisation_speed) * vq / np.abs(vq)
    normal_only = -(fk * normal).sum(axis=-1)
    with_friction = normal_only - drag.sum(axis=-1)                   # on the housing
    got = r.pin_force_resultant[0][:, 0] + 1j * r.pin_force_resultant[0][:, 1]
    scale = np.abs(normal_only[:, 1:]).max()
    # the friction is μ = 0.05 of the normal forces, across them: a resultant without it
    # misses by 5 % (measured 0.050)
    miss = np.abs(got[:, 1:] - normal_only[:, 1:]).max() / scale
    assert 0.02 < miss < 0.1
    # with it, to the elastic slip rates the rigid motion leaves out (σ saturates: |v_Q| is
    # 10-40 v_reg): 1e-4 of the resultant (measured 2e-8)
    err_rel = np.abs(got[:, 1:] - with_friction[:, 1:]).max() / scale
    assert err_rel < 1e-4, err_rel
    total = (r.pin_force_resultant[0].sum(axis=0) + r.main_bearing_force[0]
             + r.sun_reaction[0])
    assert np.max(np.abs(total)) < 1e-6 * np.max(np.abs(r.pin_force_resultant))
