"""Re-integration of an optimum's controls with adaptive Runge–Kutta: the transcription error.

One :class:`Resimulation` and one :func:`resimulate` serve the point mass and the aircraft: a
:class:`ControlledSystem` says what to integrate (the right-hand side under the optimum's own
control history, the start, which states are judged). :func:`local_defects` integrates interval
by interval (no open-loop instability can amplify it). :func:`vary_start_speed` flies a point-mass
optimum's controls from scaled start speeds (Fig. 3.8).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from perchpipe.aircraft.loads import AircraftModel
from perchpipe.flight.point_mass import point_mass_rhs
from perchpipe.ocp.aircraft import FLIGHT, FLIGHT_ROWS, AircraftProblem, AircraftTrajectory, full_controls
from perchpipe.ocp.aircraft_phases import casadi_rhs
from perchpipe.ocp.point_mass import ALPHA, THRUST, ClimbProblem, H, TrajectoryResult, V, X

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ControlledSystem:
    """What a re-simulation integrates: ``rhs(t, y)`` under the optimum's controls from ``start``
    over [0, ``t_final``], compared with ``reference`` (the optimiser's final state) on the
    ``judged`` rows; the run stops when the speed (row 0) falls to ``stop_speed``."""

    rhs: Callable[[float, FloatArray], Any]
    start: FloatArray
    t_final: float
    reference: FloatArray
    judged: tuple[int, ...]
    stop_speed: float
    rtol: float
    method: str
    mesh: FloatArray | None = None  # the collocation mesh (times) and its node states, for local_defects
    nodes: FloatArray | None = None


@dataclass(frozen=True)
class Resimulation:
    """Re-integration of an optimum's controls from its initial state."""

    final_state: FloatArray  # re-simulated state at t_f
    optimizer_final_state: FloatArray  # the optimiser's
    defect: FloatArray  # |difference| per state
    defect_max: float  # over the judged states
    completed: bool  # the integration reached t_f (the speed stayed above the stop)


def _sampled_controls(result: Any) -> Callable[[float], tuple[float, float]]:
    ctrl = result.control_fn
    if ctrl is None:
        ctrl = lambda t: (  # noqa: E731
            float(np.interp(t, result.t, result.controls[:, ALPHA])),
            float(np.interp(t, result.t, result.controls[:, THRUST])),
        )
    return ctrl


def simulate_point_mass(
    problem: ClimbProblem,
    t_final: float,
    control_fn: Callable[[float], tuple[float, float]],
    *,
    rtol: float = 1e-10,
    atol: float | None = None,
    method: str = "RK45",
    dense: bool = False,
    t_eval: FloatArray | None = None,
    stop_speed: float = 1e-4,
):
    """Integrate the point-mass EOM from (V0, 0, 0, 0) under ``control_fn(t) -> (α, T)``; stops if V → 0."""
    aero = problem.aero

    def rhs(t, x):
        return point_mass_rhs(x, control_fn(t), aero)

    stop = lambda t, x: x[0] - stop_speed  # noqa: E731  V -> 0: the model is singular there
    stop.terminal = True
    return solve_ivp(
        rhs,
        (0.0, t_final),
        [problem.V0, 0.0, 0.0, 0.0],
        method=method,
        rtol=rtol,
        atol=rtol * 1e-2 if atol is None else atol,
        events=stop,
        dense_output=dense,
        t_eval=t_eval,
    )


def point_mass_system(
    problem: ClimbProblem, result: TrajectoryResult, *, rtol: float = 1e-11, method: str = "DOP853"
) -> ControlledSystem:
    """A point-mass optimum under its own control history (``result.control_fn``; linear
    interpolation of the samples if absent), from (V0, 0, 0, 0); (x, h) judged relative to the start."""
    ctrl = _sampled_controls(result)
    ref = result.states[-1].copy()
    ref[[X, H]] -= result.states[0, [X, H]]
    return ControlledSystem(
        lambda t, x: point_mass_rhs(x, ctrl(t), problem.aero),
        np.array([problem.V0, 0.0, 0.0, 0.0]),
        result.t_final,
        ref,
        tuple(range(4)),
        1e-4,
        rtol,
        method,
        # a collocation optimum's mesh nodes (its samples alternate node, midpoint), for local_defects
        mesh=result.t[0::2] if result.method == "collocation" else None,
        nodes=result.states[0::2] if result.method == "collocation" else None,
    )


def aircraft_system(
    model: AircraftModel,
    problem: AircraftProblem,
    result: AircraftTrajectory,
    interpolants: Mapping[str, Any],
    *,
    rtol: float = 1e-9,
    method: str = "RK45",
) -> ControlledSystem:
    """An aircraft phase (flight states and actuator angles) under its optimum's piecewise-linear
    controls, with the NLP's own tables evaluated numerically; V, γ, q, θ, x, h judged."""
    import casadi as ca

    f = casadi_rhs(model, problem, interpolants)
    mesh, W = result.t[0::2], result.controls[0::2]
    n_flight = len(FLIGHT)

    def rhs(t, y):
        w = np.array([np.interp(t, mesh, W[:, i]) for i in range(W.shape[1])])
        u = full_controls(ca, problem, ca.DM(y).reshape((-1, 1)), ca.DM(w).reshape((-1, 1)))
        return np.concatenate([np.array(f(y[:n_flight], u)).ravel(), w[1:]])

    return ControlledSystem(
        rhs,
        result.states[0],
        result.t_final,
        result.states[-1].copy(),
        FLIGHT_ROWS,
        1e-3,
        rtol,
        method,
        mesh=mesh,
        nodes=result.states[0::2],
    )


def resimulate(system: ControlledSystem) -> Resimulation:
    """Integrate ``system`` with adaptive RK over the whole phase and compare the final state:
    the defect is the transcription error of the collocation (amplified by any open-loop instability)."""
    stop = lambda t, y: y[0] - system.stop_speed  # noqa: E731
    stop.terminal = True
    sol = solve_ivp(
        system.rhs,
        (0.0, system.t_final),
        system.start,
        method=system.method,
        rtol=system.rtol,
        atol=system.rtol * 1e-2,
        events=stop,
    )
    sim = sol.y[:, -1].copy()
    defect = np.abs(sim - system.reference)
    return Resimulation(sim, system.reference, defect, float(defect[list(system.judged)].max()), bool(sol.status == 0))


def local_defects(system: ControlledSystem) -> FloatArray:
    """Per-interval transcription error: RK from each mesh node under the optimum's controls to
    the next node, minus the collocated state there; shape (intervals, states). Unlike
    :func:`resimulate`, an unstable open-loop mode cannot amplify it: it is the accuracy of the
    transcription itself, the quantity a finer mesh reduces (:mod:`perchpipe.ocp.refinement`)."""
    mesh, nodes = system.mesh, system.nodes
    out = np.empty((mesh.size - 1, nodes.shape[1]))
    for k in range(mesh.size - 1):
        sol = solve_ivp(
            system.rhs,
            (mesh[k], mesh[k + 1]),
            nodes[k],
            method=system.method,
            rtol=system.rtol,
            atol=system.rtol * 1e-2,
        )
        out[k] = np.abs(sol.y[:, -1] - nodes[k + 1])
    return out


@dataclass(frozen=True)
class OpenLoopRun:
    """One open-loop re-run of an optimum's controls from a scaled start speed (Fig. 3.8).

    ``states`` (n, 4): V, γ, x, h in the optimum's frame (the perch at (0, 0), the same start
    point); ``end`` is ``"V=0"`` (the speed fell to ``V_stop``) or ``"time cap"``;
    ``state_at_t_final`` is the state at the optimum's t_f (NaN if the run ended before it);
    ``i_min_speed`` the sample of least speed.
    """

    factor: float
    V0: float
    t: FloatArray
    states: FloatArray
    end: str
    state_at_t_final: FloatArray
    i_min_speed: int


def vary_start_speed(
    problem: ClimbProblem,
    result: TrajectoryResult,
    factors: Sequence[float] = (0.9, 1.0, 1.1),
    *,
    t_cap_factor: float = 1.6,
    V_stop: float = 1e-3,
    rtol: float = 1e-10,
    n_samples: int = 400,
) -> list[OpenLoopRun]:
    """Fig. 3.8 (Section 3.5): the optimum's open-loop control history α(t), T(t) flown from
    V0 = factor · V* (V* the optimum's start speed), same start point, γ0 = 0.

    Integrated with RK45 (``rtol``) until V falls to ``V_stop`` (terminal event) or
    t = ``t_cap_factor`` · t_f; after t_f the final control is held. V* (factor 1) retraces the
    optimum to the perch; V0 > V* arrives with energy to spare and overshoots; V0 < V* runs out
    of speed short of the perch, stalls and drops.
    """
    if result.t_final <= 0 or not np.all(np.isfinite(result.states[0])):
        raise ValueError("vary_start_speed: the optimum has no valid start state or final time")
    factors = [float(f) for f in factors]
    if not factors or min(factors) <= 0:
        raise ValueError(f"vary_start_speed: factors {factors} must be positive")
    ctrl = _sampled_controls(result)
    tf = float(result.t_final)
    u_final = ctrl(tf)
    aero = problem.aero

    def rhs(t, x):
        return point_mass_rhs(x, ctrl(t) if t <= tf else u_final, aero)

    stop = lambda t, x: x[0] - V_stop  # noqa: E731
    stop.terminal, stop.direction = True, -1.0
    x0, h0 = float(result.state("x")[0]), float(result.state("h")[0])
    V_star = float(result.state("V")[0])
    runs = []
    for f in factors:
        sol = solve_ivp(
            rhs,
            (0.0, t_cap_factor * tf),
            [f * V_star, 0.0, x0, h0],
            method="RK45",
            rtol=rtol,
            atol=rtol * 1e-2,
            events=stop,
            dense_output=True,
        )
        t_end = float(sol.t[-1])
        t = np.union1d(np.linspace(0.0, t_end, n_samples), [min(tf, t_end)])
        states = sol.sol(t).T
        at_tf = sol.sol(tf) if t_end >= tf else np.full(4, np.nan)
        runs.append(
            OpenLoopRun(
                factor=f,
                V0=f * V_star,
                t=t,
                states=states,
                end="V=0" if sol.status == 1 else "time cap",
                state_at_t_final=np.asarray(at_tf, dtype=float),
                i_min_speed=int(np.argmin(states[:, V])),
            )
        )
    return runs
