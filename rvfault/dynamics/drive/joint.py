"""The joint drive: a speed-controlled PMSM turning the reducer and its link along a profile.

The contact model prescribes the input angle Θ_in(t) and computes the elastic deviations about
the rigid motion. This module gives it a *real* Θ_in(t): the rigid-body motion of motor rotor,
reducer and link under the load torque, with a PI speed loop of finite bandwidth following the
commanded profile, so that the measured speed lags and overshoots the command.

Equations (all at the input shaft; i the reduction ratio, θ_out = Θ_in / i + θ₀ the joint angle
with θ₀ the link's angle at Θ_in = 0)::

    J_tot Θ̈ = T_m − T_L(t, θ_out, θ̇_out) / i
    J_tot  = J_rotor + Σ J_k ρ_k² (reducer, ``rigid_body_mode``) + J_link / i²
    T_m    = K_p (ω_cmd − Θ̇) + K_i ∫ (ω_cmd − Θ̇) dt + f_ff J_tot Θ̈_cmd
    K_p    = J_tot ω_c,  K_i = K_p ω_c / 4,  ω_c = 2π · speed_bandwidth_hz

(crossover ω_c, PI zero a quarter below it: 76° phase margin; the current loop is taken as
ideal, its bandwidth being 5-10 times the speed loop's in servo drives). The integral of the
speed error is the position error, so the angle follows the command too.

The load at the joint (:class:`JointLoad`, resisting positive motion)::

    T_L = T_0 + (m l + m_p l_p H(t − t_p)) g cos θ_out + T_c tanh(θ̇_out / ε) + c θ̇_out

with H the payload step (the payload's inertia ``m_p l_p²`` joins the link's at t_p) and the
Coulomb sign smoothed over ε = 0.01 rad/s of joint speed (the drive's step resolves it:
``T_c / (ε J i²) ≪ fs``).

**Decoupling.** The speed loop's bandwidth (tens of Hz) lies far below the elastic modes of the
reducer (the lowest: 1.6 kHz on the rv81 preset at rated load, 833 Hz on the paper's reducer),
so the elastic deviations do not feed back on the loop: the drive is integrated first on the rigid model, then the contact
model runs with ``input_angle = Θ_in``, ``input_acceleration = Θ̈_in`` and the load history.
The contact model's motor torque then equals the drive's torque (less the rotor's inertia
torque) to the elastic ripple (tested in ``tests/dynamics/test_drive.py``).

**Motor current.** A drive reports the torque-producing (q-axis) current
``i_q = T_em / k_t + ripple`` with T_em the electromagnetic torque (the coupling torque plus
``J_rotor Θ̈``). The ripple of a PMSM drive that is modelled (a measured-current effect: it does
not act on the mechanics):

* the 6th electrical harmonic, ``a₆ I_rated cos(6 p Θ + φ₆)``: the 5th and 7th harmonics of the
  back-EMF and the inverter dead time seen in the rotating frame;
* a phase-current sensor offset ``I_off cos(p Θ + φ₁)`` (1st electrical harmonic);
* a sensor gain mismatch ``(g/2) |i_q| cos(2 p Θ + φ₂)`` (2nd electrical harmonic).

PWM ripple (switching at 8-16 kHz, above the anti-aliasing band) and cogging torque are not
modelled.

Examples
--------
>>> from rvfault.dynamics.drive.profiles import SCurve
>>> r = simulate_drive(SCurve(1.0, 1.0, 5.0, 50.0), ratio=81.0, reducer_inertia=2e-4,
...                    motor=Motor(), load=JointLoad(mass=10.0, arm=0.3), duration=2.0)
>>> bool(abs(r.angle(2.0) / 81.0 - 1.0) < 1e-3)   # the joint settles where it was sent (1.3 s)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError

__all__ = ["Motor", "JointLoad", "JointMotion", "DriveResponse", "simulate_drive", "motor_current",
           "reducer_inertia", "GRAVITY", "DRIVE_FS"]

#: Standard gravity [m/s²].
GRAVITY = 9.80665
#: Rate of the drive's fixed-step RK4 integration [Hz] (ω_c h = 0.05 at 30 Hz bandwidth).
DRIVE_FS = 4000.0
#: Joint speed over which the Coulomb friction changes sign [rad/s].
COULOMB_SMOOTHING = 0.01


def _num(what, v, lo=None, lo_open=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ParameterError(what, f"must be a finite number, got {v!r}", "give an SI value")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise ParameterError(what, f"must be {'>' if lo_open else '>='} {lo:g}, got {v!r}",
                             "give a physical value")


@dataclass(frozen=True)
class Motor:
    """A speed-controlled PMSM servo motor [SI].

    Attributes
    ----------
    speed_bandwidth_hz : float
        Crossover of the speed loop [Hz].
    feedforward : float
        Fraction of the acceleration torque fed forward from the command [-] (0: none).
    rotor_inertia : float
        Rotor inertia [kg·m²].
    torque_constant : float
        k_t [N·m/A].
    pole_pairs : int
        p [-].
    rated_current : float
        I_rated [A] (scales the 6th-harmonic ripple).
    ripple_6th : float
        a₆: 6th-harmonic current ripple, fraction of I_rated [-].
    offset_current : float
        I_off: phase-current sensor offset [A].
    gain_mismatch : float
        g: relative gain mismatch of the phase-current sensors [-].
    ripple_phases : tuple of float
        φ₁, φ₂, φ₆ [rad].
    """

    speed_bandwidth_hz: float = 30.0
    feedforward: float = 0.0
    rotor_inertia: float = 1.2e-4
    torque_constant: float = 0.6
    pole_pairs: int = 4
    rated_current: float = 8.5
    ripple_6th: float = 0.02
    offset_current: float = 0.08
    gain_mismatch: float = 0.01
    ripple_phases: tuple = (0.3, 1.1, 2.0)

    def __post_init__(self):
        from ..._checks import positive

        # the rigid drive model needs the loop far below the reducer's elastic modes (>800 Hz)
        positive("motor.speed_bandwidth_hz", self.speed_bandwidth_hz, maximum=400.0,
                 fix="give a speed-loop crossover in (0, 400] Hz, far below the elastic modes")
        positive("motor.torque_constant", self.torque_constant)
        positive("motor.rated_current", self.rated_current)
        positive("motor.pole_pairs", self.pole_pairs, integer=True,
                 fix="give the motor's pole pairs, e.g. 4")
        for n in ("feedforward", "rotor_inertia", "ripple_6th", "offset_current",
                  "gain_mismatch"):
            _num(f"motor.{n}", getattr(self, n), 0.0)


@dataclass(frozen=True)
class JointLoad:
    """The load of the joint at the reducer output [SI]; every term resists positive motion.

    Attributes
    ----------
    constant : float
        T_0 [N·m].
    mass, arm : float
        Link mass m [kg] and the distance l of its centre of mass from the axis [m]
        (gravity torque ``m g l cos θ_out``).
    angle_offset : float
        θ₀: joint angle at Θ_in = 0 [rad] (θ_out = 0: the link horizontal).
    link_inertia : float
        Link inertia about the joint axis [kg·m²].
    coulomb, viscous : float
        T_c [N·m] and c [N·m·s/rad] of the output friction.
    payload_mass, payload_arm, payload_time : float
        m_p [kg] at l_p [m] picked up at t_p [s] of the profile (a step of load and inertia).
    """

    constant: float = 0.0
    mass: float = 0.0
    arm: float = 0.0
    angle_offset: float = 0.0
    link_inertia: float = 0.0
    coulomb: float = 0.0
    viscous: float = 0.0
    payload_mass: float = 0.0
    payload_arm: float = 0.0
    payload_time: float = 0.0

    def __post_init__(self):
        _num("load.constant", self.constant)
        _num("load.angle_offset", self.angle_offset)
        _num("load.payload_time", self.payload_time)
        for n in ("mass", "arm", "link_inertia", "coulomb", "viscous", "payload_mass",
                  "payload_arm"):
            _num(f"load.{n}", getattr(self, n), 0.0)

    def inertia(self, t) -> np.ndarray:
        """Joint-side inertia of link and payload at profile time t [kg·m²]."""
        t = np.asarray(t, dtype=float)
        return self.link_inertia + self.payload_mass * self.payload_arm ** 2 * (
            t >= self.payload_time)

    def torque(self, t, angle, speed) -> np.ndarray:
        """T_L [N·m] at profile time t, joint angle θ_out [rad] and speed θ̇_out [rad/s]
        (without the inertia torque)."""
        t = np.asarray(t, dtype=float)
        ml = self.mass * self.arm + self.payload_mass * self.payload_arm * (t >= self.payload_time)
        return (self.constant + ml * GRAVITY * np.cos(angle)
                + self.coulomb * np.tanh(np.asarray(speed) / COULOMB_SMOOTHING)
                + self.viscous * speed)


@dataclass(frozen=True)
class JointMotion:
    """What a profile run of the rig is: the joint's commanded profile, its load and the motor.

    Attributes
    ----------
    profile
        A :mod:`rvfault.dynamics.drive.profiles` profile of the joint (output) angle [rad].
    load : JointLoad
    motor : Motor
    name : str
        A label (the scenario's profile name).
    """

    profile: object
    load: JointLoad = JointLoad()
    motor: Motor = Motor()
    name: str = ""

    @property
    def duration(self) -> float:
        """The profile's duration [s]."""
        from .profiles import pieces

        return float(pieces(self.profile).end)


def reducer_inertia(system) -> float:
    """Σ J_k ρ_k² of a contact system: its inertia reflected to the input [kg·m²]."""
    from ..contact.model import rigid_body_mode

    rho = rigid_body_mode(system)
    return float(np.sum(np.asarray(system.J) * rho ** 2))


@dataclass(frozen=True, eq=False)
class DriveResponse:
    """The drive's rigid-body motion on its grid; callables of solver time for the contact model.

    Attributes
    ----------
    t : ndarray
        Solver time [s] (the profile starts at ``t_profile_start``).
    command_angle, command_speed, command_acceleration : ndarray
        Θ_cmd [rad], ω_cmd [rad/s], Θ̈_cmd [rad/s²] at the input.
    input_angle, input_speed, input_acceleration : ndarray
        Θ_in [rad], Θ̇_in [rad/s], Θ̈_in [rad/s²] of the rigid motion.
    motor_torque : ndarray
        T_m, the electromagnetic torque [N·m].
    load_torque : ndarray
        The joint's load at the input, ``(T_L + J_link θ̈_out) / i`` [N·m] (what the reducer
        carries: the contact model's load history).
    ratio, t_profile_start : float
    motor : Motor
    profile
        The joint profile commanded.
    """

    t: np.ndarray
    command_angle: np.ndarray
    command_speed: np.ndarray
    command_acceleration: np.ndarray
    input_angle: np.ndarray
    input_speed: np.ndarray
    input_acceleration: np.ndarray
    motor_torque: np.ndarray
    load_torque: np.ndarray
    ratio: float
    t_profile_start: float
    motor: Motor
    profile: object = None

    def _hermite(self, t, y, dy):
        t = np.asarray(t, dtype=float)
        h = self.t[1] - self.t[0]
        x = np.clip((t - self.t[0]) / h, 0.0, self.t.size - 1 - 1e-12)
        k = np.floor(x).astype(np.int64)
        s = x - k
        h00, h10 = 2 * s ** 3 - 3 * s ** 2 + 1, s ** 3 - 2 * s ** 2 + s
        h01, h11 = -2 * s ** 3 + 3 * s ** 2, s ** 3 - s ** 2
        return h00 * y[k] + h10 * h * dy[k] + h01 * y[k + 1] + h11 * h * dy[k + 1]

    def angle(self, t):
        """Θ_in(t) [rad]: cubic Hermite interpolation of angle and speed (C¹)."""
        return self._hermite(t, self.input_angle, self.input_speed)

    def speed(self, t):
        """Θ̇_in(t) [rad/s]: cubic Hermite interpolation of speed and acceleration."""
        return self._hermite(t, self.input_speed, self.input_acceleration)

    def acceleration(self, t):
        """Θ̈_in(t) [rad/s²], linear interpolation."""
        return np.interp(np.asarray(t, dtype=float), self.t, self.input_acceleration)

    def commanded_speed(self, t):
        """ω_cmd(t) [rad/s], exact from the profile."""
        from .profiles import evaluate

        return self.ratio * evaluate(self.profile, np.asarray(t, dtype=float)
                                     - self.t_profile_start).speed

    def load_scale(self, reference_torque: float):
        """The contact model's ``load_scale``: the load history over ``reference_torque``."""
        lt = self.load_torque / float(reference_torque)
        return lambda t: np.interp(np.asarray(t, dtype=float), self.t, lt)

    def current(self, torque, t):
        """Motor q-axis current [A] for the coupling torque [N·m] at solver times t
        (:func:`motor_current` with this drive's rotor inertia and angle)."""
        t = np.asarray(t, dtype=float)
        t_em = np.asarray(torque, dtype=float) + self.motor.rotor_inertia * self.acceleration(t)
        return motor_current(t_em, self.angle(t), self.motor)


def motor_current(torque, angle, motor: Motor) -> np.ndarray:
    """q-axis current [A] of a PMSM at electromagnetic torque [N·m] and rotor angle [rad].

    ``i_q = T/k_t + a₆ I_rated cos(6pΘ + φ₆) + I_off cos(pΘ + φ₁) + (g/2)|T/k_t| cos(2pΘ + φ₂)``
    (module docstring).

    >>> float(motor_current(6.0, 0.0, Motor(ripple_6th=0.0, offset_current=0.0,
    ...                                     gain_mismatch=0.0)))
    10.0
    """
    iq = np.asarray(torque, dtype=float) / motor.torque_constant
    th = motor.pole_pairs * np.asarray(angle, dtype=float)
    p1, p2, p6 = motor.ripple_phases
    return (iq + motor.ripple_6th * motor.rated_current * np.cos(6 * th + p6)
            + motor.offset_current * np.cos(th + p1)
            + 0.5 * motor.gain_mismatch * np.abs(iq) * np.cos(2 * th + p2))


def simulate_drive(profile, ratio: float, reducer_inertia: float, motor: Motor,
                   load: JointLoad, duration: float, t_profile_start: float = 0.0,
                   fs: float = DRIVE_FS) -> DriveResponse:
    """Integrate the drive along a joint profile (module docstring); RK4 at fixed step 1/fs.

    Parameters
    ----------
    profile
        A :mod:`rvfault.dynamics.drive.profiles` profile of the joint (output) angle [rad].
    ratio : float
        Reduction ratio i [-].
    reducer_inertia : float
        Σ J ρ² of the reducer at the input [kg·m²] (:func:`reducer_inertia`).
    motor : Motor
    load : JointLoad
    duration : float
        Solver time to cover [s].
    t_profile_start : float
        Solver time at which the profile starts [s]; before it the command holds the
        profile's start (its start speed), and the drive starts there in steady state.
    fs : float
        Integration rate [Hz].

    Returns
    -------
    DriveResponse
    """
    from .profiles import evaluate

    _num("ratio", ratio, 0.0, True)
    _num("reducer_inertia", reducer_inertia, 0.0, True)
    _num("duration", duration, 0.0, True)
    h = 1.0 / float(fs)
    n = int(math.ceil(duration * fs)) + 2
    t = np.arange(n) * h
    tt = np.arange(2 * n - 1) * (h / 2)                 # grid with the RK4 half steps
    cmd = evaluate(profile, tt - t_profile_start)
    w_cmd = ratio * cmd.speed
    a_cmd = ratio * cmd.acceleration
    tp = tt - t_profile_start
    j_link = load.inertia(tp) / ratio ** 2
    j_base = motor.rotor_inertia + reducer_inertia
    wc = 2 * math.pi * motor.speed_bandwidth_hz
    j_gain = j_base + float(load.inertia(np.array([0.0]))[0]) / ratio ** 2
    kp, ki = j_gain * wc, j_gain * wc * wc / 4.0
    ff = motor.feedforward
    i_r, th0 = float(ratio), load.angle_offset
    # the load's time-dependent parts on the half-step grid; scalar math in the loop
    ml_g = (load.mass * load.arm + load.payload_mass * load.payload_arm
            * (tp >= load.payload_time)) * GRAVITY
    t0, tc, cv, eps = load.constant, load.coulomb, load.viscous, COULOMB_SMOOTHING
    cos, tanh = math.cos, math.tanh

    def load_in(k, th, w):
        wo = w / i_r
        return (t0 + ml_g[k] * cos(th / i_r + th0) + tc * tanh(wo / eps) + cv * wo) / i_r

    def rhs(k, th, w, z):
        jt = j_base + j_link[k]
        err = w_cmd[k] - w
        tm = kp * err + ki * z + ff * jt * a_cmd[k]
        li = load_in(k, th, w)
        return w, (tm - li) / jt, err, tm, li

    th, w = ratio * float(cmd.angle[0]), float(w_cmd[0])
    z = load_in(0, th, w) / ki                          # steady state at the start
    out = np.empty((5, n))
    for m in range(n):
        k = 2 * m
        d1 = rhs(k, th, w, z)
        out[:, m] = (th, w, d1[1], d1[3], d1[4])
        if m == n - 1:
            break
        d2 = rhs(k + 1, th + 0.5 * h * d1[0], w + 0.5 * h * d1[1], z + 0.5 * h * d1[2])
        d3 = rhs(k + 1, th + 0.5 * h * d2[0], w + 0.5 * h * d2[1], z + 0.5 * h * d2[2])
        d4 = rhs(k + 2, th + h * d3[0], w + h * d3[1], z + h * d3[2])
        th += h / 6 * (d1[0] + 2 * d2[0] + 2 * d3[0] + d4[0])
        w += h / 6 * (d1[1] + 2 * d2[1] + 2 * d3[1] + d4[1])
        z += h / 6 * (d1[2] + 2 * d2[2] + 2 * d3[2] + d4[2])
    acc = out[2]
    link_torque = load.inertia(t - t_profile_start) / ratio * acc / ratio   # J_link θ̈_out / i
    return DriveResponse(t=t, command_angle=ratio * cmd.angle[::2], command_speed=w_cmd[::2],
                         command_acceleration=a_cmd[::2], input_angle=out[0],
                         input_speed=out[1], input_acceleration=acc, motor_torque=out[3],
                         load_torque=out[4] + link_torque, ratio=float(ratio),
                         t_profile_start=float(t_profile_start), motor=motor, profile=profile)
