"""Time integration of the contact model: a compiled implicit Newmark solver and a scipy reference.

:func:`simulate_contact` integrates the equations of :mod:`rvfault.dynamics.contact.model` for a
batch of runs (one design, one input-angle history; loads and unit errors per run) with the
trapezoidal (average-acceleration) Newmark scheme: implicit, second order, unconditionally stable,
no numerical damping. Why this scheme and how it is made fast:

* **Stiff, lightly damped, piecewise linear.** The crank masses and the sun have modes of
  33-56 kHz that the excitation (below a few kHz) hardly moves; an explicit step would have to
  resolve them (RK4: 6 µs), an implicit one does not. Average acceleration keeps the energy of
  the slow modes (no artificial damping). The default step is ``h = 25 µs`` (two steps per
  20 kHz output sample); the period error ``(ωh)²/12`` of the well-resolved modes (the 833 Hz
  carrier-disc mode) is removed by a modal mass correction (:func:`corrected_mass`), which
  leaves the stiffness, hence every static and quasi-static response, unchanged; the disc
  modes, whose frequency follows the number of loaded pins, keep their period through a mass
  along each disc's contact coordinate that follows the pins' tangent stiffness step by step
  (:func:`disc_mass_table`).
* **Only two nonlinear coordinates.** All pins of disc k act through one scalar
  ``s_k = b_k·q``; the rest of the model is linear. Each step eliminates the linear part exactly
  and solves a 2-unknown Newton problem ``s + H M(s) = s₀`` whose function is piecewise linear
  in s (the active pins change at the kinks), so Newton ends after 2-4 iterations, with the
  active set of every pin resolved inside the step.
* **Low-rank updates of one factorisation.** The effective matrix
  ``A = 4J/h² + 2C/h + K_L(τ)`` differs from its mean by the three mesh-stiffness terms
  ``Δk_j(τ) a_j a_jᵀ``; ``A₀⁻¹`` is computed once and the step uses the Woodbury identity with a
  3×3 capacitance matrix (then 2×2 for the discs). A step costs a few thousand flops.
* **Compiled, batched, decimated.** The kernel (numba, ``cache=True``) loops over runs inside
  each step (the pin geometry and the mesh stiffness, functions of the rigid angles only, are
  computed once per step for the batch) and writes only the output samples, at the requested
  rate, and of the state histories only the coordinates asked for (``dofs``). Every pin's gap
  and force are computed branch-free for every pin (compression-only by a mask), so those loops
  vectorise: that made the step 1.4x faster than skipping the pins out of reach (measured in
  16-run batches of the rv81 benchmark units: 1.25 -> 0.88 µs per run and step with the
  generation's outputs).
* **Angles, not time.** Every coefficient is a function of the rigid angles given by the input
  angle history Θ_in(t) (a callable; constant speed by default), so a speed profile can be
  plugged in, with the rigid-body inertia load ``−Θ̈_in J ρ`` of a varying speed
  (:func:`~rvfault.dynamics.contact.model.rigid_body_mode`) and a load history ``load_scale(t)``.

**Local faults** (:mod:`rvfault.dynamics.defects.local_faults`, carried by
:class:`~rvfault.dynamics.defects.unit_errors.UnitErrors`): a worn or missing pin and a lobe spall are
extra gaps in the pin terms; a bearing
defect is a displacement pulse train of a crank bore or of the carrier axis in the error
projections, its strikes followed in the input angle (a speed profile moves them); a cracked
tooth lowers one run's mesh stiffness while it meshes, and only that run, at those steps, gets
its own Woodbury pieces (the shared ones serve every other run: measured 25-30 run-seconds per
CPU-second in batches of 16 with and without cracked runs). Impacts (a bearing strike's fall,
a crack's stiffness change) ring the 5-11 kHz modes, which the default step does not follow:
measured over 4 ms around a strike or an engagement, the dynamic part of the sun-planet force
is 100 % off at 25 µs (23-38 % after a 4 kHz low-pass), 2-4 % at 6.25 µs and within 1 % at
1.6-3.1 µs; disc moments 12-15 %, 0.2 %, 0.05 %; the TE 0.2-2.5 %, 0.03 %, 0.01 %. The local
scenarios therefore set ``solver_max_step_us = 6.25``.

:func:`simulate_contact_reference` integrates the same equations (a pure numpy right-hand side
built from :mod:`rvfault.dynamics.contact.model`, written independently of the kernel) with
``scipy.integrate.solve_ivp`` (Radau with the analytic Jacobian, or LSODA; rtol 1e-9). The
right-hand side is continuous (forces are continuous at touch-down thanks to the damping ramp),
its derivative jumps where a pin engages or lifts off: the error control of the adaptive step
shortens the steps around every such kink, so no event location is needed for the tolerance
asked; ``max_step`` is additionally bounded to 1/8 of the cycloid-mesh period so that no pin
engagement can be stepped over. (Measured: LSODA at rtol 1e-9 and 1e-10 and Radau at 1e-9 agree
to 2e-8 on the dynamic sun-planet force during a lift-off episode.)

Measured (paper reducer, 10 ms from a settled state, :func:`rvfault.dynamics.checks.timing.
settled_comparison`; relative rms error of the dynamic parts): 2 µm errors of every kind at
rated load: sun-planet force 0.26 %, disc moments 0.04 %, TE 0.06 %. A lift-off episode (150 µm
pin-hole error, 25 % load, one disc off the pins 44 % of the window): disc moments 8e-5, TE 7e-6,
sun-planet force 5.7 % of its dynamic part, which is only 5.6e-4 of the force and rings in the
5-11 kHz modes of the free disc; ``liftoff_substeps=16`` brings it to 0.30 %. rv81 over the
benchmark dataset's kinds of unit (every class healthy, 3x and 10x, 25 and 100 % load, its
20,480 Hz grid: ``benchmarks/contact_accuracy.py``): every channel within 0.92 % below 4.1 kHz,
full band up to 2.85 % (disc moments; ``substeps=8``: 0.10 %); lift-off episodes of its units
within 0.51 % (``benchmarks/liftoff_accuracy.py``). Speed: 36 simulated run-seconds per
CPU-second on the force channels in batches of 16 (31 with 8, 17 with 1), 18,200-20,000 times
the reference (``rvfault bench``). The first call compiles the kernel
(20-25 s, then cached on disk).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..._checks import check_array_bytes
from ...errors import ParameterError, SolverError
from .errors import ErrorArrays, pack_errors
from .model import ContactSystem, contact_system, inertia_forcing, rigid_body_mode
from .period_correction import corrected_mass, disc_mass_table

__all__ = ["ContactResult", "simulate_contact",
           "constant_speed", "CONTACT_CHANNELS", "compile_kernel"]

#: Output channel groups of :class:`ContactResult`.
CONTACT_CHANNELS = ("mesh_force", "cycloid_moment", "transmission_error", "motor_torque",
                    "pin_force_resultant", "pin_load_moments", "crank_bearing",
                    "main_bearing_force", "sun_reaction", "loaded_pins",
                    "angle", "velocity", "acceleration", "friction_power")
#: Older names accepted in ``channels`` (same arrays).
CHANNEL_ALIASES = {"pin_force": "pin_force_resultant", "main_bearing": "main_bearing_force"}
#: Highest order M of the pin-load Fourier moments (:attr:`ContactResult.pin_load_moments`).
PIN_MOMENT_ORDER = 3
#: The force channels (what the bench times).
FORCE_CHANNELS = ("mesh_force", "cycloid_moment", "transmission_error", "motor_torque")


def constant_speed(input_speed: float):
    """Input angle history Θ_in(t) = ω t [rad] for a constant speed ω [rad/s]."""
    if not (isinstance(input_speed, (int, float)) and math.isfinite(input_speed)
            and input_speed > 0):
        raise ParameterError("input_speed", f"must be a finite speed > 0 rad/s, got "
                             f"{input_speed!r}", "give the motor speed in rad/s")

    def angle(t):
        return input_speed * np.asarray(t, dtype=float)

    angle.acceleration = lambda t: np.zeros(np.shape(t))     # exactly: no inertia load
    return angle


def _history(what, fn, t, default):
    """Evaluate a callable time history on ``t``; finite values of t's shape, or a clear error."""
    if fn is None:
        return np.full(t.shape, float(default))
    try:
        x = np.asarray(fn(t), dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(what, f"could not be evaluated on an array of times ({exc})",
                             "give a vectorised callable of t [s]") from None
    if x.shape != t.shape or not np.all(np.isfinite(x)):
        raise ParameterError(what, "must return finite values of the shape of t",
                             "give a vectorised callable of t [s], e.g. lambda t: 0 * t + 1")
    return np.ascontiguousarray(x)


def _second_difference(theta, h):
    """Θ̈ on the step grid by central differences (one-sided, second order, at the ends)."""
    a = np.zeros_like(theta)
    if theta.size >= 4:
        a[1:-1] = (theta[2:] - 2 * theta[1:-1] + theta[:-2]) / h ** 2
        a[0] = (2 * theta[0] - 5 * theta[1] + 4 * theta[2] - theta[3]) / h ** 2
        a[-1] = (2 * theta[-1] - 5 * theta[-2] + 4 * theta[-3] - theta[-4]) / h ** 2
    return a


@dataclass(frozen=True, eq=False)
class ContactResult:
    """Time histories and per-run summaries of a batch; arrays (run, channel..., time).

    Channel groups not requested are ``None``. Names and shapes follow
    :class:`rvfault.dynamics.linear.solver.SimulationResult` where it has the channel.

    Attributes
    ----------
    t : ndarray (n_t,)
        Time [s].
    fs : float
        Sampling rate [Hz].
    dof_names : tuple of str
    mesh_force : ndarray (R, N, n_t)
        Sun-planet mesh forces [N] (positive in compression).
    cycloid_moment : ndarray (R, n_d, n_t)
        Moment of the pins on each disc Σ F_i l_i [N·m].
    transmission_error : ndarray (R, 1, n_t)
        Carrier deviation from the rigid kinematics [rad].
    motor_torque : ndarray (R, 1, n_t)
        Torque of the speed-held motor on the input shaft [N·m].
    pin_force_resultant : ndarray (R, n_d, 2, n_t)
        Resultant force of disc k's pin contacts on the housing, x and y, housing frame [N]:
        each pin's normal force along its contact normal and, with friction, its sliding
        friction ``σμF`` along the contact tangent (σμ of the sample's slip rate).
    pin_load_moments : ndarray (R, n_d, M+1, 2, n_t)
        Angular Fourier moments of the pins' normal forces on the housing, m = 0..M (M = 3):
        ``[Σ_i F_ki cos(m γ_i), Σ_i F_ki sin(m γ_i)]`` with γ_i = 2πi/z_p [N]. Normal forces
        only: they press each pin into its groove, what the housing path's pin window weighs
        (:mod:`rvfault.rig.transfer_path`); the friction (μ = 0.05 of them, along the pin
        surface) reaches the housing path through the main bearing reaction.
    crank_bearing : ndarray (R, N, 2, n_t)
        Force crank j's support bearings put on the carrier, housing frame [N]: the sun-planet
        force on its planet plus the forces of its elements on the two discs (orbit along ô_k,
        disc-to-carrier along the crank circle's tangent, radial along ê_k: the eccentric
        needle bearings' loads), the crank's own inertia neglected. Friction reaches it
        through those element forces (the bearings' Palmgren moments are moments, no force).
    main_bearing_force : ndarray (R, 2, n_t)
        Force of the carrier on the housing through the main bearings, housing frame [N], from
        the force balance of carrier, cranks and discs (translational inertia neglected):
        ``Σ_k P_k + Σ_j F_pj l̂_j`` (pins' resultant on the discs, friction included, plus the
        sun's forces on the planets); with the pins' resultant on the housing and the sun's
        bearing reaction the housing is in balance.
    sun_reaction : ndarray (R, 2, n_t)
        Force of the planets on the sun, carried by the input bearings [N].
    loaded_pins : ndarray (R, n_d, n_t)
        Pins in contact on each disc.
    angle, velocity, acceleration : ndarray (R, n, n_t)
        Coordinates [rad], [rad/s], [rad/s²] (of ``dof_names``: all, or those asked for).
    liftoff_fraction : ndarray (R, n_d)
        Fraction of the steps in which disc k has no pin in contact.
    loaded_pins_min, loaded_pins_mean : ndarray (R, n_d)
        Pins in contact over the steps (after the first).
    pin_force_peak, backflank_pins_mean : ndarray (R, n_d), optional
        The largest pin force of each disc over the output samples [N], and the mean number of
        back-flank pins in contact (arm against the load's direction: pressed by interference,
        not by the torque); with the housing-force channels only (their pin loop gives them).
    friction_power : ndarray (R, 5, n_t), optional
        With friction, the power [W] each mechanism dissipates at the sample: pins, eccentric
        needle bearings, crank support bearings, main bearings, sun-planet meshes (the forces
        the step applied against the rates at its end).
    final_state : tuple of ndarray (R, n), optional
        Coordinates [rad] and rates [rad/s] at the last sample (to continue a run, or to start
        the reference from a settled state).
    meta : dict
    """

    t: np.ndarray
    fs: float
    dof_names: tuple
    mesh_force: np.ndarray | None = None
    cycloid_moment: np.ndarray | None = None
    transmission_error: np.ndarray | None = None
    motor_torque: np.ndarray | None = None
    pin_force_resultant: np.ndarray | None = None
    pin_load_moments: np.ndarray | None = None
    crank_bearing: np.ndarray | None = None
    main_bearing_force: np.ndarray | None = None
    sun_reaction: np.ndarray | None = None
    loaded_pins: np.ndarray | None = None
    angle: np.ndarray | None = None
    velocity: np.ndarray | None = None
    acceleration: np.ndarray | None = None
    liftoff_fraction: np.ndarray | None = None
    loaded_pins_min: np.ndarray | None = None
    loaded_pins_mean: np.ndarray | None = None
    pin_force_peak: np.ndarray | None = None
    backflank_pins_mean: np.ndarray | None = None
    friction_power: np.ndarray | None = None
    final_state: tuple | None = None
    meta: dict = field(default_factory=dict)

    @property
    def main_bearing(self):
        """Alias of :attr:`main_bearing_force`."""
        return self.main_bearing_force

    @property
    def pin_force(self):
        """Alias of :attr:`pin_force_resultant`."""
        return self.pin_force_resultant

    def summaries(self, run: int = 0) -> dict:
        """Per-run summary values (lift-off fraction and loaded pins of each disc)."""
        out = {}
        for k in range(self.liftoff_fraction.shape[1]):
            out[f"disc{k + 1}_liftoff_fraction"] = float(self.liftoff_fraction[run, k])
            out[f"disc{k + 1}_loaded_pins_min"] = int(self.loaded_pins_min[run, k])
            out[f"disc{k + 1}_loaded_pins_mean"] = float(self.loaded_pins_mean[run, k])
        return out


# --------------------------------------------------------------------------- kernel

_KERNEL = None


def compile_kernel():
    """The compiled Newmark kernel (numba, cached on disk after the first compilation)."""
    global _KERNEL
    if _KERNEL is None:
        from ._kernel import newmark_batch
        _KERNEL = newmark_batch
    return _KERNEL


def _records(system, theta, substeps, h, scale, accel, inertia_vec, Mm, A0inv, Ua, B, Za, Zb,
             tab_inv_dk, tab_c, T, err, q0, v0, outputs):
    """Six of the kernel's named records (:mod:`rvfault.dynamics.contact._kernel`; the seventh,
    ``Friction``, is :func:`_friction_record`'s)."""
    from ..defects.local_faults import BEARING_COLUMNS, CRACK_COLUMNS, SPALL_COLUMNS
    from ._kernel import Drive, Elements, Linear, Outputs, Runs, Stage

    g, st = system.geometry, system.stage
    nd = g.n_discs
    c = np.ascontiguousarray
    table = lambda a, cols: c(a, dtype=float).view(cols.dtype)[:, 0]  # noqa: E731
    drive = Drive(theta, substeps, h, scale, accel)
    # the motor element's place in the kernel is what motor_torque reads (system.reading():
    # the motor element itself, or a drive line's transducer or speed loop)
    read_vec, read_k, read_c, _ = system.reading()
    lin = Linear(A0inv, c(Mm), np.linalg.inv(Mm), c(system.C_lin), c(system.K_lin), B,
                 c(system.load_vector), c(read_vec), inertia_vec,
                 float(read_k), float(read_c), system.index("carrier"),
                 np.array([system.index(f"disc{k + 1}_radial") for k in range(nd)],
                          dtype=np.int64))
    el = Elements(Ua, Za, Zb, system.mesh_mean, c(system.mesh_harmonics, dtype=float),
                  c(system.mesh_phases, dtype=float), system.mesh_damping, _nonzeros(Ua),
                  c(system.orbit_vectors), system.orbit_stiffness, c(system.orbit_damping),
                  _nonzeros(system.orbit_vectors), c(system.rotation_vectors),
                  system.rotation_stiffness, system.rotation_damping,
                  _nonzeros(system.rotation_vectors), system.radial_stiffness,
                  c(system.radial_damping))
    stage = Stage(float(g.ratio), g.n_pins, g.cycloid_teeth, g.sun_teeth, g.eccentricity,
                  g.shortening_coefficient, g.pressure_angle, st.pin_circle_modification,
                  st.pin_radius_modification, st.pin_stiffness, st.pin_damping,
                  st.damping_ramp, tab_inv_dk,
                  np.array(tab_c, dtype=float))             # writable: one kernel type
    runs = Runs(T, err.pin, err.lobe, err.disc, err.eccentric, err.hole, err.main, err.sun,
                err.planet, err.pin_gap, table(err.spall, SPALL_COLUMNS),
                table(err.bearing, BEARING_COLUMNS), err.slip, table(err.crack, CRACK_COLUMNS),
                err.crack_s, err.crack_tab, q0, v0)
    return drive, lin, el, stage, runs, Outputs(*outputs)


def _friction_record(system, friction, theta, h, A0inv, Ua, B, Za, R, n_out, want_power):
    """The kernel's :class:`~rvfault.dynamics.contact._kernel.Friction` record: ``friction``
    a :class:`~rvfault.dynamics.parts.friction.FrictionModel` or None (off: empty arrays of
    the same types, one compiled signature)."""
    from ._kernel import Friction
    from .friction import bearing_pitch_diameters, bearing_vectors, mesh_loss_factor

    n = system.n_dof
    nd, nc = system.geometry.n_discs, system.geometry.n_cranks
    if friction is None:
        z2, z1 = np.zeros((0, 0)), np.zeros(0)
        return Friction(False, 0.0, 1.0, 0.0, 0.0, 0.0, np.zeros(0, dtype=np.int64), z1, z1,
                        z2, z1, z1, z1, z1, np.zeros((0, 3), dtype=np.int64), 0.0, 0.0, z1,
                        z1, z1, z1, z2, z2, z2, z2, np.zeros((0, 0, 0)), z2, z2,
                        np.zeros((0, 5, 0)))
    g, fm = system.geometry, friction
    rho = rigid_body_mode(system)
    drot = np.array([system.index(f"disc{k + 1}_rotation") for k in range(nd)], dtype=np.int64)
    vec = bearing_vectors(system)
    dm = bearing_pitch_diameters(g, fm)
    rows, f0, f1, dms, src = [], [], [], [], []
    for j in range(nc):                          # the kernel's load order: needles (j, k)
        for k in range(nd):
            rows.append(vec["needle"][j, k])
            f0.append(fm.needle_f0), f1.append(fm.needle_f1), dms.append(dm["needle"])
            src.append((0, j, k))
    for j in range(nc):                          # then the supports (j, flange / far side)
        for side in range(2):
            rows.append(vec["support"][j, side])
            f0.append(fm.support_f0), f1.append(fm.support_f1), dms.append(dm["support"])
            src.append((1 + side, j, 0))
    rows.append(vec["main"][0])                  # then the main bearings
    f0.append(fm.main_f0), f1.append(fm.main_f1), dms.append(dm["main"])
    src.append((3, 0, 0))
    brg = np.ascontiguousarray(rows, dtype=float)
    x = np.asarray(fm.eccentric_positions[:nd], dtype=float)
    if x.size < nd:
        x = np.linspace(0.0, 1.0, nd + 2)[1:-1]
    E = np.zeros((nd, n))
    E[np.arange(nd), drot] = 1.0
    Ze = A0inv @ E.T
    speed = np.ascontiguousarray(np.gradient(theta, h) if theta.size > 1 else np.zeros(1))
    mesh_vec = np.ascontiguousarray(vec["mesh"][0])
    return Friction(
        True, float(fm.pin), float(fm.regularisation_speed),
        float(g.eccentricity * g.cycloid_teeth), float(g.pin_circle_radius),
        float(g.pin_radius), drot, np.ascontiguousarray(rho[drot]), speed, brg, brg @ rho,
        np.array(f0), np.array(f1), np.array(dms), np.array(src, dtype=np.int64),
        float(fm.viscosity), float(fm.main_preload), np.ascontiguousarray(x), mesh_vec,
        np.array([mesh_vec @ rho]),
        np.array([fm.mesh * mesh_loss_factor(g) * g.sun_base_radius, g.sun_base_radius]),
        np.ascontiguousarray(Ze), np.ascontiguousarray(Ua @ Ze), np.ascontiguousarray(B @ Ze),
        np.ascontiguousarray(B @ Za), np.zeros((R, nd, g.n_pins)), np.zeros((R, n)),
        np.zeros((R, 5)), np.zeros((R, 5, n_out) if want_power else (0, 5, 0)))


def _nonzeros(vectors):
    """Indices of the non-zero entries of each vector (last axis), padded with a zero entry."""
    v = np.asarray(vectors)
    flat = v.reshape(-1, v.shape[-1])
    width = max(int(np.count_nonzero(flat, axis=1).max()), 1)
    idx = np.zeros((flat.shape[0], width), dtype=np.int64)
    for row, vec in enumerate(flat):
        nz = np.flatnonzero(vec)
        idx[row, :len(nz)] = nz
        idx[row, len(nz):] = np.flatnonzero(vec == 0)[0]     # adds w·0
    return idx.reshape(v.shape[:-1] + (width,))


def _check(duration, fs, substeps):
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise ParameterError("duration", f"must be a positive time [s], got {duration!r}",
                             "give the simulated time in seconds")
    if not (isinstance(fs, (int, float)) and math.isfinite(fs) and fs > 0):
        raise ParameterError("fs", f"must be a positive sampling rate [Hz], got {fs!r}",
                             "give e.g. fs=20000")
    if not (isinstance(substeps, int) and substeps >= 1):
        raise ParameterError("substeps", f"must be an integer >= 1, got {substeps!r}",
                             "give the Newmark steps per output sample, e.g. 1 or 2")


def _batch(system, input_torque, errors):
    err = errors if isinstance(errors, ErrorArrays) else pack_errors(errors, system.geometry)
    try:
        T = np.atleast_1d(np.asarray(input_torque, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError("input_torque", f"must be a number or an array of numbers [N·m], "
                             f"got {input_torque!r}", "give T_in in N·m, e.g. "
                             "input_torque=10.337") from None
    if T.ndim != 1:
        raise ParameterError("input_torque", f"must be a number or a 1-D array, got shape "
                             f"{T.shape}", "give one load per unit, or one for all")
    if T.size == 1 and err.n_runs > 1:
        T = np.full(err.n_runs, float(T[0]))
    if err.n_runs == 1 and T.size > 1:
        err = ErrorArrays(**{f: np.repeat(getattr(err, f), T.size, axis=0)
                             for f in err.__dataclass_fields__})
    if T.size != err.n_runs:
        raise ParameterError("input_torque", f"{T.size} loads for {err.n_runs} units",
                             "give one load per unit, or one for all")
    if not np.all(np.isfinite(T)) or np.any(T == 0):
        raise ParameterError("input_torque", "loads must be finite and non-zero [N·m]",
                             "give T_in in N·m (the contact needs a load)")
    return T, err


def initial_states(system: ContactSystem, input_torque, err: ErrorArrays, angle_of_t, h):
    """Quasi-static start: q₀ from the static solver at Θ(0), q̇₀ by a central difference."""
    from .statics import static_coordinates

    th = np.asarray(angle_of_t(np.array([-h, 0.0, h])), dtype=float)
    q = static_coordinates(system, input_torque, th, err)                       # (R, 3, n)
    return q[:, 1].copy(), (q[:, 2] - q[:, 0]) / (2 * h)


def simulate_contact(design=None, stage=None, input_torque=None, errors=None,
                     duration: float = 1.0, fs: float = 20000.0, input_angle=None,
                     input_speed: float | None = None, channels=FORCE_CHANNELS,
                     substeps: int = 2, dtype=np.float64, system: ContactSystem | None = None,
                     period_correction: bool = True, initial_state=None,
                     liftoff_substeps: int | None = None, load_scale=None,
                     input_acceleration=None, dofs=None, arena=None,
                     friction=None) -> ContactResult:
    """Simulate a batch of runs of the contact model with the compiled Newmark solver.

    Parameters
    ----------
    design : ReducerDesign, optional
        Default the paper's reducer.
    stage : CycloidStageDesign, optional
        Default :func:`rvfault.dynamics.contact.cycloid.cycloid_stage_example` of the design.
    input_torque : float or array (R,)
        Mean input torque of each run T_in [N·m], non-zero; default the paper's 10.337 N·m.
    errors : UnitErrors or sequence of UnitErrors, optional
        One per run (default a perfect unit).
    duration : float
        Simulated time [s].
    fs : float
        Output sampling rate [Hz]; the step is ``h = 1/(fs·substeps)``.
    input_angle : callable, optional
        Θ_in(t) [rad] of the input shaft (vectorised in t); default constant speed.
    input_speed : float, optional
        Constant input speed [rad/s] when ``input_angle`` is not given (default 1515 rpm).
    channels : sequence of str
        From :data:`CONTACT_CHANNELS`.
    substeps : int
        Newmark steps per output sample.
    dtype : numpy dtype
        Of the returned arrays.
    system : ContactSystem, optional
        A prepared system (overrides design and stage).
    period_correction : bool or float
        Remove the trapezoidal period error of the well-resolved modes (:func:`corrected_mass`):
        True (the stage's limit of ``ω h/2``, :attr:`rvfault.dynamics.contact.cycloid.
        CycloidStageDesign.period_correction`: 0.3 by default, 0.57 for the rv81 preset's
        stage), False, or the limit itself.
    initial_state : tuple (q, v) of arrays (R, n) or (n,), optional
        Start state [rad], [rad/s] (e.g. ``final_state`` of an earlier run); default the
        quasi-static state at Θ_in(0).
    liftoff_substeps : int, optional
        Runs in which a disc lifts off the pins are integrated again with this many steps per
        output sample (e.g. 16: h = 3.1 µs at 20 kHz). A free disc rings in the 5-11 kHz
        modes, which the default 25 µs step follows to about 6 % of the sun-planet force's
        (small) dynamic part; 16 substeps bring it to 0.3 % (see the module docstring).
    load_scale : callable, optional
        s(t): the load history, a factor on each run's ``input_torque`` (vectorised in t; it may
        change sign, e.g. a gravity load); default 1. The quasi-static start uses s(0).
    input_acceleration : callable, optional
        Θ̈_in(t) [rad/s²]: adds the rigid-body inertia load ``−Θ̈_in J ρ``
        (:func:`rvfault.dynamics.contact.model.rigid_body_mode`). Default: the
        ``acceleration`` attribute of ``input_angle`` if it has one (:func:`constant_speed`:
        zero), else central second differences of Θ_in on the step grid.
    dofs : sequence of str, optional
        Coordinates (names of ``system.dof_names``) whose angle, velocity and acceleration are
        stored (default all); the result's ``dof_names`` are these. The sensors read four
        (:func:`rvfault.rig.record.sensor_dofs`): storing only them saves memory and time.
    arena : rvfault.dynamics.contact.workspace.OutputArena, optional
        Reuse the memory of the last call's output blocks when none of them is alive any more
        (a loop of batches: saves the operating system's zeroing of fresh pages).
    friction : FrictionModel, optional
        :class:`rvfault.dynamics.parts.friction.FrictionModel` (e.g. the preset's
        ``ReducerPreset.friction``): the pins' friction, the bearings' Palmgren moments and the
        mesh loss in the equations of motion (:mod:`rvfault.dynamics.contact.friction`; the
        pins' σμF implicit in the step's normal forces with σ lagged one step, the bearing and
        mesh moments lagged one step). None (default): frictionless, the kernel's frictionless
        path (bit for bit what it was). The quasi-static start is the frictionless one.

    Returns
    -------
    ContactResult

    Examples
    --------
    >>> r = simulate_contact(duration=0.01, channels=("mesh_force", "cycloid_moment"))
    >>> r.mesh_force.shape[:2], round(float(r.mesh_force.mean()), 0)
    ((1, 3), 233.0)
    >>> bool(r.liftoff_fraction.max() == 0.0), int(r.loaded_pins_min.min()) >= 18
    (True, True)
    """
    from ..parts.parameters import paper_operating_point

    system = contact_system(design, stage) if system is None else system
    op = paper_operating_point()
    if input_torque is None:
        input_torque = op.input_torque
    _check(duration, fs, substeps)
    groups = tuple(CHANNEL_ALIASES.get(c, c) for c in channels)
    bad = [c for c in groups if c not in CONTACT_CHANNELS]
    if bad:
        raise ParameterError("channels", f"unknown channel group(s) {bad}",
                             f"choose from {', '.join(CONTACT_CHANNELS)}")
    if input_angle is None:
        input_angle = constant_speed(op.input_speed if input_speed is None else input_speed)
    T, err = _batch(system, input_torque, errors)
    if dofs is None:
        dof_idx = np.arange(system.n_dof, dtype=np.int64)
        dof_names = system.dof_names
    else:
        dof_names = tuple(dofs)
        unknown = [d for d in dof_names if d not in system.dof_names]
        if unknown or not dof_names:
            raise ParameterError("dofs", f"unknown or empty DOF list {list(dof_names)!r}",
                                 f"choose from {', '.join(system.dof_names)}")
        dof_idx = np.array([system.dof_names.index(d) for d in dof_names], dtype=np.int64)
    h = 1.0 / (fs * substeps)
    n_out = int(round(duration * fs)) + 1
    n_steps = (n_out - 1) * substeps
    # the largest arrays: the input angle at every step, and the widest output group
    # (pin_load_moments: n_d x 4 orders x 2 per sample and run)
    check_array_bytes("duration", max((n_steps + 1) * 8,
                                      len(T) * system.geometry.n_discs * 8 * n_out * 8),
                      f"simulate {duration:g} s in shorter pieces (initial_state of the next "
                      f"from final_state of the last), or fewer runs per call")
    theta = np.ascontiguousarray(input_angle(np.arange(n_steps + 1) * h), dtype=float)
    if theta.shape != (n_steps + 1,) or not np.all(np.isfinite(theta)):
        raise ParameterError("input_angle", "must return finite angles [rad] of the shape of t",
                             "give a vectorised callable, e.g. lambda t: omega * t")
    g, st = system.geometry, system.stage
    R, n = err.n_runs, system.n_dof
    t_steps = np.arange(n_steps + 1) * h
    scale = _history("load_scale", load_scale, t_steps, 1.0)
    acc_fn = input_acceleration or getattr(input_angle, "acceleration", None)
    accel = (_history("input_acceleration", acc_fn, t_steps, 0.0) if acc_fn is not None
             else _second_difference(theta, h))
    inertia_vec = inertia_forcing(system)
    if initial_state is None:
        q0, v0 = initial_states(system, T * scale[0], err, input_angle, h)
    else:
        q0, v0 = (np.array(np.broadcast_to(np.asarray(x, dtype=float), (R, n)))
                  for x in initial_state)
    q_init, v_init = q0.copy(), v0.copy()           # the kernel overwrites q0, v0
    nd, nc = g.n_discs, g.n_cranks
    # factorised mean effective matrix and the low-rank pieces
    if period_correction is True:
        x_max = float(system.stage.period_correction)
    elif period_correction is False or period_correction is None:
        x_max = 0.0
    else:
        x_max = float(period_correction)
        if not (math.isfinite(x_max) and 0.0 <= x_max < 0.5 * math.pi):
            raise ParameterError("period_correction", f"must be a bool or a limit in [0, π/2) "
                                 f"of ω h/2, got {period_correction!r}",
                                 "use True (default limit 0.3), False, or e.g. 0.6")
    t_nom = float(np.round(np.median(np.abs(T)), 6))
    Mm = corrected_mass(system, h, x_max, t_nom) if x_max > 0 else np.diag(system.J)
    tab_k, tab_c = (disc_mass_table(system, h, x_max, t_nom)[:2] if x_max > 0
                    else (np.zeros(2), np.zeros(0)))
    if tab_k[1] > 0 and np.any(tab_c):
        tab_inv_dk = 1.0 / float(tab_k[1] - tab_k[0])
    else:                                 # no table (no pin stiffness at the nominal load)
        tab_inv_dk, tab_c = 1.0, np.zeros(0)
    A0 = 4.0 / h ** 2 * Mm + 2.0 / h * system.C_lin + system.K_lin
    A0inv = np.linalg.inv(A0)
    Ua = np.ascontiguousarray(system.mesh_vectors)
    B = np.ascontiguousarray(system.contact_vectors)          # b_k, then r_k
    Za = A0inv @ Ua.T
    Zb = A0inv @ B.T
    want = {c: (c in groups) for c in CONTACT_CHANNELS}
    n_mom = PIN_MOMENT_ORDER + 1
    state_groups = [c for c in ("angle", "velocity", "acceleration") if want[c]]
    x_slot = np.array([state_groups.index(c) if want[c] else -1
                       for c in ("angle", "velocity", "acceleration")], dtype=np.int64)
    # output blocks (the kernel writes every sample of each; an unwanted group is empty)
    shapes = {"mesh_force": (R, nc, n_out), "cycloid_moment": (R, nd, n_out),
              "transmission_error": (R, 1, n_out), "motor_torque": (R, 1, n_out),
              "pin_force_resultant": (R, nd, 2, n_out), "crank_bearing": (R, nc, 2, n_out),
              "pin_load_moments": (R, nd, n_mom, 2, n_out), "main_bearing_force": (R, 2, n_out),
              "sun_reaction": (R, 2, n_out), "loaded_pins": (R, nd, n_out),
              "states": (R, len(state_groups), dof_idx.size, n_out)}
    wanted = [k for k in shapes if (want[k] if k != "states" else bool(state_groups))]
    blocks = (arena.arrays([shapes[k] for k in wanted]) if arena is not None
              else [np.zeros(shapes[k]) for k in wanted])
    blocks = dict(zip(wanted, blocks))
    empty = lambda k: np.zeros(tuple(n_mom if (k == "pin_load_moments" and i == 2) else 0  # noqa: E731
                                     for i in range(len(shapes[k]))))
    out_mesh, out_mom, out_te, out_mot, out_pin, out_crank, out_plm, out_main, out_sun, \
        out_pins, out_x = (blocks[k] if k in blocks else empty(k) for k in shapes)
    gam = 2 * np.pi * np.arange(g.n_pins) / g.n_pins
    cmg = np.ascontiguousarray(np.cos(np.arange(n_mom)[:, None] * gam))
    smg = np.ascontiguousarray(np.sin(np.arange(n_mom)[:, None] * gam))
    liftoff = np.zeros((R, nd))
    pins_min = np.zeros((R, nd))
    pins_sum = np.zeros((R, nd))
    stats = np.zeros(4)
    # the pin-load summaries come from the output samples' pin loop, which runs for the
    # housing-force channels
    track = any(want[c] for c in ("pin_force_resultant", "pin_load_moments", "crank_bearing",
                                  "main_bearing_force"))
    pin_peak = np.zeros((R, nd) if track else (0, nd))
    back_sum = np.zeros((R, nd) if track else (0, nd))
    read_feed = system.reading()[3]
    fric = _friction_record(system, friction, theta, h, A0inv, Ua, B, Za, R, n_out,
                            want["friction_power"])
    kernel = compile_kernel()
    t0 = time.perf_counter()
    c0 = time.process_time()
    kernel(*_records(system, theta, substeps, h, scale, accel, inertia_vec, Mm, A0inv, Ua, B,
                     Za, Zb, tab_inv_dk, tab_c, T, err, q0, v0,
                     (out_mesh, out_mom, out_te, out_mot, out_pin, out_crank, out_sun, out_pins,
                      out_x, out_plm, out_main, cmg, smg, x_slot, dof_idx, liftoff, pins_min,
                      pins_sum, stats, pin_peak, back_sum)), fric)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    if not np.all(np.isfinite(stats)) or stats[2] > 0:
        raise SolverError("simulate_contact", f"the Newton iteration failed in {int(stats[2])} "
                          "steps (non-finite state or no convergence)",
                          "reduce the step (substeps=2) or the error magnitudes")
    cast = lambda a: None if a.size == 0 else a.astype(dtype, copy=False)  # noqa: E731
    if read_feed and out_mot.size:       # the motor's own torque: the rigid drive's + the loop's
        rho = rigid_body_mode(system)
        out_mot += (T[:, None] * scale[::substeps][None, :n_out]
                    + float(rho @ (system.J * rho)) * accel[::substeps][None, :n_out])[:, None]
    res = dict(mesh_force=out_mesh, cycloid_moment=out_mom, transmission_error=out_te,
               motor_torque=out_mot, pin_force_resultant=out_pin, sun_reaction=out_sun,
               loaded_pins=out_pins, crank_bearing=out_crank, pin_load_moments=out_plm,
               main_bearing_force=out_main)
    res = {k: cast(v) for k, v in res.items()}
    for c in state_groups:
        res[c] = cast(out_x[:, state_groups.index(c)])
    n_count = max(n_steps, 1)
    fields_ = dict(
        t=np.arange(n_out) / fs, fs=float(fs), dof_names=dof_names, **res,
        liftoff_fraction=liftoff / n_count, loaded_pins_min=pins_min,
        loaded_pins_mean=pins_sum / n_count, final_state=(q0, v0),
        pin_force_peak=pin_peak if track else None,
        backflank_pins_mean=back_sum / n_out if track else None,
        friction_power=cast(fric.out_loss) if fric.on else None)
    meta = {"solver": "newmark-average-acceleration", "h": h, "substeps": substeps,
            "period_correction": x_max,
            "newton_iterations_max": int(stats[0]),
            "newton_iterations_mean": float(stats[1] / max(n_count * err.n_runs, 1)),
            "kernel_wall_s": wall, "kernel_cpu_s": cpu, "refined_runs": []}
    if liftoff_substeps is not None and liftoff_substeps > substeps:
        redo = np.flatnonzero(fields_["liftoff_fraction"].max(axis=1) > 0)
        if redo.size:
            fine = simulate_contact(
                system=system, input_torque=T[redo],
                errors=ErrorArrays(**{f: getattr(err, f)[redo] for f in err.__dataclass_fields__}),
                duration=duration, fs=fs, input_angle=input_angle, channels=channels,
                substeps=liftoff_substeps, dtype=dtype, period_correction=period_correction,
                initial_state=(q_init[redo], v_init[redo]), load_scale=load_scale,
                input_acceleration=input_acceleration, dofs=dofs, friction=friction)
            for name, value in list(fields_.items()):
                if isinstance(value, np.ndarray) and name not in ("t",):
                    value[redo] = getattr(fine, name)
            q0[redo], v0[redo] = fine.final_state
            meta["refined_runs"] = redo.tolist()
            meta["refined_substeps"] = int(liftoff_substeps)
            meta["kernel_cpu_s"] += fine.meta["kernel_cpu_s"]
            meta["kernel_wall_s"] += fine.meta["kernel_wall_s"]
    return ContactResult(**fields_, meta=meta)


