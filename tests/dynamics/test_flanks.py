"""Two flanks per lobe (issue 21): which flank a pin touches, the coast-flank errors a reverse
run meets, the coast flank's statistics and its round trip through the manifest."""

import dataclasses
import json
import math

import numpy as np
import pytest

from rvfault.dynamics.contact.cycloid import lobe_facing, rigid_angles
from rvfault.dynamics.contact.errors import pack_errors
from rvfault.dynamics.contact.model import contact_system, pin_terms
from rvfault.dynamics.contact.solver import simulate_contact
from rvfault.dynamics.contact.statics import static_sweep
from rvfault.dynamics.defects.tolerances import (TolerancePreset, draw_part_errors,
                                                 get_tolerances, part_metrics)
from rvfault.dynamics.defects.unit_errors import UnitErrors
from rvfault.dynamics.parts.parameters import paper_operating_point
from rvfault.errors import ParameterError
from rvfault.rig.record import torque_direction

SYS = contact_system()
G = SYS.geometry
T_IN = paper_operating_point().input_torque
ZERO = UnitErrors.zero_for(G)
#: Lobe orders of a disc's lobe errors in the TE: a lobe meets the loaded zone z_p times per
#: output revolution (tests/dynamics/test_contact_model.py), so its lines are m z_p.
LOBE_ORDERS = [G.n_pins, 2 * G.n_pins, 3 * G.n_pins]
ARCSEC = 180 * 3600 / math.pi


def _lobe_draw(seed, sd=2e-6):
    """A lobe profile error pattern (n_d, z_g) [m], N(0, sd) per lobe: 2 µm is below the
    profile modification's 5 µm clearance, so no back-flank pin is pressed by it."""
    return sd * np.random.default_rng(seed).standard_normal((G.n_discs, G.cycloid_teeth))


X, Y = _lobe_draw(21), _lobe_draw(22)
NONE = np.zeros_like(X)
DRIVE_ONLY = ZERO.replace(lobe_profile=X, lobe_profile_coast=NONE)
COAST_ONLY = ZERO.replace(lobe_profile=NONE, lobe_profile_coast=X)


def test_drive_flank_is_ahead_of_the_tooth_space_centre_where_the_arm_is_positive():
    # Geometry, independent of the arm's formula: the contact point of pin i is its centre
    # moved by the pin radius along the pair normal (towards the pitch point); in the disc
    # frame it lies ahead of (d > 0) or behind (d < 0) the centre of the tooth space of the
    # lobe it faces. Every pin with a non-negligible arm has sign(d) = sign(l): l > 0 (the pins
    # that carry a positive input torque, the kernel's and pin_terms' "drive flank") is the
    # half of the lobe period ahead of its tooth space.
    th = np.linspace(0.0, 2 * np.pi, 37)
    a = rigid_angles(G, th)
    l, _, normal = pin_terms(SYS, pack_errors(None, G), th)
    gam = 2 * np.pi * np.arange(G.n_pins) / G.n_pins
    checked = 0
    for k in range(G.n_discs):
        beta = a.eccentric[k][:, None]
        contact = G.pin_circle_radius * np.exp(1j * gam) + G.pin_radius * normal[k]
        disc_angle = np.angle(contact - G.eccentricity * np.exp(1j * beta)) - a.carrier[:, None]
        jj = np.array([lobe_facing(G, k, c, np.arange(G.n_pins)) for c in a.carrier])
        space = (2 * np.pi * jj - 2 * np.pi * k / G.n_discs) / G.cycloid_teeth
        d = np.angle(np.exp(1j * (disc_angle - space)))
        # |l| below 1e-3 of its largest: the pins at the tooth-space centre and at the tips
        m = np.abs(l[k]) > 1e-3 * np.abs(l[k]).max()
        assert np.array_equal(np.sign(d[m]), np.sign(l[k][m]))
        checked += int(m.sum())
    assert checked > 2000


def test_one_profile_array_gives_both_flanks_and_equal_flanks_run_bit_identically():
    u = ZERO.replace(lobe_profile=X)
    assert np.array_equal(u.lobe_profile_coast, X) and not u.has_two_flanks
    two = ZERO.replace(lobe_profile=X, lobe_profile_coast=X.copy())
    assert two == u
    # replace(lobe_profile=...) alone sets both flanks; other replacements keep the coast flank
    assert np.array_equal(DRIVE_ONLY.replace(pin_radius=np.full(G.n_pins, 1e-7))
                          .lobe_profile_coast, NONE)
    assert np.array_equal(DRIVE_ONLY.replace(lobe_profile=Y).lobe_profile_coast, Y)
    # the kernel outputs of a unit given one profile and of one given both flanks equal are the
    # same bits (and tests/dynamics/test_kernel_identity.py holds the one-profile kernel's
    # hashes from before the two flanks)
    r = simulate_contact(system=SYS, input_torque=np.array([T_IN, T_IN, -T_IN, -T_IN]),
                         errors=[u, two, u, two], duration=0.005)
    for name in ("mesh_force", "cycloid_moment", "transmission_error", "motor_torque"):
        x = getattr(r, name)
        assert np.array_equal(x[0], x[1]) and np.array_equal(x[2], x[3]), name


def test_bad_coast_profile_and_flank_correlation_name_the_key():
    with pytest.raises(ParameterError, match="unit_errors.lobe_profile_coast"):
        ZERO.replace(lobe_profile_coast=np.zeros((2, 5)))
    with pytest.raises(ParameterError, match="unit_errors.lobe_profile_coast"):
        ZERO.replace(lobe_profile_coast=np.full((2, G.cycloid_teeth), 5e-3))
    with pytest.raises(ParameterError, match="tolerances.lobe_flank_correlation"):
        TolerancePreset("x", "", lobe_flank_correlation=1.5)


def _te_orders(te, orders):
    """Amplitudes [rad] of whole output orders of a record of exactly one output revolution."""
    spec = 2 * np.abs(np.fft.rfft(te - te.mean())) / te.size
    return spec[orders]


def _one_revolution_without_mesh_ripple():
    """The stage without mesh-stiffness ripple (the lobe lines stand alone) and one output
    revolution in 2 s at 2 kHz: ``(system, t_out [s], fs [Hz], samples, input speed [rad/s])``."""
    design = SYS.design.replace(stiffness=dataclasses.replace(SYS.design.stiffness,
                                                             mesh_harmonics=(0.0,)))
    t_out, fs = 2.0, 2000.0
    return (contact_system(design, SYS.stage), t_out, fs, int(round(t_out * fs)),
            2 * np.pi * G.ratio / t_out)


def test_a_reverse_run_meets_the_coast_flank_errors():
    # One output revolution (2 s) of units with lobe errors X on one flank only, forward
    # (T_in > 0) and reverse (T_in < 0), against a perfect unit's TE at the same torque. No
    # mesh-stiffness ripple: the lobe lines stand alone. 2 kHz output, 20 substeps: the
    # default 25 µs step.
    s, t_out, fs, n, omega = _one_revolution_without_mesh_ripple()
    # drive Y, coast X: a unit whose flanks differ; and Y on both flanks
    both = ZERO.replace(lobe_profile=Y, lobe_profile_coast=X)
    units = [ZERO, DRIVE_ONLY, COAST_ONLY, ZERO, DRIVE_ONLY, COAST_ONLY, both,
             ZERO.replace(lobe_profile=Y)]
    torques = np.array([T_IN] * 3 + [-T_IN] * 5)
    r = simulate_contact(system=s, input_torque=torques, errors=units, duration=t_out + 0.05,
                         fs=fs, substeps=20, input_speed=omega,
                         channels=("transmission_error",))
    te = r.transmission_error[:, 0, -n:]                  # the last whole output revolution
    lines = {name: _te_orders(te[i] - te[0 if i < 3 else 3], LOBE_ORDERS)
             for i, name in enumerate(["", "drive_fwd", "coast_fwd", "", "drive_rev",
                                       "coast_rev", "both_rev", "y_rev"]) if name}
    fwd = lines["drive_fwd"]
    # the lines are there: X gives 1.42 / 0.40 / 0.29 arcsec at orders 40 / 80 / 120
    assert fwd[0] * ARCSEC > 0.5
    # the flank that does not carry the load adds next to nothing: no pin touches it (the
    # errors are below the clearance) but those within one pin pitch of the tooth-space bottom,
    # where the flanks meet and the error ramps from one flank's to the other's
    # (cycloid.flank_profile): measured 0.33-0.55 % of the loaded flank's order-40 line (2e-5
    # with a step at φ = 0 instead of the ramp). 1.5 % leaves room for that only: a flank
    # mix-up would put the full lines here.
    assert np.all(lines["drive_rev"] < 0.015 * fwd[0])
    assert np.all(lines["coast_fwd"] < 0.015 * fwd[0])
    # the reverse run's lines follow the coast flank's draw: the mirror image of the forward
    # run on the drive flank with the same errors (measured within 0.24 %: the cycloid stage is
    # mirror-symmetric, the sun-planet meshes keep their line of action; 2 % allowed) ...
    np.testing.assert_allclose(lines["coast_rev"], fwd, rtol=0.02)
    # ... and a unit with other errors (Y) on its drive flank shows the same reverse lines, to
    # the ramp's share of Y (measured 1.35 % of the order-40 line at most; 3 % allowed), while
    # Y on its coast flank too gives other lines (measured 82 % of it away)
    dev = np.abs(lines["both_rev"] - lines["coast_rev"]).max()
    assert dev < 0.03 * lines["coast_rev"][0]
    assert np.abs(lines["y_rev"] - lines["coast_rev"]).max() > 10 * dev
    # the statics (pin_terms, numpy) predict the same lines at orders 40 and 80: 1000 angles of
    # the revolution (every 4th sample), measured within 0.04-0.84 %; 3 % for the dynamic
    # response at 20-40 Hz (against the lowest mode's 1.6 kHz) and the start-up's remainder.
    # Order 120 is left out: it differs by 2-3.5 % on 1000 angles, as the sweep's sampling of
    # the pins' sharp contact entries aliases onto it.
    ang = omega * r.t[-n:][::4]
    for unit, tq, name in ((DRIVE_ONLY, T_IN, "drive_fwd"), (COAST_ONLY, -T_IN, "coast_rev")):
        st = (static_sweep(s, [tq], ang, unit)["transmission_error"][0]
              - static_sweep(s, [tq], ang, ZERO)["transmission_error"][0])
        np.testing.assert_allclose(_te_orders(st, LOBE_ORDERS)[:2], lines[name][:2], rtol=0.03)


def test_a_backward_run_meets_the_coast_flank_errors_with_and_without_friction():
    # A backward run: the motor turns the input backwards (Θ̇_in < 0) and drives it
    # (T_in < 0), so the coast flanks carry the load, as in a braking run (Θ̇_in > 0,
    # T_in < 0) at the same torque. One output revolution of a perfect unit, one with lobe
    # errors X on its drive flanks only and one with X on its coast flanks only (the fixtures
    # of the reverse-run test), against the perfect unit at the same speed and torque.
    s, t_out, fs, n, omega = _one_revolution_without_mesh_ripple()
    units = [ZERO, DRIVE_ONLY, COAST_ONLY]
    from rvfault.dynamics.parts.friction import FrictionModel

    def lines(speed, friction=None):
        # a backward run as a duty cycle's segment gives it: the input angle's history (a
        # constant input_speed is a forward speed, > 0)
        r = simulate_contact(system=s, input_torque=-T_IN, errors=units,
                             duration=t_out + 0.05, fs=fs, substeps=20,
                             input_angle=lambda t: speed * np.asarray(t, dtype=float),
                             channels=("transmission_error",), friction=friction)
        te = r.transmission_error[:, 0, -n:]
        return [_te_orders(te[i] - te[0], LOBE_ORDERS) for i in (1, 2)]

    drive_braking, coast_braking = lines(omega)
    drive_back, coast_back = lines(-omega)
    # the coast flank's errors give the lines, the drive flank's next to nothing (the ramp at
    # the tooth-space bottom only: 1.5 % as in the reverse-run test)
    assert coast_back[0] * ARCSEC > 0.5
    assert np.all(drive_back < 0.015 * coast_back[0])
    # frictionless, the pins' loads depend on the angle and the torque's sense, not on the
    # sense of rotation: the backward run's lines are the braking run's (the record runs
    # through the same angles in the other order; the dynamic response at 20-40 Hz, against
    # the lowest mode's 1.6 kHz, is all that differs: measured 1.2e-4, 1e-3 allowed)
    np.testing.assert_allclose(coast_back, coast_braking, rtol=1e-3)
    # with friction the coast flank still carries the lines (drive flank measured 0.35 %), and
    # the two runs now differ: the pins' friction opposes the sliding, whose sense is the
    # rotation's, so its couple on the discs adds to the load in one run and takes from it in
    # the other (measured 0.7 / 21 / 11 % at orders 40 / 80 / 120; a friction that ignored the
    # sense of rotation would leave them equal, as frictionless)
    fm = FrictionModel()
    drive_f, coast_f = lines(-omega, fm)
    assert coast_f[0] * ARCSEC > 0.5 and np.all(drive_f < 0.015 * coast_f[0])
    coast_fb = lines(omega, fm)[1]
    assert np.max(np.abs(np.asarray(coast_f) / coast_fb - 1)) > 0.05


def test_flank_statistics_of_the_calibrated_preset():
    p = get_tolerances("calibrated")
    assert p.lobe_flank_correlation == 0.5
    units = [draw_part_errors(np.random.default_rng(i), p, G) for i in range(300)]
    d = np.array([u.lobe_profile for u in units])
    c = np.array([u.lobe_profile_coast for u in units])
    # the per-disc offset is common to both flanks: the flanks' disc means differ only by the
    # mean of 39 lobe-scatter differences, σ √(2(1-ρ_f)/39) = 0.16 σ (measured at most 0.51 σ
    # over 600 discs, three seeds); 1.5 σ is nine of those, while an offset drawn per flank
    # (σ_offset = 2.5 σ) would differ by 3.5 σ rms
    np.testing.assert_allclose(d.mean(axis=2), c.mean(axis=2), atol=1.5 * p.lobe_profile_sd)
    # the lobe scatter about it correlates with ρ_f = 0.5 and has the preset's σ on both flanks.
    # 300 units x 39 lobes (the discs share 95 % of their pattern): the sample correlation's
    # standard error (1 - ρ²)/√11700 = 0.007 (measured 0.490-0.503 over three seeds), ±0.05
    # is seven of them; the σ ratio's 1/√(2·11700) = 0.7 % (measured within 1.8 %), 5 %
    sd_ = d - d.mean(axis=2, keepdims=True)
    sc = c - c.mean(axis=2, keepdims=True)
    rho = float(np.sum(sd_ * sc) / math.sqrt(np.sum(sd_ ** 2) * np.sum(sc ** 2)))
    assert abs(rho - 0.5) < 0.05, rho
    assert np.std(sc) == pytest.approx(np.std(sd_), rel=0.05)
    # every other part is the one-profile draw (the coast flank is drawn last)
    one = draw_part_errors(np.random.default_rng(0), dataclasses.replace(
        p, lobe_flank_correlation=1.0), G)
    assert not one.has_two_flanks and units[0].has_two_flanks
    assert one == units[0].replace(lobe_profile_coast=units[0].lobe_profile)
    m = part_metrics(units[0], G)
    assert m["lobe_profile_coast_pp"] == np.ptp(units[0].lobe_profile_coast, axis=1).tolist()


def test_the_coast_flank_round_trips_through_the_manifest_text():
    from rvfault.datasets.schema import manifest_text

    u = draw_part_errors(np.random.default_rng(3), "calibrated", G)
    back = UnitErrors.from_dict(json.loads(json.dumps(u.to_dict())))
    assert back == u and np.array_equal(back.lobe_profile_coast, u.lobe_profile_coast)
    # a dict written before the two flanks: the coast flanks take the drive flanks' errors
    old = {k: v for k, v in u.to_dict().items() if k != "lobe_profile_coast"}
    assert np.array_equal(UnitErrors.from_dict(old).lobe_profile_coast, u.lobe_profile)
    p = get_tolerances("calibrated")
    doc = json.loads(manifest_text({"tolerances": p.to_dict(),
                                    "units": {"0": part_metrics(u, G)}}))
    assert TolerancePreset.from_dict(doc["tolerances"]) == p
    assert doc["units"]["0"]["lobe_profile_coast_pp"] == pytest.approx(
        np.ptp(u.lobe_profile_coast, axis=1).tolist(), rel=0, abs=0)


def test_torque_direction():
    assert torque_direction(1.0) == "forward" and torque_direction(0.0) == "forward"
    assert torque_direction(np.array([-1.0, -1e-9])) == "reverse"
    assert torque_direction(np.array([2.0, -0.5, 1.0])) == "reversing"
    with pytest.raises(ParameterError, match="input_torque"):
        torque_direction([np.nan])


REVERSE = """
name = "reverse"
model = "contact"
reducer = "rv81"
seed = 21
[faults]
classes = ["healthy"]
tolerances = "calibrated"
[operating]
speeds_rpm = [1944.0]
loads = [1.0, -1.0]
[record]
units_per_cell = 1
duration_s = 0.05
fs_hz = 10240.0
channels = ["transmission_error"]
[generation]
batch_runs = 2
"""


def test_a_scenario_runs_a_unit_in_reverse_and_the_runs_table_says_so(tmp_path):
    import pyarrow.parquet as pq

    from rvfault.datasets.generation import generate
    from rvfault.datasets.scenario import parse_scenario

    sc = tmp_path / "reverse.toml"
    sc.write_text(REVERSE, encoding="utf-8")
    generate(sc, tmp_path / "out", jobs=1, progress=False)
    runs = pq.read_table(tmp_path / "out" / "runs" / "part-00000.parquet").to_pandas()
    assert runs["direction"].tolist() == ["forward", "reverse"]
    assert (np.sign(runs["input_torque_Nm"]) == [1, -1]).all()
    assert runs["unit_id"].nunique() == 1                 # one unit, both flanks
    # the reverse run's TE has the other sign: the contact moved to the coast flanks
    sig = pq.read_table(tmp_path / "out" / "signals" / "part-00000.parquet").to_pandas()
    te = [np.mean(v) for v in sig["values"]]
    assert te[0] < 0 < te[1]
    # the manifest's unit figures hold both flanks' profile ranges
    m = json.loads((tmp_path / "out" / "manifest.json").read_text())
    fig = next(iter(m["units"].values()))
    assert len(fig["lobe_profile_coast_pp"]) == G.n_discs
    assert fig["lobe_profile_coast_pp"] != fig["lobe_profile_drive_pp"]
    assert m["tolerances"]["lobe_flank_correlation"] == 0.5
    # the paper-linear model has one flank: a negative load there names the key
    from rvfault.errors import ScenarioError

    with pytest.raises(ScenarioError, match="operating.loads"):
        parse_scenario(REVERSE.replace('model = "contact"', 'model = "paper-linear"')
                       .replace('reducer = "rv81"', 'reducer = "paper"')
                       .replace('tolerances = "calibrated"\n', ""), "r.toml")


def test_the_flank_error_is_continuous_across_the_tooth_space_bottom():
    from rvfault.dynamics.contact.cycloid import flank_profile

    phi = np.linspace(-np.pi + 1e-3, np.pi - 1e-3, 20001)
    e = flank_profile(G, 3e-6, -2e-6, np.cos(phi), np.sin(phi))
    # the drive flank's value ahead of the bottom, the coast flank's behind, beyond one pin pitch
    pitch = 2 * np.pi / G.n_pins
    assert np.all(e[(phi > pitch) & (phi < np.pi - pitch)] == 3e-6)
    assert np.all(e[(phi < -pitch) & (phi > -np.pi + pitch)] == -2e-6)
    # no step between: the largest change between neighbouring angles is the ramp's slope
    # (5 µm over 2 sin(2π/z_p) of sin φ) times the step, ~1e-9 m, against the 5 µm a step
    # would make; at the tips (φ = ±π) the lobe (and its errors) change anyway
    assert np.abs(np.diff(e)).max() < 1e-2 * 5e-6
    # equal flanks: their value, exactly
    assert np.all(flank_profile(G, 1.7e-6, 1.7e-6, np.cos(phi), np.sin(phi)) == 1.7e-6)
