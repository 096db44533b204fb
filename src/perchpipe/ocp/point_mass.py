"""The point-mass climb and dive phases of Chapter 3 (Section 3.4) by direct collocation.

The climb starts at the lowest point (γ = 0) and ends on the perch at (0, 0) with V = V_f and
θ = α + γ ∈ [0°, 90°]; its cost is the undershoot −h(t0). The dynamics do not depend on x and h,
so the climb is solved from (0, 0) and translated: the undershoot is the climb height. With
T = 0 energy bounds it: undershoot ≤ (V0² − V_f²)/2. A small control-smoothing penalty
ε ∫ (dα/dτ)² dτ is added: the stall polar is non-convex, so the pure problem has chattering
(relaxed-control) optima and many local minima. The dive runs from cruise (or level trim) to
the climb's start with the least altitude change |h_f| (Fig. 3.13).

Both phases are one :class:`perchpipe.ocp.transcription.CollocationPhase` each; the robust V0
global search is :mod:`perchpipe.ocp.point_mass_search`, direct shooting :mod:`perchpipe.ocp.shooting`.
Failures never raise: every result carries the solver status, iterations, wall time and violation.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from perchpipe.backend import CASADI
from perchpipe.flight.point_mass import CONTROLS, STATE, PointMassAero, point_mass_cruise, point_mass_rhs
from perchpipe.ocp.settings import SolverSettings, TranscriptionSettings
from perchpipe.ocp.solver import initial_point, ipopt_options, solve_opti
from perchpipe.ocp.transcription import CollocationPhase, Layout, graded_mesh, interleave, midpoints

FloatArray = NDArray[np.float64]
#: rows of a point-mass state (V, γ, x, h) and control (α, T) matrix
S, U = Layout(STATE), Layout(CONTROLS)
V, GAMMA, X, H = S.rows("V", "gamma", "x", "h")
ALPHA, THRUST = U.rows("alpha", "thrust")

#: upper bound of a point-mass phase's duration (√(l/g)); an optimum that reaches it (a
#: near-stall "hover") depends on this bound: an artificial bound, flagged when active
#: (:func:`perchpipe.ocp.point_mass_search.active_bounds`)
T_FINAL_MAX = 50.0
#: upper bound of the speed along a phase (√(g l)); far above any speed the study reaches
V_MAX = 10.0
DIVE_STARTS = ("trim", "cruise")


@dataclass(frozen=True)
class ClimbProblem:
    """Point-mass perching problem: start speed, final speed, α and thrust bounds (nondimensional),
    and the dive's start (``"trim"`` or ``"cruise"``) and longest duration."""

    V0: float
    Vf: float = 0.1
    alpha_max_rad: float = float(np.radians(60.0))
    thrust_max: float = 0.0
    aero: PointMassAero = field(default_factory=PointMassAero)
    final_pitch_rad: tuple[float, float] = (0.0, float(np.pi / 2))
    dive_start: str = "trim"
    dive_max_time: float = 4.0


@dataclass(frozen=True)
class TrajectoryResult:
    """One optimum: time histories, cost, solver record (status never hidden).

    ``t``, ``states`` and ``controls`` are the optimiser's own samples (collocation: mesh
    points and Hermite–Simpson midpoints interleaved; shooting: a dense RK45 output).
    ``control_fn(t) -> (α, T)`` is the control history the optimiser actually assumed
    (piecewise quadratic for Hermite–Simpson, PCHIP for shooting).
    """

    method: str
    success: bool
    status: str
    undershoot: float
    t_final: float
    t: FloatArray
    states: FloatArray  # (n, 4): V, γ, x, h with the perch at (0, 0)
    controls: FloatArray  # (n, 2): α, T
    iterations: int
    wall_time_s: float
    constraint_violation: float
    control_fn: Callable[[float], tuple[float, float]] | None = field(default=None, repr=False, compare=False)
    extra: Mapping[str, Any] = field(default_factory=dict)

    def state(self, name: str) -> FloatArray:
        return self.states[:, S[name]]

    def control(self, name: str) -> FloatArray:
        return self.controls[:, U[name]]


def _hermite_simpson_control_fn(t_nodes: FloatArray, u_nodes: FloatArray, u_mid: FloatArray):
    """Piecewise-quadratic control through (u_k, u_{k+1/2}, u_{k+1}) on each interval."""

    def fn(t: float) -> tuple[float, float]:
        k = int(np.clip(np.searchsorted(t_nodes, t, side="right") - 1, 0, t_nodes.size - 2))
        hk = t_nodes[k + 1] - t_nodes[k]
        s = (t - t_nodes[k]) / hk
        u = (
            (2 * (s - 0.5) * (s - 1)) * u_nodes[k]
            + (-4 * s * (s - 1)) * u_mid[k]
            + (2 * s * (s - 0.5)) * u_nodes[k + 1]
        )
        return float(u[0]), float(u[1])

    return fn


def _phase(opti: Any, problem: ClimbProblem, tau: FloatArray, uniform_step: bool = False) -> CollocationPhase:
    """The point-mass collocation phase: states V, γ, x, h; controls α and (when T_max > 0) T."""
    import casadi as ca

    xs, us = ca.MX.sym("x", 4), ca.MX.sym("u", 2)
    f = ca.Function("f", [xs, us], [ca.vertcat(*point_mass_rhs(xs, us, problem.aero, CASADI))])
    return CollocationPhase(
        opti,
        S,
        [("alpha",), ("thrust",)],
        tau,
        lambda Z, W: f.map(Z.shape[1])(Z, W),
        fixed_zero=[] if problem.thrust_max > 0 else [("thrust",)],
        uniform_step=uniform_step,
    )


def climb_constraints(
    opti: Any, ph: CollocationPhase, problem: ClimbProblem, V0: Any, Vf: Any, smoothing: float
) -> Any:
    """The climb's bounds and boundary conditions on phase ``ph`` (from (V0, 0, 0, 0) to the perch
    at V = V_f with θ_f within bounds, h ≥ 0, t_f ≤ :data:`T_FINAL_MAX`); returns the smoothing
    penalty ε ∫ (dα/dτ)² dτ (without it the optimum chatters between high-lift and high-drag α)."""
    import casadi as ca

    Z, Zm, A, T, N = ph.Z, ph.Zm, ph.control("alpha"), ph.control("thrust"), ph.N
    amax = problem.alpha_max_rad
    opti.subject_to(opti.bounded(-amax, A, amax))
    if ph.is_free("thrust"):
        opti.subject_to(opti.bounded(0.0, T, problem.thrust_max))
    vmin = speed_floor(problem)
    opti.subject_to(opti.bounded(vmin, Z[V, :], V_MAX))
    opti.subject_to(opti.bounded(vmin, Zm[V, :], V_MAX))
    opti.subject_to(Z[:, 0] == ca.vertcat(V0, 0.0, 0.0, 0.0))
    opti.subject_to(Z[V, N] == Vf)
    opti.subject_to(opti.bounded(problem.final_pitch_rad[0], A[0, N] + Z[GAMMA, N], problem.final_pitch_rad[1]))
    opti.subject_to(Z[H, 1:] >= 0.0)  # the start is the lowest point, at the nodes and midpoints
    opti.subject_to(Zm[H, :] >= 0.0)
    opti.subject_to(opti.bounded(0.05, ph.tf, T_FINAL_MAX))
    dA = A[:, 1:] - A[:, :N]
    return smoothing * ca.sum2(dA**2 / ph.dtau)


def speed_floor(problem: ClimbProblem) -> float:
    """The least speed along a climb (the EOM divide by V): a quarter of min(V_f, 0.1)."""
    return 0.25 * min(problem.Vf, 0.1)


class ClimbNLP:
    """The climb NLP built once; V0 and V_f are parameters so a V0 scan or a continuation
    re-uses the solver (the NLP is otherwise that of ``problem``)."""

    def __init__(self, problem: ClimbProblem, transcription: TranscriptionSettings, solver: SolverSettings):
        import casadi as ca

        self.problem = problem
        self.N, self.grading = transcription.n_climb, transcription.climb_grading
        self.smoothing = smoothing = transcription.control_smoothing
        opti = ca.Opti()
        self.phase = ph = _phase(opti, problem, graded_mesh(self.N, self.grading))
        self.tau, N = ph.tau, self.N
        self.Vf, self.V0 = opti.parameter(), opti.parameter()
        self.penalty = climb_constraints(opti, ph, problem, self.V0, self.Vf, smoothing)
        opti.minimize(ph.Z[H, N] + self.penalty)
        opti.solver("ipopt", ipopt_options("point_mass_climb", solver.ipopt_options))
        self.opti = opti

    def set_initial(self, tau_g: FloatArray, states_g: FloatArray, controls_g: FloatArray, tf_g: float) -> None:
        self.phase.set_initial(tau_g, states_g, controls_g, tf_g)

    def initial_point(self, Vf: float, V0: float) -> tuple[float, float]:
        """(objective, constraint violation) of the current initial guess, without solving."""
        self.opti.set_value(self.Vf, Vf)
        self.opti.set_value(self.V0, V0)
        return initial_point(self.opti)

    def solve(self, Vf: float, V0: float | None = None) -> dict[str, Any]:
        """One solve: a run dict (status, iterations, wall, violation, node values, t_f, penalty, ok)."""
        self.opti.set_value(self.Vf, Vf)
        self.opti.set_value(self.V0, self.problem.V0 if V0 is None else V0)
        sol, rec = solve_opti(self.opti)
        Z, Zm, W, tf = self.phase.values(sol)
        return {
            "status": rec.status,
            "iterations": rec.iterations,
            "wall": rec.wall_time_s,
            "violation": rec.violation,
            "X": Z,
            "Xm": Zm,
            "W": W,
            "tf": tf,
            "Vf": Vf,
            "penalty": float(sol.value(self.penalty)),
            "ok": rec.ok,
        }


def cold_guesses(
    problem: ClimbProblem, Vf: float, n: int = 201, n_laws: int = 3
) -> list[tuple[str, FloatArray, FloatArray, FloatArray, float]]:
    """Initial guesses (label, τ, states, controls, t_f) from simulating simple feedback laws
    (T = T_max/2), stopped at V = V_f.

    Pull up at the α of maximum C_L, then either (a) hold γ ≈ 85° with
    α = α_0L + 3 (γ_ref − γ) (a near-vertical zero-lift climb that bleeds speed), or (b) switch
    to α_max (maximum drag) once γ first passes 30° or 50° (latched). The optimum has (b)'s shape
    (high lift, then high drag, Section 3.5) but (a) is the guess that stays feasible at small V_f.
    """
    aero, amax = problem.aero, problem.alpha_max_rad
    grid = np.linspace(-amax, amax, 481)
    a_star = float(grid[np.argmax(aero.coefficients(grid)[0])])
    a_zero = float(np.clip(aero.alpha_zero_lift_rad, -amax, amax))
    thrust = 0.5 * problem.thrust_max
    g_ref = np.radians(85.0)

    def hold(x):
        return float(np.clip(a_zero + 3.0 * (g_ref - x[GAMMA]), -amax, a_star)), thrust

    def high_lift(x):
        return a_star, thrust

    def high_drag(x):
        return amax, thrust

    stop = lambda t, x: x[V] - Vf  # noqa: E731
    stop.terminal = True

    def simulate(law, then=None, g_sw=0.0):
        """``law`` until V = V_f, or (with ``then``) until γ first reaches ``g_sw``, then ``then``.
        The switch is latched (an event and a second integration): a state-dependent switch
        chatters where γ re-crosses g_sw and RK45 grinds through it."""
        events = [stop]
        if then is not None:
            sw = lambda t, x: x[GAMMA] - g_sw  # noqa: E731
            sw.terminal, sw.direction = True, 1.0
            events.append(sw)
        opts = {"rtol": 1e-8, "atol": 1e-10, "dense_output": True}
        rhs = lambda t, x: point_mass_rhs(x, law(x), aero)  # noqa: E731
        pieces = [(solve_ivp(rhs, (0.0, 20.0), [problem.V0, 0.0, 0.0, 0.0], events=events, **opts), law)]
        first = pieces[0][0]
        if then is not None and first.t_events[1].size and first.t[-1] < 20.0:
            rhs2 = lambda t, x: point_mass_rhs(x, then(x), aero)  # noqa: E731
            pieces.append((solve_ivp(rhs2, (first.t[-1], 20.0), first.y[:, -1], events=stop, **opts), then))
        tf = float(pieces[-1][0].t[-1])
        t = np.linspace(0.0, 1.0, n) * tf
        k = (t > first.t[-1]).astype(int) if len(pieces) > 1 else np.zeros(n, dtype=int)
        states = np.where(
            k[:, None] == 0,
            first.sol(np.minimum(t, first.t[-1])).T,
            pieces[-1][0].sol(np.maximum(t, pieces[-1][0].t[0])).T,
        )
        controls = np.array([pieces[ki][1](x) for ki, x in zip(k, states)])
        return t / tf, states, controls, tf

    laws = (
        ("hold", lambda: simulate(hold)),
        ("switch30", lambda: simulate(high_lift, high_drag, np.radians(30.0))),
        ("switch50", lambda: simulate(high_lift, high_drag, np.radians(50.0))),
    )
    return [(label, *make()) for label, make in laws[:n_laws]]


def init_from(guess: TrajectoryResult) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """A collocation initial guess (τ, states from (0, 0), controls, t_f) from an optimum."""
    origin = np.zeros(len(S))
    origin[[X, H]] = guess.states[0, [X, H]]
    return guess.t / guess.t_final, guess.states - origin, guess.controls, guess.t_final


def climb_collocation(
    problem: ClimbProblem,
    transcription: TranscriptionSettings,
    solver: SolverSettings,
    guess: TrajectoryResult | None = None,
) -> TrajectoryResult:
    """Hermite–Simpson collocation of the climb (CasADi Opti + IPOPT, exact Hessian, free t_f).

    Mesh graded toward the final low-speed flare; controls piecewise linear. Cost: climb height
    h(t_f) + ε ∫ (dα/dτ)² dτ (the undershoot is reported without the penalty, the penalty in
    ``extra``). Without ``guess`` the NLP is solved from the first ``solver.n_starts``
    feedback-law guesses of :func:`cold_guesses` (the problem is multimodal) and the best
    converged optimum is returned; iterations and wall time are summed over the starts."""
    start = time.perf_counter()
    nlp, runs, build = _climb_runs(problem, transcription, solver, guess)
    ok = [r for r in runs if r["ok"]]
    s = min(ok, key=lambda r: r["X"][H, -1] + r["penalty"]) if ok else min(runs, key=lambda r: r["violation"])
    return collocation_result(nlp, s, runs, wall=time.perf_counter() - start, build=build)


def climb_collocation_starts(
    problem: ClimbProblem, transcription: TranscriptionSettings, solver: SolverSettings
) -> list[TrajectoryResult]:
    """Every cold start's optimum of :func:`climb_collocation` (one NLP, the same starts), for a
    check that judges each local optimum, not only the best (the cross-check's re-simulation)."""
    nlp, runs, build = _climb_runs(problem, transcription, solver, None)
    return [collocation_result(nlp, r, [r], wall=r["wall"], build=build) for r in runs]


def _climb_runs(
    problem: ClimbProblem, transcription: TranscriptionSettings, solver: SolverSettings, guess: TrajectoryResult | None
) -> tuple[ClimbNLP, list[dict[str, Any]], float]:
    start = time.perf_counter()
    nlp = ClimbNLP(problem, transcription, solver)
    build = time.perf_counter() - start
    inits = (
        [init_from(guess)]
        if guess is not None
        else [g[1:] for g in cold_guesses(problem, problem.Vf, n_laws=solver.n_starts)]
    )
    runs: list[dict[str, Any]] = []
    for init in inits:
        nlp.set_initial(*init)
        runs.append(nlp.solve(problem.Vf))
    return nlp, runs, build


def collocation_result(
    nlp: ClimbNLP,
    s: Mapping[str, Any],
    runs: Sequence[Mapping[str, Any]],
    *,
    wall: float,
    build: float,
    extra: Mapping[str, Any] | None = None,
) -> TrajectoryResult:
    """The :class:`TrajectoryResult` of run ``s`` of ``nlp`` (iterations summed over ``runs``),
    translated so the perch is at (0, 0)."""
    traj = nlp.phase.solution(s["X"], s["Xm"], s["W"], s["tf"])
    W = s["W"]
    ctrl_fn = _hermite_simpson_control_fn(nlp.tau * s["tf"], W.T, 0.5 * (W[:, :-1] + W[:, 1:]).T)
    states = traj.states
    climb = float(states[-1, H])
    origin = np.zeros(len(S))
    origin[[X, H]] = states[-1, [X, H]]
    return TrajectoryResult(
        method="collocation",
        success=bool(s["ok"]),
        status=s["status"],
        undershoot=climb,
        t_final=s["tf"],
        t=traj.t,
        states=states - origin,
        controls=traj.controls,
        iterations=int(sum(r["iterations"] for r in runs)),
        wall_time_s=wall,
        constraint_violation=s["violation"],
        control_fn=ctrl_fn,
        extra={
            "n_intervals": nlp.N,
            "mesh_grading": nlp.grading,
            "build_time_s": build,
            "control_smoothing": nlp.smoothing,
            "smoothing_penalty": s["penalty"],
            "objective": climb + s["penalty"],
            "transcription": "hermite-simpson, piecewise-linear controls",
            "starts": [
                {
                    "status": r["status"],
                    "iterations": r["iterations"],
                    "wall_time_s": r["wall"],
                    "climb": float(r["X"][H, -1]),
                    "penalty": r["penalty"],
                }
                for r in runs
            ],
            **(extra or {}),
        },
    )


def dive_start_of(problem: ClimbProblem) -> str:
    """The dive's start: ``problem.dive_start``, but a glider (T_max = 0) has no unaccelerated level
    flight and starts from the cruise state."""
    if problem.dive_start not in DIVE_STARTS:
        raise ValueError(f"start must be 'trim' or 'cruise', got {problem.dive_start!r}")
    return "cruise" if problem.thrust_max <= 0.0 else problem.dive_start


def dive_constraints(
    opti: Any,
    ph: CollocationPhase,
    problem: ClimbProblem,
    cruise_alpha_rad: float,
    V0: Any,
    smoothing: float,
    *,
    start: str,
) -> tuple[Any, Any, float, float]:
    """The dive's bounds and boundary conditions on phase ``ph`` (uniform steps): from level cruise
    at ``cruise_alpha_rad`` (``start="cruise"``) or level, unaccelerated flight at any speed the
    thrust holds (``"trim"``), to (V0, γ = 0) within ``problem.dive_max_time``, descending (γ ≤ 0)
    all the way. Returns the altitude
    it takes |h_f| (a variable), its smoothing penalty and the cruise's speed and thrust."""
    import casadi as ca

    N = ph.N
    Vc, Tc = point_mass_cruise(problem.aero, cruise_alpha_rad, problem.thrust_max)
    Z, A, T, F = ph.Z, ph.control("alpha"), ph.control("thrust"), ph.F
    opti.subject_to(opti.bounded(-problem.alpha_max_rad, A, problem.alpha_max_rad))
    if ph.is_free("thrust"):
        # the start may hold the cruise's thrust where it exceeds T_max (the cruise is trimmed by
        # definition; below the least thrust of level flight no trim exists otherwise)
        opti.subject_to(opti.bounded(0.0, T[0, 1:], problem.thrust_max))
        opti.subject_to(opti.bounded(0.0, T[0, 0], max(problem.thrust_max, Tc)))
    opti.subject_to(opti.bounded(0.05, Z[V, :], V_MAX))
    if start == "cruise":
        opti.subject_to(Z[:, 0] == ca.vertcat(Vc, 0.0, 0.0, 0.0))
    else:
        opti.subject_to(Z[[GAMMA, X, H], 0] == 0.0)
        opti.subject_to(F[[V, GAMMA], 0] == 0.0)
    opti.subject_to(Z[V, N] == V0)
    opti.subject_to(Z[GAMMA, N] == 0.0)
    # a dive descends: without this, thrust above the least drag buys a loiter climb before the dive
    # that cuts |h_f| for as long as the time bound allows (docs/decisions.md, "The dive descends")
    opti.subject_to(Z[GAMMA, :] <= 0.0)
    opti.subject_to(ph.Zm[GAMMA, :] <= 0.0)
    opti.subject_to(opti.bounded(0.05, ph.tf, problem.dive_max_time))
    drop = opti.variable()
    opti.subject_to(drop >= Z[H, N])
    opti.subject_to(drop >= -Z[H, N])
    penalty = smoothing * ca.sumsqr(A[:, 1:] - A[:, :N]) * N
    return drop, penalty, Vc, Tc


def dive_guess_values(
    problem: ClimbProblem, tau: FloatArray, Vc: float, Tc: float, cruise_alpha_rad: float, V0: float, tf_g: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """A dive guess on mesh ``tau`` (nodes, midpoints, node controls): V from the cruise's to V0, a
    sinusoidal descent, the energy's altitude, the cruise's α and thrust."""
    N = tau.size - 1
    V_g = Vc + (V0 - Vc) * tau
    nodes = np.vstack(
        [V_g, -0.3 * np.sin(np.pi * tau), 0.5 * (Vc + V0) * tf_g * tau, -0.5 * max(V0**2 - Vc**2, 0.0) * tau]
    )
    mids = np.vstack([midpoints(V_g), -0.3 * np.sin(np.pi * (tau[:-1] + 0.5 / N)), np.zeros(N), np.zeros(N)])
    controls = np.vstack([np.full(N + 1, cruise_alpha_rad), np.full(N + 1, min(Tc, problem.thrust_max))])
    return nodes, mids, controls


def dive_collocation(
    problem: ClimbProblem, cruise_alpha_rad: float, transcription: TranscriptionSettings, solver: SolverSettings
) -> TrajectoryResult:
    """Point-mass dive (Section 3.4): to the climb's start (V = problem.V0, γ = 0) with the least
    altitude change |h_f| (Fig. 3.13), in at most ``problem.dive_max_time``.

    ``problem.dive_start="cruise"``: from level cruise at ``cruise_alpha_rad``; ``"trim"``: from
    level, unaccelerated flight at any speed the thrust holds (V̇ = γ̇ = 0 at γ = 0), reached from
    cruise by a quasi-steady acceleration the dissertation leaves unmodelled (as the aircraft's
    :func:`perchpipe.ocp.perch.perch_joint`). Hermite–Simpson on ``transcription.n_dive`` equal
    intervals, piecewise-linear α and T; states start at (0, 0)."""
    start, max_time = dive_start_of(problem), problem.dive_max_time
    import casadi as ca

    t_start = time.perf_counter()
    N = transcription.n_dive
    opti = ca.Opti()
    tau = np.linspace(0.0, 1.0, N + 1)
    ph = _phase(opti, problem, tau, uniform_step=True)
    drop, penalty, Vc, Tc = dive_constraints(
        opti, ph, problem, cruise_alpha_rad, problem.V0, transcription.control_smoothing, start=start
    )
    opti.minimize(drop + penalty)
    opti.solver("ipopt", ipopt_options("point_mass_dive", solver.ipopt_options))
    tf_g = min(3.0, 0.75 * max_time)
    nodes, mids, controls = dive_guess_values(problem, tau, Vc, Tc, cruise_alpha_rad, problem.V0, tf_g)
    ph.set_initial_values(nodes, mids, controls, tf_g)
    sol, rec = solve_opti(opti)
    Zv, Zmv, Wv, tfv = ph.values(sol)
    return TrajectoryResult(
        method="collocation",
        success=rec.ok,
        status=rec.status,
        undershoot=float(abs(Zv[H, -1])),
        t_final=tfv,
        t=np.linspace(0.0, tfv, 2 * N + 1),
        states=interleave(Zv.T, Zmv.T),
        controls=interleave(Wv.T, 0.5 * (Wv[:, :-1] + Wv[:, 1:]).T),
        iterations=rec.iterations,
        wall_time_s=time.perf_counter() - t_start,
        constraint_violation=rec.violation,
        extra={"phase": "dive", "cruise_speed": Vc, "cruise_thrust": Tc, "n_intervals": N, "start": start},
    )
