"""Shaft-synchronous averages of every shaft (issue 22), on synthetic records whose answer is
known: a tooth impulse once per revolution of one shaft, angles from a synthetic keyphase and
encoder at rv81's kinematics."""

import numpy as np
import pytest

from rvfault.dynamics.presets import get_reducer
from rvfault.features import synchronous as S

G = get_reducer("rv81").geometry
FS = 10240.0


def test_shaft_and_mesh_orders_of_rv81():
    o = S.shaft_orders(G)
    assert {k: round(v, 9) for k, v in o.items()} == {"input": 81.0, "sun": 80.0,
                                                       "crank": 40.0, "pin_pass": 39.0,
                                                       "output": 1.0}
    m = S.mesh_orders(G)
    # cycloid mesh 1560 and sun-planet mesh 1280 per output revolution
    assert m == {"input": (), "sun": (16,), "crank": (39, 32), "pin_pass": (40,),
                 "output": (1560, 1280)}


def test_scopes_follow_the_slowest_speed():
    # 0.5 s windows at 1000 rpm: the crank (8.2 Hz) turns 4.1 times, the output 0.1 times;
    # a 14.6 s record (3 output revolutions) holds the output 3 times
    sc = S.shaft_scopes(G, FS, {1000.0: 5120, 1500.0: 5120}, int(14.58 * FS))
    assert sc == {"input": "window", "sun": "window", "crank": "window",
                  "pin_pass": "window", "output": "record"}
    assert S.shaft_scopes(G, FS, {1000.0: 5120}, int(1.5 * FS))["output"] is None


def _record(seconds, rpm, impulse_shaft=None, seed=0):
    n = int(seconds * FS)
    t = np.arange(n) / FS
    f_in = rpm / 60.0
    rng = np.random.default_rng(seed)
    th_in = f_in * t + 0.123                                   # [rev]
    kp = np.where((th_in % 1.0) < 0.01, 5.0, 0.0)
    th_out = th_in / 81.0
    x = 0.1 * rng.standard_normal(n)
    if impulse_shaft is not None:
        q = S.shaft_orders(G)[impulse_shaft]
        ph = (th_out * q) % 1.0
        x += 5.0 * np.exp(-0.5 * ((ph - 0.3) / 0.002) ** 2)     # one impulse per revolution
    return x, kp, np.mod(2 * np.pi * th_out, 2 * np.pi)


def test_input_angle_from_keyphase():
    x, kp, _ = _record(2.0, 1500.0)
    phi = S.input_angle(kp, FS, 1500.0)
    t = np.arange(kp.size) / FS
    # the fitted line through the edges: slope within 1e-5 of 25 rev/s (edges quantised to
    # one sample, 40 ms apart, averaged by the fit), phase within a sample (1/410 rev)
    slope = np.polyfit(t, phi, 1)[0]
    assert abs(slope - 25.0) < 25.0 * 1e-5
    assert abs((phi[0] - 0.123 + 0.5) % 1.0 - 0.5) < 2.5 / 410


@pytest.mark.parametrize("shaft", ["crank", "pin_pass", "sun"])
def test_an_impulse_per_revolution_shows_in_its_shaft_only(shaft):
    L = 5120
    x, kp, ang = _record(3.0, 1500.0, impulse_shaft=shaft)
    xh, kph, angh = _record(3.0, 1500.0, seed=1)
    starts = np.arange(0, x.size - L + 1, L)
    scopes = {s: "window" for s in ("input", "sun", "crank", "pin_pass")}
    V, names = S.synchronous_features({"acc": np.stack([x, xh])}, np.stack([kp, kph]),
                                      np.stack([ang, angh]), FS, 1500.0, G, starts, L, scopes)
    col = {n: i for i, (_, n) in enumerate(names)}
    nw = len(starts)
    faulty, healthy = V[:nw], V[nw:]
    k = faulty[:, col[f"{shaft}_tsa_kurtosis"]]
    # a Gaussian impulse of 0.002 rev in 0.1-rms noise: the average keeps it, kurtosis >> 3;
    # noise alone averages to a Gaussian (kurtosis 3 within ~1 over a few hundred points)
    assert k.min() > 10.0
    assert np.abs(healthy[:, col[f"{shaft}_tsa_kurtosis"]] - 3.0).max() < 1.5
    assert np.all(faulty[:, col[f"{shaft}_async_ratio"]] < 0.5)
    assert np.all(healthy[:, col[f"{shaft}_async_ratio"]] > 0.8)   # noise does not repeat


def test_record_scope_is_the_same_on_every_window():
    L = 5120
    x, kp, ang = _record(7.0, 1500.0, impulse_shaft="output")   # 2.16 output revolutions
    starts = np.arange(0, x.size - L + 1, L)
    V, names = S.synchronous_features({"acc": x[None]}, kp[None], ang[None], FS, 1500.0, G,
                                      starts, L, {"output": "record"})
    assert [n for _, n in names] == list(S.metric_names("output"))
    assert np.all(V == V[0])
    assert V[0, names.index(("acc", "output_tsa_kurtosis"))] > 10.0


def test_class_periods_say_what_a_record_resolves():
    # local_faults before issue 22: 3 s records at 1000 rpm hold 0.62 output revolutions, so
    # the lobe spall's output-revolution average is not resolved; 3 revolutions (14.6 s) are
    per = S.class_periods(G, ["healthy", "lobe_spall", "sun_tooth_crack"], (1000.0, 1500.0), 3.0)
    assert "healthy" not in per
    out = per["lobe_spall"]["output"]
    assert abs(out["period_s"] - 81 * 60 / 1000.0) < 1e-9 and out["averaged_over"] is None
    assert per["lobe_spall"]["crank"]["averaged_over"] == "window"
    assert per["sun_tooth_crack"]["sun"]["averaged_over"] == "window"
    per = S.class_periods(G, ["lobe_spall"], (1000.0,), 3 * 4.86)
    assert per["lobe_spall"]["output"]["averaged_over"] == "record"
