"""Solvers of the reducer model: a fast batched propagator solver and scipy references.

:func:`simulate` is the fast solver. The runs of a batch share the reducer design and the input
speed (hence the mesh period) and may differ in load and manufacturing errors. It propagates the
augmented state (physical state + exosystem of the excitation,
:mod:`rvfault.dynamics.linear.propagator`) from one mesh-period start to the next with the monodromy
map, for all runs at once, then fills in every sample of every period with one matrix product
per block of periods, directly into the requested output channels. The step is not limited by
the fastest mode (the maps are exact up to the Magnus error); the grid has
``N = ceil(fs / f_sp)`` steps per mesh period, so the output rate ``N f_sp`` is at least the
``fs`` asked for.

:func:`simulate_reference` integrates the same matrices with :func:`scipy.integrate.solve_ivp`
run by run, with the errors evaluated directly from their sine series (an independent path),
and :func:`simulate_explicit` uses fixed-step classical RK4, to show what an explicit step does
when it is too long for the fastest mode.

Start-up: every run starts from the periodic steady state of the constant load (from the
monodromy matrix) plus the steady harmonic response of the mean system to the errors
(a Sylvester equation), so the only transient left comes from the mesh-stiffness modulation of
the error response; it decays with the least-damped mode, in ``7/min(ζω)`` to 1e-3
(:func:`rvfault.dynamics.linear.stability.startup_time`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..._checks import check_array_bytes
from ...errors import ParameterError, SolverError
from ..assembly.matrices import SystemMatrices, system_matrices
from ..parts.parameters import OperatingPoint, ReducerDesign
from .propagator import (augmented_system, cumulative_maps, mean_state_matrix, state_matrices,
                         step_maps)
from ..defects.error_sources import (ManufacturingErrors, complex_amplitudes, composite_error,
                                 error_angular_frequencies)

__all__ = ["SimulationResult", "Problem", "make_problem", "simulate", "simulate_problem",
           "simulate_reference", "simulate_explicit", "grid_steps", "speed_matrices",
           "CHANNEL_GROUPS"]

#: Output channel groups, in the order of the output maps.
CHANNEL_GROUPS = ("angle", "velocity", "acceleration", "mesh_force", "cycloid_moment",
                  "transmission_error", "motor_torque")


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time histories of a batch of runs; arrays are (run, channel, time), time on axis -1.

    Groups not requested are ``None``.

    Attributes
    ----------
    t : ndarray (n_t,)
        Time [s].
    fs : float
        Sampling rate of ``t`` [Hz].
    dof_names : tuple of str
    angle, velocity, acceleration : ndarray (R, n, n_t)
        Deviations from rigid kinematics [rad], [rad/s], [rad/s²].
    mesh_force : ndarray (R, N, n_t)
        Sun-planet dynamic mesh forces F_pi [N] (positive in compression).
    cycloid_moment : ndarray (R, n_d, n_t)
        Cycloid-pin torsional moments M_pj [N·m].
    transmission_error : ndarray (R, 1, n_t)
        Output transmission error θ_out - θ_in/i [rad] (= carrier deviation).
    motor_torque : ndarray (R, 1, n_t)
        Torque of the speed-controlled motor on the input shaft [N·m].
    meta : dict
        Solver details.
    """

    t: np.ndarray
    fs: float
    dof_names: tuple
    angle: np.ndarray | None = None
    velocity: np.ndarray | None = None
    acceleration: np.ndarray | None = None
    mesh_force: np.ndarray | None = None
    cycloid_moment: np.ndarray | None = None
    transmission_error: np.ndarray | None = None
    motor_torque: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    def channels(self, run: int = 0) -> dict:
        """All computed channels of one run as 1-D arrays, units in the names.

        The dict is a table of equal-length columns: ``pandas.DataFrame(r.channels(0))``
        builds a data frame (the dynamics layer itself does not import pandas).
        """
        out = {"t_s": self.t}
        for group, unit in (("angle", "rad"), ("velocity", "rad_s"), ("acceleration", "rad_s2")):
            arr = getattr(self, group)
            if arr is not None:
                for i, name in enumerate(self.dof_names):
                    out[f"{name}_{group}_{unit}"] = arr[run, i]
        if self.mesh_force is not None:
            for j in range(self.mesh_force.shape[1]):
                out[f"mesh_force_{j + 1}_N"] = self.mesh_force[run, j]
        if self.cycloid_moment is not None:
            for k in range(self.cycloid_moment.shape[1]):
                out[f"cycloid_moment_{k + 1}_Nm"] = self.cycloid_moment[run, k]
        if self.transmission_error is not None:
            out["transmission_error_rad"] = self.transmission_error[run, 0]
        if self.motor_torque is not None:
            out["motor_torque_Nm"] = self.motor_torque[run, 0]
        return out


@dataclass(frozen=True, eq=False)
class Problem:
    """A batch: the matrices, one input torque [N·m] and one error set per run."""

    matrices: SystemMatrices
    input_torque: np.ndarray
    errors: tuple

    @property
    def n_runs(self) -> int:
        return len(self.errors)

    def error_signals(self, t: np.ndarray):
        """Composite errors e, ė (R, n_d, n_t) [rad], [rad/s] from their sine series."""
        m = self.matrices
        return composite_error(self.errors, m.geometry, m.kinematics.output_speed, t)


def make_problem(design: ReducerDesign, operating_point, errors=None) -> Problem:
    """Build a :class:`Problem` from a design, one or several operating points and errors.

    Parameters
    ----------
    design : ReducerDesign
    operating_point : OperatingPoint or sequence of OperatingPoint
        All with the same input speed (the batch shares the mesh period).
    errors : ManufacturingErrors or sequence, optional
        One per run (default: the paper's typical errors, zero phases).

    Raises
    ------
    ParameterError
        An argument of the wrong type (naming it), or operating points and errors that do not
        pair up.
    """
    _check_problem_arguments(design, operating_point, errors)
    ops = [operating_point] if isinstance(operating_point, OperatingPoint) else list(operating_point)
    nd = design.geometry.n_discs
    if errors is None:
        errs = [ManufacturingErrors.typical(nd)] * len(ops)
    elif isinstance(errors, ManufacturingErrors):
        errs = [errors] * len(ops)
    else:
        errs = list(errors)
    if len(ops) == 1 and len(errs) > 1:
        ops = ops * len(errs)
    if len(ops) != len(errs) or not errs:
        raise ParameterError("errors", f"{len(errs)} error sets for {len(ops)} operating points",
                             "give one ManufacturingErrors per operating point, or a single one")
    if len({op.input_speed for op in ops}) != 1:
        raise ParameterError("operating_point.input_speed",
                             "runs of one batch must share the input speed",
                             "batch runs by speed (the generator does this)")
    m = speed_matrices(design, ops[0].input_speed)
    return Problem(m, np.array([op.input_torque for op in ops], dtype=float), tuple(errs))


def _check_problem_arguments(design, operating_point, errors):
    """ParameterError naming the argument unless the types are those :func:`make_problem` takes."""
    if not isinstance(design, ReducerDesign):
        raise ParameterError("design", f"must be a ReducerDesign, got {type(design).__name__}",
                             "pass rvfault.reducer_example() or another ReducerDesign")
    ops = (operating_point,) if isinstance(operating_point, OperatingPoint) else operating_point
    if (isinstance(ops, (str, bytes, dict)) or not hasattr(ops, "__iter__")
            or (iter(ops) is not ops and not all(isinstance(op, OperatingPoint) for op in ops))):
        raise ParameterError("operating_point", "must be an OperatingPoint or a sequence of "
                             f"them, got {operating_point!r}",
                             "pass OperatingPoint(input_speed [rad/s], input_torque [N·m]), e.g. "
                             "rvfault.paper_operating_point()")
    if errors is None or isinstance(errors, ManufacturingErrors):
        return
    if (isinstance(errors, (str, bytes, dict)) or not hasattr(errors, "__iter__")
            or (iter(errors) is not errors
                and not all(isinstance(e, ManufacturingErrors) for e in errors))):
        raise ParameterError("errors", "must be None, a ManufacturingErrors or a sequence of "
                             f"them, got {errors!r}",
                             "pass None for the paper's typical errors, or "
                             "ManufacturingErrors.typical(n_discs)")


@functools.lru_cache(maxsize=16)
def speed_matrices(design: ReducerDesign, input_speed: float) -> SystemMatrices:
    """System matrices, shared by every batch of one design and speed (propagators cached)."""
    return system_matrices(design, OperatingPoint(input_speed=input_speed, input_torque=0.0))


def grid_steps(mesh_hz: float, fs: float) -> int:
    """Steps per mesh period so that the output rate ``N f_sp`` is at least ``fs`` [Hz]."""
    return max(1, math.ceil(fs / mesh_hz - 1e-9))


def check_fs(m: SystemMatrices, fs: float):
    """Raise :class:`ParameterError` unless fs [Hz] resolves the model's mesh harmonics."""
    if not (isinstance(fs, (int, float)) and math.isfinite(fs) and fs > 0):
        raise ParameterError("fs", f"must be a positive sampling rate [Hz], got {fs!r}",
                             "give e.g. fs=20000")
    top = max(len(m.mesh_harmonics), 1) * m.mesh_hz
    if fs < 2.0 * top:
        raise ParameterError(
            "fs", f"{fs:g} Hz is below twice the highest mesh harmonic in the model "
                  f"({max(len(m.mesh_harmonics), 1)} × {m.mesh_hz:.1f} Hz = {top:.1f} Hz)",
            f"use fs >= {2 * top:.0f} Hz or fewer mesh stiffness harmonics")


def _check_duration(duration):
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise ParameterError("duration", f"must be a positive time [s], got {duration!r}",
                             "give the simulated time in seconds")


def output_matrices(m: SystemMatrices, aug, t_phase: np.ndarray, groups, dofs=None) -> tuple:
    """Output maps C_j (N, n_y, n_z): channels = C_j z at phase times t_phase [s].

    ``dofs`` (indices) restricts the angle, velocity and acceleration groups.
    """
    n = m.n_dof
    sel = np.arange(n) if dofs is None else np.asarray(dofs)
    nz = aug.n_z
    Jinv = 1.0 / m.J
    k_t = m.mesh_stiffness(t_phase)                                   # (Nc, N)
    A = state_matrices(m, t_phase)                                    # (N, 2n, 2n)
    blocks = []
    for g in groups:
        if g == "angle":
            C = np.zeros((len(t_phase), n, nz))
            C[:, :, :n] = np.eye(n)
        elif g == "velocity":
            C = np.zeros((len(t_phase), n, nz))
            C[:, :, n:2 * n] = np.eye(n)
        elif g == "acceleration":
            C = np.zeros((len(t_phase), n, nz))
            C[:, :, :2 * n] = A[:, n:, :]
            C[:, :, 2 * n:] = Jinv[:, None] * aug.force_map
        elif g == "mesh_force":
            C = np.zeros((len(t_phase), len(m.mesh_vectors), nz))
            C[:, :, :n] = k_t.T[:, :, None] * m.mesh_vectors[None]
            C[:, :, n:2 * n] = m.mesh_damping * m.mesh_vectors
        elif g == "cycloid_moment":
            C = np.zeros((len(t_phase), len(m.cycloid_vectors), nz))
            C[:, :, :n] = m.cycloid_stiffness * m.cycloid_vectors
            C[:, :, n:2 * n] = m.cycloid_damping * m.cycloid_vectors
            C[:, :, 2 * n:] = -(m.cycloid_stiffness * aug.error_map
                                + m.cycloid_damping * aug.error_rate_map)
        elif g == "transmission_error":
            C = np.zeros((len(t_phase), 1, nz))
            C[:, 0, m.index("carrier")] = 1.0
        elif g == "motor_torque":
            C = np.zeros((len(t_phase), 1, nz))
            C[:, 0, :n] = m.motor_stiffness * m.motor_vector
            C[:, 0, n:2 * n] = m.motor_damping * m.motor_vector
        else:
            raise ParameterError("channels", f"unknown channel group {g!r}",
                                 f"choose from {', '.join(CHANNEL_GROUPS)}")
        if g in ("angle", "velocity", "acceleration"):
            C = C[:, sel]
        blocks.append(C)
    return np.concatenate(blocks, axis=1), [b.shape[1] for b in blocks]


_CACHE: dict = {}


def _maps(m: SystemMatrices, n_steps: int):
    """Step maps, cumulative maps and the unit-load periodic state, cached per matrices."""
    key = (id(m), n_steps)
    if key not in _CACHE:
        if len(_CACHE) >= 8:
            _CACHE.clear()
        freqs = error_angular_frequencies(m.geometry, m.kinematics.output_speed)
        aug = augmented_system(m, freqs)
        Psi = cumulative_maps(step_maps(m, aug, n_steps))
        nx = aug.n_x
        M = Psi[-1][:nx, :nx]
        x_star = np.linalg.solve(np.eye(nx) - M, Psi[-1][:nx, nx])   # periodic, unit T_in
        # steady harmonic response of the mean system to the error exostates: X S = A X + B
        A_mean = mean_state_matrix(m)
        Bx = np.zeros((nx, aug.S.shape[0] - 1))
        Bx[m.n_dof:] = aug.force_map[:, 1:] / m.J[:, None]
        Pi = scipy.linalg.solve_sylvester(A_mean, -aug.S[1:, 1:], -Bx)
        _CACHE[key] = (m, aug, Psi, x_star, Pi)
    return _CACHE[key][1:]


def initial_state(problem: Problem, n_steps: int) -> np.ndarray:
    """Augmented start states z_0 (n_z, R)."""
    aug, _, x_star, Pi = _maps(problem.matrices, n_steps)
    E = complex_amplitudes(problem.errors, problem.matrices.geometry)   # (R, nd, nF)
    R = problem.n_runs
    xi = np.empty((aug.S.shape[0], R))
    xi[0] = problem.input_torque
    pairs = np.stack([E.real, E.imag], axis=-1).reshape(R, -1)          # (R, nd*nF*2)
    xi[1:] = pairs.T
    x0 = x_star[:, None] * problem.input_torque[None, :] + Pi @ xi[1:]
    return np.vstack([x0, xi])


def simulate_problem(problem: Problem, duration: float = 1.0, fs: float = 20000.0,
                     channels=CHANNEL_GROUPS, dtype=np.float64, dofs=None) -> SimulationResult:
    """Fast solver on a prepared :class:`Problem` (see :func:`simulate`)."""
    m = problem.matrices
    dof_idx = None
    if dofs is not None:
        unknown = [d for d in dofs if d not in m.dof_names]
        if unknown or not dofs:
            raise ParameterError("dofs", f"unknown or empty DOF list {list(dofs)!r}",
                                 f"choose from {', '.join(m.dof_names)}")
        dof_idx = [m.index(d) for d in dofs]
    _check_duration(duration)
    check_fs(m, fs)
    groups = tuple(channels)
    N = grid_steps(m.mesh_hz, fs)
    h = 1.0 / (N * m.mesh_hz)
    n_t = int(round(duration / h)) + 1
    n_periods = -(-n_t // N)
    # before the period maps are built: N + 1 state maps of at least (2n)^2 values, and the
    # output of every run (issue 23: fs = 1e9 ran out of memory after 20 s)
    check_array_bytes("fs", (N + 1) * (2 * m.n_dof) ** 2 * 8,
                      f"give a lower fs (the mesh period holds {N} steps at fs = {fs:g} Hz)")
    check_array_bytes("duration", problem.n_runs * n_t * 2 * m.n_dof * np.dtype(dtype).itemsize,
                      "simulate a shorter duration, a lower fs, or fewer runs per call")
    aug, Psi, _, _ = _maps(m, N)
    C, sizes = output_matrices(m, aug, np.arange(N) * h, groups, dof_idx)
    n_y = C.shape[1]
    R = problem.n_runs
    # the largest arrays: the output block and the period-start states
    check_array_bytes("duration", R * n_periods * max(n_y * N * np.dtype(dtype).itemsize,
                                                      aug.n_z * 8),
                      "simulate a shorter duration, or fewer runs or channel groups per call")
    # O2[:, y*N + j]: channel y at phase j of a period, from the period-start state
    O2 = np.ascontiguousarray(np.einsum("jyz,jzw->wyj", C, Psi[:N]).reshape(aug.n_z, n_y * N))
    z = initial_state(problem, N)
    starts = np.empty((R, n_periods, aug.n_z))
    M = Psi[N]
    for p in range(n_periods):
        starts[:, p] = z.T
        z = M @ z
    if not np.all(np.isfinite(starts)):
        raise SolverError("the simulation diverged (non-finite state)")
    Y = np.empty((R, n_y, n_periods, N), dtype=dtype)
    for r in range(R):   # one BLAS product per run, then a block transpose into (channel, time)
        Y[r] = (starts[r] @ O2).reshape(n_periods, n_y, N).transpose(1, 0, 2)
    Y = Y.reshape(R, n_y, n_periods * N)
    Y = Y[:, :, :n_t]
    out, i = {}, 0
    for g, s in zip(groups, sizes):
        out[g] = Y[:, i:i + s]
        i += s
    t = np.arange(n_t) * h
    names = m.dof_names if dofs is None else tuple(dofs)
    return SimulationResult(t=t, fs=N * m.mesh_hz, dof_names=names, **out,
                            meta={"solver": "propagator", "steps_per_mesh_period": N})


def simulate(design: ReducerDesign, operating_point, errors=None, duration: float = 1.0,
             fs: float = 20000.0, channels=CHANNEL_GROUPS, dtype=np.float64,
             dofs=None) -> SimulationResult:
    """Simulate a batch of runs with the fast propagator solver.

    Parameters
    ----------
    design : ReducerDesign
    operating_point : OperatingPoint or sequence
        One per run (same input speed), or one for all.
    errors : ManufacturingErrors or sequence, optional
        One per run; default the paper's typical errors with zero phases.
    duration : float
        Simulated time [s].
    fs : float
        Minimum output sampling rate [Hz]; the actual rate is ``result.fs >= fs``.
    channels : sequence of str
        Channel groups to compute, from :data:`CHANNEL_GROUPS`.
    dtype : numpy dtype
        Of the returned arrays (the propagation itself is float64).
    dofs : sequence of str, optional
        Only these DOFs in the angle, velocity and acceleration groups (default all); the
        result's ``dof_names`` lists them.

    Returns
    -------
    SimulationResult

    Examples
    --------
    >>> from rvfault.dynamics.parts.parameters import reducer_example, paper_operating_point
    >>> r = simulate(reducer_example(), paper_operating_point(), duration=0.01)
    >>> r.mesh_force.shape[:2], round(float(r.mesh_force.mean()), 1)
    ((1, 3), 232.8)
    """
    try:
        np.dtype(dtype)
    except TypeError:
        raise ParameterError("dtype", f"is not a numpy dtype: {dtype!r}",
                             "pass np.float64 (default) or np.float32") from None
    return simulate_problem(make_problem(design, operating_point, errors), duration, fs,
                            channels, dtype, dofs)


def _physical_outputs(problem: Problem, t, X, meta) -> SimulationResult:
    """Mesh forces, moments and TE from physical states X (R, 2n, n_t) (reference solvers)."""
    m = problem.matrices
    n = m.n_dof
    q, v = X[:, :n], X[:, n:]
    e, e_dot = problem.error_signals(t)
    mesh_force = (m.mesh_stiffness(t)[None] * np.einsum("ja,rat->rjt", m.mesh_vectors, q)
                  + m.mesh_damping * np.einsum("ja,rat->rjt", m.mesh_vectors, v))
    moment = (m.cycloid_stiffness * (np.einsum("ka,rat->rkt", m.cycloid_vectors, q) - e)
              + m.cycloid_damping * (np.einsum("ka,rat->rkt", m.cycloid_vectors, v) - e_dot))
    fs = 1.0 / (t[1] - t[0]) if len(t) > 1 else float("nan")
    return SimulationResult(t=t, fs=fs, dof_names=m.dof_names, angle=q, velocity=v,
                            mesh_force=mesh_force, cycloid_moment=moment,
                            transmission_error=q[:, m.index("carrier")][:, None], meta=meta)


def _rhs(problem: Problem, run: int):
    m = problem.matrices
    n = m.n_dof
    A_mean = mean_state_matrix(m)
    Ja = m.mesh_vectors / m.J[None, :]
    P = m.input_matrix() / m.J[:, None]
    # w_k(t) = k_cp e_k + c_cp ė_k = Re(W_kf e^{iΩ_f t}), evaluated from the phasors
    E = complex_amplitudes(problem.errors[run], m.geometry)[0]                  # (nd, nF)
    omega = error_angular_frequencies(m.geometry, m.kinematics.output_speed)
    W = (m.cycloid_stiffness + 1j * omega * m.cycloid_damping) * E
    load = P[:, 0] * float(problem.input_torque[run])
    Pw = P[:, 1:]
    harm = np.arange(1, len(m.mesh_harmonics) + 1)
    kn = m.mesh_harmonics

    def rhs(t, x):
        dk = (kn * np.cos(2 * np.pi * harm * (m.mesh_hz * t + m.mesh_phases[:, None]))).sum(1)
        w = (W * np.exp(1j * omega * t)).real.sum(axis=1)
        dx = A_mean @ x
        dx[n:] += load + Pw @ w - (dk * (m.mesh_vectors @ x[:n])) @ Ja
        return dx

    return rhs


def simulate_reference(problem: Problem, t_eval: np.ndarray, method: str = "DOP853",
                       rtol: float = 1e-9) -> tuple:
    """Integrate run by run with :func:`scipy.integrate.solve_ivp` on the same matrices.

    Starts from the same state as :func:`simulate_problem`; the absolute tolerance of each
    state is ``rtol`` times its scale (its start value, floored at 1e-3 of the largest).

    Returns
    -------
    result : SimulationResult
        Angles, velocities, mesh forces, cycloid moments and TE.
    nfev : int
        Right-hand-side evaluations, all runs.
    """
    from scipy.integrate import solve_ivp

    if not isinstance(problem, Problem):
        raise ParameterError("problem", f"must be a Problem, got {type(problem).__name__}",
                             "build one with make_problem(design, operating_point, errors)")
    m = problem.matrices
    n = m.n_dof
    N = grid_steps(m.mesh_hz, 1.0 / (t_eval[1] - t_eval[0]))
    z0 = initial_state(problem, N)
    X = np.empty((problem.n_runs, 2 * n, len(t_eval)))
    nfev = 0
    for r in range(problem.n_runs):
        x0 = z0[:2 * n, r]
        scale = np.abs(x0)
        scale[:n] = np.maximum(scale[:n], 1e-3 * scale[:n].max())
        scale[n:] = np.maximum(scale[n:], 1e-3 * scale[n:].max())
        sol = solve_ivp(_rhs(problem, r), (t_eval[0], t_eval[-1]), x0, method=method,
                        t_eval=t_eval, rtol=rtol, atol=rtol * scale)
        if not sol.success:
            raise SolverError(f"solve_ivp failed: {sol.message}")
        X[r] = sol.y
        nfev += sol.nfev
    return _physical_outputs(problem, t_eval, X, {"solver": f"solve_ivp:{method}",
                                                  "rtol": rtol}), nfev


def max_stable_rk4_step(m: SystemMatrices) -> float:
    """Largest classical-RK4 step [s] stable for every mode of the mean system.

    RK4's stability region reaches |hλ| = 2.785 on the imaginary axis; the modes here are
    lightly damped, so the limit is close to ``2.785 / max|λ|``.
    """
    return 2.785 / float(np.max(np.abs(np.linalg.eigvals(mean_state_matrix(m)))))


def simulate_explicit(problem: Problem, duration: float, h: float,
                      allow_unstable: bool = False) -> SimulationResult:
    """Fixed-step classical RK4 on the same system, all runs at once.

    Raises
    ------
    ParameterError
        If ``h`` [s] exceeds the RK4 stability limit of the fastest mode, unless
        ``allow_unstable`` (used to show the blow-up).

    Returns
    -------
    SimulationResult
        Mesh forces etc.; ``inf`` from the step where the integration blew up.
    """
    m = problem.matrices
    _check_duration(duration)
    h_max = max_stable_rk4_step(m)
    if not (h > 0 and math.isfinite(h)):
        raise ParameterError("h", f"must be a positive step [s], got {h!r}", "give e.g. h=5e-6")
    if h > h_max and not allow_unstable:
        raise ParameterError("h", f"step {h:.3g} s is too large for the fastest mode "
                                  f"(classical RK4 is stable up to {h_max:.3g} s)",
                             f"use h <= {h_max:.3g} s, or the propagator solver (simulate)")
    n = m.n_dof
    N = grid_steps(m.mesh_hz, 20000.0)
    x = initial_state(problem, N)[:2 * n]
    n_t = int(round(duration / h)) + 1
    check_array_bytes("duration", problem.n_runs * 2 * n * n_t * 8,
                      "simulate a shorter duration or fewer runs per call")
    t = np.arange(n_t) * h
    X = np.full((problem.n_runs, 2 * n, n_t), np.inf)
    P = m.input_matrix() / m.J[:, None]

    def f(tt, xx):
        e, e_dot = problem.error_signals(np.array([tt]))
        w = m.cycloid_stiffness * e[:, :, 0] + m.cycloid_damping * e_dot[:, :, 0]   # (R, nd)
        u = np.vstack([problem.input_torque[None, :], w.T])
        out = state_matrices(m, tt)[0] @ xx
        out[n:] += P @ u
        return out

    with np.errstate(all="ignore"):
        X[:, :, 0] = x.T
        for i in range(1, n_t):
            tt = t[i - 1]
            k1 = f(tt, x)
            k2 = f(tt + h / 2, x + h / 2 * k1)
            k3 = f(tt + h / 2, x + h / 2 * k2)
            k4 = f(tt + h, x + h * k3)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            if not np.all(np.isfinite(x)) or np.max(np.abs(x)) > 1e6:
                break
            X[:, :, i] = x.T
    with np.errstate(all="ignore"):
        return _physical_outputs(problem, t, X, {"solver": "rk4", "h": h})
